/* bdf.h - stiff variable-order (1..5), variable-step BDF integrator for
 * implicit ODEs F(t, y, yd) = 0, with a wrapper for explicit ODEs yd = f(t, y).
 *
 * Method: fixed-leading-coefficient BDF in modified-divided-difference form
 * (the formulation of DASSL/IDA), see docs/stepper.md.  Newton iteration on
 * the implicit form with a reused Newton matrix J = dF/dy + alpha dF/dyd,
 * factorised by a dense LU (hand-written, partial pivoting) or by SuiteSparse
 * KLU on a fixed CSC pattern.
 *
 * Usage (Box2D style):
 *
 *     bdf_config cfg = bdf_config_default();
 *     cfg.n = 20; cfg.residual = my_res; cfg.jacobian = my_jac; cfg.user = &model;
 *     cfg.rtol = 1e-6; cfg.atol = 1e-8;
 *     bdf_status st;
 *     bdf *s = bdf_new(&cfg, &st, NULL, 0);
 *     bdf_init(s, 0.0, y0, yd0);
 *     for (k = 1; k <= 100; k++) {
 *         double t;
 *         st = bdf_step_to(s, 0.01 * k, &t);      // 100 Hz output
 *         if (st < 0) { puts(bdf_last_message(s)); break; }
 *         bdf_interp(s, t, y, yd);
 *     }
 *     bdf_free(s);
 *
 * Units: t and h are in the user's time unit (seconds in the walker); y, yd in
 * the user's units; tolerances in units of y.  Integration runs forward in t.
 *
 * Memory: every array is allocated in bdf_new() through cfg.allocator; the
 * stepping functions (bdf_init, bdf_step, bdf_step_to, bdf_interp, ...) never
 * allocate.  Exception, inside SuiteSparse: KLU allocates its numeric factors
 * in its first full factorisation (first Newton-matrix setup after bdf_new)
 * and again only when a refactorisation reports a bad pivot and a full
 * factorisation is redone (counted in bdf_stats.full_factorizations).
 *
 * Threads: a bdf object is used by one thread at a time; distinct objects are
 * independent (no globals).
 */
#ifndef GAIT_BDF_H
#define GAIT_BDF_H

#include <stddef.h>

#define BDF_MAX_ORDER 5

/* ---- status ------------------------------------------------------------ */

typedef enum bdf_status {
    BDF_OK = 0,                /* success; t_reached == tout                    */
    BDF_TSTOP_RETURN = 1,      /* success; stopped exactly at the stop time     */
    BDF_ERR_INPUT = -1,        /* invalid configuration or argument             */
    BDF_ERR_ALLOC = -2,        /* allocation failed in bdf_new                  */
    BDF_ERR_NOT_INIT = -3,     /* bdf_init not called (or it failed)            */
    BDF_ERR_TOO_MUCH_WORK = -4,/* cfg.max_steps internal steps, tout not reached */
    BDF_ERR_TEST_FAIL = -5,    /* error test failed cfg.max_err_fails times     */
    BDF_ERR_CONV_FAIL = -6,    /* Newton failed cfg.max_conv_fails times        */
    BDF_ERR_H_MIN = -7,        /* step fell below cfg.h_min or roundoff level   */
    BDF_ERR_RES_FATAL = -8,    /* residual / rhs callback returned < 0          */
    BDF_ERR_JAC_FATAL = -9,    /* Jacobian callback returned < 0                */
    BDF_ERR_LINSOL = -10,      /* linear solver failed unrecoverably            */
    BDF_ERR_BAD_T = -11        /* t outside the interpolation window / behind   */
} bdf_status;

/* Static human-readable text for a status. */
const char *bdf_status_str(bdf_status st);

/* ---- callbacks ----------------------------------------------------------- */
/* All return 0 on success, > 0 for a recoverable failure (the step is cut and
 * retried), < 0 for a fatal failure (integration stops with a status).  In
 * bdf_init there is no step to cut: the explicit form's rhs returning > 0 at
 * the initial point is BDF_ERR_RES_FATAL there.                              */

/* Implicit form: F(t, y, yd) -> F.  y, yd, F: [n]. */
typedef int (*bdf_residual_fn)(double t, const double *y, const double *yd,
                               double *F, void *user);

/* Newton matrix J = dF/dy + alpha * dF/dyd at (t, y, yd); alpha in 1/time.
 * Storage: dense column-major [n*n] (J[i + j*n] = row i, column j) when
 * cfg.col_ptr == NULL, else the values [nnz] of the CSC pattern given in the
 * config (J[p] is row row_idx[p] of the column c with col_ptr[c] <= p <
 * col_ptr[c+1]).  J is zeroed before the call. */
typedef int (*bdf_jacobian_fn)(double t, const double *y, const double *yd,
                               double alpha, double *J, void *user);

/* The Newton matrix in two parts, J = A + alpha B with A = dF/dy and
 * B = dF/dyd at (t, y, yd), same storage as bdf_jacobian_fn (both zeroed
 * before the call).  The stepper keeps A and B and re-forms J for a new
 * alpha without calling back (CVODE's reuse of J across gamma changes). */
typedef int (*bdf_jacobian_parts_fn)(double t, const double *y, const double *yd,
                                     double *A, double *B, void *user);

/* Explicit form: ydot = f(t, y).  y, ydot: [n]. */
typedef int (*bdf_rhs_fn)(double t, const double *y, double *ydot, void *user);

/* df/dy for the explicit form, same storage rules as bdf_jacobian_fn (the
 * CSC pattern must then contain every diagonal entry).  J is zeroed first. */
typedef int (*bdf_rhs_jac_fn)(double t, const double *y, double *J, void *user);

/* ---- allocator hook ------------------------------------------------------ */

typedef struct bdf_allocator {
    void *(*alloc)(size_t bytes, void *ctx);   /* NULL: malloc              */
    void (*free)(void *p, void *ctx);          /* NULL: free                */
    void *ctx;
} bdf_allocator;

/* ---- linear solvers ------------------------------------------------------ */

typedef enum bdf_linsol_kind {
    BDF_LINSOL_DENSE = 0,      /* hand-written LU with partial pivoting       */
    BDF_LINSOL_KLU = 1         /* SuiteSparse KLU, needs the CSC pattern       */
} bdf_linsol_kind;

/* A linear solver behind setup/solve pointers.  The matrix handed to setup is
 * in the Jacobian storage described above (dense [n*n] or CSC values [nnz]). */
typedef struct bdf_linsol {
    const char *name;
    /* factorise J: 0 ok, > 0 singular (recoverable: step is cut), < 0 fatal */
    int (*setup)(struct bdf_linsol *ls, const double *J);
    /* optional (NULL: the stepper forms J = JA + cj JB and calls setup):
       factorise JA + cj JB from the Jacobian parts (dense storage);
       `changed`: JA, JB differ from the previous call's.  Same returns. */
    int (*setup_parts)(struct bdf_linsol *ls, const double *JA, const double *JB, double cj,
                       int changed);
    /* solve J x = b in place (b: [n]); 0 ok, < 0 fatal */
    int (*solve)(struct bdf_linsol *ls, double *b);
    void (*destroy)(struct bdf_linsol *ls);
    void *impl;
    long n_setups;             /* factorisations (full or refactor)           */
    long n_full;               /* full factorisations (KLU: klu_factor calls) */
    long n_reduced;            /* dense with kinematic rows: setups that eliminated them */
} bdf_linsol;

/* Create a solver for an n x n matrix; col_ptr/row_idx: CSC pattern ([n+1],
 * [nnz]) or NULL for dense storage (KLU requires the pattern).  The pattern is
 * copied.  Return 0 on success, < 0 on failure (ls left empty). */
int bdf_linsol_dense_init(bdf_linsol *ls, int n, const int *col_ptr,
                          const int *row_idx, const bdf_allocator *a);
int bdf_linsol_klu_init(bdf_linsol *ls, int n, const int *col_ptr,
                        const int *row_idx, const bdf_allocator *a);
/* The dense LU with nk kinematic rows (bdf_config.kinematic_rows): when rows
 * i < nk of the matrix are exactly alpha e_i - e_{nk+i} (residual rows
 * F_i = yd_i - y_{nk+i}, a second-order system's q' = v), they are eliminated
 * (x_i = (b_i + x_{nk+i}) / alpha) and the (n-nk)-square Schur complement is
 * factorised; a matrix without that form is factorised whole.  2 nk <= n. */
int bdf_linsol_dense_init_k(bdf_linsol *ls, int n, const int *col_ptr,
                            const int *row_idx, const bdf_allocator *a, int nk);
void bdf_linsol_destroy(bdf_linsol *ls);

/* ---- configuration ------------------------------------------------------- */

typedef struct bdf_config {
    int n;                       /* number of unknowns, > 0                     */
    /* problem: set residual (implicit) OR rhs (explicit), not both */
    bdf_residual_fn residual;
    bdf_jacobian_fn jacobian;    /* NULL: dense difference quotients (dense only) */
    bdf_jacobian_parts_fn jacobian_parts; /* instead of jacobian: A and B kept
                                    and re-formed for each new alpha          */
    bdf_rhs_fn rhs;
    bdf_rhs_jac_fn rhs_jacobian; /* NULL: dense difference quotients (dense only) */
    void *user;                  /* passed to every callback                    */

    /* Jacobian storage / linear solver */
    bdf_linsol_kind linsol;      /* default BDF_LINSOL_DENSE                    */
    int nnz;                     /* entries of the CSC pattern                  */
    const int *col_ptr;          /* [n+1] or NULL (dense storage); copied       */
    const int *row_idx;          /* [nnz], sorted or not, no duplicates; copied */
    int kinematic_rows;          /* dense solver: rows i < this of F are
                                    yd_i - y_{k+i} (k = this), eliminated in
                                    the linear solve (bdf_linsol_dense_init_k);
                                    0 (default): none                          */

    /* error control: weight_i = 1 / (rtol |y_i| + atol_i) */
    double rtol;                 /* > 0, default 1e-6                           */
    double atol;                 /* > 0, used when atol_vec == NULL; default 1e-8 */
    const double *atol_vec;      /* [n] per-component atol (> 0) or NULL; copied */

    /* step size (time units) */
    double h0;                   /* initial step, 0 = automatic (>= 0)         */
    double h_min;                /* minimum |h| (>= 0), default 0               */
    double h_max;                /* maximum |h|, 0 = unlimited (>= 0)           */
    double t_stop;               /* never step past this; INFINITY = none       */

    int max_order;               /* 1..5, default 5                             */
    double fixed_step;           /* testing: > 0 = constant step, no error test,
                                    order raised to max_order and kept          */
    int max_steps;               /* internal steps per bdf_step_to call (10000) */
    int max_newton_iters;        /* per Newton solve (4)                        */
    int max_conv_fails;          /* Newton failures per step (10)               */
    int max_err_fails;           /* error test failures per step (10)           */
    int jac_rebuild_steps;       /* rebuild the Newton matrix at least every ... steps (20) */
    int jac_eval_steps;          /* with jacobian_parts: evaluate A, B again at
                                    the first Newton-matrix rebuild this many
                                    steps after the last evaluation (25), and
                                    after a Newton failure with parts not
                                    evaluated in that solve                  */
    double alpha_change_max;     /* rebuild when alpha/alpha_used is outside
                                    [(1-x)/(1+x), (1+x)/(1-x)], x default 0.25   */
    double newton_tol;           /* Newton tolerance in the error norm (0.33)   */

    bdf_allocator allocator;     /* all allocations of bdf_new go through it    */
} bdf_config;

bdf_config bdf_config_default(void);

/* Validate a configuration; on error returns BDF_ERR_INPUT and writes one line
 * naming the field into msg (if msg != NULL). */
bdf_status bdf_config_check(const bdf_config *cfg, char *msg, size_t msg_size);

/* ---- stepper ------------------------------------------------------------- */

typedef struct bdf bdf;

/* Allocate a stepper (all workspace).  Returns NULL on failure with *status
 * (optional) set and a message written into msg (optional). */
bdf *bdf_new(const bdf_config *cfg, bdf_status *status, char *msg, size_t msg_size);
void bdf_free(bdf *s);

/* Start (or restart, e.g. after an event) at t0 with y0 [n] and yd0 [n].  For
 * the implicit form yd0 must be consistent (F(t0, y0, yd0) = 0).  For the
 * explicit form yd0 may be NULL (computed as f(t0, y0)).  Resets the history
 * and the per-run step size, keeps the counters and the factorisation. */
bdf_status bdf_init(bdf *s, double t0, const double *y0, const double *yd0);

/* Testing: start at order k (1..max_order) with constant step h from exact
 * past values ypast [(k+1)*n]: ypast[j*n + i] = y_i(t0 - j*h), j = 0..k. */
bdf_status bdf_init_history(bdf *s, double t0, double h, int k, const double *ypast);

/* Stop time: no step goes past t_stop (INFINITY clears it). */
bdf_status bdf_set_stop_time(bdf *s, double t_stop);
bdf_status bdf_set_max_step(bdf *s, double h_max);

/* Advance until the solution is available at tout (tout inside the last
 * step), or until the stop time if that comes first.  *t_reached is tout on
 * BDF_OK, the stop time on BDF_TSTOP_RETURN, the last good time on failure.
 * Get the values with bdf_interp(s, *t_reached, y, yd). */
bdf_status bdf_step_to(bdf *s, double tout, double *t_reached);

/* Take exactly one internal step (respecting the stop time); *t = new time. */
bdf_status bdf_step(bdf *s, double *t);

/* Dense output: y, yd [n] (either may be NULL) at any t in the last step
 * [t_n - h_used, t_n] (a roundoff fuzz is allowed at both ends). */
bdf_status bdf_interp(const bdf *s, double t, double *y, double *yd);

/* Current time and state (the end of the last step); pointers into s, [n]. */
double bdf_time(const bdf *s);
const double *bdf_y(const bdf *s);

typedef struct bdf_stats {
    long steps;                  /* accepted steps                              */
    long res_evals;              /* residual (or rhs) calls, including the ones
                                    for difference-quotient Jacobians          */
    long res_evals_dq;           /* ... of which for difference quotients       */
    long jac_evals;              /* Jacobian evaluations (callback or difference
                                    quotients); with jacobian_parts fewer than
                                    the Newton-matrix builds (factorizations)  */
    long factorizations;         /* linear-solver setups                         */
    long full_factorizations;    /* KLU: klu_factor calls (others refactor)      */
    long reduced_factorizations; /* kinematic rows eliminated (kinematic_rows)   */
    long newton_iters;
    long newton_conv_fails;      /* failed Newton solves (incl. recoverable
                                    callback failures)                          */
    long err_test_fails;
    long order_changes;
    long recoverable_cb_fails;   /* callbacks that returned > 0 or non-finite F */
    long steps_at_order[BDF_MAX_ORDER + 1];   /* [k] accepted steps at order k   */
    double time_at_order[BDF_MAX_ORDER + 1];  /* [k] time covered at order k      */
    int order_last;              /* order of the last step                       */
    double h_last;               /* size of the last step                        */
    double h_next;               /* step size planned next                       */
    double t;                    /* current time t_n                             */
} bdf_stats;

void bdf_stats_get(const bdf *s, bdf_stats *out);

/* After a failure: status, time, step size, worst component (index with the
 * largest weighted error or Newton update, -1 if none) and a message. */
typedef struct bdf_failure {
    bdf_status status;
    double t;
    double h;
    int component;
    char message[256];
} bdf_failure;

const bdf_failure *bdf_last_failure(const bdf *s);
const char *bdf_last_message(const bdf *s);

#endif /* GAIT_BDF_H */
