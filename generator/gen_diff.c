/* gen_diff.c — graph rewrites: forward symbolic differentiation, symbol
 * substitution and copying between graphs.
 *
 * All three are memoised rebuilds over node ids and traverse with an explicit
 * stack (graphs have hundreds of thousands of nodes, far beyond what a
 * recursive walk could take).  Results are built with the destination graph's
 * constructors, so in canonical graphs they are simplified and shared.
 *
 * Node pointers are never held across a constructor call: constructors may
 * grow the node array.
 */
#include "gen_expr.h"
#include "gen_internal.h"

#include <stdlib.h>
#include <string.h>

/* memo[0, *cap) grows to n entries, new entries GEN_NONE. */
static void memo_grow(gen_id **memo, uint32_t *cap, uint32_t n)
{
  if (n <= *cap) return;
  *memo = gen__xrealloc(*memo, n, sizeof **memo);
  memset(*memo + *cap, 0xff, (size_t)(n - *cap) * sizeof **memo);
  *cap = n;
}

/* Pushes the operands of x whose memo entry is missing; 1 if any was pushed. */
static int push_missing(gen__stack *st, const gen_id *memo, const gen_node *x)
{
  int ar = gen_ops[x->op].arity, pushed = 0;
  /* b first so that a is processed first (deterministic order) */
  if (ar == 2 && memo[x->b] == GEN_NONE) {
    gen__push(st, x->b);
    pushed = 1;
  }
  if (ar >= 1 && memo[x->a] == GEN_NONE) {
    gen__push(st, x->a);
    pushed = 1;
  }
  return pushed;
}

/* ---- differentiation ------------------------------------------------------ */

struct gen_diff_ctx {
  gen_graph *g;
  int family;
  uint32_t index;
  gen_id *memo;  /* [cap] derivative of node id, GEN_NONE = not yet computed */
  uint32_t cap;
  gen__stack st;
};

gen_diff_ctx *gen_diff_begin(gen_graph *g, int family, uint32_t index)
{
  gen_diff_ctx *c = gen__xcalloc(1, sizeof *c);
  c->g = g;
  c->family = family;
  c->index = index;
  memo_grow(&c->memo, &c->cap, gen_graph_size(g));
  return c;
}

void gen_diff_end(gen_diff_ctx *c)
{
  if (!c) return;
  free(c->memo);
  free(c->st.v);
  free(c);
}

/* The derivative of node n = x given the derivatives da, db of its operands. */
static gen_id diff_rule(gen_diff_ctx *c, gen_id n, gen_node x, gen_id da, gen_id db)
{
  gen_graph *g = c->g;
  switch ((gen_op)x.op) {
  case GEN_CONST: return gen_const(g, 0.0);
  case GEN_SYM:
    return gen_const(g, (x.family == c->family && x.index == c->index) ? 1.0 : 0.0);
  case GEN_ADD: return gen_add(g, da, db);
  case GEN_MUL: { /* a' b + a b'; calls sequenced so ids do not depend on the compiler */
    gen_id l = gen_mul(g, da, x.b);
    gen_id r = gen_mul(g, x.a, db);
    return gen_add(g, l, r);
  }
  case GEN_NEG: return gen_neg(g, da);
  case GEN_DIV: /* (a' - (a/b) b') / b, reusing the quotient n = a/b */
    return gen_div(g, gen_sub(g, da, gen_mul(g, n, db)), x.b);
  case GEN_SIN: return gen_mul(g, gen_cos(g, x.a), da);
  case GEN_COS: return gen_neg(g, gen_mul(g, gen_sin(g, x.a), da));
  case GEN_SQRT: /* a' / (2 sqrt a), reusing n = sqrt a */
    return gen_div(g, da, gen_mul(g, gen_const(g, 2.0), n));
  case GEN_NOPS: break;
  }
  gen__bad_id("gen_diff (bad op)", n);
  return GEN_NONE;
}

gen_id gen_diff(gen_diff_ctx *c, gen_id expr)
{
  uint32_t size = gen_graph_size(c->g);
  if (expr >= size) gen__bad_id("gen_diff", expr);
  memo_grow(&c->memo, &c->cap, size);
  gen__stack *st = &c->st;
  st->n = 0;
  gen__push(st, expr);
  while (st->n) {
    gen_id n = st->v[st->n - 1];
    if (c->memo[n] != GEN_NONE) {
      st->n--;
      continue;
    }
    gen_node x = *gen_node_at(c->g, n);
    if (push_missing(st, c->memo, &x)) continue;
    st->n--;
    int ar = gen_ops[x.op].arity;
    gen_id da = ar >= 1 ? c->memo[x.a] : GEN_NONE;
    gen_id db = ar == 2 ? c->memo[x.b] : GEN_NONE;
    c->memo[n] = diff_rule(c, n, x, da, db);
  }
  return c->memo[expr];
}

/* ---- substitution --------------------------------------------------------- */

struct gen_subst_ctx {
  gen_graph *g;
  gen_subst_fn fn;
  void *user;
  gen_id *memo;  /* [cap] rebuilt node, GEN_NONE = not yet */
  uint32_t cap;
  gen__stack st;
};

gen_subst_ctx *gen_subst_begin(gen_graph *g, gen_subst_fn fn, void *user)
{
  gen_subst_ctx *c = gen__xcalloc(1, sizeof *c);
  c->g = g;
  c->fn = fn;
  c->user = user;
  memo_grow(&c->memo, &c->cap, gen_graph_size(g));
  return c;
}

void gen_subst_end(gen_subst_ctx *c)
{
  if (!c) return;
  free(c->memo);
  free(c->st.v);
  free(c);
}

gen_id gen_subst(gen_subst_ctx *c, gen_id expr)
{
  uint32_t size = gen_graph_size(c->g);
  if (expr >= size) gen__bad_id("gen_subst", expr);
  memo_grow(&c->memo, &c->cap, size);
  gen__stack *st = &c->st;
  st->n = 0;
  gen__push(st, expr);
  while (st->n) {
    gen_id n = st->v[st->n - 1];
    if (c->memo[n] != GEN_NONE) {
      st->n--;
      continue;
    }
    gen_node x = *gen_node_at(c->g, n);
    if (push_missing(st, c->memo, &x)) continue;
    st->n--;
    gen_id r = n;
    if (x.op == GEN_SYM) {
      gen_id s = c->fn(c->user, x.family, x.index);
      if (s != GEN_NONE) {
        if (s >= gen_graph_size(c->g)) gen__bad_id("gen_subst (replacement)", s);
        r = s;
      }
    } else if (gen_ops[x.op].arity >= 1) {
      gen_id a = c->memo[x.a];
      gen_id b = gen_ops[x.op].arity == 2 ? c->memo[x.b] : GEN_NONE;
      if (a != x.a || b != x.b) r = gen_build(c->g, (gen_op)x.op, a, b);
    }
    c->memo[n] = r;
  }
  return c->memo[expr];
}

/* ---- copy ------------------------------------------------------------------ */

struct gen_copy_ctx {
  gen_graph *dst;
  const gen_graph *src;
  gen_id *memo;  /* [cap] over src ids: the copy in dst, GEN_NONE = not yet */
  uint32_t cap;
  gen__stack st;
};

gen_copy_ctx *gen_copy_begin(gen_graph *dst, const gen_graph *src)
{
  gen_copy_ctx *c = gen__xcalloc(1, sizeof *c);
  c->dst = dst;
  c->src = src;
  memo_grow(&c->memo, &c->cap, gen_graph_size(src));
  return c;
}

void gen_copy_end(gen_copy_ctx *c)
{
  if (!c) return;
  free(c->memo);
  free(c->st.v);
  free(c);
}

gen_id gen_copy_expr(gen_copy_ctx *c, gen_id expr)
{
  uint32_t size = gen_graph_size(c->src);
  if (expr >= size) gen__bad_id("gen_copy", expr);
  memo_grow(&c->memo, &c->cap, size); /* src may be dst, and grow */
  gen__stack *st = &c->st;
  st->n = 0;
  gen__push(st, expr);
  while (st->n) {
    gen_id n = st->v[st->n - 1];
    if (c->memo[n] != GEN_NONE) {
      st->n--;
      continue;
    }
    gen_node x = *gen_node_at(c->src, n);
    if (push_missing(st, c->memo, &x)) continue;
    st->n--;
    gen_id r;
    if (x.op == GEN_CONST) r = gen_const(c->dst, x.value);
    else if (x.op == GEN_SYM) r = gen_sym(c->dst, x.family, x.index);
    else
      r = gen_build(c->dst, (gen_op)x.op, c->memo[x.a],
                    gen_ops[x.op].arity == 2 ? c->memo[x.b] : GEN_NONE);
    c->memo[n] = r;
  }
  return c->memo[expr];
}

gen_id gen_copy(gen_graph *dst, const gen_graph *src, gen_id expr)
{
  gen_copy_ctx *c = gen_copy_begin(dst, src);
  gen_id r = gen_copy_expr(c, expr);
  gen_copy_end(c);
  return r;
}
