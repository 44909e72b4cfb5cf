/* opt_search.c — the pattern search loop (see opt_search.h, docs/optimise.md). */
#include "opt_search.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gu_progress.h"
#include "gu_util.h"
#include "opt_pool.h"
#include "opt_state.h"

#define MAX_LEVELS 50
#define MAX_MESH_K 4503599627370496LL /* 2^52: mesh coordinates stay exact */

opt_problem opt_default_problem(void)
{
  opt_problem p;
  memset(&p, 0, sizeof p);
  return p;
}

opt_settings opt_default_settings(void)
{
  opt_settings s;
  memset(&s, 0, sizeof s);
  s.delta0 = 0.25;
  s.delta_min = 0.0025;
  s.poll_batch = 0;
  s.max_evals = 0;
  s.threads = 1;
  s.progress = -1;
  return s;
}

const char *opt_status_name(opt_status st)
{
  switch (st) {
  case OPT_CONVERGED: return "converged";
  case OPT_MAX_EVALS: return "max-evals";
  case OPT_FATAL: return "fatal";
  case OPT_ERR_INPUT: return "bad-input";
  case OPT_ERR_IO: return "io-error";
  case OPT_ERR_WORKER: return "worker-error";
  case OPT_INTERRUPTED: return "interrupted";
  }
  return "unknown";
}

static double lower_of(const opt_problem *p, int i) { return p->lower ? p->lower[i] : -INFINITY; }
static double upper_of(const opt_problem *p, int i) { return p->upper ? p->upper[i] : INFINITY; }
static double scale_of(const opt_problem *p, int i) { return p->scale ? p->scale[i] : 1.0; }

/* Finest level: the largest j with delta0·2^-j >= delta_min. */
static int last_level_of(const opt_settings *s)
{
  int j = 0;
  while (j < MAX_LEVELS && ldexp(s->delta0, -(j + 1)) >= s->delta_min)
    j++;
  return j;
}

int opt_check(const opt_problem *p, const opt_settings *s, char *msg, int msglen)
{
#define BAD(...) do { snprintf(msg, (size_t)msglen, __VA_ARGS__); return -1; } while (0)
  if (!p || !s)
    BAD("no problem or settings");
  if (p->n < 1)
    BAD("n: must be >= 1 (got %d)", p->n);
  if (!p->x0)
    BAD("x0: missing");
  if (!p->f)
    BAD("f: no objective function");
  for (int i = 0; i < p->n; i++) {
    double lo = lower_of(p, i), hi = upper_of(p, i), sc = scale_of(p, i);
    if (!isfinite(p->x0[i]))
      BAD("x0[%d]: not a finite number", i);
    if (isnan(lo) || isnan(hi) || lo > hi)
      BAD("bounds[%d]: lower %g > upper %g or not a number", i, lo, hi);
    if (p->x0[i] < lo || p->x0[i] > hi)
      BAD("x0[%d] = %g: outside the bounds [%g, %g]", i, p->x0[i], lo, hi);
    if (!isfinite(sc) || sc <= 0)
      BAD("scale[%d] = %g: must be finite and > 0", i, sc);
  }
  if (!isfinite(s->delta0) || s->delta0 <= 0)
    BAD("delta0 = %g: must be finite and > 0", s->delta0);
  if (!isfinite(s->delta_min) || s->delta_min <= 0 || s->delta_min > s->delta0)
    BAD("delta_min = %g: must be > 0 and <= delta0 (%g)", s->delta_min, s->delta0);
  if (ldexp(s->delta0, -MAX_LEVELS) >= s->delta_min)
    BAD("delta0/delta_min = %g: more than 2^%d halvings", s->delta0 / s->delta_min,
        MAX_LEVELS);
  if (s->poll_batch < 0)
    BAD("poll_batch = %d: must be >= 0", s->poll_batch);
  if (s->screen && p->center_size <= 0)
    BAD("screen: the objective has no state to screen from (center_size %d)", p->center_size);
  if (s->screen && !(s->screen_delta >= 0 && isfinite(s->screen_delta)))
    BAD("screen_delta = %g: must be finite and >= 0", s->screen_delta);
  if (s->screen && s->poll_batch != 0)
    BAD("screen: needs complete polling (poll_batch %d)", s->poll_batch);
  if (s->restarts < 0 || s->restarts > 1000000)
    BAD("restarts = %d: must be between 0 and 1000000", s->restarts);
  if (s->max_evals < 0)
    BAD("max_evals = %ld: must be >= 0", s->max_evals);
  if (s->resume && !s->checkpoint)
    BAD("resume: needs a checkpoint file");
  if (s->checkpoint && s->log && strcmp(s->checkpoint, s->log) == 0)
    BAD("checkpoint and log: the same file '%s'", s->log);
  return 0;
#undef BAD
}

uint64_t opt_problem_hash(const opt_problem *p, const opt_settings *s)
{
  uint64_t h = gu_fnv1a(GU_FNV_INIT, "gait-opt 1", 10);
  h = gu_fnv1a(h, &p->n, sizeof p->n);
  for (int i = 0; i < p->n; i++) {
    double v[4] = {p->x0[i], lower_of(p, i), upper_of(p, i), scale_of(p, i)};
    h = gu_fnv1a(h, v, sizeof v);
  }
  h = gu_fnv1a(h, &s->delta0, sizeof s->delta0);
  h = gu_fnv1a(h, &s->delta_min, sizeof s->delta_min);
  h = gu_fnv1a(h, &s->poll_batch, sizeof s->poll_batch);
  if (s->screen) { /* 0 leaves the hash of an ordinary search as it was */
    h = gu_fnv1a(h, "screen", 6);
    h = gu_fnv1a(h, &s->screen_delta, sizeof s->screen_delta);
  }
  if (s->identity) /* 0 leaves the hash of a search without one as it was */
    h = gu_fnv1a(h, &s->identity, sizeof s->identity);
  return h;
}

long opt_checkpoint_values(const opt_problem *p, const opt_settings *s, double *f, long max,
                           char *msg, int msglen)
{
  opt_state st;
  if (opt_state_init(&st, p->n) != 0) {
    snprintf(msg, (size_t)msglen, "out of memory");
    return -1;
  }
  st.last_level = last_level_of(s);
  const int got = opt_ckpt_read(s->checkpoint, opt_problem_hash(p, s), &st, msg, msglen);
  long n = got == 1 ? st.cache.count : got == 0 ? 0 : -1;
  for (long k = 0; k < n && k < max; k++)
    f[k] = st.cache.f[k];
  if (got == 0)
    snprintf(msg, (size_t)msglen, "%s: no checkpoint", s->checkpoint);
  opt_state_free(&st);
  return n;
}

/* ---- the search --------------------------------------------------------- */

typedef struct search {
  const opt_problem *p;
  const opt_settings *s;
  const opt_evaluator *ev;
  opt_result *r;
  opt_state st;
  uint64_t hash;
  const double *h;          /* [n] mesh spacing per variable */
  FILE *log;
  /* per-poll scratch, sized for 2n candidates */
  int64_t *ck;              /* [2n][n] candidate mesh coordinates */
  double *cx;               /* [2n][n] candidate points */
  double *cf;               /* [2n] candidate values */
  int *cs;                  /* [2n] candidate statuses; -1 = outside the bounds */
  double *bx;               /* [2n][n] batch points */
  long *bid;                /* [2n] batch eval ids */
  int *bmap;                /* [2n] batch entry -> candidate */
  double *bf;               /* [2n] */
  int *bs;                  /* [2n] */
  char (*bmsg)[OPT_MSG_LEN];/* [2n] */
  /* screened polling */
  int screen;               /* s->screen: the search screens */
  int cn;                   /* p->center_size */
  double *center;           /* [cn] the base point's state */
  int have_center;          /* center holds it (else the poll is ordinary) */
  int no_center;            /* evaluated again, the base point left none (it
                               fell while settling): ordinary polls until the
                               next accepted point */
  double *bcenter;          /* [cn] the state a single evaluation left */
  int *bcok;                /* [1] it did */
  int *known;               /* [2n] candidate value from the cache (proper) */
  int *order;               /* [2n] candidates by screening value */
  /* progress */
  int progress;
  int progress_width;       /* characters of the progress line drawn last (0: none) */
  double t0;
  double tc;                /* when this session's part of the current cycle began */
  int level0;               /* the level then */
  long poll0;
} search;

static void mesh_point(const search *S, const int64_t *k, double *x)
{
  const double *x0 = S->p->x0;
  for (int i = 0; i < S->p->n; i++)
    x[i] = x0[i] + (double)k[i] * S->h[i];
}

static int feasible(const search *S, const int64_t *k, const double *x)
{
  for (int i = 0; i < S->p->n; i++) {
    if (k[i] > MAX_MESH_K || k[i] < -MAX_MESH_K)
      return 0;
    if (x[i] < lower_of(S->p, i) || x[i] > upper_of(S->p, i))
      return 0;
  }
  return 1;
}

/* The widest progress line: an 80-column terminal wraps a longer one, and
 * each redraw then leaves a fragment behind. */
#define PROGRESS_COLS 79

static void show_progress(search *S)
{
  /* after an interrupt its note is on the terminal: not drawn over */
  if (!S->progress || (S->s->interrupt && *S->s->interrupt))
    return;
  const opt_state *st = &S->st;
  double el = gu_now() - S->t0;
  long ev = S->r->session_evals;
  double rate = el > 0 ? (double)ev / el : 0;
  /* Time left from the halvings left, at this session's time per halving. */
  int done = st->level - S->level0;
  int left = st->last_level + 1 - st->level;
  char eta[32];
  /* an evaluation budget may end the search sooner: its time at this rate */
  const long budget = S->s->max_evals > 0 ? S->s->max_evals - st->evals - st->screens : -1;
  const double t_budget = budget >= 0 && rate > 0 ? (double)budget / rate : INFINITY;
  if (left <= 0 || budget == 0)
    snprintf(eta, sizeof eta, "0s");
  else if (done > 0)
    gu_fmt_duration(fmin((gu_now() - S->tc) / done * left, t_budget), eta, sizeof eta);
  else if (isfinite(t_budget))
    gu_fmt_duration(t_budget, eta, sizeof eta);
  else
    snprintf(eta, sizeof eta, "?");
  const int level = st->level > st->last_level ? st->last_level : st->level;
  char cyc[48] = "";
  if (S->s->restarts > 0) /* the time left is that of the current cycle */
    snprintf(cyc, sizeof cyc, " restart %d/%d", st->restarts, S->s->restarts);
  char line[256];
  snprintf(line, sizeof line, "%s: poll %ld%s delta %.3g best %.6g %.1f/s %d halvings ~%s left",
           S->s->progress_label ? S->s->progress_label : "optimise", st->poll, cyc,
           ldexp(S->s->delta0, -level), st->fx, rate, left > 0 ? left : 0, eta);
  int w = (int)strlen(line);
  if (w > PROGRESS_COLS) { /* a long label: its end goes, not the figures */
    const char *lab = S->s->progress_label ? S->s->progress_label : "optimise";
    const int cut = w - PROGRESS_COLS, ll = (int)strlen(lab);
    char tmp[256];
    snprintf(tmp, sizeof tmp, "%.*s~%s", ll - cut - 1 > 0 ? ll - cut - 1 : 0, lab, line + ll);
    snprintf(line, sizeof line, "%.*s", PROGRESS_COLS, tmp);
    w = (int)strlen(line);
  }
  /* spaces over what a longer line before left */
  fprintf(stderr, "\r%s%*s", line, S->progress_width > w ? S->progress_width - w : 0, "");
  S->progress_width = w;
  fflush(stderr);
}

/* The progress line removed, as gu_progress_end does: the summary follows. */
static void end_progress(search *S)
{
  if (S->progress_width > 0) {
    fprintf(stderr, "\r%*s\r", S->progress_width, "");
    fflush(stderr);
  }
  S->progress_width = 0;
}

/* Commit a completed poll: log (when a point was accepted), then checkpoint. */
static int commit(search *S, int accepted_now)
{
  opt_state *st = &S->st;
  if (S->log && accepted_now) {
    double delta = ldexp(S->s->delta0, -st->level);
    if (opt_log_point(S->log, st, delta) != 0) {
      snprintf(S->r->message, sizeof S->r->message, "%s: cannot write log: %s", S->s->log,
               strerror(errno));
      return -1;
    }
    st->log_bytes = ftell(S->log);
    /* on the disk before the checkpoint that counts its bytes: after a power
       loss a log shorter than log_bytes would refuse the resume */
    if (S->s->checkpoint && fsync(fileno(S->log)) != 0 && errno != EINVAL) {
      snprintf(S->r->message, sizeof S->r->message, "%s: cannot write log: %s", S->s->log,
               strerror(errno));
      return -1;
    }
  }
  if (S->s->checkpoint && opt_ckpt_write(S->s->checkpoint, S->hash, st) != 0) {
    snprintf(S->r->message, sizeof S->r->message, "%s: cannot write checkpoint: %s",
             S->s->checkpoint, strerror(errno));
    return -1;
  }
  return 0;
}

/* How a batch is evaluated. */
enum {
  BATCH_PROPER = 0,  /* the objective; values into the cache */
  BATCH_STATE = 1,   /* the same, each leaving its state (screened search) */
  BATCH_SCREEN = 2,  /* screening from the base point's state; not cached */
  BATCH_RESTORE = 3  /* the base point again, for its state (not counted) */
};

/* Evaluate batch entries [0, m) and store them in the cache (proper
 * evaluations) and candidates.  Returns OPT_CONVERGED (meaning: fine),
 * OPT_FATAL or OPT_ERR_*. */
static opt_status run_batch(search *S, int m, int kind)
{
  opt_state *st = &S->st;
  int n = S->p->n;
  if (m == 0)
    return OPT_CONVERGED;
  const int counted = kind == BATCH_PROPER || kind == BATCH_STATE;
  for (int j = 0; j < m; j++) {
    S->bid[j] = counted ? st->evals + j : -1;
    S->bf[j] = 0;
    S->bs[j] = OPT_EVAL_OK;
    S->bmsg[j][0] = '\0';
  }
  if (S->bcok) /* one entry: only single evaluations leave their state */
    S->bcok[0] = 0;
  opt_batch b = {m, n, S->bx, S->bid, st->poll, S->bf, S->bs, S->bmsg, NULL, NULL, NULL,
                 S->cn};
  if (kind == BATCH_SCREEN) {
    b.center = S->center;
  } else if (S->screen && (kind == BATCH_STATE || kind == BATCH_RESTORE) && m == 1) {
    b.center_out = S->bcenter;
    b.center_ok = S->bcok;
  }
  char err[OPT_MSG_LEN] = "";
  if (S->ev->run(S->ev->self, &b, err, (int)sizeof err) != 0) {
    snprintf(S->r->message, sizeof S->r->message, "evaluation failed: %s", err);
    return OPT_ERR_WORKER;
  }
  if (kind == BATCH_RESTORE) {
    if (S->bs[0] == OPT_EVAL_FATAL) {
      snprintf(S->r->message, sizeof S->r->message, "base point (poll %ld) failed: %s",
               st->poll, S->bmsg[0][0] ? S->bmsg[0] : "fatal error");
      return OPT_FATAL;
    }
    if (S->bf[0] != st->fx) {
      snprintf(S->r->message, sizeof S->r->message,
               "the base point evaluates to %.17g again, %.17g on record: the objective is "
               "not deterministic, or (after a resume) not the one the checkpoint was made "
               "with",
               S->bf[0], st->fx);
      return OPT_ERR_IO;
    }
    return OPT_CONVERGED;
  }
  if (counted)
    st->evals += m;
  else
    st->screens += m;
  S->r->session_evals += m;
  /* The first fatal result in candidate order stops the search; nothing of
   * this poll is committed, so a resume repeats it. */
  for (int j = 0; j < m; j++) {
    if (S->bs[j] == OPT_EVAL_FATAL) {
      S->r->fatal_eval_id = S->bid[j];
      snprintf(S->r->message, sizeof S->r->message, "evaluation %ld (poll %ld) failed: %s",
               S->bid[j], st->poll, S->bmsg[j][0] ? S->bmsg[j] : "fatal error");
      return OPT_FATAL;
    }
  }
  for (int j = 0; j < m; j++) {
    int c = S->bmap[j];
    S->cf[c] = S->bf[j];
    S->cs[c] = S->bs[j];
    if (S->bs[j] == OPT_EVAL_PENALISED)
      st->failures++;
    if (!counted)
      continue;
    if (opt_cache_add(&st->cache, S->bx + (size_t)j * (size_t)n, S->bf[j], S->bs[j]) < 0) {
      snprintf(S->r->message, sizeof S->r->message, "out of memory (point cache)");
      return OPT_ERR_WORKER;
    }
  }
  return OPT_CONVERGED;
}

/* The base point's state from batch entry j of the last BATCH_STATE or
 * BATCH_RESTORE batch (none: the next polls are ordinary until a point that
 * leaves one is accepted). */
static void take_center(search *S, int j)
{
  S->have_center = S->screen && S->bcok && S->bcok[j];
  if (S->have_center)
    memcpy(S->center, S->bcenter + (size_t)j * (size_t)S->cn, (size_t)S->cn * sizeof *S->center);
}

/* The base point's state by evaluating it again (after a resume, or when it
 * was accepted without one), uncounted; it must give the value on record. */
static opt_status restore_center(search *S)
{
  memcpy(S->bx, S->st.x, (size_t)S->p->n * sizeof *S->bx);
  S->bmap[0] = 0;
  opt_status rc = run_batch(S, 1, BATCH_RESTORE);
  if (rc == OPT_CONVERGED)
    take_center(S, 0);
  return rc;
}

static int cmp_order(const void *a, const void *b, const double *f)
{
  const int i = *(const int *)a, j = *(const int *)b;
  if (f[i] < f[j])
    return -1;
  if (f[i] > f[j])
    return 1;
  return (i > j) - (i < j);
}

/* Candidates in order of value, ties by index (insertion sort: 2n is small,
 * and the order must not depend on a library's sort). */
static void sort_candidates(int *idx, int m, const double *f)
{
  for (int a = 1; a < m; a++) {
    int v = idx[a], b = a;
    while (b > 0 && cmp_order(&v, &idx[b - 1], f) < 0) {
      idx[b] = idx[b - 1];
      b--;
    }
    idx[b] = v;
  }
}

/* Candidates [c0, c1) of this poll: those outside the bounds counted as
 * skipped, the cached ones given their values (and marked in known[], when
 * given), the others copied into the batch.  Returns the batch size, or -1
 * when evaluating it would exceed the budget (message set). */
static int gather(search *S, int c0, int c1, long *hits, long *skipped, int *known)
{
  opt_state *st = &S->st;
  const int n = S->p->n;
  int m = 0;
  for (int c = c0; c < c1; c++) {
    if (known)
      known[c] = 0;
    if (S->cs[c] < 0) {
      (*skipped)++;
      continue;
    }
    const double *x = S->cx + (size_t)c * (size_t)n;
    long e = opt_cache_find(&st->cache, x);
    if (e >= 0) {
      (*hits)++;
      S->cf[c] = st->cache.f[e];
      S->cs[c] = st->cache.status[e];
      if (known)
        known[c] = 1;
      continue;
    }
    memcpy(S->bx + (size_t)m * (size_t)n, x, (size_t)n * sizeof *x);
    S->bmap[m++] = c;
  }
  if (S->s->max_evals > 0 && st->evals + st->screens + m > S->s->max_evals) {
    snprintf(S->r->message, sizeof S->r->message,
             "evaluation budget: poll %ld needs %d more evaluations, %ld of %ld used",
             st->poll + 1, m, st->evals + st->screens, S->s->max_evals);
    return -1;
  }
  return m;
}

/* The poll's candidates that lie inside the bounds: cs 0 (else -1). */
static void mark_feasible(search *S)
{
  const int n = S->p->n;
  for (int c = 0; c < 2 * n; c++)
    S->cs[c] = feasible(S, S->ck + (size_t)c * (size_t)n, S->cx + (size_t)c * (size_t)n)
                   ? OPT_EVAL_OK
                   : -1;
}

/* Screened poll (opt_settings.screen), the candidates already set up: screen
 * the uncached ones from the base point's state, then evaluate properly, in
 * screening order, those screened below the base point until one is. */
static opt_status screened_poll(search *S, long *hits, long *skipped, int *best, int *fresh)
{
  opt_state *st = &S->st;
  const int n = S->p->n, nc = 2 * n, m = gather(S, 0, nc, hits, skipped, S->known);
  if (m < 0)
    return OPT_MAX_EVALS;
  opt_status rc = run_batch(S, m, BATCH_SCREEN);
  if (rc != OPT_CONVERGED)
    return rc;
  int k = 0;
  for (int c = 0; c < nc; c++)
    if (S->cs[c] >= 0 && S->cf[c] < st->fx)
      S->order[k++] = c;
  sort_candidates(S->order, k, S->cf);
  for (int a = 0; a < k; a++) {
    const int c = S->order[a];
    if (S->known[c]) {
      /* a value proper below the base point's, from the cache (without its
         state: the caller evaluates it again for that) */
      *best = c;
      return OPT_CONVERGED;
    }
    memcpy(S->bx, S->cx + (size_t)c * (size_t)n, (size_t)n * sizeof *S->bx);
    S->bmap[0] = c;
    rc = run_batch(S, 1, BATCH_STATE);
    if (rc != OPT_CONVERGED)
      return rc;
    if (S->cs[c] >= 0 && S->cf[c] < st->fx) {
      *best = c;
      take_center(S, 0);
      *fresh = 1;
      return OPT_CONVERGED;
    }
    st->rejected++;
  }
  return OPT_CONVERGED;
}

static opt_status start_point(search *S)
{
  opt_state *st = &S->st;
  int n = S->p->n;
  memset(st->k, 0, (size_t)n * sizeof *st->k);
  mesh_point(S, st->k, st->x);
  st->fx = NAN;
  memcpy(S->bx, st->x, (size_t)n * sizeof *st->x);
  S->bmap[0] = 0;
  opt_status rc = run_batch(S, 1, BATCH_STATE);
  if (rc != OPT_CONVERGED)
    return rc;
  st->fx = S->cf[0];
  st->fstatus = S->cs[0];
  take_center(S, 0);
  if (S->s->log) {
    /* A fresh log is cut only now, at the start point's commit: until then
       an earlier search's checkpoint and log stay a resumable pair.  That
       checkpoint goes first, so a kill between the two writes leaves no
       checkpoint rather than one whose log is gone. */
    if (S->s->checkpoint && remove(S->s->checkpoint) != 0 && errno != ENOENT) {
      snprintf(S->r->message, sizeof S->r->message, "%s: cannot replace checkpoint: %s",
               S->s->checkpoint, strerror(errno));
      return OPT_ERR_IO;
    }
    S->log = fopen(S->s->log, "w");
    if (!S->log) {
      snprintf(S->r->message, sizeof S->r->message, "%s: cannot write log: %s", S->s->log,
               strerror(errno));
      return OPT_ERR_IO;
    }
    fprintf(S->log, "# gait-opt log 1: poll evals delta f x[0..%d] as hex floats, one line "
                    "per accepted point\n", n - 1);
  }
  return commit(S, 1) == 0 ? OPT_CONVERGED : OPT_ERR_IO;
}

/* One poll at the current level.  Returns OPT_CONVERGED when the poll
 * completed (accepted or halved), else the stop status. */
static opt_status poll_once(search *S)
{
  opt_state *st = &S->st;
  int n = S->p->n, nc = 2 * n;
  int64_t step = (int64_t)1 << (st->last_level - st->level);
  long hits = 0, skipped = 0;
  for (int c = 0; c < nc; c++) {
    int64_t *k = S->ck + (size_t)c * (size_t)n;
    memcpy(k, st->k, (size_t)n * sizeof *k);
    k[c / 2] += (c % 2 == 0) ? step : -step; /* order: +e0, -e0, +e1, -e1, ... */
    mesh_point(S, k, S->cx + (size_t)c * (size_t)n);
  }
  mark_feasible(S);
  /* a chunk of nc or more is the complete poll (nc + 1 below means "found") */
  int chunk = S->s->poll_batch > 0 && S->s->poll_batch < nc ? S->s->poll_batch : nc;
  int best = -1, fresh = 0;
  const int screening = S->screen && (S->s->screen_delta <= 0 ||
                                      ldexp(S->s->delta0, -st->level) <= S->s->screen_delta);
  if (screening && !S->have_center && !S->no_center) {
    /* the base point's state, evaluating it again (uncounted) */
    opt_status rc = restore_center(S);
    if (rc != OPT_CONVERGED)
      return rc;
    S->no_center = !S->have_center;
  }
  if (screening && S->have_center) {
    opt_status rc = screened_poll(S, &hits, &skipped, &best, &fresh);
    if (rc != OPT_CONVERGED)
      return rc;
    if (best < 0) {
      /* nothing screened below the base point was below it: the ordinary
         poll decides, so that Δ is halved only where every candidate's
         proper value says so (the candidates evaluated properly already
         are cache hits there) */
      hits = skipped = 0;
      mark_feasible(S);
      st->fallbacks++;
    } else {
      chunk = nc + 1; /* found: no ordinary poll */
    }
  }
  for (int c0 = 0; c0 < nc && best < 0 && chunk <= nc; c0 += chunk) {
    int c1 = c0 + chunk < nc ? c0 + chunk : nc;
    const int m = gather(S, c0, c1, &hits, &skipped, NULL);
    if (m < 0)
      return OPT_MAX_EVALS;
    opt_status rc = run_batch(S, m, BATCH_PROPER);
    if (rc != OPT_CONVERGED)
      return rc;
    /* Best strict improvement in this chunk; ties go to the lower index. */
    double fbest = st->fx;
    for (int c = c0; c < c1; c++) {
      if (S->cs[c] >= 0 && S->cf[c] < fbest) {
        fbest = S->cf[c];
        best = c;
      }
    }
  }
  st->poll++;
  st->cache_hits += hits;
  st->skipped += skipped;
  if (best >= 0) {
    memcpy(st->k, S->ck + (size_t)best * (size_t)n, (size_t)n * sizeof *st->k);
    memcpy(st->x, S->cx + (size_t)best * (size_t)n, (size_t)n * sizeof *st->x);
    st->fx = S->cf[best];
    st->fstatus = S->cs[best];
    st->accepted++;
    if (!fresh) /* accepted without its state: a screened poll gets it again */
      S->have_center = 0;
    S->no_center = 0;
  } else {
    st->level++;
  }
  return commit(S, best >= 0) == 0 ? OPT_CONVERGED : OPT_ERR_IO;
}

/* Δ fell below delta_min: start a new cycle at delta0 from the best point
 * (*again = 1) when restarts are left and the cycle that ended accepted a
 * move; a cycle without one polled this point at every level, and another
 * would only repeat those polls.  The restart is checkpointed (a kill before
 * that repeats the same decision on resume). */
static opt_status restart(search *S, int *again)
{
  opt_state *st = &S->st;
  *again = 0;
  if (st->restarts >= S->s->restarts || st->accepted == st->cycle_accepted)
    return OPT_CONVERGED;
  st->restarts++;
  st->cycle_accepted = st->accepted;
  st->level = 0;
  S->level0 = 0; /* the progress line's time left: this cycle's */
  S->tc = gu_now();
  *again = 1;
  return commit(S, 0) == 0 ? OPT_CONVERGED : OPT_ERR_IO;
}

/* Open the log after a resume: cut back to the length the checkpoint
 * recorded, so polls done after that checkpoint vanish (a fresh search opens
 * its log at the start point's commit, start_point).  0, -2 when the log
 * does not fit the checkpoint, -1 on an I/O error. */
static int open_log(search *S, int resumed)
{
  const char *path = S->s->log;
  if (!path || !resumed)
    return 0;
  if (resumed && S->st.log_bytes > 0) {
    struct stat sb;
    if (stat(path, &sb) != 0 || sb.st_size < S->st.log_bytes) {
      snprintf(S->r->message, sizeof S->r->message,
               "%s: log is missing or shorter than the checkpoint records (%ld bytes); the "
               "search cannot be resumed without it (start afresh without --resume)",
               path, S->st.log_bytes);
      return -2;
    }
    /* the checkpoint's length ends a line of the log (a damaged one would cut
       a point in two) */
    FILE *lf = fopen(path, "rb");
    const int at_eol = lf && fseek(lf, S->st.log_bytes - 1, SEEK_SET) == 0 && fgetc(lf) == '\n';
    if (lf)
      fclose(lf);
    if (!at_eol) {
      snprintf(S->r->message, sizeof S->r->message,
               "%s: the checkpoint's log length (%ld bytes) does not end a line of the log",
               path, S->st.log_bytes);
      return -2;
    }
    if (truncate(path, (off_t)S->st.log_bytes) != 0 || !(S->log = fopen(path, "a"))) {
      snprintf(S->r->message, sizeof S->r->message, "%s: cannot reopen log: %s", path,
               strerror(errno));
      return -1;
    }
    return 0;
  }
  S->log = fopen(path, "w");
  if (!S->log) {
    snprintf(S->r->message, sizeof S->r->message, "%s: cannot write log: %s", path,
             strerror(errno));
    return -1;
  }
  /* a checkpoint that recorded no log */
  fprintf(S->log, "# gait-opt log 1: resumed at poll %ld; earlier points not logged\n",
          S->st.poll);
  return 0;
}

static int alloc_scratch(search *S)
{
  size_t n = (size_t)S->p->n, nc = 2 * n;
  double *h = malloc(n * sizeof *h);
  S->h = h;
  S->ck = malloc(nc * n * sizeof *S->ck);
  S->cx = malloc(nc * n * sizeof *S->cx);
  S->cf = malloc(nc * sizeof *S->cf);
  S->cs = malloc(nc * sizeof *S->cs);
  S->bx = malloc(nc * n * sizeof *S->bx);
  S->bid = malloc(nc * sizeof *S->bid);
  S->bmap = malloc(nc * sizeof *S->bmap);
  S->bf = malloc(nc * sizeof *S->bf);
  S->bs = malloc(nc * sizeof *S->bs);
  S->bmsg = malloc(nc * sizeof *S->bmsg);
  if (!h || !S->ck || !S->cx || !S->cf || !S->cs || !S->bx || !S->bid || !S->bmap ||
      !S->bf || !S->bs || !S->bmsg)
    return -1;
  if (S->screen) {
    size_t cn = (size_t)S->cn;
    S->center = malloc(cn * sizeof *S->center);
    S->bcenter = malloc(cn * sizeof *S->bcenter);
    S->bcok = malloc(sizeof *S->bcok);
    S->known = malloc(nc * sizeof *S->known);
    S->order = malloc(nc * sizeof *S->order);
    if (!S->center || !S->bcenter || !S->bcok || !S->known || !S->order)
      return -1;
  }
  double u = ldexp(S->s->delta0, -S->st.last_level);
  for (size_t i = 0; i < n; i++)
    h[i] = u * scale_of(S->p, (int)i);
  return 0;
}

static void free_scratch(search *S)
{
  free((void *)S->h);
  free(S->ck);
  free(S->cx);
  free(S->cf);
  free(S->cs);
  free(S->bx);
  free(S->bid);
  free(S->bmap);
  free(S->bf);
  free(S->bs);
  free(S->bmsg);
  free(S->center);
  free(S->bcenter);
  free(S->bcok);
  free(S->known);
  free(S->order);
}

static void init_result(opt_result *r)
{
  memset(r, 0, sizeof *r);
  r->fatal_eval_id = -1;
  r->f = NAN;
}

opt_status opt_search_with(const opt_problem *p, const opt_settings *s,
                           const opt_evaluator *ev, double *x_out, opt_result *r)
{
  init_result(r);
  double t0 = gu_now();
  if (opt_check(p, s, r->message, (int)sizeof r->message) != 0)
    return r->status = OPT_ERR_INPUT;
  memcpy(x_out, p->x0, (size_t)p->n * sizeof *x_out);
  search S;
  memset(&S, 0, sizeof S);
  S.p = p;
  S.s = s;
  S.ev = ev;
  S.r = r;
  S.hash = opt_problem_hash(p, s);
  S.screen = s->screen;
  S.cn = p->center_size;
  opt_status rc = OPT_CONVERGED;
  if (opt_state_init(&S.st, p->n) != 0) {
    snprintf(r->message, sizeof r->message, "out of memory");
    return r->status = OPT_ERR_WORKER;
  }
  S.st.last_level = last_level_of(s);
  if (alloc_scratch(&S) != 0) {
    snprintf(r->message, sizeof r->message, "out of memory");
    rc = OPT_ERR_WORKER;
    goto out;
  }
  if (s->resume) {
    char msg[sizeof r->message];
    int got = opt_ckpt_read(s->checkpoint, S.hash, &S.st, msg, (int)sizeof msg);
    if (got < 0) {
      snprintf(r->message, sizeof r->message, "%s", msg);
      rc = OPT_ERR_INPUT; /* a checkpoint this search cannot resume */
      goto out;
    }
    r->resumed = got == 1;
    if (r->resumed && S.st.restarts > s->restarts) {
      /* a search with fewer restarts would have ended before this state */
      snprintf(r->message, sizeof r->message,
               "%s: checkpoint has %d restarts done, more than the %d allowed", s->checkpoint,
               S.st.restarts, s->restarts);
      rc = OPT_ERR_INPUT; /* a checkpoint this search cannot resume */
      goto out;
    }
    if (r->resumed) {
      /* The stored point must be the mesh point its coordinates name. */
      double *x = S.bx;
      mesh_point(&S, S.st.k, x);
      if (memcmp(x, S.st.x, (size_t)p->n * sizeof *x) != 0) {
        snprintf(r->message, sizeof r->message,
                 "%s: checkpoint point does not match its mesh coordinates", s->checkpoint);
        rc = OPT_ERR_INPUT; /* a checkpoint this search cannot resume */
        goto out;
      }
    }
  }
  const int lrc = open_log(&S, r->resumed);
  if (lrc != 0) { /* -2: the log does not match the checkpoint (bad input), -1: I/O */
    rc = lrc == -2 ? OPT_ERR_INPUT : OPT_ERR_IO;
    goto out;
  }
  S.progress = s->progress < 0 ? gu_stderr_is_tty() : s->progress;
  S.t0 = t0;
  S.tc = t0;
  S.level0 = S.st.level;
  S.poll0 = S.st.poll;
  if (!r->resumed)
    rc = start_point(&S);
  while (rc == OPT_CONVERGED) {
    if (S.st.level > S.st.last_level) {
      int again = 0;
      rc = restart(&S, &again);
      if (rc != OPT_CONVERGED || !again)
        break;
    }
    if (s->interrupt && *s->interrupt) { /* a poll is left: stop before it */
      snprintf(r->message, sizeof r->message, "interrupted after poll %ld (%ld evaluations)%s%s",
               S.st.poll, S.st.evals, s->checkpoint ? "; the checkpoint holds it: " : "",
               s->checkpoint ? s->checkpoint : "");
      rc = OPT_INTERRUPTED;
      break;
    }
    rc = poll_once(&S);
    if (rc == OPT_CONVERGED) /* a poll done (a budget stop does none: no line again) */
      show_progress(&S);
  }
out:
  end_progress(&S);
  if (S.log && fclose(S.log) != 0 && rc == OPT_CONVERGED) {
    snprintf(r->message, sizeof r->message, "%s: cannot write log", s->log);
    rc = OPT_ERR_IO;
  }
  if (S.st.x && (r->resumed || S.st.evals > 0))
    memcpy(x_out, S.st.x, (size_t)p->n * sizeof *x_out);
  r->status = rc;
  r->f = S.st.evals > 0 || r->resumed ? S.st.fx : NAN;
  r->f_status = S.st.fstatus;
  r->delta = ldexp(s->delta0, -S.st.level);
  r->polls = S.st.poll;
  r->evals = S.st.evals;
  r->cache_hits = S.st.cache_hits;
  r->skipped = S.st.skipped;
  r->failures = S.st.failures;
  r->accepted = S.st.accepted;
  r->screens = S.st.screens;
  r->fallbacks = S.st.fallbacks;
  r->rejected = S.st.rejected;
  r->restarts = S.st.restarts;
  r->seconds = gu_now() - t0;
  free_scratch(&S);
  opt_state_free(&S.st);
  return rc;
}

opt_status opt_search(const opt_problem *p, const opt_settings *s, double *x_out,
                      opt_result *r)
{
  char msg[2 * OPT_MSG_LEN];
  if (opt_check(p, s, msg, (int)sizeof msg) != 0 || s->threads < 1) {
    init_result(r);
    if (s && s->threads < 1)
      snprintf(msg, sizeof msg, "threads = %d: must be >= 1", s->threads);
    snprintf(r->message, sizeof r->message, "%s", msg);
    return r->status = OPT_ERR_INPUT;
  }
  opt_pool *pool = opt_pool_new(p, s->threads, 0, msg, (int)sizeof msg);
  if (!pool) {
    init_result(r);
    memcpy(x_out, p->x0, (size_t)p->n * sizeof *x_out);
    snprintf(r->message, sizeof r->message, "%s", msg);
    return r->status = OPT_ERR_WORKER;
  }
  opt_evaluator ev = {opt_pool_run, pool, s->threads};
  opt_status st = opt_search_with(p, s, &ev, x_out, r);
  opt_pool_free(pool);
  return st;
}
