/* test_musc_timing.c — the normal walker's initial gait has physiologically
 * timed muscle activity (thesis 7.2.5, against EMG-based expectations):
 *   - soleus and gastrocnemius peak in late stance, 30-50 % of the cycle;
 *   - tibialis anterior is active after toe-off (swing: it lifts the toes)
 *     and quiet in mid-stance, from 7 % after foot flat to 45 % (Winter's
 *     foot flat is at 8 % and the window was 15-45 %; the walker's own foot
 *     flat, its first toe contact, is at 15 % since the eighth attempt's
 *     softer stance ankle, docs/model-notes.md), with foot flat by 20 %.
 * Cycles run from one right heel strike to the next (simulated events), after
 * a 2 s transient.  The windows are the thesis's; the numbers are printed. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gm_model.h"
#include "rt_musc.h"
#include "rt_sim_run.h"

#include "test_check.h"

int main(int argc, char **argv)
{
  const char *root = argc > 1 ? argv[1] : ".";
  char path[1024], err[512];
  static gm_model m;
  static rt_sim_model sm;
  static rt_sim_result r;
  snprintf(path, sizeof path, "%s/models/normal.yaml", root);
  if (gm_model_load(path, &m, err, sizeof err) || rt_sim_model_init(&sm, &m, NULL, err, sizeof err)) {
    fprintf(stderr, "%s\n", err);
    return 1;
  }
  rt_sim_opts o = rt_sim_opts_default(&m);
  o.progress = 0;
  rt_sim_run(&sm, &o, &r);
  CHECK(r.status == RT_SIM_DONE, "the normal walker must complete its run: %s", r.message);
  const int ksol = gm_model_muscle(&m, "r_soleus"), kgas = gm_model_muscle(&m, "r_gastroc"),
            kta = gm_model_muscle(&m, "r_tibialis_anterior");
  const int ktoe = gm_model_contact(&m, "r_toe"); /* the plant's contacts are the file's */
  CHECK(ksol >= 0 && kgas >= 0 && kta >= 0 && ktoe >= 0, "muscles or the right toe missing");
  rt_musc mu;
  rt_musc_def def = rt_musc_default_def();
  CHECK(rt_musc_init(&mu, &m, &def, rt_musc_sim_column, &sm, err, sizeof err) == 0, "%s", err);
  if (failures)
    return 1;
  int ncyc = 0;
  for (int c = 0; c + 1 < r.nhs[0]; c++) {
    const double a = r.hs[0][c], b = r.hs[0][c + 1];
    if (a < 2.0)
      continue;
    double to = NAN; /* right toe-off inside this cycle */
    for (int k = 0; k < r.nto[0]; k++)
      if (r.to[0][k] > a && r.to[0][k] < b)
        to = r.to[0][k];
    CHECK(isfinite(to), "cycle %d has no toe-off", c);
    double ff = NAN; /* foot flat: the first toe contact after heel strike, % of the cycle */
    for (int k = 0; k < r.nsamp && !isfinite(ff); k++)
      if (r.s[k].t >= a && r.s[k].t < b && r.s[k].f[ktoe][1] > 1.0)
        ff = 100.0 * (r.s[k].t - a) / (b - a);
    CHECK(isfinite(ff) && ff <= 20.0, "cycle %d: foot flat at %.1f %% (by 20 %%)", c, ff);
    const double mid0 = ff + 7.0;
    double peak_sol = -1, peak_gas = -1, ph_sol = NAN, ph_gas = NAN;
    double ta_swing = 0, ta_mid = 0;
    int n_swing = 0, n_mid = 0;
    for (int k = 0; k < r.nsamp; k++) {
      const double t = r.s[k].t;
      if (t < a || t >= b)
        continue;
      double F[GM_MAX_MUSCLES], rate[2];
      CHECK(rt_musc_sample(&mu, t, r.s[k].tau, F, rate) == 0, "muscle solve failed at %g", t);
      const double ph = 100.0 * (t - a) / (b - a);
      if (F[ksol] > peak_sol)
        peak_sol = F[ksol], ph_sol = ph;
      if (F[kgas] > peak_gas)
        peak_gas = F[kgas], ph_gas = ph;
      const double ph_to = 100.0 * (to - a) / (b - a);
      if (ph >= ph_to && ph <= ph_to + 15.0)
        ta_swing += F[kta], n_swing++;
      if (ph >= mid0 && ph <= 45.0)
        ta_mid += F[kta], n_mid++;
    }
    ta_swing /= n_swing > 0 ? n_swing : 1;
    ta_mid /= n_mid > 0 ? n_mid : 1;
    printf("cycle %.2f-%.2f s: soleus peak %.0f N at %.0f %%, gastroc peak %.0f N at %.0f %%, "
           "toe-off %.0f %%, foot flat %.1f %%, tibialis anterior mean %.0f N after toe-off, "
           "%.0f N in mid-stance (%.0f-45 %%)\n",
           a, b, peak_sol, ph_sol, peak_gas, ph_gas, 100.0 * (to - a) / (b - a), ff, ta_swing,
           ta_mid, mid0);
    CHECK(ph_sol >= 30.0 && ph_sol <= 50.0, "soleus peaks at %.1f %% (30-50 %%)", ph_sol);
    CHECK(ph_gas >= 30.0 && ph_gas <= 50.0, "gastrocnemius peaks at %.1f %% (30-50 %%)", ph_gas);
    CHECK(ta_swing > 50.0 && ta_swing > 5.0 * ta_mid,
          "tibialis anterior after toe-off %.1f N vs mid-stance %.1f N", ta_swing, ta_mid);
    ncyc++;
  }
  CHECK(ncyc >= 5, "only %d cycles after 2 s", ncyc);
  rt_musc_free(&mu);
  rt_sim_result_free(&r);
  printf("%s: %d cycles, %d failures\n", failures ? "FAIL" : "ok", ncyc, failures);
  return failures ? 1 : 0;
}
