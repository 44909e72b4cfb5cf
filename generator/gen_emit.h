/* gen_emit.h — scheduling and C99 emission of expression graphs.
 *
 * The scheduler collects the nodes reachable from a function's outputs, orders
 * them so operands come first (a deterministic depth-first post-order over the
 * outputs in the order given), and emits each shared non-leaf node once as a
 * `const double tN = ...;` temporary (N numbered in schedule order, so two runs
 * on the same graph give byte-identical text).  Nodes used once are inlined
 * into their single user when that keeps lines short (at most 12 nodes).
 * Each symbol used is read once at the top, `const double sN =
 * <family array>[index];`, so every input is loaded before the first output
 * is stored (outputs may alias inputs).  Each output's assignment follows the
 * temporaries it needs.  Constants are printed with 17 significant digits as
 * C doubles ("2.0", "(-0.5)"), x*x for a product of a node with itself (never
 * pow), a + (-b) and a + (-c) as a - b and a - c.  Parentheses keep the
 * graph's exact order of operations.  Family arrays and output arrays that
 * the function does not use get a `(void)name;` so -Wunused-parameter stays
 * quiet.  The emitted code calls gen_sin/gen_cos (generator/gen_math.h) and
 * sqrt: the file needs <math.h> and "gen_math.h".
 */
#ifndef GEN_EMIT_H
#define GEN_EMIT_H

#include <stdio.h>
#include "gen_expr.h"

typedef struct gen_emit_out {
  const char *array;    /* C name of the output array, e.g. "M" */
  const gen_id *roots;  /* n expressions: array[i] = roots[i] */
  int n;
  int skip_zero;        /* 1: entries that are the constant 0 are not written
                           (structural zeros of a fixed sparsity pattern) */
} gen_emit_out;

/* Emit one C function:
 *   <signature>
 *   {
 *     ...temporaries...
 *     array[i] = ...;
 *   }
 * family_arrays[f] is the C array name for symbol family f (NULL: family not
 * allowed in this function; emitting it is an error).
 * Returns 0, or -1 with a message on stderr; on error nothing is written
 * (everything is validated first), except after an I/O error, which returns
 * -1 without a message (ferror(f) is set; the caller names the file). */
int gen_emit_function(FILE *f, const gen_graph *g, const char *signature,
                      const char *const *family_arrays, int nfamilies,
                      const gen_emit_out *outs, int nouts);

#endif
