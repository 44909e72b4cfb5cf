/* test_traj.c — Fourier joint trajectories (runtime/rt_traj.c).
 * Oracles: central finite differences, periodicity, the two forms of the
 * opposite-leg trajectory (Eq. 3.6 phase k pi vs a half-period time shift),
 * and direct evaluation of Eq. 3.5 term by term with sin/cos; the shared
 * harmonic basis against the single-trajectory evaluation. */
#include <math.h>
#include <stdio.h>

#include "rt_traj.h"
#include "test_check.h"

#define PI 3.14159265358979323846

/* Thesis Table A.2, hip column (any realistic coefficients will do here). */
static const double hip_a[5] = {0.1175, 0.0035, -0.0356, 0.0017, 0.0045};
static const double hip_b[5] = {-0.1851, 0.0679, 0.0153, 0.0027, 0.0114};

/* Eq. 3.5 / 3.6 written out literally. */
static double direct(const rt_traj *tr, double t, int opposite)
{
  double th = tr->c0;
  for (int k = 1; k <= tr->nh; k++) {
    const double x = 2 * PI * k * t / tr->period + (opposite ? k * PI : 0.0);
    th += tr->a[k - 1] * sin(x) + tr->b[k - 1] * cos(x);
  }
  return th;
}

static void test_against_direct(const rt_traj *tr, const char *name)
{
  double worst = 0.0;
  for (int i = -50; i <= 250; i++) {
    const double t = i * tr->period / 97.0;
    for (int opp = 0; opp < 2; opp++) {
      double th[3];
      if (opp)
        rt_traj_eval_opposite(tr, t, th);
      else
        rt_traj_eval(tr, t, th);
      const double d = fabs(th[0] - direct(tr, t, opp));
      if (d > worst)
        worst = d;
    }
  }
  printf("%s: Eq. 3.5/3.6 term by term: largest difference %.2e rad\n", name, worst);
  CHECK(worst < 1e-13, "%s: differs from the direct sum by %g", name, worst);
}

static void test_fd(const rt_traj *tr, const char *name)
{
  double worst1 = 0.0, worst2 = 0.0;
  const double h = 2e-7 * tr->period; /* truncation ~ (h k w)^2/6 stays below 1e-8 at k = 32 */
  for (int i = 0; i < 40; i++) {
    const double t = -0.3 + i * 0.0517;
    for (int opp = 0; opp < 2; opp++) {
      double th[3], p[3], m[3];
      void (*ev)(const rt_traj *, double, double *) = opp ? rt_traj_eval_opposite : rt_traj_eval;
      ev(tr, t, th);
      ev(tr, t + h, p);
      ev(tr, t - h, m);
      const double d1 = (p[0] - m[0]) / (2 * h);
      const double d2 = (p[1] - m[1]) / (2 * h);
      /* scale: |dtheta| ~ sum k w |coef| */
      const double r1 = fabs(d1 - th[1]) / (fabs(th[1]) + 1.0);
      const double r2 = fabs(d2 - th[2]) / (fabs(th[2]) + 10.0);
      if (r1 > worst1)
        worst1 = r1;
      if (r2 > worst2)
        worst2 = r2;
    }
  }
  printf("%s: finite differences: velocity %.1e, acceleration %.1e (relative)\n", name, worst1,
         worst2);
  CHECK(worst1 < 1e-7 && worst2 < 1e-7, "%s: derivatives disagree with differences", name);
}

static void test_periodic_and_opposite(const rt_traj *tr, const char *name)
{
  double wp = 0.0, wo = 0.0;
  for (int i = 0; i < 100; i++) {
    const double t = -1.0 + i * 0.0311;
    double a[3], b[3], c[3], o[3];
    rt_traj_eval(tr, t, a);
    rt_traj_eval(tr, t + 3 * tr->period, b);
    rt_traj_eval(tr, t + 0.5 * tr->period, c);
    rt_traj_eval_opposite(tr, t, o);
    for (int j = 0; j < 3; j++) {
      const double sc = (j == 0) ? 1.0 : (j == 1 ? 10.0 : 100.0);
      if (fabs(a[j] - b[j]) / sc > wp)
        wp = fabs(a[j] - b[j]) / sc;
      if (fabs(c[j] - o[j]) / sc > wo)
        wo = fabs(c[j] - o[j]) / sc;
    }
    /* Eq. 3.6 "half a period behind": the other leg at t is this leg at t - T/2 */
    double back[3];
    rt_traj_eval(tr, t - 0.5 * tr->period, back);
    if (fabs(back[0] - o[0]) > wo)
      wo = fabs(back[0] - o[0]);
  }
  printf("%s: periodicity %.1e, Eq. 3.6 (phase k pi) vs t + T/2: %.1e\n", name, wp, wo);
  CHECK(wp < 1e-12, "%s: not periodic (%g)", name, wp);
  CHECK(wo < 1e-12, "%s: Eq. 3.6 and the half-period shift disagree (%g)", name, wo);
}

static void test_model_map(void)
{
  rt_traj tr;
  rt_traj_init(&tr, 5, 0.987, -0.1256, hip_a, hip_b);
  tr.sign = -1.0;
  tr.offset = 0.25;
  for (int i = 0; i < 10; i++) {
    const double t = 0.1 * i;
    double th[3], q[3], thq[3], qo[3];
    rt_traj_eval(&tr, t, th);
    rt_traj_q(&tr, t, 0, q);
    CHECK(fabs(q[0] - (-th[0] + 0.25)) < 1e-15 && q[1] == -th[1] && q[2] == -th[2],
          "q = sign theta + offset at t %g", t);
    rt_traj_eval_opposite(&tr, t, thq);
    rt_traj_q(&tr, t, 1, qo);
    CHECK(fabs(qo[0] - (-thq[0] + 0.25)) < 1e-15 && qo[1] == -thq[1], "opposite q at t %g", t);
  }
  /* init rejects bad input */
  CHECK(rt_traj_init(&tr, -1, 1.0, 0, NULL, NULL) != 0, "nh -1 accepted");
  CHECK(rt_traj_init(&tr, RT_TRAJ_MAX_HARMONICS + 1, 1.0, 0, NULL, NULL) != 0, "nh too big");
  CHECK(rt_traj_init(&tr, 2, 0.0, 0, NULL, NULL) != 0, "period 0 accepted");
  CHECK(rt_traj_init(&tr, 2, NAN, 0, NULL, NULL) != 0, "period NaN accepted");
  CHECK(rt_traj_init(&tr, 0, 1.0, 0.3, NULL, NULL) == 0, "constant trajectory rejected");
  double th[3];
  rt_traj_eval(&tr, 0.7, th);
  CHECK(th[0] == 0.3 && th[1] == 0.0 && th[2] == 0.0, "constant trajectory");
}

/* A shared basis (one sin/cos for several trajectories) against rt_traj_q:
   the same angles and rates bit for bit, for trajectories with fewer harmonics than
   the basis too, and at large and negative times. */
static void test_basis(const rt_traj *many, const rt_traj *hip)
{
  int diff = 0;
  for (int i = -50; i <= 400; i++) {
    const double t = 0.0371 * i;
    rt_traj_basis b;
    rt_traj_basis_set(&b, many->period, many->nh, t);
    double q1[3], v2[2];
    rt_traj_q(many, t, 0, q1);
    rt_traj_qv_basis(many, &b, v2);
    diff += q1[0] != v2[0] || q1[1] != v2[1];
    rt_traj h5 = *hip;
    h5.period = many->period; /* 5 harmonics on the 32-harmonic basis */
    h5.sign = -1.0;
    h5.offset = 0.1;
    rt_traj_q(&h5, t, 0, q1);
    rt_traj_qv_basis(&h5, &b, v2);
    diff += q1[0] != v2[0] || q1[1] != v2[1];
  }
  CHECK(diff == 0, "shared basis differs from rt_traj_q at %d of 902 points", diff);
  /* both legs from one basis (Eq. 3.6): this leg as rt_traj_qv_basis on b, the
     other as rt_traj_q half a period later, up to rounding */
  double worst = 0.0;
  for (int i = -50; i <= 400; i++) {
    const double t = 0.0371 * i;
    rt_traj h5 = *hip;
    h5.sign = -1.0;
    h5.offset = 0.1;
    rt_traj_basis b;
    rt_traj_basis_set(&b, h5.period, h5.nh, t);
    double qa[2], qb[2], q1[2], q2[3];
    rt_traj_qv_basis_pair(&h5, &b, qa, qb);
    rt_traj_qv_basis(&h5, &b, q1);
    rt_traj_q(&h5, t + 0.5 * h5.period, 0, q2);
    const double e = fmax(fmax(fabs(qa[0] - q1[0]), fabs(qa[1] - q1[1]) / 10.0),
                          fmax(fabs(qb[0] - q2[0]), fabs(qb[1] - q2[1]) / 10.0));
    worst = fmax(worst, e);
  }
  CHECK(worst < 1e-14, "both-legs basis: worst difference %.3g (rad, rad/s / 10)", worst);
  /* not a copy of one leg: the two legs differ half a period apart */
  {
    rt_traj_basis b;
    rt_traj_basis_set(&b, hip->period, hip->nh, 0.3);
    double qa[2], qb[2];
    rt_traj_qv_basis_pair(hip, &b, qa, qb);
    CHECK(fabs(qa[0] - qb[0]) > 1e-3, "both-legs basis: the legs agree (%g, %g)", qa[0], qb[0]);
  }
}

int main(void)
{
  rt_traj hip;
  rt_traj_init(&hip, 5, 0.987, -0.1256, hip_a, hip_b);
  test_against_direct(&hip, "Table A.2 hip");
  test_fd(&hip, "Table A.2 hip");
  test_periodic_and_opposite(&hip, "Table A.2 hip");

  /* Many harmonics, pseudo-random coefficients, another period. */
  rt_traj many;
  double a[RT_TRAJ_MAX_HARMONICS], b[RT_TRAJ_MAX_HARMONICS];
  unsigned s = 12345u;
  for (int k = 0; k < RT_TRAJ_MAX_HARMONICS; k++) {
    s = s * 1103515245u + 12345u;
    a[k] = ((int)((s >> 8) % 2001u) - 1000) * 1e-4 / (k + 1);
    s = s * 1103515245u + 12345u;
    b[k] = ((int)((s >> 8) % 2001u) - 1000) * 1e-4 / (k + 1);
  }
  rt_traj_init(&many, RT_TRAJ_MAX_HARMONICS, 1.3, 0.2, a, b);
  test_against_direct(&many, "32 harmonics");
  test_fd(&many, "32 harmonics");
  test_periodic_and_opposite(&many, "32 harmonics");

  test_model_map();
  test_basis(&many, &hip);
  if (failures) {
    printf("%d check(s) failed\n", failures);
    return 1;
  }
  printf("all trajectory checks passed\n");
  return 0;
}
