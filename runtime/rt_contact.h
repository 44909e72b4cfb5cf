/* rt_contact.h — point-to-plane foot contact, thesis Eq. 4.1 and 4.2.
 *
 * One contact point (px, py) moving at (vx, vy) against a flat floor y = floor_y
 * (world frame: x forward, y up, SI units).  With penetration y = floor_y - py
 * and penetration rate yd = -vy:
 *
 *   Nraw = k y^e + STEP(y, 0, 0, dmax, cmax) yd        for y > 0, else 0
 *   N    = smax(Nraw)          never pulling: max(Nraw, 0), C1-blended over
 *                              [0, n_smooth] (n_smooth = 0: the plain max)
 *   Fy   = N
 *   Fx   = -mu N STEP(vx, -v_slip, -1, v_slip, +1)   Coulomb friction opposing
 *                              sliding, smoothed over |vx| < v_slip
 *
 * STEP is ADAMS's cubic step h0 + (h1-h0) s^2 (3 - 2 s), s = (x-x0)/(x1-x0)
 * clamped to [0, 1]: C1, exactly h0 / h1 outside [x0, x1].  The smoothing
 * choices are discussed in docs/trajectories.md ("Contact law").
 *
 * The force is the floor's force ON the foot point.  Analytic partial
 * derivatives with respect to the point's position and velocity come with it
 * for the stepper's Newton matrix.  Pure function of its arguments: no state,
 * no allocation, never NaN for finite input (no pow of a negative number).
 */
#ifndef RT_CONTACT_H
#define RT_CONTACT_H

typedef struct rt_contact_params {
  double k;         /* N/m^e, spring coefficient (thesis Table 4.1: 2e6) */
  double e;         /* spring exponent, >= 1 (2.2); e > 1 makes N C1 at y = 0 */
  double cmax;      /* N s/m, maximum damping coefficient (1500) */
  double dmax;      /* m, penetration at full damping (1e-3); <= 0: cmax at once */
  double mu;        /* friction coefficient (0.4) */
  double v_slip;    /* m/s, friction transition velocity; <= 0: discontinuous sgn */
  double floor_y;   /* m, floor height */
  double n_smooth;  /* N, width of the C1 blend of max(Nraw, 0); 0: plain max */
} rt_contact_params;

typedef struct rt_contact_force {
  double fx, fy;        /* N, force on the point */
  double dfdp[2][2];    /* N/m,   dfdp[i][j] = dF_i/dp_j, i, j: 0 = x, 1 = y */
  double dfdv[2][2];    /* N s/m, dfdv[i][j] = dF_i/dv_j */
  double depth;         /* m, penetration y = floor_y - py (<= 0: no contact) */
  double n_raw;         /* N, spring + damper before the no-pull limit */
} rt_contact_force;

/* Thesis Table 4.1 values (SI); v_slip = 0.1 m/s (as models/normal.yaml),
 * n_smooth = 1 N and floor_y = 0 are this module's choices. */
rt_contact_params rt_contact_params_default(void);

/* ADAMS STEP(x, x0, h0, x1, h1) and, when dh is not NULL, its derivative in x.
 * x1 <= x0 gives a jump at x0 (h0 below, h1 from x0 on) with derivative 0. */
double rt_contact_step(double x, double x0, double h0, double x1, double h1, double *dh);

/* Force on one contact point and its derivatives (see the header comment). */
void rt_contact_point(const rt_contact_params *p, double px, double py, double vx, double vy,
                      rt_contact_force *out);

#endif
