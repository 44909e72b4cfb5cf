/* gen_mech_pass.c — passes "differentiate", "bake" and "factor". */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gen_desc.h"
#include "gen_mech.h"

static gen_id *alloc_out(gen_mech *s, gen_output o, int n)
{
  free(s->out[o]);
  s->out[o] = calloc((size_t)(n ? n : 1), sizeof(gen_id));
  if (!s->out[o]) {
    fprintf(stderr, "gen_mech: out of memory\n");
    abort();
  }
  s->len[o] = n;
  return s->out[o];
}

int gen_mech_differentiate(gen_mech *s, char *err, size_t errlen)
{
  (void)err;
  (void)errlen;
  gen_graph *g = s->g;
  const int n = s->n, nc = s->nc;
  gen_id *cdvel = alloc_out(s, GEN_OUT_CDVEL, 2 * nc * n);
  gen_id *dq = alloc_out(s, GEN_OUT_DRDQ, n * n);
  gen_id *dqd = alloc_out(s, GEN_OUT_DRDQD, n * n);
  const gen_id *cvel = s->out[GEN_OUT_CVEL];
  const gen_id *R = s->out[GEN_OUT_R];
  for (int j = 0; j < n; j++) {
    gen_diff_ctx *dc = gen_diff_begin(g, GEN_FAM_Q, (uint32_t)j);
    for (int r = 0; r < 2 * nc; r++) {
      cdvel[r * n + j] = gen_diff(dc, cvel[r]);
    }
    for (int i = 0; i < n; i++)
      dq[i * n + j] = gen_diff(dc, R[i]);
    gen_diff_end(dc);
  }
  for (int j = 0; j < n; j++) {
    gen_diff_ctx *dc = gen_diff_begin(g, GEN_FAM_QD, (uint32_t)j);
    for (int i = 0; i < n; i++)
      dqd[i * n + j] = gen_diff(dc, R[i]);
    gen_diff_end(dc);
  }
  return 0;
}

typedef struct bake_map {
  gen_graph *g;
  const double *val;
  int np;
} bake_map;

static gen_id bake_fn(void *user, int family, uint32_t index)
{
  bake_map *b = user;
  if (family != GEN_FAM_P || index >= (uint32_t)b->np)
    return GEN_NONE;
  return gen_const(b->g, b->val[index]);
}

int gen_mech_bake(gen_mech *s, char *err, size_t errlen)
{
  const gen_layout *L = &s->L;
  double *val = calloc((size_t)L->np + 1, sizeof *val);
  if (!val) {
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  for (int i = 0; i < L->np; i++) {
    if (gen_param_value(s->m, L->p_names[i], &val[i]) != 0) {
      snprintf(err, errlen, "%s: no value for parameter '%s'", s->m->path, L->p_names[i]);
      free(val);
      return -1;
    }
  }
  bake_map bm = {s->g, val, L->np};
  gen_subst_ctx *sc = gen_subst_begin(s->g, bake_fn, &bm);
  for (int o = 0; o < GEN_NOUT; o++)
    for (int i = 0; i < s->len[o]; i++)
      s->out[o][i] = gen_subst(sc, s->out[o][i]);
  gen_subst_end(sc);
  free(val);
  s->baked = 1;
  return 0;
}

/* M = U D U^T with U unit upper triangular, eliminating the last coordinate
 * first.  Coordinates are in body order (parents before children), so the
 * leaves go first and the factorisation of a tree's M has no fill-in; its
 * structural zeros are constant 0 and drop out of every product. */
int gen_mech_factor(gen_mech *s, char *err, size_t errlen)
{
  gen_graph *g = s->g;
  const int n = s->n;
  if (s->len[GEN_OUT_M] != n * n || s->len[GEN_OUT_BIAS] != n || s->len[GEN_OUT_Q] != n) {
    snprintf(err, errlen, "factor: M, bias and Q must be derived first");
    return -1;
  }
  const gen_id *M = s->out[GEN_OUT_M];
  gen_id *U = calloc((size_t)n * n + 1, sizeof *U);
  gen_id *D = calloc((size_t)n + 1, sizeof *D), *Di = calloc((size_t)n + 1, sizeof *Di);
  gen_id *y = calloc((size_t)n + 1, sizeof *y);
  if (!U || !D || !Di || !y) {
    free(U); free(D); free(Di); free(y);
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  gen_id zero = gen_const(g, 0.0), one = gen_const(g, 1.0);
  for (int k = n - 1; k >= 0; k--) {
    gen_id d = M[k * n + k];
    for (int j = k + 1; j < n; j++)
      d = gen_sub(g, d, gen_mul(g, gen_mul(g, U[k * n + j], U[k * n + j]), D[j]));
    D[k] = d;
    Di[k] = gen_div(g, one, d);
    U[k * n + k] = one;
    for (int i = 0; i < k; i++) {
      gen_id e = M[i * n + k];
      for (int j = k + 1; j < n; j++)
        e = gen_sub(g, e, gen_mul(g, gen_mul(g, U[i * n + j], U[k * n + j]), D[j]));
      U[i * n + k] = gen_mul(g, e, Di[k]);
    }
    for (int i = k + 1; i < n; i++)
      U[i * n + k] = zero;
  }
  /* U y = Q - bias (bottom up), then z = y / D, then U^T x = z (top down). */
  for (int k = n - 1; k >= 0; k--) {
    gen_id e = gen_sub(g, s->out[GEN_OUT_Q][k], s->out[GEN_OUT_BIAS][k]);
    for (int j = k + 1; j < n; j++)
      e = gen_sub(g, e, gen_mul(g, U[k * n + j], y[j]));
    y[k] = e;
  }
  gen_id *x = alloc_out(s, GEN_OUT_FWD, n);
  for (int k = 0; k < n; k++) {
    gen_id e = gen_mul(g, y[k], Di[k]);
    for (int j = 0; j < k; j++)
      e = gen_sub(g, e, gen_mul(g, U[j * n + k], x[j]));
    x[k] = e;
  }
  free(U); free(D); free(Di); free(y);
  return 0;
}

/* ---- hoist ---------------------------------------------------------------- */

typedef struct hoist {
  gen_graph *g;
  uint32_t size;     /* graph size before the pass: the nodes we may visit */
  uint8_t *ponly;    /* [size] 0 unknown, 1 parameters and constants only, 2 not */
  gen_id *memo;      /* [size] rebuilt node */
  gen_id *derived;   /* roots of the derived parameters */
  int nderived, cap;
  uint32_t pbase;    /* index of the first derived parameter */
} hoist;

static int param_only(hoist *h, gen_id id)
{
  if (h->ponly[id])
    return h->ponly[id] == 1;
  const gen_node *x = gen_node_at(h->g, id);
  int r;
  if (x->op == GEN_CONST)
    r = 1;
  else if (x->op == GEN_SYM)
    r = x->family == GEN_FAM_P;
  else {
    gen_id a = x->a, b = x->b;
    int ar = gen_ops[x->op].arity;
    r = param_only(h, a) && (ar < 2 || param_only(h, b));
  }
  h->ponly[id] = r ? 1 : 2;
  return r;
}

static gen_id hoist_rec(hoist *h, gen_id id)
{
  if (h->memo[id] != GEN_NONE)
    return h->memo[id];
  gen_node x = *gen_node_at(h->g, id);
  gen_id r = id;
  if (x.op != GEN_CONST && x.op != GEN_SYM) {
    if (param_only(h, id)) {
      if (h->nderived == h->cap) {
        h->cap = h->cap ? 2 * h->cap : 64;
        h->derived = realloc(h->derived, (size_t)h->cap * sizeof *h->derived);
        if (!h->derived) {
          fprintf(stderr, "gen_mech: out of memory\n");
          abort();
        }
      }
      h->derived[h->nderived] = id;
      r = gen_sym(h->g, GEN_FAM_P, h->pbase + (uint32_t)h->nderived);
      h->nderived++;
    } else {
      int ar = gen_ops[x.op].arity;
      gen_id a = hoist_rec(h, x.a);
      gen_id b = ar == 2 ? hoist_rec(h, x.b) : GEN_NONE;
      if (a != x.a || (ar == 2 && b != x.b))
        r = gen_build(h->g, (gen_op)x.op, a, b);
    }
  }
  h->memo[id] = r;
  return r;
}

int gen_mech_hoist(gen_mech *s, char *err, size_t errlen)
{
  if (s->baked || gen_graph_naive(s->g)) {
    alloc_out(s, GEN_OUT_PARAMS, 0);
    s->np_derived = 0;
    return 0;
  }
  hoist h = {0};
  h.g = s->g;
  h.size = gen_graph_size(s->g);
  h.ponly = calloc(h.size, 1);
  h.memo = malloc((size_t)h.size * sizeof *h.memo);
  if (!h.ponly || !h.memo) {
    free(h.ponly);
    free(h.memo);
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  memset(h.memo, 0xff, (size_t)h.size * sizeof *h.memo);
  h.pbase = (uint32_t)s->L.np;
  for (int o = 0; o < GEN_NOUT; o++) {
    if (o == GEN_OUT_PARAMS)
      continue;
    for (int i = 0; i < s->len[o]; i++)
      s->out[o][i] = hoist_rec(&h, s->out[o][i]);
  }
  gen_id *d = alloc_out(s, GEN_OUT_PARAMS, h.nderived);
  if (h.nderived)
    memcpy(d, h.derived, (size_t)h.nderived * sizeof *d);
  s->np_derived = h.nderived;
  free(h.ponly);
  free(h.memo);
  free(h.derived);
  return 0;
}
