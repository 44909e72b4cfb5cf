/* bench_opt_common.h — the synthetic objective of the optimiser benchmark:
 * a quadratic plus a deterministic busy loop (a logistic-map chain of
 * `iters` steps, seeded from x) costing a few milliseconds of CPU. */
#ifndef BENCH_OPT_COMMON_H
#define BENCH_OPT_COMMON_H

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "gu_util.h"
#include "opt_search.h"

#define BENCH_N 4

typedef struct bench_obj {
  long iters;               /* busy-loop length per evaluation */
} bench_obj;

static double bench_f(const double *x, void *user, opt_eval_info *info)
{
  (void)info;
  const bench_obj *o = user;
  double s = 0, q = 0;
  for (int i = 0; i < BENCH_N; i++) {
    double d = x[i] - (0.3 + 0.1 * i);
    q += (1.0 + i) * d * d;
    s += x[i];
  }
  double y = 0.3 + 0.4 * (s - floor(s));
  for (long k = 0; k < o->iters; k++)
    y = 3.9 * y * (1.0 - y);
  return q + 1e-9 * y;
}

static void bench_setup(bench_obj *o, const double *x0, opt_problem *p, opt_settings *s,
                        int threads, long evals)
{
  *p = opt_default_problem();
  p->n = BENCH_N;
  p->x0 = x0;
  p->f = bench_f;
  p->user = o;
  *s = opt_default_settings();
  s->threads = threads;
  s->max_evals = evals;
  s->progress = 0;
}

static uint64_t bench_hash(const double *x) { return gu_fnv1a(GU_FNV_INIT, x, BENCH_N * sizeof *x); }

#endif
