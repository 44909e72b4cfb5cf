/* bdf.c - variable-order variable-step BDF stepper, fixed-leading-coefficient
 * form in modified divided differences (the DASSL/IDA formulation).
 *
 * History: phi[j] (j = 0..k+1, each [n]) are modified divided differences of
 * the solution, psi[j] = t_n - t_{n-j-1} (after the coefficient update of a
 * step).  A step is a retry loop: update coefficients, predict, Newton solve
 * on F(t, y, yd) = 0 with yd = yd_pred + cj (y - y_pred), error test; on a
 * failure restore the history and shrink the step; on success choose the next
 * order (errors estimated at k-1, k, k+1) and step size.  docs/stepper.md
 * describes the method and the policies. */
#include "bdf.h"
#include "vec_finite.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define MXORDP1 (BDF_MAX_ORDER + 1)
#define UROUND DBL_EPSILON

struct bdf {
    bdf_config cfg;          /* copy; pointer members re-pointed to own copies */
    bdf_allocator a;
    int n;
    int nnz;                 /* CSC entries, 0 for dense storage             */
    size_t jsize;            /* entries of J: n*n or nnz                      */
    int *col_ptr;            /* [n+1] or NULL                                 */
    int *row_idx;            /* [nnz] or NULL                                 */
    int *diag_pos;           /* [n] CSC position of (i,i), explicit form only */
    double *atol;            /* [n] absolute tolerances                       */
    double *ewt;             /* [n] error weights 1/(rtol|y|+atol)            */
    double *phi;             /* [(MXORDP1+1)*n] divided-difference history     */
    double *yy, *yp;         /* [n] current iterate y, yd                      */
    double *ee;              /* [n] accumulated Newton correction             */
    double *delta;           /* [n] Newton update                             */
    double *F;               /* [n] residual                                  */
    double *tmp;             /* [n] scratch                                   */
    double *J;               /* [jsize] Newton matrix                         */
    double *JA, *JB;         /* [jsize] dF/dy, dF/dyd (jacobian_parts only)   */
    bdf_linsol ls;

    /* method coefficients (IDA notation) */
    double psi[MXORDP1 + 1], alpha[MXORDP1 + 1], beta[MXORDP1 + 1];
    double sigma[MXORDP1 + 1], gamma[MXORDP1 + 1];
    double tn;               /* time of the last accepted step               */
    double hh;               /* step size to try next                         */
    double hused;            /* size of the last accepted step                */
    double cj, cjlast;       /* leading coefficient alpha = cj (1/time)       */
    double cjold, cjratio;   /* cj of the current Newton matrix, cj/cjold     */
    double ss;               /* Newton convergence-rate factor                */
    double ck;               /* error-constant factor for the error test      */
    double err_k, err_km1, err_knew;
    int kk, kused, knew;     /* order to use, order used, order proposed      */
    int phase;               /* 0: start-up (raise order, double h)           */
    int ns;                  /* steps taken at constant h and order           */
    long nst;                /* steps since bdf_init                          */
    long nst_setup;          /* nst at the last Newton-matrix setup           */
    int jac_valid;           /* a factorised Newton matrix exists             */
    int jcur;                /* the matrix was built in this Newton solve     */
    int parts_valid;         /* JA, JB hold the parts at some earlier state    */
    int parts_new;           /* JA, JB evaluated since the last setup_parts     */
    long nst_parts;          /* nst when JA, JB were evaluated                 */
    int initialized;
    int h_chosen;            /* initial step already chosen                   */
    int worst;               /* component with the largest weighted error    */
    double t_stop;
    double h_max;            /* 0 = none                                      */

    bdf_stats st;
    bdf_failure fail;
};

/* ---- small helpers -------------------------------------------------------- */

static double *phi_j(const bdf *s, int j) { return s->phi + (size_t)j * s->n; }

static double wrms(const bdf *s, const double *v)
{
    double sum = 0.0;
    for (int i = 0; i < s->n; i++) {
        double x = v[i] * s->ewt[i];
        sum += x * x;
    }
    return sqrt(sum / s->n);
}

static int worst_component(const bdf *s, const double *v)
{
    int w = 0;
    double m = -1.0;
    for (int i = 0; i < s->n; i++) {
        double x = fabs(v[i] * s->ewt[i]);
        if (!(x <= m)) { m = x; w = i; }    /* NaN counts as worst */
    }
    return w;
}

static void set_ewt(bdf *s, const double *y)
{
    for (int i = 0; i < s->n; i++)
        s->ewt[i] = 1.0 / (s->cfg.rtol * fabs(y[i]) + s->atol[i]);
}

static bdf_status fail_with(bdf *s, bdf_status st, double t, int comp,
                            const char *what)
{
    s->fail.status = st;
    s->fail.t = t;
    s->fail.h = s->hh;
    s->fail.component = comp;
    if (comp >= 0)
        snprintf(s->fail.message, sizeof s->fail.message,
                 "bdf: %s at t = %.17g (h = %.3g, component %d)", what, t,
                 s->hh, comp);
    else
        snprintf(s->fail.message, sizeof s->fail.message,
                 "bdf: %s at t = %.17g", what, t);
    return st;
}

const char *bdf_status_str(bdf_status st)
{
    switch (st) {
    case BDF_OK: return "ok";
    case BDF_TSTOP_RETURN: return "reached the stop time";
    case BDF_ERR_INPUT: return "invalid input";
    case BDF_ERR_ALLOC: return "out of memory";
    case BDF_ERR_NOT_INIT: return "stepper not initialised";
    case BDF_ERR_TOO_MUCH_WORK: return "too many steps before the output time";
    case BDF_ERR_TEST_FAIL: return "error test failed repeatedly";
    case BDF_ERR_CONV_FAIL: return "Newton iteration failed repeatedly";
    case BDF_ERR_H_MIN: return "step size below the minimum";
    case BDF_ERR_RES_FATAL: return "residual function failed";
    case BDF_ERR_JAC_FATAL: return "Jacobian function failed";
    case BDF_ERR_LINSOL: return "linear solver failed";
    case BDF_ERR_BAD_T: return "time outside the valid range";
    }
    return "unknown status";
}

/* ---- configuration --------------------------------------------------------- */

bdf_config bdf_config_default(void)
{
    bdf_config c;
    memset(&c, 0, sizeof c);
    c.linsol = BDF_LINSOL_DENSE;
    c.rtol = 1e-6;
    c.atol = 1e-8;
    c.t_stop = INFINITY;
    c.max_order = BDF_MAX_ORDER;
    c.max_steps = 10000;
    c.max_newton_iters = 4;
    c.max_conv_fails = 10;
    c.max_err_fails = 10;
    c.jac_rebuild_steps = 20;
    c.jac_eval_steps = 25;
    c.alpha_change_max = 0.25;
    c.newton_tol = 0.33;
    return c;
}

static bdf_status bad(char *msg, size_t size, const char *field, const char *why)
{
    if (msg && size) snprintf(msg, size, "bdf_config.%s: %s", field, why);
    return BDF_ERR_INPUT;
}

static bdf_status check_pattern(const bdf_config *c, char *msg, size_t size)
{
    if (!c->row_idx) return bad(msg, size, "row_idx", "missing (col_ptr is set)");
    if (c->col_ptr[0] != 0) return bad(msg, size, "col_ptr", "col_ptr[0] must be 0");
    if (c->col_ptr[c->n] != c->nnz)
        return bad(msg, size, "col_ptr", "col_ptr[n] must equal nnz");
    for (int j = 0; j < c->n; j++) {
        if (c->col_ptr[j + 1] < c->col_ptr[j])
            return bad(msg, size, "col_ptr", "not non-decreasing");
        for (int p = c->col_ptr[j]; p < c->col_ptr[j + 1]; p++) {
            if (c->row_idx[p] < 0 || c->row_idx[p] >= c->n)
                return bad(msg, size, "row_idx", "row index out of range");
            for (int q = c->col_ptr[j]; q < p; q++)
                if (c->row_idx[q] == c->row_idx[p])
                    return bad(msg, size, "row_idx", "duplicate entry in a column");
        }
    }
    return BDF_OK;
}

bdf_status bdf_config_check(const bdf_config *c, char *msg, size_t size)
{
    if (!c) return bad(msg, size, "(config)", "NULL");
    if (c->n <= 0) return bad(msg, size, "n", "must be > 0");
    if (!c->residual == !c->rhs)
        return bad(msg, size, "residual", "set exactly one of residual and rhs");
    if (c->residual && c->rhs_jacobian)
        return bad(msg, size, "rhs_jacobian", "only with rhs");
    if (c->rhs && c->jacobian) return bad(msg, size, "jacobian", "only with residual");
    if (c->jacobian_parts && (c->rhs || c->jacobian))
        return bad(msg, size, "jacobian_parts", "only with residual, and not with jacobian");
    if (!(c->rtol > 0.0) || !isfinite(c->rtol))
        return bad(msg, size, "rtol", "must be finite and > 0");
    if (c->atol_vec) {
        for (int i = 0; i < c->n; i++)
            if (!(c->atol_vec[i] > 0.0) || !isfinite(c->atol_vec[i]))
                return bad(msg, size, "atol_vec", "entries must be finite and > 0");
    } else if (!(c->atol > 0.0) || !isfinite(c->atol)) {
        return bad(msg, size, "atol", "must be finite and > 0");
    }
    if (!(c->h0 >= 0.0) || !isfinite(c->h0)) return bad(msg, size, "h0", "must be finite and >= 0");
    if (!(c->h_min >= 0.0) || !isfinite(c->h_min)) return bad(msg, size, "h_min", "must be finite and >= 0");
    if (!(c->h_max >= 0.0) || !isfinite(c->h_max)) return bad(msg, size, "h_max", "must be finite and >= 0");
    if (c->h_max > 0.0 && c->h_min > c->h_max) return bad(msg, size, "h_min", "exceeds h_max");
    if (isnan(c->t_stop)) return bad(msg, size, "t_stop", "is NaN");
    if (c->max_order < 1 || c->max_order > BDF_MAX_ORDER)
        return bad(msg, size, "max_order", "must be in 1..5");
    if (!(c->fixed_step >= 0.0) || !isfinite(c->fixed_step))
        return bad(msg, size, "fixed_step", "must be finite and >= 0");
    if (c->max_steps <= 0) return bad(msg, size, "max_steps", "must be > 0");
    if (c->max_newton_iters <= 0) return bad(msg, size, "max_newton_iters", "must be > 0");
    if (c->max_conv_fails <= 0) return bad(msg, size, "max_conv_fails", "must be > 0");
    if (c->max_err_fails <= 0) return bad(msg, size, "max_err_fails", "must be > 0");
    if (c->jac_rebuild_steps <= 0) return bad(msg, size, "jac_rebuild_steps", "must be > 0");
    if (c->kinematic_rows < 0 || 2 * c->kinematic_rows > c->n)
        return bad(msg, size, "kinematic_rows", "must be in 0..n/2");
    if (c->jacobian_parts && c->jac_eval_steps <= 0)
        return bad(msg, size, "jac_eval_steps", "must be > 0");
    if (!(c->alpha_change_max > 0.0 && c->alpha_change_max < 1.0))
        return bad(msg, size, "alpha_change_max", "must be in (0, 1)");
    if (!(c->newton_tol > 0.0) || !isfinite(c->newton_tol))
        return bad(msg, size, "newton_tol", "must be finite and > 0");
    if (c->linsol != BDF_LINSOL_DENSE && c->linsol != BDF_LINSOL_KLU)
        return bad(msg, size, "linsol", "unknown solver");
    if (c->col_ptr) {
        if (c->nnz <= 0) return bad(msg, size, "nnz", "must be > 0 with a pattern");
        bdf_status st = check_pattern(c, msg, size);
        if (st != BDF_OK) return st;
        if (c->residual && !c->jacobian && !c->jacobian_parts)
            return bad(msg, size, "jacobian", "required with a CSC pattern");
        if (c->rhs && !c->rhs_jacobian)
            return bad(msg, size, "rhs_jacobian", "required with a CSC pattern");
    } else if (c->linsol == BDF_LINSOL_KLU) {
        return bad(msg, size, "col_ptr", "KLU needs a CSC pattern");
    }
    return BDF_OK;
}

/* ---- construction ------------------------------------------------------------ */

static void *s_alloc(bdf_allocator *a, size_t bytes)
{
    if (bytes == 0) bytes = 1;
    return a->alloc ? a->alloc(bytes, a->ctx) : malloc(bytes);
}

static void s_free(bdf_allocator *a, void *p)
{
    if (!p) return;
    if (a->free) a->free(p, a->ctx);
    else free(p);
}

void bdf_free(bdf *s)
{
    if (!s) return;
    bdf_allocator a = s->a;
    bdf_linsol_destroy(&s->ls);
    s_free(&a, s->col_ptr);
    s_free(&a, s->row_idx);
    s_free(&a, s->diag_pos);
    s_free(&a, s->atol);
    s_free(&a, s->ewt);
    s_free(&a, s->phi);
    s_free(&a, s->yy);
    s_free(&a, s->yp);
    s_free(&a, s->ee);
    s_free(&a, s->delta);
    s_free(&a, s->F);
    s_free(&a, s->tmp);
    s_free(&a, s->J);
    s_free(&a, s->JA);
    s_free(&a, s->JB);
    s_free(&a, s);
}

static double *alloc_vec(bdf *s, size_t count)
{
    double *v = s_alloc(&s->a, count * sizeof(double));
    if (v) memset(v, 0, count * sizeof(double));
    return v;
}

static int copy_pattern(bdf *s, const bdf_config *c)
{
    int n = c->n;
    s->nnz = c->nnz;
    s->col_ptr = s_alloc(&s->a, (size_t)(n + 1) * sizeof(int));
    s->row_idx = s_alloc(&s->a, (size_t)c->nnz * sizeof(int));
    if (!s->col_ptr || !s->row_idx) return -1;
    memcpy(s->col_ptr, c->col_ptr, (size_t)(n + 1) * sizeof(int));
    memcpy(s->row_idx, c->row_idx, (size_t)c->nnz * sizeof(int));
    s->cfg.col_ptr = s->col_ptr;
    s->cfg.row_idx = s->row_idx;
    if (!c->rhs) return 0;
    s->diag_pos = s_alloc(&s->a, (size_t)n * sizeof(int));
    if (!s->diag_pos) return -1;
    for (int j = 0; j < n; j++) {
        s->diag_pos[j] = -1;
        for (int p = s->col_ptr[j]; p < s->col_ptr[j + 1]; p++)
            if (s->row_idx[p] == j) s->diag_pos[j] = p;
        if (s->diag_pos[j] < 0) return -2;
    }
    return 0;
}

static bdf *new_fail(bdf *s, bdf_status *status, bdf_status st, char *msg,
                     size_t size, const char *text)
{
    if (status) *status = st;
    if (msg && size) snprintf(msg, size, "%s", text);
    bdf_free(s);
    return NULL;
}

bdf *bdf_new(const bdf_config *cfg, bdf_status *status, char *msg, size_t msg_size)
{
    bdf_status st = bdf_config_check(cfg, msg, msg_size);
    if (st != BDF_OK) {
        if (status) *status = st;
        return NULL;
    }
    bdf_allocator a = cfg->allocator;
    bdf *s = s_alloc(&a, sizeof *s);
    if (!s) return new_fail(NULL, status, BDF_ERR_ALLOC, msg, msg_size, "bdf: out of memory");
    memset(s, 0, sizeof *s);
    s->cfg = *cfg;
    s->a = a;
    int n = s->n = cfg->n;
    const char *oom = "bdf: out of memory";
    if (cfg->col_ptr) {
        int rc = copy_pattern(s, cfg);
        if (rc == -2)
            return new_fail(s, status, BDF_ERR_INPUT, msg, msg_size,
                            "bdf_config.col_ptr: explicit form needs every diagonal entry in the pattern");
        if (rc) return new_fail(s, status, BDF_ERR_ALLOC, msg, msg_size, oom);
        s->jsize = (size_t)s->nnz;
    } else {
        s->cfg.row_idx = NULL;
        if ((size_t)n > SIZE_MAX / sizeof(double) / (size_t)n) /* n x n doubles overflow */
            return new_fail(s, status, BDF_ERR_ALLOC, msg, msg_size,
                            "bdf: a dense n x n matrix is beyond the address space");
        s->jsize = (size_t)n * n;
    }
    s->atol = alloc_vec(s, n);
    s->ewt = alloc_vec(s, n);
    s->phi = alloc_vec(s, (size_t)(MXORDP1 + 1) * n);
    s->yy = alloc_vec(s, n);
    s->yp = alloc_vec(s, n);
    s->ee = alloc_vec(s, n);
    s->delta = alloc_vec(s, n);
    s->F = alloc_vec(s, n);
    s->tmp = alloc_vec(s, n);
    s->J = alloc_vec(s, s->jsize);
    if (cfg->jacobian_parts) {
        s->JA = alloc_vec(s, s->jsize);
        s->JB = alloc_vec(s, s->jsize);
    }
    if (!s->atol || !s->ewt || !s->phi || !s->yy || !s->yp || !s->ee ||
        !s->delta || !s->F || !s->tmp || !s->J ||
        (cfg->jacobian_parts && (!s->JA || !s->JB)))
        return new_fail(s, status, BDF_ERR_ALLOC, msg, msg_size, oom);
    for (int i = 0; i < n; i++)
        s->atol[i] = cfg->atol_vec ? cfg->atol_vec[i] : cfg->atol;
    s->cfg.atol_vec = s->atol;
    int rc = cfg->linsol == BDF_LINSOL_KLU
                 ? bdf_linsol_klu_init(&s->ls, n, s->col_ptr, s->row_idx, &s->a)
                 : bdf_linsol_dense_init_k(&s->ls, n, s->col_ptr, s->row_idx, &s->a,
                                           cfg->kinematic_rows);
    if (rc) return new_fail(s, status, BDF_ERR_ALLOC, msg, msg_size,
                            "bdf: linear solver setup failed (out of memory or bad pattern)");
    s->t_stop = cfg->t_stop;
    s->h_max = cfg->h_max;
    s->fail.component = -1;
    if (status) *status = BDF_OK;
    return s;
}

/* ---- callbacks ------------------------------------------------------------------ */

/* F = residual(t, y, yd); explicit form: F = yd - f(t, y).  A non-finite F
 * counts as a recoverable failure. */
static int eval_res(bdf *s, double t, const double *y, const double *yd, double *F)
{
    int rc;
    s->st.res_evals++;
    if (s->cfg.rhs) {
        rc = s->cfg.rhs(t, y, F, s->cfg.user);
        if (rc == 0)
            for (int i = 0; i < s->n; i++) F[i] = yd[i] - F[i];
    } else {
        rc = s->cfg.residual(t, y, yd, F, s->cfg.user);
    }
    if (rc == 0 && !vec_all_finite(F, s->n)) rc = 1;
    if (rc > 0) s->st.recoverable_cb_fails++;
    return rc;
}

/* Dense difference-quotient Newton matrix at (tn, yy, yp) with s->F the
 * residual there (one residual call per column). */
static int dq_jacobian(bdf *s)
{
    int n = s->n;
    double srur = sqrt(UROUND);
    for (int j = 0; j < n; j++) {
        double yj = s->yy[j], ypj = s->yp[j];
        double inc = fmax(srur * fmax(fabs(yj), fabs(s->hh * ypj)), 1.0 / s->ewt[j]);
        if (s->hh * ypj < 0.0) inc = -inc;
        inc = (yj + inc) - yj;
        s->yy[j] += inc;
        s->yp[j] += s->cj * inc;
        s->st.res_evals_dq++;
        int rc = eval_res(s, s->tn, s->yy, s->yp, s->tmp);
        s->yy[j] = yj;
        s->yp[j] = ypj;
        if (rc) return rc;
        double *col = s->J + (size_t)j * n;
        for (int i = 0; i < n; i++) col[i] = (s->tmp[i] - s->F[i]) / inc;
    }
    return 0;
}

/* J = JA + cj JB. */
static void form_from_parts(bdf *s)
{
    const double cj = s->cj;
    for (size_t p = 0; p < s->jsize; p++) s->J[p] = s->JA[p] + cj * s->JB[p];
}

/* The Newton matrix at cj.  With jacobian_parts the parts are evaluated at
 * (tn, yy, yp) only when `fresh` asks for it or they are missing or older
 * than jac_eval_steps; otherwise J is re-formed from the kept parts. */
static int eval_jac(bdf *s, int fresh)
{
    int rc;
    if (s->cfg.jacobian_parts) {
        if (fresh || !s->parts_valid || s->nst >= s->nst_parts + s->cfg.jac_eval_steps) {
            memset(s->JA, 0, s->jsize * sizeof(double));
            memset(s->JB, 0, s->jsize * sizeof(double));
            s->st.jac_evals++;
            s->parts_valid = 0;
            rc = s->cfg.jacobian_parts(s->tn, s->yy, s->yp, s->JA, s->JB, s->cfg.user);
            if (rc == 0 && (!vec_all_finite(s->JA, s->jsize) || !vec_all_finite(s->JB, s->jsize)))
                rc = 1;
            if (rc > 0) s->st.recoverable_cb_fails++;
            if (rc) return rc;
            s->parts_valid = 1;
            s->nst_parts = s->nst;
            s->jcur = 1;
            s->parts_new = 1;
        }
        if (!s->ls.setup_parts) form_from_parts(s);
        return 0;
    }
    memset(s->J, 0, s->jsize * sizeof(double));
    s->st.jac_evals++;
    s->jcur = 1;
    if (s->cfg.jacobian) {
        rc = s->cfg.jacobian(s->tn, s->yy, s->yp, s->cj, s->J, s->cfg.user);
    } else if (s->cfg.rhs_jacobian) {
        rc = s->cfg.rhs_jacobian(s->tn, s->yy, s->J, s->cfg.user);
        if (rc == 0) {
            for (size_t p = 0; p < s->jsize; p++) s->J[p] = -s->J[p];
            for (int i = 0; i < s->n; i++)
                s->J[s->diag_pos ? (size_t)s->diag_pos[i] : (size_t)i * s->n + i] += s->cj;
        }
    } else {
        rc = dq_jacobian(s);
    }
    if (rc == 0 && !vec_all_finite(s->J, s->jsize)) rc = 1;
    if (rc > 0) s->st.recoverable_cb_fails++;
    return rc;
}

/* ---- initialisation --------------------------------------------------------------- */

static void reset_method(bdf *s, double t0)
{
    s->tn = t0;
    s->nst = 0;
    s->kk = 1;
    s->kused = 0;
    s->knew = 1;
    s->hused = 0.0;
    s->phase = 0;
    s->ns = 0;
    s->ss = 20.0;
    s->cj = s->cjlast = s->cjold = 0.0;
    s->cjratio = 1.0;
    s->jac_valid = 0;
    s->parts_valid = 0;
    s->h_chosen = 0;
    s->hh = 0.0;
    s->worst = -1;
    s->initialized = 0;
    s->fail.status = BDF_OK;
    s->fail.component = -1;
    s->fail.message[0] = '\0';
    for (int j = 0; j <= MXORDP1; j++) {
        s->psi[j] = s->alpha[j] = s->sigma[j] = s->gamma[j] = 0.0;
        s->beta[j] = 1.0;
    }
}

bdf_status bdf_init(bdf *s, double t0, const double *y0, const double *yd0)
{
    if (!s) return BDF_ERR_INPUT;
    reset_method(s, t0);
    if (!isfinite(t0)) return fail_with(s, BDF_ERR_INPUT, t0, -1, "t0 is not finite");
    if (!y0) return fail_with(s, BDF_ERR_INPUT, t0, -1, "y0 is NULL");
    if (!yd0 && !s->cfg.rhs)
        return fail_with(s, BDF_ERR_INPUT, t0, -1, "yd0 is NULL (required for the implicit form)");
    for (int i = 0; i < s->n; i++)
        if (!isfinite(y0[i])) return fail_with(s, BDF_ERR_INPUT, t0, i, "y0 is not finite");
    memcpy(phi_j(s, 0), y0, (size_t)s->n * sizeof(double));
    if (yd0) {
        memcpy(phi_j(s, 1), yd0, (size_t)s->n * sizeof(double));
    } else {
        s->st.res_evals++;
        int rc = s->cfg.rhs(t0, y0, phi_j(s, 1), s->cfg.user);
        if (rc) return fail_with(s, BDF_ERR_RES_FATAL, t0, -1, "rhs failed at the initial state");
    }
    for (int i = 0; i < s->n; i++)
        if (!isfinite(phi_j(s, 1)[i]))
            return fail_with(s, BDF_ERR_INPUT, t0, i, "initial derivative is not finite");
    set_ewt(s, y0);
    s->initialized = 1;
    s->st.t = t0;
    return BDF_OK;
}

bdf_status bdf_init_history(bdf *s, double t0, double h, int k, const double *ypast)
{
    if (!s) return BDF_ERR_INPUT;
    reset_method(s, t0);
    if (!isfinite(t0) || !(h > 0.0) || !isfinite(h) || k < 1 || k > s->cfg.max_order || !ypast)
        return fail_with(s, BDF_ERR_INPUT, t0, -1, "bad bdf_init_history arguments");
    int n = s->n;
    if (!vec_all_finite(ypast, (size_t)(k + 1) * n))
        return fail_with(s, BDF_ERR_INPUT, t0, -1, "past values are not finite");
    /* at constant step the modified divided differences are backward
     * differences: phi[j] = nabla^j y_n */
    for (int j = 0; j <= k; j++) memcpy(phi_j(s, j), ypast + (size_t)j * n, (size_t)n * sizeof(double));
    for (int j = 1; j <= k; j++)
        for (int m = k; m >= j; m--) {
            double *a = phi_j(s, m), *b = phi_j(s, m - 1);
            for (int i = 0; i < n; i++) a[i] = b[i] - a[i];
        }
    for (int j = 0; j <= MXORDP1; j++) s->psi[j] = (j + 1) * h;
    s->kk = s->kused = s->knew = k;
    s->hh = s->hused = h;
    s->nst = k;
    s->phase = 1;
    s->ns = 0;
    s->h_chosen = 1;
    set_ewt(s, ypast);
    s->initialized = 1;
    s->st.t = t0;
    return BDF_OK;
}

bdf_status bdf_set_stop_time(bdf *s, double t_stop)
{
    if (!s || isnan(t_stop)) return BDF_ERR_INPUT;
    if (s->initialized && t_stop < s->tn)
        return fail_with(s, BDF_ERR_INPUT, s->tn, -1, "stop time is behind the current time");
    s->t_stop = t_stop;
    return BDF_OK;
}

bdf_status bdf_set_max_step(bdf *s, double h_max)
{
    if (!s || !(h_max >= 0.0) || !isfinite(h_max)) return BDF_ERR_INPUT;
    s->h_max = h_max;
    return BDF_OK;
}

/* ---- one step ------------------------------------------------------------------- */

/* Change the step size before a step.  Before the first step phi[1] = h yd0
 * and psi[0] = h are scaled with it. */
static void set_h(bdf *s, double hnew)
{
    if (s->nst == 0) {
        double r = hnew / s->hh;
        double *p1 = phi_j(s, 1);
        for (int i = 0; i < s->n; i++) p1[i] *= r;
        s->psi[0] = hnew;
        s->cj = 1.0 / hnew;
    }
    s->hh = hnew;
}

static void choose_h0(bdf *s, double tout)
{
    double h;
    if (s->cfg.fixed_step > 0.0) {
        h = s->cfg.fixed_step;
    } else if (s->cfg.h0 > 0.0) {
        h = s->cfg.h0;
    } else {
        double tdist = tout - s->tn;
        if (!(tdist > 0.0) || !isfinite(tdist)) tdist = isfinite(s->t_stop) ? s->t_stop - s->tn : 1.0;
        if (!(tdist > 0.0)) tdist = 1.0;
        h = 0.001 * tdist;
        double ypnorm = wrms(s, phi_j(s, 1));
        if (ypnorm > 0.5 / h) h = 0.5 / ypnorm;
    }
    if (s->h_max > 0.0 && h > s->h_max) h = s->h_max;
    s->hh = h;           /* the stop time is applied before each step */
    double *p1 = phi_j(s, 1);
    for (int i = 0; i < s->n; i++) p1[i] *= h;   /* phi[1] = h yd0 */
    s->psi[0] = h;
    s->cj = 1.0 / h;
    s->h_chosen = 1;
}

/* Update psi, alpha, beta, sigma, gamma for the step hh at order kk, cj and
 * ck; turn phi into phi* (scaled by beta). */
static void set_coeffs(bdf *s)
{
    int kk = s->kk;
    if (s->hh != s->hused || kk != s->kused) s->ns = 0;
    s->ns = s->ns + 1 < s->kused + 2 ? s->ns + 1 : s->kused + 2;
    if (kk + 1 >= s->ns) {
        double temp1 = s->hh;
        s->beta[0] = 1.0;
        s->alpha[0] = 1.0;
        s->gamma[0] = 0.0;
        s->sigma[0] = 1.0;
        for (int i = 1; i <= kk; i++) {
            double temp2 = s->psi[i - 1];
            s->psi[i - 1] = temp1;
            s->beta[i] = s->beta[i - 1] * s->psi[i - 1] / temp2;
            temp1 = temp2 + s->hh;
            s->alpha[i] = s->hh / temp1;
            s->sigma[i] = i * s->sigma[i - 1] * s->alpha[i];
            s->gamma[i] = s->gamma[i - 1] + s->alpha[i - 1] / s->hh;
        }
        s->psi[kk] = temp1;
    }
    double alphas = 0.0, alpha0 = 0.0;
    for (int i = 0; i < kk; i++) {
        alphas -= 1.0 / (i + 1);
        alpha0 -= s->alpha[i];
    }
    s->cjlast = s->cj;
    s->cj = -alphas / s->hh;
    s->ck = fabs(s->alpha[kk] + alphas - alpha0);
    if (s->ck < s->alpha[kk]) s->ck = s->alpha[kk];
    for (int i = s->ns; i <= kk; i++) {
        double *p = phi_j(s, i), b = s->beta[i];
        for (int m = 0; m < s->n; m++) p[m] *= b;
    }
}

static void predict(bdf *s)
{
    int n = s->n;
    memcpy(s->yy, phi_j(s, 0), (size_t)n * sizeof(double));
    memset(s->yp, 0, (size_t)n * sizeof(double));
    for (int j = 1; j <= s->kk; j++) {
        const double *p = phi_j(s, j);
        double g = s->gamma[j];
        for (int i = 0; i < n; i++) {
            s->yy[i] += p[i];
            s->yp[i] += g * p[i];
        }
    }
}

/* Undo set_coeffs after a failed attempt. */
static void restore(bdf *s, double saved_t)
{
    s->tn = saved_t;
    for (int j = 1; j <= s->kk; j++) s->psi[j - 1] = s->psi[j] - s->hh;
    for (int j = s->ns; j <= s->kk; j++) {
        double *p = phi_j(s, j), b = s->beta[j];
        for (int i = 0; i < s->n; i++) p[i] /= b;
    }
}

/* Build and factorise the Newton matrix at (tn, yy, yp) (s->F holds the
 * residual there).  0 ok, > 0 recoverable, < 0 fatal (status in *fatal). */
static int newton_setup(bdf *s, int fresh, double ss_after, bdf_status *fatal)
{
    int rc = eval_jac(s, fresh);
    if (rc < 0) { *fatal = BDF_ERR_JAC_FATAL; return -1; }
    if (rc > 0) return 1;
    s->st.factorizations++;
    long full = s->ls.n_full, red = s->ls.n_reduced;
    if (s->cfg.jacobian_parts && s->ls.setup_parts) {
        rc = s->ls.setup_parts(&s->ls, s->JA, s->JB, s->cj, s->parts_new);
        s->parts_new = 0;
    } else {
        rc = s->ls.setup(&s->ls, s->J);
    }
    s->st.full_factorizations += s->ls.n_full - full;
    s->st.reduced_factorizations += s->ls.n_reduced - red;
    if (rc < 0) { *fatal = BDF_ERR_LINSOL; return -1; }
    s->jac_valid = rc == 0;
    if (rc > 0) return 1;
    s->cjold = s->cj;
    s->cjratio = 1.0;
    s->ss = ss_after;
    s->nst_setup = s->nst;
    return 0;
}

/* Newton iteration for the corrector.  On entry yy, yp hold the prediction.
 * Returns 0 converged (ee = correction), > 0 recoverable, < 0 fatal. */
static int newton_solve(bdf *s, bdf_status *fatal)
{
    int n = s->n;
    const bdf_config *c = &s->cfg;
    double x = c->alpha_change_max;
    s->cjratio = s->jac_valid ? s->cj / s->cjold : 1.0;
    int call_setup = !s->jac_valid || s->nst >= s->nst_setup + c->jac_rebuild_steps ||
                     s->cjratio < (1.0 - x) / (1.0 + x) || s->cjratio > (1.0 + x) / (1.0 - x);
    /* The rate factor ss: a new cj makes the last measured rate stale for the
       old matrix (IDA: ss = 100).  A matrix rebuilt on schedule or for the
       new cj is formed from the same (or fresher) Jacobian as the one the
       rate was measured with, so it keeps that rate (at most IDA's 20, also
       when none was measured); a rebuild after a failed iteration takes 20. */
    const double ss_rebuilt = fmin(s->ss, 20.0);
    if (s->cj != s->cjlast) s->ss = 100.0;
    s->jcur = 0;
    for (;;) {
        memset(s->ee, 0, (size_t)n * sizeof(double));
        int rc = eval_res(s, s->tn, s->yy, s->yp, s->F);
        if (rc < 0) { *fatal = BDF_ERR_RES_FATAL; return -1; }
        if (rc > 0) return 1;
        if (call_setup) {
            rc = newton_setup(s, call_setup > 1, call_setup > 1 ? 20.0 : ss_rebuilt, fatal);
            if (rc) return rc;
        }
        double oldnrm = 0.0;
        int m = 0;
        for (;;) {
            s->st.newton_iters++;
            for (int i = 0; i < n; i++) s->delta[i] = -s->F[i];
            if (s->ls.solve(&s->ls, s->delta)) { *fatal = BDF_ERR_LINSOL; return -1; }
            if (s->cjratio != 1.0) {       /* stale matrix: alpha-ratio correction */
                double f = 2.0 / (1.0 + s->cjratio);
                for (int i = 0; i < n; i++) s->delta[i] *= f;
            }
            for (int i = 0; i < n; i++) {
                s->ee[i] += s->delta[i];
                s->yy[i] += s->delta[i];
                s->yp[i] += s->cj * s->delta[i];
            }
            double delnrm = wrms(s, s->delta);
            if (!isfinite(delnrm)) break;
            if (m == 0) {
                oldnrm = delnrm;
                if (delnrm <= 100.0 * UROUND * wrms(s, s->yy)) return 0;
            } else {
                double rate = m == 1 ? delnrm / oldnrm : pow(delnrm / oldnrm, 1.0 / m);
                if (rate > 0.9) break;
                s->ss = rate / (1.0 - rate);
            }
            if (s->ss * delnrm <= c->newton_tol) return 0;
            if (++m >= c->max_newton_iters) break;
            rc = eval_res(s, s->tn, s->yy, s->yp, s->F);
            if (rc < 0) { *fatal = BDF_ERR_RES_FATAL; return -1; }
            if (rc > 0) {
                s->worst = worst_component(s, s->delta);
                return 1;
            }
        }
        /* not converged: the largest update is reported if the step fails;
           with a stale matrix (or stale parts), evaluate the Jacobian afresh
           and try again */
        s->worst = worst_component(s, s->delta);
        if (s->jcur) return 1;
        call_setup = 2;
        for (int i = 0; i < n; i++) {
            s->yy[i] -= s->ee[i];
            s->yp[i] -= s->cj * s->ee[i];
        }
    }
}

/* Local error test; estimates errors at orders k-1, k (and chooses knew).
 * Returns 0 pass, 1 fail. */
static int test_error(bdf *s)
{
    int kk = s->kk, n = s->n;
    double enorm_k = wrms(s, s->ee);
    s->err_k = s->sigma[kk] * enorm_k;
    double terr_k = (kk + 1) * s->err_k;
    s->knew = kk;
    if (kk > 1) {
        double *d = s->tmp;
        const double *pk = phi_j(s, kk);
        for (int i = 0; i < n; i++) d[i] = pk[i] + s->ee[i];
        s->err_km1 = s->sigma[kk - 1] * wrms(s, d);
        double terr_km1 = kk * s->err_km1;
        if (kk > 2) {
            const double *pk1 = phi_j(s, kk - 1);
            for (int i = 0; i < n; i++) d[i] += pk1[i];
            double err_km2 = s->sigma[kk - 2] * wrms(s, d);
            double terr_km2 = (kk - 1) * err_km2;
            if (fmax(terr_km1, terr_km2) <= terr_k) s->knew = kk - 1;
        } else if (terr_km1 <= 0.5 * terr_k) {
            s->knew = kk - 1;
        }
    }
    s->err_knew = s->knew == kk - 1 ? s->err_km1 : s->err_k;
    if (s->cfg.fixed_step > 0.0) {
        s->knew = kk;
        return 0;
    }
    const int fail = s->ck * enorm_k > 1.0;
    if (fail) s->worst = worst_component(s, s->ee);   /* reported on failures */
    return fail;
}

static double limit_hmax(const bdf *s, double h)
{
    return (s->h_max > 0.0 && h > s->h_max) ? s->h_max : h;
}

/* Choose the next order among k-1, k, k+1 and the next step size. */
static void choose_next(bdf *s, int kdiff)
{
    int kk = s->kk, maxord = s->cfg.max_order, n = s->n;
    enum { LOWER, MAINTAIN, RAISE } action;
    double err_kp1 = 0.0;
    if (s->knew == kk - 1) action = LOWER;
    else if (kk == maxord || kk + 1 >= s->ns || kdiff == 1) action = MAINTAIN;
    else {
        const double *pk1 = phi_j(s, kk + 1);
        for (int i = 0; i < n; i++) s->tmp[i] = s->ee[i] - pk1[i];
        err_kp1 = wrms(s, s->tmp) / (kk + 2);
        if (kk == 1) action = err_kp1 >= 0.5 * s->err_k ? MAINTAIN : RAISE;
        else if (s->err_km1 <= fmin(s->err_k, err_kp1)) action = LOWER;
        else if (err_kp1 >= s->err_k) action = MAINTAIN;
        else action = RAISE;
    }
    double err_knew = s->err_k;
    if (action == RAISE) { s->kk++; err_knew = err_kp1; }
    else if (action == LOWER) { s->kk--; err_knew = s->err_km1; }
    double hnew = s->hh;
    /* rr = (2 err + 1e-4)^(-1/(k+1)); h doubles when rr >= 2, shrinks when
       rr <= 1 and is kept between.  The pow is skipped when the base is
       safely inside the keep band (2^-(k+1), 1): the usual case. */
    const double base = 2.0 * err_knew + 0.0001;
    static const double two_pow[BDF_MAX_ORDER + 2] = {1.0, 0.5, 0.25, 0.125, 0.0625, 0.03125, 0.015625};
    const double lo = two_pow[s->kk + 1];     /* 2^-(k+1) */
    if (!(base > lo * (1.0 + 1e-9) && base < 1.0 - 1e-9)) {
        const double rr = pow(base, -1.0 / (s->kk + 1));
        if (rr >= 2.0) hnew = limit_hmax(s, 2.0 * s->hh);
        else if (rr <= 1.0) hnew = s->hh * fmax(0.5, fmin(0.9, rr));
    }
    s->hh = hnew;
}

static void complete_step(bdf *s)
{
    int n = s->n;
    s->nst++;
    s->st.steps++;
    int kdiff = s->kk - s->kused;
    int kold = s->kused;
    s->kused = s->kk;
    s->hused = s->hh;
    s->st.steps_at_order[s->kused]++;
    s->st.time_at_order[s->kused] += s->hh;
    if (s->cfg.fixed_step > 0.0) {
        if (s->kk < s->cfg.max_order && s->nst > 1) s->kk++;
    } else {
        if (s->knew == s->kk - 1 || s->kk == s->cfg.max_order) s->phase = 1;
        if (s->phase == 0) {
            if (s->nst > 1) {
                s->kk++;
                s->hh = limit_hmax(s, 2.0 * s->hh);
            }
        } else {
            choose_next(s, kdiff);
        }
    }
    if (kold != 0 && s->kused != kold) s->st.order_changes++;
    /* save ee for a possible order increase, then update the differences */
    if (s->kused < s->cfg.max_order)
        memcpy(phi_j(s, s->kused + 1), s->ee, (size_t)n * sizeof(double));
    double *pk = phi_j(s, s->kused);
    for (int i = 0; i < n; i++) pk[i] += s->ee[i];
    for (int j = s->kused - 1; j >= 0; j--) {
        double *a = phi_j(s, j);
        const double *b = phi_j(s, j + 1);
        for (int i = 0; i < n; i++) a[i] += b[i];
    }
    set_ewt(s, phi_j(s, 0));
    s->st.order_last = s->kused;
    s->st.h_last = s->hused;
    s->st.h_next = s->hh;
    s->st.t = s->tn;
}

/* Shrink after a failed attempt; returns BDF_OK or a failure status. */
static bdf_status after_failure(bdf *s, int nflag, int *ncf, int *nef, double saved_t)
{
    const bdf_config *c = &s->cfg;
    double rr;                          /* step ratio */
    if (c->fixed_step > 0.0)
        return fail_with(s, nflag ? BDF_ERR_CONV_FAIL : BDF_ERR_TEST_FAIL, saved_t,
                         s->worst, "Newton failure with a fixed step");
    if (nflag) {
        s->st.newton_conv_fails++;
        if (++*ncf >= c->max_conv_fails)
            return fail_with(s, BDF_ERR_CONV_FAIL, saved_t, s->worst,
                             "Newton iteration (or recoverable callback failures) failed repeatedly");
        rr = 0.25;
    } else {
        s->st.err_test_fails++;
        if (++*nef >= c->max_err_fails)
            return fail_with(s, BDF_ERR_TEST_FAIL, saved_t, s->worst,
                             "error test failed repeatedly");
        if (*nef == 1) {
            s->kk = s->knew;
            rr = 0.9 * pow(2.0 * s->err_knew + 0.0001, -1.0 / (s->kk + 1));
            rr = fmax(0.25, fmin(0.9, rr));
        } else {
            s->kk = *nef == 2 ? s->knew : 1;
            rr = 0.25;
        }
    }
    s->hh *= rr;
    if (s->nst == 0) {
        s->psi[0] = s->hh;
        double *p1 = phi_j(s, 1);
        for (int i = 0; i < s->n; i++) p1[i] *= rr;
    }
    if (s->hh < c->h_min || s->hh <= 4.0 * UROUND * fabs(saved_t) || s->hh <= 0.0)
        return fail_with(s, BDF_ERR_H_MIN, saved_t, s->worst,
                         nflag ? "step size too small after Newton failures"
                               : "step size too small after error test failures");
    return BDF_OK;
}

static bdf_status one_step(bdf *s)
{
    double saved_t = s->tn;
    int ncf = 0, nef = 0;
    if (s->nst == 0) {
        s->kk = 1;
        s->kused = 0;
        s->hused = 0.0;
        s->psi[0] = s->hh;
        s->cj = 1.0 / s->hh;
        s->phase = 0;
        s->ns = 0;
    }
    for (;;) {
        set_coeffs(s);
        s->tn = saved_t + s->hh;
        predict(s);
        bdf_status fatal = BDF_OK;
        int nflag = newton_solve(s, &fatal);
        if (nflag < 0) {
            double tfail = s->tn;
            restore(s, saved_t);
            return fail_with(s, fatal, tfail, -1,
                             fatal == BDF_ERR_RES_FATAL ? "residual callback returned a fatal error"
                             : fatal == BDF_ERR_JAC_FATAL ? "Jacobian callback returned a fatal error"
                                                          : "linear solver failed");
        }
        if (nflag == 0 && test_error(s) == 0) break;
        restore(s, saved_t);
        bdf_status st = after_failure(s, nflag, &ncf, &nef, saved_t);
        if (st != BDF_OK) return st;
    }
    complete_step(s);
    return BDF_OK;
}

/* ---- drivers -------------------------------------------------------------------- */

static double tfuzz(const bdf *s)
{
    return 100.0 * UROUND * (fabs(s->tn) + fabs(s->hh));
}

/* Clamp h for the stop time and h_max, take one step. */
static bdf_status guarded_step(bdf *s)
{
    int to_stop = 0;
    if (s->cfg.fixed_step <= 0.0) {
        if (s->h_max > 0.0 && s->hh > s->h_max) set_h(s, s->h_max);
        if (s->hh < s->cfg.h_min) set_h(s, s->cfg.h_min);
    }
    if (isfinite(s->t_stop) && s->tn + s->hh >= s->t_stop - tfuzz(s)) {
        if (s->tn + s->hh != s->t_stop) set_h(s, s->t_stop - s->tn);
        to_stop = 1;
    }
    if (!isfinite(s->tn + s->hh))   /* stepped on without an end: t would overflow */
        return fail_with(s, BDF_ERR_INPUT, s->tn, -1,
                         "t + h is beyond the largest double (no stop time, no tout)");
    if (!(s->hh > 4.0 * UROUND * fabs(s->tn)))   /* t + h would not move t */
        return fail_with(s, BDF_ERR_H_MIN, s->tn,
                         worst_component(s, s->ee),
                         "step size below the roundoff level of t");
    bdf_status st = one_step(s);
    if (st == BDF_OK && to_stop && fabs(s->tn - s->t_stop) <= tfuzz(s)) {
        s->tn = s->t_stop;
        s->st.t = s->tn;
    }
    return st;
}

static bdf_status check_ready(bdf *s)
{
    if (!s) return BDF_ERR_INPUT;
    if (!s->initialized)
        return fail_with(s, BDF_ERR_NOT_INIT, s->tn, -1, "bdf_init has not succeeded");
    if (isfinite(s->t_stop) && s->t_stop < s->tn - tfuzz(s))
        return fail_with(s, BDF_ERR_INPUT, s->tn, -1, "stop time is behind the current time");
    return BDF_OK;
}

bdf_status bdf_step_to(bdf *s, double tout, double *t_reached)
{
    bdf_status st = check_ready(s);
    if (st != BDF_OK) return st;
    if (t_reached) *t_reached = s->tn;
    if (!isfinite(tout)) return fail_with(s, BDF_ERR_INPUT, s->tn, -1, "tout is not finite");
    if (tout < s->tn - s->hused - tfuzz(s))
        return fail_with(s, BDF_ERR_BAD_T, s->tn, -1, "tout is behind the last step");
    if (!s->h_chosen) choose_h0(s, tout);
    for (long nsteps = 0;; nsteps++) {
        if (tout <= s->tn + tfuzz(s)) {
            if (t_reached) *t_reached = tout;
            return (isfinite(s->t_stop) && fabs(tout - s->t_stop) <= tfuzz(s))
                       ? BDF_TSTOP_RETURN : BDF_OK;
        }
        if (isfinite(s->t_stop) && fabs(s->tn - s->t_stop) <= tfuzz(s)) {
            if (t_reached) *t_reached = s->t_stop;
            return BDF_TSTOP_RETURN;
        }
        if (nsteps >= s->cfg.max_steps)
            return fail_with(s, BDF_ERR_TOO_MUCH_WORK, s->tn, worst_component(s, s->ee),
                             "max_steps internal steps without reaching tout "
                             "(component: largest local error of the last step)");
        st = guarded_step(s);
        if (t_reached) *t_reached = s->tn;
        if (st != BDF_OK) return st;
    }
}

bdf_status bdf_step(bdf *s, double *t)
{
    bdf_status st = check_ready(s);
    if (st != BDF_OK) return st;
    if (t) *t = s->tn;
    if (isfinite(s->t_stop) && fabs(s->tn - s->t_stop) <= tfuzz(s)) return BDF_TSTOP_RETURN;
    if (!s->h_chosen) choose_h0(s, NAN);
    st = guarded_step(s);
    if (t) *t = s->tn;
    if (st == BDF_OK && isfinite(s->t_stop) && s->tn == s->t_stop) return BDF_TSTOP_RETURN;
    return st;
}

bdf_status bdf_interp(const bdf *s, double t, double *y, double *yd)
{
    if (!s || !s->initialized) return BDF_ERR_NOT_INIT;
    double fuzz = 100.0 * UROUND * (fabs(s->tn) + fabs(s->hh));
    if (!(t >= s->tn - s->hused - fuzz && t <= s->tn + fuzz)) return BDF_ERR_BAD_T;
    int n = s->n;
    if (s->nst == 0) {            /* nothing stepped yet: the initial state */
        if (y) memcpy(y, phi_j(s, 0), (size_t)n * sizeof(double));
        if (yd) {
            const double *p1 = phi_j(s, 1);
            double scale = s->h_chosen ? 1.0 / s->hh : 1.0;
            for (int i = 0; i < n; i++) yd[i] = p1[i] * scale;
        }
        return BDF_OK;
    }
    int kord = s->kused;
    double delt = t - s->tn, c = 1.0, d = 0.0, gam = delt / s->psi[0];
    if (y) memcpy(y, phi_j(s, 0), (size_t)n * sizeof(double));
    if (yd) memset(yd, 0, (size_t)n * sizeof(double));
    for (int j = 1; j <= kord; j++) {
        d = d * gam + c / s->psi[j - 1];
        c = c * gam;
        gam = (delt + s->psi[j - 1]) / s->psi[j];
        const double *p = phi_j(s, j);
        for (int i = 0; i < n; i++) {
            if (y) y[i] += c * p[i];
            if (yd) yd[i] += d * p[i];
        }
    }
    return BDF_OK;
}

double bdf_time(const bdf *s) { return s->tn; }
const double *bdf_y(const bdf *s) { return s->phi; }

void bdf_stats_get(const bdf *s, bdf_stats *out)
{
    *out = s->st;
    out->t = s->tn;
    out->h_next = s->hh;
}

const bdf_failure *bdf_last_failure(const bdf *s) { return &s->fail; }

const char *bdf_last_message(const bdf *s)
{
    return s->fail.message[0] ? s->fail.message : bdf_status_str(s->fail.status);
}
