/* test_sim_physics.c — the numeric plant and the simulation against
 * conservation laws and closed forms:
 *   - M symmetric positive definite; kinetic energy from body velocities equals
 *     1/2 qd^T M qd (two independent computations);
 *   - contact and controller off: total energy conserved through the BDF
 *     stepper, drift shrinking with the tolerance (<= 1e-7 relative at 1e-10);
 *   - impulse-momentum over a walking run: integral of GRF dt - m g t ey =
 *     change of linear momentum, to 1e-3 relative;
 *   - bad input gives a status, not a crash. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rt_sim_run.h"
#include "test_check.h"

static gm_model model;
static rt_sim_model sm;
static rt_sim_data d;

static double urand(unsigned *s)
{
  *s = *s * 1103515245u + 12345u;
  return ((*s >> 8) & 0xffff) / 65535.0 * 2.0 - 1.0;
}

static void test_mass_matrix(void)
{
  unsigned seed = 7;
  const int n = sm.nq;
  for (int trial = 0; trial < 20; trial++) {
    double q[RT_PLANT_MAXQ], qd[RT_PLANT_MAXQ];
    for (int i = 0; i < n; i++) {
      q[i] = urand(&seed);
      qd[i] = 2 * urand(&seed);
    }
    sm.plant.eval(&sm.plant, q, qd, &d.po);
    double ke = 0, asym = 0;
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) {
        ke += 0.5 * qd[i] * d.po.M[i * n + j] * qd[j];
        asym = fmax(asym, fabs(d.po.M[i * n + j] - d.po.M[j * n + i]));
      }
    CHECK(fabs(ke - d.po.ke) <= 1e-12 * fmax(1.0, ke), "KE %.15g vs qd'Mqd/2 %.15g", d.po.ke, ke);
    CHECK(asym == 0.0, "M not symmetric (%.3g)", asym);
    /* Cholesky succeeds: positive definite */
    double L[RT_PLANT_MAXQ * RT_PLANT_MAXQ];
    memcpy(L, d.po.M, sizeof(double) * (size_t)(n * n));
    int pd = 1;
    for (int j = 0; j < n && pd; j++) {
      double s = L[j * n + j];
      for (int k = 0; k < j; k++)
        s -= L[j * n + k] * L[j * n + k];
      if (!(s > 0)) {
        pd = 0;
        break;
      }
      L[j * n + j] = sqrt(s);
      for (int i = j + 1; i < n; i++) {
        double t = L[i * n + j];
        for (int k = 0; k < j; k++)
          t -= L[i * n + k] * L[j * n + k];
        L[i * n + j] = t / L[j * n + j];
      }
    }
    CHECK(pd, "M not positive definite");
    /* contact Jacobian against finite differences of the positions */
    double qp[RT_PLANT_MAXQ];
    static rt_plant_out o2;
    for (int j = 0; j < n; j++) {
      memcpy(qp, q, sizeof qp);
      const double h = 1e-6;
      qp[j] += h;
      sm.plant.eval(&sm.plant, qp, qd, &o2);
      for (int c = 0; c < sm.plant.ncontact; c++)
        for (int a = 0; a < 2; a++) {
          double fd = (o2.cpos[c][a] - d.po.cpos[c][a]) / h;
          const double cj = RT_PLANT_CJ(&d.po, n, c, a)[j];
          CHECK(fabs(fd - cj) < 1e-5, "contact J [%d][%d][%d] %g vs fd %g", c, a, j, cj, fd);
        }
    }
  }
}

static double energy_drift(double rtol)
{
  rt_sim_model free_m = sm;
  free_m.contact_on = 0;
  free_m.ctrl_on = 0;
  free_m.contact.floor_y = -1e4; /* no fall checks triggered by the floor */
  rt_sim_opts o = rt_sim_opts_default(&model);
  o.t_end = 2.0;
  o.rtol = rtol;
  o.atol = rtol * 1e-2;
  o.h_max = 0;
  o.fall_height = -1e9;
  o.fall_pitch = 1e9;
  double y0[RT_SIM_MAXY] = {0};
  const int n = sm.nq;
  unsigned seed = 3;
  for (int i = 3; i < n; i++) {
    y0[i] = 0.3 * urand(&seed);
    y0[n + i] = 2.0 * urand(&seed);
  }
  y0[n] = 1.2;
  y0[n + 1] = 0.5;
  y0[n + 2] = 0.7;
  static rt_sim_result r;
  rt_sim_run_from(&free_m, &o, y0, &r);
  CHECK(r.status == RT_SIM_DONE, "free flight run: %s", r.message);
  double rel = fabs(r.e1 - r.e0) / fabs(r.e0);
  printf("energy drift at rtol %.0e: %.3g (%ld steps)\n", rtol, rel, r.steps);
  rt_sim_result_free(&r);
  return rel;
}

static void test_energy(void)
{
  double d6 = energy_drift(1e-6), d8 = energy_drift(1e-8), d10 = energy_drift(1e-10);
  CHECK(d10 <= 1e-7, "energy drift %.3g at rtol 1e-10", d10);
  CHECK(d10 < d8 && d8 < d6, "drift does not shrink with the tolerance: %.3g %.3g %.3g", d6,
        d8, d10);
}

static void test_impulse(void)
{
  rt_sim_model w = sm;
  rt_sim_opts o = rt_sim_opts_default(&model);
  o.t_end = 2.0;
  o.rtol = 1e-6;
  o.impulse = 1;
  static rt_sim_result r;
  rt_sim_run(&w, &o, &r);
  const double T = r.t_final, mg = w.plant.total_mass * w.plant.gravity;
  double ex = r.impulse[0] - (r.p1[0] - r.p0[0]);
  double ey = r.impulse[1] - mg * T - (r.p1[1] - r.p0[1]);
  double rel = hypot(ex, ey) / (mg * T);
  printf("impulse-momentum over %.2f s: residual %.3g N s, relative %.3g\n", T, hypot(ex, ey),
         rel);
  CHECK(T > 0.5, "run too short to test (%s)", r.message);
  CHECK(rel <= 1e-3, "impulse-momentum mismatch %.3g", rel);
  rt_sim_result_free(&r);
  /* without the quadratures the run reports no impulse rather than zeros */
  o.impulse = 0;
  o.t_end = 0.2;
  rt_sim_run(&w, &o, &r);
  CHECK(r.status == RT_SIM_DONE && isnan(r.impulse[0]) && isnan(r.impulse[1]),
        "impulse without the quadratures: %g %g (%s)", r.impulse[0], r.impulse[1], r.message);
  rt_sim_result_free(&r);
}

/* Kneeling: thighs vertical, knees flexed 90 degrees (shanks horizontal
 * behind), the hip 0.46 m up, so each knee is 0.46 - 0.44 = 0.02 m above the
 * floor (the thigh length, models/normal.yaml): the run ends at its first step
 * with the knee-touch fall (the run loop computes a knee's height only when
 * its reach from the hip could bring it that low). */
static void test_knee_touch(void)
{
  static rt_sim_result r;
  static rt_sim_data dk;
  double y0[RT_SIM_MAXY] = {0};
  const int n = sm.nq;
  rt_sim_initial_state(&sm, &dk, 0.25, y0);
  for (int i = 0; i < n; i++) {
    y0[n + i] = 0.0;
    if (i >= 2)
      y0[i] = 0.0;
  }
  for (int s = 0; s < 2; s++)
    y0[sm.ctrl.coord[s][RT_KNEE]] = -1.5707963267948966; /* -90 deg: knee + = extension */
  y0[1] = 0.46;
  rt_sim_eval(&sm, &dk, 0.0, y0);
  int shank = -1;
  for (int e = 1; e < sm.plant.nbody; e++)
    if (sm.plant.num.parent[e] == sm.thigh_body[0])
      shank = e;
  double k[2] = {NAN, NAN};
  if (shank >= 0)
    rt_sim_body_origin(&sm, &dk.po, shank, k);
  CHECK(fabs(k[1] - 0.02) < 1e-12, "kneeling start: right knee at %.6f m, expected 0.02", k[1]);
  rt_sim_opts o = rt_sim_opts_default(&model);
  o.t_end = 0.05;
  const rt_sim_status st = rt_sim_run_from(&sm, &o, y0, &r);
  printf("kneeling start: %s (%s)\n", rt_sim_status_str(st), r.message);
  CHECK(st == RT_SIM_FELL_TOUCH && strstr(r.message, "knee at the floor"),
        "kneeling start not detected as a knee touch: status %d (%s)", st, r.message);
  rt_sim_result_free(&r);
}

static void test_bad_input(void)
{
  static rt_sim_result r;
  rt_sim_opts o = rt_sim_opts_default(&model);
  o.rtol = 0;
  CHECK(rt_sim_run(&sm, &o, &r) == RT_SIM_BAD_INPUT, "rtol 0 accepted");
  rt_sim_result_free(&r);
  o = rt_sim_opts_default(&model);
  o.t_end = NAN;
  CHECK(rt_sim_run(&sm, &o, &r) == RT_SIM_BAD_INPUT, "t_end NaN accepted");
  rt_sim_result_free(&r);
  o = rt_sim_opts_default(&model);
  o.t_end = 1.0;
  o.out_rate = 0.5; /* one sample in the run: no measure can be taken (Phi was NaN) */
  CHECK(rt_sim_run(&sm, &o, &r) == RT_SIM_BAD_INPUT && strstr(r.message, "fewer than the 2"),
        "1 s at 0.5 Hz accepted: %s", r.message);
  rt_sim_result_free(&r);
  o = rt_sim_opts_default(&model);
  double y0[RT_SIM_MAXY] = {0};
  y0[1] = NAN;
  CHECK(rt_sim_run_from(&sm, &o, y0, &r) == RT_SIM_BAD_INPUT, "NaN state accepted");
  rt_sim_result_free(&r);
  /* a step that cannot succeed above the minimum step: failure status */
  o = rt_sim_opts_default(&model);
  o.t_end = 1.0;
  o.h_min = 0.5;
  o.h_max = 0.6;
  rt_sim_status st = rt_sim_run(&sm, &o, &r);
  CHECK(st == RT_SIM_STEP_FAIL || st == RT_SIM_FELL_LOW || st == RT_SIM_FELL_PITCH ||
            st == RT_SIM_FELL_TOUCH,
        "impossible minimum step: status %d", st);
  printf("h_min 0.5 s: %s (%s)\n", rt_sim_status_str(st), r.message);
  rt_sim_result_free(&r);
  /* non-finite parameters: a status, not a crash */
  rt_sim_model bad = sm;
  bad.contact.k = NAN;
  o = rt_sim_opts_default(&model);
  o.t_end = 0.5;
  st = rt_sim_run(&bad, &o, &r);
  CHECK(st != RT_SIM_DONE, "NaN contact stiffness ran to the end");
  rt_sim_result_free(&r);
}

int main(void)
{
  char err[512];
  if (gm_model_load(GAIT_MODELS_DIR "/normal.yaml", &model, err, sizeof err)) {
    printf("FAIL %s\n", err);
    return 1;
  }
  if (rt_sim_model_init(&sm, &model, "numeric", err, sizeof err)) {
    printf("FAIL %s\n", err);
    return 1;
  }
  test_mass_matrix();
  test_energy();
  test_impulse();
  test_knee_touch();
  test_bad_input();
  printf("%s (%d failures)\n", failures ? "FAILED" : "ok", failures);
  return failures ? 1 : 0;
}
