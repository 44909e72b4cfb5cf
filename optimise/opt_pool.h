/* opt_pool.h — evaluation of a batch of candidates on a pool of threads.
 *
 * Each worker owns its context (problem->ctx_create(worker, user), called in
 * the worker's thread); the problem's user data is shared read only.  A
 * worker takes the next unevaluated candidate (a dynamic queue) and writes
 * its result into that candidate's slot, so the batch's results do not depend
 * on which worker evaluated what.  With one thread the batch is evaluated in
 * the calling thread. */
#ifndef OPT_POOL_H
#define OPT_POOL_H

#include "opt_search.h"

typedef struct opt_pool opt_pool;

/* threads >= 1 workers numbered worker_base .. worker_base+threads-1.
 * NULL on failure (message in err). */
opt_pool *opt_pool_new(const opt_problem *p, int threads, int worker_base,
                       char *err, int errlen);
int opt_pool_run(void *pool, opt_batch *b, char *err, int errlen); /* opt_evaluator.run */
int opt_pool_threads(const opt_pool *pool);
void opt_pool_free(opt_pool *pool);

/* Evaluate candidate j of b with the given worker identity and context. */
void opt_eval_one(const opt_problem *p, int worker, void *ctx, opt_batch *b, int j);

#endif
