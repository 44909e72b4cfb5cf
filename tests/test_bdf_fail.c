/* test_bdf_fail.c - failure handling: recoverable callback failures are
 * survived by cutting the step; fatal ones, a finite-time blow-up, too much
 * work, a too large h_min and bad input end with a clean status, the failing
 * time and a message (never a crash).  Oracles: closed-form solutions
 * (y = e^{-t}, y = 1/(1 - t) for y' = y^2). */
#include "bdf.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "test_check.h"

typedef struct {
    long calls;
    int fail_every;      /* > 0: return +1 on every fail_every-th call */
    double fatal_after;  /* return -1 for t > fatal_after */
    int jac_mode;        /* 0 ok, 1 always +1, -1 fatal */
} decay_user;

/* y' = -y (two copies, so there is a "component" to report) */
static int decay_res(double t, const double *y, const double *yd, double *F, void *u)
{
    decay_user *d = u;
    d->calls++;
    if (t > d->fatal_after) return -1;
    if (d->fail_every > 0 && d->calls % d->fail_every == 0) return 1;
    F[0] = yd[0] + y[0];
    F[1] = yd[1] + 10.0 * y[1];
    return 0;
}

static int decay_jac(double t, const double *y, const double *yd, double a,
                     double *J, void *u)
{
    (void)t; (void)y; (void)yd;
    decay_user *d = u;
    if (d->jac_mode) return d->jac_mode;
    J[0] = 1.0 + a;
    J[3] = 10.0 + a;
    return 0;
}

static bdf *make_decay(decay_user *d)
{
    bdf_config cfg = bdf_config_default();
    cfg.n = 2;
    cfg.residual = decay_res;
    cfg.jacobian = decay_jac;
    cfg.user = d;
    cfg.rtol = 1e-8;
    cfg.atol = 1e-10;
    bdf *s = bdf_new(&cfg, NULL, NULL, 0);
    double y0[2] = {1.0, 1.0}, yd0[2] = {-1.0, -10.0};
    CHECK(s && bdf_init(s, 0.0, y0, yd0) == BDF_OK, "make_decay");
    return s;
}

static void test_recoverable(void)
{
    decay_user d = {0, 13, INFINITY, 0};
    bdf *s = make_decay(&d);
    double t, y[2];
    bdf_status st = bdf_step_to(s, 3.0, &t);
    bdf_interp(s, 3.0, y, NULL);
    bdf_stats stats;
    bdf_stats_get(s, &stats);
    double err = fabs(y[0] - exp(-3.0)) / (1e-10 + 1e-8 * exp(-3.0));
    printf("recoverable failures every 13th call: status %s, %ld callback failures, "
           "%ld Newton failures, %ld steps, error %.2f x tol\n",
           bdf_status_str(st), stats.recoverable_cb_fails, stats.newton_conv_fails,
           stats.steps, err);
    CHECK(st == BDF_OK, "did not recover: %s", bdf_last_message(s));
    CHECK(stats.recoverable_cb_fails > 10, "failures were not exercised");
    CHECK(stats.newton_conv_fails == stats.recoverable_cb_fails, "failures not counted as cuts");
    CHECK(err < 10.0, "inaccurate after recoveries: %.2f x tol", err);
    bdf_free(s);
}

static void test_fatal(void)
{
    decay_user d = {0, 0, 1.5, 0};
    bdf *s = make_decay(&d);
    double t;
    bdf_status st = bdf_step_to(s, 3.0, &t);
    const bdf_failure *f = bdf_last_failure(s);
    printf("fatal residual after t=1.5: %s, t_reached %.4f, failure t %.4f: %s\n",
           bdf_status_str(st), t, f->t, bdf_last_message(s));
    CHECK(st == BDF_ERR_RES_FATAL, "status %d", (int)st);
    CHECK(t <= 1.5 && f->t > 1.5 && f->t < 1.5 + 0.5, "times: reached %g, failed %g", t, f->t);
    double y[2];
    CHECK(bdf_interp(s, t, y, NULL) == BDF_OK && fabs(y[0] - exp(-t)) < 1e-6,
          "last good state not available");
    bdf_free(s);

    decay_user dj = {0, 0, INFINITY, -1};
    s = make_decay(&dj);
    st = bdf_step_to(s, 1.0, &t);
    printf("fatal Jacobian: %s: %s\n", bdf_status_str(st), bdf_last_message(s));
    CHECK(st == BDF_ERR_JAC_FATAL, "status %d", (int)st);
    bdf_free(s);

    decay_user dr = {0, 0, INFINITY, 1};
    s = make_decay(&dr);
    st = bdf_step_to(s, 1.0, &t);
    printf("Jacobian always recoverable-failing: %s: %s\n", bdf_status_str(st), bdf_last_message(s));
    CHECK(st == BDF_ERR_CONV_FAIL, "status %d", (int)st);
    bdf_free(s);
}

static int blowup_rhs(double t, const double *y, double *yd, void *u)
{
    (void)t; (void)u;
    yd[0] = y[0] * y[0];
    return 0;
}

static int blowup_jac(double t, const double *y, double *J, void *u)
{
    (void)t; (void)u;
    J[0] = 2.0 * y[0];
    return 0;
}

static void test_blowup(void)
{
    bdf_config cfg = bdf_config_default();
    cfg.n = 1;
    cfg.rhs = blowup_rhs;
    cfg.rhs_jacobian = blowup_jac;
    cfg.rtol = 1e-6;
    cfg.atol = 1e-8;
    bdf *s = bdf_new(&cfg, NULL, NULL, 0);
    double y0 = 1.0, t, y;
    CHECK(s && bdf_init(s, 0.0, &y0, NULL) == BDF_OK, "init");
    if (!s) return;
    /* before the failure the solution is still accurate (the problem is
     * unstable, errors grow like y^2: allow 1e-3 relative) */
    bdf_status st = bdf_step_to(s, 0.9, &t);
    bdf_interp(s, 0.9, &y, NULL);
    CHECK(st == BDF_OK && fabs(y - 10.0) < 1e-2, "y(0.9) = %.8f", y);
    st = bdf_step_to(s, 2.0, &t);
    const bdf_failure *f = bdf_last_failure(s);
    bdf_stats stats;
    bdf_stats_get(s, &stats);
    printf("y' = y^2 (singular at t = 1): %s at t = %.15f (1 - t = %.1e), y = %.3e after %ld steps: %s\n",
           bdf_status_str(st), f->t, 1.0 - f->t, bdf_y(s)[0], stats.steps, bdf_last_message(s));
    CHECK(st < 0, "no failure status");
    CHECK(f->t > 0.999 && f->t <= 1.0, "failure at t = %.15g", f->t);
    CHECK(f->component == 0, "component %d", f->component);
    bdf_free(s);
}

static void test_too_much_work_and_hmin(void)
{
    decay_user d = {0, 0, INFINITY, 0};
    bdf_config cfg = bdf_config_default();
    cfg.n = 2;
    cfg.residual = decay_res;
    cfg.jacobian = decay_jac;
    cfg.user = &d;
    cfg.max_steps = 5;
    bdf *s = bdf_new(&cfg, NULL, NULL, 0);
    double y0[2] = {1.0, 1.0}, yd0[2] = {-1.0, -10.0}, t;
    bdf_init(s, 0.0, y0, yd0);
    bdf_status st = bdf_step_to(s, 100.0, &t);
    CHECK(st == BDF_ERR_TOO_MUCH_WORK, "status %d", (int)st);
    /* continuing is allowed: the next call takes another max_steps steps */
    double t2;
    st = bdf_step_to(s, 100.0, &t2);
    CHECK(st == BDF_ERR_TOO_MUCH_WORK && t2 > t, "no progress on a second call");
    bdf_free(s);

    cfg.max_steps = 10000;
    cfg.h_min = 0.5;     /* far too large for the fast component */
    cfg.h0 = 0.6;
    s = bdf_new(&cfg, NULL, NULL, 0);
    bdf_init(s, 0.0, y0, yd0);
    st = bdf_step_to(s, 10.0, &t);
    printf("h_min too large: %s: %s\n", bdf_status_str(st), bdf_last_message(s));
    CHECK(st == BDF_ERR_H_MIN, "status %d", (int)st);
    bdf_free(s);
}

static int dummy_rhs(double t, const double *y, double *yd, void *u)
{
    (void)t; (void)u;
    yd[0] = -y[0];
    return 0;
}

static int dummy_res(double t, const double *y, const double *yd, double *F, void *u)
{
    (void)t; (void)u;
    F[0] = yd[0] + y[0];
    return 0;
}

static int dummy_csc_jac(double t, const double *y, double *J, void *u)
{
    (void)t; (void)y; (void)u;
    J[0] = 1.0;
    return 0;
}

static int dummy_parts(double t, const double *y, const double *yd, double *A, double *B,
                       void *u)
{
    (void)t; (void)y; (void)yd; (void)u;
    A[0] = 0.0;
    B[0] = 1.0;
    return 0;
}

static void expect_bad_config(bdf_config cfg, const char *what)
{
    char msg[200] = "";
    bdf_status st = BDF_OK;
    bdf *s = bdf_new(&cfg, &st, msg, sizeof msg);
    CHECK(!s && st == BDF_ERR_INPUT && msg[0], "%s accepted", what);
    printf("  %-28s -> %s\n", what, msg);
    bdf_free(s);
}

static void test_bad_input(void)
{
    printf("bad input:\n");
    bdf_config good = bdf_config_default();
    good.n = 1;
    good.rhs = dummy_rhs;
    bdf_config c;
    c = good; c.rtol = 0.0; expect_bad_config(c, "rtol = 0");
    c = good; c.rtol = -1e-6; expect_bad_config(c, "rtol < 0");
    c = good; c.rtol = NAN; expect_bad_config(c, "rtol NaN");
    c = good; c.atol = 0.0; expect_bad_config(c, "atol = 0");
    c = good; c.atol = INFINITY; expect_bad_config(c, "atol infinite");
    double av[1] = {-1.0};
    c = good; c.atol_vec = av; expect_bad_config(c, "atol_vec entry < 0");
    c = good; c.n = 0; expect_bad_config(c, "n = 0");
    c = good; c.n = -3; expect_bad_config(c, "n < 0");
    c = good; c.h0 = -0.1; expect_bad_config(c, "h0 < 0");
    c = good; c.max_order = 6; expect_bad_config(c, "max_order = 6");
    c = good; c.rhs = NULL; expect_bad_config(c, "no residual or rhs");
    c = good; c.residual = dummy_res; expect_bad_config(c, "both residual and rhs");
    c = good; c.linsol = BDF_LINSOL_KLU; expect_bad_config(c, "KLU without a pattern");
    c = good; c.jacobian_parts = dummy_parts; expect_bad_config(c, "parts with rhs");
    c = good; c.rhs = NULL; c.residual = dummy_res; c.jacobian_parts = dummy_parts;
    c.jac_eval_steps = 0; expect_bad_config(c, "jac_eval_steps = 0");
    int cp_nodiag[3] = {0, 1, 2}, ri_nodiag[2] = {1, 0};
    c = good; c.n = 2; c.rhs_jacobian = dummy_csc_jac; c.nnz = 2; c.col_ptr = cp_nodiag;
    c.row_idx = ri_nodiag;
    {
        char msg[200] = "";
        bdf_status st;
        bdf *s = bdf_new(&c, &st, msg, sizeof msg);
        CHECK(!s && st == BDF_ERR_INPUT, "explicit form without diagonal accepted");
        printf("  %-28s -> %s\n", "explicit, no diagonal", msg);
    }
    int ri_bad[2] = {0, 5};
    c.row_idx = ri_bad; expect_bad_config(c, "row index out of range");

    /* bad initial state and calls out of order */
    bdf *s = bdf_new(&good, NULL, NULL, 0);
    double t, y;
    CHECK(bdf_step_to(s, 1.0, &t) == BDF_ERR_NOT_INIT, "step before init");
    double bad_y = NAN;
    CHECK(bdf_init(s, 0.0, &bad_y, NULL) == BDF_ERR_INPUT, "NaN y0 accepted");
    printf("  %-28s -> %s\n", "y0 = NaN", bdf_last_message(s));
    CHECK(bdf_step_to(s, 1.0, &t) == BDF_ERR_NOT_INIT, "step after failed init");
    double y0 = 1.0;
    CHECK(bdf_init(s, INFINITY, &y0, NULL) == BDF_ERR_INPUT, "t0 = inf accepted");
    CHECK(bdf_init(s, 0.0, &y0, NULL) == BDF_OK, "good init");
    CHECK(bdf_step_to(s, 1.0, &t) == BDF_OK, "good step");
    CHECK(bdf_step_to(s, -5.0, &t) == BDF_ERR_BAD_T, "tout behind accepted");
    CHECK(bdf_interp(s, 1.5, &y, NULL) == BDF_ERR_BAD_T, "interp ahead of t_n accepted");
    CHECK(bdf_interp(s, -1.0, &y, NULL) == BDF_ERR_BAD_T, "interp behind the step accepted");
    CHECK(bdf_set_stop_time(s, NAN) == BDF_ERR_INPUT, "NaN stop time accepted");
    /* no end: tout = inf is refused (it returned BDF_OK with t = inf and a NaN
       state), and stepping on without one stops before t overflows */
    CHECK(bdf_step_to(s, INFINITY, &t) == BDF_ERR_INPUT, "tout = inf accepted");
    CHECK(bdf_init(s, 0.0, &y0, NULL) == BDF_OK, "init again");
    bdf_status sst = BDF_OK;
    long k = 0;
    for (; k < 100000 && sst == BDF_OK; k++)
        sst = bdf_step(s, &t);
    CHECK(sst == BDF_ERR_INPUT && isfinite(t), "stepping on: status %d after %ld steps, t %g",
          (int)sst, k, t);
    printf("  %-28s -> %s (after %ld steps, t = %.3g)\n", "bdf_step without an end",
           bdf_last_message(s), k, t);
    bdf_free(s);

    /* an n x n dense matrix beyond the address space: refused, not wrapped
       (n = 1518500250 asked for 291 MB and succeeded) */
    {
        bdf_linsol ls;
        CHECK(bdf_linsol_dense_init(&ls, 1518500250, NULL, NULL, NULL) < 0,
              "dense n = 1518500250 accepted");
        bdf_config big = good;
        big.n = 2000000000;
        bdf_status bst = BDF_OK;
        char bmsg[160] = "";
        bdf *b = bdf_new(&big, &bst, bmsg, sizeof bmsg);
        CHECK(!b && bst == BDF_ERR_ALLOC && strstr(bmsg, "address space"),
              "dense n = 2e9: status %d, %s", (int)bst, bmsg);
        bdf_free(b);
    }

    bdf_config imp = bdf_config_default();
    imp.n = 1;
    imp.residual = dummy_res;
    s = bdf_new(&imp, NULL, NULL, 0);
    CHECK(bdf_init(s, 0.0, &y0, NULL) == BDF_ERR_INPUT, "implicit form without yd0 accepted");
    bdf_free(s);
    CHECK(strcmp(bdf_status_str(BDF_ERR_H_MIN), "step size below the minimum") == 0, "status text");
}

int main(void)
{
    test_recoverable();
    test_fatal();
    test_blowup();
    test_too_much_work_and_hmin();
    test_bad_input();
    if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
    return failures ? 1 : 0;
}
