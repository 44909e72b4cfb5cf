/* gen_check.c — the graph invariant checker, run between generator passes.
 *
 * Every graph: ops in the op table, operands present exactly as the arity says
 * and smaller than their user's id, unused fields zero, constants finite.
 * Canonical graphs also: no duplicate nodes (all nodes rehashed into a fresh
 * table), every node findable in the graph's own hash table, commutative
 * operands in canonical order, no operation on constants left that would fold
 * to a finite value, and none of the constructor identities left undone.
 */
#include "gen_expr.h"
#include "gen_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
  if (err && errlen) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
  }
  return -1;
}

static int structural(const gen_node *x, gen_id id, char *err, size_t errlen)
{
  if (x->op >= GEN_NOPS) return fail(err, errlen, "node %u: unknown op %u", id, x->op);
  const char *name = gen_ops[x->op].name;
  int ar = gen_ops[x->op].arity;
  if (x->pad != 0) return fail(err, errlen, "node %u (%s): pad not zero", id, name);
  if ((ar >= 1) != (x->a != GEN_NONE) || (ar == 2) != (x->b != GEN_NONE))
    return fail(err, errlen, "node %u (%s): operands do not match arity %d", id, name, ar);
  if ((ar >= 1 && x->a >= id) || (ar == 2 && x->b >= id))
    return fail(err, errlen, "node %u (%s): operand does not precede its user", id, name);
  if (x->op != GEN_SYM && (x->family != 0 || x->index != 0))
    return fail(err, errlen, "node %u (%s): family/index set on a non-symbol", id, name);
  if (x->op == GEN_CONST && !isfinite(x->value))
    return fail(err, errlen, "node %u: constant is not finite", id);
  if (x->op != GEN_CONST && gen__value_bits(x->value) != 0)
    return fail(err, errlen, "node %u (%s): value set on a non-constant", id, name);
  return 0;
}

static int is_c(const gen_node *n, gen_id a, double v) { return n[a].op == GEN_CONST && n[a].value == v; }
static int negated(const gen_node *n, gen_id a)
{
  return n[a].op == GEN_NEG || (n[a].op == GEN_CONST && n[a].value < 0);
}

/* The name of an identity the constructors would have applied, or NULL. */
static const char *leftover_identity(const gen_node *n, const gen_node *x)
{
  gen_id a = x->a, b = x->b;
  switch ((gen_op)x->op) {
  case GEN_CONST:
    if (x->value == 0 && signbit(x->value)) return "-0.0 constant";
    return NULL;
  case GEN_ADD:
    if (is_c(n, a, 0) || is_c(n, b, 0)) return "x + 0";
    if ((n[b].op == GEN_NEG && n[b].a == a) || (n[a].op == GEN_NEG && n[a].a == b)) return "x + (-x)";
    if (negated(n, a) && negated(n, b)) return "(-a) + (-b)";
    if (a == b) return "x + x";
    return NULL;
  case GEN_MUL:
    if (is_c(n, a, 0) || is_c(n, b, 0)) return "x * 0";
    if (is_c(n, a, 1) || is_c(n, b, 1)) return "x * 1";
    if (negated(n, a) || negated(n, b)) return "(-a) * b";
    return NULL;
  case GEN_NEG:
    if (n[a].op == GEN_NEG) return "-(-x)";
    if (n[a].op == GEN_CONST) return "-(constant)";
    return NULL;
  case GEN_DIV:
    if (is_c(n, b, 1)) return "x / 1";
    if (is_c(n, a, 0) && !is_c(n, b, 0)) return "0 / x";
    if (negated(n, a) || negated(n, b)) return "(-a) / b";
    return NULL;
  case GEN_SIN:
  case GEN_COS:
    if (n[a].op == GEN_NEG) return "sin/cos of -x";
    return NULL;
  default: return NULL;
  }
}

static int canonical(const gen_graph *g, const gen_node *n, gen_id id, char *err, size_t errlen)
{
  const gen_node *x = &n[id];
  const char *name = gen_ops[x->op].name;
  int ar = gen_ops[x->op].arity;
  if (gen_ops[x->op].commutative && !gen__commute_ok(n, x->a, x->b))
    return fail(err, errlen, "node %u (%s): operands %u, %u not in canonical order", id, name,
                x->a, x->b);
  double r;
  if (ar >= 1 && n[x->a].op == GEN_CONST && (ar == 1 || n[x->b].op == GEN_CONST) &&
      gen__fold((gen_op)x->op, n[x->a].value, ar == 2 ? n[x->b].value : 0.0, &r))
    return fail(err, errlen, "node %u (%s): constant operation not folded", id, name);
  const char *ident = leftover_identity(n, x);
  if (ident) return fail(err, errlen, "node %u (%s): identity %s not applied", id, name, ident);
  if (gen__lookup(g, x) != id)
    return fail(err, errlen, "node %u (%s): not found at its id in the hash table", id, name);
  return 0;
}

/* Rehash every node into a fresh table; reports the first duplicate. */
static int duplicates(const gen_node *n, uint32_t size, char *err, size_t errlen)
{
  uint32_t cap = 16;
  while (cap < 2 * (uint64_t)size && cap < 0x80000000u) cap *= 2;
  gen_id *t = gen__xrealloc(NULL, cap, sizeof *t);
  memset(t, 0xff, (size_t)cap * sizeof *t);
  int rc = 0;
  for (gen_id id = 0; id < size && rc == 0; id++) {
    uint32_t i = (uint32_t)gen__node_hash(&n[id]) & (cap - 1);
    while (t[i] != GEN_NONE) {
      if (gen__node_equal(&n[t[i]], &n[id])) {
        rc = fail(err, errlen, "node %u (%s) duplicates node %u", id, gen_ops[n[id].op].name, t[i]);
        break;
      }
      i = (i + 1) & (cap - 1);
    }
    t[i] = id;
  }
  free(t);
  return rc;
}

int gen_graph_check(const gen_graph *g, char *err, size_t errlen)
{
  uint32_t size = gen_graph_size(g);
  const gen_node *n = gen__nodes(g);
  if (err && errlen) err[0] = '\0';
  for (gen_id id = 0; id < size; id++)
    if (structural(&n[id], id, err, errlen)) return -1;
  if (gen_graph_naive(g)) return 0;
  if (duplicates(n, size, err, errlen)) return -1;
  for (gen_id id = 0; id < size; id++)
    if (canonical(g, n, id, err, errlen)) return -1;
  return 0;
}
