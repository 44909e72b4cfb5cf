/* gen_driver.h — the generator's pipeline, shared by `gaitgen` (the build's
 * generator) and `gait generate`.
 *
 * Passes, in order:
 *   parse          read and validate the model file (gm_model_load)
 *   derive         kinematics, M, bias, Q, residual, contact Jacobians, ...
 *   differentiate  d(contact velocity)/dq, dR/dq, dR/dqd
 *   bake           parameters -> the model's numbers (only with --bake)
 *   factor         forward dynamics through a sparse symbolic U D U^T of M
 *   hoist          parameter-only subexpressions -> derived parameters
 *   emit           schedule and write <name>.h and <name>.c
 * The graph invariant checker (gen_graph_check) runs after every pass in
 * debug builds and with --check; --dump-after PASS prints the graph (or, for
 * parse, the coordinate and parameter layout) to stdout after that pass. */
#ifndef GEN_DRIVER_H
#define GEN_DRIVER_H

#include <stdio.h>

typedef struct gen_driver_opts {
  const char *model;      /* model file */
  const char *out_dir;    /* NULL: stop after the dump (needs dump_after) */
  const char *name;       /* C prefix; NULL: model name (+ "_baked") */
  int bake;               /* fold the model's numbers in */
  const char *dump_after; /* pass name or NULL */
  int check;              /* run the checker between passes (always in debug) */
  int verbose;            /* pass timings and graph sizes on stderr */
  const char *prog;       /* for messages: "gaitgen", "gait generate" */
} gen_driver_opts;

/* Pass names in order (NULL-terminated). */
extern const char *const gen_driver_passes[];

/* Run the pipeline.  Returns the exit status: 0 ok, 2 bad usage or bad model
 * (message on stderr: the reader's "FILE:LINE: FIELD: ..."), 1 failure. */
int gen_driver_run(const gen_driver_opts *o);

/* Parse the command line (argv[0] = program or command name) and run. */
int gen_driver_main(int argc, char **argv, const char *prog);

void gen_driver_usage(FILE *f, const char *prog);

#endif
