/* test_sim_walk.c — the normal walker (models/normal.yaml as shipped) for 10 s.
 * Asserts the full walking verdict (rt_verdict.h): no fall for 10 s, >= 16
 * heel strikes alternating left/right, stance fraction per foot in
 * [0.55, 0.72], mean speed 1.2 +- 0.15 m/s, clock rate 0.7-1.3, <= 1.6 BW per
 * foot, joint torques within 3 x Winter's peaks (docs/model-notes.md, "Fifth
 * attempt"); and, separately, the parts that carry the verdict, so a failure
 * says which. */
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
  for (int i = 0; i < v.ncheck; i++)
    if (!v.c[i].pass) {
      printf("FAIL verdict check %s: %s\n", v.c[i].name, v.c[i].detail);
      fails++;
    }
  if (!v.walks) {
    printf("FAIL verdict: does not walk\n");
    fails++;
  }
  rt_sim_result_free(&r);
  printf("%s\n", fails ? "FAILED" : "ok");
  return fails ? 1 : 0;
}
