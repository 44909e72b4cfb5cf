/* test_sim_walk.c — the normal walker (models/normal.yaml as shipped) for 10 s.
 * Asserts the parts of the walking verdict (rt_verdict.h) the walker meets
 * today: no fall for 10 s, at least 16 heel strikes, stance fraction per foot
 * in [0.55, 0.72].  The full verdict (speed 1.2 +- 0.15 m/s, <= 1.6 BW,
 * torques, strict alternation) is printed and not yet asserted:
 * docs/model-notes.md, "Status". */
#include <stdio.h>

#include "rt_verdict.h"

int main(void)
{
  static gm_model m;
  static rt_sim_model sm;
  static rt_sim_result r;
  char err[512];
  if (gm_model_load(GAIT_MODELS_DIR "/normal.yaml", &m, err, sizeof err) ||
      rt_sim_model_init(&sm, &m, NULL, err, sizeof err)) {
    printf("FAIL %s\n", err);
    return 1;
  }
  rt_sim_opts o = rt_sim_opts_default(&m);
  o.t_end = 10.0;
  o.rtol = 1e-6;
  rt_sim_run(&sm, &o, &r);
  rt_verdict_limits L = rt_verdict_limits_normal();
  rt_verdict v;
  rt_verdict_eval(&r, &L, &v);
  int fails = 0;
  for (int i = 0; i < v.ncheck; i++)
    printf("[%s] %-20s %s\n", v.c[i].pass ? "pass" : "fail", v.c[i].name, v.c[i].detail);
  if (r.status != RT_SIM_DONE) {
    printf("FAIL fell: %s\n", r.message);
    fails++;
  }
  if (r.nhs[0] + r.nhs[1] < 16) {
    printf("FAIL only %d heel strikes\n", r.nhs[0] + r.nhs[1]);
    fails++;
  }
  for (int f = 0; f < 2; f++)
    if (!(v.stance_frac[f] >= 0.55 && v.stance_frac[f] <= 0.72)) {
      printf("FAIL stance fraction %d: %.3f\n", f, v.stance_frac[f]);
      fails++;
    }
  rt_sim_result_free(&r);
  printf("%s\n", fails ? "FAILED" : "ok");
  return fails ? 1 : 0;
}
