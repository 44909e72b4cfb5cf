/* gen_expr.h — the generator's symbolic engine: an expression graph.
 *
 * Nodes live in one growable array and are referred to by 32-bit index
 * (gen_id).  Every constructor hash-conses: it first canonicalises (commutative
 * operands in a fixed order, constants folded, identities such as x+0, x*1,
 * x*0, --x applied) and then returns the existing node if an identical one is
 * already in the graph, so common subexpressions are shared by construction.
 * Negations float up so they cancel: (-a)*b = -(a*b), c*x = -((-c)*x) for a
 * constant c < 0, (-a)+(-b) = -(a+b); a + (-b) stays ADD(a, NEG b).  Every
 * rewrite is exact in IEEE arithmetic for finite values; x*0 = 0 and 0/x = 0
 * assume x finite (the walker's parameters and states are).  gen_expr.c
 * lists the rules.
 *
 * A graph can also be built in "naive" mode (gen_graph_new(1)): no folding,
 * no identities, no sharing — every constructor appends a fresh node.  The
 * naive graph is the generator's own oracle: the emitted code must agree with
 * its direct evaluation.
 *
 * Symbols are the inputs of the emitted functions: they belong to a "family"
 * (q, qd, qdd, parameter, force, ...) and have an index within it.
 */
#ifndef GEN_EXPR_H
#define GEN_EXPR_H

#include <stdint.h>
#include <stdio.h>

typedef uint32_t gen_id;
#define GEN_NONE ((gen_id)0xffffffffu)

typedef enum gen_op {
  GEN_CONST = 0, /* value */
  GEN_SYM,       /* family, index */
  GEN_ADD,       /* a + b      (commutative) */
  GEN_MUL,       /* a * b      (commutative) */
  GEN_NEG,       /* -a */
  GEN_DIV,       /* a / b */
  GEN_SIN,       /* sin a */
  GEN_COS,       /* cos a */
  GEN_SQRT,      /* sqrt a */
  GEN_NOPS
} gen_op;

typedef struct gen_node {
  uint8_t op;        /* gen_op */
  uint8_t family;    /* GEN_SYM: symbol family */
  uint16_t pad;
  gen_id a, b;       /* operands (GEN_NONE when unused) */
  uint32_t index;    /* GEN_SYM: index within the family */
  double value;      /* GEN_CONST */
} gen_node;

/* The op table: name, arity, whether it commutes, how to print it. */
typedef struct gen_op_info {
  const char *name;
  int arity;
  int commutative;
} gen_op_info;
extern const gen_op_info gen_ops[GEN_NOPS];

typedef struct gen_graph gen_graph;

gen_graph *gen_graph_new(int naive);
void gen_graph_free(gen_graph *g);
uint32_t gen_graph_size(const gen_graph *g);
const gen_node *gen_node_at(const gen_graph *g, gen_id id);
int gen_graph_naive(const gen_graph *g);

/* Constructors (hash-consed unless naive). */
gen_id gen_const(gen_graph *g, double v);
gen_id gen_sym(gen_graph *g, int family, uint32_t index);
gen_id gen_add(gen_graph *g, gen_id a, gen_id b);
gen_id gen_sub(gen_graph *g, gen_id a, gen_id b);   /* a + (-b) */
gen_id gen_mul(gen_graph *g, gen_id a, gen_id b);
gen_id gen_neg(gen_graph *g, gen_id a);
gen_id gen_div(gen_graph *g, gen_id a, gen_id b);
gen_id gen_sin(gen_graph *g, gen_id a);
gen_id gen_cos(gen_graph *g, gen_id a);
gen_id gen_sqrt(gen_graph *g, gen_id a);

/* Generic constructor: op is one of GEN_ADD..GEN_SQRT (b ignored for unary
 * ops).  Same canonicalisation as the named constructors. */
gen_id gen_build(gen_graph *g, gen_op op, gen_id a, gen_id b);

/* 1 if the node is the constant v. */
int gen_is_const(const gen_graph *g, gen_id a, double v);

/* Symbolic derivative d(expr)/d(symbol family,index), memoised per call
 * context (also across nodes created after gen_diff_begin, so a derivative
 * can be differentiated again in the same context).  The result lives in the
 * same graph, built with its constructors.  d sqrt u = u' / (2 sqrt u),
 * d(a/b) = (a' - (a/b) b') / b. */
typedef struct gen_diff_ctx gen_diff_ctx;
gen_diff_ctx *gen_diff_begin(gen_graph *g, int family, uint32_t index);
gen_id gen_diff(gen_diff_ctx *c, gen_id expr);
void gen_diff_end(gen_diff_ctx *c);

/* Substitution: replace symbols by expressions.  map(family, index) returns the
 * replacement or GEN_NONE to keep the symbol.  Memoised within one context. */
typedef gen_id (*gen_subst_fn)(void *user, int family, uint32_t index);
typedef struct gen_subst_ctx gen_subst_ctx;
gen_subst_ctx *gen_subst_begin(gen_graph *g, gen_subst_fn fn, void *user);
gen_id gen_subst(gen_subst_ctx *c, gen_id expr);
void gen_subst_end(gen_subst_ctx *c);

/* Copy an expression from one graph into another (e.g. naive -> canonical). */
gen_id gen_copy(gen_graph *dst, const gen_graph *src, gen_id expr);

/* The same, memoised across many roots (gen_copy allocates a memo per call). */
typedef struct gen_copy_ctx gen_copy_ctx;
gen_copy_ctx *gen_copy_begin(gen_graph *dst, const gen_graph *src);
gen_id gen_copy_expr(gen_copy_ctx *c, gen_id expr);
void gen_copy_end(gen_copy_ctx *c);

/* Numerical evaluation of a list of roots.  sym(family, index) supplies
 * symbol values.  Evaluates each reachable node once (linear in graph size),
 * iteratively.  Returns 0, or -1 (out untouched) if a root is not a node. */
typedef double (*gen_symval_fn)(void *user, int family, uint32_t index);
int gen_eval(const gen_graph *g, const gen_id *roots, int nroots, gen_symval_fn sym,
             void *user, double *out);

/* Invariant checker: operands precede their users, arities match the op
 * table, unused fields zero, constants finite, and (canonical graphs) no
 * duplicate nodes, canonical operand order, every node at its hash slot, no
 * foldable constant operation and no constructor identity left undone.
 * Returns 0 or writes a message and returns -1. */
int gen_graph_check(const gen_graph *g, char *err, size_t errlen);

/* Test hook for the checker's own tests: overwrite node id in place, without
 * canonicalising or rehashing.  Never used by the generator itself. */
void gen_graph_poke(gen_graph *g, gen_id id, const gen_node *x);

/* Dump the graph (or the part reachable from roots when roots != NULL). */
void gen_graph_dump(const gen_graph *g, const gen_id *roots, int nroots, FILE *f);

/* Operation counts of the part reachable from roots, after sharing. */
typedef struct gen_opcount {
  uint32_t by_op[GEN_NOPS];
  uint32_t total;        /* arithmetic + transcendental nodes */
} gen_opcount;
void gen_count(const gen_graph *g, const gen_id *roots, int nroots, gen_opcount *out);

#endif
