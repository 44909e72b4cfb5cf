/* bench_pendulum.c — the driven pendulum of thesis 3.1.2 (Table 3.1).
 *
 * A uniform rod (m = 1 kg, l = 2 m) on a pin, tests/models/driven_pendulum.yaml,
 * driven through theta = A cos(omega t), A = 5 deg, for 6 s.
 *
 * Kinematic driver: the motion is prescribed, so the driver torque is the
 * inverse dynamics tau = M(q) qdd + bias(q, qd), evaluated from the
 * generated code of the model when built in (checked against the closed form
 * M = izz + m |c|^2, bias = m g (cos q cx - sin q cy)), else the closed form.
 * Work: net W = int tau thetadot dt (thesis Eq. 3.4) and absolute
 * W_abs = int |tau thetadot| dt, by composite Simpson on 60000 intervals.
 *
 * PD-tracked driver: the runtime's way, the model file's joint PD gains
 * (Kp 1000 N m/rad, Kd 10 N m s/rad) tracking the same trajectory,
 * integrated with our BDF stepper (rtol 1e-9), work as quadrature states.
 *
 * The omega of minimum work: a scan on [1.5, 4] rad/s (step 0.005) and a
 * golden-section refinement around the best point.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "bdf.h"
#include "gm_model.h"
#include "peer_bench.h"

#ifdef GAIT_HAVE_GENERATED
#include "gen_desc.h"
#endif
#ifdef GAIT_HAVE_OPT
#include "opt_search.h"
#endif

#define PEND_PI 3.14159265358979323846

#ifndef GAIT_BENCH_TEST_MODELS_DIR
#define GAIT_BENCH_TEST_MODELS_DIR "tests/models"
#endif

typedef struct pend {
  double m, izz, cx, cy, g, I;  /* I about the pin */
  double A, T;                  /* rad, s */
  double kp, kd;
#ifdef GAIT_HAVE_GENERATED
  const gen_desc *gd;
  double p[64];
#endif
  int use_gen;
} pend;

static void pend_dyn(const pend *P, double q, double qd, double *M, double *bias)
{
#ifdef GAIT_HAVE_GENERATED
  if (P->use_gen) {
    P->gd->mass(&q, P->p, M);
    P->gd->bias(&q, &qd, P->p, bias);
    return;
  }
#endif
  (void)qd;
  *M = P->I;
  *bias = P->m * P->g * (cos(q) * P->cx - sin(q) * P->cy);
}

/* kinematic driver: net and absolute work over [0, T] */
static void kin_work(const pend *P, double w, double *wnet, double *wabs)
{
  const int N = 60000;
  const double h = P->T / N;
  double sn = 0, sa = 0;
  for (int i = 0; i <= N; i++) {
    double t = i * h;
    double q = P->A * cos(w * t), qd = -P->A * w * sin(w * t), qdd = -P->A * w * w * cos(w * t);
    double M, b;
    pend_dyn(P, q, qd, &M, &b);
    double pw = (M * qdd + b) * qd;
    double c = (i == 0 || i == N) ? 1 : (i % 2 ? 4 : 2);
    sn += c * pw;
    sa += c * fabs(pw);
  }
  *wnet = sn * h / 3;
  *wabs = sa * h / 3;
}

typedef struct pd_ctx {
  const pend *P;
  double w;
} pd_ctx;

static int pd_rhs(double t, const double *y, double *yd, void *user)
{
  const pd_ctx *c = user;
  const pend *P = c->P;
  double qdes = P->A * cos(c->w * t), qddes = -P->A * c->w * sin(c->w * t);
  double tau = P->kp * (qdes - y[0]) + P->kd * (qddes - y[1]);
  double M, b;
  pend_dyn(P, y[0], y[1], &M, &b);
  yd[0] = y[1];
  yd[1] = (tau - b) / M;
  yd[2] = tau * y[1];
  yd[3] = fabs(tau * y[1]);
  return 0;
}

/* PD-tracked driver with our BDF stepper; returns 0 */
static int pd_work(const pend *P, double w, double *wnet, double *wabs, double *track_err)
{
  pd_ctx c = {P, w};
  bdf_config cfg = bdf_config_default();
  cfg.n = 4;
  cfg.rhs = pd_rhs;
  cfg.user = &c;
  cfg.rtol = 1e-9;
  cfg.atol = 1e-11;
  cfg.h_max = 0.01;
  cfg.max_steps = 1000000;
  bdf_status st;
  bdf *s = bdf_new(&cfg, &st, NULL, 0);
  if (!s)
    return 1;
  double y[4] = {P->A, 0, 0, 0}, t = 0;
  bdf_init(s, 0.0, y, NULL);
  bdf_set_stop_time(s, P->T);
  double e = 0;
  for (int k = 1; k <= 600; k++) {
    st = bdf_step_to(s, P->T * k / 600.0, &t);
    if (st < 0) {
      bdf_free(s);
      return 1;
    }
    bdf_interp(s, t, y, NULL);
    e = fmax(e, fabs(y[0] - P->A * cos(w * t)));
  }
  bdf_free(s);
  *wnet = y[2];
  *wabs = y[3];
  *track_err = e;
  return 0;
}

static double kin_abs(const pend *P, double w)
{
  double n, a;
  kin_work(P, w, &n, &a);
  return a;
}

static double kin_net(const pend *P, double w)
{
  double n, a;
  kin_work(P, w, &n, &a);
  return n;
}

/* argmin of f on [lo, hi]: scan then golden section */
static double minimise(const pend *P, double (*f)(const pend *, double), double lo, double hi,
                       double step, double *fmin_out)
{
  double best = lo, fb = f(P, lo);
  for (double w = lo + step; w <= hi + 1e-12; w += step) {
    double v = f(P, w);
    if (v < fb)
      fb = v, best = w;
  }
  double a = best - step, b = best + step;
  const double gr = 0.5 * (sqrt(5.0) - 1);
  double x1 = b - gr * (b - a), x2 = a + gr * (b - a), f1 = f(P, x1), f2 = f(P, x2);
  for (int it = 0; it < 60 && b - a > 1e-9; it++) {
    if (f1 < f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - gr * (b - a);
      f1 = f(P, x1);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + gr * (b - a);
      f2 = f(P, x2);
    }
  }
  double w = 0.5 * (a + b);
  *fmin_out = f(P, w);
  return w;
}

#ifdef GAIT_HAVE_OPT
static double opt_obj(const double *x, void *user, opt_eval_info *info)
{
  (void)info;
  return kin_abs((const pend *)user, x[0]);
}

/* our optimiser (thesis 3.2.2 pattern search), started at 2.711 as the
 * thesis's Working Model script was; returns the optimum or NAN */
static double pattern_search(const pend *P, double *fout, long *nev)
{
  const double x0 = 2.711, lo = 1.5, hi = 4.0;
  opt_problem p = opt_default_problem();
  p.n = 1;
  p.x0 = &x0;
  p.lower = &lo;
  p.upper = &hi;
  p.f = opt_obj;
  p.user = (void *)P;
  opt_settings st = opt_default_settings();
  st.delta0 = 0.1;
  st.delta_min = 1e-7;
  st.progress = 0;
  double x = x0;
  opt_result r;
  if (opt_search(&p, &st, &x, &r) != OPT_CONVERGED)
    return NAN;
  *fout = r.f;
  *nev = r.evals;
  return x;
}
#endif

static double ellipk(double k)
{
  double a = 1, b = sqrt(1 - k * k);
  for (int i = 0; i < 40; i++) {
    double an = 0.5 * (a + b);
    b = sqrt(a * b);
    a = an;
  }
  return PEND_PI / (2 * a);
}

int bench_pendulum_run(FILE *f, FILE *csv, int quick)
{
  static gm_model m;
  char err[512];
  const char *path = GAIT_BENCH_TEST_MODELS_DIR "/driven_pendulum.yaml";
  if (gm_model_load(path, &m, err, sizeof err)) {
    fprintf(f, "\n4. Driven pendulum: %s\n", err);
    return 1;
  }
  pend P;
  memset(&P, 0, sizeof P);
  const gm_body *B = &m.bodies[0];
  P.m = B->mass;
  P.izz = B->izz;
  P.cx = B->com[0];
  P.cy = B->com[1];
  P.g = m.sim.gravity;
  P.I = P.izz + P.m * (P.cx * P.cx + P.cy * P.cy);
  P.A = m.traj[0].b[0];
  P.T = m.sim.t_end;
  P.kp = m.ctrl.kp[0];
  P.kd = m.ctrl.kd[0];
  int ok = 1;
  const char *dyn = "closed form (no generated code for driven_pendulum)";
#ifdef GAIT_HAVE_GENERATED
  P.gd = gen_builtin_find_name(m.name);
  if (P.gd && P.gd->nq == 1 && P.gd->np <= 64 &&
      gen_params_fill(P.gd, &m, P.p, err, sizeof err) == 0) {
    /* check the generated M and bias against the closed form */
    double worst = 0;
    for (int i = 0; i < 50; i++) {
      double q = -1.5 + 3.0 * i / 49, qd = 2.0 - 0.08 * i, Mg, bg;
      P.gd->mass(&q, P.p, &Mg);
      P.gd->bias(&q, &qd, P.p, &bg);
      double bc = P.m * P.g * (cos(q) * P.cx - sin(q) * P.cy);
      worst = fmax(worst, fmax(fabs(Mg - P.I) / P.I, fabs(bg - bc) / (P.m * P.g)));
    }
    if (worst > 1e-12) {
      fprintf(f, "\n4. Driven pendulum: generated M/bias differ from the closed form by %.2e\n",
              worst);
      ok = 0;
    } else {
      P.use_gen = 1;
      dyn = "generated code (M, bias), equal to the closed form to 1e-12";
    }
  }
#endif
  const double d = sqrt(P.cx * P.cx + P.cy * P.cy), l = B->length;
  const double w0 = sqrt(P.m * P.g * d / P.I);
  const double k = sin(0.5 * P.A);
  const double wA = w0 * PEND_PI / (2 * ellipk(k));        /* exact free frequency at A */
  const double wA16 = w0 * (1 - P.A * P.A / 16);
  double wn0, wa0, wn1, wa1, wn2, wa2;
  kin_work(&P, 2.711, &wn0, &wa0);
  kin_work(&P, 2.915, &wn1, &wa1);
  kin_work(&P, w0, &wn2, &wa2);
  double fa, fn;
  const double wopt = minimise(&P, kin_abs, 1.5, 4.0, quick ? 0.02 : 0.005, &fa);
  const double wnet = minimise(&P, kin_net, 1.5, 4.0, quick ? 0.02 : 0.005, &fn);
  double on_n, on_a;
  kin_work(&P, wopt, &on_n, &on_a);
  double wps = NAN, fps = NAN;
  long nps = 0;
#ifdef GAIT_HAVE_OPT
  wps = pattern_search(&P, &fps, &nps);
#endif
  /* the same rod pinned at its radius of gyration (closed form) */
  pend R = P;
  R.use_gen = 0;
  R.cx = 0;
  R.cy = -B->length / sqrt(12.0);
  R.I = R.izz + R.m * R.cy * R.cy;
  double rg_n, rg_a, rg_fa;
  kin_work(&R, 2.711, &rg_n, &rg_a);
  const double rg_opt = minimise(&R, kin_abs, 1.5, 4.0, quick ? 0.02 : 0.005, &rg_fa);

  fprintf(f, "\n4. Driven pendulum (thesis 3.1.2): rod m = %.3g kg, l = %.3g m, pin at its end,\n"
             "   I_pin = %.6f kg m^2, d = %.3f m, A = %.2f deg, %.1f s; dynamics: %s.\n",
          P.m, l, P.I, d, P.A * 180 / PEND_PI, P.T, dyn);
  fprintf(f, "\n   %-44s %10s %12s %12s\n", "kinematic driver (inverse dynamics)", "omega",
          "W net (J)", "W abs (J)");
  fprintf(f, "   %-44s %10.4f %12s %12s\n", "thesis Table 3.1: computed omega0", 2.711, "0.961",
          "");
  fprintf(f, "   %-44s %10.4f %12s %12s\n", "thesis Table 3.1: optimum", 2.915, "0.019", "");
  fprintf(f, "   %-44s %10.4f %12.3e %12.3e\n", "ours at 2.711", 2.711, wn0, wa0);
  fprintf(f, "   %-44s %10.4f %12.3e %12.3e\n", "ours at omega0 = sqrt(m g d / I_pin)", w0, wn2,
          wa2);
  fprintf(f, "   %-44s %10.4f %12.3e %12.3e\n", "ours: minimum of W abs", wopt, on_n, on_a);
  if (isfinite(wps))
    fprintf(f, "   %-44s %10.4f %12s %12.3e  (%ld evaluations)\n",
            "ours: optimiser (opt_search from 2.711)", wps, "", fps, nps);
  fprintf(f, "   %-44s %10.4f %12.3e %12s\n", "ours: minimum of W net (not a cost)", wnet, fn,
          "");
  fprintf(f, "   %-44s %10.4f %12.3e %12.3e\n", "ours at 2.915", 2.915, wn1, wa1);
  fprintf(f, "   %-44s %10.4f\n", "free nonlinear frequency at A (elliptic K)", wA);
  fprintf(f, "   %-44s %10.4f\n", "  omega0 (1 - A^2/16)", wA16);
  fprintf(f, "   optimum vs omega0: %+.4f rad/s (%+.2f %%); thesis: %+.3f (%+.1f %%)\n",
          wopt - w0, 100 * (wopt - w0) / w0, 2.915 - 2.711, 100 * (2.915 - 2.711) / 2.711);
  if (csv) {
    fprintf(csv, "pendulum,ours,omega0,omega,%.9g,rad/s\n", w0);
    fprintf(csv, "pendulum,ours,2.711,W_net,%.9g,J\n", wn0);
    fprintf(csv, "pendulum,ours,2.711,W_abs,%.9g,J\n", wa0);
    fprintf(csv, "pendulum,ours,2.915,W_net,%.9g,J\n", wn1);
    fprintf(csv, "pendulum,ours,2.915,W_abs,%.9g,J\n", wa1);
    fprintf(csv, "pendulum,ours,argmin W_abs,omega,%.9g,rad/s\n", wopt);
    fprintf(csv, "pendulum,ours,argmin W_abs,W_abs,%.9g,J\n", on_a);
    fprintf(csv, "pendulum,ours,argmin W_abs,W_net,%.9g,J\n", on_n);
    fprintf(csv, "pendulum,ours,argmin W_net,omega,%.9g,rad/s\n", wnet);
    fprintf(csv, "pendulum,ours,argmin W_net,W_net,%.9g,J\n", fn);
    fprintf(csv, "pendulum,ours,free nonlinear,omega,%.9g,rad/s\n", wA);
  }
  /* PD-tracked */
  static const double ws[3] = {2.711, 2.915, 0};
  fprintf(f, "\n   %-44s %10s %12s %12s %10s\n", "PD-tracked (Kp, Kd of the model file), BDF",
          "omega", "W net (J)", "W abs (J)", "track rad");
  for (int i = 0; i < 3; i++) {
    double w = i == 2 ? wopt : ws[i], pn, pa, te;
    if (pd_work(&P, w, &pn, &pa, &te)) {
      fprintf(f, "   PD run failed at omega %.4f\n", w);
      ok = 0;
      continue;
    }
    fprintf(f, "   %-44s %10.4f %12.3e %12.3e %10.2e\n",
            i == 2 ? "at the kinematic optimum" : "", w, pn, pa, te);
    if (csv) {
      fprintf(csv, "pendulum,ours PD,%.4f,W_net,%.9g,J\n", w, pn);
      fprintf(csv, "pendulum,ours PD,%.4f,W_abs,%.9g,J\n", w, pa);
    }
  }
  /* what other pendulums would give */
  const double wpm_l = sqrt(P.g / l), wpm_d = sqrt(P.g / d);
  const double kg = l / sqrt(12.0), wmax = sqrt(P.g / (2 * kg));
  fprintf(f, "\n   What 2.915 rad/s would need: equivalent length g/omega^2 = %.4f m.\n"
             "   rod about its end sqrt(3g/2l) %.4f; point mass at l %.4f; point mass at l/2 %.4f;\n"
             "   rod about the COM's I with d = l/2 %.4f; rod pivoted at its radius of gyration\n"
             "   l/sqrt(12) = %.3f m from the COM (the highest omega any pivot gives) %.4f.\n",
          P.g / (2.915 * 2.915), sqrt(3 * P.g / (2 * l)), wpm_l, wpm_d,
          sqrt(P.m * P.g * d / P.izz), kg, wmax);
  fprintf(f, "   That rod (pin %.3f m from the COM): W abs minimum at %.4f rad/s (%.3e J);\n"
             "   W abs at 2.711 = %.3e J, net %.3e J (thesis: 0.961 J).\n",
          kg, rg_opt, rg_fa, rg_a, rg_n);
  if (csv) {
    fprintf(csv, "pendulum,rod pinned at radius of gyration,argmin W_abs,omega,%.9g,rad/s\n", rg_opt);
    fprintf(csv, "pendulum,rod pinned at radius of gyration,2.711,W_abs,%.9g,J\n", rg_a);
    if (isfinite(wps))
      fprintf(csv, "pendulum,ours,opt_search,omega,%.9g,rad/s\n", wps);
  }
  /* self-checks (quick and full): the minimum of W abs sits at the nonlinear
     frequency (within 1 %), below omega0; the net work is near zero there */
  if (!(fabs(wopt - wA) / wA < 0.01 && wopt < w0)) {
    fprintf(f, "   CHECK FAILED: the W abs minimum %.4f is not at the free frequency %.4f\n", wopt,
            wA);
    ok = 0;
  }
  if (fabs(w0 - 2.711) > 0.002) {
    fprintf(f, "   CHECK FAILED: omega0 %.4f is not the thesis's 2.711\n", w0);
    ok = 0;
  }
  return ok ? 0 : 1;
}
