/* test_musc_legs.c — rt_musc: a model file's legs as muscle problems.
 *
 * Oracles: thesis Table 5.1 typed in here (cm, the thesis's clockwise-positive
 * convention; the model convention is counter-clockwise, so arms are negated),
 * the torque balance A F = tau of every solution, and the trapezoid rule of a
 * constant rate. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gm_model.h"
#include "rt_musc.h"

#include "test_check.h"

/* Torque columns: r_hip r_knee r_ankle l_hip l_knee l_ankle = 0..5. */
static const char *const cols[6] = {"r_hip", "r_knee", "r_ankle", "l_hip", "l_knee", "l_ankle"};
static int column(void *user, const char *joint)
{
  const int *drop_ankle = user;
  for (int i = 0; i < 6; i++)
    if (!strcmp(joint, cols[i]))
      return (*drop_ankle && (i == 2 || i == 5)) ? -1 : i;
  return -1;
}

static const struct {
  const char *name;
  double hip, knee, ankle; /* cm, Table 5.1 */
} table51[9] = {
  {"rectus_femoris", -4.0, -4.5, 0.0}, {"biceps_femoris_long", 9.0, 4.5, 0.0},
  {"vasti", 0.0, -4.5, 0.0},           {"biceps_femoris_short", 0.0, 4.5, 0.0},
  {"iliacus", -2.5, 0.0, 0.0},         {"gluteus", 10.0, 0.0, 0.0},
  {"gastroc", 0.0, 6.5, 6.0},          {"tibialis_anterior", 0.0, 0.0, -4.5},
  {"soleus", 0.0, 0.0, 6.0},
};

int main(int argc, char **argv)
{
  const char *root = argc > 1 ? argv[1] : ".";
  char path[1024], err[512];
  static gm_model m;
  snprintf(path, sizeof path, "%s/models/normal.yaml", root);
  if (gm_model_load(path, &m, err, sizeof err)) {
    fprintf(stderr, "%s\n", err);
    return 1;
  }
  int drop = 0;
  rt_musc mu;
  rt_musc_def def = rt_musc_default_def();
  CHECK(rt_musc_init(&mu, &m, &def, column, &drop, err, sizeof err) == 0, "%s", err);
  for (int s = 0; s < 2; s++) {
    const rt_musc_leg *L = &mu.leg[s];
    CHECK(L->n == 3 && L->m == 9, "leg %d: %d joints, %d muscles", s, L->n, L->m);
    for (int i = 0; i < L->m; i++) {
      const gm_muscle *g = &m.muscles[L->muscle[i]];
      CHECK(g->side == (s ? -1 : 1), "muscle %s on leg %d", g->name, s);
      int found = 0;
      for (int k = 0; k < 9; k++) {
        if (strcmp(g->name + 2, table51[k].name))
          continue;
        found = 1;
        const double want[3] = {table51[k].hip, table51[k].knee, table51[k].ankle};
        for (int r = 0; r < L->n; r++) {
          const int j = L->column[r] % 3; /* hip, knee, ankle */
          CHECK(fabs(L->arm[r * L->m + i] + want[j] / 100.0) < 1e-12,
                "%s row %s: arm %g, Table 5.1 %g cm", g->name, L->joint[r], L->arm[r * L->m + i],
                want[j]);
        }
      }
      CHECK(found, "muscle %s is not one of Table 5.1's", g->name);
    }
  }

  /* Constant torques for 1 s at 100 Hz: every solution balances the torques,
     and the fatigue integral is rate x 1 s (trapezoid of a constant). */
  const double tau[6] = {-30.0, 20.0, -60.0, 15.0, -10.0, 5.0};
  double F[GM_MAX_MUSCLES], rate[2], rate0 = 0;
  for (int k = 0; k <= 100; k++) {
    CHECK(rt_musc_sample(&mu, 0.01 * k, tau, F, rate) == 0, "sample %d failed", k);
    if (k == 0)
      rate0 = rate[0] + rate[1];
  }
  for (int s = 0; s < 2; s++) {
    const rt_musc_leg *L = &mu.leg[s];
    for (int r = 0; r < L->n; r++) {
      double sum = 0;
      for (int i = 0; i < L->m; i++) {
        CHECK(F[L->muscle[i]] >= 0, "negative force");
        sum += L->arm[r * L->m + i] * F[L->muscle[i]];
      }
      CHECK(fabs(sum - tau[L->column[r]]) < 1e-9, "leg %d row %d: A F = %.12g, tau %.12g", s, r,
            sum, tau[L->column[r]]);
    }
  }
  CHECK(fabs(rt_musc_fatigue(&mu) - rate0) < 1e-12 * rate0, "fatigue %.15g vs rate x 1 s %.15g",
        rt_musc_fatigue(&mu), rate0);
  double share[GM_MAX_MUSCLES], sum = 0;
  rt_musc_breakdown(&mu, 1, share);
  for (int k = 0; k < m.nmuscle; k++)
    sum += share[k];
  CHECK(fabs(sum - rt_musc_fatigue(&mu)) < 1e-12 * sum, "shares sum to %.15g", sum);
  CHECK(rt_musc_failures(&mu) == 0, "failures");

  /* A non-finite torque is a counted failure with NaN forces, never a zero. */
  double badtau[6] = {NAN, 0, 0, 1, 1, 1};
  CHECK(rt_musc_sample(&mu, 2.0, badtau, F, rate) == 1, "a NaN torque fails one leg");
  CHECK(isnan(rate[0]) && isnan(F[mu.leg[0].muscle[0]]), "failed leg reports NaN");
  CHECK(rt_musc_failures(&mu) == 1, "failure counted");
  rt_musc_reset(&mu);
  CHECK(rt_musc_failures(&mu) == 0 && rt_musc_fatigue(&mu) == 0, "reset");
  rt_musc_free(&mu);

  /* rt_musc_run against rt_musc_sample sample by sample (the oracle): 2100
     samples of stride-like torques (two of ms_solve_run's batches of 2048)
     with a zero sample in the first batch and a NaN one in the second.  The
     exact method's run is the same calls, so the same numbers bit for bit;
     the Ipopt method's batched NLP gives the per-sample Ipopt forces and
     the exact method's to the solvers' tolerance, and the same statistics. */
  {
    enum { NS = 2100, KNAN = 2060 };
    static double tv[NS][6], tt[NS], Fr[NS * GM_MAX_MUSCLES], Rr[NS * 2];
    static const double *tp[NS];
    for (int k = 0; k < NS; k++) {
      const double ph = 2.0 * 3.14159265358979 * k / 100.0;
      const double w[6] = {-40 * sin(ph), 30 * cos(ph), -80 * (1 + sin(ph + 1)),
                           -40 * sin(ph + 3.14159), 30 * cos(ph + 3.14159),
                           -80 * (1 + sin(ph + 4.14159))};
      memcpy(tv[k], w, sizeof w);
      tt[k] = 0.01 * k;
      tp[k] = tv[k];
    }
    memset(tv[17], 0, sizeof tv[17]);
    tv[KNAN][4] = NAN; /* fails the left leg only */
    static double Fs[3][NS][GM_MAX_MUSCLES];
    double fat[3];
    long bad[3];
    for (int v = 0; v < 3; v++) {
      /* v = 0: exact, sample by sample; 1: exact, rt_musc_run; 2: Ipopt, rt_musc_run */
      rt_musc_def dv = rt_musc_default_def();
      dv.method = v == 2 ? MS_IPOPT : MS_EXACT;
      drop = 0;
      CHECK(rt_musc_init(&mu, &m, &dv, column, &drop, err, sizeof err) == 0, "%s", err);
      if (v == 0) {
        bad[v] = 0;
        for (int k = 0; k < NS; k++) {
          bad[v] += rt_musc_sample(&mu, tt[k], tv[k], Fs[v][k], rate);
          CHECK(rate[0] == rate[0], "rate");
        }
      } else {
        bad[v] = rt_musc_run(&mu, NS, tt, tp, Fr, Rr);
        for (int k = 0; k < NS; k++)
          memcpy(Fs[v][k], Fr + (size_t)k * m.nmuscle, sizeof(double) * (size_t)m.nmuscle);
        CHECK(isnan(Rr[KNAN * 2 + 1]) && Rr[KNAN * 2] > 0, "the NaN sample's rates %g %g",
              Rr[KNAN * 2], Rr[KNAN * 2 + 1]);
        CHECK(Rr[17 * 2] == 0 && Rr[17 * 2 + 1] == 0, "zero torques, zero rate");
      }
      fat[v] = rt_musc_fatigue(&mu);
      CHECK(rt_musc_failures(&mu) == 1 && bad[v] == 1, "method %d: %ld failures (%ld returned)",
            v, rt_musc_failures(&mu), bad[v]);
      CHECK(mu.leg[0].st.nsample == NS && mu.leg[1].st.nsample == NS &&
                mu.leg[0].st.nzero == 1 && mu.leg[1].st.nbad == 1,
            "method %d: statistics", v);
      rt_musc_free(&mu);
    }
    CHECK(memcmp(&fat[0], &fat[1], sizeof fat[0]) == 0, "exact run %.17g vs samples %.17g",
          fat[1], fat[0]);
    CHECK(fabs(fat[2] - fat[0]) <= 1e-9 * fat[0], "Ipopt batched fatigue %.12g vs exact %.12g",
          fat[2], fat[0]);
    double dmax1 = 0, dmax2 = 0;
    for (int k = 0; k < NS; k++)
      for (int i = 0; i < m.nmuscle; i++) {
        const double a = Fs[0][k][i], b = Fs[1][k][i], c = Fs[2][k][i];
        if (k == KNAN && m.muscles[i].side == -1) {
          CHECK(isnan(a) && isnan(b) && isnan(c), "failed leg's forces are NaN");
          continue;
        }
        dmax1 = fmax(dmax1, a == b ? 0.0 : INFINITY);
        dmax2 = fmax(dmax2, fabs(c - a));
      }
    CHECK(dmax1 == 0, "exact run forces differ from the samples'");
    CHECK(dmax2 < 1e-5, "Ipopt batched forces differ from exact by %.3g N", dmax2);
    printf("rt_musc_run: Ipopt batched vs exact: fatigue %.3g relative, forces %.3g N\n",
           fabs(fat[2] - fat[0]) / fat[0], dmax2);
  }

  /* A muscle crossing a joint without a torque column is an error naming it. */
  drop = 1;
  CHECK(rt_musc_init(&mu, &m, &def, column, &drop, err, sizeof err) != 0, "must fail");
  CHECK(strstr(err, "ankle") && strstr(err, "normal.yaml:"), "message: %s", err);
  printf("%s: %d failures\n", failures ? "FAIL" : "ok", failures);
  return failures ? 1 : 0;
}
