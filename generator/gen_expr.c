/* gen_expr.c — the expression graph: node storage, the op table, hash-consing
 * and the canonicalising constructors.
 *
 * Canonical form (graphs made with gen_graph_new(0)):
 *  - constants are finite; -0.0 is stored as 0.0;
 *  - an operation whose operands are all constants is folded, unless the
 *    result would not be finite (1/0, sqrt(-1) stay as nodes);
 *  - commutative operands are ordered: a constant comes first, otherwise the
 *    smaller id comes first (gen_commute_ok);
 *  - identities: x+0 = x, x*1 = x, x*0 = 0, x*(-1) = -x, -(-x) = x,
 *    -(c) = (-c), x/1 = x, 0/x = 0, x + (-x) = 0, x + x = 2*x;
 *  - negations float up: (-a)*b = -(a*b), (-a)/b = a/(-b) = -(a/b),
 *    (-a)+(-b) = -(a+b), sin(-a) = -sin a, cos(-a) = cos a; a negative
 *    constant counts as a negation in products and quotients, so c*x with
 *    c < 0 becomes -((-c)*x).  a + (-b) stays ADD(a, NEG b) (printed a - b).
 * Every rewrite above is exact in IEEE arithmetic for finite operands (the
 * only changes are the sign of a zero result), with two assumptions that hold
 * for the walker: x*0 = 0 and 0/x = 0 assume x finite (and x != 0 for the
 * quotient), and sin/cos of a negated argument assume the math library is
 * odd/even-symmetric (glibc's is).
 *
 * Naive graphs (gen_graph_new(1)) apply none of this, not even the operand
 * order: every constructor call appends a fresh node with the operands as
 * given.  They are the oracle for the canonical graph.
 *
 * Determinism: the hash depends only on node contents (ids and value bits),
 * never on addresses, so the same sequence of calls gives the same graph.
 * (Callers: C leaves the order of evaluation of function arguments
 * unspecified, so f(g, gen_x(...), gen_y(...)) may number nodes differently
 * under another compiler; sequence such calls through variables.)
 */
#include "gen_expr.h"
#include "gen_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const gen_op_info gen_ops[GEN_NOPS] = {
  [GEN_CONST] = {.name = "const", .arity = 0, .commutative = 0},
  [GEN_SYM] = {.name = "sym", .arity = 0, .commutative = 0},
  [GEN_ADD] = {.name = "add", .arity = 2, .commutative = 1},
  [GEN_MUL] = {.name = "mul", .arity = 2, .commutative = 1},
  [GEN_NEG] = {.name = "neg", .arity = 1, .commutative = 0},
  [GEN_DIV] = {.name = "div", .arity = 2, .commutative = 0},
  [GEN_SIN] = {.name = "sin", .arity = 1, .commutative = 0},
  [GEN_COS] = {.name = "cos", .arity = 1, .commutative = 0},
  [GEN_SQRT] = {.name = "sqrt", .arity = 1, .commutative = 0},
};

struct gen_graph {
  gen_node *nodes;  /* [cap] node storage, [0, n) in use */
  uint32_t n, cap;
  int naive;        /* 1: no folding, identities or sharing */
  gen_id *table;    /* [tcap] open-addressing hash table of node ids, GEN_NONE = empty */
  uint32_t tcap;    /* power of two, or 0 in naive graphs */
};

/* ---- allocation helpers --------------------------------------------------- */

void gen__oom(void)
{
  fprintf(stderr, "gen: out of memory\n");
  abort();
}

void *gen__xrealloc(void *p, size_t n, size_t size)
{
  if (n != 0 && size > SIZE_MAX / n) gen__oom();
  size_t bytes = n * size;
  void *q = realloc(p, bytes ? bytes : 1);
  if (!q) gen__oom();
  return q;
}

void *gen__xcalloc(size_t n, size_t size)
{
  void *q = calloc(n ? n : 1, size ? size : 1);
  if (!q) gen__oom();
  return q;
}

void gen__bad_id(const char *where, gen_id id)
{
  fprintf(stderr, "gen: %s: invalid node id %u\n", where, (unsigned)id);
  abort();
}

/* ---- hashing -------------------------------------------------------------- */

static uint64_t mix64(uint64_t x)
{
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdull;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ull;
  x ^= x >> 33;
  return x;
}

uint64_t gen__value_bits(double v)
{
  uint64_t u;
  memcpy(&u, &v, sizeof u);
  return u;
}

uint64_t gen__node_hash(const gen_node *x)
{
  uint64_t h = mix64(((uint64_t)x->op << 8 | x->family) ^ ((uint64_t)x->index << 16));
  h = mix64(h ^ ((uint64_t)x->a << 32 | x->b));
  h = mix64(h ^ gen__value_bits(x->value));
  return h;
}

int gen__node_equal(const gen_node *x, const gen_node *y)
{
  return x->op == y->op && x->family == y->family && x->index == y->index && x->a == y->a &&
         x->b == y->b && gen__value_bits(x->value) == gen__value_bits(y->value);
}

static void table_insert(gen_id *table, uint32_t tcap, const gen_node *nodes, gen_id id)
{
  uint32_t mask = tcap - 1;
  uint32_t i = (uint32_t)gen__node_hash(&nodes[id]) & mask;
  while (table[i] != GEN_NONE) i = (i + 1) & mask;
  table[i] = id;
}

static void table_grow(gen_graph *g)
{
  uint32_t ncap = g->tcap ? g->tcap * 2 : 1024;
  if (ncap == 0) gen__oom();
  gen_id *t = gen__xrealloc(NULL, ncap, sizeof *t);
  memset(t, 0xff, (size_t)ncap * sizeof *t);
  for (uint32_t id = 0; id < g->n; id++) table_insert(t, ncap, g->nodes, id);
  free(g->table);
  g->table = t;
  g->tcap = ncap;
}

/* ---- graph ---------------------------------------------------------------- */

gen_graph *gen_graph_new(int naive)
{
  gen_graph *g = gen__xcalloc(1, sizeof *g);
  g->naive = naive ? 1 : 0;
  if (!g->naive) table_grow(g);
  return g;
}

void gen_graph_free(gen_graph *g)
{
  if (!g) return;
  free(g->nodes);
  free(g->table);
  free(g);
}

uint32_t gen_graph_size(const gen_graph *g) { return g->n; }

const gen_node *gen_node_at(const gen_graph *g, gen_id id)
{
  if (id >= g->n) gen__bad_id("gen_node_at", id);
  return &g->nodes[id];
}

int gen_graph_naive(const gen_graph *g) { return g->naive; }

gen_node *gen__nodes(const gen_graph *g) { return g->nodes; }

gen_id gen__lookup(const gen_graph *g, const gen_node *key)
{
  if (g->naive || g->tcap == 0) return GEN_NONE;
  uint32_t mask = g->tcap - 1;
  uint32_t i = (uint32_t)gen__node_hash(key) & mask;
  while (g->table[i] != GEN_NONE) {
    if (gen__node_equal(&g->nodes[g->table[i]], key)) return g->table[i];
    i = (i + 1) & mask;
  }
  return GEN_NONE;
}

static gen_id append(gen_graph *g, const gen_node *x)
{
  if (g->n == GEN_NONE - 1) {
    fprintf(stderr, "gen: graph too large\n");
    abort();
  }
  if (g->n == g->cap) {
    uint64_t cap = g->cap ? (uint64_t)g->cap * 2 : 256;
    g->cap = cap >= GEN_NONE ? GEN_NONE - 1 : (uint32_t)cap;
    g->nodes = gen__xrealloc(g->nodes, g->cap, sizeof *g->nodes);
  }
  gen_id id = g->n++;
  g->nodes[id] = *x;
  if (!g->naive) {
    if ((uint64_t)g->n * 2 > g->tcap) table_grow(g); /* rehash includes id */
    else table_insert(g->table, g->tcap, g->nodes, id);
  }
  return id;
}

/* Find or append (append only in naive graphs). */
static gen_id intern(gen_graph *g, const gen_node *x)
{
  if (!g->naive) {
    gen_id id = gen__lookup(g, x);
    if (id != GEN_NONE) return id;
  }
  return append(g, x);
}

static gen_node make(gen_op op, gen_id a, gen_id b)
{
  gen_node x;
  memset(&x, 0, sizeof x);
  x.op = (uint8_t)op;
  x.a = a;
  x.b = b;
  return x;
}

static void check_operand(const gen_graph *g, gen_id a, const char *where)
{
  if (a >= g->n) gen__bad_id(where, a);
}

/* ---- canonical-form helpers, shared with the checker ---------------------- */

int gen__is_const_node(const gen_node *x) { return x->op == GEN_CONST; }

int gen__commute_ok(const gen_node *nodes, gen_id a, gen_id b)
{
  int ca = nodes[a].op == GEN_CONST, cb = nodes[b].op == GEN_CONST;
  if (ca != cb) return ca;
  return a <= b;
}

int gen__fold(gen_op op, double x, double y, double *out)
{
  double r;
  switch (op) {
  case GEN_ADD: r = x + y; break;
  case GEN_MUL: r = x * y; break;
  case GEN_NEG: r = -x; break;
  case GEN_DIV: r = x / y; break;
  case GEN_SIN: r = sin(x); break;
  case GEN_COS: r = cos(x); break;
  case GEN_SQRT: r = sqrt(x); break;
  default: return 0;
  }
  if (!isfinite(r)) return 0;
  *out = r;
  return 1;
}

/* ---- constructors --------------------------------------------------------- */

gen_id gen_const(gen_graph *g, double v)
{
  gen_node x = make(GEN_CONST, GEN_NONE, GEN_NONE);
  x.value = (!g->naive && v == 0.0) ? 0.0 : v; /* one zero in canonical graphs */
  return intern(g, &x);
}

gen_id gen_sym(gen_graph *g, int family, uint32_t index)
{
  if (family < 0 || family > 255) {
    fprintf(stderr, "gen: gen_sym: family %d out of range\n", family);
    abort();
  }
  gen_node x = make(GEN_SYM, GEN_NONE, GEN_NONE);
  x.family = (uint8_t)family;
  x.index = index;
  return intern(g, &x);
}

int gen_is_const(const gen_graph *g, gen_id a, double v)
{
  return a < g->n && g->nodes[a].op == GEN_CONST && g->nodes[a].value == v;
}

static int is_op(const gen_graph *g, gen_id a, gen_op op) { return g->nodes[a].op == op; }

static int cval(const gen_graph *g, gen_id a, double *v)
{
  if (g->nodes[a].op != GEN_CONST) return 0;
  *v = g->nodes[a].value;
  return 1;
}

/* 1 if a is a NEG node or a negative constant (a "negation" that floats up). */
static int is_negated(const gen_graph *g, gen_id a)
{
  double v;
  return is_op(g, a, GEN_NEG) || (cval(g, a, &v) && v < 0);
}

/* For is_negated(a): the y with a = -y. */
static gen_id strip_neg(gen_graph *g, gen_id a)
{
  if (is_op(g, a, GEN_NEG)) return g->nodes[a].a;
  return gen_const(g, -g->nodes[a].value);
}

static gen_id binary(gen_graph *g, gen_op op, gen_id a, gen_id b)
{
  if (!g->naive && gen_ops[op].commutative && !gen__commute_ok(g->nodes, a, b)) {
    gen_id t = a;
    a = b;
    b = t;
  }
  gen_node x = make(op, a, b);
  return intern(g, &x);
}

static gen_id unary(gen_graph *g, gen_op op, gen_id a)
{
  gen_node x = make(op, a, GEN_NONE);
  return intern(g, &x);
}

gen_id gen_neg(gen_graph *g, gen_id a)
{
  check_operand(g, a, "gen_neg");
  if (g->naive) return unary(g, GEN_NEG, a);
  double v, r;
  if (cval(g, a, &v) && gen__fold(GEN_NEG, v, 0, &r)) return gen_const(g, r);
  if (is_op(g, a, GEN_NEG)) return g->nodes[a].a;
  return unary(g, GEN_NEG, a);
}

gen_id gen_add(gen_graph *g, gen_id a, gen_id b)
{
  check_operand(g, a, "gen_add");
  check_operand(g, b, "gen_add");
  if (g->naive) return binary(g, GEN_ADD, a, b);
  double va, vb, r;
  int ca = cval(g, a, &va), cb = cval(g, b, &vb);
  if (ca && cb && gen__fold(GEN_ADD, va, vb, &r)) return gen_const(g, r);
  if (ca && va == 0) return b;
  if (cb && vb == 0) return a;
  if (is_op(g, b, GEN_NEG) && g->nodes[b].a == a) return gen_const(g, 0.0);
  if (is_op(g, a, GEN_NEG) && g->nodes[a].a == b) return gen_const(g, 0.0);
  if (is_negated(g, a) && is_negated(g, b)) {
    gen_id pa = strip_neg(g, a); /* sequenced: ids must not depend on the compiler */
    gen_id pb = strip_neg(g, b);
    return gen_neg(g, gen_add(g, pa, pb));
  }
  if (a == b) return gen_mul(g, gen_const(g, 2.0), a);
  return binary(g, GEN_ADD, a, b);
}

gen_id gen_sub(gen_graph *g, gen_id a, gen_id b)
{
  check_operand(g, a, "gen_sub");
  check_operand(g, b, "gen_sub");
  if (!g->naive && a == b) return gen_const(g, 0.0);
  return gen_add(g, a, gen_neg(g, b));
}

gen_id gen_mul(gen_graph *g, gen_id a, gen_id b)
{
  check_operand(g, a, "gen_mul");
  check_operand(g, b, "gen_mul");
  if (g->naive) return binary(g, GEN_MUL, a, b);
  double va, vb, r;
  int ca = cval(g, a, &va), cb = cval(g, b, &vb);
  if (ca && cb && gen__fold(GEN_MUL, va, vb, &r)) return gen_const(g, r);
  if ((ca && va == 0) || (cb && vb == 0)) return gen_const(g, 0.0); /* x finite */
  if (ca && va == 1) return b;
  if (cb && vb == 1) return a;
  if (is_negated(g, a)) return gen_neg(g, gen_mul(g, strip_neg(g, a), b));
  if (is_negated(g, b)) return gen_neg(g, gen_mul(g, a, strip_neg(g, b)));
  return binary(g, GEN_MUL, a, b);
}

gen_id gen_div(gen_graph *g, gen_id a, gen_id b)
{
  check_operand(g, a, "gen_div");
  check_operand(g, b, "gen_div");
  if (g->naive) return binary(g, GEN_DIV, a, b);
  double va, vb, r;
  int ca = cval(g, a, &va), cb = cval(g, b, &vb);
  if (ca && cb && gen__fold(GEN_DIV, va, vb, &r)) return gen_const(g, r);
  if (cb && vb == 1) return a;
  if (ca && va == 0 && !(cb && vb == 0)) return gen_const(g, 0.0); /* b finite, != 0 */
  if (is_negated(g, a)) return gen_neg(g, gen_div(g, strip_neg(g, a), b));
  if (is_negated(g, b)) return gen_neg(g, gen_div(g, a, strip_neg(g, b)));
  return binary(g, GEN_DIV, a, b);
}

gen_id gen_sin(gen_graph *g, gen_id a)
{
  check_operand(g, a, "gen_sin");
  if (g->naive) return unary(g, GEN_SIN, a);
  double v, r;
  if (cval(g, a, &v) && gen__fold(GEN_SIN, v, 0, &r)) return gen_const(g, r);
  if (is_op(g, a, GEN_NEG)) return gen_neg(g, gen_sin(g, g->nodes[a].a));
  return unary(g, GEN_SIN, a);
}

gen_id gen_cos(gen_graph *g, gen_id a)
{
  check_operand(g, a, "gen_cos");
  if (g->naive) return unary(g, GEN_COS, a);
  double v, r;
  if (cval(g, a, &v) && gen__fold(GEN_COS, v, 0, &r)) return gen_const(g, r);
  if (is_op(g, a, GEN_NEG)) return gen_cos(g, g->nodes[a].a);
  return unary(g, GEN_COS, a);
}

gen_id gen_sqrt(gen_graph *g, gen_id a)
{
  check_operand(g, a, "gen_sqrt");
  if (g->naive) return unary(g, GEN_SQRT, a);
  double v, r;
  if (cval(g, a, &v) && gen__fold(GEN_SQRT, v, 0, &r)) return gen_const(g, r);
  return unary(g, GEN_SQRT, a);
}

gen_id gen_build(gen_graph *g, gen_op op, gen_id a, gen_id b)
{
  switch (op) {
  case GEN_ADD: return gen_add(g, a, b);
  case GEN_MUL: return gen_mul(g, a, b);
  case GEN_NEG: return gen_neg(g, a);
  case GEN_DIV: return gen_div(g, a, b);
  case GEN_SIN: return gen_sin(g, a);
  case GEN_COS: return gen_cos(g, a);
  case GEN_SQRT: return gen_sqrt(g, a);
  default:
    fprintf(stderr, "gen: gen_build: op %d is not an operation\n", (int)op);
    abort();
  }
}

/* Test hook: overwrite a node in place (no rehash), to corrupt a graph on purpose. */
void gen_graph_poke(gen_graph *g, gen_id id, const gen_node *x)
{
  if (id >= g->n) gen__bad_id("gen_graph_poke", id);
  g->nodes[id] = *x;
}
