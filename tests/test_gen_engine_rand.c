/* test_gen_engine_rand.c — seeded random expression DAGs for the engine tests.
 *
 * tge_build makes the same sequence of constructor calls for a given seed
 * whatever the graph (naive or canonical): the choices depend only on the
 * random stream and on magnitude bounds it tracks itself, never on node ids.
 * Domains are kept safe by construction: denominators are 2 + b*b, square
 * roots take 1 + a*a, and products are only formed while a bound on |value|
 * stays below BOUND_MAX at symbol values in [-1, 1] (sin a otherwise).
 * The pool also gets constants that trigger the identities (0, 1, -1, ...)
 * and repeated, commuted and negated constructions.
 *
 * Compiled into several test programs; their prototype block says
 * "defined in test_gen_engine_rand.c".
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "gen_expr.h"

#define TGE_NFAM 3
#define TGE_NIDX 3
#define BOUND_MAX 50.0

uint64_t tge_next(uint64_t *s)
{
  uint64_t z = (*s += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double tge_unif(uint64_t *s, double lo, double hi)
{
  return lo + (hi - lo) * ((double)(tge_next(s) >> 11) * 0x1.0p-53);
}

/* Symbol values for gen_eval: user is a double[TGE_NFAM * TGE_NIDX]. */
double tge_symval(void *user, int family, uint32_t index)
{
  const double *v = user;
  return v[family * TGE_NIDX + (int)index];
}

static uint32_t pick(uint64_t *s, int n)
{
  /* half the time one of the 8 newest entries, so the DAG gets deep */
  if (n > 8 && (tge_next(s) & 1)) return (uint32_t)(n - 1 - (int)(tge_next(s) % 8));
  return (uint32_t)(tge_next(s) % (uint64_t)n);
}

/* Builds nsteps random entries over symbols of families [0, nfam) into pool
 * (capacity >= nsteps + nfam*TGE_NIDX + 8), with |value| bounds in bound.
 * Returns the pool size. */
int tge_build(gen_graph *g, uint64_t seed, int nfam, int nsteps, gen_id *pool, double *bound)
{
  uint64_t s = seed;
  int n = 0;
  for (int f = 0; f < nfam; f++)
    for (int i = 0; i < TGE_NIDX; i++) {
      pool[n] = gen_sym(g, f, (uint32_t)i);
      bound[n++] = 1.0;
    }
  static const double consts[] = {0.0, 1.0, -1.0, 2.5, -0.75, 0.5, 3.0, -2.0};
  for (int k = 0; k < 8; k++) {
    pool[n] = gen_const(g, consts[k]);
    bound[n++] = fabs(consts[k]);
  }
  for (int step = 0; step < nsteps; step++) {
    uint32_t i = pick(&s, n), j = pick(&s, n);
    gen_id a = pool[i], b = pool[j];
    double ba = bound[i], bb = bound[j], nb;
    gen_id r;
    switch (tge_next(&s) % 16) {
    case 0:
    case 1:
      r = gen_add(g, a, b);
      nb = ba + bb;
      break;
    case 2:
      r = gen_sub(g, a, b);
      nb = ba + bb;
      break;
    case 3:
    case 4:
      if (ba * bb > BOUND_MAX) {
        r = gen_sin(g, a);
        nb = 1;
      } else {
        r = gen_mul(g, a, b);
        nb = ba * bb;
      }
      break;
    case 5:
      r = gen_neg(g, a);
      nb = ba;
      break;
    case 6:
      r = gen_mul(g, b, b); /* calls sequenced: argument order is unspecified in C */
      r = gen_add(g, gen_const(g, 2.0), r);
      r = gen_div(g, a, r);
      nb = ba / 2;
      break;
    case 7:
      r = gen_sin(g, a);
      nb = 1;
      break;
    case 8:
      r = gen_cos(g, a);
      nb = 1;
      break;
    case 9:
      r = gen_mul(g, a, a);
      r = gen_sqrt(g, gen_add(g, gen_const(g, 1.0), r));
      nb = sqrt(1 + ba * ba);
      break;
    case 10:
      if (ba * ba > BOUND_MAX) {
        r = gen_cos(g, a);
        nb = 1;
      } else {
        r = gen_mul(g, a, a);
        nb = ba * ba;
      }
      break;
    case 11: { /* identities with constants */
      static const double c[] = {0.0, 1.0, -1.0, 2.0, -0.5};
      double v = c[tge_next(&s) % 5];
      if (tge_next(&s) & 1) {
        r = gen_mul(g, gen_const(g, v), a);
        nb = ba * fabs(v);
      } else {
        r = gen_add(g, a, gen_const(g, v));
        nb = ba + fabs(v);
      }
      break;
    }
    case 12: /* commuted repeat: shared in canonical graphs */
      r = gen_add(g, b, a);
      nb = ba + bb;
      break;
    case 13:
      r = gen_neg(g, gen_neg(g, a));
      nb = ba;
      break;
    case 14:
      r = gen_sub(g, a, a);
      nb = 0;
      break;
    default:
      r = gen_div(g, a, gen_const(g, (tge_next(&s) & 1) ? 1.0 : -4.0));
      nb = ba;
      break;
    }
    pool[n] = r;
    bound[n++] = nb;
  }
  return n;
}

/* ---- the fixed set of expressions emitted at build time ------------------- */

/* Roots of three functions (counts TGE_EMIT_NA/NB/NC, repeated in the users'
 * prototype blocks):
 *   engine_f1(q, qd, p, A, B): A = random entries, B = derivatives with
 *     structural zeros (skip_zero), a root shared with A, a leaf, a negative
 *     constant;
 *   engine_f2(q, qd, C): family 0 only (qd unused), C includes a written 0;
 *   engine_f3(q, Z): every entry zero and skipped. */
#define TGE_EMIT_NA 60
#define TGE_EMIT_NB 24
#define TGE_EMIT_NC 10
#define TGE_EMIT_NZ 3
void tge_emit_build(gen_graph *g, gen_id *A, gen_id *B, gen_id *C, gen_id *Z)
{
  gen_id *pool = malloc(3200 * sizeof *pool);
  double *bound = malloc(3200 * sizeof *bound);
  if (!pool || !bound) abort();
  uint64_t s = 77;
  int n = tge_build(g, 2024, TGE_NFAM, 3000, pool, bound);
  for (int i = 0; i < TGE_EMIT_NA; i++) A[i] = pool[n - 1 - (int)(tge_next(&s) % 1500)];
  gen_diff_ctx *dc = gen_diff_begin(g, 0, 1);
  for (int i = 0; i < TGE_EMIT_NB; i++) {
    if (i % 3 == 2) B[i] = gen_const(g, 0.0);
    else B[i] = gen_diff(dc, pool[n - 1 - (int)(tge_next(&s) % 1500)]);
  }
  gen_diff_end(dc);
  B[1] = A[0];
  B[4] = gen_sym(g, 2, 1);
  B[7] = gen_const(g, -1.5);
  B[10] = gen_const(g, 3.0);
  int m = tge_build(g, 31, 1, 300, pool, bound);
  for (int i = 0, k = m - 1; i < TGE_EMIT_NC; i++) { /* the newest non-constants */
    while (k > 0 && gen_node_at(g, pool[k])->op == GEN_CONST) k--;
    C[i] = pool[k];
    k -= 3;
    if (k < 0) k = 0;
  }
  C[3] = gen_const(g, 0.0);
  C[5] = gen_sym(g, 0, 2);
  for (int i = 0; i < TGE_EMIT_NZ; i++) Z[i] = gen_const(g, 0.0);
  free(pool);
  free(bound);
}

/* engine_f4(q, qd, p, N): the newest TGE_EMIT_NN entries of a random naive
 * graph (double negations, x + (-c), -0.0, unshared repeats: the printer's
 * precedence and sign cases). */
#define TGE_EMIT_NN 16
void tge_emit_build_naive(gen_graph *gn, gen_id *N)
{
  gen_id pool[460];
  double bound[460];
  int n = tge_build(gn, 555, TGE_NFAM, 400, pool, bound);
  for (int i = 0; i < TGE_EMIT_NN; i++) N[i] = pool[n - 1 - i];
  N[0] = gen_neg(gn, gen_neg(gn, pool[n - 1]));
  N[1] = gen_add(gn, pool[n - 2], gen_const(gn, -0.0));
  N[2] = gen_add(gn, gen_const(gn, -3.0), gen_neg(gn, pool[n - 3]));
  N[3] = gen_add(gn, gen_neg(gn, pool[n - 4]), gen_neg(gn, pool[n - 5]));
  N[4] = gen_neg(gn, gen_const(gn, -2.0));
  gen_id t = gen_mul(gn, pool[n - 6], pool[n - 7]);
  N[5] = gen_div(gn, t, gen_mul(gn, pool[n - 8], pool[n - 9]));
  t = gen_add(gn, pool[n - 6], pool[n - 7]);
  N[6] = gen_add(gn, pool[n - 8], gen_neg(gn, t)); /* a - (b + c) */
  N[7] = gen_mul(gn, gen_neg(gn, pool[n - 9]), gen_neg(gn, t));
}
