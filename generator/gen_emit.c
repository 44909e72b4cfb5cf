/* gen_emit.c — scheduling and C99 emission of one function.
 *
 * Pass 1 (validate): mark the nodes reachable from the written outputs, count
 * each node's uses (operand references plus output references) and check
 * that every symbol's family has an array name and every constant is finite.
 * Nothing is written when this fails.
 *
 * Pass 2 (schedule and print): an iterative depth-first post-order over the
 * outputs in the order given, operand a before b.  When a non-leaf node is
 * finished it becomes a temporary `const double tN = ...;` if it is used more
 * than once, or if inlining it would make its expression bigger than
 * INLINE_MAX nodes; otherwise it is printed inside its single user.  Once an
 * output's expression is finished its assignment is written, so temporaries
 * are defined close to their uses (short live ranges for the C compiler).
 * Every symbol used is first read into a local `const double sN = q[i];`
 * (N in node-id order): all loads come before the first store, so outputs
 * may alias inputs and the compiler has no store/load aliasing to resolve.
 *
 * Measured on a 62k-operation function with 375 outputs (gcc 12, -O2): emit
 * 0.04 s, compile about 17-20 s user time whatever INLINE_MAX (1, 12 or 30),
 * dominated by register allocation of the one huge basic block; -O1 took
 * 11 s.  Hoisting the loads made no measurable difference to compile time.
 *
 * Printing keeps the graph's exact order of operations: parentheses follow C
 * precedence and left associativity, so `a + (b + c)` keeps its parentheses.
 * a + (-b) and a + c with c < 0 print as subtractions (exact in IEEE).
 * Inlined expressions are printed recursively; the depth is at most
 * INLINE_MAX because a node is inlined only when its inlined size is at most
 * that.
 */
#include "gen_emit.h"
#include "gen_internal.h"

#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Largest expression (in nodes, leaves and temporaries counting 1) printed
 * inline.  Inlining small single-use subexpressions cuts the emitted text to
 * about a third (fewer lines to read and parse); gcc's time barely changes. */
#ifndef INLINE_MAX
#define INLINE_MAX 12
#endif

enum { PREC_ADD = 1, PREC_MUL = 2, PREC_UNARY = 3, PREC_PRIMARY = 4 };

typedef struct emitter {
  FILE *f;
  const gen_node *nodes;
  const char *const *fam; /* [nfam] symbol family array names */
  int nfam;
  uint32_t *uses;         /* [size] operand and output references */
  uint32_t *temp;         /* [size] temporary number or GEN_NONE */
  uint8_t *cost;          /* [size] size of the node's inline expression */
  uint8_t *state;         /* [size] 0 unseen, 1 expanded, 2 scheduled */
  uint32_t ntemps;
} emitter;

static int is_leaf(const gen_node *x) { return x->op == GEN_CONST || x->op == GEN_SYM; }

static void put_const(FILE *f, double v)
{
  char buf[64];
  snprintf(buf, sizeof buf, "%.17g", v);
  int plain = strpbrk(buf, ".eEn") == NULL; /* "2" -> "2.0"; inf/nan never get here */
  if (v < 0 || (v == 0 && signbit(v)))
    fprintf(f, "(%s%s)", buf, plain ? ".0" : "");
  else
    fprintf(f, "%s%s", buf, plain ? ".0" : "");
}

static int prec(const emitter *E, gen_id n)
{
  const gen_node *x = &E->nodes[n];
  if (E->temp[n] != GEN_NONE || is_leaf(x)) return PREC_PRIMARY;
  switch ((gen_op)x->op) {
  case GEN_ADD: return PREC_ADD;
  case GEN_MUL:
  case GEN_DIV: return PREC_MUL;
  case GEN_NEG: return PREC_UNARY;
  default: return PREC_PRIMARY;
  }
}

static void put_expr(emitter *E, gen_id n, int top);

/* Operand n of an operator of precedence p; parenthesised when its own
 * precedence is lower (left operand) or not higher (right operand). */
static void put_operand(emitter *E, gen_id n, int p, int right)
{
  int q = prec(E, n);
  int paren = right ? q <= p : q < p;
  if (paren) fputc('(', E->f);
  put_expr(E, n, 0);
  if (paren) fputc(')', E->f);
}

static int neg_const(const gen_node *x) { return x->op == GEN_CONST && x->value < 0; }

/* top: print the node's own expression even when it is a temporary (its
 * definition); otherwise a temporary prints as its name. */
static void put_expr(emitter *E, gen_id n, int top)
{
  const gen_node *x = &E->nodes[n];
  FILE *f = E->f;
  if (!top && E->temp[n] != GEN_NONE) {
    fprintf(f, "%c%" PRIu32, x->op == GEN_SYM ? 's' : 't', E->temp[n]);
    return;
  }
  switch ((gen_op)x->op) {
  case GEN_CONST: put_const(f, x->value); return;
  case GEN_SYM: fprintf(f, "%s[%" PRIu32 "]", E->fam[x->family], x->index); return;
  case GEN_ADD: {
    gen_id a = x->a, b = x->b;
    const gen_node *xa = &E->nodes[a], *xb = &E->nodes[b];
    if (neg_const(xb) || neg_const(xa)) { /* a + (-c) -> a - c */
      if (neg_const(xa)) {
        gen_id t = a;
        a = b;
        b = t;
      }
      put_operand(E, a, PREC_ADD, 0);
      fputs(" - ", f);
      put_const(f, -E->nodes[b].value);
      return;
    }
    int nb = xb->op == GEN_NEG && E->temp[b] == GEN_NONE;
    int na = xa->op == GEN_NEG && E->temp[a] == GEN_NONE;
    if (nb || na) { /* a + (-b) -> a - b; (-a) + b -> b - a */
      if (!nb) {
        gen_id t = a;
        a = b;
        b = t;
      }
      put_operand(E, a, PREC_ADD, 0);
      fputs(" - ", f);
      put_operand(E, E->nodes[b].a, PREC_ADD, 1);
      return;
    }
    put_operand(E, a, PREC_ADD, 0);
    fputs(" + ", f);
    put_operand(E, b, PREC_ADD, 1);
    return;
  }
  case GEN_MUL:
  case GEN_DIV:
    put_operand(E, x->a, PREC_MUL, 0);
    fputc(x->op == GEN_MUL ? '*' : '/', f);
    put_operand(E, x->b, PREC_MUL, 1);
    return;
  case GEN_NEG:
    fputc('-', f);
    put_operand(E, x->a, PREC_UNARY, 1);
    return;
  case GEN_SIN:
  case GEN_COS:
  case GEN_SQRT:
    /* gen_sin / gen_cos: gen_math.h's inline kernels (the emitted file
       includes it), so the trigonometry of a function is inlined and shared */
    fputs(x->op == GEN_SIN ? "gen_sin(" : x->op == GEN_COS ? "gen_cos(" : "sqrt(", f);
    put_expr(E, x->a, 0);
    fputc(')', f);
    return;
  case GEN_NOPS: break;
  }
}

static int written(const gen_graph *g, const gen_emit_out *o, int i)
{
  return !(o->skip_zero && gen_is_const(g, o->roots[i], 0.0));
}

/* Pass 1: reachability, use counts, validation.  0 or -1 (message printed). */
static int validate(emitter *E, const gen_graph *g, const gen_emit_out *outs, int nouts,
                    uint8_t *mark, uint8_t *famused)
{
  uint32_t size = gen_graph_size(g);
  gen__stack roots = {0};
  for (int k = 0; k < nouts; k++)
    for (int i = 0; i < outs[k].n; i++) {
      if (outs[k].roots[i] >= size) {
        fprintf(stderr, "gen_emit: %s[%d]: invalid node id %u\n", outs[k].array, i,
                (unsigned)outs[k].roots[i]);
        free(roots.v);
        return -1;
      }
      if (written(g, &outs[k], i)) gen__push(&roots, outs[k].roots[i]);
    }
  int rc = gen__mark_reachable(g, roots.v, (int)roots.n, mark);
  for (uint32_t r = 0; r < roots.n; r++) E->uses[roots.v[r]]++;
  free(roots.v);
  if (rc != 0) {
    fprintf(stderr, "gen_emit: graph has an invalid operand\n");
    return -1;
  }
  for (uint32_t id = 0; id < size; id++) {
    if (!mark[id]) continue;
    const gen_node *x = &E->nodes[id];
    if (x->op >= GEN_NOPS) {
      fprintf(stderr, "gen_emit: node %u has unknown op %u\n", (unsigned)id, x->op);
      return -1;
    }
    if (x->op == GEN_SYM) {
      if (x->family >= E->nfam || !E->fam[x->family]) {
        fprintf(stderr, "gen_emit: symbol family %u (index %" PRIu32 ") is not allowed here\n",
                (unsigned)x->family, x->index);
        return -1;
      }
      famused[x->family] = 1;
    } else if (x->op == GEN_CONST && !isfinite(x->value)) {
      fprintf(stderr, "gen_emit: node %u: constant is not finite\n", (unsigned)id);
      return -1;
    }
    int ar = gen_ops[x->op].arity;
    if (ar >= 1) E->uses[x->a]++;
    if (ar == 2) E->uses[x->b]++;
  }
  return 0;
}

/* A node is finished: decide inline or temporary and print a definition. */
static void finish(emitter *E, gen_id n, int is_root_only)
{
  const gen_node *x = &E->nodes[n];
  if (is_leaf(x)) {
    E->cost[n] = 1;
    return;
  }
  unsigned c = 1;
  int ar = gen_ops[x->op].arity;
  if (ar >= 1) c += E->cost[x->a];
  if (ar == 2) c += E->cost[x->b];
  if (is_root_only || (E->uses[n] == 1 && c <= INLINE_MAX)) {
    E->cost[n] = (uint8_t)c; /* <= 2 * INLINE_MAX + 1 */
    return;
  }
  E->temp[n] = E->ntemps++;
  E->cost[n] = 1;
  fprintf(E->f, "  const double t%" PRIu32 " = ", E->temp[n]);
  put_expr(E, n, 1);
  fputs(";\n", E->f);
}

/* Pass 2 for one output root. */
static void schedule(emitter *E, gen__stack *st, gen_id root)
{
  st->n = 0;
  gen__push(st, root);
  while (st->n) {
    gen_id n = st->v[st->n - 1];
    if (E->state[n] == 2) {
      st->n--;
      continue;
    }
    const gen_node *x = &E->nodes[n];
    if (E->state[n] == 0) {
      E->state[n] = 1;
      int ar = gen_ops[x->op].arity;
      if (ar == 2 && E->state[x->b] == 0) gen__push(st, x->b);
      if (ar >= 1 && E->state[x->a] == 0) gen__push(st, x->a);
      continue;
    }
    st->n--;
    E->state[n] = 2;
    /* an output used nowhere else is printed in its assignment */
    finish(E, n, n == root && E->uses[n] == 1);
  }
}

int gen_emit_function(FILE *f, const gen_graph *g, const char *signature,
                      const char *const *family_arrays, int nfamilies,
                      const gen_emit_out *outs, int nouts)
{
  uint32_t size = gen_graph_size(g);
  emitter E = {0};
  E.f = f;
  E.nodes = gen__nodes(g);
  E.fam = family_arrays;
  E.nfam = nfamilies < 0 ? 0 : nfamilies;
  E.uses = gen__xcalloc(size, sizeof *E.uses);
  E.temp = gen__xrealloc(NULL, size, sizeof *E.temp);
  memset(E.temp, 0xff, (size_t)size * sizeof *E.temp);
  E.cost = gen__xcalloc(size, 1);
  E.state = gen__xcalloc(size, 1);
  uint8_t *mark = gen__xcalloc(size, 1);
  uint8_t famused[256] = {0};
  int rc = validate(&E, g, outs, nouts, mark, famused);
  if (rc == 0) {
    fprintf(f, "%s\n{\n", signature);
    for (int k = 0; k < E.nfam; k++) { /* silence unused-parameter warnings */
      if (!family_arrays[k] || famused[k]) continue;
      int dup = 0;
      for (int j = 0; j < k; j++)
        if (family_arrays[j] && strcmp(family_arrays[j], family_arrays[k]) == 0) dup = 1;
      if (!dup) fprintf(f, "  (void)%s;\n", family_arrays[k]);
    }
    for (int k = 0; k < nouts; k++) {
      int any = 0;
      for (int i = 0; i < outs[k].n; i++) any |= written(g, &outs[k], i);
      if (!any) fprintf(f, "  (void)%s;\n", outs[k].array);
    }
    uint32_t nsyms = 0; /* every input is read once, before any output is written */
    for (uint32_t id = 0; id < size; id++) {
      if (!mark[id] || E.nodes[id].op != GEN_SYM) continue;
      E.temp[id] = nsyms++;
      fprintf(f, "  const double s%" PRIu32 " = ", E.temp[id]);
      put_expr(&E, id, 1);
      fputs(";\n", f);
    }
    gen__stack st = {0};
    for (int k = 0; k < nouts; k++)
      for (int i = 0; i < outs[k].n; i++) {
        if (!written(g, &outs[k], i)) continue;
        gen_id r = outs[k].roots[i];
        schedule(&E, &st, r);
        fprintf(f, "  %s[%d] = ", outs[k].array, i);
        put_expr(&E, r, 0);
        fputs(";\n", f);
      }
    free(st.v);
    fputs("}\n", f);
    if (ferror(f))
      rc = -1; /* the caller names the file */
  }
  free(mark);
  free(E.uses);
  free(E.temp);
  free(E.cost);
  free(E.state);
  return rc;
}
