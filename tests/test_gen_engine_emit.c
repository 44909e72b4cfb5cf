/* test_gen_engine_emit.c — the emitted C agrees with gen_eval.
 *
 * engine_emitted.c was written at build time by test_gen_engine_emit_gen from
 * a seeded graph and compiled into this program.  Here the same graph is
 * rebuilt (the construction is deterministic) and, at random inputs, the
 * compiled functions are compared with direct evaluation of the graph.
 * Entries skipped as structural zeros must be left untouched.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gen_expr.h"

/* defined in test_gen_engine_rand.c */
#define TGE_NFAM 3
#define TGE_NIDX 3
#define TGE_EMIT_NA 60
#define TGE_EMIT_NB 24
#define TGE_EMIT_NC 10
#define TGE_EMIT_NZ 3
#define TGE_EMIT_NN 16
uint64_t tge_next(uint64_t *s);
double tge_unif(uint64_t *s, double lo, double hi);
double tge_symval(void *user, int family, uint32_t index);
void tge_emit_build(gen_graph *g, gen_id *A, gen_id *B, gen_id *C, gen_id *Z);
void tge_emit_build_naive(gen_graph *gn, gen_id *N);

/* defined in engine_emitted.c */
void engine_f1(const double *q, const double *qd, const double *p, double *A, double *B);
void engine_f2(const double *q, const double *qd, double *C);
void engine_f3(const double *q, double *Z);
void engine_f4(const double *q, const double *qd, const double *p, double *N);

#define SENTINEL 12345.0

static int compare(const char *name, const double *got, const double *want, int n,
                   const gen_graph *g, const gen_id *roots, int skip_zero)
{
  for (int i = 0; i < n; i++) {
    int skipped = skip_zero && gen_is_const(g, roots[i], 0.0);
    double w = skipped ? SENTINEL : want[i];
    double d = fabs(got[i] - w);
    if (!(d <= 1e-12 * fmax(fabs(w), 1.0))) {
      fprintf(stderr, "%s[%d]: emitted %.17g, graph %.17g%s\n", name, i, got[i], w,
              skipped ? " (skipped entry was written)" : "");
      return 1;
    }
  }
  return 0;
}

int main(void)
{
  gen_graph *g = gen_graph_new(0);
  gen_id A[TGE_EMIT_NA], B[TGE_EMIT_NB], C[TGE_EMIT_NC], Z[TGE_EMIT_NZ];
  tge_emit_build(g, A, B, C, Z);
  gen_graph *gn = gen_graph_new(1); /* engine_f4 was emitted from a naive graph */
  gen_id N[TGE_EMIT_NN];
  tge_emit_build_naive(gn, N);
  uint64_t s = 2718;
  int bad = 0, nskipped = 0;
  for (int i = 0; i < TGE_EMIT_NB; i++) nskipped += gen_is_const(g, B[i], 0.0);
  if (nskipped < 8) {
    fprintf(stderr, "expected structural zeros in B, found %d\n", nskipped);
    bad = 1;
  }
  for (int t = 0; t < 200 && !bad; t++) {
    double vals[TGE_NFAM * TGE_NIDX];
    for (int k = 0; k < TGE_NFAM * TGE_NIDX; k++) vals[k] = tge_unif(&s, -1.0, 1.0);
    double eA[TGE_EMIT_NA], eB[TGE_EMIT_NB], eC[TGE_EMIT_NC], eZ[TGE_EMIT_NZ];
    double wA[TGE_EMIT_NA], wB[TGE_EMIT_NB], wC[TGE_EMIT_NC], wZ[TGE_EMIT_NZ];
    double eN[TGE_EMIT_NN], wN[TGE_EMIT_NN];
    for (int i = 0; i < TGE_EMIT_NB; i++) eB[i] = SENTINEL;
    for (int i = 0; i < TGE_EMIT_NZ; i++) eZ[i] = SENTINEL;
    for (int i = 0; i < TGE_EMIT_NC; i++) eC[i] = SENTINEL;
    engine_f1(&vals[0], &vals[TGE_NIDX], &vals[2 * TGE_NIDX], eA, eB);
    engine_f2(&vals[0], &vals[TGE_NIDX], eC);
    engine_f3(&vals[0], eZ);
    engine_f4(&vals[0], &vals[TGE_NIDX], &vals[2 * TGE_NIDX], eN);
    gen_eval(gn, N, TGE_EMIT_NN, tge_symval, vals, wN);
    gen_eval(g, A, TGE_EMIT_NA, tge_symval, vals, wA);
    gen_eval(g, B, TGE_EMIT_NB, tge_symval, vals, wB);
    gen_eval(g, C, TGE_EMIT_NC, tge_symval, vals, wC);
    gen_eval(g, Z, TGE_EMIT_NZ, tge_symval, vals, wZ);
    bad |= compare("A", eA, wA, TGE_EMIT_NA, g, A, 0);
    bad |= compare("B", eB, wB, TGE_EMIT_NB, g, B, 1);
    bad |= compare("C", eC, wC, TGE_EMIT_NC, g, C, 0);
    bad |= compare("Z", eZ, wZ, TGE_EMIT_NZ, g, Z, 1);
    bad |= compare("N", eN, wN, TGE_EMIT_NN, gn, N, 0);
  }
  gen_graph_free(g);
  gen_graph_free(gn);
  return bad;
}
