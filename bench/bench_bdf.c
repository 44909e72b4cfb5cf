/* bench_bdf.c - dense LU vs KLU inside the BDF stepper.
 *
 * Problems:
 *   walker-like  implicit mechanical system with m degrees of freedom,
 *                y = (q, v, c): F = [qd - v; M vd + D v + K q + G(q) - Q(t);
 *                cd + c/tau - q_sel], M dense SPD (like a mass matrix of a
 *                planar linkage), K a stiff spring chain (stiffness 1e2..1e6,
 *                like a stiff foot-floor contact) with damping D = d I +
 *                beta K (stiff modes overdamped), G_i = g sin(q_i + 0.1 sum q)
 *                (couples all q, like the bias forces), c a few first-order
 *                controller states.  n = 2m + nc; the Newton matrix has
 *                dense lower blocks (about half the entries are nonzero).
 *                Sizes 18 (m = 9), 22 (+4 controller states) and 60.
 *   brusselator  1-D Brusselator chain (interleaved, bandwidth 2), n = 60,
 *                120, 200.
 * Each configuration runs `repeats` times (default 21, argv[1]); printed:
 * median wall time of one integration, steps, residual and Jacobian
 * evaluations, factorisations (KLU: of which full).  No assertions: the
 * timings are for choosing the walker's default solver. */
#include "bdf.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAXN 256

/* ---- walker-like mechanical system --------------------------------------------- */

typedef struct {
    int m, nc, n;
    double M[MAXN * MAXN];   /* [m*m] column-major mass matrix */
    double k[MAXN];          /* [m+1] spring stiffness to ground / neighbours */
    double d;                /* damping */
    double beta;             /* stiffness-proportional damping (s) */
    double g;
    double tau;
} walker;

static void walker_setup(walker *w, int m, int nc)
{
    w->m = m;
    w->nc = nc;
    w->n = 2 * m + nc;
    /* M = B^T B + m I with a fixed pseudo-random B: dense SPD */
    unsigned seed = 4711u;
    double B[MAXN * MAXN];
    for (int i = 0; i < m * m; i++) {
        seed = seed * 1103515245u + 12345u;
        B[i] = ((seed >> 8) & 0xffff) / 65536.0 - 0.5;
    }
    for (int i = 0; i < m; i++)
        for (int j = 0; j < m; j++) {
            double s = 0.0;
            for (int l = 0; l < m; l++) s += B[l + i * m] * B[l + j * m];
            w->M[i + j * m] = s + (i == j ? 1.0 : 0.0);
        }
    for (int i = 0; i <= m; i++) w->k[i] = pow(10.0, 2.0 + 4.0 * (i % 5) / 4.0);
    w->d = 5.0;
    w->beta = 0.01;          /* stiff modes overdamped, like a contact model */
    w->g = 9.81;
    w->tau = 0.05;
}

static int walker_res(double t, const double *y, const double *yd, double *F, void *u)
{
    const walker *w = u;
    int m = w->m;
    const double *q = y, *v = y + m, *c = y + 2 * m;
    const double *qd = yd, *vd = yd + m, *cd = yd + 2 * m;
    for (int i = 0; i < m; i++) F[i] = qd[i] - v[i];
    double qsum = 0.0;
    for (int i = 0; i < m; i++) qsum += q[i];
    for (int i = 0; i < m; i++) {
        double s = 0.0;
        for (int j = 0; j < m; j++) s += w->M[i + j * m] * vd[j];
        double ql = i > 0 ? q[i - 1] : 0.0, qr = i < m - 1 ? q[i + 1] : 0.0;
        double spring = w->k[i] * (q[i] - ql) - w->k[i + 1] * (qr - q[i]);
        double vl = i > 0 ? v[i - 1] : 0.0, vr = i < m - 1 ? v[i + 1] : 0.0;
        spring += w->beta * (w->k[i] * (v[i] - vl) - w->k[i + 1] * (vr - v[i]));
        double Q = sin(2.0 * 3.14159265358979 * (0.5 + 0.1 * i) * t);
        F[m + i] = s + w->d * v[i] + spring + w->g * sin(q[i] + 0.1 * qsum) - Q;
    }
    for (int l = 0; l < w->nc; l++) F[2 * m + l] = cd[l] + c[l] / w->tau - q[l % m];
    return 0;
}

/* CSC pattern of the Newton matrix (built once) */
typedef struct {
    int n, nnz;
    int cp[MAXN + 1];
    int ri[MAXN * MAXN];
    int map[MAXN * MAXN];    /* dense index (i + j n) -> CSC position or -1 */
} pattern;

static void pattern_from_dense_mask(pattern *p, int n, const unsigned char *mask)
{
    p->n = n;
    p->nnz = 0;
    for (int j = 0; j < n; j++) {
        p->cp[j] = p->nnz;
        for (int i = 0; i < n; i++) {
            p->map[i + j * n] = -1;
            if (mask[i + j * n]) {
                p->map[i + j * n] = p->nnz;
                p->ri[p->nnz++] = i;
            }
        }
    }
    p->cp[n] = p->nnz;
}

typedef struct {
    walker w;
    pattern p;
    int csc;                 /* fill CSC values instead of dense */
} walker_case;

static void put(const walker_case *wc, double *J, int i, int j, double v)
{
    int n = wc->w.n;
    if (wc->csc) J[wc->p.map[i + j * n]] += v;
    else J[i + j * n] += v;
}

static int walker_jac(double t, const double *y, const double *yd, double a, double *J, void *u)
{
    (void)t; (void)yd;
    const walker_case *wc = u;
    const walker *w = &wc->w;
    int m = w->m;
    for (int i = 0; i < m; i++) {
        put(wc, J, i, i, a);                 /* dF1/dq = a I   */
        put(wc, J, i, m + i, -1.0);          /* dF1/dv = -I    */
        double qsum = 0.0;
        for (int j = 0; j < m; j++) qsum += y[j];
        double gc = w->g * cos(y[i] + 0.1 * qsum);
        for (int j = 0; j < m; j++) put(wc, J, m + i, j, 0.1 * gc);
        put(wc, J, m + i, i, w->k[i] + w->k[i + 1] + gc);
        put(wc, J, m + i, m + i, w->beta * (w->k[i] + w->k[i + 1]));
        if (i > 0) {
            put(wc, J, m + i, i - 1, -w->k[i]);
            put(wc, J, m + i, m + i - 1, -w->beta * w->k[i]);
        }
        if (i < m - 1) {
            put(wc, J, m + i, i + 1, -w->k[i + 1]);
            put(wc, J, m + i, m + i + 1, -w->beta * w->k[i + 1]);
        }
        for (int j = 0; j < m; j++) put(wc, J, m + i, m + j, a * w->M[i + j * m]);
        put(wc, J, m + i, m + i, w->d);
    }
    for (int l = 0; l < w->nc; l++) {
        put(wc, J, 2 * m + l, 2 * m + l, a + 1.0 / w->tau);
        put(wc, J, 2 * m + l, l % m, -1.0);
    }
    return 0;
}

static void walker_pattern(walker_case *wc)
{
    int n = wc->w.n, m = wc->w.m;
    static unsigned char mask[MAXN * MAXN];
    memset(mask, 0, sizeof mask);
    for (int i = 0; i < m; i++) {
        mask[i + i * n] = mask[i + (m + i) * n] = 1;
        for (int j = 0; j < m; j++) mask[(m + i) + j * n] = 1;
        for (int j = 0; j < m; j++) mask[(m + i) + (m + j) * n] = 1;
    }
    for (int l = 0; l < wc->w.nc; l++) {
        mask[(2 * m + l) + (2 * m + l) * n] = 1;
        mask[(2 * m + l) + (l % m) * n] = 1;
    }
    pattern_from_dense_mask(&wc->p, n, mask);
}

/* ---- Brusselator chain ------------------------------------------------------- */

typedef struct {
    int nx, n;
    pattern p;
} bruss;

static int bruss_rhs(double t, const double *y, double *f, void *u)
{
    (void)t;
    const bruss *b = u;
    int nx = b->nx;
    double c = 0.02 * (nx + 1) * (nx + 1);
    for (int i = 0; i < nx; i++) {
        double ui = y[2 * i], vi = y[2 * i + 1];
        double ul = i > 0 ? y[2 * i - 2] : 1.0, ur = i < nx - 1 ? y[2 * i + 2] : 1.0;
        double vl = i > 0 ? y[2 * i - 1] : 3.0, vr = i < nx - 1 ? y[2 * i + 3] : 3.0;
        f[2 * i] = 1.0 + ui * ui * vi - 4.0 * ui + c * (ul - 2.0 * ui + ur);
        f[2 * i + 1] = 3.0 * ui - ui * ui * vi + c * (vl - 2.0 * vi + vr);
    }
    return 0;
}

static int bruss_jac(double t, const double *y, double *J, void *u)
{
    (void)t;
    const bruss *b = u;
    int nx = b->nx, n = b->n;
    double c = 0.02 * (nx + 1) * (nx + 1);
    const int *map = b->p.map;
    for (int i = 0; i < nx; i++) {
        int iu = 2 * i, iv = 2 * i + 1;
        double ui = y[iu], vi = y[iv];
        J[map[iu + iu * n]] = 2.0 * ui * vi - 4.0 - 2.0 * c;
        J[map[iu + iv * n]] = ui * ui;
        J[map[iv + iu * n]] = 3.0 - 2.0 * ui * vi;
        J[map[iv + iv * n]] = -ui * ui - 2.0 * c;
        if (i > 0) { J[map[iu + (iu - 2) * n]] = c; J[map[iv + (iv - 2) * n]] = c; }
        if (i < nx - 1) { J[map[iu + (iu + 2) * n]] = c; J[map[iv + (iv + 2) * n]] = c; }
    }
    return 0;
}

static void bruss_setup(bruss *b, int n)
{
    b->nx = n / 2;
    b->n = 2 * b->nx;
    static unsigned char mask[MAXN * MAXN];
    memset(mask, 0, sizeof mask);
    for (int j = 0; j < b->n; j++)
        for (int i = j - 2; i <= j + 2; i++)
            if (i >= 0 && i < b->n) mask[i + j * b->n] = 1;
    pattern_from_dense_mask(&b->p, b->n, mask);
}

/* ---- driver -------------------------------------------------------------------- */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int g_failed; /* a run that failed: the exit status says so */

static void report(const char *problem, int n, int nnz, const char *solver, double *times,
                   int repeats, const bdf_stats *st, int status)
{
    if (status < 0) g_failed = 1;
    qsort(times, repeats, sizeof(double), cmp_double);
    printf("%-12s %4d %6d  %-6s %10.3f %7ld %7ld %6ld %6ld %6ld  %s\n", problem, n, nnz, solver,
           1e3 * times[repeats / 2], st->steps, st->res_evals, st->jac_evals, st->factorizations,
           st->full_factorizations, status < 0 ? "FAILED" : "");
}

static void run_walker(int m, int nc, int repeats, double rtol)
{
    static walker_case wc;
    walker_setup(&wc.w, m, nc);
    walker_pattern(&wc);
    int n = wc.w.n;
    double y0[MAXN], yd0[MAXN], times[256];
    memset(y0, 0, sizeof y0);
    for (int i = 0; i < m; i++) y0[i] = 0.01 * (i + 1);
    /* consistent yd0: qd = v = 0, M vd = -(forces at t = 0), cd = q_sel */
    double F[MAXN];
    memset(yd0, 0, sizeof yd0);
    walker_res(0.0, y0, yd0, F, &wc.w);
    {   /* solve M vd = -F[m..2m) with the dense LU of the library */
        bdf_linsol ls;
        bdf_linsol_dense_init(&ls, m, NULL, NULL, NULL);
        double Mc[MAXN * MAXN];
        memcpy(Mc, wc.w.M, (size_t)m * m * sizeof(double));
        ls.setup(&ls, Mc);
        for (int i = 0; i < m; i++) yd0[m + i] = -F[m + i];
        ls.solve(&ls, yd0 + m);
        bdf_linsol_destroy(&ls);
        for (int l = 0; l < nc; l++) yd0[2 * m + l] = -F[2 * m + l];
    }
    for (int solver = 0; solver < 2; solver++) {
        bdf_config cfg = bdf_config_default();
        cfg.n = n;
        cfg.residual = walker_res;
        cfg.jacobian = walker_jac;
        cfg.user = &wc;
        cfg.rtol = rtol;
        cfg.atol = rtol * 1e-2;
        cfg.nnz = wc.p.nnz;
        cfg.col_ptr = wc.p.cp;
        cfg.row_idx = wc.p.ri;
        cfg.linsol = solver ? BDF_LINSOL_KLU : BDF_LINSOL_DENSE;
        wc.csc = 1;
        bdf_stats st;
        int status = 0;
        for (int r = 0; r < repeats; r++) {
            bdf *s = bdf_new(&cfg, NULL, NULL, 0);
            double t0 = now(), t;
            bdf_init(s, 0.0, y0, yd0);
            int rs = 0; /* this repeat's status: a failed repeat stops its own run only */
            for (int k = 1; k <= 200 && rs >= 0; k++)          /* 2 s at 100 Hz */
                rs = bdf_step_to(s, 0.01 * k, &t);
            if (rs < 0) status = rs;
            times[r] = now() - t0;
            bdf_stats_get(s, &st);
            bdf_free(s);
        }
        report(nc ? "walker+ctrl" : "walker-like", n, wc.p.nnz, solver ? "klu" : "dense", times,
               repeats, &st, status);
    }
}

/* linear solver alone on the walker-like Newton matrix: ns per factorisation
 * (refactorisation for KLU) and per solve */
static void run_linsol_only(int m, int nc, int repeats)
{
    static walker_case wc;
    walker_setup(&wc.w, m, nc);
    walker_pattern(&wc);
    wc.csc = 1;
    int n = wc.w.n;
    double y[MAXN], J[MAXN * MAXN], b[MAXN], tf[256], ts[256];
    for (int i = 0; i < n; i++) y[i] = 0.01 * i;
    memset(J, 0, sizeof J);
    walker_jac(0.0, y, y, 1e3, J, &wc);
    for (int solver = 0; solver < 2; solver++) {
        bdf_linsol ls;
        int rc = solver ? bdf_linsol_klu_init(&ls, n, wc.p.cp, wc.p.ri, NULL)
                        : bdf_linsol_dense_init(&ls, n, wc.p.cp, wc.p.ri, NULL);
        if (rc) { printf("linsol init failed\n"); return; }
        ls.setup(&ls, J);
        const int inner = 2000;
        for (int r = 0; r < repeats; r++) {
            double t0 = now();
            for (int k = 0; k < inner; k++) ls.setup(&ls, J);
            double t1 = now();
            for (int k = 0; k < inner; k++) {
                for (int i = 0; i < n; i++) b[i] = 1.0;
                ls.solve(&ls, b);
            }
            double t2 = now();
            tf[r] = (t1 - t0) / inner;
            ts[r] = (t2 - t1) / inner;
        }
        qsort(tf, repeats, sizeof(double), cmp_double);
        qsort(ts, repeats, sizeof(double), cmp_double);
        printf("linsol only  %4d %6d  %-6s factor %8.0f ns  solve %7.0f ns\n", n, wc.p.nnz,
               ls.name, 1e9 * tf[repeats / 2], 1e9 * ts[repeats / 2]);
        bdf_linsol_destroy(&ls);
    }
}

static void run_bruss(int n, int repeats, double rtol)
{
    static bruss b;
    bruss_setup(&b, n);
    double y0[MAXN], times[256];
    for (int i = 0; i < b.nx; i++) {
        y0[2 * i] = 1.0 + sin(2.0 * 3.14159265358979 * (i + 1.0) / (b.nx + 1));
        y0[2 * i + 1] = 3.0;
    }
    for (int solver = 0; solver < 2; solver++) {
        bdf_config cfg = bdf_config_default();
        cfg.n = b.n;
        cfg.rhs = bruss_rhs;
        cfg.rhs_jacobian = bruss_jac;
        cfg.user = &b;
        cfg.rtol = rtol;
        cfg.atol = rtol;
        cfg.nnz = b.p.nnz;
        cfg.col_ptr = b.p.cp;
        cfg.row_idx = b.p.ri;
        cfg.linsol = solver ? BDF_LINSOL_KLU : BDF_LINSOL_DENSE;
        bdf_stats st;
        int status = 0;
        for (int r = 0; r < repeats; r++) {
            bdf *s = bdf_new(&cfg, NULL, NULL, 0);
            double t0 = now(), t;
            bdf_init(s, 0.0, y0, NULL);
            const int rs = bdf_step_to(s, 10.0, &t);
            if (rs < 0) status = rs;
            times[r] = now() - t0;
            bdf_stats_get(s, &st);
            bdf_free(s);
        }
        report("brusselator", b.n, b.p.nnz, solver ? "klu" : "dense", times, repeats, &st, status);
    }
}

int main(int argc, char **argv)
{
    int repeats = 21;
    if (argc > 2 || (argc == 2 && !strcmp(argv[1], "--help"))) {
        fprintf(argc > 2 ? stderr : stdout, "usage: bench_bdf [REPEATS]  (1..256, default 21)\n");
        return argc > 2 ? 2 : 0;
    }
    if (argc == 2) {
        char *end;
        errno = 0;
        const long v = strtol(argv[1], &end, 10);
        if (end == argv[1] || *end || errno || v < 1 || v > 256) {
            fprintf(stderr, "bench_bdf: REPEATS '%s': not a whole number in 1..256\n", argv[1]);
            return 2;
        }
        repeats = (int)v;
    }
    double rtol = 1e-6;
    printf("bdf benchmark: rtol %g, median of %d runs (walker-like: 2 s with 100 Hz output; "
           "brusselator: t = 0..10)\n", rtol, repeats);
    printf("%-12s %4s %6s  %-6s %10s %7s %7s %6s %6s %6s\n", "problem", "n", "nnz", "solver",
           "median ms", "steps", "res", "jac", "fact", "full");
    run_walker(9, 0, repeats, rtol);
    run_walker(9, 4, repeats, rtol);
    run_walker(30, 0, repeats, rtol);
    for (int n = 60; n <= 200; n += 70) run_bruss(n, repeats, rtol);
    run_linsol_only(9, 0, repeats);
    run_linsol_only(9, 4, repeats);
    run_linsol_only(30, 0, repeats);
    if (g_failed) fprintf(stderr, "bench_bdf: a run failed (FAILED above)\n");
    return g_failed;
}
