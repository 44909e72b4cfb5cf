/* gen_internal.h — helpers shared by the engine's own files (gen_expr.c,
 * gen_diff.c, gen_eval.c, gen_check.c, gen_emit.c).  Not part of the API. */
#ifndef GEN_INTERNAL_H
#define GEN_INTERNAL_H

#include <stddef.h>
#include <stdint.h>
#include "gen_expr.h"

/* Allocation that aborts with a message on failure (the generator is a
 * build tool; running out of memory there is not a recoverable result). */
void gen__oom(void);
void *gen__xrealloc(void *p, size_t n, size_t size);
void *gen__xcalloc(size_t n, size_t size);
void gen__bad_id(const char *where, gen_id id);

/* Direct access to the node array (valid until the next constructor call). */
gen_node *gen__nodes(const gen_graph *g);

/* Hashing and lookup as used by hash-consing. */
uint64_t gen__value_bits(double v);
uint64_t gen__node_hash(const gen_node *x);
int gen__node_equal(const gen_node *x, const gen_node *y);
gen_id gen__lookup(const gen_graph *g, const gen_node *key);

/* Canonical operand order of commutative ops: 1 if (a, b) is in order. */
int gen__commute_ok(const gen_node *nodes, gen_id a, gen_id b);
/* Constant folding: 1 and *out when op(x, y) folds to a finite value. */
int gen__fold(gen_op op, double x, double y, double *out);

/* A growable stack of ids for the iterative traversals. */
typedef struct gen__stack {
  gen_id *v;
  uint32_t n, cap;
} gen__stack;
static inline void gen__push(gen__stack *s, gen_id x)
{
  if (s->n == s->cap) {
    s->cap = s->cap ? s->cap * 2 : 64;
    s->v = gen__xrealloc(s->v, s->cap, sizeof *s->v);
  }
  s->v[s->n++] = x;
}

/* Marks the nodes reachable from roots (mark[id] = 1); mark has gen_graph_size
 * entries and is zeroed by the caller.  Returns -1 on an invalid root. */
int gen__mark_reachable(const gen_graph *g, const gen_id *roots, int nroots, uint8_t *mark);

#endif
