/* rt_traj.h — joint trajectories as Fourier series (thesis Eq. 3.5, 3.6).
 *
 *   theta(t) = c0 + sum_{k=1..nh} [ a_k sin(k w t) + b_k cos(k w t) ],  w = 2 pi / period
 *
 * theta is in the thesis's joint-angle convention (hip + = extension, knee + =
 * flexion, ankle + = dorsiflexion, radians).  The model coordinate is
 *   q = sign * theta + offset
 * (model coordinates are CCW positive seen from the right: hip + = flexion,
 * knee + = extension, ankle + = dorsiflexion, so sign = -1, -1, +1).
 * See docs/trajectories.md.
 *
 * The opposite leg runs half a period behind, Eq. 3.6: the phase of harmonic k
 * is shifted by k*pi, which is the same function as theta(t + period/2).
 *
 * Plain read-only data; evaluation allocates nothing and touches no globals.
 */
#ifndef RT_TRAJ_H
#define RT_TRAJ_H

#define RT_TRAJ_MAX_HARMONICS 32

typedef struct rt_traj {
  int nh;                          /* harmonics, 0..RT_TRAJ_MAX_HARMONICS */
  double period;                   /* s, > 0 */
  double c0;                       /* rad, constant term */
  double a[RT_TRAJ_MAX_HARMONICS]; /* rad, a[k-1]: sin coefficient of harmonic k */
  double b[RT_TRAJ_MAX_HARMONICS]; /* rad, b[k-1]: cos coefficient of harmonic k */
  double sign;                     /* +1 or -1: theta -> model coordinate */
  double offset;                   /* rad, added after the sign */
} rt_traj;

/* Fill *tr with nh harmonics (c0, a[0..nh-1], b[0..nh-1]; a or b may be NULL
 * for zeros), sign +1, offset 0.  Returns 0, or -1 if nh is out of range or
 * period is not a positive finite number (then *tr is zeroed). */
int rt_traj_init(rt_traj *tr, int nh, double period, double c0, const double *a,
                 const double *b);

/* theta, dtheta/dt, d2theta/dt2 at time t (s): out[0] rad, out[1] rad/s,
 * out[2] rad/s^2.  Eq. 3.5. */
void rt_traj_eval(const rt_traj *tr, double t, double out[3]);

/* The same for the opposite leg, Eq. 3.6 (phase + k pi for harmonic k).
 * Equals rt_traj_eval(tr, t + period/2) up to rounding. */
void rt_traj_eval_opposite(const rt_traj *tr, double t, double out[3]);

/* Model coordinate q, dq/dt, d2q/dt2 (q = sign*theta + offset).
 * opposite = 0: this leg (Eq. 3.5); 1: the other leg (Eq. 3.6). */
void rt_traj_q(const rt_traj *tr, double t, int opposite, double q[3]);

/* Harmonic basis sin(k x), cos(k x), k = 1..nh, of one phase, shared by every
 * trajectory with the same period evaluated at the same time (one sin and cos
 * for all of them).  rt_traj_qv_basis gives q and dq/dt as rt_traj_q(tr, t, 0, q) does,
 * bit for bit, when tr->period == b->period and tr->nh <= b->nh. */
typedef struct rt_traj_basis {
  int nh;
  double period, w;
  double s[RT_TRAJ_MAX_HARMONICS], c[RT_TRAJ_MAX_HARMONICS];
} rt_traj_basis;

void rt_traj_basis_set(rt_traj_basis *b, double period, int nh, double t);
void rt_traj_qv_basis(const rt_traj *tr, const rt_traj_basis *b, double q[2]);

/* Both legs from one basis when the other leg runs half a period behind
 * (Eq. 3.6: its harmonic k is this leg's times (-1)^k): the even and odd
 * harmonics are summed apart, this leg's q = sign (c0 + even + odd) + offset,
 * the other's sign (c0 + even - odd) + offset, and the rates alike.  Equal to
 * rt_traj_qv_basis on b and on the half-period-shifted basis up to rounding
 * (the sums are grouped differently). */
void rt_traj_qv_basis_pair(const rt_traj *tr, const rt_traj_basis *b, double q[2],
                           double q_other[2]);

#endif
