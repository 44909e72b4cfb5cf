/* opt_pool.h — evaluation of a batch of candidates on a pool of threads.
 *
 * Each worker owns its context (problem->ctx_create(worker, user), called in
 * the worker's thread); the problem's user data is shared read only.  A
 * worker takes the next unevaluated candidate (a dynamic queue) and writes
 * its result into that candidate's slot, so the batch's results do not depend
 * on which worker evaluated what.  With one thread the batch is evaluated in
 * the calling thread, except for a pool made by opt_pool_new_async, whose
 * workers are always threads of their own: its caller starts a batch, may
 * claim candidates to evaluate elsewhere (another MPI rank) while the
 * workers take the rest, reports those as finished, and waits. */
#ifndef OPT_POOL_H
#define OPT_POOL_H

#include "opt_search.h"

typedef struct opt_pool opt_pool;

/* threads >= 1 workers numbered worker_base .. worker_base+threads-1.
 * NULL on failure (message in err). */
opt_pool *opt_pool_new(const opt_problem *p, int threads, int worker_base,
                       char *err, int errlen);
opt_pool *opt_pool_new_async(const opt_problem *p, int threads, int worker_base,
                             char *err, int errlen);
int opt_pool_run(void *pool, opt_batch *b, char *err, int errlen); /* opt_evaluator.run */

/* The asynchronous pieces of opt_pool_run (threaded pools only).  start
 * posts b (m > 0) to the workers and returns; claim takes the next candidate
 * away from them (its index, or -1 when every candidate is taken); each
 * claimed candidate is reported with finished_elsewhere once its result is
 * in b; wait returns when every candidate of b has its result. */
void opt_pool_start(opt_pool *pool, opt_batch *b);
int opt_pool_claim(opt_pool *pool);
void opt_pool_finished_elsewhere(opt_pool *pool, int count);
void opt_pool_wait(opt_pool *pool);
int opt_pool_threads(const opt_pool *pool);
void opt_pool_free(opt_pool *pool);

/* Evaluate candidate j of b with the given worker identity and context. */
void opt_eval_one(const opt_problem *p, int worker, void *ctx, opt_batch *b, int j);

#endif
