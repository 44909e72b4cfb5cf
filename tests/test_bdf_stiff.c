/* test_bdf_stiff.c - the stiff classics against published reference values
 * from the Test Set for IVP Solvers (Mazzia, Magherini et al., Univ. Bari;
 * the same numbers ship in the R package deTestSet, function reference()):
 *   ROBER  (Robertson, 3 eq.)  at t = 1e11,
 *   VDPOL  (van der Pol, mu = 1000) at t = 2 in Hairer's scaled form
 *          eps = 1/mu^2 = 1e-6; the test set states it unscaled at t = 2000
 *          with y2 = dx/dt, so the scaled y2 = dx/ds = mu * (test-set y2),
 *   HIRES  (8 eq.)             at t = 321.8122.
 * The error measure is the mixed one of the test set: per component
 * |y - ref| / (atol + rtol |ref|), maximum over the components ("error in
 * units of the tolerance").  These are global errors after many steps; the
 * tolerances bound the local error, and on HIRES our global error measures
 * 8-30 times the tolerance (limit 50), on ROBER and VDPOL 2-9 (limit 10/30).
 * Also: Robertson conservation y1+y2+y3 = 1 at
 * every output, and the error scaling with the tolerance on HIRES.  Robertson
 * runs twice: Newton matrix by callback, and as the parts dF/dy, dF/dyd
 * (bdf jacobian_parts: the same answer with fewer Jacobian evaluations). */
#include "bdf.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "test_check.h"

/* ---- Robertson, implicit form with analytic Newton matrix ---------------- */

static int rober_res(double t, const double *y, const double *yd, double *F, void *u)
{
    (void)t; (void)u;
    F[0] = yd[0] - (-0.04 * y[0] + 1e4 * y[1] * y[2]);
    F[1] = yd[1] - (0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1]);
    F[2] = yd[2] - 3e7 * y[1] * y[1];
    return 0;
}

static int rober_jac(double t, const double *y, const double *yd, double a,
                     double *J, void *u)
{
    (void)t; (void)yd; (void)u;
    /* J = dF/dy + a dF/dyd, column-major */
    J[0 + 0 * 3] = 0.04 + a;
    J[1 + 0 * 3] = -0.04;
    J[2 + 0 * 3] = 0.0;
    J[0 + 1 * 3] = -1e4 * y[2];
    J[1 + 1 * 3] = 1e4 * y[2] + 6e7 * y[1] + a;
    J[2 + 1 * 3] = -6e7 * y[1];
    J[0 + 2 * 3] = -1e4 * y[1];
    J[1 + 2 * 3] = 1e4 * y[1];
    J[2 + 2 * 3] = a;
    return 0;
}

/* The same Newton matrix in parts: A = dF/dy, B = dF/dyd = I. */
static int rober_parts(double t, const double *y, const double *yd, double *A, double *B,
                       void *u)
{
    rober_jac(t, y, yd, 0.0, A, u);
    B[0] = B[4] = B[8] = 1.0;
    return 0;
}

/* ---- van der Pol, explicit form, difference-quotient Jacobian ------------ */

static int vdpol_rhs(double t, const double *y, double *yd, void *u)
{
    (void)t; (void)u;
    const double eps = 1e-6;
    yd[0] = y[1];
    yd[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / eps;
    return 0;
}

/* ---- HIRES, explicit form with analytic df/dy ----------------------------- */

static int hires_rhs(double t, const double *y, double *f, void *u)
{
    (void)t; (void)u;
    f[0] = -1.71 * y[0] + 0.43 * y[1] + 8.32 * y[2] + 0.0007;
    f[1] = 1.71 * y[0] - 8.75 * y[1];
    f[2] = -10.03 * y[2] + 0.43 * y[3] + 0.035 * y[4];
    f[3] = 8.32 * y[1] + 1.71 * y[2] - 1.12 * y[3];
    f[4] = -1.745 * y[4] + 0.43 * y[5] + 0.43 * y[6];
    f[5] = -280.0 * y[5] * y[7] + 0.69 * y[3] + 1.71 * y[4] - 0.43 * y[5] + 0.69 * y[6];
    f[6] = 280.0 * y[5] * y[7] - 1.81 * y[6];
    f[7] = -f[6];
    return 0;
}

static int hires_jac(double t, const double *y, double *J, void *u)
{
    (void)t; (void)u;
#define H(i, j) J[(i) + 8 * (j)]
    H(0, 0) = -1.71; H(0, 1) = 0.43; H(0, 2) = 8.32;
    H(1, 0) = 1.71; H(1, 1) = -8.75;
    H(2, 2) = -10.03; H(2, 3) = 0.43; H(2, 4) = 0.035;
    H(3, 1) = 8.32; H(3, 2) = 1.71; H(3, 3) = -1.12;
    H(4, 4) = -1.745; H(4, 5) = 0.43; H(4, 6) = 0.43;
    H(5, 3) = 0.69; H(5, 4) = 1.71; H(5, 5) = -280.0 * y[7] - 0.43; H(5, 6) = 0.69;
    H(5, 7) = -280.0 * y[5];
    H(6, 5) = 280.0 * y[7]; H(6, 6) = -1.81; H(6, 7) = 280.0 * y[5];
    H(7, 5) = -280.0 * y[7]; H(7, 6) = 1.81; H(7, 7) = -280.0 * y[5];
#undef H
    return 0;
}

/* max_i |y_i - ref_i| / (atol_i + rtol |ref_i|) */
static double mixed_err(int n, const double *y, const double *ref, double rtol,
                        const double *atol)
{
    double e = 0.0;
    for (int i = 0; i < n; i++) e = fmax(e, fabs(y[i] - ref[i]) / (atol[i] + rtol * fabs(ref[i])));
    return e;
}

static void print_stats(const char *name, const bdf *s, int parts)
{
    bdf_stats st;
    bdf_stats_get(s, &st);
    printf("  %s: steps %ld, res %ld (dq %ld), jac %ld, fact %ld, newton %ld, "
           "conv fails %ld, err fails %ld, order changes %ld, steps at k=1..5: "
           "%ld %ld %ld %ld %ld\n",
           name, st.steps, st.res_evals, st.res_evals_dq, st.jac_evals, st.factorizations,
           st.newton_iters, st.newton_conv_fails, st.err_test_fails, st.order_changes,
           st.steps_at_order[1], st.steps_at_order[2], st.steps_at_order[3],
           st.steps_at_order[4], st.steps_at_order[5]);
    /* Jacobian reuse: rebuilt on a schedule (at least every 20 steps) and on
     * alpha changes, so between steps/20 and a fraction of the steps */
    CHECK(st.factorizations >= st.steps / 20 && st.factorizations < st.steps / 3,
          "%s: %ld Newton matrices for %ld steps", name, st.factorizations, st.steps);
    if (parts) /* evaluated at the first setup 50 steps after the last
                  evaluation (setups are at most 20 apart), re-formed between */
        CHECK(st.jac_evals >= st.steps / 70 && st.jac_evals < st.factorizations,
              "%s: %ld Jacobian evaluations for %ld steps, %ld matrices", name,
              st.jac_evals, st.steps, st.factorizations);
    else
        CHECK(st.jac_evals == st.factorizations, "%s: %ld Jacobians, %ld matrices", name,
              st.jac_evals, st.factorizations);
}

static void test_robertson(int parts)
{
    static const double ref[3] = {0.2083340149701255e-7, 0.8333360770334713e-13,
                                  0.9999999791665050};
    double atol[3] = {1e-14, 1e-20, 1e-14};
    const double rtol = 1e-8;
    bdf_config cfg = bdf_config_default();
    cfg.n = 3;
    cfg.residual = rober_res;
    if (parts)
        cfg.jacobian_parts = rober_parts;
    else
        cfg.jacobian = rober_jac;
    cfg.rtol = rtol;
    cfg.atol_vec = atol;
    bdf_status st;
    bdf *s = bdf_new(&cfg, &st, NULL, 0);
    CHECK(s, "bdf_new");
    if (!s) return;
    double y0[3] = {1, 0, 0}, yd0[3] = {-0.04, 0.04, 0};
    CHECK(bdf_init(s, 0.0, y0, yd0) == BDF_OK, "init");
    double y[3], t = 0.0, worst_mass = 0.0;
    /* in pieces: outputs at 1e-5, 1e-4, ..., 1e11 */
    for (int e = -5; e <= 11; e++) {
        st = bdf_step_to(s, pow(10.0, e), &t);
        CHECK(st == BDF_OK, "robertson to 1e%d: %s", e, bdf_last_message(s));
        if (st != BDF_OK) break;
        bdf_interp(s, t, y, NULL);
        worst_mass = fmax(worst_mass, fabs(y[0] + y[1] + y[2] - 1.0));
    }
    double err = mixed_err(3, y, ref, rtol, atol);
    printf("Robertson t=1e11 (%s): y = %.10e %.10e %.13f, error %.2f x tol, "
           "|sum-1| max %.1e\n", parts ? "Jacobian in parts" : "Newton matrix callback",
           y[0], y[1], y[2], err, worst_mass);
    print_stats("robertson", s, parts);
    CHECK(err < 10.0, "Robertson error %.2f x tolerance", err);
    CHECK(worst_mass < 1e-12, "Robertson mass drift %.2e", worst_mass);
    bdf_free(s);
}

static double run_vdpol(double rtol, int verbose)
{
    static const double ref[2] = {0.1706167732170469e1, -0.8928097010248125e-3 * 1000.0};
    double atol[2] = {rtol, rtol};
    bdf_config cfg = bdf_config_default();
    cfg.n = 2;
    cfg.rhs = vdpol_rhs;
    cfg.rtol = rtol;
    cfg.atol = rtol;
    cfg.max_steps = 100000;
    bdf *s = bdf_new(&cfg, NULL, NULL, 0);
    CHECK(s, "bdf_new");
    if (!s) return INFINITY;
    double y0[2] = {2.0, 0.0}, y[2], t;
    CHECK(bdf_init(s, 0.0, y0, NULL) == BDF_OK, "init");
    bdf_status st = bdf_step_to(s, 2.0, &t);
    CHECK(st == BDF_OK, "vdpol: %s", bdf_last_message(s));
    bdf_interp(s, 2.0, y, NULL);
    double err = mixed_err(2, y, ref, rtol, atol);
    if (verbose) {
        printf("van der Pol eps=1e-6 t=2 rtol=%g: y = %.12f %.12f, error %.2f x tol\n",
               rtol, y[0], y[1], err);
        print_stats("vdpol", s, 0);
    }
    bdf_free(s);
    return err;
}

static const double hires_ref[8] = {
    0.7371312573325668e-3, 0.1442485726316185e-3, 0.5888729740967575e-4,
    0.1175651343283149e-2, 0.2386356198831331e-2, 0.6238968252742796e-2,
    0.2849998395185769e-2, 0.2850001604814231e-2};

/* returns the mixed error, *abs_err the max absolute error */
static double run_hires(double rtol, double atol, double *abs_err, int verbose)
{
    bdf_config cfg = bdf_config_default();
    cfg.n = 8;
    cfg.rhs = hires_rhs;
    cfg.rhs_jacobian = hires_jac;
    cfg.rtol = rtol;
    cfg.atol = atol;
    bdf *s = bdf_new(&cfg, NULL, NULL, 0);
    CHECK(s, "bdf_new");
    if (!s) return INFINITY;
    double y0[8] = {1, 0, 0, 0, 0, 0, 0, 0.0057}, y[8], t;
    CHECK(bdf_init(s, 0.0, y0, NULL) == BDF_OK, "init");
    bdf_status st = bdf_step_to(s, 321.8122, &t);
    CHECK(st == BDF_OK, "hires: %s", bdf_last_message(s));
    bdf_interp(s, 321.8122, y, NULL);
    double av[8];
    *abs_err = 0.0;
    for (int i = 0; i < 8; i++) {
        av[i] = atol;
        *abs_err = fmax(*abs_err, fabs(y[i] - hires_ref[i]));
    }
    double err = mixed_err(8, y, hires_ref, rtol, av);
    if (verbose) {
        printf("HIRES t=321.8122 rtol=%g atol=%g: max abs error %.2e, error %.2f x tol\n",
               rtol, atol, *abs_err, err);
        print_stats("hires", s, 0);
    }
    bdf_free(s);
    return err;
}

int main(void)
{
    test_robertson(0);
    test_robertson(1);

    double ev = run_vdpol(1e-7, 1);
    CHECK(ev < 30.0, "van der Pol error %.2f x tolerance", ev);

    /* accuracy and error scaling with the tolerance on HIRES */
    double ea[3], ratio[3];
    const double tols[3] = {1e-4, 1e-6, 1e-8};
    for (int i = 0; i < 3; i++) {
        ratio[i] = run_hires(tols[i], tols[i] * 1e-3, &ea[i], 1);
        CHECK(ratio[i] < 50.0, "HIRES rtol %g: error %.2f x tolerance", tols[i], ratio[i]);
    }
    printf("HIRES abs errors at rtol 1e-4, 1e-6, 1e-8: %.2e %.2e %.2e (ratios %.0f, %.0f)\n",
           ea[0], ea[1], ea[2], ea[0] / ea[1], ea[1] / ea[2]);
    CHECK(ea[0] / ea[1] > 10.0 && ea[1] / ea[2] > 10.0,
          "error does not drop with the tolerance: %.2e %.2e %.2e", ea[0], ea[1], ea[2]);
    CHECK(ea[0] / ea[1] < 1000.0 && ea[1] / ea[2] < 1000.0,
          "error drops faster than the tolerance (suspicious): %.2e %.2e %.2e", ea[0], ea[1], ea[2]);

    if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
    return failures ? 1 : 0;
}
