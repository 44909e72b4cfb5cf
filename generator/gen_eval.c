/* gen_eval.c — passes that read a graph: reachability, numerical evaluation,
 * operation counts and the textual dump.
 *
 * Operands always have smaller ids than their users (gen_graph_check), so a
 * single ascending sweep over the marked nodes evaluates every operand before
 * its users: no recursion, linear in the graph size.
 */
#include "gen_expr.h"
#include "gen_internal.h"

#include <inttypes.h>
#include <math.h>
#include <stdlib.h>

int gen__mark_reachable(const gen_graph *g, const gen_id *roots, int nroots, uint8_t *mark)
{
  const gen_node *nodes = gen__nodes(g);
  uint32_t size = gen_graph_size(g);
  gen__stack st = {0};
  int rc = 0;
  for (int r = 0; r < nroots; r++) {
    if (roots[r] >= size) {
      rc = -1;
      break;
    }
    if (mark[roots[r]]) continue;
    mark[roots[r]] = 1;
    gen__push(&st, roots[r]);
    while (st.n) {
      const gen_node *x = &nodes[st.v[--st.n]];
      int ar = x->op < GEN_NOPS ? gen_ops[x->op].arity : 0;
      gen_id ops[2] = {x->a, x->b};
      for (int k = 0; k < ar; k++) {
        if (ops[k] >= size) {
          rc = -1;
          continue;
        }
        if (!mark[ops[k]]) {
          mark[ops[k]] = 1;
          gen__push(&st, ops[k]);
        }
      }
    }
  }
  free(st.v);
  return rc;
}

int gen_eval(const gen_graph *g, const gen_id *roots, int nroots, gen_symval_fn sym,
             void *user, double *out)
{
  uint32_t size = gen_graph_size(g);
  if (nroots <= 0) return 0;
  uint8_t *mark = gen__xcalloc(size, 1);
  if (gen__mark_reachable(g, roots, nroots, mark) != 0) {
    free(mark);
    return -1;
  }
  double *val = gen__xrealloc(NULL, size, sizeof *val);
  const gen_node *nodes = gen__nodes(g);
  uint32_t hi = 0; /* the largest root: nothing above it is reachable */
  for (int r = 0; r < nroots; r++)
    if (roots[r] > hi) hi = roots[r];
  for (uint32_t id = 0; id <= hi; id++) {
    if (!mark[id]) continue;
    const gen_node *x = &nodes[id];
    double a = gen_ops[x->op].arity >= 1 ? val[x->a] : 0.0;
    double b = gen_ops[x->op].arity == 2 ? val[x->b] : 0.0;
    double v;
    switch ((gen_op)x->op) {
    case GEN_CONST: v = x->value; break;
    case GEN_SYM: v = sym(user, x->family, x->index); break;
    case GEN_ADD: v = a + b; break;
    case GEN_MUL: v = a * b; break;
    case GEN_NEG: v = -a; break;
    case GEN_DIV: v = a / b; break;
    case GEN_SIN: v = sin(a); break;
    case GEN_COS: v = cos(a); break;
    case GEN_SQRT: v = sqrt(a); break;
    default: v = NAN; break;
    }
    val[id] = v;
  }
  for (int r = 0; r < nroots; r++) out[r] = val[roots[r]];
  free(val);
  free(mark);
  return 0;
}

void gen_count(const gen_graph *g, const gen_id *roots, int nroots, gen_opcount *out)
{
  uint32_t size = gen_graph_size(g);
  const gen_node *nodes = gen__nodes(g);
  uint8_t *mark = gen__xcalloc(size, 1);
  gen__mark_reachable(g, roots, nroots, mark);
  for (int k = 0; k < GEN_NOPS; k++) out->by_op[k] = 0;
  out->total = 0;
  for (uint32_t id = 0; id < size; id++) {
    if (!mark[id] || nodes[id].op >= GEN_NOPS) continue;
    out->by_op[nodes[id].op]++;
    if (nodes[id].op != GEN_CONST && nodes[id].op != GEN_SYM) out->total++;
  }
  free(mark);
}

static void dump_node(FILE *f, const gen_node *x, gen_id id)
{
  if (x->op >= GEN_NOPS) {
    fprintf(f, "%%%u = ?op%u\n", (unsigned)id, (unsigned)x->op);
    return;
  }
  fprintf(f, "%%%u = %s", (unsigned)id, gen_ops[x->op].name);
  switch ((gen_op)x->op) {
  case GEN_CONST: fprintf(f, " %.17g\n", x->value); return;
  case GEN_SYM: fprintf(f, " %u[%" PRIu32 "]\n", (unsigned)x->family, x->index); return;
  default: break;
  }
  if (gen_ops[x->op].arity >= 1) fprintf(f, " %%%u", (unsigned)x->a);
  if (gen_ops[x->op].arity == 2) fprintf(f, ", %%%u", (unsigned)x->b);
  fputc('\n', f);
}

void gen_graph_dump(const gen_graph *g, const gen_id *roots, int nroots, FILE *f)
{
  uint32_t size = gen_graph_size(g);
  const gen_node *nodes = gen__nodes(g);
  uint8_t *mark = NULL;
  if (roots) {
    mark = gen__xcalloc(size, 1);
    gen__mark_reachable(g, roots, nroots, mark);
  }
  fprintf(f, "; graph: %u nodes%s\n", (unsigned)size, gen_graph_naive(g) ? " (naive)" : "");
  for (uint32_t id = 0; id < size; id++)
    if (!mark || mark[id]) dump_node(f, &nodes[id], id);
  if (roots) {
    fprintf(f, "; roots:");
    for (int r = 0; r < nroots; r++) fprintf(f, " %%%u", (unsigned)roots[r]);
    fputc('\n', f);
  }
  free(mark);
}
