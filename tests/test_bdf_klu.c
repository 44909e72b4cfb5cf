/* test_bdf_klu.c - the KLU and dense linear solvers.
 * 1. Direct: both solvers on a sparse matrix that needs pivoting; the oracle
 *    is the residual |A x - b| and agreement of the two solutions.  KLU's
 *    refactorisation fall back: new values that make the old pivot zero must
 *    trigger a full klu_factor and still solve correctly.
 * 2. Stepper: the 1-D Brusselator chain (Hairer-Wanner II, BRUSS; N = 60 grid
 *    points, 120 unknowns interleaved (u_i, v_i), bandwidth 2) integrated to
 *    t = 10 with KLU and with the dense LU on the same CSC Jacobian, with the
 *    dense LU on difference quotients (no pattern), and in implicit form with
 *    KLU.  KLU and dense must agree far below the tolerance (same steps, the
 *    LU roundoff differs), and all must be close to a run at a 1000x tighter
 *    tolerance (global error, measured ~25 x tol on this oscillating chain,
 *    limit 50); KLU must refactor (one full factorisation). */
#include "bdf.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "test_check.h"

/* ---- direct solver test ---------------------------------------------------- */

static void csc_matvec(int n, const int *cp, const int *ri, const double *v,
                       const double *x, double *y)
{
    memset(y, 0, (size_t)n * sizeof(double));
    for (int j = 0; j < n; j++)
        for (int p = cp[j]; p < cp[j + 1]; p++) y[ri[p]] += v[p] * x[j];
}

static void test_direct(void)
{
    enum { N = 30 };
    /* pattern: tridiagonal plus column 0 full; diagonal of rows 3k is zero so
     * pivoting is needed */
    int cp[N + 1], ri[4 * N];
    double v[4 * N];
    int nnz = 0;
    unsigned seed = 12345u;
    for (int j = 0; j < N; j++) {
        cp[j] = nnz;
        for (int i = 0; i < N; i++) {
            int in = (j == 0) || (abs(i - j) <= 1);
            if (!in) continue;
            seed = seed * 1103515245u + 12345u;
            double r = ((seed >> 8) & 0xffff) / 65536.0 - 0.5;
            double val = (i == j) ? ((i % 3 == 0 && i > 0) ? 0.0 : 4.0 + r) : 1.0 + r;
            ri[nnz] = i;
            v[nnz++] = val;
        }
    }
    cp[N] = nnz;
    double b[N], xd[N], xk[N], r[N];
    for (int i = 0; i < N; i++) b[i] = sin(i + 1.0);
    bdf_linsol d, k;
    CHECK(bdf_linsol_dense_init(&d, N, cp, ri, NULL) == 0, "dense init");
    CHECK(bdf_linsol_klu_init(&k, N, cp, ri, NULL) == 0, "klu init");
    for (int round = 0; round < 3; round++) {
        if (round == 2) {
            /* swap values so the diagonal entry of column 1 becomes 0: the
             * KLU pivot order chosen in round 0 goes bad */
            for (int p = cp[1]; p < cp[2]; p++) v[p] = (ri[p] == 1) ? 0.0 : 5.0;
        }
        memcpy(xd, b, sizeof b);
        memcpy(xk, b, sizeof b);
        CHECK(d.setup(&d, v) == 0 && d.solve(&d, xd) == 0, "dense solve");
        CHECK(k.setup(&k, v) == 0 && k.solve(&k, xk) == 0, "klu solve");
        double rd = 0, rk = 0, diff = 0;
        csc_matvec(N, cp, ri, v, xd, r);
        for (int i = 0; i < N; i++) rd = fmax(rd, fabs(r[i] - b[i]));
        csc_matvec(N, cp, ri, v, xk, r);
        for (int i = 0; i < N; i++) rk = fmax(rk, fabs(r[i] - b[i]));
        for (int i = 0; i < N; i++) diff = fmax(diff, fabs(xd[i] - xk[i]));
        printf("direct round %d: residual dense %.1e, klu %.1e, |x_dense - x_klu| %.1e, "
               "klu full factorisations %ld of %ld\n", round, rd, rk, diff, k.n_full, k.n_setups);
        CHECK(rd < 1e-12 && rk < 1e-12 && diff < 1e-12, "solutions disagree");
    }
    CHECK(k.n_full == 1 && k.n_setups == 3,
          "expected refactorisations only (full %ld, setups %ld)", k.n_full, k.n_setups);
    /* fall back: a full 2x2 matrix first factorised with diagonal pivots,
     * then given a zero (0,0) entry: the refactorisation meets a zero pivot
     * and a full factorisation (new pivot order) must take over */
    {
        int cp2[3] = {0, 2, 4}, ri2[4] = {0, 1, 0, 1};
        double a1[4] = {2.0, 1.0, 1.0, 2.0}, a2[4] = {0.0, 1.0, 1.0, 0.0};
        double x2[2] = {1.0, 2.0};
        bdf_linsol k2;
        CHECK(bdf_linsol_klu_init(&k2, 2, cp2, ri2, NULL) == 0, "klu init 2x2");
        CHECK(k2.setup(&k2, a1) == 0, "klu 2x2 first factor");
        CHECK(k2.setup(&k2, a2) == 0 && k2.solve(&k2, x2) == 0, "klu 2x2 after bad pivot");
        /* [0 1; 1 0] x = (1, 2) -> x = (2, 1) */
        printf("klu fall back: full factorisations %ld of %ld setups, x = (%g, %g)\n",
               k2.n_full, k2.n_setups, x2[0], x2[1]);
        CHECK(k2.n_full == 2, "no full factorisation after a bad pivot (%ld)", k2.n_full);
        CHECK(fabs(x2[0] - 2.0) < 1e-14 && fabs(x2[1] - 1.0) < 1e-14, "wrong solution");
        bdf_linsol_destroy(&k2);
    }
    /* a singular matrix is a recoverable failure */
    double z[4 * N];
    memset(z, 0, sizeof z);
    CHECK(d.setup(&d, z) > 0, "dense: singular not reported");
    bdf_linsol_destroy(&d);
    bdf_linsol_destroy(&k);
}

/* ---- Brusselator chain ------------------------------------------------------ */

enum { NX = 60, NB = 2 * NX };
static const double ALPHA = 0.02;

static int bruss_rhs(double t, const double *y, double *f, void *u)
{
    (void)t; (void)u;
    double c = ALPHA * (NX + 1) * (NX + 1);
    for (int i = 0; i < NX; i++) {
        double ui = y[2 * i], vi = y[2 * i + 1];
        double ul = i > 0 ? y[2 * i - 2] : 1.0, ur = i < NX - 1 ? y[2 * i + 2] : 1.0;
        double vl = i > 0 ? y[2 * i - 1] : 3.0, vr = i < NX - 1 ? y[2 * i + 3] : 3.0;
        f[2 * i] = 1.0 + ui * ui * vi - 4.0 * ui + c * (ul - 2.0 * ui + ur);
        f[2 * i + 1] = 3.0 * ui - ui * ui * vi + c * (vl - 2.0 * vi + vr);
    }
    return 0;
}

/* CSC pattern: column j holds rows j-2..j+2 (interleaved band) */
static int PCP[NB + 1], PRI[5 * NB], PNNZ;

static void build_pattern(void)
{
    PNNZ = 0;
    for (int j = 0; j < NB; j++) {
        PCP[j] = PNNZ;
        for (int i = j - 2; i <= j + 2; i++)
            if (i >= 0 && i < NB) PRI[PNNZ++] = i;
    }
    PCP[NB] = PNNZ;
}

static double *entry(double *J, int i, int j)
{
    for (int p = PCP[j]; p < PCP[j + 1]; p++)
        if (PRI[p] == i) return J + p;
    return NULL;
}

/* df/dy on the pattern */
static int bruss_jac(double t, const double *y, double *J, void *u)
{
    (void)t; (void)u;
    double c = ALPHA * (NX + 1) * (NX + 1);
    for (int i = 0; i < NX; i++) {
        int iu = 2 * i, iv = 2 * i + 1;
        double ui = y[iu], vi = y[iv];
        *entry(J, iu, iu) = 2.0 * ui * vi - 4.0 - 2.0 * c;
        *entry(J, iu, iv) = ui * ui;
        *entry(J, iv, iu) = 3.0 - 2.0 * ui * vi;
        *entry(J, iv, iv) = -ui * ui - 2.0 * c;
        if (i > 0) { *entry(J, iu, iu - 2) = c; *entry(J, iv, iv - 2) = c; }
        if (i < NX - 1) { *entry(J, iu, iu + 2) = c; *entry(J, iv, iv + 2) = c; }
    }
    return 0;
}

/* implicit form F = yd - f(y), Newton matrix alpha I - df/dy */
static int bruss_res(double t, const double *y, const double *yd, double *F, void *u)
{
    int rc = bruss_rhs(t, y, F, u);
    for (int i = 0; i < NB; i++) F[i] = yd[i] - F[i];
    return rc;
}

static int bruss_res_jac(double t, const double *y, const double *yd, double a,
                         double *J, void *u)
{
    (void)yd;
    int rc = bruss_jac(t, y, J, u);
    for (int p = 0; p < PNNZ; p++) J[p] = -J[p];
    for (int i = 0; i < NB; i++) *entry(J, i, i) += a;
    return rc;
}

enum { NOUT = 10 };

typedef enum { KLU_EXPLICIT, DENSE_CSC, DENSE_DQ, KLU_IMPLICIT } variant;

static void run_bruss(variant var, double rtol, double out[NOUT][NB], bdf_stats *stats)
{
    bdf_config cfg = bdf_config_default();
    cfg.n = NB;
    cfg.rtol = rtol;
    cfg.atol = rtol;
    if (var == KLU_IMPLICIT) {
        cfg.residual = bruss_res;
        cfg.jacobian = bruss_res_jac;
    } else {
        cfg.rhs = bruss_rhs;
        cfg.rhs_jacobian = var == DENSE_DQ ? NULL : bruss_jac;
    }
    if (var != DENSE_DQ) {
        cfg.nnz = PNNZ;
        cfg.col_ptr = PCP;
        cfg.row_idx = PRI;
    }
    cfg.linsol = (var == KLU_EXPLICIT || var == KLU_IMPLICIT) ? BDF_LINSOL_KLU : BDF_LINSOL_DENSE;
    char msg[200];
    bdf_status st;
    bdf *s = bdf_new(&cfg, &st, msg, sizeof msg);
    CHECK(s, "bdf_new: %s", msg);
    if (!s) return;
    double y0[NB], yd0[NB];
    for (int i = 0; i < NX; i++) {
        double x = (i + 1.0) / (NX + 1);
        y0[2 * i] = 1.0 + sin(2.0 * 3.14159265358979323846 * x);
        y0[2 * i + 1] = 3.0;
    }
    bruss_rhs(0.0, y0, yd0, NULL);
    CHECK(bdf_init(s, 0.0, y0, yd0) == BDF_OK, "init");
    for (int k = 0; k < NOUT; k++) {
        double t;
        st = bdf_step_to(s, k + 1.0, &t);
        CHECK(st == BDF_OK, "bruss variant %d: %s", (int)var, bdf_last_message(s));
        bdf_interp(s, t, out[k], NULL);
    }
    bdf_stats_get(s, stats);
    bdf_free(s);
}

static double max_mixed_diff(double a[NOUT][NB], double b[NOUT][NB], double rtol)
{
    double e = 0.0;
    for (int k = 0; k < NOUT; k++)
        for (int i = 0; i < NB; i++)
            e = fmax(e, fabs(a[k][i] - b[k][i]) / (rtol + rtol * fabs(b[k][i])));
    return e;
}

static double out_ref[NOUT][NB], out_v[4][NOUT][NB];

static void test_bruss(void)
{
    const double rtol = 1e-6;
    const char *names[4] = {"KLU, explicit", "dense, CSC Jacobian", "dense, difference quotients",
                            "KLU, implicit"};
    bdf_stats st_ref, st[4];
    build_pattern();
    run_bruss(KLU_EXPLICIT, rtol * 1e-3, out_ref, &st_ref);
    for (int v = 0; v < 4; v++) {
        run_bruss((variant)v, rtol, out_v[v], &st[v]);
        double e = max_mixed_diff(out_v[v], out_ref, rtol);
        printf("bruss %-28s: steps %ld res %ld jac %ld fact %ld (full %ld), "
               "max diff to tight run %.2f x tol\n", names[v], st[v].steps, st[v].res_evals,
               st[v].jac_evals, st[v].factorizations, st[v].full_factorizations, e);
        CHECK(e < 50.0, "%s: differs from the tight run by %.2f x tol", names[v], e);
    }
    double ekd = max_mixed_diff(out_v[KLU_EXPLICIT], out_v[DENSE_CSC], rtol);
    double eki = max_mixed_diff(out_v[KLU_EXPLICIT], out_v[KLU_IMPLICIT], rtol);
    printf("bruss KLU vs dense (same Jacobian): max diff %.2e x tol; explicit vs implicit %.2e x tol\n",
           ekd, eki);
    CHECK(ekd < 1.0, "KLU and dense trajectories differ by %.2f x tol", ekd);
    CHECK(eki < 1.0, "explicit and implicit forms differ by %.2f x tol", eki);
    CHECK(st[KLU_EXPLICIT].full_factorizations == 1,
          "KLU did %ld full factorisations (expected 1, then refactor)",
          st[KLU_EXPLICIT].full_factorizations);
    CHECK(st[KLU_EXPLICIT].factorizations > 1, "no refactorisation exercised");
}

int main(void)
{
    test_direct();
    test_bruss();
    if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
    return failures ? 1 : 0;
}
