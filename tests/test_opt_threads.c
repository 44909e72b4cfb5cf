/* Determinism across thread counts: the same search with 1, 2 and 3 threads
 * (evaluations finishing in different orders) gives the same final point bit
 * for bit, the same accepted-point sequence (log files byte-identical) and the
 * same checkpoint; complete and opportunistic polling; each worker uses only
 * its own context. */
#include "test_opt_util.h"

typedef struct outcome {
  double x[8];
  opt_result r;
  char log[64], ckpt[64];
} outcome;

static void run(tobj *o, int poll_batch, double dmin, int threads, const char *tag,
                outcome *out)
{
  double x0[8];
  for (int i = 0; i < o->n; i++)
    x0[i] = -0.4 + 0.1 * i;
  double lo[8], hi[8];
  for (int i = 0; i < o->n; i++) {
    lo[i] = -1.0;
    hi[i] = 1.0;
  }
  opt_problem p = opt_default_problem();
  p.n = o->n;
  p.x0 = x0;
  p.lower = lo;
  p.upper = hi;
  p.f = tobj_f;
  p.user = o;
  p.ctx_create = tctx_create;
  p.ctx_destroy = tctx_destroy;
  opt_settings s = opt_default_settings();
  s.delta_min = dmin;
  s.threads = threads;
  s.poll_batch = poll_batch;
  s.progress = 0;
  char name[32];
  snprintf(name, sizeof name, "thr_%s_%d", tag, threads);
  s.log = tmpname(out->log, sizeof out->log, name, "log");
  s.checkpoint = tmpname(out->ckpt, sizeof out->ckpt, name, "ckpt");
  tally_reset();
  opt_status st = opt_search(&p, &s, out->x, &out->r);
  CHECK(st == OPT_CONVERGED, "%s: %s %s", name, opt_status_name(st), out->r.message);
  CHECK(g_created == threads && g_destroyed == threads, "%s: contexts %ld/%ld", name,
        g_created, g_destroyed);
  CHECK(g_ctx_evals == out->r.evals && g_ctx_errors == 0,
        "%s: contexts saw %ld evaluations (search %ld), %ld misuses", name, g_ctx_evals,
        out->r.evals, g_ctx_errors);
}

static void compare(const outcome *a, const outcome *b, int n, const char *what)
{
  CHECK(same_bits(a->x, b->x, n), "%s: final points differ", what);
  CHECK(memcmp(&a->r.f, &b->r.f, sizeof a->r.f) == 0, "%s: f %a vs %a", what, a->r.f, b->r.f);
  CHECK(a->r.evals == b->r.evals && a->r.polls == b->r.polls &&
            a->r.accepted == b->r.accepted && a->r.cache_hits == b->r.cache_hits &&
            a->r.failures == b->r.failures && a->r.skipped == b->r.skipped,
        "%s: counters differ (evals %ld/%ld polls %ld/%ld)", what, a->r.evals, b->r.evals,
        a->r.polls, b->r.polls);
  CHECK(same_file(a->log, b->log), "%s: accepted-point logs %s and %s differ", what, a->log,
        b->log);
  CHECK(same_file(a->ckpt, b->ckpt), "%s: checkpoints %s and %s differ", what, a->ckpt,
        b->ckpt);
}

static void suite(int kind, int n, int poll_batch, double dmin, const char *tag)
{
  tobj o = tobj_make(kind, n);
  o.sleep_us = 20;
  o.fail_r = 0.15;
  outcome out[3];
  for (int t = 0; t < 3; t++)
    run(&o, poll_batch, dmin, t + 1, tag, &out[t]);
  CHECK(out[0].r.accepted > 10, "%s: too short a path to test (%ld accepted)", tag,
        out[0].r.accepted);
  CHECK(data_lines(out[0].log) == out[0].r.accepted + 1, "%s: log has %ld points, %ld accepted",
        tag, data_lines(out[0].log), out[0].r.accepted);
  for (int t = 1; t < 3; t++) {
    char what[64];
    snprintf(what, sizeof what, "%s: 1 vs %d threads", tag, t + 1);
    compare(&out[0], &out[t], n, what);
  }
}

int main(void)
{
  suite(TOBJ_WIGGLY, 5, 0, 0.001, "wiggly");
  suite(TOBJ_PENALTY, 3, 0, 0.001, "penalty");
  suite(TOBJ_WIGGLY, 5, 3, 0.001, "wiggly-opportunistic");
  suite(TOBJ_ROSEN, 3, 0, 0.01, "rosen");
  if (failures) {
    fprintf(stderr, "test_opt_threads: %d checks failed\n", failures);
    return 1;
  }
  printf("test_opt_threads: all checks passed\n");
  return 0;
}
