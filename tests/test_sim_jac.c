/* test_sim_jac.c — the generated plant against the numeric one, and the
 * analytic Newton matrix against difference quotients of the residual.
 *
 * 1. For every shipped model, at random states: M, bias, contact point
 *    positions, velocities and Jacobians, COM, energy of the generated plant
 *    (generated/) equal the numeric plant's (rt_crba.c, an independent
 *    derivation) to 1e-12 relative (of each quantity's scale).
 * 2. rt_sim_jac (chain rule through the generated dR/dq, dR/dqd, M, the
 *    contact law and the controller) equals central differences of
 *    rt_sim_residual at walking-like states (feet in the floor, controller
 *    on), dense and on the CSC pattern, to 1e-3 relative of the column
 *    scale: the Newton matrix takes the controller's sensitivities by
 *    forward differences (step 1e-6 relative; measured 1.0-2.2e-4 against
 *    these central ones, which are good to ~1e-7), and a wrong term shows
 *    as an O(1) error.  Both ways of taking the controller measurements'
 *    partials are checked: in closed form (the default on the shipped
 *    walkers, which rt_sim_model_init must select) and by differences of the
 *    generated kinematics.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rt_sim.h"

static int fails = 0;

static double urand(unsigned *s)
{
  *s = *s * 1103515245u + 12345u;
  return ((*s >> 8) & 0xffffff) / (double)0x1000000;
}

static double relerr(const double *a, const double *b, int n)
{
  double num = 0, den = 0;
  for (int i = 0; i < n; i++) {
    num = fmax(num, fabs(a[i] - b[i]));
    den = fmax(den, fabs(b[i]));
  }
  return num / (den > 0 ? den : 1.0);
}

static void check(const char *what, const char *model, double err, double tol)
{
  int ok = err <= tol;
  printf("%s %-10s %-22s %.2e (tol %.0e)\n", ok ? "ok  " : "FAIL", model, what, err, tol);
  if (!ok)
    fails++;
}

static void plants(const char *stem)
{
  static gm_model m;
  static rt_plant pn, pg;
  static rt_plant_out on, og;
  char path[512], err[512];
  snprintf(path, sizeof path, "%s/%s.yaml", GAIT_MODELS_DIR, stem);
  if (gm_model_load(path, &m, err, sizeof err) || rt_plant_numeric(&pn, &m, err, sizeof err) ||
      rt_plant_generated(&pg, &m, err, sizeof err)) {
    printf("FAIL %s: %s\n", stem, err);
    fails++;
    return;
  }
  unsigned seed = 12345u;
  const int n = pn.nq;
  double worst[6] = {0};
  for (int trial = 0; trial < 20; trial++) {
    double q[RT_PLANT_MAXQ], qd[RT_PLANT_MAXQ];
    for (int i = 0; i < n; i++) {
      q[i] = 2.0 * urand(&seed) - 1.0;
      qd[i] = 4.0 * urand(&seed) - 2.0;
    }
    pn.eval(&pn, q, qd, &on);
    pg.eval(&pg, q, qd, &og);
    worst[0] = fmax(worst[0], relerr(og.M, on.M, n * n));
    worst[1] = fmax(worst[1], relerr(og.bias, on.bias, n));
    for (int c = 0; c < pn.ncontact; c++) {
      worst[2] = fmax(worst[2], relerr(og.cpos[c], on.cpos[c], 2));
      worst[3] = fmax(worst[3], relerr(og.cvel[c], on.cvel[c], 2));
      for (int a = 0; a < 2; a++)
        worst[4] = fmax(worst[4], relerr(RT_PLANT_CJ(&og, n, c, a), RT_PLANT_CJ(&on, n, c, a), n));
    }
    double e1[4] = {og.com[0], og.com[1], og.ke, og.pe}, e2[4] = {on.com[0], on.com[1], on.ke, on.pe};
    worst[5] = fmax(worst[5], relerr(e1, e2, 4));
  }
  static const char *const names[6] = {"M", "bias", "contact pos", "contact vel",
                                       "contact Jacobian", "COM, energy"};
  for (int k = 0; k < 6; k++)
    check(names[k], stem, worst[k], 1e-12);
}

static void newton(const char *stem)
{
  static gm_model m;
  static rt_sim_model sm;
  static rt_sim_data d;
  char path[512], err[512];
  snprintf(path, sizeof path, "%s/%s.yaml", GAIT_MODELS_DIR, stem);
  if (gm_model_load(path, &m, err, sizeof err) ||
      rt_sim_model_init(&sm, &m, "generated", err, sizeof err)) {
    printf("FAIL %s: %s\n", stem, err);
    fails++;
    return;
  }
  const int N = sm.ny, n = sm.nq;
  static double Ja[RT_SIM_MAXY * RT_SIM_MAXY], Jf[RT_SIM_MAXY * RT_SIM_MAXY];
  static double Js[RT_SIM_JAC_MAXNNZ];
  static int cp[RT_SIM_MAXY + 3], ri[RT_SIM_JAC_MAXNNZ];
  const int nnz = rt_sim_jac_pattern(&sm, 0, cp, ri);
  const double dev = rt_sim_jac_meas_check(&sm);
  if (!sm.meas_closed) {
    printf("FAIL %-10s closed-form measurement partials not selected (deviation %.2e)\n", stem,
           dev);
    fails++;
  } else {
    check("measurements: closed vs differenced", stem, dev, 1e-5);
  }
  for (int closed = 1; closed >= 0; closed--) {
  sm.meas_closed = closed;
  unsigned seed = 777u;
  double worst = 0, worst_s = 0;
  for (int trial = 0; trial < 10; trial++) {
    double y[RT_SIM_MAXY], yd[RT_SIM_MAXY], F0[RT_SIM_MAXY], Fp[RT_SIM_MAXY], Fm[RT_SIM_MAXY];
    rt_sim_initial_state(&sm, &d, 0.1 + 0.08 * trial, y);
    y[1] -= 0.004 * urand(&seed); /* feet in the floor */
    for (int i = 0; i < N; i++) {
      if (i >= 2 * n)
        y[i] += 0.02 * (urand(&seed) - 0.5);
      else
        y[i] += 0.01 * (urand(&seed) - 0.5);
      yd[i] = 2.0 * urand(&seed) - 1.0;
    }
    const double alpha = 50.0 + 500.0 * urand(&seed), t = urand(&seed);
    if (rt_sim_residual(&sm, &d, t, y, yd, F0) ||
        rt_sim_jac(&sm, &d, 0, t, y, yd, alpha, NULL, NULL, Ja) ||
        rt_sim_jac(&sm, &d, 0, t, y, yd, alpha, cp, ri, Js)) {
      printf("FAIL %s: evaluation failed\n", stem);
      fails++;
      return;
    }
    for (int j = 0; j < N; j++) {
      double yp[RT_SIM_MAXY], ydp[RT_SIM_MAXY];
      memcpy(yp, y, sizeof yp);
      memcpy(ydp, yd, sizeof ydp);
      const double h = 1e-6 * (1.0 + fabs(y[j]));
      yp[j] = y[j] + h;
      ydp[j] = yd[j] + alpha * h;
      rt_sim_residual(&sm, &d, t, yp, ydp, Fp);
      yp[j] = y[j] - h;
      ydp[j] = yd[j] - alpha * h;
      rt_sim_residual(&sm, &d, t, yp, ydp, Fm);
      for (int i = 0; i < N; i++)
        Jf[i + j * N] = (Fp[i] - Fm[i]) / (2.0 * h);
      worst = fmax(worst, relerr(Ja + j * N, Jf + j * N, N));
    }
    /* the CSC values are the dense matrix's entries; nothing outside the pattern */
    double dense_from_csc[RT_SIM_MAXY * RT_SIM_MAXY];
    memset(dense_from_csc, 0, sizeof dense_from_csc);
    for (int j = 0; j < N; j++)
      for (int k = cp[j]; k < cp[j + 1]; k++)
        dense_from_csc[ri[k] + j * N] = Js[k];
    worst_s = fmax(worst_s, relerr(dense_from_csc, Ja, N * N));
  }
  check(closed ? "Newton vs differences" : "Newton (differenced u) vs diff.", stem, worst, 1e-3);
  check("CSC vs dense", stem, worst_s, 0.0);
  }
  printf("     %-10s pattern %d of %d entries\n", stem, nnz, N * N);
}

int main(void)
{
  static const char *const models[3] = {"normal", "flexible-ankle", "sach"};
  for (int k = 0; k < 3; k++)
    plants(models[k]);
  for (int k = 0; k < 3; k++)
    newton(models[k]);
  printf("%s\n", fails ? "FAILED" : "ok");
  return fails ? 1 : 0;
}
