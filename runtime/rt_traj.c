/* rt_traj.c — Fourier-series joint trajectories (see rt_traj.h). */
#include "rt_traj.h"

#include <math.h>
#include <string.h>

#include "gen_math.h" /* the trigonometry of the generated code */

#define RT_TRAJ_PI 3.14159265358979323846

int rt_traj_init(rt_traj *tr, int nh, double period, double c0, const double *a,
                 const double *b)
{
  memset(tr, 0, sizeof *tr);
  if (nh < 0 || nh > RT_TRAJ_MAX_HARMONICS || !(period > 0.0) || !isfinite(period))
    return -1;
  tr->nh = nh;
  tr->period = period;
  tr->c0 = c0;
  for (int k = 0; k < nh; k++) {
    tr->a[k] = a ? a[k] : 0.0;
    tr->b[k] = b ? b[k] : 0.0;
  }
  tr->sign = 1.0;
  tr->offset = 0.0;
  return 0;
}

/* Shared evaluation; alt = 1 multiplies harmonic k by (-1)^k, which is exactly
 * the k*pi phase shift of Eq. 3.6 (sin(x + k pi) = (-1)^k sin x, same for cos). */
static void eval(const rt_traj *tr, double t, int alt, double out[3])
{
  const double w = 2.0 * RT_TRAJ_PI / tr->period;
  /* Reduce the phase to [0, 2 pi) first so large t keeps its accuracy
     (u - floor(u) is exact, as fmod(u, 1) is). */
  const double u = t / tr->period;
  double ph = u - floor(u);
  const double x = 2.0 * RT_TRAJ_PI * ph;
  const double s1 = gen_sin(x), c1 = gen_cos(x);
  double th = tr->c0, d1 = 0.0, d2 = 0.0;
  double sk = 0.0, ck = 1.0; /* sin(k x), cos(k x), advanced by rotation */
  double sgn = 1.0;
  for (int k = 1; k <= tr->nh; k++) {
    const double sn = sk * c1 + ck * s1;
    const double cn = ck * c1 - sk * s1;
    sk = sn;
    ck = cn;
    if (alt)
      sgn = -sgn;
    const double a = sgn * tr->a[k - 1], b = sgn * tr->b[k - 1];
    const double kw = k * w;
    th += a * sk + b * ck;
    d1 += kw * (a * ck - b * sk);
    d2 -= kw * kw * (a * sk + b * ck);
  }
  out[0] = th;
  out[1] = d1;
  out[2] = d2;
}

void rt_traj_basis_set(rt_traj_basis *b, double period, int nh, double t)
{
  b->nh = nh < 0 ? 0 : nh > RT_TRAJ_MAX_HARMONICS ? RT_TRAJ_MAX_HARMONICS : nh;
  b->period = period;
  b->w = 2.0 * RT_TRAJ_PI / period;
  /* the same phase reduction and rotation recurrence as eval() */
  const double u = t / period;
  double ph = u - floor(u);
  const double x = 2.0 * RT_TRAJ_PI * ph;
  const double s1 = gen_sin(x), c1 = gen_cos(x);
  double sk = 0.0, ck = 1.0;
  for (int k = 0; k < b->nh; k++) {
    const double sn = sk * c1 + ck * s1;
    const double cn = ck * c1 - sk * s1;
    sk = sn;
    ck = cn;
    b->s[k] = sk;
    b->c[k] = ck;
  }
}

void rt_traj_qv_basis(const rt_traj *tr, const rt_traj_basis *b, double q[2])
{
  const double w = b->w;
  double th = tr->c0, d1 = 0.0;
  const int nh = tr->nh < b->nh ? tr->nh : b->nh;
  for (int k = 1; k <= nh; k++) {
    const double sk = b->s[k - 1], ck = b->c[k - 1];
    const double a = tr->a[k - 1], bb = tr->b[k - 1];
    th += a * sk + bb * ck;
    d1 += k * w * (a * ck - bb * sk);
  }
  q[0] = tr->sign * th + tr->offset;
  q[1] = tr->sign * d1;
}

void rt_traj_qv_basis_pair(const rt_traj *tr, const rt_traj_basis *b, double q[2],
                           double q_other[2])
{
  const double w = b->w;
  double te = 0.0, to = 0.0, de = 0.0, d_o = 0.0;
  const int nh = tr->nh < b->nh ? tr->nh : b->nh;
  for (int k = 1; k <= nh; k++) {
    const double sk = b->s[k - 1], ck = b->c[k - 1];
    const double a = tr->a[k - 1], bb = tr->b[k - 1];
    const double th = a * sk + bb * ck, d1 = k * w * (a * ck - bb * sk);
    if (k & 1) {
      to += th;
      d_o += d1;
    } else {
      te += th;
      de += d1;
    }
  }
  q[0] = tr->sign * (tr->c0 + (te + to)) + tr->offset;
  q[1] = tr->sign * (de + d_o);
  q_other[0] = tr->sign * (tr->c0 + (te - to)) + tr->offset;
  q_other[1] = tr->sign * (de - d_o);
}

void rt_traj_eval(const rt_traj *tr, double t, double out[3])
{
  eval(tr, t, 0, out);
}

void rt_traj_eval_opposite(const rt_traj *tr, double t, double out[3])
{
  eval(tr, t, 1, out);
}

void rt_traj_q(const rt_traj *tr, double t, int opposite, double q[3])
{
  double th[3];
  eval(tr, t, opposite ? 1 : 0, th);
  q[0] = tr->sign * th[0] + tr->offset;
  q[1] = tr->sign * th[1];
  q[2] = tr->sign * th[2];
}
