/* bench_sim.c — wall time (median of 5), steps, residuals, Jacobians and
 * factorisations for 10 s of the normal walker (walking profile), rtol 1e-6,
 * dense LU with difference-quotient Newton matrices.  (KLU needs the analytic
 * sparse Newton matrix, not yet built.) */
#include <stdio.h>
#include <stdlib.h>

#include "rt_sim_run.h"

static int cmp(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
  const char *plant = argc > 1 ? argv[1] : NULL;
  static gm_model m;
  static rt_sim_model sm;
  static rt_sim_result r;
  char err[512];
  if (gm_model_load(GAIT_MODELS_DIR "/normal.yaml", &m, err, sizeof err) ||
      rt_sim_model_init(&sm, &m, plant, err, sizeof err)) {
    fprintf(stderr, "%s\n", err);
    return 2;
  }
  rt_sim_walking_profile(&sm, NULL, 0);
  rt_sim_opts o = rt_sim_opts_default(&m);
  o.t_end = 10.0;
  o.rtol = 1e-6;
  double w[5];
  for (int k = 0; k < 5; k++) {
    rt_sim_run(&sm, &o, &r);
    w[k] = r.wall;
    if (k < 4)
      rt_sim_result_free(&r);
  }
  qsort(w, 5, sizeof w[0], cmp);
  printf("plant %s, dense: %s at %.2f s; median wall %.1f ms; %ld steps, %ld residuals, "
         "%ld Jacobians, %ld factorisations\n",
         sm.plant.kind, rt_sim_status_str(r.status), r.t_final, 1e3 * w[2], r.steps,
         r.res_evals, r.jac_evals, r.factorizations);
  rt_sim_result_free(&r);
  return 0;
}
