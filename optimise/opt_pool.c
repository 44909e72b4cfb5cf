/* opt_pool.c — thread pool evaluator (see opt_pool.h). */
#include "opt_pool.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct opt_pool {
  const opt_problem *p;
  int threads;              /* number of workers */
  int inline_run;           /* one thread, batches run in the caller's thread */
  int base;                 /* worker index of worker 0 */
  pthread_t *tid;           /* [threads] (not for inline_run) */
  void **ctx;               /* [threads] worker contexts */
  struct opt_worker_arg *args; /* [threads] */
  pthread_mutex_t mu;
  pthread_cond_t work_cv;   /* a batch was posted, or shutdown */
  pthread_cond_t done_cv;   /* a batch finished, or a worker became ready */
  opt_batch *batch;         /* current batch or NULL */
  int next;                 /* next candidate to hand out */
  int remaining;            /* candidates not yet finished */
  int ready;                /* workers that have run ctx_create */
  int create_failed;        /* some ctx_create returned NULL */
  int shutdown;
  int nstarted;             /* threads created */
  int sync_ok;              /* mutex and condition variables initialised */
};

struct opt_worker_arg {
  opt_pool *pool;
  int index;                /* 0..threads-1 */
};

void opt_eval_one(const opt_problem *p, int worker, void *ctx, opt_batch *b, int j)
{
  opt_eval_info info;
  memset(&info, 0, sizeof info);
  info.worker = worker;
  info.ctx = ctx;
  info.eval_id = b->eval_id[j];
  info.poll = b->poll;
  info.status = OPT_EVAL_OK;
  info.center = b->center;
  info.center_out = b->center_out ? b->center_out + (size_t)j * (size_t)b->center_size : NULL;
  double v = p->f(b->x + (size_t)j * (size_t)b->n, p->user, &info);
  if (b->center_ok)
    b->center_ok[j] = b->center_out && info.center_written;
  int st = info.status;
  if (st != OPT_EVAL_OK && st != OPT_EVAL_PENALISED && st != OPT_EVAL_FATAL) {
    st = OPT_EVAL_FATAL;
    snprintf(info.message, sizeof info.message, "objective set an unknown status %d",
             (int)info.status);
  }
  if (isnan(v) && st != OPT_EVAL_FATAL) {
    /* A NaN objective is a failed candidate, worth +inf. */
    v = INFINITY;
    if (st == OPT_EVAL_OK && !info.message[0])
      snprintf(info.message, sizeof info.message, "objective returned NaN");
    st = OPT_EVAL_PENALISED;
  }
  info.message[OPT_MSG_LEN - 1] = '\0';
  b->f[j] = v;
  b->status[j] = st;
  memcpy(b->msg[j], info.message, OPT_MSG_LEN);
}

static void *worker_main(void *argp)
{
  struct opt_worker_arg *a = argp;
  opt_pool *pool = a->pool;
  const opt_problem *p = pool->p;
  int worker = pool->base + a->index;
  void *ctx = NULL;
  int failed = 0;
  if (p->ctx_create) {
    ctx = p->ctx_create(worker, p->user);
    failed = ctx == NULL;
  }
  pthread_mutex_lock(&pool->mu);
  pool->ctx[a->index] = ctx;
  pool->ready++;
  if (failed)
    pool->create_failed = 1;
  pthread_cond_broadcast(&pool->done_cv);
  for (;;) {
    while (!pool->shutdown && (!pool->batch || pool->next >= pool->batch->m))
      pthread_cond_wait(&pool->work_cv, &pool->mu);
    if (pool->shutdown)
      break;
    opt_batch *b = pool->batch;
    int j = pool->next++;
    pthread_mutex_unlock(&pool->mu);
    opt_eval_one(p, worker, ctx, b, j);
    pthread_mutex_lock(&pool->mu);
    if (--pool->remaining == 0)
      pthread_cond_broadcast(&pool->done_cv);
  }
  pthread_mutex_unlock(&pool->mu);
  if (ctx && p->ctx_destroy)
    p->ctx_destroy(ctx, p->user);
  return NULL;
}

static opt_pool *pool_new(const opt_problem *p, int threads, int worker_base, int async,
                          char *err, int errlen)
{
  if (threads < 1) {
    snprintf(err, (size_t)errlen, "threads must be >= 1 (got %d)", threads);
    return NULL;
  }
  opt_pool *pool = calloc(1, sizeof *pool);
  if (!pool) {
    snprintf(err, (size_t)errlen, "out of memory");
    return NULL;
  }
  pool->p = p;
  pool->threads = threads;
  pool->inline_run = threads == 1 && !async;
  pool->base = worker_base;
  pool->ctx = calloc((size_t)threads, sizeof *pool->ctx);
  if (!pool->ctx) {
    free(pool);
    snprintf(err, (size_t)errlen, "out of memory");
    return NULL;
  }
  if (pool->inline_run) {
    if (p->ctx_create) {
      pool->ctx[0] = p->ctx_create(worker_base, p->user);
      if (!pool->ctx[0]) {
        snprintf(err, (size_t)errlen, "worker %d: context creation failed", worker_base);
        opt_pool_free(pool);
        return NULL;
      }
    }
    return pool;
  }
  pool->tid = calloc((size_t)threads, sizeof *pool->tid);
  pool->args = calloc((size_t)threads, sizeof *pool->args);
  if (!pool->tid || !pool->args) {
    snprintf(err, (size_t)errlen, "out of memory");
    opt_pool_free(pool);
    return NULL;
  }
  pthread_mutex_init(&pool->mu, NULL);
  pthread_cond_init(&pool->work_cv, NULL);
  pthread_cond_init(&pool->done_cv, NULL);
  pool->sync_ok = 1;
  for (int t = 0; t < threads; t++) {
    pool->args[t].pool = pool;
    pool->args[t].index = t;
    if (pthread_create(&pool->tid[t], NULL, worker_main, &pool->args[t]) != 0) {
      snprintf(err, (size_t)errlen, "could not start evaluation thread %d of %d", t + 1,
               threads);
      opt_pool_free(pool);
      return NULL;
    }
    pool->nstarted++;
  }
  pthread_mutex_lock(&pool->mu);
  while (pool->ready < threads)
    pthread_cond_wait(&pool->done_cv, &pool->mu);
  int failed = pool->create_failed;
  pthread_mutex_unlock(&pool->mu);
  if (failed) {
    snprintf(err, (size_t)errlen, "a worker's context creation failed");
    opt_pool_free(pool);
    return NULL;
  }
  return pool;
}

opt_pool *opt_pool_new(const opt_problem *p, int threads, int worker_base, char *err,
                       int errlen)
{
  return pool_new(p, threads, worker_base, 0, err, errlen);
}

opt_pool *opt_pool_new_async(const opt_problem *p, int threads, int worker_base, char *err,
                             int errlen)
{
  return pool_new(p, threads, worker_base, 1, err, errlen);
}

void opt_pool_start(opt_pool *pool, opt_batch *b)
{
  pthread_mutex_lock(&pool->mu);
  pool->batch = b;
  pool->next = 0;
  pool->remaining = b->m;
  pthread_cond_broadcast(&pool->work_cv);
  pthread_mutex_unlock(&pool->mu);
}

int opt_pool_claim(opt_pool *pool)
{
  pthread_mutex_lock(&pool->mu);
  int j = pool->batch && pool->next < pool->batch->m ? pool->next++ : -1;
  pthread_mutex_unlock(&pool->mu);
  return j;
}

void opt_pool_finished_elsewhere(opt_pool *pool, int count)
{
  pthread_mutex_lock(&pool->mu);
  pool->remaining -= count;
  if (pool->remaining == 0)
    pthread_cond_broadcast(&pool->done_cv);
  pthread_mutex_unlock(&pool->mu);
}

void opt_pool_wait(opt_pool *pool)
{
  pthread_mutex_lock(&pool->mu);
  while (pool->remaining > 0)
    pthread_cond_wait(&pool->done_cv, &pool->mu);
  pool->batch = NULL;
  pthread_mutex_unlock(&pool->mu);
}

int opt_pool_run(void *self, opt_batch *b, char *err, int errlen)
{
  (void)err;
  (void)errlen;
  opt_pool *pool = self;
  if (b->m <= 0)
    return 0;
  if (pool->inline_run) {
    for (int j = 0; j < b->m; j++)
      opt_eval_one(pool->p, pool->base, pool->ctx[0], b, j);
    return 0;
  }
  opt_pool_start(pool, b);
  opt_pool_wait(pool);
  return 0;
}

int opt_pool_threads(const opt_pool *pool) { return pool->threads; }

void opt_pool_free(opt_pool *pool)
{
  if (!pool)
    return;
  if (pool->inline_run) {
    if (pool->ctx[0] && pool->p->ctx_destroy)
      pool->p->ctx_destroy(pool->ctx[0], pool->p->user);
  } else if (pool->sync_ok) {
    pthread_mutex_lock(&pool->mu);
    pool->shutdown = 1;
    pthread_cond_broadcast(&pool->work_cv);
    pthread_mutex_unlock(&pool->mu);
    for (int t = 0; t < pool->nstarted; t++)
      pthread_join(pool->tid[t], NULL);
    pthread_mutex_destroy(&pool->mu);
    pthread_cond_destroy(&pool->work_cv);
    pthread_cond_destroy(&pool->done_cv);
  }
  free(pool->tid);
  free(pool->args);
  free(pool->ctx);
  free(pool);
}
