/* test_bdf_kin.c - the dense solver's kinematic-row elimination
 * (bdf_config.kinematic_rows, bdf_linsol_dense_init_k).
 *
 * 1. The linear solver alone: for random matrices with rows i < nk equal to
 *    alpha e_i - e_{nk+i}, the reduced solve agrees with the full LU (and
 *    with the residual of J x = b) to rounding; a matrix whose first rows do
 *    not have that form is solved whole (correct answer, not the reduced
 *    formula's); reduced blocks with decoupled unknowns (a column whose only
 *    nonzero is its diagonal) agree with the full LU too, and a zero column
 *    is reported singular.
 * 2. The stepper: a damped three-mass chain in implicit second-order form
 *    (F_q = q' - v, F_v = M v' + C v + K q), integrated with and without the
 *    elimination, against the closed form of the undamped-mode decomposition
 *    at a tight tolerance: both within tolerance of the exact solution and
 *    of each other. */
#include "bdf.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "test_check.h"

static unsigned rng = 12345u;
static double urand(void)
{
    rng = rng * 1103515245u + 12345u;
    return ((rng >> 8) & 0xffffff) / (double)0x1000000 * 2.0 - 1.0;
}

/* Largest |J x - b| over the rows (J column-major n x n). */
static double residual(const double *J, int n, const double *x, const double *b)
{
    double res = 0.0;
    for (int i = 0; i < n; i++) {
        double r = -b[i];
        for (int j = 0; j < n; j++) r += J[i + j * n] * x[j];
        res = fmax(res, fabs(r));
    }
    return res;
}

/* Solve J x = b (n <= 32) with `full` (the reference LU) and `ls`, both set
 * up for J; raise *dx to the largest |x_full - x_ls| / (1 + |x_full|) and *res
 * to ls's residual over `scale`. */
static void compare_solves(bdf_linsol *full, bdf_linsol *ls, const double *J, int n,
                           const double *b, double scale, double *dx, double *res)
{
    double x1[32], x2[32];
    memcpy(x1, b, sizeof(double) * (size_t)n);
    memcpy(x2, b, sizeof(double) * (size_t)n);
    full->solve(full, x1);
    ls->solve(ls, x2);
    for (int i = 0; i < n; i++) *dx = fmax(*dx, fabs(x1[i] - x2[i]) / (1.0 + fabs(x1[i])));
    *res = fmax(*res, residual(J, n, x2, b) / scale);
}

static void test_solver(void)
{
    enum { N = 11, NK = 4 };
    double J[N * N], Jc[N * N], b[N], x2[N];
    double worst = 0.0, worst_res = 0.0;
    for (int trial = 0; trial < 200; trial++) {
        const double alpha = 10.0 + 1000.0 * fabs(urand());
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++)
                J[i + j * N] = i < NK ? (j == i ? alpha : j == NK + i ? -1.0 : 0.0)
                                      : urand() + (i == j ? 4.0 : 0.0);
        for (int i = 0; i < N; i++) b[i] = urand();
        bdf_linsol full, red;
        CHECK(bdf_linsol_dense_init(&full, N, NULL, NULL, NULL) == 0, "dense init");
        CHECK(bdf_linsol_dense_init_k(&red, N, NULL, NULL, NULL, NK) == 0, "reduced init");
        memcpy(Jc, J, sizeof J);
        CHECK(full.setup(&full, Jc) == 0 && red.setup(&red, J) == 0, "setup");
        compare_solves(&full, &red, J, N, b, 1.0, &worst, &worst_res);
        bdf_linsol_destroy(&full);
        bdf_linsol_destroy(&red);
    }
    printf("kinematic rows eliminated: reduced vs full LU %.2e, residual %.2e (200 matrices)\n",
           worst, worst_res);
    CHECK(worst < 1e-12 && worst_res < 1e-12, "reduced solve differs: %g, residual %g", worst,
          worst_res);

    /* first row not of the form (an extra entry): solved whole */
    double A[N * N];
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++)
            A[i + j * N] = i < NK ? (j == i ? 50.0 : j == NK + i ? -1.0 : 0.0)
                                  : urand() + (i == j ? 4.0 : 0.0);
    A[0 + 7 * N] = 0.5;
    for (int i = 0; i < N; i++) b[i] = urand();
    bdf_linsol red;
    CHECK(bdf_linsol_dense_init_k(&red, N, NULL, NULL, NULL, NK) == 0, "reduced init");
    CHECK(red.setup(&red, A) == 0, "setup");
    memcpy(x2, b, sizeof b);
    red.solve(&red, x2);
    const double res = residual(A, N, x2, b);
    bdf_linsol_destroy(&red);
    printf("a matrix without the form: residual %.2e\n", res);
    CHECK(res < 1e-12, "matrix without the kinematic form solved wrongly: %g", res);
    CHECK(bdf_linsol_dense_init_k(&red, N, NULL, NULL, NULL, 6) != 0, "2 nk > n accepted");

    /* decoupled unknowns: columns of the reduced block whose only nonzero
       is the diagonal (with their rows full, or empty too) are solved after
       the others; the answer is the full LU's */
    double wd = 0.0, wr = 0.0;
    for (int trial = 0; trial < 200; trial++) {
        const double alpha = 10.0 + 1000.0 * fabs(urand());
        int dec[N] = {0};
        for (int j = NK; j < N; j++) {
            const double u = urand();
            dec[j] = j >= 2 * NK && u > 0.0 ? (u > 0.5 ? 2 : 1) : 0; /* 2: row empty too */
        }
        if (trial == 0)
            for (int j = 2 * NK; j < N; j++) dec[j] = 1; /* all of the tail */
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                double v = i < NK ? (j == i ? alpha : j == NK + i ? -1.0 : 0.0)
                                  : urand() + (i == j ? 4.0 : 0.0);
                if (i >= NK && i != j && (dec[j] || dec[i] == 2)) v = 0.0;
                J[i + j * N] = v;
            }
        for (int i = 0; i < N; i++) b[i] = urand();
        bdf_linsol full, r2;
        CHECK(bdf_linsol_dense_init(&full, N, NULL, NULL, NULL) == 0, "dense init");
        CHECK(bdf_linsol_dense_init_k(&r2, N, NULL, NULL, NULL, NK) == 0, "reduced init");
        memcpy(Jc, J, sizeof J);
        CHECK(full.setup(&full, Jc) == 0 && r2.setup(&r2, J) == 0, "setup (decoupled)");
        compare_solves(&full, &r2, J, N, b, 1.0, &wd, &wr);
        bdf_linsol_destroy(&full);
        bdf_linsol_destroy(&r2);
    }
    printf("decoupled unknowns: reduced vs full LU %.2e, residual %.2e (200 matrices)\n", wd, wr);
    CHECK(wd < 1e-12 && wr < 1e-12, "decoupled solve differs: %g, residual %g", wd, wr);

    /* a decoupled column with a zero diagonal: singular, reported */
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++)
            A[i + j * N] = i < NK ? (j == i ? 50.0 : j == NK + i ? -1.0 : 0.0)
                                  : (j == N - 1 && i >= NK ? 0.0 : urand() + (i == j ? 4.0 : 0.0));
    CHECK(bdf_linsol_dense_init_k(&red, N, NULL, NULL, NULL, NK) == 0, "reduced init");
    CHECK(red.setup(&red, A) > 0, "a zero column was not reported singular");
    bdf_linsol_destroy(&red);
}

/* setup_parts: factorising JA + cj JB from the parts (the core block, the
 * tail and J[r, q] evaluated at cj from coefficients kept per pair of parts)
 * against the full LU of the formed matrix, for second-order parts (rows
 * i < NK: JA = -e_{NK+i}, JB = e_i; JB zero on the q columns of the other
 * rows, as for M v' - f(q, v)) with decoupled unknowns, at several cj per
 * pair (changed = 0 after the first); parts without the form (solved whole);
 * a decoupled unknown whose diagonal vanishes at one cj (singular there). */
static void test_parts(void)
{
    enum { N = 11, NK = 3 };
    double JA[N * N], JB[N * N], J[N * N], b[N], x2[N];
    double worst = 0.0, worst_res = 0.0;
    int reduced = 0, nsetup = 0;
    for (int trial = 0; trial < 100; trial++) {
        int dec[N] = {0};
        for (int j = 2 * NK; j < N; j++) dec[j] = urand() > 0.0;
        const int plain = trial % 10 == 9; /* row 0 not of the form */
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                double a, bb;
                if (i < NK) {
                    a = j == NK + i ? -1.0 : 0.0;
                    bb = j == i ? 1.0 : 0.0;
                } else {
                    a = urand() + (i == j ? 4.0 : 0.0);
                    bb = j < NK ? 0.0 : 0.3 * urand() + (i == j ? 2.0 : 0.0);
                    if (i != j && dec[j]) a = bb = 0.0;
                }
                JA[i + j * N] = a;
                JB[i + j * N] = bb;
            }
        if (plain) JA[0 + 8 * N] = 0.25;
        bdf_linsol full, pr;
        CHECK(bdf_linsol_dense_init_k(&pr, N, NULL, NULL, NULL, NK) == 0, "reduced init");
        CHECK(pr.setup_parts != NULL, "the dense solver with kinematic rows has setup_parts");
        for (int c = 0; c < 4; c++) {
            const double cj = (c + 1) * (5.0 + 500.0 * fabs(urand()));
            for (int p = 0; p < N * N; p++) J[p] = JA[p] + cj * JB[p];
            for (int i = 0; i < N; i++) b[i] = urand();
            CHECK(bdf_linsol_dense_init(&full, N, NULL, NULL, NULL) == 0, "dense init");
            double Jc[N * N];
            memcpy(Jc, J, sizeof J);
            const long red0 = pr.n_reduced;
            CHECK(full.setup(&full, Jc) == 0 && pr.setup_parts(&pr, JA, JB, cj, c == 0) == 0,
                  "setup (parts)");
            reduced += pr.n_reduced > red0;
            nsetup++;
            CHECK((pr.n_reduced > red0) == !plain, "trial %d: reduced %d", trial, !plain);
            compare_solves(&full, &pr, J, N, b, 1.0 + cj, &worst, &worst_res);
            bdf_linsol_destroy(&full);
        }
        bdf_linsol_destroy(&pr);
    }
    printf("setup from parts: vs full LU %.2e, residual %.2e (%d of %d setups reduced)\n", worst,
           worst_res, reduced, nsetup);
    CHECK(worst < 1e-12 && worst_res < 1e-12, "parts solve differs: %g, residual %g", worst,
          worst_res);

    /* a decoupled unknown (last column: diagonal only) whose diagonal
       A + cj B vanishes at cj = 2: singular there, solvable at cj = 3 */
    for (int j = 0; j < N; j++)
        for (int i = 0; i < N; i++) {
            JA[i + j * N] = i < NK ? (j == NK + i ? -1.0 : 0.0) : urand() + (i == j ? 4.0 : 0.0);
            JB[i + j * N] = i < NK ? (j == i ? 1.0 : 0.0) : (j >= NK && i == j ? 1.0 : 0.0);
            if (j == N - 1 && i >= NK && i != j) JA[i + j * N] = 0.0;
        }
    JA[(N - 1) + (N - 1) * N] = -2.0; /* diagonal -2 + cj */
    bdf_linsol pr;
    CHECK(bdf_linsol_dense_init_k(&pr, N, NULL, NULL, NULL, NK) == 0, "reduced init");
    CHECK(pr.setup_parts(&pr, JA, JB, 2.0, 1) > 0, "a vanishing decoupled diagonal not singular");
    CHECK(pr.setup_parts(&pr, JA, JB, 3.0, 0) == 0, "the same parts at another cj");
    for (int p = 0; p < N * N; p++) J[p] = JA[p] + 3.0 * JB[p];
    for (int i = 0; i < N; i++) b[i] = x2[i] = urand();
    pr.solve(&pr, x2);
    double res = residual(J, N, x2, b);
    CHECK(res < 1e-12, "residual after the singular cj: %g", res);
    /* a setup from a formed matrix in between (another layout): the next
       setup from the same parts, changed = 0, still solves them */
    double Jo[N * N];
    for (int p = 0; p < N * N; p++) Jo[p] = JA[p] + 7.0 * JB[p];
    Jo[(N - 2) + (N - 1) * N] = 0.5; /* the decoupled unknown read by row N - 2 */
    CHECK(pr.setup(&pr, Jo) == 0, "setup from a formed matrix");
    CHECK(pr.setup_parts(&pr, JA, JB, 3.0, 0) == 0, "the parts again");
    for (int i = 0; i < N; i++) b[i] = x2[i] = urand();
    pr.solve(&pr, x2);
    res = residual(J, N, x2, b);
    CHECK(res < 1e-12, "residual after a formed-matrix setup in between: %g", res);
    bdf_linsol_destroy(&pr);
}

/* Three unit masses, springs k to the wall and between them, light damping
 * c = eps K (modal damping ratio eps w / 2): exact solution by modes. */
#define NM 3
static const double KK[NM][NM] = {{2, -1, 0}, {-1, 2, -1}, {0, -1, 1}};
static const double EPS = 0.02;

static int chain_res(double t, const double *y, const double *yd, double *F, void *u)
{
    (void)t; (void)u;
    for (int i = 0; i < NM; i++) {
        F[i] = yd[i] - y[NM + i];
        double r = yd[NM + i];
        for (int j = 0; j < NM; j++) r += KK[i][j] * (y[j] + EPS * y[NM + j]);
        F[NM + i] = r;
    }
    return 0;
}

static int chain_jac(double t, const double *y, const double *yd, double a, double *J,
                     void *u)
{
    (void)t; (void)y; (void)yd; (void)u;
    const int n = 2 * NM;
    for (int i = 0; i < NM; i++) {
        J[i + i * n] = a;
        J[i + (NM + i) * n] = -1.0;
        J[(NM + i) + (NM + i) * n] += a;
        for (int j = 0; j < NM; j++) {
            J[(NM + i) + j * n] += KK[i][j];
            J[(NM + i) + (NM + j) * n] += EPS * KK[i][j];
        }
    }
    return 0;
}

/* Modes of KK by Jacobi rotations. */
static void modes(double w2[NM], double V[NM][NM])
{
    double A[NM][NM];
    memcpy(A, KK, sizeof A);
    for (int i = 0; i < NM; i++)
        for (int j = 0; j < NM; j++) V[i][j] = i == j;
    for (int sweep = 0; sweep < 60; sweep++)
        for (int p = 0; p < NM; p++)
            for (int q = p + 1; q < NM; q++) {
                if (fabs(A[p][q]) < 1e-300) continue;
                double th = 0.5 * atan2(2 * A[p][q], A[q][q] - A[p][p]);
                double c = cos(th), s = sin(th);
                for (int k = 0; k < NM; k++) {
                    double akp = A[k][p], akq = A[k][q];
                    A[k][p] = c * akp - s * akq;
                    A[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < NM; k++) {
                    double apk = A[p][k], aqk = A[q][k];
                    A[p][k] = c * apk - s * aqk;
                    A[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < NM; k++) {
                    double vkp = V[k][p], vkq = V[k][q];
                    V[k][p] = c * vkp - s * vkq;
                    V[k][q] = s * vkp + c * vkq;
                }
            }
    for (int i = 0; i < NM; i++) w2[i] = A[i][i];
}

static void exact(double t, const double *q0, double *q)
{
    double w2[NM], V[NM][NM];
    modes(w2, V);
    for (int i = 0; i < NM; i++) q[i] = 0.0;
    for (int m = 0; m < NM; m++) {
        double e0 = 0.0;
        for (int i = 0; i < NM; i++) e0 += V[i][m] * q0[i];
        /* x'' + eps w2 x' + w2 x = 0, x(0) = e0, x'(0) = 0 */
        const double zw = 0.5 * EPS * w2[m], wd = sqrt(w2[m] - zw * zw);
        const double x = e0 * exp(-zw * t) * (cos(wd * t) + zw / wd * sin(wd * t));
        for (int i = 0; i < NM; i++) q[i] += V[i][m] * x;
    }
}

static void run_chain(int nk, double *qend, bdf_stats *st)
{
    bdf_config cfg = bdf_config_default();
    cfg.n = 2 * NM;
    cfg.residual = chain_res;
    cfg.jacobian = chain_jac;
    cfg.rtol = 1e-10;
    cfg.atol = 1e-12;
    cfg.kinematic_rows = nk;
    bdf *s = bdf_new(&cfg, NULL, NULL, 0);
    CHECK(s, "bdf_new (kinematic rows %d)", nk);
    if (!s) return;
    const double y0[2 * NM] = {0.3, -0.1, 0.2, 0, 0, 0};
    double yd0[2 * NM];
    for (int i = 0; i < NM; i++) {
        yd0[i] = 0.0;
        double r = 0.0;
        for (int j = 0; j < NM; j++) r += KK[i][j] * y0[j];
        yd0[NM + i] = -r;
    }
    CHECK(bdf_init(s, 0.0, y0, yd0) == BDF_OK, "init");
    double t;
    CHECK(bdf_step_to(s, 20.0, &t) == BDF_OK, "step_to: %s", bdf_last_message(s));
    double y[2 * NM];
    bdf_interp(s, 20.0, y, NULL);
    memcpy(qend, y, sizeof(double) * NM);
    bdf_stats_get(s, st);
    bdf_free(s);
}

int main(void)
{
    test_solver();
    test_parts();
    const double q0[NM] = {0.3, -0.1, 0.2};
    double qe[NM], qa[NM], qb[NM];
    exact(20.0, q0, qe);
    bdf_stats sa, sb;
    run_chain(0, qa, &sa);
    run_chain(NM, qb, &sb);
    double ea = 0, eb = 0, dab = 0;
    for (int i = 0; i < NM; i++) {
        ea = fmax(ea, fabs(qa[i] - qe[i]));
        eb = fmax(eb, fabs(qb[i] - qe[i]));
        dab = fmax(dab, fabs(qa[i] - qb[i]));
    }
    printf("chain at t = 20: error full LU %.2e (%ld steps), kinematic rows eliminated %.2e "
           "(%ld steps, %ld of %ld factorisations reduced); difference %.2e\n", ea, sa.steps, eb,
           sb.steps, sb.reduced_factorizations, sb.factorizations, dab);
    CHECK(sa.reduced_factorizations == 0 && sb.reduced_factorizations == sb.factorizations &&
              sb.factorizations > 0,
          "reduced factorisations: %ld without, %ld of %ld with", sa.reduced_factorizations,
          sb.reduced_factorizations, sb.factorizations);
    CHECK(ea < 1e-7 && eb < 1e-7, "chain error %g %g", ea, eb);
    CHECK(dab < 1e-8, "with and without the elimination differ by %g", dab);
    if (failures) fprintf(stderr, "%d check(s) failed\n", failures);
    return failures ? 1 : 0;
}
