/* test_sim_walk.c — the three shipped walkers (models/normal.yaml,
 * flexible-ankle.yaml and sach.yaml, as shipped) for 10 s, each at the file's tolerance and at rtol 1e-6.
 * Asserts the full walking verdict (rt_verdict.h): no fall for 10 s, >= 16
 * heel strikes alternating left/right, stance fraction per foot in
 * [0.55, 0.72], mean speed 1.2 +- 0.15 m/s (prosthetic walkers: 0.8 to
 * 1.35), clock rate 0.7-1.3, <= 1.6 BW per foot, joint torques within
 * 3 x Winter's peaks (docs/model-notes.md, fifth and seventh attempts); and,
 * separately, the parts that carry the verdict, so a failure says which.
 * The prosthetic walkers settle first (simulation.settle in their files):
 * the recorded run starts on their limit cycle; the test also asserts that
 * the settling run itself did not fall (a fall there is the run's status). */
#include <stdio.h>

#include "rt_verdict.h"

static int walk(const char *file, int prosthetic, double rtol)
{
  static gm_model m;
  static rt_sim_model sm;
  static rt_sim_result r;
  char err[512];
  char path[512];
  snprintf(path, sizeof path, "%s/%s", GAIT_MODELS_DIR, file);
  if (gm_model_load(path, &m, err, sizeof err) ||
      rt_sim_model_init(&sm, &m, NULL, err, sizeof err)) {
    printf("FAIL %s\n", err);
    return 1;
  }
  rt_sim_opts o = rt_sim_opts_default(&m);
  o.t_end = 10.0;
  if (rtol > 0)
    o.rtol = rtol;
  rt_sim_run(&sm, &o, &r);
  rt_verdict_limits L = prosthetic ? rt_verdict_limits_prosthetic() : rt_verdict_limits_normal();
  rt_verdict v;
  rt_verdict_eval(&r, &L, &v);
  int fails = 0;
  printf("%s, rtol %g, settled %.1f s:\n", m.name, o.rtol, r.settled);
  for (int i = 0; i < v.ncheck; i++)
    printf("  [%s] %-20s %s\n", v.c[i].pass ? "pass" : "fail", v.c[i].name, v.c[i].detail);
  if (r.status != RT_SIM_DONE) {
    printf("FAIL %s fell: %s\n", m.name, r.message);
    fails++;
  }
  if (r.nhs[0] + r.nhs[1] < 16) {
    printf("FAIL %s: only %d heel strikes\n", m.name, r.nhs[0] + r.nhs[1]);
    fails++;
  }
  for (int f = 0; f < 2; f++)
    if (!(v.stance_frac[f] >= 0.55 && v.stance_frac[f] <= 0.72)) {
      printf("FAIL %s: stance fraction %d: %.3f\n", m.name, f, v.stance_frac[f]);
      fails++;
    }
  for (int i = 0; i < v.ncheck; i++)
    if (!v.c[i].pass) {
      printf("FAIL %s: verdict check %s: %s\n", m.name, v.c[i].name, v.c[i].detail);
      fails++;
    }
  if (!v.walks) {
    printf("FAIL %s: verdict: does not walk\n", m.name);
    fails++;
  }
  if (prosthetic && !(r.settled > 0)) {
    printf("FAIL %s: expected a settling run (simulation.settle)\n", m.name);
    fails++;
  }
  rt_sim_result_free(&r);
  return fails;
}

int main(void)
{
  int fails = 0;
  const double tols[2] = {0.0, 1e-6}; /* 0: the file's */
  for (int k = 0; k < 2; k++) {
    fails += walk("normal.yaml", 0, tols[k]);
    fails += walk("flexible-ankle.yaml", 1, tols[k]);
    fails += walk("sach.yaml", 1, tols[k]);
  }
  printf("%s\n", fails ? "FAILED" : "ok");
  return fails ? 1 : 0;
}
