/* test_gen_common.h — helpers shared by the generator's tests (test_gen_*.c):
 * the built-in models, their parameters, random states, comparisons. */
#ifndef TEST_GEN_COMMON_H
#define TEST_GEN_COMMON_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gen_desc.h"
#include "gen_mech.h"
#include "gm_model.h"

#define TG_SKIP 77 /* CTest SKIP_RETURN_CODE */
#define TG_MAXQ GEN_MAXQ
#define TG_MAXC (2 * GM_MAX_CONTACTS)

static int tg_failures;

static inline void tg_fail(const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  if (tg_failures < 20) {
    fputs("FAIL: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
  }
  va_end(ap);
  tg_failures++;
}

/* Deterministic xorshift generator. */
static unsigned long long tg_rng = 0x2545f4914f6cdd1dull;
static inline double tg_urand(double lo, double hi)
{
  tg_rng ^= tg_rng << 13;
  tg_rng ^= tg_rng >> 7;
  tg_rng ^= tg_rng << 17;
  return lo + (hi - lo) * (double)(tg_rng >> 11) / 9007199254740992.0;
}

/* A built-in model with its file: descriptor, gm_model and parameters. */
typedef struct tg_model {
  const gen_desc *d;
  gm_model m;
  double p[GEN_MAXP * 8]; /* named + derived */
} tg_model;

/* Loads <src>/models/<file> or <src>/tests/models/<file>.  Returns 0, or -1
 * (message printed) when the descriptor or the file is missing. */
static inline int tg_load(tg_model *t, const char *src, const char *name)
{
  memset(t, 0, sizeof *t);
  t->d = gen_builtin_find_name(name);
  if (!t->d) {
    fprintf(stderr, "model '%s' is not built in\n", name);
    return -1;
  }
  char path[1024], err[1024];
  snprintf(path, sizeof path, "%s/models/%s", src, t->d->model_file);
  if (gm_model_load(path, &t->m, err, sizeof err) != 0) {
    snprintf(path, sizeof path, "%s/tests/models/%s", src, t->d->model_file);
    if (gm_model_load(path, &t->m, err, sizeof err) != 0) {
      fprintf(stderr, "%s\n", err);
      return -1;
    }
  }
  if (t->d->np > (int)(sizeof t->p / sizeof t->p[0])) {
    fprintf(stderr, "%s: too many parameters for the test\n", name);
    return -1;
  }
  if (gen_params_fill(t->d, &t->m, t->p, err, sizeof err) != 0) {
    fprintf(stderr, "%s\n", err);
    return -1;
  }
  return 0;
}

/* A random state: root position within a metre, angles within +-1.2 rad,
 * rates, accelerations, joint torques and contact forces of walking size. */
typedef struct tg_state {
  double q[TG_MAXQ], qd[TG_MAXQ], qdd[TG_MAXQ], tau[TG_MAXQ], f[TG_MAXC];
} tg_state;

static inline void tg_random_state(const gen_desc *d, tg_state *s)
{
  memset(s, 0, sizeof *s);
  for (int i = 0; i < d->nq; i++) {
    int lin = d->nroot == 3 && i < 2;
    s->q[i] = lin ? tg_urand(-1, 1) : tg_urand(-1.2, 1.2);
    s->qd[i] = tg_urand(-3, 3);
    s->qdd[i] = tg_urand(-20, 20);
    s->tau[i] = tg_urand(-80, 80);
  }
  for (int k = 0; k < 2 * d->ncontact; k++)
    s->f[k] = tg_urand(-300, 800);
}

/* |a - b| <= rtol max(|a|, |b|) + atol. */
static inline int tg_close(double a, double b, double rtol, double atol)
{
  if (!isfinite(a) || !isfinite(b))
    return 0;
  double s = fabs(a) > fabs(b) ? fabs(a) : fabs(b);
  return fabs(a - b) <= rtol * s + atol;
}

static inline double tg_maxabs(const double *v, int n)
{
  double m = 0;
  for (int i = 0; i < n; i++)
    if (fabs(v[i]) > m)
      m = fabs(v[i]);
  return m;
}

/* Compare two arrays; on the first mismatch report it and return -1. */
static inline int tg_compare(const char *what, const char *model, const double *a, const double *b,
                      int n, int ncol, double rtol, double atol)
{
  for (int i = 0; i < n; i++) {
    if (!tg_close(a[i], b[i], rtol, atol)) {
      if (ncol > 0)
        tg_fail("%s: %s (%d, %d): %.17g vs %.17g (rtol %g, atol %g)", model, what, i / ncol,
                i % ncol, a[i], b[i], rtol, atol);
      else
        tg_fail("%s: %s [%d]: %.17g vs %.17g (rtol %g, atol %g)", model, what, i, a[i], b[i],
                rtol, atol);
      return -1;
    }
  }
  return 0;
}

/* Dense from CSC. */
static inline void tg_csc_dense(int n, const int *colptr, const int *rowind, const double *v,
                         double *dense)
{
  memset(dense, 0, (size_t)n * n * sizeof *dense);
  for (int j = 0; j < n; j++)
    for (int k = colptr[j]; k < colptr[j + 1]; k++)
      dense[rowind[k] * n + j] = v[k];
}

/* Solve A x = b (n x n, row-major, copied) by Gaussian elimination with
 * partial pivoting; returns -1 when singular. */
static inline int tg_solve(int n, const double *A0, const double *b0, double *x)
{
  double A[TG_MAXQ * TG_MAXQ], b[TG_MAXQ];
  memcpy(A, A0, (size_t)n * n * sizeof *A);
  memcpy(b, b0, (size_t)n * sizeof *b);
  for (int k = 0; k < n; k++) {
    int piv = k;
    for (int i = k + 1; i < n; i++)
      if (fabs(A[i * n + k]) > fabs(A[piv * n + k]))
        piv = i;
    if (A[piv * n + k] == 0)
      return -1;
    if (piv != k) {
      for (int j = 0; j < n; j++) {
        double t = A[k * n + j];
        A[k * n + j] = A[piv * n + j];
        A[piv * n + j] = t;
      }
      double t = b[k];
      b[k] = b[piv];
      b[piv] = t;
    }
    for (int i = k + 1; i < n; i++) {
      double l = A[i * n + k] / A[k * n + k];
      for (int j = k; j < n; j++)
        A[i * n + j] -= l * A[k * n + j];
      b[i] -= l * b[k];
    }
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = b[i];
    for (int j = i + 1; j < n; j++)
      s -= A[i * n + j] * x[j];
    x[i] = s / A[i * n + i];
  }
  return 0;
}

#endif
