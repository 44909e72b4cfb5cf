/* opt_state.h — the pattern search's state between polls (internal), and its
 * checkpoint and log files.  See docs/optimise.md for the file formats. */
#ifndef OPT_STATE_H
#define OPT_STATE_H

#include <stdint.h>
#include <stdio.h>

#include "opt_cache.h"
#include "opt_search.h"

/* Everything the search needs to continue; a checkpoint is this, written
 * after a completed poll.  Points live on the mesh x = x0 + k·h, h_i =
 * delta0·2^-last_level·s_i, so a point reached twice has the same bits. */
typedef struct opt_state {
  int n;
  int level;                /* Δ = delta0·2^-level */
  int last_level;           /* finest level: delta0·2^-last_level >= delta_min */
  long poll;                /* completed polls (0 after the start point) */
  long evals, cache_hits, skipped, failures, accepted;
  long screens, rejected, fallbacks; /* screened polling (opt_settings.screen) */
  int restarts;             /* restarts done (opt_settings.restarts) */
  long cycle_accepted;      /* `accepted` when the current cycle began */
  long log_bytes;           /* length of the log after the last poll */
  int64_t *k;               /* [n] mesh coordinates of the base point */
  double *x;                /* [n] base point */
  double fx;                /* objective at x */
  int fstatus;              /* opt_eval_status of fx */
  opt_cache cache;
} opt_state;

int opt_state_init(opt_state *st, int n);    /* 0 or -1 (memory) */
void opt_state_free(opt_state *st);

/* Atomically replace `path` with the state; 0 or -1 (errno). */
int opt_ckpt_write(const char *path, uint64_t hash, const opt_state *st);
/* Read `path` into st (initialised with n); 1 = read, 0 = file absent,
 * -1 = unreadable, damaged or another problem's (message in msg). */
int opt_ckpt_read(const char *path, uint64_t hash, opt_state *st, char *msg, int msglen);

/* Append the base point (just accepted) to the log and flush; 0 or -1.
 * Line: poll evals Δ f x[0..n-1] (hex floats), then "# f=<decimal>". */
int opt_log_point(FILE *f, const opt_state *st, double delta);

#endif
