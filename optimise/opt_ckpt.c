/* opt_ckpt.c — search state, checkpoint file and log (see opt_state.h). */
#include "opt_state.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gu_util.h"

#define CKPT_MAGIC "gait-opt-checkpoint"
#define CKPT_VERSION 4 /* 3: the same without the sum line; 2: nor the restarts line */

int opt_state_init(opt_state *st, int n)
{
  memset(st, 0, sizeof *st);
  st->n = n;
  st->k = calloc((size_t)n, sizeof *st->k);
  st->x = calloc((size_t)n, sizeof *st->x);
  if (!st->k || !st->x || opt_cache_init(&st->cache, n) != 0) {
    opt_state_free(st);
    return -1;
  }
  return 0;
}

void opt_state_free(opt_state *st)
{
  free(st->k);
  free(st->x);
  opt_cache_free(&st->cache);
  memset(st, 0, sizeof *st);
}

int opt_ckpt_write(const char *path, uint64_t hash, const opt_state *st)
{
  /* the text in memory first: its last line but one is the FNV-1a hash of
     everything before it, so an edited or damaged checkpoint is refused */
  char *buf = NULL;
  size_t blen = 0;
  FILE *f = open_memstream(&buf, &blen);
  if (!f)
    return -1;
  int n = st->n;
  fprintf(f, "%s %d\n", CKPT_MAGIC, CKPT_VERSION);
  fprintf(f, "problem %016" PRIx64 "\n", hash);
  fprintf(f, "n %d\n", n);
  fprintf(f, "level %d last_level %d\n", st->level, st->last_level);
  fprintf(f, "poll %ld\n", st->poll);
  fprintf(f, "evals %ld cache_hits %ld skipped %ld failures %ld accepted %ld\n", st->evals,
          st->cache_hits, st->skipped, st->failures, st->accepted);
  fprintf(f, "screens %ld rejected %ld fallbacks %ld\n", st->screens, st->rejected,
          st->fallbacks);
  fprintf(f, "restarts %d cycle_accepted %ld\n", st->restarts, st->cycle_accepted);
  fprintf(f, "log_bytes %ld\n", st->log_bytes);
  fprintf(f, "state %s\n", st->level > st->last_level ? "converged" : "running");
  fprintf(f, "k");
  for (int i = 0; i < n; i++)
    fprintf(f, " %" PRId64, st->k[i]);
  fprintf(f, "\nx");
  for (int i = 0; i < n; i++)
    fprintf(f, " %a", st->x[i]);
  fprintf(f, "\nf %a %d\n", st->fx, st->fstatus);
  fprintf(f, "cache %ld\n", st->cache.count);
  for (long e = 0; e < st->cache.count; e++) {
    fprintf(f, "%a %d", st->cache.f[e], st->cache.status[e]);
    const double *x = st->cache.x + (size_t)e * (size_t)n;
    for (int i = 0; i < n; i++)
      fprintf(f, " %a", x[i]);
    fputc('\n', f);
  }
  if (fclose(f) != 0) {
    free(buf);
    return -1;
  }
  gu_out o;
  if (gu_out_open(&o, path) != 0) {
    free(buf);
    return -1;
  }
  fwrite(buf, 1, blen, o.f);
  fprintf(o.f, "sum %016" PRIx64 "\nend\n", gu_fnv1a(GU_FNV_INIT, buf, blen));
  free(buf);
  return gu_out_commit(&o);
}

/* ---- reading ------------------------------------------------------------ */

typedef struct rd {
  const char *p;            /* cursor */
  int line;                 /* current line, 1-based */
  int wline;                /* line of the last field name read */
  int bad;
  char why[160];            /* what was wrong, when more than "damaged" */
} rd;

static void skip_space(rd *r)
{
  while (*r->p && isspace((unsigned char)*r->p)) {
    if (*r->p == '\n')
      r->line++;
    r->p++;
  }
}

static int word(rd *r, const char *w)
{
  if (r->bad) /* the first fault is the one reported */
    return -1;
  skip_space(r);
  r->wline = r->line;
  size_t len = strlen(w);
  if (strncmp(r->p, w, len) != 0 || (r->p[len] && !isspace((unsigned char)r->p[len]))) {
    r->bad = 1;
    return -1;
  }
  r->p += len;
  return 0;
}

static long long integer(rd *r)
{
  skip_space(r);
  char *end;
  errno = 0;
  long long v = strtoll(r->p, &end, 10);
  if (end == r->p || errno)
    r->bad = 1;
  r->p = end;
  return v;
}

static double real(rd *r)
{
  skip_space(r);
  char *end;
  double v = strtod(r->p, &end);
  if (end == r->p)
    r->bad = 1;
  r->p = end;
  return v;
}

static long named(rd *r, const char *w)
{
  word(r, w);
  return r->bad ? 0 : (long)integer(r);
}

/* A counter: named, and not negative (refused at its own line). */
static long count_named(rd *r, const char *w)
{
  const long v = named(r, w);
  if (!r->bad && v < 0) {
    r->bad = 1;
    snprintf(r->why, sizeof r->why, "%s is %ld", w, v);
  }
  return v;
}

int opt_ckpt_read(const char *path, uint64_t hash, opt_state *st, char *msg, int msglen)
{
  size_t len;
  char *text = gu_read_file(path, &len);
  if (!text) {
    if (errno == ENOENT)
      return 0;
    snprintf(msg, (size_t)msglen, "%s: cannot read checkpoint: %s", path, strerror(errno));
    return -1;
  }
  rd r = {text, 1, 1, 0, ""};
  int n = st->n;
  const char *field = CKPT_MAGIC;
  word(&r, CKPT_MAGIC);
  const long long version = r.bad ? 0 : integer(&r);
  if (version != CKPT_VERSION && version != 3 && version != 2)
    r.bad = 1;
  if (!r.bad) {
    field = "problem";
    word(&r, "problem");
    skip_space(&r);
    char *end;
    uint64_t h = strtoull(r.p, &end, 16);
    if (end == r.p)
      r.bad = 1;
    r.p = end;
    if (!r.bad && h != hash) {
      snprintf(msg, (size_t)msglen,
               "%s: checkpoint is of a different search (problem %016" PRIx64
               ", this one %016" PRIx64 "): x0, bounds, scale, delta0, delta_min, "
               "poll batch, screening or the objective (model file, --start, run settings, the "
               "objective's version in this program) differ",
               path, h, hash);
      free(text);
      return -1;
    }
  }
  if (!r.bad && (field = "n", named(&r, "n")) != n)
    r.bad = 1;
  if (!r.bad) {
    field = "level";
    st->level = (int)named(&r, "level");
    int last = (int)named(&r, "last_level");
    if (last != st->last_level || st->level < 0 || st->level > last + 1)
      r.bad = 1;
  }
  if (!r.bad) {
    field = "counters";
    st->poll = count_named(&r, "poll");
    st->evals = count_named(&r, "evals");
    st->cache_hits = count_named(&r, "cache_hits");
    st->skipped = count_named(&r, "skipped");
    st->failures = count_named(&r, "failures");
    st->accepted = count_named(&r, "accepted");
    st->screens = count_named(&r, "screens");
    st->rejected = count_named(&r, "rejected");
    st->fallbacks = count_named(&r, "fallbacks");
    if (version >= 3) {
      st->restarts = (int)count_named(&r, "restarts");
      st->cycle_accepted = count_named(&r, "cycle_accepted");
      if (!r.bad && st->cycle_accepted > st->accepted) {
        r.bad = 1;
        snprintf(r.why, sizeof r.why, "cycle_accepted %ld is more than accepted %ld",
                 st->cycle_accepted, st->accepted);
      }
    }
    st->log_bytes = count_named(&r, "log_bytes");
  }
  if (!r.bad) { /* what the writer derives from the levels, as a check */
    field = "state";
    word(&r, "state");
    skip_space(&r);
    const char *want = st->level > st->last_level ? "converged" : "running";
    const size_t wl = strlen(want);
    if (strncmp(r.p, want, wl) != 0 || (r.p[wl] && !isspace((unsigned char)r.p[wl])))
      r.bad = 1;
    while (*r.p && !isspace((unsigned char)*r.p))
      r.p++;
  }
  if (!r.bad) {
    field = "k";
    word(&r, "k");
    for (int i = 0; i < n && !r.bad; i++)
      st->k[i] = (int64_t)integer(&r);
  }
  if (!r.bad) {
    field = "x";
    word(&r, "x");
    for (int i = 0; i < n && !r.bad; i++)
      if (!isfinite(st->x[i] = real(&r)))
        r.bad = 1;
  }
  int fline = 0;
  if (!r.bad) {
    field = "f";
    word(&r, "f");
    fline = r.wline;
    st->fx = real(&r);
    st->fstatus = (int)integer(&r);
    /* a value is never NaN (a NaN objective is stored as a penalised +inf) */
    if (isnan(st->fx) || (st->fstatus != OPT_EVAL_OK && st->fstatus != OPT_EVAL_PENALISED))
      r.bad = 1;
  }
  double *x = NULL;
  if (!r.bad) {
    field = "cache";
    long count = count_named(&r, "cache");
    const int cline = r.wline;
    x = malloc((size_t)n * sizeof *x);
    if (!x)
      r.bad = 1;
    for (long e = 0; e < count && !r.bad; e++) {
      skip_space(&r);
      r.wline = r.line;
      if (!*r.p || !strncmp(r.p, "sum", 3) || !strncmp(r.p, "end", 3)) {
        r.bad = 1;
        snprintf(r.why, sizeof r.why, "line %d announces %ld cache entries, the file has %ld",
                 cline, count, e);
        break;
      }
      double fv = real(&r);
      int s = (int)integer(&r);
      /* a fatal result ends the search uncommitted: it is never cached */
      if (isnan(fv) || (s != OPT_EVAL_OK && s != OPT_EVAL_PENALISED))
        r.bad = 1;
      for (int i = 0; i < n; i++)
        if (!isfinite(x[i] = real(&r)))
          r.bad = 1;
      if (r.bad)
        break;
      if (opt_cache_find(&st->cache, x) >= 0 || opt_cache_add(&st->cache, x, fv, s) < 0)
        r.bad = 1;
    }
  }
  if (!r.bad) { /* the base point is the cached point of its coordinates */
    field = "f";
    const long e = opt_cache_find(&st->cache, st->x);
    if (e >= 0 && (memcmp(&st->cache.f[e], &st->fx, sizeof st->fx) != 0 ||
                   st->cache.status[e] != st->fstatus)) {
      r.bad = 1;
      r.wline = fline;
      snprintf(r.why, sizeof r.why, "the base point's f %a differs from its cache entry's %a",
               st->fx, st->cache.f[e]);
    }
  }
  if (!r.bad && version >= 4) { /* the hash of everything before the sum line */
    field = "sum";
    skip_space(&r);
    const uint64_t want = gu_fnv1a(GU_FNV_INIT, text, (size_t)(r.p - text));
    word(&r, "sum");
    skip_space(&r);
    char *end;
    const uint64_t got = strtoull(r.p, &end, 16);
    if (end != r.p + 16 || strspn(r.p, "0123456789abcdef") != 16) /* as written: 16 digits */
      r.bad = 1;
    r.p = end;
    if (!r.bad && got != want) {
      r.bad = 1;
      snprintf(r.why, sizeof r.why, "sum %016" PRIx64 " does not match the text before it "
               "(%016" PRIx64 "): the file was edited or damaged", got, want);
    }
  }
  if (!r.bad) {
    field = "end";
    word(&r, "end");
    skip_space(&r);
    if (*r.p) /* nothing after it */
      r.bad = 1;
  }
  free(x);
  free(text);
  if (r.bad) {
    char at[16] = "";
    if (r.wline > 0)
      snprintf(at, sizeof at, ":%d", r.wline);
    snprintf(msg, (size_t)msglen, "%s%s: checkpoint damaged or truncated at field '%s'%s%s",
             path, at, field, r.why[0] ? ": " : "", r.why);
    return -1;
  }
  return 1;
}

int opt_log_point(FILE *f, const opt_state *st, double delta)
{
  fprintf(f, "%ld %ld %a %a", st->poll, st->evals, delta, st->fx);
  for (int i = 0; i < st->n; i++)
    fprintf(f, " %a", st->x[i]);
  fprintf(f, " # f=%.10g%s\n", st->fx, st->fstatus == OPT_EVAL_PENALISED ? " penalised" : "");
  return (fflush(f) != 0 || ferror(f)) ? -1 : 0;
}
