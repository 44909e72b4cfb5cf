/* test_gen_pendulum.c — the test pendulums through the same generator,
 * against closed forms.
 *   pendulum (uniform rod on a pin): M = I_pivot = izz + m d^2 and
 *     bias = m g d sin(theta) at random states; the small-angle period
 *     against T = 2 pi sqrt(I_pivot / (m g d)); energy conservation of a
 *     large swing.
 *   driven_pendulum (thesis 3.1.2): the natural frequency from the emitted
 *     M and d(bias)/dq at rest is the thesis's 2.711 rad/s; the inverse
 *     dynamics torque (residual) of theta = A cos(w t) equals
 *     I theta'' + m g d sin(theta), and its work int tau theta' dt equals the
 *     change of the emitted energy.
 *   double_pendulum: M and bias against the hand-derived two-link equations;
 *     energy conservation of a chaotic swing.
 * Integrations: classical RK4 with the emitted forward dynamics.
 * usage: test_gen_pendulum SOURCE_DIR */
#include "test_gen_common.h"

#define TG_PI 3.14159265358979323846

static const double zero[TG_MAXQ + TG_MAXC];

static void rk4(const gen_desc *d, const double *p, double *y, double h)
{
  const int n = d->nq, ny = 2 * n;
  double k[4][2 * TG_MAXQ], yt[2 * TG_MAXQ];
  static const double c[4] = {0, 0.5, 0.5, 1};
  for (int s = 0; s < 4; s++) {
    for (int i = 0; i < ny; i++)
      yt[i] = y[i] + (s ? c[s] * h * k[s - 1][i] : 0);
    memcpy(k[s], yt + n, (size_t)n * sizeof(double));
    d->fwd(yt, yt + n, p, zero, zero, k[s] + n);
  }
  for (int i = 0; i < ny; i++)
    y[i] += h / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
}

static double energy(const gen_desc *d, const double *p, const double *y)
{
  double E[2];
  d->energy(y, y + d->nq, p, E);
  return E[0] + E[1];
}

static void pendulum(const char *src)
{
  static tg_model t;
  if (tg_load(&t, src, "pendulum") != 0) {
    tg_fail("pendulum: cannot load");
    return;
  }
  const gen_desc *d = t.d;
  const gm_body *b = &t.m.bodies[0];
  const double m = b->mass, g = t.m.sim.gravity;
  const double dd = hypot(b->com[0], b->com[1]), I = b->izz + m * dd * dd;
  if (d->nq != 1 || d->nroot != 1) {
    tg_fail("pendulum: expected one pin coordinate, got %d", d->nq);
    return;
  }
  /* M and bias: the COM hangs at angle atan2(com_x, -com_y) from straight down */
  const double off = atan2(b->com[0], -b->com[1]);
  for (int s = 0; s < 200; s++) {
    double q = tg_urand(-3, 3), qd = tg_urand(-5, 5), M, bias;
    d->mass(&q, t.p, &M);
    d->bias(&q, &qd, t.p, &bias);
    if (!tg_close(M, I, 1e-13, 0))
      tg_fail("pendulum: M = %.17g, I_pivot = %.17g", M, I);
    if (!tg_close(bias, m * g * dd * sin(q + off), 1e-12, 1e-13 * (1 + m * dd * qd * qd)))
      tg_fail("pendulum: bias %.17g vs m g d sin(q) = %.17g at q = %g", bias,
              m * g * dd * sin(q + off), q);
  }
  /* small-angle period from downward zero crossings (cubic Hermite) */
  const double A = 1e-3, h = 1e-3, T = 2 * TG_PI * sqrt(I / (m * g * dd));
  double y[2] = {A - off, 0}, yp[2], tc[3];
  int nc = 0;
  for (int s = 0; nc < 3 && s < 100000; s++) {
    memcpy(yp, y, sizeof y);
    rk4(d, t.p, y, h);
    double a0 = yp[0] + off, a1 = y[0] + off;
    if (a0 > 0 && a1 <= 0) {
      /* root of the Hermite cubic on [0, h] by bisection */
      double lo = 0, hi = 1;
      for (int it = 0; it < 60; it++) {
        double u = 0.5 * (lo + hi), u2 = u * u, u3 = u2 * u;
        double v = (2 * u3 - 3 * u2 + 1) * a0 + (u3 - 2 * u2 + u) * h * yp[1] +
                   (-2 * u3 + 3 * u2) * a1 + (u3 - u2) * h * y[1];
        if (v > 0)
          lo = u;
        else
          hi = u;
      }
      tc[nc++] = (s + 0.5 * (lo + hi)) * h;
    }
  }
  if (nc < 3) {
    tg_fail("pendulum: no oscillation found");
    return;
  }
  double Tm = 0.5 * (tc[2] - tc[0]);
  /* the finite amplitude lengthens the period by A^2/16 (about 6e-8) */
  printf("pendulum: small-angle period %.10f s, closed form 2 pi sqrt(I/(m g d)) = %.10f s "
         "(rel. diff %.1e)\n",
         Tm, T, fabs(Tm - T) / T);
  if (!tg_close(Tm, T, 1e-6, 0))
    tg_fail("pendulum: period %.10f vs closed form %.10f", Tm, T);

  /* energy of a large swing (2 rad), 6 s at h = 1e-4 */
  double z[2] = {2.0, 0.0};
  double E0 = energy(d, t.p, z), de = 0;
  for (int s = 0; s < 60000; s++) {
    rk4(d, t.p, z, 1e-4);
    double e = fabs(energy(d, t.p, z) - E0);
    if (e > de)
      de = e;
  }
  double scale = m * g * dd; /* energy range of the swing is about m g d */
  printf("pendulum: energy drift of a 2 rad swing over 6 s: %.2e relative to m g d\n",
         de / scale);
  if (!(de / scale <= 1e-10))
    tg_fail("pendulum: energy drift %.3e", de / scale);
}

static void driven(const char *src)
{
  static tg_model t;
  if (tg_load(&t, src, "driven_pendulum") != 0) {
    tg_fail("driven_pendulum: cannot load");
    return;
  }
  const gen_desc *d = t.d;
  const gm_body *b = &t.m.bodies[0];
  const double m = b->mass, g = t.m.sim.gravity, dd = hypot(b->com[0], b->com[1]);
  const double I = b->izz + m * dd * dd;
  /* natural frequency from the emitted code: w0^2 = (d bias / d q) / M at rest */
  double q0 = 0, qd0 = 0, M, bp, bm, hq = 1e-6;
  d->mass(&q0, t.p, &M);
  double qp = hq, qm = -hq;
  d->bias(&qp, &qd0, t.p, &bp);
  d->bias(&qm, &qd0, t.p, &bm);
  double w0 = sqrt((bp - bm) / (2 * hq) / M);
  printf("driven_pendulum: natural frequency %.4f rad/s (thesis Eq. 3.2: 2.711 rad/s)\n", w0);
  if (fabs(w0 - 2.711) > 1.5e-3)
    tg_fail("driven_pendulum: natural frequency %.5f, thesis 2.711", w0);

  /* inverse dynamics along theta = A cos(w t), thesis Eq. 3.3, A = 5 deg */
  const double A = 5 * TG_PI / 180, w = 1.05 * w0, Tend = 6.0;
  const int N = 60000;
  double work = 0, E0 = 0, E1 = 0;
  for (int s = 0; s <= N; s++) {
    double tt = Tend * s / N;
    double q = A * cos(w * tt), qd = -A * w * sin(w * tt), qdd = -A * w * w * cos(w * tt);
    double tau0 = 0, R;
    d->residual(&q, &qd, &qdd, t.p, &tau0, zero, &R); /* R = M qdd + bias: the torque needed */
    double ref = I * qdd + m * g * dd * sin(q);
    if (!tg_close(R, ref, 1e-12, 1e-12)) {
      tg_fail("driven_pendulum: torque %.17g vs I q'' + m g d sin q = %.17g", R, ref);
      return;
    }
    double wgt = (s == 0 || s == N) ? 1 : (s % 2 ? 4 : 2); /* Simpson */
    work += wgt * R * qd;
    if (s == 0 || s == N) {
      double y[2] = {q, qd};
      if (s)
        E1 = energy(d, t.p, y);
      else
        E0 = energy(d, t.p, y);
    }
  }
  work *= Tend / N / 3;
  printf("driven_pendulum: work of the driver over 6 s at 1.05 w0: %.9f J, energy change "
         "%.9f J\n", work, E1 - E0);
  if (!tg_close(work, E1 - E0, 1e-7, 1e-10))
    tg_fail("driven_pendulum: work %.12g vs energy change %.12g", work, E1 - E0);
}

static void double_pendulum(const char *src)
{
  static tg_model t;
  if (tg_load(&t, src, "double_pendulum") != 0) {
    tg_fail("double_pendulum: cannot load");
    return;
  }
  const gen_desc *d = t.d;
  if (d->nq != 2) {
    tg_fail("double_pendulum: expected 2 coordinates, got %d", d->nq);
    return;
  }
  const gm_body *b1 = &t.m.bodies[0], *b2 = &t.m.bodies[1];
  const double g = t.m.sim.gravity;
  const double m1 = b1->mass, m2 = b2->mass, I1 = b1->izz, I2 = b2->izz;
  /* the hand derivation assumes COMs and the elbow on the links' axes */
  if (b1->com[0] != 0 || b2->com[0] != 0 || b2->joint_pos[0] != 0) {
    tg_fail("double_pendulum: model is not the one the hand derivation assumes");
    return;
  }
  const double a1 = -b1->com[1], a2 = -b2->com[1], l1 = -b2->joint_pos[1];
  for (int s = 0; s < 500; s++) {
    double q[2] = {tg_urand(-3, 3), tg_urand(-3, 3)}, qd[2] = {tg_urand(-4, 4), tg_urand(-4, 4)};
    double M[4], bias[2];
    d->mass(q, t.p, M);
    d->bias(q, qd, t.p, bias);
    double c2 = cos(q[1]), s2 = sin(q[1]);
    double Mh[4];
    Mh[0] = I1 + m1 * a1 * a1 + I2 + m2 * (l1 * l1 + a2 * a2 + 2 * l1 * a2 * c2);
    Mh[1] = Mh[2] = I2 + m2 * (a2 * a2 + l1 * a2 * c2);
    Mh[3] = I2 + m2 * a2 * a2;
    double hh = m2 * l1 * a2 * s2;
    double bh[2];
    bh[0] = -hh * (2 * qd[0] * qd[1] + qd[1] * qd[1]) + (m1 * a1 + m2 * l1) * g * sin(q[0]) +
            m2 * a2 * g * sin(q[0] + q[1]);
    bh[1] = hh * qd[0] * qd[0] + m2 * a2 * g * sin(q[0] + q[1]);
    if (tg_compare("M vs hand-derived", "double_pendulum", M, Mh, 4, 2, 1e-12, 1e-13) ||
        tg_compare("bias vs hand-derived", "double_pendulum", bias, bh, 2, 0, 1e-12, 1e-12))
      return;
  }
  printf("double_pendulum: M and bias equal the hand-derived two-link equations at 500 "
         "states\n");
  double y[4] = {2.0, -1.0, 0.5, 3.0}, E0 = energy(d, t.p, y), de = 0;
  for (int s = 0; s < 20000; s++) {
    rk4(d, t.p, y, 1e-4);
    double e = fabs(energy(d, t.p, y) - E0);
    if (e > de)
      de = e;
  }
  double scale = (m1 * a1 + m2 * (l1 + a2)) * g;
  printf("double_pendulum: energy drift of a chaotic swing over 2 s: %.2e relative\n",
         de / scale);
  if (!(de / scale <= 1e-8))
    tg_fail("double_pendulum: energy drift %.3e", de / scale);
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: test_gen_pendulum SOURCE_DIR\n");
    return 2;
  }
  if (!gen_builtin_find_name("pendulum") || !gen_builtin_find_name("driven_pendulum") ||
      !gen_builtin_find_name("double_pendulum")) {
    fprintf(stderr, "the pendulum test models are not built in (tests/models missing?)\n");
    return TG_SKIP;
  }
  pendulum(argv[1]);
  driven(argv[1]);
  double_pendulum(argv[1]);
  if (tg_failures) {
    fprintf(stderr, "%d failure(s)\n", tg_failures);
    return 1;
  }
  return 0;
}
