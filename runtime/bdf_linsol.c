/* bdf_linsol.c - linear solvers for the BDF Newton matrix: a hand-written
 * dense LU with partial pivoting, and SuiteSparse KLU on a fixed CSC pattern
 * (klu_analyze once, klu_factor the first time, klu_refactor afterwards with
 * a fall back to klu_factor when the refactorisation reports a bad pivot). */
#include "bdf.h"

#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <klu.h>

static void *ls_alloc(const bdf_allocator *a, size_t bytes)
{
    if (bytes == 0) bytes = 1;
    return (a && a->alloc) ? a->alloc(bytes, a->ctx) : malloc(bytes);
}

static void ls_free(const bdf_allocator *a, void *p)
{
    if (!p) return;
    if (a && a->free) a->free(p, a->ctx);
    else free(p);
}

/* ---- dense LU ------------------------------------------------------------ */

typedef struct dense_impl {
    bdf_allocator a;
    int n;
    int nnz;          /* 0 for dense input                                 */
    int *col_ptr;     /* [n+1] CSC input pattern or NULL                   */
    int *row_idx;     /* [nnz]                                             */
    double *lu;       /* [n*n] column-major factors, L unit lower, U upper */
    int *piv;         /* [n] row swapped with row k at step k              */
    /* kinematic rows (bdf_config.kinematic_rows = nk > 0): rows i < nk of J
       are cj e_i - e_{nk+i} (F_i = yd_i - y_{nk+i}); they are eliminated and
       the (n-nk) x (n-nk) Schur complement S is factorised instead */
    int nk;
    int reduced;      /* the last setup used S (the rows had the form)     */
    double cj;
    double *s;        /* [(n-nk)^2] S (split_setup factorises its core)    */
    /* decoupled unknowns of S: a column whose only nonzero is its diagonal
       (an unknown no other equation reads, e.g. a quadrature or a held
       controller state) is solved after the others by its own row,
       x_j = (b_j - sum_i S_ji x_i) / S_jj; the coupled ones ("core") are
       factorised alone (all of S when none is decoupled), in d->sc */
    int mc, mt;
    int *core, *tail; /* [n-nk] indices into S                             */
    double *sc;       /* [mc^2] factors of the core block                  */
    int *scpiv;       /* [mc]                                              */
    double *trow;     /* [mt * mc] tail rows' nonzeros on the core columns */
    double *tdiag;    /* [mt] 1 / S_jj                                      */
    double *wk;       /* [n-nk] core right-hand side                       */
    int *tnz;         /* [mt + 1] start of each tail row's nonzeros        */
    int *tcol;        /* [mt * mc] their core positions (values in trow)   */
    double *udinv;    /* [mc] 1 / U_ii                                      */
    int *gidx;        /* [mc] b index of each permuted core row            */
    double *kq;       /* [nk * m] J[r, q] by columns q (the solve's b_q terms) */
    /* setup from the parts (dense_setup_parts): S = P0 + cj P1 + P2 / cj
       with P0 = A[r, v] + B[r, q], P1 = B[r, v], P2 = A[r, q] on the v
       columns (A[r, j], B[r, j], 0 on the others), kept per parts in the
       core / tail layout; J[r, q] = KA + cj KB */
    int pk;           /* 1: the parts have the kinematic form (-1: unknown) */
    double *c0, *c1, *c2;     /* [mc * mc] core block coefficients          */
    double *d0, *d1, *d2;     /* [mt] tail diagonals                         */
    double *r0, *r1, *r2;     /* [mt * mc] tail rows' nonzeros (tnz, tcol)    */
    double *ka, *kb;          /* [nk * m] J[r, q] = ka + cj kb               */
} dense_impl;

/* In-place LU with partial pivoting of the column-major n x n matrix A.
 * Returns 0, or k+1 if column k has no nonzero pivot. */
static int dense_lu(double *A, int n, int *piv)
{
    for (int k = 0; k < n; k++) {
        double *ck = A + (size_t)k * n;
        int p = k;
        double amax = fabs(ck[k]);
        for (int i = k + 1; i < n; i++) {
            double v = fabs(ck[i]);
            if (v > amax) { amax = v; p = i; }
        }
        piv[k] = p;
        if (amax == 0.0 || !isfinite(amax)) return k + 1;
        if (p != k) {
            for (int j = 0; j < n; j++) {
                double *cj = A + (size_t)j * n;
                double t = cj[k]; cj[k] = cj[p]; cj[p] = t;
            }
        }
        double inv = 1.0 / ck[k];
        for (int i = k + 1; i < n; i++) ck[i] *= inv;
        for (int j = k + 1; j < n; j++) {
            double *cj = A + (size_t)j * n;
            double akj = cj[k];
            if (akj == 0.0) continue;
            for (int i = k + 1; i < n; i++) cj[i] -= ck[i] * akj;
        }
    }
    return 0;
}

static void dense_lu_solve(const double *A, int n, const int *piv, double *b)
{
    for (int k = 0; k < n; k++) {
        int p = piv[k];
        if (p != k) { double t = b[k]; b[k] = b[p]; b[p] = t; }
    }
    for (int j = 0; j < n; j++) {            /* L y = b, unit diagonal */
        const double *cj = A + (size_t)j * n;
        double bj = b[j];
        if (bj == 0.0) continue;
        for (int i = j + 1; i < n; i++) b[i] -= cj[i] * bj;
    }
    for (int j = n - 1; j >= 0; j--) {       /* U x = y */
        const double *cj = A + (size_t)j * n;
        b[j] /= cj[j];
        double bj = b[j];
        if (bj == 0.0) continue;
        for (int i = 0; i < j; i++) b[i] -= cj[i] * bj;
    }
}

static int factor_core(dense_impl *d);

/* Factorise S (m x m in d->s), setting its decoupled unknowns apart.  The
 * core's column-major LU factors are kept with the pivoting folded into one
 * gather index and the reciprocal diagonal. */
static int split_setup(dense_impl *d, int m)
{
    const double *S = d->s;
    d->mc = d->mt = 0;
    for (int j = 0; j < m; j++) {
        const double *col = S + (size_t)j * m;
        int alone = col[j] != 0.0 && isfinite(col[j]);
        for (int i = 0; alone && i < m; i++)
            if (i != j && col[i] != 0.0) alone = 0;
        if (alone) d->tail[d->mt++] = j;
        else d->core[d->mc++] = j;
    }
    const int mc = d->mc;
    for (int jj = 0; jj < mc; jj++) {
        const double *col = S + (size_t)d->core[jj] * m;
        double *dst = d->sc + (size_t)jj * mc;
        for (int ii = 0; ii < mc; ii++) dst[ii] = col[d->core[ii]];
    }
    int nz = 0;
    for (int t = 0; t < d->mt; t++) {
        const int r = d->tail[t];
        d->tdiag[t] = 1.0 / S[(size_t)r * m + r];
        d->tnz[t] = nz;
        for (int ii = 0; ii < mc; ii++) {
            const double v = S[(size_t)d->core[ii] * m + r];
            if (v != 0.0) {
                d->tcol[nz] = ii;
                d->trow[nz++] = v;
            }
        }
    }
    d->tnz[d->mt] = nz;
    return factor_core(d);
}

/* LU of the core block d->sc (mc x mc); 1 / U_ii and the gather index. */
static int factor_core(dense_impl *d)
{
    const int mc = d->mc;
    if (mc == 0) return 0;
    if (dense_lu(d->sc, mc, d->scpiv)) return 1;
    /* 1 / U_ii and the gather b[gidx[i]] = (P b_core)_i */
    for (int i = 0; i < mc; i++) d->gidx[i] = i;
    for (int k = 0; k < mc; k++) {
        const int p = d->scpiv[k], t = d->gidx[k];
        d->gidx[k] = d->gidx[p];
        d->gidx[p] = t;
    }
    for (int i = 0; i < mc; i++) {
        d->gidx[i] = d->core[d->gidx[i]];
        d->udinv[i] = 1.0 / d->sc[(size_t)i * mc + i];
    }
    return 0;
}

/* Solve S x = b (m) with split_setup's factors, in place. */
static void split_solve(const dense_impl *d, double *restrict b)
{
    const int mc = d->mc, mt = d->mt;
    double *restrict w = d->wk;
    const double *restrict F = d->sc;           /* column-major LU of the core */
    const double *restrict ud = d->udinv;
    const int *restrict g = d->gidx;
    for (int i = 0; i < mc; i++) w[i] = b[g[i]];  /* P b */
    for (int j = 0; j < mc; j++) {               /* L y = P b (unit diagonal) */
        const double wj = w[j];
        const double *restrict cj = F + (size_t)j * mc;
        for (int i = j + 1; i < mc; i++) w[i] -= cj[i] * wj;
    }
    for (int j = mc - 1; j >= 0; j--) {          /* U x = y */
        const double wj = w[j] * ud[j];
        w[j] = wj;
        const double *restrict cj = F + (size_t)j * mc;
        for (int i = 0; i < j; i++) w[i] -= cj[i] * wj;
    }
    const int *restrict tn = d->tnz, *restrict tc = d->tcol, *restrict tl = d->tail;
    const double *restrict tr = d->trow, *restrict td = d->tdiag;
    for (int t = 0; t < mt; t++) {               /* decoupled unknowns */
        double x = b[tl[t]];
        for (int p = tn[t]; p < tn[t + 1]; p++) x -= tr[p] * w[tc[p]];
        b[tl[t]] = x * td[t];
    }
    const int *restrict co = d->core;
    for (int ii = 0; ii < mc; ii++) b[co[ii]] = w[ii];
}

static int dense_setup(bdf_linsol *ls, const double *J)
{
    dense_impl *d = ls->impl;
    size_t nn = (size_t)d->n * d->n;
    if (d->col_ptr) {
        memset(d->lu, 0, nn * sizeof(double));
        for (int c = 0; c < d->n; c++)
            for (int p = d->col_ptr[c]; p < d->col_ptr[c + 1]; p++)
                d->lu[(size_t)c * d->n + d->row_idx[p]] = J[p];
    } else {
        memcpy(d->lu, J, nn * sizeof(double));
    }
    ls->n_setups++;
    ls->n_full++;
    d->reduced = 0;
    d->pk = -1; /* the core / tail layout below is not the parts' any more */
    const int n = d->n, nk = d->nk;
    if (nk > 0) {
        /* do rows i < nk read cj e_i - e_{nk+i}? */
        const double *A = d->lu;
        const double cj = A[0];
        int ok = cj != 0.0 && isfinite(cj);
        for (int i = 0; ok && i < nk; i++)
            for (int j = 0; ok && j < n; j++) {
                const double v = A[(size_t)j * n + i];
                ok = v == (j == i ? cj : j == nk + i ? -1.0 : 0.0);
            }
        if (ok) {
            /* x_q = (b_q + x_v) / cj; S = J[r, r] + J[r, q] / cj on the v
               columns, r = nk..n-1 */
            const int m = n - nk;
            for (int jj = 0; jj < m; jj++) {
                const int j = nk + jj;
                double *col = d->s + (size_t)jj * m;
                const double *aj = A + (size_t)j * n;
                const double *aq = j < 2 * nk ? A + (size_t)(j - nk) * n : NULL;
                for (int ii = 0; ii < m; ii++)
                    col[ii] = aj[nk + ii] + (aq ? aq[nk + ii] / cj : 0.0);
            }
            d->reduced = 1;
            d->cj = cj;
            ls->n_reduced++;
            for (int k = 0; k < nk; k++)
                memcpy(d->kq + (size_t)k * m, A + (size_t)k * n + nk, sizeof(double) * (size_t)m);
            return split_setup(d, m);
        }
    }
    return dense_lu(d->lu, d->n, d->piv) ? 1 : 0;
}

/* The parts' layout for dense_setup_parts (after each new pair of parts):
 * do rows i < nk read A = -e_{nk+i}, B = e_i (then J = A + cj B has the
 * kinematic form for every cj)?  The decoupled unknowns (a column of S with
 * only a diagonal, for every cj) and the coefficients of the core block, the
 * tail and J[r, q]. */
static void parts_prepare(dense_impl *d, const double *JA, const double *JB)
{
    const int n = d->n, nk = d->nk, m = n - nk;
    d->pk = 1;
    for (int j = 0; j < n && d->pk; j++) {
        const double *aj = JA + (size_t)j * n, *bj = JB + (size_t)j * n;
        for (int i = 0; i < nk; i++) {
            const double wa = j == nk + i ? -1.0 : 0.0, wb = j == i ? 1.0 : 0.0;
            if (aj[i] != wa || bj[i] != wb) d->pk = 0;
        }
    }
    if (!d->pk) return;
    /* S's coefficients in m x m scratch: d->s (P0), d->sc (P1), d->trow (P2) */
    double *P0 = d->s, *P1 = d->sc, *P2 = d->trow;
    for (int jj = 0; jj < m; jj++) {
        const int j = nk + jj;
        const double *aj = JA + (size_t)j * n + nk, *bj = JB + (size_t)j * n + nk;
        const double *aq = j < 2 * nk ? JA + (size_t)(j - nk) * n + nk : NULL;
        const double *bq = j < 2 * nk ? JB + (size_t)(j - nk) * n + nk : NULL;
        for (int ii = 0; ii < m; ii++) {
            P0[(size_t)jj * m + ii] = aj[ii] + (bq ? bq[ii] : 0.0);
            P1[(size_t)jj * m + ii] = bj[ii];
            P2[(size_t)jj * m + ii] = aq ? aq[ii] : 0.0;
        }
    }
#define NZ3(k) (P0[k] != 0.0 || P1[k] != 0.0 || P2[k] != 0.0)
    d->mc = d->mt = 0;
    for (int jj = 0; jj < m; jj++) {
        int alone = NZ3((size_t)jj * m + jj);
        for (int ii = 0; ii < m && alone; ii++)
            if (ii != jj && NZ3((size_t)jj * m + ii)) alone = 0;
        if (alone) d->tail[d->mt++] = jj;
        else d->core[d->mc++] = jj;
    }
    const int mc = d->mc;
    for (int jj = 0; jj < mc; jj++)
        for (int ii = 0; ii < mc; ii++) {
            const size_t k = (size_t)d->core[jj] * m + d->core[ii];
            const size_t o = (size_t)jj * mc + ii;
            d->c0[o] = P0[k];
            d->c1[o] = P1[k];
            d->c2[o] = P2[k];
        }
    int nz = 0;
    for (int t = 0; t < d->mt; t++) {
        const int r = d->tail[t];
        const size_t kd = (size_t)r * m + r;
        d->d0[t] = P0[kd];
        d->d1[t] = P1[kd];
        d->d2[t] = P2[kd];
        d->tnz[t] = nz;
        for (int ii = 0; ii < mc; ii++) {
            const size_t k = (size_t)d->core[ii] * m + r;
            if (NZ3(k)) {
                d->tcol[nz] = ii;
                d->r0[nz] = P0[k];
                d->r1[nz] = P1[k];
                d->r2[nz] = P2[k];
                nz++;
            }
        }
    }
    d->tnz[d->mt] = nz;
#undef NZ3
    for (int k = 0; k < nk; k++)
        for (int ii = 0; ii < m; ii++) {
            d->ka[(size_t)k * m + ii] = JA[(size_t)k * n + nk + ii];
            d->kb[(size_t)k * m + ii] = JB[(size_t)k * n + nk + ii];
        }
}

/* Factorise JA + cj JB from the parts: with the kinematic form only the core
 * block, the tail and J[r, q] are evaluated at cj (no n x n matrix). */
static int dense_setup_parts(bdf_linsol *ls, const double *JA, const double *JB, double cj,
                             int changed)
{
    dense_impl *d = ls->impl;
    const int n = d->n, nk = d->nk, m = n - nk;
    if (changed || d->pk < 0) parts_prepare(d, JA, JB);
    ls->n_setups++;
    ls->n_full++;
    d->reduced = 0;
    if (!d->pk || !(cj != 0.0 && isfinite(cj))) {
        const size_t nn = (size_t)n * n;
        for (size_t p = 0; p < nn; p++) d->lu[p] = JA[p] + cj * JB[p];
        return dense_lu(d->lu, n, d->piv) ? 1 : 0;
    }
    const int mc = d->mc, mt = d->mt, nz = d->tnz[mt];
    for (int k = 0; k < mc * mc; k++) d->sc[k] = d->c0[k] + cj * d->c1[k] + d->c2[k] / cj;
    for (int t = 0; t < mt; t++) {
        const double sd = d->d0[t] + cj * d->d1[t] + d->d2[t] / cj;
        if (!(sd != 0.0 && isfinite(sd))) return 1; /* singular at this cj */
        d->tdiag[t] = 1.0 / sd;
    }
    for (int p = 0; p < nz; p++) d->trow[p] = d->r0[p] + cj * d->r1[p] + d->r2[p] / cj;
    for (int k = 0; k < nk * m; k++) d->kq[k] = d->ka[k] + cj * d->kb[k];
    d->reduced = 1;
    d->cj = cj;
    ls->n_reduced++;
    return factor_core(d);
}

static int dense_solve(bdf_linsol *ls, double *b)
{
    dense_impl *d = ls->impl;
    if (!d->reduced) {
        dense_lu_solve(d->lu, d->n, d->piv, b);
        return 0;
    }
    const int nk = d->nk, m = d->n - nk;
    const double cj = d->cj;
    double *restrict br = b + nk;
    for (int k = 0; k < nk; k++) {
        const double bk = b[k] / cj;
        if (bk == 0.0) continue;
        const double *restrict aq = d->kq + (size_t)k * m; /* J[r, q_k] */
        for (int i = 0; i < m; i++) br[i] -= aq[i] * bk;
    }
    split_solve(d, br);
    for (int k = 0; k < nk; k++) b[k] = (b[k] + b[nk + k]) / cj;
    return 0;
}

static void dense_destroy(bdf_linsol *ls)
{
    dense_impl *d = ls->impl;
    if (!d) return;
    bdf_allocator a = d->a;
    ls_free(&a, d->col_ptr);
    ls_free(&a, d->row_idx);
    ls_free(&a, d->lu);
    ls_free(&a, d->piv);
    ls_free(&a, d->s);
    ls_free(&a, d->core);
    ls_free(&a, d->tail);
    ls_free(&a, d->sc);
    ls_free(&a, d->scpiv);
    ls_free(&a, d->trow);
    ls_free(&a, d->tdiag);
    ls_free(&a, d->wk);
    ls_free(&a, d->tnz);
    ls_free(&a, d->tcol);
    ls_free(&a, d->udinv);
    ls_free(&a, d->gidx);
    double *const kept[] = {d->kq, d->c0, d->c1, d->c2, d->d0, d->d1, d->d2,
                            d->r0, d->r1, d->r2, d->ka, d->kb};
    for (size_t k = 0; k < sizeof kept / sizeof kept[0]; k++) ls_free(&a, kept[k]);
    ls_free(&a, d);
    ls->impl = NULL;
}

int bdf_linsol_dense_init(bdf_linsol *ls, int n, const int *col_ptr,
                          const int *row_idx, const bdf_allocator *a)
{
    return bdf_linsol_dense_init_k(ls, n, col_ptr, row_idx, a, 0);
}

int bdf_linsol_dense_init_k(bdf_linsol *ls, int n, const int *col_ptr,
                            const int *row_idx, const bdf_allocator *a, int nk)
{
    memset(ls, 0, sizeof *ls);
    if (n <= 0 || nk < 0 || 2 * nk > n) return -1;
    if ((size_t)n > SIZE_MAX / sizeof(double) / (size_t)n) return -1; /* n x n overflows */
    dense_impl *d = ls_alloc(a, sizeof *d);
    if (!d) return -1;
    memset(d, 0, sizeof *d);
    if (a) d->a = *a;
    d->n = n;
    ls->impl = d;
    ls->name = "dense";
    ls->setup = dense_setup;
    ls->solve = dense_solve;
    ls->destroy = dense_destroy;
    d->lu = ls_alloc(a, (size_t)n * n * sizeof(double));
    d->piv = ls_alloc(a, (size_t)n * sizeof(int));
    if (!d->lu || !d->piv) goto fail;
    d->nk = nk;
    if (nk > 0) {
        ls->name = "dense (kinematic rows eliminated)";
        const size_t m = (size_t)(n - nk);
        d->s = ls_alloc(a, m * m * sizeof(double));
        d->core = ls_alloc(a, m * sizeof(int));
        d->tail = ls_alloc(a, m * sizeof(int));
        d->sc = ls_alloc(a, m * m * sizeof(double));
        d->scpiv = ls_alloc(a, m * sizeof(int));
        d->trow = ls_alloc(a, m * m * sizeof(double));
        d->tdiag = ls_alloc(a, m * sizeof(double));
        d->wk = ls_alloc(a, m * sizeof(double));
        d->tnz = ls_alloc(a, (m + 1) * sizeof(int));
        d->tcol = ls_alloc(a, m * m * sizeof(int));
        d->udinv = ls_alloc(a, m * sizeof(double));
        d->gidx = ls_alloc(a, m * sizeof(int));
        double **const kept[] = {&d->kq, &d->ka, &d->kb, &d->c0, &d->c1, &d->c2,
                                 &d->d0, &d->d1, &d->d2, &d->r0, &d->r1, &d->r2};
        const size_t count[] = {nk * m, nk * m, nk * m, m * m, m * m, m * m,
                                m, m, m, m * m, m * m, m * m};
        for (size_t k = 0; k < sizeof kept / sizeof kept[0]; k++) {
            *kept[k] = ls_alloc(a, count[k] * sizeof(double));
            if (!*kept[k]) goto fail;
        }
        d->pk = -1;
        if (!d->s || !d->core || !d->tail || !d->sc || !d->scpiv || !d->trow ||
            !d->tdiag || !d->wk || !d->tnz || !d->tcol ||
            !d->udinv || !d->gidx)
            goto fail;
    }
    if (col_ptr) {
        if (!row_idx) goto fail;
        d->nnz = col_ptr[n];
        d->col_ptr = ls_alloc(a, (size_t)(n + 1) * sizeof(int));
        d->row_idx = ls_alloc(a, (size_t)d->nnz * sizeof(int));
        if (!d->col_ptr || !d->row_idx) goto fail;
        memcpy(d->col_ptr, col_ptr, (size_t)(n + 1) * sizeof(int));
        memcpy(d->row_idx, row_idx, (size_t)d->nnz * sizeof(int));
    }
    if (nk > 0 && !col_ptr) ls->setup_parts = dense_setup_parts;
    return 0;
fail:
    dense_destroy(ls);
    memset(ls, 0, sizeof *ls);
    return -1;
}

/* ---- KLU ----------------------------------------------------------------- */

typedef struct klu_impl {
    bdf_allocator a;
    int n;
    int *col_ptr;            /* [n+1] */
    int *row_idx;            /* [nnz] */
    double *vals;            /* [nnz] copy (KLU takes non-const arrays) */
    klu_common common;
    klu_symbolic *sym;
    klu_numeric *num;
} klu_impl;

static int klu_setup_fn(bdf_linsol *ls, const double *J)
{
    klu_impl *k = ls->impl;
    memcpy(k->vals, J, (size_t)k->col_ptr[k->n] * sizeof(double));
    ls->n_setups++;
    if (k->num) {
        int ok = klu_refactor(k->col_ptr, k->row_idx, k->vals, k->sym, k->num,
                              &k->common);
        if (ok) ok = klu_rcond(k->sym, k->num, &k->common);
        /* a pivot that was fine for the original ordering has become tiny */
        if (ok && k->common.rcond > pow(DBL_EPSILON, 2.0 / 3.0)) return 0;
        klu_free_numeric(&k->num, &k->common);
    }
    ls->n_full++;
    k->num = klu_factor(k->col_ptr, k->row_idx, k->vals, k->sym, &k->common);
    if (!k->num) return k->common.status == KLU_SINGULAR ? 1 : -1;
    return 0;
}

static int klu_solve_fn(bdf_linsol *ls, double *b)
{
    klu_impl *k = ls->impl;
    if (!k->num) return -1;
    return klu_solve(k->sym, k->num, k->n, 1, b, &k->common) ? 0 : -1;
}

static void klu_destroy_fn(bdf_linsol *ls)
{
    klu_impl *k = ls->impl;
    if (!k) return;
    bdf_allocator a = k->a;
    if (k->num) klu_free_numeric(&k->num, &k->common);
    if (k->sym) klu_free_symbolic(&k->sym, &k->common);
    ls_free(&a, k->col_ptr);
    ls_free(&a, k->row_idx);
    ls_free(&a, k->vals);
    ls_free(&a, k);
    ls->impl = NULL;
}

int bdf_linsol_klu_init(bdf_linsol *ls, int n, const int *col_ptr,
                        const int *row_idx, const bdf_allocator *a)
{
    memset(ls, 0, sizeof *ls);
    if (n <= 0 || !col_ptr || !row_idx) return -1;
    klu_impl *k = ls_alloc(a, sizeof *k);
    if (!k) return -1;
    memset(k, 0, sizeof *k);
    if (a) k->a = *a;
    k->n = n;
    ls->impl = k;
    ls->name = "klu";
    ls->setup = klu_setup_fn;
    ls->solve = klu_solve_fn;
    ls->destroy = klu_destroy_fn;
    int nnz = col_ptr[n];
    k->col_ptr = ls_alloc(a, (size_t)(n + 1) * sizeof(int));
    k->row_idx = ls_alloc(a, (size_t)nnz * sizeof(int));
    k->vals = ls_alloc(a, (size_t)nnz * sizeof(double));
    if (!k->col_ptr || !k->row_idx || !k->vals) goto fail;
    memcpy(k->col_ptr, col_ptr, (size_t)(n + 1) * sizeof(int));
    memcpy(k->row_idx, row_idx, (size_t)nnz * sizeof(int));
    if (!klu_defaults(&k->common)) goto fail;
    k->sym = klu_analyze(n, k->col_ptr, k->row_idx, &k->common);
    if (!k->sym) goto fail;
    return 0;
fail:
    klu_destroy_fn(ls);
    memset(ls, 0, sizeof *ls);
    return -1;
}

void bdf_linsol_destroy(bdf_linsol *ls)
{
    if (ls && ls->destroy) ls->destroy(ls);
    if (ls) memset(ls, 0, sizeof *ls);
}
