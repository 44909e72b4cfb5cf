/* Pattern search on analytic objectives: convergence to the known optimum
 * within the mesh resolution, bounds, scaling, penalised and fatal
 * evaluations, the evaluation budget, the cache, and input errors. */
#include "test_opt_util.h"

#include <unistd.h>

/* Search o from x0 with the thesis's Δ0 and a given Δ_min. */
static opt_status run(tobj *o, const double *x0, double dmin, int threads, double *x,
                      opt_result *r, const double *lo, const double *hi, const double *scale)
{
  opt_problem p = opt_default_problem();
  p.n = o->n;
  p.x0 = x0;
  p.lower = lo;
  p.upper = hi;
  p.scale = scale;
  p.f = tobj_f;
  p.user = o;
  p.ctx_create = tctx_create;
  p.ctx_destroy = tctx_destroy;
  opt_settings s = opt_default_settings();
  s.delta_min = dmin;
  s.threads = threads;
  s.progress = 0;
  return opt_search(&p, &s, x, r);
}

/* Separable quadratic: at the end no ±Δ_last step decreases f, so each
 * coordinate is within Δ_last/2 < Δ_min of c_i (closed form). */
static void test_separable(void)
{
  tobj o = tobj_make(TOBJ_SEPARABLE, 4);
  double x0[4] = {0, 0, 0, 0}, x[4];
  opt_result r;
  tally_reset();
  opt_status st = run(&o, x0, 0.0025, 1, x, &r, NULL, NULL, NULL);
  CHECK(st == OPT_CONVERGED, "status %s: %s", opt_status_name(st), r.message);
  CHECK(r.delta < 0.0025 && r.delta >= 0.00125, "final delta %g", r.delta);
  for (int i = 0; i < 4; i++)
    CHECK(fabs(x[i] - o.c[i]) <= 0.0025, "x[%d] = %.6f, optimum %.6f", i, x[i], o.c[i]);
  CHECK(r.cache_hits > 0, "revisits should hit the cache (hits %ld)", r.cache_hits);
  CHECK(r.evals + r.cache_hits == 1 + 8 * r.polls, "evals %ld + hits %ld != 1 + 2n·polls %ld",
        r.evals, r.cache_hits, r.polls);
  CHECK(g_created == 1 && g_destroyed == 1 && g_ctx_evals == r.evals && g_ctx_errors == 0,
        "contexts: created %ld destroyed %ld evals %ld (search %ld) errors %ld", g_created,
        g_destroyed, g_ctx_evals, r.evals, g_ctx_errors);
  /* f at the answer is the objective there (an independent re-evaluation). */
  opt_eval_info info = {0};
  CHECK(tobj_f(x, &o, &info) == r.f, "reported f %.17g", r.f);
}

/* Rotated quadratic f = d^T H d: at a mesh-stationary point |g_i| <= H_ii Δ/2
 * per coordinate, so |x - c|_inf <= ||H^-1||_inf · max H_ii · Δ/2 (oracle
 * computed here from H, independently of the optimiser). */
static void test_rotated(void)
{
  int n = 5;
  tobj o = tobj_make(TOBJ_ROTATED, n);
  double x0[5] = {1, -1, 0.5, 0, 2}, x[5];
  opt_result r;
  tally_reset();
  opt_status st = run(&o, x0, 0.0025, 1, x, &r, NULL, NULL, NULL);
  CHECK(st == OPT_CONVERGED, "status %s", opt_status_name(st));
  /* The Hessian of f is tridiagonal with 4 on the diagonal and 1.2 beside it:
   * |g_i| <= 4·Δ/2, and by Varah's bound for a diagonally dominant matrix
   * ||Hess^-1||_inf <= 1 / (4 - 2·1.2).  Δ_last = 2·r.delta. */
  double dlast = 2 * r.delta, bound = (4.0 * dlast / 2) / (4.0 - 2 * 1.2);
  for (int i = 0; i < n; i++)
    CHECK(fabs(x[i] - o.c[i]) <= bound, "x[%d] = %.6f, optimum %.6f, bound %.4g", i, x[i],
          o.c[i], bound);
}

/* Mild Rosenbrock chain from the classic start: optimum (1, 1, 1). */
static void test_rosenbrock(void)
{
  tobj o = tobj_make(TOBJ_ROSEN, 3);
  double x0[3] = {-1.2, 1.0, 0.5}, x[3];
  opt_result r;
  opt_status st = run(&o, x0, 1e-4, 1, x, &r, NULL, NULL, NULL);
  CHECK(st == OPT_CONVERGED, "status %s", opt_status_name(st));
  for (int i = 0; i < 3; i++)
    CHECK(fabs(x[i] - 1.0) <= 0.01, "x[%d] = %.6f", i, x[i]);
  CHECK(r.f < 1e-4, "f = %g", r.f);
}

/* The optimum lies outside the box: every evaluated point is inside, and the
 * answer is at the bound to within one final mesh step. */
static void test_bounds(void)
{
  tobj o = tobj_make(TOBJ_SEPARABLE, 3);
  double lo[3] = {-1, 0.5, -1}, hi[3] = {0.1, 1, 1};
  for (int i = 0; i < 3; i++) {
    o.lo[i] = lo[i];
    o.hi[i] = hi[i];
  }
  o.audit_bounds = 1; /* c = (0.3, 0.47, 0.64): x0 above hi, x1 below lo */
  double x0[3] = {-0.2, 0.9, 0.0}, x[3];
  opt_result r;
  tally_reset();
  opt_status st = run(&o, x0, 0.0025, 2, x, &r, lo, hi, NULL);
  CHECK(st == OPT_CONVERGED, "status %s", opt_status_name(st));
  CHECK(g_ctx_errors == 0, "%ld evaluations outside the bounds", g_ctx_errors);
  CHECK(r.skipped > 0, "no candidate was outside the bounds (skipped %ld)", r.skipped);
  CHECK(x[0] <= hi[0] && hi[0] - x[0] < 2 * 0.0025, "x[0] = %.6f, bound %g", x[0], hi[0]);
  CHECK(x[1] >= lo[1] && x[1] - lo[1] < 2 * 0.0025, "x[1] = %.6f, bound %g", x[1], lo[1]);
  CHECK(fabs(x[2] - o.c[2]) <= 0.0025, "x[2] = %.6f", x[2]);

  /* A start point outside the bounds is an input error naming x0. */
  double bad[3] = {0.2, 0.9, 0.0};
  st = run(&o, bad, 0.0025, 1, x, &r, lo, hi, NULL);
  CHECK(st == OPT_ERR_INPUT && strstr(r.message, "x0[0]"), "got %s: %s",
        opt_status_name(st), r.message);
}

/* Per-variable scaling: variable i moves in steps Δ·s_i, so it resolves to
 * Δ_min·s_i. */
static void test_scale(void)
{
  tobj o = tobj_make(TOBJ_SEPARABLE, 2);
  o.c[0] = 3.7;
  o.c[1] = 0.031;
  double scale[2] = {10, 0.1}, x0[2] = {0, 0}, x[2];
  opt_result r;
  opt_status st = run(&o, x0, 0.0025, 1, x, &r, NULL, NULL, scale);
  CHECK(st == OPT_CONVERGED, "status %s", opt_status_name(st));
  CHECK(fabs(x[0] - 3.7) <= 0.025, "x[0] = %.6f", x[0]);
  CHECK(fabs(x[1] - 0.031) <= 0.00025, "x[1] = %.6f", x[1]);
}

/* The optimum of the smooth part lies inside a failing region (penalised
 * like thesis Eq. 6.5): the search ends outside it, on a non-failed point. */
static void test_penalised(void)
{
  tobj o = tobj_make(TOBJ_PENALTY, 2);
  o.fail_r = 0.2;
  double x0[2] = {-0.6, -0.5}, x[2];
  opt_result r;
  opt_status st = run(&o, x0, 0.0025, 2, x, &r, NULL, NULL, NULL);
  CHECK(st == OPT_CONVERGED, "status %s", opt_status_name(st));
  double d = hypot(x[0] - o.c[0], x[1] - o.c[1]);
  CHECK(r.f_status == OPT_EVAL_OK && d >= 0.2 && d < 0.2 + 0.01, "f_status %d, |x-c| %g",
        r.f_status, d);
  CHECK(r.failures > 0, "no penalised evaluation seen");
  CHECK(r.f < 10000, "f = %g", r.f);
}

/* A fatal evaluation stops the search cleanly with a status, the message and
 * the eval id, and returns the last accepted point. */
static void test_fatal(void)
{
  tobj o = tobj_make(TOBJ_FATAL, 2);
  o.fatal_x0 = 0.2; /* c[0] = 0.3: the search walks into it */
  double x0[2] = {-0.5, 0}, x[2];
  opt_result r;
  tally_reset();
  for (int threads = 1; threads <= 2; threads++) {
    opt_status st = run(&o, x0, 0.0025, threads, x, &r, NULL, NULL, NULL);
    CHECK(st == OPT_FATAL, "status %s", opt_status_name(st));
    CHECK(r.fatal_eval_id > 0 && strstr(r.message, "model broke"), "id %ld msg %s",
          r.fatal_eval_id, r.message);
    CHECK(x[0] <= 0.2 && isfinite(r.f), "x[0] = %g f = %g", x[0], r.f);
  }
  CHECK(g_created == 3 && g_destroyed == 3, "contexts %ld/%ld", g_created, g_destroyed);

  /* Fatal at the start point. */
  double start[2] = {0.5, 0};
  opt_status st = run(&o, start, 0.0025, 1, x, &r, NULL, NULL, NULL);
  CHECK(st == OPT_FATAL && r.fatal_eval_id == 0, "status %s id %ld", opt_status_name(st),
        r.fatal_eval_id);
}

/* NaN is a failed candidate (+inf), never accepted. */
static double nan_f(const double *x, void *user, opt_eval_info *info)
{
  (void)user;
  (void)info;
  if (x[0] > 0.6)
    return NAN;
  return (x[0] - 1) * (x[0] - 1);
}

static void test_nan_and_budget(void)
{
  opt_problem p = opt_default_problem();
  double x0 = 0, x;
  p.n = 1;
  p.x0 = &x0;
  p.f = nan_f;
  opt_settings s = opt_default_settings();
  s.progress = 0;
  opt_result r;
  opt_status st = opt_search(&p, &s, &x, &r);
  CHECK(st == OPT_CONVERGED && x <= 0.6 && x > 0.6 - 0.005 && r.failures > 0,
        "status %s x %g failures %ld", opt_status_name(st), x, r.failures);

  /* The budget: the search stops before a poll that would exceed it. */
  tobj o = tobj_make(TOBJ_SEPARABLE, 3);
  p.n = 3;
  double z[3] = {0, 0, 0}, xx[3];
  p.x0 = z;
  p.f = tobj_f;
  p.user = &o;
  s.max_evals = 20;
  st = opt_search(&p, &s, xx, &r);
  CHECK(st == OPT_MAX_EVALS && r.evals <= 20 && r.evals > 20 - 6, "status %s evals %ld",
        opt_status_name(st), r.evals);
}

/* Opportunistic polling in fixed chunks converges too. */
static void test_opportunistic(void)
{
  tobj o = tobj_make(TOBJ_SEPARABLE, 4);
  opt_problem p = opt_default_problem();
  double x0[4] = {0}, x[4];
  p.n = 4;
  p.x0 = x0;
  p.f = tobj_f;
  p.user = &o;
  opt_settings s = opt_default_settings();
  s.progress = 0;
  s.poll_batch = 2;
  s.threads = 2;
  opt_result r;
  opt_status st = opt_search(&p, &s, x, &r);
  CHECK(st == OPT_CONVERGED, "status %s", opt_status_name(st));
  for (int i = 0; i < 4; i++)
    CHECK(fabs(x[i] - o.c[i]) <= 0.0025, "x[%d] = %.6f", i, x[i]);
  /* a batch of 2n or more is the complete poll: the same search, bit for bit
     (a batch above 2n used to skip every poll and return the start point) */
  double xc[4], xb[4];
  opt_result rc, rb;
  s.poll_batch = 0;
  opt_search(&p, &s, xc, &rc);
  s.poll_batch = 2 * 4 + 3;
  st = opt_search(&p, &s, xb, &rb);
  CHECK(st == OPT_CONVERGED && rb.evals == rc.evals && rb.accepted == rc.accepted &&
            rb.accepted > 0 && !memcmp(xb, xc, sizeof xb),
        "poll_batch 11 of 8 candidates: %s, %ld evals, %ld accepted (complete: %ld, %ld)",
        opt_status_name(st), rb.evals, rb.accepted, rc.evals, rc.accepted);
}

static void *null_create(int worker, void *user)
{
  (void)worker;
  (void)user;
  return NULL;
}

static void test_input_errors(void)
{
  tobj o = tobj_make(TOBJ_SEPARABLE, 2);
  double x0[2] = {0, 0}, x[2], lo[2] = {1, -1}, hi[2] = {0, 1}, sc[2] = {1, 0};
  opt_result r;
  struct {
    const char *field;
    int n;
    double d0, dmin;
    const double *lo, *hi, *sc;
    int threads, resume;
  } cases[] = {
      {"n:", 0, 0.25, 0.0025, NULL, NULL, NULL, 1, 0},
      {"delta0", 2, -1, 0.0025, NULL, NULL, NULL, 1, 0},
      {"delta_min", 2, 0.25, 0.5, NULL, NULL, NULL, 1, 0},
      {"delta_min", 2, 0.25, 0, NULL, NULL, NULL, 1, 0},
      {"bounds[0]", 2, 0.25, 0.0025, lo, hi, NULL, 1, 0},
      {"scale[1]", 2, 0.25, 0.0025, NULL, NULL, sc, 1, 0},
      {"threads", 2, 0.25, 0.0025, NULL, NULL, NULL, 0, 0},
      {"resume", 2, 0.25, 0.0025, NULL, NULL, NULL, 1, 1},
      {"halvings", 2, 1, 1e-300, NULL, NULL, NULL, 1, 0},
  };
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    opt_problem p = opt_default_problem();
    p.n = cases[c].n;
    p.x0 = x0;
    p.f = tobj_f;
    p.user = &o;
    p.lower = cases[c].lo;
    p.upper = cases[c].hi;
    p.scale = cases[c].sc;
    opt_settings s = opt_default_settings();
    s.delta0 = cases[c].d0;
    s.delta_min = cases[c].dmin;
    s.threads = cases[c].threads;
    s.resume = cases[c].resume;
    s.progress = 0;
    opt_status st = opt_search(&p, &s, x, &r);
    CHECK(st == OPT_ERR_INPUT && strstr(r.message, cases[c].field), "case %zu: %s: '%s'", c,
          opt_status_name(st), r.message);
  }
  /* A worker context that cannot be created is a worker error, not a crash. */
  for (int threads = 1; threads <= 3; threads += 2) {
    opt_problem p = opt_default_problem();
    p.n = 2;
    p.x0 = x0;
    p.f = tobj_f;
    p.user = &o;
    p.ctx_create = null_create;
    opt_settings s = opt_default_settings();
    s.threads = threads;
    s.progress = 0;
    opt_status st = opt_search(&p, &s, x, &r);
    CHECK(st == OPT_ERR_WORKER, "threads %d: %s", threads, opt_status_name(st));
  }
}

/* The progress line (progress = 1, stderr into a file): every redraw is one
 * \r-started line of at most 79 characters, also with a label too long for
 * that (its end is cut, marked ~), and the search ends by clearing it
 * (\r, spaces, \r), not with a newline that would leave it on the terminal. */
static void test_progress_line(void)
{
  char path[] = "/tmp/gait-progress-XXXXXX";
  const int fd = mkstemp(path);
  CHECK(fd >= 0, "mkstemp");
  if (fd < 0)
    return;
  fflush(stderr);
  const int saved = dup(2);
  dup2(fd, 2);
  tobj o = tobj_make(TOBJ_SEPARABLE, 3);
  opt_problem p = opt_default_problem();
  double z[3] = {0.3, -0.2, 0.1}, x[3];
  p.n = 3;
  p.x0 = z;
  p.f = tobj_f;
  p.user = &o;
  p.ctx_create = tctx_create;
  p.ctx_destroy = tctx_destroy;
  opt_settings s = opt_default_settings();
  s.delta_min = 0.01;
  s.progress = 1;
  s.progress_label = "study: a walker with a long name that does not fit the line at all";
  opt_result r;
  const opt_status st = opt_search(&p, &s, x, &r);
  fflush(stderr);
  dup2(saved, 2);
  close(saved);
  close(fd);
  char *t = gu_read_file(path, NULL);
  unlink(path);
  CHECK(st == OPT_CONVERGED && t && t[0] == '\r', "status %s, output '%s'", opt_status_name(st),
        t ? t : "(none)");
  if (!t)
    return;
  int nline = 0, longest = 0, cut = 1;
  for (char *a = t; *a == '\r';) {
    char *b = strchr(a + 1, '\r');
    const int w = (int)((b ? b : a + strlen(a)) - a - 1);
    const int blank = (int)strspn(a + 1, " ") == w;
    if (!blank) {
      nline++;
      longest = w > longest ? w : longest;
      cut &= strncmp(a + 1, "study: a", 8) == 0 && strstr(a + 1, "~: poll ") != NULL;
    }
    if (!b)
      break;
    a = b;
  }
  const size_t n = strlen(t);
  CHECK(nline >= 3 && longest <= 79, "%d progress lines, the longest %d characters", nline,
        longest);
  CHECK(cut, "a long label not cut with ~ before ': poll'");
  CHECK(n >= 2 && t[n - 1] == '\r' && !strchr(t, '\n'), "the line is not cleared at the end");
  free(t);
}

int main(void)
{
  test_progress_line();
  test_separable();
  test_rotated();
  test_rosenbrock();
  test_bounds();
  test_scale();
  test_penalised();
  test_fatal();
  test_nan_and_budget();
  test_opportunistic();
  test_input_errors();
  if (failures) {
    fprintf(stderr, "test_opt_converge: %d checks failed\n", failures);
    return 1;
  }
  printf("test_opt_converge: all checks passed\n");
  return 0;
}
