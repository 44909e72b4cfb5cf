/* bench_sim.c — 10 s of the normal walker at rtol 1e-6: wall time (median
 * of 5 repeats), steps, residual and Newton-matrix evaluations,
 * factorisations, for each Newton-matrix / linear-solver combination:
 *   generated plant, analytic Newton matrix, dense LU
 *   generated plant, analytic Newton matrix, KLU (CSC pattern)
 *   generated plant, analytic Newton matrix evaluated at every rebuild
 *     (no reuse of dF/dy, dF/dyd across step-size changes), dense LU
 *   generated plant, difference quotients, dense LU
 *   numeric plant,   difference quotients, dense LU
 * usage: bench_sim [model file] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rt_sim_run.h"

static int cmp(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* 0, or 1 when the configuration could not be built or did not walk its 10 s
 * (the line says FELL or why) */
static int one(const gm_model *m, const char *plant, int newton, int klu, int reuse,
               const char *label)
{
  static rt_sim_model sm;
  static rt_sim_result r;
  char err[512];
  if (rt_sim_model_init(&sm, m, plant, err, sizeof err)) {
    printf("%-40s %s\n", label, err);
    return 1;
  }
  rt_sim_opts o = rt_sim_opts_default(m);
  o.t_end = 10.0;
  o.rtol = 1e-6;
  o.newton = newton;
  o.klu = klu;
  o.jac_reuse = reuse;
  double w[5];
  for (int k = 0; k < 5; k++) {
    rt_sim_run(&sm, &o, &r);
    w[k] = r.wall;
    if (k < 4)
      rt_sim_result_free(&r);
  }
  qsort(w, 5, sizeof w[0], cmp);
  printf("%-40s %-10s t %5.2f s  wall %7.1f ms  steps %6ld  res %7ld  jac %5ld  fact %5ld\n",
         label, r.status == RT_SIM_DONE ? "completed" : "FELL", r.t_final, 1e3 * w[2], r.steps,
         r.res_evals, r.jac_evals, r.factorizations);
  const int bad = r.status != RT_SIM_DONE;
  rt_sim_result_free(&r);
  return bad;
}

int main(int argc, char **argv)
{
  static gm_model m;
  char err[512];
  if (argc > 2 || (argc == 2 && argv[1][0] == '-')) {
    const int help = argc == 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"));
    if (!help)
      fprintf(stderr, "bench_sim: %s %s\n",
              argc > 2 ? "one model file at most, not" : "unknown option", argv[argc > 2 ? 2 : 1]);
    fprintf(help ? stdout : stderr,
            "usage: bench_sim [MODEL]\n"
            "  10 s of MODEL (default models/normal.yaml) at rtol 1e-6 for each Newton-matrix /\n"
            "  linear-solver combination: median wall time of 5 runs, steps, evaluations\n");
    return help ? 0 : 2;
  }
  const char *path = argc > 1 ? argv[1] : GAIT_MODELS_DIR "/normal.yaml";
  if (gm_model_load(path, &m, err, sizeof err)) {
    fprintf(stderr, "bench_sim: %s\n", err);
    return 2;
  }
  printf("%s, 10 s, rtol 1e-6 (median of 5)\n", path);
  int bad = 0;
  bad += one(&m, "generated", 2, 0, 1, "generated, analytic Newton, dense");
  bad += one(&m, "generated", 2, 1, 1, "generated, analytic Newton, KLU");
  bad += one(&m, "generated", 2, 0, 0, "generated, analytic, no J reuse, dense");
  bad += one(&m, "generated", 1, 0, 0, "generated, difference quotients, dense");
  bad += one(&m, "numeric", 1, 0, 0, "numeric, difference quotients, dense");
  if (bad)
    fprintf(stderr, "bench_sim: %d of 5 configurations did not walk the 10 s\n", bad);
  return bad ? 1 : 0;
}
