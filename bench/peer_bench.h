/* peer_bench.h — `gait bench`: our generated equations of motion and stepper
 * against MuJoCo, Simbody and SUNDIALS on the same walker (docs/benchmarks.md). */
#ifndef PEER_BENCH_H
#define PEER_BENCH_H

#include <stdio.h>

#define PEER_BENCH_SKIP 77   /* exit code: a peer is missing (CTest SKIP) */

typedef struct peer_bench_opts {
  const char *model;     /* model file; NULL: models/normal.yaml */
  const char *out_dir;   /* NULL: print only */
  int quick;             /* agreement and convergence only, no timings */
  int no_pendulum;
  int no_sim;
} peer_bench_opts;

/* Run; returns 0, 1 (disagreement or a failed check), 2 (bad input) or
 * PEER_BENCH_SKIP (a peer is missing). */
int peer_bench_run(const peer_bench_opts *o);

/* The driven pendulum of thesis 3.1.2 (bench/bench_pendulum.c).  Prints its
 * table to f, writes CSV rows into csv (may be NULL).  Returns 0 or 1. */
int bench_pendulum_run(FILE *f, FILE *csv, int quick);

#endif
