/* test_gen_physics.c — conservation laws of the emitted dynamics.
 *
 * Contact and control off (f = 0, tau = 0), no damping: the walker falls
 * freely with random initial joint velocities ("flailing") for 2 s.
 *   - with gravity: total energy is conserved, and the linear momentum obeys
 *     P(t) = P(0) - m g t e_y;
 *   - in zero gravity: energy, linear momentum and the angular momentum about
 *     the whole-body COM are conserved.
 * Integrator: classical RK4 on (q, qd) with the emitted forward dynamics, at
 * h = 1e-4 s, where the drift must be <= 1e-8 relative.  That it is the
 * dynamics' own conservation: the test also runs h = 4e-3 and 8e-3 s, where
 * the integrator's truncation error is well above rounding (1e-12 to 5e-7
 * measured), and requires the error to shrink by 12-20 (4th order: 16) from
 * 8e-3 to 4e-3.  A non-conservative term in the emitted dynamics would leave
 * a drift that does not shrink with h.  (At h = 1e-4 and 2e-4 the drift is at
 * rounding level, 1e-15 to 3e-13, and their ratio means nothing.)  Energy drift is measured
 * relative to the largest kinetic energy of the run (the energy that changes
 * form), momenta relative to their own scale (m |v_com| + impulse m g t).
 * usage: test_gen_physics SOURCE_DIR [model ...] */
#include "test_gen_common.h"

#define T_END 2.0
#define TOL 1e-8

typedef struct run {
  double e_err, ke_max;     /* max |E - E0|, max KE */
  double p_err, p_scale;    /* linear momentum error and scale */
  double l_err, l_scale;    /* angular momentum about COM (zero gravity only) */
} run;

static void deriv(const gen_desc *d, const double *p, const double *y, double *dy)
{
  const int n = d->nq;
  static const double zero[TG_MAXC + TG_MAXQ];
  memcpy(dy, y + n, (size_t)n * sizeof *dy);
  d->fwd(y, y + n, p, zero, zero, dy + n);
}

static run integrate(const gen_desc *d, const double *p, const double *y0, double h, double g,
                     double mass)
{
  const int n = d->nq, ny = 2 * n;
  double y[2 * TG_MAXQ], k1[2 * TG_MAXQ], k2[2 * TG_MAXQ], k3[2 * TG_MAXQ], k4[2 * TG_MAXQ],
      yt[2 * TG_MAXQ];
  memcpy(y, y0, (size_t)ny * sizeof *y);
  double E[2], h0[3], hh[3];
  d->energy(y, y + n, p, E);
  d->momentum(y, y + n, p, h0);
  const double E0 = E[0] + E[1];
  run r = {0, E[0], 0, 0, 0, 0};
  r.p_scale = sqrt(h0[0] * h0[0] + h0[1] * h0[1]) + mass * g * T_END;
  r.l_scale = fabs(h0[2]) > 1e-3 ? fabs(h0[2]) : 1e-3;
  const int steps = (int)lround(T_END / h);
  for (int s = 1; s <= steps; s++) {
    deriv(d, p, y, k1);
    for (int i = 0; i < ny; i++)
      yt[i] = y[i] + 0.5 * h * k1[i];
    deriv(d, p, yt, k2);
    for (int i = 0; i < ny; i++)
      yt[i] = y[i] + 0.5 * h * k2[i];
    deriv(d, p, yt, k3);
    for (int i = 0; i < ny; i++)
      yt[i] = y[i] + h * k3[i];
    deriv(d, p, yt, k4);
    for (int i = 0; i < ny; i++)
      y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    if (s % 10 == 0 || s == steps) {
      double t = s * h;
      d->energy(y, y + n, p, E);
      d->momentum(y, y + n, p, hh);
      double de = fabs(E[0] + E[1] - E0);
      if (de > r.e_err)
        r.e_err = de;
      if (E[0] > r.ke_max)
        r.ke_max = E[0];
      double dpx = hh[0] - h0[0], dpy = hh[1] - (h0[1] - mass * g * t);
      double dp = sqrt(dpx * dpx + dpy * dpy);
      if (dp > r.p_err)
        r.p_err = dp;
      double dl = fabs(hh[2] - h0[2]);
      if (dl > r.l_err)
        r.l_err = dl;
    }
  }
  return r;
}

static void check_model(const char *src, const char *name)
{
  static tg_model t;
  if (tg_load(&t, src, name) != 0) {
    tg_fail("%s: cannot load", name);
    return;
  }
  const gen_desc *d = t.d;
  const int n = d->nq;
  double mass = 0;
  for (int k = 0; k < t.m.nbody; k++)
    mass += t.m.bodies[k].mass;
  int ig = -1;
  for (int i = 0; i < d->np_model; i++)
    if (!strcmp(d->p_names[i], "gravity"))
      ig = i;
  if (ig < 0) {
    tg_fail("%s: no gravity parameter", name);
    return;
  }

  /* Initial state: standing-ish pose, random joint rates, root drifting. */
  double y0[2 * TG_MAXQ] = {0};
  for (int i = 0; i < n; i++) {
    int lin = d->nroot == 3 && i < 2;
    y0[i] = lin ? (i == 1 ? 1.0 : 0.0) : tg_urand(-0.5, 0.5);
    y0[n + i] = i < d->nroot ? tg_urand(-1, 1) : tg_urand(-3, 3);
  }

  static double p0[GEN_MAXP * 8];
  for (int zero_g = 0; zero_g < 2; zero_g++) {
    memcpy(p0, t.p, sizeof(double) * (size_t)d->np);
    double g = t.p[ig];
    if (zero_g) {
      p0[ig] = 0;
      g = 0;
      if (d->np > d->np_model)
        d->params(p0, p0 + d->np_model);
    }
    run a = integrate(d, p0, y0, 1e-4, g, mass);
    run b = integrate(d, p0, y0, 2e-4, g, mass);
    double e = a.e_err / a.ke_max, eb = b.e_err / b.ke_max;
    double pe = a.p_err / a.p_scale, le = a.l_err / a.l_scale;
    const char *lbl = zero_g ? "zero gravity" : "gravity";
    printf("%s, %s, RK4 over %.0f s: energy drift %.2e (h = 1e-4), %.2e (h = 2e-4; ratio "
           "%.1f); momentum %.2e%s",
           name, lbl, T_END, e, eb, a.e_err > 0 ? b.e_err / a.e_err : INFINITY, pe,
           zero_g ? "" : "\n");
    if (zero_g)
      printf(", angular momentum about the COM %.2e\n", le);
    if (!(e <= TOL))
      tg_fail("%s, %s: energy drift %.3e > %g", name, lbl, e, TOL);
    run c = integrate(d, p0, y0, 4e-3, g, mass), c2 = integrate(d, p0, y0, 8e-3, g, mass);
    const double ec = c.e_err / c.ke_max, ec2 = c2.e_err / c2.ke_max;
    printf("%s, %s: energy drift %.2e (h = 4e-3), %.2e (h = 8e-3): ratio %.1f (4th order: 16)\n",
           name, lbl, ec, ec2, ec2 / ec);
    if (!(ec2 >= 1e-12 && ec2 >= 12 * ec && ec2 <= 20 * ec))
      tg_fail("%s, %s: energy drift does not converge at 4th order (%.3e at 8e-3, %.3e at "
              "4e-3)", name, lbl, ec2, ec);
    if (!(pe <= TOL))
      tg_fail("%s, %s: linear momentum drift %.3e > %g", name, lbl, pe, TOL);
    if (zero_g && d->nroot == 3 && !(le <= TOL))
      tg_fail("%s, %s: angular momentum drift %.3e > %g", name, lbl, le, TOL);
  }
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: test_gen_physics SOURCE_DIR [model ...]\n");
    return 2;
  }
  if (argc > 2) {
    for (int i = 2; i < argc; i++)
      check_model(argv[1], argv[i]);
  } else {
    static const char *const shipped[] = {"normal", "flexible_ankle", "sach"};
    for (int i = 0; i < 3; i++)
      check_model(argv[1], shipped[i]);
  }
  if (tg_failures) {
    fprintf(stderr, "%d failure(s)\n", tg_failures);
    return 1;
  }
  return 0;
}
