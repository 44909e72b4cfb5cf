/* test_bdf_output.c - dense output, stop time, maximum step, restart and
 * the no-allocation rule.
 * - Dense output: the harmonic oscillator y'' = -y (closed form cos, -sin),
 *   sampled at 100 Hz and at 7 points inside every internal step; y must
 *   match the exact solution to a few times the tolerance, yd (one order
 *   less accurate) to a few hundred times.
 * - Stop time: no internal step goes past t_stop; the call returns exactly at
 *   t_stop with BDF_TSTOP_RETURN; moving t_stop on continues.
 * - h_max is respected by every step.
 * - Allocation: a counting allocator in bdf_config; after bdf_new no further
 *   allocation happens through it during init, stepping, interpolation,
 *   restarts and statistics (dense with analytic and difference-quotient
 *   Jacobians, and KLU); everything is given back by bdf_free. */
#include "bdf.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test_check.h"

/* implicit oscillator: F = [yd0 - y1; yd1 + y0] */
static int osc_res(double t, const double *y, const double *yd, double *F, void *u)
{
    (void)t; (void)u;
    F[0] = yd[0] - y[1];
    F[1] = yd[1] + y[0];
    return 0;
}

static int osc_jac(double t, const double *y, const double *yd, double a, double *J, void *u)
{
    (void)t; (void)y; (void)yd; (void)u;
    J[0] = a;    J[1] = 1.0;     /* column 0: dF/dy0 + a dF/dyd0 */
    J[2] = -1.0; J[3] = a;       /* column 1 */
    return 0;
}

/* CSC version (full 2x2 pattern) */
static int osc_jac_csc(double t, const double *y, const double *yd, double a, double *J, void *u)
{
    return osc_jac(t, y, yd, a, J, u);   /* same order: (0,0) (1,0) (0,1) (1,1) */
}
static const int OSC_CP[3] = {0, 2, 4}, OSC_RI[4] = {0, 1, 0, 1};

static double osc_err(double t, const double *y, const double *yd, double tol)
{
    double e = 0.0;
    e = fmax(e, fabs(y[0] - cos(t)) / tol);
    e = fmax(e, fabs(y[1] + sin(t)) / tol);
    if (yd) {
        e = fmax(e, fabs(yd[0] + sin(t)) / tol);
        e = fmax(e, fabs(yd[1] + cos(t)) / tol);
    }
    return e;
}

static void test_dense_output(void)
{
    const double rtol = 1e-8;
    bdf_config cfg = bdf_config_default();
    cfg.n = 2;
    cfg.residual = osc_res;
    cfg.jacobian = osc_jac;
    cfg.rtol = rtol;
    cfg.atol = rtol;
    bdf *s = bdf_new(&cfg, NULL, NULL, 0);
    double y0[2] = {1.0, 0.0}, yd0[2] = {0.0, -1.0}, y[2], yd[2], t;
    CHECK(bdf_init(s, 0.0, y0, yd0) == BDF_OK, "init");
    /* 100 Hz samples over 5 s */
    double ey = 0.0, eyd = 0.0;
    for (int k = 1; k <= 500; k++) {
        bdf_status st = bdf_step_to(s, 0.01 * k, &t);
        CHECK(st == BDF_OK && t == 0.01 * k, "step_to %d: %s", k, bdf_last_message(s));
        CHECK(bdf_interp(s, t, y, yd) == BDF_OK, "interp");
        ey = fmax(ey, osc_err(t, y, NULL, rtol));
        eyd = fmax(eyd, osc_err(t, y, yd, rtol));
    }
    bdf_stats st;
    bdf_stats_get(s, &st);
    printf("dense output at 100 Hz over 5 s (%ld internal steps for 500 samples): "
           "max error y %.2f x tol, y and yd %.2f x tol\n", st.steps, ey, eyd);
    CHECK(st.steps < 500, "the stepper stepped to every sample instead of interpolating");
    /* the derivative of the interpolating polynomial is one order less
     * accurate than its values (order k-1 in h), hence the wider limit */
    CHECK(ey < 10.0, "dense output y inaccurate: %.2f x tol", ey);
    CHECK(eyd < 300.0, "dense output yd inaccurate: %.2f x tol", eyd);
    /* inside every step of a one-step run */
    CHECK(bdf_init(s, 0.0, y0, yd0) == BDF_OK, "re-init");
    double ein = 0.0, einy = 0.0, tprev = 0.0;
    t = 0.0;
    for (int k = 0; k < 1000 && t < 5.0; k++) {
        CHECK(bdf_step(s, &t) == BDF_OK, "bdf_step");
        for (int j = 0; j <= 6; j++) {
            double tj = tprev + (t - tprev) * j / 6.0;
            CHECK(bdf_interp(s, tj, y, yd) == BDF_OK, "interp inside the step");
            ein = fmax(ein, osc_err(tj, y, yd, rtol));
            einy = fmax(einy, osc_err(tj, y, NULL, rtol));
        }
        tprev = t;
    }
    CHECK(t >= 5.0, "one-step run ended at %g", t);
    printf("dense output at 7 points inside each step: max error y %.2f x tol, (y, yd) %.2f x tol\n",
           einy, ein);
    CHECK(einy < 10.0, "interpolation of y inside steps inaccurate");
    CHECK(ein < 300.0, "interpolation of yd inside steps inaccurate");
    bdf_free(s);
}

static void test_stop_time_and_hmax(void)
{
    bdf_config cfg = bdf_config_default();
    cfg.n = 2;
    cfg.residual = osc_res;
    cfg.jacobian = osc_jac;
    cfg.t_stop = 0.733;
    bdf *s = bdf_new(&cfg, NULL, NULL, 0);
    double y0[2] = {1.0, 0.0}, yd0[2] = {0.0, -1.0}, y[2], t;
    bdf_init(s, 0.0, y0, yd0);
    bdf_status st;
    double tmax = 0.0;
    while ((st = bdf_step(s, &t)) == BDF_OK) tmax = fmax(tmax, t);
    CHECK(st == BDF_TSTOP_RETURN && t == 0.733, "one-step mode: status %d at t = %.17g", (int)st, t);
    CHECK(tmax <= 0.733, "stepped past t_stop: %.17g", tmax);
    st = bdf_step_to(s, 2.0, &t);
    CHECK(st == BDF_TSTOP_RETURN && t == 0.733, "step_to stays at t_stop");
    CHECK(bdf_set_stop_time(s, 1.5) == BDF_OK, "move t_stop");
    st = bdf_step_to(s, 1.2, &t);
    CHECK(st == BDF_OK && t == 1.2, "continue to 1.2: %d", (int)st);
    CHECK(bdf_time(s) <= 1.5, "past the new stop time");
    st = bdf_step_to(s, 3.0, &t);
    CHECK(st == BDF_TSTOP_RETURN && t == 1.5 && bdf_time(s) == 1.5, "second stop");
    bdf_interp(s, 1.5, y, NULL);
    CHECK(osc_err(1.5, y, NULL, 1e-4) < 1.0, "state at the stop time");
    printf("stop time: returned at %.17g and %.17g exactly\n", 0.733, bdf_time(s));

    /* h_max */
    CHECK(bdf_set_stop_time(s, INFINITY) == BDF_OK, "clear t_stop");
    CHECK(bdf_set_max_step(s, 0.02) == BDF_OK, "h_max");
    double tp = bdf_time(s), hbig = 0.0;
    for (int k = 0; k < 100; k++) {
        CHECK(bdf_step(s, &t) == BDF_OK, "step");
        hbig = fmax(hbig, t - tp);
        tp = t;
    }
    printf("h_max 0.02: largest step %.6f\n", hbig);
    CHECK(hbig <= 0.02 * (1 + 1e-12), "step %.6g exceeds h_max", hbig);
    bdf_free(s);
}

/* ---- allocation counting ---------------------------------------------------- */

typedef struct { long allocs, frees; } counter;

static void *count_alloc(size_t n, void *ctx)
{
    ((counter *)ctx)->allocs++;
    return malloc(n);
}

static void count_free(void *p, void *ctx)
{
    ((counter *)ctx)->frees++;
    free(p);
}

static int osc_rhs(double t, const double *y, double *f, void *u)
{
    (void)t; (void)u;
    f[0] = y[1];
    f[1] = -y[0];
    return 0;
}

static void run_alloc_case(const char *name, bdf_config cfg)
{
    counter c = {0, 0};
    cfg.allocator.alloc = count_alloc;
    cfg.allocator.free = count_free;
    cfg.allocator.ctx = &c;
    bdf *s = bdf_new(&cfg, NULL, NULL, 0);
    CHECK(s, "%s: bdf_new", name);
    if (!s) return;
    long after_new = c.allocs;
    double y0[2] = {1.0, 0.0}, yd0[2] = {0.0, -1.0}, y[2], yd[2], t;
    bdf_stats st;
    for (int run = 0; run < 3; run++) {       /* restarts, as after events */
        CHECK(bdf_init(s, run * 10.0, y0, yd0) == BDF_OK, "init");
        bdf_set_stop_time(s, run * 10.0 + 4.0);
        for (int k = 1; k <= 600; k++) {
            bdf_status r = bdf_step_to(s, run * 10.0 + 0.01 * k, &t);
            if (r == BDF_TSTOP_RETURN) break;
            CHECK(r == BDF_OK, "%s: %s", name, bdf_last_message(s));
            bdf_interp(s, t, y, yd);
        }
        bdf_stats_get(s, &st);
    }
    printf("allocations %-22s: %ld in bdf_new, %ld afterwards over %ld steps / %ld factorisations\n",
           name, after_new, c.allocs - after_new, st.steps, st.factorizations);
    CHECK(c.allocs == after_new, "%s: %ld allocations inside the step loop", name,
          c.allocs - after_new);
    bdf_free(s);
    CHECK(c.frees == c.allocs, "%s: %ld allocations, %ld frees", name, c.allocs, c.frees);
}

static void test_allocations(void)
{
    bdf_config cfg = bdf_config_default();
    cfg.n = 2;
    cfg.residual = osc_res;
    cfg.jacobian = osc_jac;
    run_alloc_case("dense, analytic J", cfg);
    cfg.jacobian = NULL;
    run_alloc_case("dense, diff. quotients", cfg);
    cfg.jacobian = osc_jac_csc;
    cfg.nnz = 4;
    cfg.col_ptr = OSC_CP;
    cfg.row_idx = OSC_RI;
    cfg.linsol = BDF_LINSOL_KLU;
    run_alloc_case("KLU", cfg);
    bdf_config e = bdf_config_default();
    e.n = 2;
    e.rhs = osc_rhs;
    run_alloc_case("explicit form", e);
}

int main(void)
{
    test_dense_output();
    test_stop_time_and_hmax();
    test_allocations();
    if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
    return failures ? 1 : 0;
}
