/* opt_cache.c — point cache (see opt_cache.h). */
#include "opt_cache.h"

#include <stdlib.h>
#include <string.h>

#include "gu_util.h"

static size_t hash_point(const double *x, int n)
{
  return (size_t)gu_fnv1a(GU_FNV_INIT, x, (size_t)n * sizeof *x);
}

int opt_cache_init(opt_cache *c, int n)
{
  memset(c, 0, sizeof *c);
  c->n = n;
  c->cap = 64;
  c->nslot = 256;
  c->x = malloc((size_t)c->cap * (size_t)n * sizeof *c->x);
  c->f = malloc((size_t)c->cap * sizeof *c->f);
  c->status = malloc((size_t)c->cap * sizeof *c->status);
  c->slot = calloc((size_t)c->nslot, sizeof *c->slot);
  if (!c->x || !c->f || !c->status || !c->slot) {
    opt_cache_free(c);
    return -1;
  }
  return 0;
}

void opt_cache_free(opt_cache *c)
{
  free(c->x);
  free(c->f);
  free(c->status);
  free(c->slot);
  memset(c, 0, sizeof *c);
}

long opt_cache_find(const opt_cache *c, const double *x)
{
  size_t mask = (size_t)c->nslot - 1;
  size_t bytes = (size_t)c->n * sizeof *x;
  for (size_t h = hash_point(x, c->n) & mask;; h = (h + 1) & mask) {
    long e = c->slot[h];
    if (e == 0)
      return -1;
    if (memcmp(c->x + (size_t)(e - 1) * (size_t)c->n, x, bytes) == 0)
      return e - 1;
  }
}

static void insert_slot(long *slot, long nslot, size_t h, long entry)
{
  size_t mask = (size_t)nslot - 1;
  for (h &= mask; slot[h] != 0; h = (h + 1) & mask)
    ;
  slot[h] = entry + 1;
}

long opt_cache_add(opt_cache *c, const double *x, double f, int status)
{
  size_t n = (size_t)c->n;
  if (c->count == c->cap) {
    long cap = c->cap * 2;
    double *nx = realloc(c->x, (size_t)cap * n * sizeof *nx);
    if (!nx)
      return -1;
    c->x = nx;
    double *nf = realloc(c->f, (size_t)cap * sizeof *nf);
    if (!nf)
      return -1;
    c->f = nf;
    int *ns = realloc(c->status, (size_t)cap * sizeof *ns);
    if (!ns)
      return -1;
    c->status = ns;
    c->cap = cap;
  }
  if (2 * (c->count + 1) >= c->nslot) {
    long nslot = c->nslot * 2;
    long *ns = calloc((size_t)nslot, sizeof *ns);
    if (!ns)
      return -1;
    for (long e = 0; e < c->count; e++)
      insert_slot(ns, nslot, hash_point(c->x + (size_t)e * n, c->n), e);
    free(c->slot);
    c->slot = ns;
    c->nslot = nslot;
  }
  long e = c->count++;
  memcpy(c->x + (size_t)e * n, x, n * sizeof *x);
  c->f[e] = f;
  c->status[e] = status;
  insert_slot(c->slot, c->nslot, hash_point(x, c->n), e);
  return e;
}
