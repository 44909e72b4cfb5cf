/* Screened polling (opt_settings.screen): a poll's candidates are screened
 * from the state the base point left, and only those screened below the base
 * point are evaluated properly, in screening order, until one is below it.
 *
 * The objective here is an analytic one whose "state" is the point itself
 * and its proper value (so a screening evaluation can check that it was
 * handed the state of a point the search really evaluated), and whose
 * screening value is the proper value plus a bias that depends on the
 * distance from that state:
 *   - bias 0: the screened search must take the ordinary search's path bit
 *     for bit (same points, same values, same polls), every unsuccessful
 *     poll confirmed by an ordinary one, none rejected, fewer proper
 *     evaluations;
 *   - a misleading bias: screening sends candidates to proper evaluation
 *     that fail there (rejected), yet every accepted value is the proper
 *     value of its point (recomputed here), the log decreases strictly, no
 *     coordinate step of the last Δ improves the answer, and the answer is
 *     the same for 1, 2 and 3 threads;
 *   - killed with SIGKILL in a screening batch and in a proper evaluation,
 *     then resumed: the uninterrupted run's answer, counters, log and
 *     checkpoint (the resume evaluates the base point again for its state);
 *   - screening without a state size, or with opportunistic polling, is
 *     refused. */
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include "test_opt_util.h"

#define N 5

typedef struct sobj {
  tobj base;                /* the proper objective (tobj_f) */
  double bias;              /* screening value = f + bias · g(x, state) */
  long kill_screen;         /* SIGKILL at this screening call (-1: off) */
  double no_state_below;    /* points with x[0] below this leave no state (as a
                               walker that fell while settling) */
} sobj;

static pthread_mutex_t g_mu = PTHREAD_MUTEX_INITIALIZER;
static long g_screens, g_proper, g_bad_center;

static double proper(const sobj *o, const double *x)
{
  opt_eval_info info;
  memset(&info, 0, sizeof info);
  info.eval_id = -1;
  tobj b = o->base;
  b.kill_at = -1;
  b.sleep_us = 0;
  return tobj_f(x, &b, &info);
}

static double sobj_f(const double *x, void *user, opt_eval_info *info)
{
  const sobj *o = user;
  if (info->center) {
    /* a screening evaluation: the state must be a point's and its value */
    const double *c = info->center;
    long k;
    pthread_mutex_lock(&g_mu);
    k = g_screens++;
    if (proper(o, c) != c[N])
      g_bad_center++;
    pthread_mutex_unlock(&g_mu);
    if (o->kill_screen >= 0 && k == o->kill_screen)
      raise(SIGKILL);
    double g = 0;
    for (int i = 0; i < N; i++)
      g += (x[i] - c[i]) * (i % 2 ? -1.0 : 1.0); /* misleading along alternate axes */
    return proper(o, x) + o->bias * g;
  }
  pthread_mutex_lock(&g_mu);
  g_proper++;
  pthread_mutex_unlock(&g_mu);
  const double f = tobj_f(x, (void *)&o->base, info);
  if (info->center_out && !(x[0] < o->no_state_below)) {
    memcpy(info->center_out, x, N * sizeof *x);
    info->center_out[N] = f;
    info->center_written = 1;
  }
  return f;
}

static sobj g_obj;
static double g_screen_delta; /* opt_settings.screen_delta of search() */
static double g_x0[N] = {-0.4, -0.3, 0.2, 0.1, 0.0};

static opt_status search(int threads, int screen, const char *ckpt, const char *log,
                         int resume, double *x, opt_result *r)
{
  opt_problem p = opt_default_problem();
  p.n = N;
  p.x0 = g_x0;
  p.f = sobj_f;
  p.user = &g_obj;
  p.ctx_create = tctx_create;
  p.ctx_destroy = tctx_destroy;
  p.center_size = N + 1;
  opt_settings s = opt_default_settings();
  s.delta_min = 0.001;
  s.threads = threads;
  s.screen = screen;
  s.screen_delta = g_screen_delta;
  s.checkpoint = ckpt;
  s.log = log;
  s.resume = resume;
  s.progress = 0;
  return opt_search(&p, &s, x, r);
}

static void counters_reset(void)
{
  g_screens = g_proper = g_bad_center = 0;
}

/* Every logged point's value is its proper value, and they decrease. */
static void check_log(const char *log, const char *what)
{
  FILE *f = fopen(log, "r");
  CHECK(f != NULL, "%s: no log %s", what, log);
  if (!f)
    return;
  char line[4096];
  double prev = INFINITY;
  int rows = 0;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#')
      continue;
    long poll, evals;
    double delta, fx, x[N];
    char *p = line, *e;
    poll = strtol(p, &e, 10);
    p = e;
    evals = strtol(p, &e, 10);
    p = e;
    delta = strtod(p, &e);
    p = e;
    fx = strtod(p, &e);
    p = e;
    for (int i = 0; i < N; i++) {
      x[i] = strtod(p, &e);
      p = e;
    }
    (void)poll;
    (void)evals;
    (void)delta;
    const double fp = proper(&g_obj, x);
    CHECK(memcmp(&fp, &fx, sizeof fx) == 0, "%s: logged f %a, its proper value %a", what, fx,
          fp);
    CHECK(fx < prev, "%s: log not decreasing (%a after %a)", what, fx, prev);
    prev = fx;
    rows++;
  }
  fclose(f);
  CHECK(rows > 3, "%s: only %d logged points", what, rows);
}

int main(void)
{
  g_obj.base = tobj_make(TOBJ_WIGGLY, N);
  g_obj.kill_screen = -1;
  g_obj.no_state_below = -INFINITY;

  /* bias 0: the ordinary search's path exactly */
  g_obj.bias = 0.0;
  double xo[N], xs[N];
  opt_result ro, rs;
  opt_status st = search(1, 0, NULL, NULL, 0, xo, &ro);
  CHECK(st == OPT_CONVERGED && ro.screens == 0, "ordinary: %s, %ld screens",
        opt_status_name(st), ro.screens);
  counters_reset();
  st = search(1, 1, NULL, NULL, 0, xs, &rs);
  CHECK(st == OPT_CONVERGED, "exact screen: %s %s", opt_status_name(st), rs.message);
  CHECK(same_bits(xo, xs, N) && memcmp(&ro.f, &rs.f, sizeof ro.f) == 0,
        "exact screen: answer differs (f %a vs %a)", rs.f, ro.f);
  CHECK(rs.polls == ro.polls && rs.accepted == ro.accepted && rs.rejected == 0,
        "exact screen: polls %ld/%ld accepted %ld/%ld rejected %ld", rs.polls, ro.polls,
        rs.accepted, ro.accepted, rs.rejected);
  /* every successful poll found by screening (one proper evaluation each),
     every unsuccessful one confirmed by the ordinary poll */
  CHECK(rs.fallbacks == rs.polls - rs.accepted && rs.evals < ro.evals &&
            rs.screens > 2 * rs.evals,
        "exact screen: %ld fallbacks for %ld unsuccessful polls, %ld proper evaluations "
        "(ordinary %ld), %ld screenings", rs.fallbacks, rs.polls - rs.accepted, rs.evals,
        ro.evals, rs.screens);
  CHECK(g_screens == rs.screens && g_proper == rs.evals && g_bad_center == 0,
        "exact screen: the objective saw %ld screenings (%ld), %ld proper (%ld), %ld wrong "
        "states", g_screens, rs.screens, g_proper, rs.evals, g_bad_center);

  /* screening only at the small steps (screen_delta): the large ones are
     ordinary polls, the path the same */
  {
    double x[N];
    opt_result r;
    g_screen_delta = ldexp(0.25, -4);
    counters_reset();
    search(1, 1, NULL, NULL, 0, x, &r);
    g_screen_delta = 0.0;
    CHECK(same_bits(xo, x, N) && r.polls == ro.polls && r.screens > 0 &&
              r.screens < rs.screens && r.evals > rs.evals && g_bad_center == 0,
          "screen_delta: answer differs or screened where it should not (%ld screenings, %ld "
          "at every step; %ld proper)", r.screens, rs.screens, r.evals);
  }

  /* points that leave no state (as walkers that fall while settling): their
     polls are ordinary, and each such base point is evaluated again for its
     state at most once (not at every poll) */
  {
    double x[N];
    opt_result r;
    g_obj.no_state_below = INFINITY; /* no point leaves one */
    counters_reset();
    search(1, 1, NULL, NULL, 0, x, &r);
    g_obj.no_state_below = -INFINITY;
    CHECK(same_bits(xo, x, N) && r.polls == ro.polls && r.screens == 0 && r.evals == ro.evals,
          "stateless: answer differs, or screened without a state (%ld screenings)", r.screens);
    CHECK(g_proper - r.evals <= r.accepted + 1 && r.polls > r.accepted + 1,
          "stateless: %ld uncounted evaluations for %ld accepted points (%ld polls)",
          g_proper - r.evals, r.accepted, r.polls);
  }

  /* a misleading bias: rejections, proper values only, thread-count free */
  g_obj.bias = 0.6;
  char ref_log[96], ref_ck[96];
  tmpname(ref_log, sizeof ref_log, "ref", "log");
  tmpname(ref_ck, sizeof ref_ck, "ref", "ckpt");
  double xr[N];
  opt_result rr;
  counters_reset();
  st = search(1, 1, ref_ck, ref_log, 0, xr, &rr);
  CHECK(st == OPT_CONVERGED && rr.rejected > 0 && rr.accepted > 3 && rr.fallbacks > 0,
        "biased screen: %s, %ld rejected, %ld accepted, %ld fallbacks", opt_status_name(st),
        rr.rejected, rr.accepted, rr.fallbacks);
  CHECK(g_bad_center == 0, "biased screen: %ld wrong states", g_bad_center);
  /* Δ halved only where the ordinary poll said so: the answer is a point no
     coordinate step of the last Δ improves, in proper values */
  for (int c = 0; c < 2 * N; c++) {
    double x[N];
    memcpy(x, xr, sizeof x);
    x[c / 2] += (c % 2 ? -1.0 : 1.0) * ldexp(0.25, -7); /* last Δ >= delta_min 0.001 */
    CHECK(proper(&g_obj, x) >= rr.f, "biased screen: the answer's neighbour %d is better", c);
  }
  const double fr = proper(&g_obj, xr);
  CHECK(memcmp(&fr, &rr.f, sizeof fr) == 0 && rr.f < proper(&g_obj, g_x0),
        "biased screen: answer's value %a, its proper value %a", rr.f, fr);
  check_log(ref_log, "biased screen");
  for (int t = 2; t <= 3; t++) {
    double x[N];
    opt_result r;
    char log[96];
    tmpname(log, sizeof log, t == 2 ? "t2" : "t3", "log");
    search(t, 1, NULL, log, 0, x, &r);
    CHECK(same_bits(x, xr, N) && memcmp(&r.f, &rr.f, sizeof r.f) == 0 &&
              r.evals == rr.evals && r.screens == rr.screens && r.rejected == rr.rejected,
          "%d threads: answer or counters differ", t);
    CHECK(same_file(log, ref_log), "%d threads: log differs", t);
    unlink(log);
  }

  /* killed in a screening batch, then in a proper evaluation, resumed */
  {
    char ck[96], log[96];
    tmpname(ck, sizeof ck, "kill", "ckpt");
    tmpname(log, sizeof log, "kill", "log");
    for (int k = 0; k < 2; k++) {
      fflush(stdout);
      fflush(stderr);
      pid_t pid = fork();
      if (pid == 0) {
        counters_reset();
        if (k == 0)
          g_obj.kill_screen = rr.screens / 3;
        else
          g_obj.base.kill_at = rr.evals - 3;
        double x[N];
        opt_result r;
        search(2, 1, ck, log, k > 0, x, &r);
        _exit(3);
      }
      int ws = 0;
      CHECK(pid > 0 && waitpid(pid, &ws, 0) == pid, "fork/wait failed");
      CHECK(WIFSIGNALED(ws) && WTERMSIG(ws) == SIGKILL, "kill %d: child not killed (%d)", k,
            ws);
    }
    double x[N];
    opt_result r;
    counters_reset();
    search(1, 1, ck, log, 1, x, &r);
    CHECK(r.resumed && r.status == OPT_CONVERGED, "resume: %s resumed %d %s",
          opt_status_name(r.status), r.resumed, r.message);
    CHECK(same_bits(x, xr, N) && memcmp(&r.f, &rr.f, sizeof r.f) == 0 &&
              r.evals == rr.evals && r.screens == rr.screens && r.rejected == rr.rejected &&
              r.polls == rr.polls && r.accepted == rr.accepted,
          "resume: answer or counters differ (evals %ld/%ld screens %ld/%ld)", r.evals,
          rr.evals, r.screens, rr.screens);
    CHECK(r.session_evals < rr.evals + rr.screens, "resume: redid everything");
    /* one proper evaluation beyond the counted ones: the base point again,
       for its state */
    CHECK(g_proper + g_screens == r.session_evals + 1 && g_bad_center == 0,
          "resume: %ld proper + %ld screening calls for %ld counted evaluations, %ld wrong "
          "states", g_proper, g_screens, r.session_evals, g_bad_center);
    CHECK(same_file(log, ref_log), "resume: log differs");
    CHECK(same_file(ck, ref_ck), "resume: checkpoint differs");
    unlink(ck);
    unlink(log);
  }

  /* refused settings */
  {
    opt_problem p = opt_default_problem();
    p.n = N;
    p.x0 = g_x0;
    p.f = sobj_f;
    p.user = &g_obj;
    opt_settings s = opt_default_settings();
    s.screen = 1;
    char msg[256];
    CHECK(opt_check(&p, &s, msg, sizeof msg) != 0 && strstr(msg, "center_size"),
          "screen without a state accepted (%s)", msg);
    p.center_size = N + 1;
    s.poll_batch = 4;
    CHECK(opt_check(&p, &s, msg, sizeof msg) != 0 && strstr(msg, "complete polling"),
          "screen with opportunistic polling accepted (%s)", msg);
  }
  unlink(ref_log);
  unlink(ref_ck);
  if (failures) {
    fprintf(stderr, "%d check(s) failed\n", failures);
    return 1;
  }
  printf("screened polling: exact path %ld polls, %ld proper + %ld screening evaluations "
         "(ordinary %ld); biased %ld rejected; threads, resume: same\n",
         rs.polls, rs.evals, rs.screens, ro.evals, rr.rejected);
  return 0;
}
