/* test_bdf_order.c - observed convergence order of the BDF formulas at fixed
 * order k = 1..5 and constant step, on linear problems with closed-form
 * solutions (the oracle): the scalar y' = lambda y in implicit form, and a
 * damped rotation y' = A y in explicit form.  Halving h must divide the
 * global error by about 2^k.  The history is started from exact past values
 * (bdf_init_history) so start-up errors do not pollute the order. */
#include "bdf.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "test_check.h"

static const double LAMBDA = -2.0;

/* y' = lambda y as F = yd - lambda y */
static int scal_res(double t, const double *y, const double *yd, double *F, void *u)
{
    (void)t; (void)u;
    F[0] = yd[0] - LAMBDA * y[0];
    return 0;
}

static int scal_jac(double t, const double *y, const double *yd, double alpha,
                    double *J, void *u)
{
    (void)t; (void)y; (void)yd; (void)u;
    J[0] = -LAMBDA + alpha;
    return 0;
}

static void scal_exact(double t, double *y) { y[0] = exp(LAMBDA * t); }

/* y' = A y, A = [-1 2; -2 -1]: y = e^{-t} (cos 2t, -sin 2t) */
static int rot_rhs(double t, const double *y, double *yd, void *u)
{
    (void)t; (void)u;
    yd[0] = -y[0] + 2.0 * y[1];
    yd[1] = -2.0 * y[0] - y[1];
    return 0;
}

static int rot_jac(double t, const double *y, double *J, void *u)
{
    (void)t; (void)y; (void)u;
    J[0] = -1.0; J[1] = -2.0;    /* column 0 */
    J[2] = 2.0;  J[3] = -1.0;    /* column 1 */
    return 0;
}

static void rot_exact(double t, double *y)
{
    y[0] = exp(-t) * cos(2.0 * t);
    y[1] = -exp(-t) * sin(2.0 * t);
}

typedef void (*exact_fn)(double t, double *y);

/* Max-norm error at t = 1 with order k and step 1/nsteps. */
static double run(int implicit, int k, int nsteps)
{
    int n = implicit ? 1 : 2;
    exact_fn exact = implicit ? scal_exact : rot_exact;
    double h = 1.0 / nsteps;
    bdf_config cfg = bdf_config_default();
    cfg.n = n;
    if (implicit) { cfg.residual = scal_res; cfg.jacobian = scal_jac; }
    else { cfg.rhs = rot_rhs; cfg.rhs_jacobian = rot_jac; }
    cfg.rtol = 1e-12;
    cfg.atol = 1e-14;
    cfg.max_order = k;
    cfg.fixed_step = h;
    bdf_status st;
    bdf *s = bdf_new(&cfg, &st, NULL, 0);
    CHECK(s != NULL, "bdf_new: %s", bdf_status_str(st));
    if (!s) return NAN;
    double past[(BDF_MAX_ORDER + 1) * 2];
    for (int j = 0; j <= k; j++) exact(-j * h, past + j * n);
    st = bdf_init_history(s, 0.0, h, k, past);
    CHECK(st == BDF_OK, "init_history: %s", bdf_last_message(s));
    double t = 0.0;
    for (int i = 0; i < nsteps && st == BDF_OK; i++) st = bdf_step(s, &t);
    CHECK(st == BDF_OK, "step: %s", bdf_last_message(s));
    double y[2], ye[2];
    CHECK(fabs(t - 1.0) < 1e-12, "t = %.17g after %d steps", t, nsteps);
    bdf_interp(s, t, y, NULL);
    exact(t, ye);
    double err = 0.0;
    for (int i = 0; i < n; i++) err = fmax(err, fabs(y[i] - ye[i]));
    bdf_stats stats;
    bdf_stats_get(s, &stats);
    CHECK(stats.steps_at_order[k] == nsteps, "order %d used in %ld of %d steps", k,
          stats.steps_at_order[k], nsteps);
    bdf_free(s);
    return err;
}

int main(void)
{
    for (int implicit = 1; implicit >= 0; implicit--) {
        for (int k = 1; k <= BDF_MAX_ORDER; k++) {
            int n0 = 40;
            double e1 = run(implicit, k, n0), e2 = run(implicit, k, 2 * n0),
                   e3 = run(implicit, k, 4 * n0);
            double p1 = log2(e1 / e2), p2 = log2(e2 / e3);
            printf("%s order %d: err(h=1/%d) = %.3e, err(h/2) = %.3e, err(h/4) = %.3e, "
                   "observed orders %.3f %.3f\n",
                   implicit ? "scalar implicit " : "2x2 explicit    ", k, n0, e1, e2, e3, p1, p2);
            CHECK(fabs(p2 - k) < 0.25, "order %d: observed %.3f", k, p2);
            CHECK(fabs(p1 - k) < 0.4, "order %d: observed %.3f (coarse pair)", k, p1);
        }
    }
    if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
    return failures ? 1 : 0;
}
