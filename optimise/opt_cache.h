/* opt_cache.h — cache of evaluated points, keyed by the exact bit pattern of
 * x (FNV-1a of its n doubles), kept in insertion order so that a checkpoint
 * lists it the same way on every run. */
#ifndef OPT_CACHE_H
#define OPT_CACHE_H

#include <stddef.h>

typedef struct opt_cache {
  int n;                    /* variables per point */
  long count;               /* entries */
  long cap;                 /* capacity of the entry arrays */
  double *x;                /* [cap][n] points, insertion order */
  double *f;                /* [cap] objective values */
  int *status;              /* [cap] opt_eval_status (OK or PENALISED) */
  long *slot;               /* [nslot] entry index + 1, 0 = empty */
  long nslot;               /* power of two, > 2·count */
} opt_cache;

int opt_cache_init(opt_cache *c, int n);               /* 0 or -1 (memory) */
void opt_cache_free(opt_cache *c);
/* Entry index of x, or -1. */
long opt_cache_find(const opt_cache *c, const double *x);
/* Add x (not present); entry index or -1 (memory). */
long opt_cache_add(opt_cache *c, const double *x, double f, int status);

#endif
