/* rt_contact.c — point-to-plane foot contact (see rt_contact.h). */
#include "rt_contact.h"

#include <math.h>
#include <string.h>

rt_contact_params rt_contact_params_default(void)
{
  rt_contact_params p;
  p.k = 2.0e6;
  p.e = 2.2;
  p.cmax = 1500.0;
  p.dmax = 1.0e-3;
  p.mu = 0.4;
  p.v_slip = 0.1;
  p.floor_y = 0.0;
  p.n_smooth = 1.0;
  return p;
}

double rt_contact_step(double x, double x0, double h0, double x1, double h1, double *dh)
{
  if (!(x1 > x0)) {
    if (dh)
      *dh = 0.0;
    return x < x0 ? h0 : h1;
  }
  const double w = x1 - x0;
  const double s = (x - x0) / w;
  if (s <= 0.0) {
    if (dh)
      *dh = 0.0;
    return h0;
  }
  if (s >= 1.0) {
    if (dh)
      *dh = 0.0;
    return h1;
  }
  if (dh)
    *dh = (h1 - h0) * 6.0 * s * (1.0 - s) / w;
  return h0 + (h1 - h0) * s * s * (3.0 - 2.0 * s);
}

/* C1 "never negative" limit: 0 for x <= 0, x for x >= d, and the cubic
 * 2x^2/d - x^3/d^2 between (value and slope match at both ends; 0 <= f <= x,
 * monotone).  d <= 0: the plain max. */
static double smax0(double x, double d, double *df)
{
  if (x <= 0.0) {
    *df = 0.0;
    return 0.0;
  }
  if (!(d > 0.0) || x >= d) {
    *df = 1.0;
    return x;
  }
  const double u = x / d;
  *df = u * (4.0 - 3.0 * u);
  return x * u * (2.0 - u);
}

void rt_contact_point(const rt_contact_params *p, double px, double py, double vx, double vy,
                      rt_contact_force *out)
{
  (void)px; /* flat floor: nothing depends on the horizontal position */
  memset(out, 0, sizeof *out);
  const double y = p->floor_y - py;
  const double yd = -vy;
  out->depth = y;
  if (!(y > 0.0))
    return; /* no contact (also for NaN input, which leaves the force zero) */

  /* Spring k y^e: y > 0 here, so pow never sees a negative base; y^(e-1) is
   * computed once and reused for the value and the slope. */
  const double ye1 = pow(y, p->e - 1.0);
  const double fs = p->k * ye1 * y;
  const double dfs = p->k * p->e * ye1;
  /* Damping coefficient ramps 0 -> cmax over 0 <= y <= dmax. */
  double dc;
  const double c = rt_contact_step(y, 0.0, 0.0, p->dmax, p->cmax, &dc);
  const double nraw = fs + c * yd;
  const double dn_dy = dfs + dc * yd;
  const double dn_dyd = c;
  double dlim;
  const double n = smax0(nraw, p->n_smooth, &dlim);
  out->n_raw = nraw;

  /* Fy = N(y(py), yd(vy)); dy/dpy = -1, dyd/dvy = -1. */
  out->fy = n;
  out->dfdp[1][1] = -dlim * dn_dy;
  out->dfdv[1][1] = -dlim * dn_dyd;

  /* Fx = -mu N g(vx). */
  double dg = 0.0, g;
  if (p->v_slip > 0.0)
    g = rt_contact_step(vx, -p->v_slip, -1.0, p->v_slip, 1.0, &dg);
  else
    g = (vx > 0.0) - (vx < 0.0); /* plain sgn, Eq. 4.2 as printed */
  out->fx = -p->mu * n * g;
  out->dfdp[0][1] = -p->mu * g * out->dfdp[1][1];
  out->dfdv[0][1] = -p->mu * g * out->dfdv[1][1];
  out->dfdv[0][0] = -p->mu * n * dg;
}
