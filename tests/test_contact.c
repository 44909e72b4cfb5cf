/* test_contact.c — point-to-plane contact law (runtime/rt_contact.c).
 * Oracles: central finite differences, the closed-form static sinking
 * (W/k)^(1/e), energy balance of a mass on the contact integrated with RK4,
 * and the elastic limit (no damping: restitution 1). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rt_contact.h"
#include "test_check.h"

static const double G = 9.81;

/* ---- derivatives vs central differences ---------------------------------- */

static void fd_case(const char *name, const rt_contact_params *p, double px, double py,
                    double vx, double vy)
{
  rt_contact_force f;
  rt_contact_point(p, px, py, vx, vy, &f);
  const double x0[4] = {px, py, vx, vy};
  double worst = 0.0;
  for (int j = 0; j < 4; j++) {
    /* Steps small against every smoothing band the point is inside. */
    const double h = (j < 2) ? 1e-9 : 1e-8;
    double xp[4], xm[4];
    memcpy(xp, x0, sizeof xp);
    memcpy(xm, x0, sizeof xm);
    xp[j] += h;
    xm[j] -= h;
    rt_contact_force fp, fm;
    rt_contact_point(p, xp[0], xp[1], xp[2], xp[3], &fp);
    rt_contact_point(p, xm[0], xm[1], xm[2], xm[3], &fm);
    const double fd[2] = {(fp.fx - fm.fx) / (2 * h), (fp.fy - fm.fy) / (2 * h)};
    for (int i = 0; i < 2; i++) {
      const double an = (j < 2) ? f.dfdp[i][j] : f.dfdv[i][j - 2];
      const double scale = fabs(an) + fabs(fd[i]) + 1e-3 * ((j < 2) ? 1e4 : 1.0);
      const double rel = fabs(an - fd[i]) / scale;
      if (rel > worst)
        worst = rel;
      CHECK(rel < 2e-5, "%s: dF%c/d%s analytic %.9g, finite difference %.9g", name,
            i ? 'y' : 'x', (const char *[]){"px", "py", "vx", "vy"}[j], an, fd[i]);
    }
  }
  printf("derivatives %-28s depth %9.2e m  Nraw %10.4f N  Fx %10.4f  Fy %10.4f  "
         "worst rel. diff %.1e\n",
         name, f.depth, f.n_raw, f.fx, f.fy, worst);
}

static void test_derivatives(void)
{
  rt_contact_params p = rt_contact_params_default();
  p.floor_y = 0.013; /* a floor away from 0 catches sign slips in y = floor - py */
  const double fl = p.floor_y;
  fd_case("just touching", &p, 0.1, fl - 2e-5, 0.2, -0.3);
  fd_case("mid damping ramp", &p, 0.0, fl - 0.4e-3, 0.3, -0.2);
  fd_case("mid ramp, slow slip", &p, 0.0, fl - 0.6e-3, -0.004, -0.05);
  fd_case("deep, withdrawing", &p, 0.0, fl - 0.02, 0.04, 0.1);
  fd_case("deep, sliding forward", &p, 2.0, fl - 0.02, 0.5, -0.1);
  fd_case("deep, sliding backward", &p, -1.0, fl - 0.015, -0.8, -0.2);
  fd_case("near zero slip", &p, 0.0, fl - 0.01, 0.003, 0.0);
  fd_case("near zero slip, negative", &p, 0.0, fl - 0.01, -0.0071, -0.01);
  /* Nraw = 79.6 N - 1500 N s/m * 0.0525 m/s = 0.85 N: inside the no-pull blend */
  fd_case("no-pull blend", &p, 0.0, fl - 0.01, 0.02, 0.0525);
  fd_case("pulling cut off", &p, 0.0, fl - 0.01, 0.02, 0.2);
  fd_case("out of contact", &p, 0.0, fl + 0.01, 0.02, -0.2);
  rt_contact_params hard = p;
  hard.n_smooth = 0.0;
  fd_case("plain max, deep", &hard, 0.0, fl - 0.01, 0.5, -0.1);
}

/* ---- never pulls, friction bounded, opposes sliding ----------------------- */

static void test_never_pulls(void)
{
  rt_contact_params p = rt_contact_params_default();
  int n = 0;
  for (int iy = 0; iy <= 200; iy++) {
    const double y = -1e-3 + 0.05 * iy / 200.0;
    for (int iv = 0; iv <= 100; iv++) {
      const double vy = -5.0 + 10.0 * iv / 100.0;
      for (int ix = 0; ix <= 10; ix++) {
        const double vx = -1.0 + 0.2 * ix;
        rt_contact_force f;
        rt_contact_point(&p, 0.0, -y, vx, vy, &f);
        n++;
        CHECK(isfinite(f.fx) && isfinite(f.fy), "non-finite force at y %g vy %g", y, vy);
        CHECK(f.fy >= 0.0, "pulling force %g at y %g vy %g", f.fy, y, vy);
        CHECK(fabs(f.fx) <= p.mu * f.fy * (1 + 1e-15), "friction above mu N at y %g", y);
        CHECK(f.fx * vx <= 0.0, "friction does not oppose sliding at vx %g", vx);
        if (y <= 0.0)
          CHECK(f.fx == 0.0 && f.fy == 0.0, "force out of contact at y %g", y);
        if (fabs(vx) >= p.v_slip && f.fy > 0)
          CHECK(fabs(fabs(f.fx) - p.mu * f.fy) <= 1e-12 * f.fy,
                "not Coulomb outside the slip band");
      }
    }
  }
  /* Exactly at y = 0 and with pow's worst inputs. */
  rt_contact_force f;
  rt_contact_point(&p, 0.0, 0.0, 0.0, -1.0, &f);
  CHECK(f.fy == 0.0 && f.dfdp[1][1] == 0.0 && f.dfdv[1][1] == 0.0, "force at y = 0");
  rt_contact_point(&p, 0.0, -1e-300, 0.0, -1.0, &f);
  CHECK(isfinite(f.fy) && isfinite(f.dfdp[1][1]), "NaN at y = 1e-300");
  printf("never pulls: %d states checked\n", n);
}

/* ---- continuity (C0 and C1) across y = 0, y = dmax, vx = 0 ---------------- */

static void test_continuity(void)
{
  rt_contact_params p = rt_contact_params_default();
  const double eps = 1e-12;
  rt_contact_force a, b;
  /* y = 0, penetrating at 1 m/s: force and slopes go to zero from inside. */
  rt_contact_point(&p, 0.0, +eps, 0.3, -1.0, &a);
  rt_contact_point(&p, 0.0, -eps, 0.3, -1.0, &b);
  CHECK(fabs(a.fy - b.fy) < 1e-9 && fabs(a.fx - b.fx) < 1e-9, "jump at y = 0: %g", b.fy);
  CHECK(fabs(b.dfdp[1][1]) < 1e-3 && fabs(b.dfdv[1][1]) < 1e-3,
        "slope jump at y = 0: %g %g", b.dfdp[1][1], b.dfdv[1][1]);
  /* y = dmax */
  const double d = p.dmax;
  rt_contact_point(&p, 0.0, -(d - eps), 0.3, -1.0, &a);
  rt_contact_point(&p, 0.0, -(d + eps), 0.3, -1.0, &b);
  CHECK(fabs(a.fy - b.fy) < 1e-6, "jump at y = dmax: %g vs %g", a.fy, b.fy);
  CHECK(fabs(a.dfdp[1][1] - b.dfdp[1][1]) < 1e-3 * fabs(b.dfdp[1][1]) + 1e-3,
        "slope jump at y = dmax: %g vs %g", a.dfdp[1][1], b.dfdp[1][1]);
  printf("continuity at y = dmax: Fy %.9g | %.9g N, dFy/dpy %.6g | %.6g N/m\n", a.fy, b.fy,
         a.dfdp[1][1], b.dfdp[1][1]);
  /* vx = 0 and vx = +-v_slip */
  const double vs[3] = {0.0, p.v_slip, -p.v_slip};
  for (int i = 0; i < 3; i++) {
    rt_contact_point(&p, 0.0, -0.01, vs[i] - eps, 0.0, &a);
    rt_contact_point(&p, 0.0, -0.01, vs[i] + eps, 0.0, &b);
    CHECK(fabs(a.fx - b.fx) < 1e-6, "friction jump at vx = %g", vs[i]);
    CHECK(fabs(a.dfdv[0][0] - b.dfdv[0][0]) < 1e-3 * fabs(a.dfdv[0][0]) + 1e-3,
          "friction slope jump at vx = %g: %g vs %g", vs[i], a.dfdv[0][0], b.dfdv[0][0]);
  }
  /* the no-pull blend: Nraw through 0 and n_smooth.  At y = 0.01 the spring is
   * k 0.01^2.2; choose vy so that Nraw crosses each edge. */
  const double fs = p.k * pow(0.01, p.e);
  const double edges[2] = {0.0, p.n_smooth};
  for (int i = 0; i < 2; i++) {
    const double vy = (fs - edges[i]) / p.cmax;
    const double dv = 1e-12;
    rt_contact_point(&p, 0.0, -0.01, 0.0, vy - dv, &a);
    rt_contact_point(&p, 0.0, -0.01, 0.0, vy + dv, &b);
    CHECK(fabs(a.fy - b.fy) < 1e-6, "jump at Nraw = %g", edges[i]);
    CHECK(fabs(a.dfdv[1][1] - b.dfdv[1][1]) < 1e-3 * p.cmax,
          "slope jump at Nraw = %g: %g vs %g", edges[i], a.dfdv[1][1], b.dfdv[1][1]);
  }
}

/* ---- static sinking vs closed form ---------------------------------------- */

static void test_static(void)
{
  rt_contact_params p = rt_contact_params_default();
  const double masses[2] = {0.5 * 75.0, 75.0};
  for (int i = 0; i < 2; i++) {
    const double W = masses[i] * G;
    /* Newton on Fy(py) = W with the contact's own derivative. */
    double py = -1e-3;
    for (int it = 0; it < 100; it++) {
      rt_contact_force f;
      rt_contact_point(&p, 0.0, py, 0.0, 0.0, &f);
      const double r = f.fy - W;
      double step = -r / f.dfdp[1][1];
      if (py + step > 0.0)
        step = -0.5 * py; /* stay in contact */
      py += step;
      if (fabs(step) < 1e-15)
        break;
    }
    const double y_closed = pow(W / p.k, 1.0 / p.e);
    printf("static: W = %.2f N (%.1f kg) on one point, k = %.3g N/m^%.1f: sinking %.6f m "
           "(closed form (W/k)^(1/e) = %.6f m)\n",
           W, masses[i], p.k, p.e, -py, y_closed);
    CHECK(fabs(-py - y_closed) < 1e-12, "static depth %.12g vs %.12g", -py, y_closed);
  }
}

/* ---- a mass on the contact, RK4 ------------------------------------------- */

typedef struct {
  const rt_contact_params *p;
  double m, g;
} mass_sys;

/* State: py, vy, Wspring, where Wspring = integral of f(k y^e) dy, the energy
 * stored in the (blended) spring; E = m v^2/2 + m g py + Wspring. */
static void rhs(const mass_sys *s, const double x[3], double dx[3])
{
  rt_contact_force f, fs;
  rt_contact_point(s->p, 0.0, x[0], 0.0, x[1], &f);
  rt_contact_point(s->p, 0.0, x[0], 0.0, 0.0, &fs); /* spring part alone */
  dx[0] = x[1];
  dx[1] = f.fy / s->m - s->g;
  dx[2] = -fs.fy * x[1]; /* d/dt of the stored energy: f(k y^e) * dy/dt, dy/dt = -vy */
}

static void rk4(const mass_sys *s, double x[3], double dt)
{
  double k1[3], k2[3], k3[3], k4[3], t[3];
  rhs(s, x, k1);
  for (int i = 0; i < 3; i++)
    t[i] = x[i] + 0.5 * dt * k1[i];
  rhs(s, t, k2);
  for (int i = 0; i < 3; i++)
    t[i] = x[i] + 0.5 * dt * k2[i];
  rhs(s, t, k3);
  for (int i = 0; i < 3; i++)
    t[i] = x[i] + dt * k3[i];
  rhs(s, t, k4);
  for (int i = 0; i < 3; i++)
    x[i] += dt / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
}

static double energy(const mass_sys *s, const double x[3])
{
  return 0.5 * s->m * x[1] * x[1] + s->m * s->g * x[0] + x[2];
}

/* Impact at v_in (no gravity): returns the restitution v_out / v_in and the
 * largest energy increase over one step seen (should be rounding-sized). */
static double impact(const rt_contact_params *p, double m, double v_in, double *worst_gain,
                     double *loss)
{
  mass_sys s = {p, m, 0.0};
  double x[3] = {1e-4, -v_in, 0.0};
  const double dt = 2e-6;
  const double e0 = energy(&s, x);
  double e = e0;
  *worst_gain = 0.0;
  int entered = 0;
  for (long it = 0; it < 5000000; it++) {
    rk4(&s, x, dt);
    const double en = energy(&s, x);
    if (en - e > *worst_gain)
      *worst_gain = en - e;
    e = en;
    if (x[0] < 0.0)
      entered = 1;
    if (entered && x[0] > 1e-4)
      break;
  }
  *loss = e0 - e;
  return x[1] / v_in;
}

static void test_mass(void)
{
  rt_contact_params p = rt_contact_params_default();
  const double m = 37.5;
  /* Elastic limit: no damping, restitution 1 (energy conserved by the law). */
  rt_contact_params el = p;
  el.cmax = 0.0;
  double gain, loss;
  double cor = impact(&el, m, 1.0, &gain, &loss);
  printf("impact, no damping, 1 m/s: restitution %.8f, energy change %.3e J\n", cor, -loss);
  CHECK(fabs(cor - 1.0) < 1e-6, "elastic restitution %.9f", cor);
  const double vins[3] = {0.1, 0.5, 1.0};
  for (int i = 0; i < 3; i++) {
    cor = impact(&p, m, vins[i], &gain, &loss);
    const double e_in = 0.5 * m * vins[i] * vins[i];
    printf("impact, Table 4.1 law, %.1f m/s, %.1f kg: restitution %.4f, dissipated %.4f J "
           "of %.4f J, largest energy gain per step %.1e J\n",
           vins[i], m, cor, loss, e_in, gain);
    CHECK(cor > 0.0 && cor < 1.0, "restitution %.6f not in (0, 1)", cor);
    CHECK(loss > 0.0, "no energy dissipated");
    CHECK(gain < 1e-9 * e_in, "energy grew by %.3e J in one step", gain);
  }
  /* Dropped from 5 cm under gravity: energy never grows, and the mass comes to
   * rest at the static depth. */
  mass_sys s = {&p, m, G};
  double x[3] = {0.05, 0.0, 0.0};
  double e = energy(&s, x), worst = 0.0;
  const double dt = 1e-5;
  for (long it = 0; it < (long)(2.0 / dt); it++) {
    rk4(&s, x, dt);
    const double en = energy(&s, x);
    if (en - e > worst)
      worst = en - e;
    e = en;
  }
  const double y_static = pow(m * G / p.k, 1.0 / p.e);
  printf("drop from 5 cm, %.1f kg, 2 s: rests at depth %.6f m (static %.6f m), "
         "speed %.1e m/s, largest energy gain per step %.1e J\n",
         m, -x[0], y_static, fabs(x[1]), worst);
  CHECK(worst < 1e-9, "energy grew by %.3e J", worst);
  CHECK(fabs(-x[0] - y_static) < 1e-6 && fabs(x[1]) < 1e-4, "does not settle: %g %g", x[0],
        x[1]);
}

int main(void)
{
  test_derivatives();
  test_never_pulls();
  test_continuity();
  test_static();
  test_mass();
  if (failures) {
    printf("%d check(s) failed\n", failures);
    return 1;
  }
  printf("all contact checks passed\n");
  return 0;
}
