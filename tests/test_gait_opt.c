/* test_gait_opt.c — `gait optimise` / `gait tune-gains` and their objective.
 *
 *   test_gait_opt CASE DRIVER MODELS_DIR SCRATCH [MPIEXEC FLAGS...]
 *
 * Cases (short simulations, few variables, small budgets):
 *   penalty      the objective directly: a walker that falls is a penalised
 *                value with P_stab = t_end - t_fall and f >= 10000 P_stab; a
 *                later end time (a longer P_stab) ranks worse; a trajectory
 *                outside the joint range ranks below every simulated run; the
 *                value does not depend on what the context evaluated before;
 *                the walking term is zero exactly when the verdict passes, and
 *                each shipped walker's start walks at 3 s and 10 s runs (f = Phi)
 *   threads      1, 2 and 3 threads: identical log, history, summary and model
 *                file, byte for byte
 *   mpi          `mpirun -np 2` against 1 thread, byte for byte; the summary
 *                says 2 ranks; a missing model is named once, not once per rank
 *   resume       SIGKILL after the first checkpoint (the default one, DIR/search.ckpt),
 *                --resume: the same files as an uninterrupted run
 *   badinput     missing model, bad option values: a message and exit 2
 *   reader       the written model file loads with the model reader and holds
 *                the final point of the history bit for bit
 *   layout       the same for a model file indented 4 spaces a level, with a
 *                block-style list, and for one behind a BOM with CRLF lines and
 *                3-harmonic lists: every value found, its line marked, CRLF kept
 *   tune         tune-gains --block joints runs and writes a loadable model
 *   restarts     --restarts 1 on a two-step search (delta 0.125 -> 0.0625): the
 *                search without restarts is its first cycle (its log a prefix
 *                of the restarted one's), a restart follows the cycle that
 *                moved, and a restart cycle that moves nowhere polls once per
 *                step; the answer is no worse; summary and model header say so;
 *                without --threads the search uses every processor online
 *   start        --start FILE: the start evaluation is FILE's own, bit for bit; the
 *                summary and header say so; a missing trajectory is refused; a
 *                search of other joints writes FILE's values it used, marked;
 *                FILE in a directory named with a quote, backslash, tab,
 *                newline and carriage return: summary.json is JSON and names
 *                it exactly, and the written model (its header names FILE) loads
 *   interrupt    SIGINT mid-search: a message at once, exit 130 after the
 *                current poll, a message naming the checkpoint and --resume, no
 *                summary; --resume then
 *                writes an uninterrupted run's files
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "gait_obj.h"
#include "gm_model.h"
#include "gu_util.h"
#include "test_json.h"
#include "test_check.h"

static const char *drv, *mdir, *scratch;

/* Run argv (NULL-terminated) with stdout/stderr to files in dir; exit status. */
static int run_argv(char *const *argv, const char *outfile)
{
  pid_t pid = fork();
  if (pid == 0) {
    if (outfile) {
      FILE *f = freopen(outfile, "w", stdout);
      (void)f;
      dup2(fileno(stdout), 2);
    }
    execv(argv[0], argv);
    _exit(127);
  }
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

#define MAXA 48
typedef struct args {
  char *v[MAXA];
  int n;
  char buf[MAXA][1024];
} args;

static void a_init(args *a) { a->n = 0; }
static void a_add(args *a, const char *s)
{
  snprintf(a->buf[a->n], sizeof a->buf[a->n], "%s", s);
  a->v[a->n] = a->buf[a->n];
  a->n++;
  a->v[a->n] = NULL;
}

/* The common short search: normal walker, hip coefficients, 1 s runs,
 * screened polling (g_screen; the ordinary search: threads case). */
static int g_screen = 1;
/* The driver's command line: drv, then v (NULL-terminated). */
static void a_command(args *a, const char *const *v)
{
  a_init(a);
  a_add(a, drv);
  for (int i = 0; v[i]; i++)
    a_add(a, v[i]);
}

static void base_args(args *a, const char *out, int threads)
{
  char m[512], t[16];
  snprintf(m, sizeof m, "%s/normal.yaml", mdir);
  snprintf(t, sizeof t, "%d", threads);
  a_add(a, "optimise");
  a_add(a, "--model");
  a_add(a, m);
  a_add(a, "--time");
  a_add(a, "1");
  a_add(a, "--vars");
  a_add(a, "hip");
  a_add(a, "--delta-min");
  a_add(a, "0.0625");
  if (g_screen) {
    a_add(a, "--screen"); /* screened polling, at every step (default: <= 0.008) */
    a_add(a, "--screen-delta");
    a_add(a, "0");
  }
  a_add(a, "--max-evals");
  a_add(a, "67");
  a_add(a, "--threads");
  a_add(a, t);
  a_add(a, "--out");
  a_add(a, out);
}

static char *slurp(const char *path, size_t *len)
{
  size_t l = 0;
  char *s = gu_read_file(path, &l);
  if (len)
    *len = l;
  return s;
}

/* Same bytes in dir1/name and dir2/name. */
static int same_file(const char *d1, const char *d2, const char *name)
{
  char p1[1024], p2[1024];
  snprintf(p1, sizeof p1, "%s/%s", d1, name);
  snprintf(p2, sizeof p2, "%s/%s", d2, name);
  size_t l1, l2;
  char *a = slurp(p1, &l1), *b = slurp(p2, &l2);
  const int same = a && b && l1 == l2 && !memcmp(a, b, l1);
  if (!same)
    fprintf(stderr, "  %s and %s differ (or are missing)\n", p1, p2);
  free(a);
  free(b);
  return same;
}

static int same_outputs(const char *d1, const char *d2)
{
  int ok = same_file(d1, d2, "search.log");
  ok &= same_file(d1, d2, "history.csv");
  ok &= same_file(d1, d2, "summary.json");
  ok &= same_file(d1, d2, "normal.yaml");
  return ok;
}

/* The integer value of "key": in a summary.json (-1 when absent). */
static long json_long(const char *s, const char *key)
{
  char k[64];
  snprintf(k, sizeof k, "\"%s\": ", key);
  const char *q = s ? strstr(s, k) : NULL;
  return q ? strtol(q + strlen(k), NULL, 10) : -1;
}

/* Write scratch/<name>: mdir/normal.yaml with its first `find` replaced by
 * `repl` (the same length, so every other line keeps its number) into out.
 * 0, or -1 after a failed check. */
static int edited_model(const char *name, const char *find, const char *repl, char *out,
                        size_t outlen)
{
  char m[512];
  snprintf(m, sizeof m, "%s/normal.yaml", mdir);
  snprintf(out, outlen, "%s/%s", scratch, name);
  size_t len = 0;
  char *txt = gu_read_file(m, &len);
  char *at = txt ? strstr(txt, find) : NULL;
  CHECK(at != NULL && strlen(find) == strlen(repl), "%s: no '%s' to change into '%s'", m, find,
        repl);
  int rc = -1;
  if (at && strlen(find) == strlen(repl)) {
    memcpy(at, repl, strlen(repl));
    FILE *g = fopen(out, "w");
    rc = g && fwrite(txt, 1, len, g) == len ? 0 : -1;
    if (g && fclose(g) != 0)
      rc = -1;
    CHECK(rc == 0, "%s: cannot write", out);
  }
  free(txt);
  return rc;
}

static int run_search(const char *name, int threads, char *dir, size_t dlen)
{
  snprintf(dir, dlen, "%s/%s", scratch, name);
  args a;
  a_init(&a);
  a_add(&a, drv);
  base_args(&a, dir, threads);
  char log[1100];
  snprintf(log, sizeof log, "%s.out", dir);
  const int rc = run_argv(a.v, log);
  CHECK(rc == 0, "%s: exit %d (see %s)", name, rc, log);
  return rc;
}

static void case_threads(void)
{
  char d1[600], d2[600], d3[600];
  run_search("t1", 1, d1, sizeof d1);
  run_search("t2", 2, d2, sizeof d2);
  run_search("t3", 3, d3, sizeof d3);
  CHECK(same_outputs(d1, d2), "1 vs 2 threads differ");
  CHECK(same_outputs(d1, d3), "1 vs 3 threads differ");
  /* the search did something: more than the start point evaluated */
  char p[700];
  snprintf(p, sizeof p, "%s/summary.json", d1);
  char *s = slurp(p, NULL);
  const long ev = json_long(s, "evals"), sc = json_long(s, "screens"),
             acc = json_long(s, "accepted"), rej = json_long(s, "rejected");
  /* screened polling (the model settles): every poll's candidates screened,
     the budget checked before each poll, whose proper evaluations of its
     best candidates (accepted + rejected ones) may go past it */
  CHECK(s && strstr(s, "\"screened\": true"), "%s: the search did not screen", p);
  CHECK(sc > 22 && ev + sc > 23 && ev + sc <= 67 + acc + rej,
        "%ld evaluations + %ld screenings (%ld accepted, %ld rejected) in %s: expected more "
        "than one poll (23), within the budget (67) plus the proper evaluations",
        ev, sc, acc, rej, p);
  free(s);
  /* the ordinary search (the default): the same for 1 and 2 threads, and
     every evaluation a proper one */
  char o1[600], o2[600];
  g_screen = 0;
  run_search("o1", 1, o1, sizeof o1);
  run_search("o2", 2, o2, sizeof o2);
  g_screen = 1;
  CHECK(same_outputs(o1, o2), "ordinary search: 1 vs 2 threads differ");
  snprintf(p, sizeof p, "%s/summary.json", o1);
  s = slurp(p, NULL);
  const long oev = json_long(s, "evals");
  CHECK(s && strstr(s, "\"screened\": false") && json_long(s, "screens") == 0 && oev > 23 &&
            oev <= 67,
        "ordinary search: %ld evaluations in %s (expected more than one poll, at most 67)", oev,
        p);
  free(s);
}

static void case_mpi(int argc, char **argv)
{
  char d1[600], d2[600];
  run_search("m1", 1, d1, sizeof d1);
  snprintf(d2, sizeof d2, "%s/m2", scratch);
  args a;
  a_init(&a);
  for (int i = 5; i < argc; i++)
    a_add(&a, argv[i]);
  a_add(&a, drv);
  base_args(&a, d2, 1);
  char log[700];
  snprintf(log, sizeof log, "%s.out", d2);
  const int rc = run_argv(a.v, log);
  CHECK(rc == 0, "mpirun: exit %d (see %s)", rc, log);
  CHECK(same_outputs(d1, d2), "1 thread vs mpirun -np 2 differ");
  char *o = slurp(log, NULL);
  CHECK(o && strstr(o, ", 2 ranks x 1 thread)"), "mpirun: the summary does not say '2 ranks x 1 "
        "thread' (see %s)", log);
  free(o);
  /* mpirun's output into a file, over a run longer than the progress line's
     first-draw delay (0.5 s): no progress line in it (a rank's stdout is a
     terminal mpirun made, and testing that had let the line in) */
  {
    char m[600], d3[600], log3[700];
    snprintf(m, sizeof m, "%s/normal.yaml", mdir);
    snprintf(d3, sizeof d3, "%s/m3", scratch);
    snprintf(log3, sizeof log3, "%s.out", d3);
    a_init(&a);
    for (int i = 5; i < argc; i++)
      a_add(&a, argv[i]);
    const char *v3[] = {drv, "optimise", "--model", m, "--quick", "--max-evals", "140",
                        "--out", d3, NULL};
    for (int i = 0; v3[i]; i++)
      a_add(&a, v3[i]);
    CHECK(run_argv(a.v, log3) == 0, "mpirun --quick: exit not 0 (see %s)", log3);
    char *o3 = slurp(log3, NULL);
    CHECK(o3 && !strchr(o3, '\r'), "mpirun into a file: a progress line in %s", log3);
    free(o3);
  }
  /* a missing model: both ranks refuse it, and the message is printed once
     (the second rank on this machine keeps quiet until the search starts) */
  a_init(&a);
  for (int i = 5; i < argc; i++)
    a_add(&a, argv[i]);
  char miss[700];
  snprintf(miss, sizeof miss, "%s/no-such-model.yaml", scratch);
  const char *v[] = {drv, "optimise", "--model", miss, "--out", d2, NULL};
  for (int i = 0; v[i]; i++)
    a_add(&a, v[i]);
  snprintf(log, sizeof log, "%s_missing.out", d2);
  CHECK(run_argv(a.v, log) != 0, "mpirun with a missing model: exit 0 (see %s)", log);
  o = slurp(log, NULL);
  int said = 0;
  for (const char *q = o; q && (q = strstr(q, "no-such-model.yaml")); q++)
    said++;
  CHECK(said == 1, "mpirun with a missing model: the model named %d times, expected once (see "
        "%s)", said, log);
  free(o);
  /* ranks that do not run the same search (another --vars on one: mpirun's
     A : B form): refused with exit 2 on every rank, not a mixed result */
  if (argc >= 8) {
    char m[600], d4[600];
    snprintf(m, sizeof m, "%s/normal.yaml", mdir);
    snprintf(d4, sizeof d4, "%s/m4", scratch);
    a_init(&a);
    for (int i = 5; i < argc - 2; i++) /* mpiexec and its flags, not "-np 2" */
      a_add(&a, argv[i]);
    const char *var[2] = {"hip", "knee"};
    for (int k = 0; k < 2; k++) {
      if (k)
        a_add(&a, ":");
      const char *v4[] = {argv[argc - 2], "1", drv, "optimise", "--model", m, "--time", "1",
                          "--vars", var[k], "--max-evals", "40", "--out", d4, NULL};
      for (int i = 0; v4[i]; i++)
        a_add(&a, v4[i]);
    }
    snprintf(log, sizeof log, "%s_mixed.out", d4);
    const int rc4 = run_argv(a.v, log);
    o = slurp(log, NULL);
    CHECK(rc4 != 0 && o && strstr(o, "the ranks do not run the same search"),
          "mpirun with --vars hip : --vars knee: exit %d (see %s)", rc4, log);
    free(o);
  }
}

/* The search in dir resumed from ck with the options extra (NULL-ended):
 * refused as another search, exit 2 (its log in dir.<tag>). */
static void refused_resume(const char *dir, const char *ck, const char *const *extra,
                           const char *tag, const char *what)
{
  args b;
  a_init(&b);
  a_add(&b, drv);
  base_args(&b, dir, 1);
  for (int i = 0; extra[i]; i++)
    a_add(&b, extra[i]);
  a_add(&b, "--checkpoint");
  a_add(&b, ck);
  a_add(&b, "--resume");
  char log[700];
  snprintf(log, sizeof log, "%s.%s", dir, tag);
  const int rc = run_argv(b.v, log);
  char *e = slurp(log, NULL);
  CHECK(rc == 2 && e && strstr(e, "different search"), "%s: exit %d, %s", what, rc,
        e ? e : "(no output)");
  free(e);
}

static void case_resume(void)
{
  char ref[600];
  run_search("r_ref", 1, ref, sizeof ref);
  char dir[600], ck[700];
  snprintf(dir, sizeof dir, "%s/r_kill", scratch);
  snprintf(ck, sizeof ck, "%s/search.ckpt", dir); /* the default checkpoint */
  unlink(ck);
  args a;
  a_init(&a);
  a_add(&a, drv);
  base_args(&a, dir, 1);
  pid_t pid = fork();
  if (pid == 0) {
    FILE *f = freopen("/dev/null", "w", stdout);
    (void)f;
    execv(a.v[0], a.v);
    _exit(127);
  }
  /* kill once the checkpoint holds a completed poll (poll >= 1) */
  int killed = 0;
  for (int k = 0; k < 20000 && !killed; k++) {
    char *s = slurp(ck, NULL);
    if (s && strstr(s, "\npoll ") && !strstr(s, "\npoll 0\n")) {
      kill(pid, SIGKILL);
      killed = 1;
    }
    free(s);
    int st;
    if (!killed && waitpid(pid, &st, WNOHANG) == pid) {
      pid = -1;
      break;
    }
    struct timespec ts = {0, 1000000};
    nanosleep(&ts, NULL);
  }
  if (pid > 0)
    waitpid(pid, NULL, 0);
  CHECK(killed, "the run finished before it could be killed (no interruption tested)");
  a_add(&a, "--resume");
  /* naming the default plant is the same search: the checkpoint is resumed */
  a_add(&a, "--plant");
  a_add(&a, "generated");
  char log[700];
  snprintf(log, sizeof log, "%s.out", dir);
  const int rc = run_argv(a.v, log);
  CHECK(rc == 0, "resume with --plant generated: exit %d (see %s)", rc, log);
  char p[700];
  snprintf(p, sizeof p, "%s/summary.json", dir);
  char *s = slurp(p, NULL);
  CHECK(s && strstr(s, "\"resumed\": true"), "the second run did not resume");
  free(s);
  /* summary.json differs in "resumed" only; the rest must be identical */
  CHECK(same_file(ref, dir, "search.log"), "resumed log differs");
  CHECK(same_file(ref, dir, "history.csv"), "resumed history differs");
  CHECK(same_file(ref, dir, "normal.yaml"), "resumed model differs");
  /* the same checkpoint against other run settings (2 s runs, another
     objective with the same start point and steps) is refused */
  const char *two_s[] = {"--time", "2", NULL};
  refused_resume(dir, ck, two_s, "refused", "a checkpoint resumed against 2 s runs");
  /* ... and against another --start for the joints not searched (the same x0,
     another objective: the two would be mixed in one search) */
  {
    char knee[700];
    snprintf(knee, sizeof knee, "%s.knee.yaml", dir);
    char mp[600];
    snprintf(mp, sizeof mp, "%s/normal.yaml", mdir);
    char *t = slurp(mp, NULL);
    char *c0 = t ? strstr(t, "c0: 0.372681") : NULL;
    FILE *h = c0 ? fopen(knee, "w") : NULL;
    CHECK(h != NULL, "cannot write %s (no knee c0 0.372681 in %s?)", knee, mp);
    if (h) {
      fwrite(t, 1, (size_t)(c0 - t), h);
      fputs("c0: 0.382681", h);
      fputs(c0 + strlen("c0: 0.372681"), h);
      fclose(h);
    }
    free(t);
    const char *start[] = {"--start", knee, "--start-joints", "knee", NULL};
    refused_resume(dir, ck, start, "refused_start", "a checkpoint resumed with another --start");
  }
  /* a directory another process writes into (it holds the lock, as a running
     search does): refused before anything is touched */
  const int lk = gu_dir_lock(dir);
  CHECK(lk >= 0, "cannot lock %s", dir);
  char *log0 = slurp(p, NULL);
  args b;
  a_init(&b);
  a_add(&b, drv);
  base_args(&b, dir, 1);
  a_add(&b, "--resume");
  snprintf(log, sizeof log, "%s.locked", dir);
  const int rc3 = run_argv(b.v, log);
  char *e = slurp(log, NULL);
  char *log1 = slurp(p, NULL);
  CHECK(rc3 == 2 && e && strstr(e, "another search or study is writing into this directory"),
        "a locked directory: exit %d, %s", rc3, e ? e : "(no output)");
  CHECK(log0 && log1 && !strcmp(log0, log1), "the refused run changed summary.json");
  free(e), free(log0), free(log1);
  if (lk >= 0)
    close(lk);
  /* a version-3 checkpoint (no sum) whose base point's value was replaced,
     in its f line and its cache entry alike: resumed as finished, but the
     base point (screened search: its state restored) or the answer
     re-evaluates to another value, exit 1 */
  {
    char *ct = slurp(ck, NULL), *orig = slurp(ck, NULL);
    char *xl = ct ? strstr(ct, "\nx ") : NULL, *fl = ct ? strstr(ct, "\nf ") : NULL;
    char *sl = ct ? strstr(ct, "\nsum ") : NULL;
    char xs[2048] = "", *entry = NULL;
    if (xl && fl && sl && !strncmp(ct, "gait-opt-checkpoint 4", 21)) {
      snprintf(xs, sizeof xs, "%.*s\n", (int)(strchr(xl + 1, '\n') - xl - 3), xl + 3);
      for (char *q = strstr(fl, "\ncache "); q && (q = strchr(q + 1, '\n')) && q < sl;)
        if (strchr(q + 1, ' ') && strchr(strchr(q + 1, ' ') + 1, ' ') &&
            !strncmp(strchr(strchr(q + 1, ' ') + 1, ' ') + 1, xs, strlen(xs)))
          entry = q + 1;
    }
    CHECK(entry != NULL, "no cache entry of the base point in %s", ck);
    if (entry) {
      char *nt = malloc(strlen(ct) + 64);
      const char *fst = strchr(fl + 3, ' ');       /* the f line's status */
      const char *est = strchr(entry, ' ');        /* the entry's status */
      ct[20] = '3';                                /* version 3 */
      sprintf(nt, "%.*s\nf 0x1p-20%.*s0x1p-20%.*s%s", (int)(fl - ct), ct, (int)(entry - fst),
              fst, (int)(sl + 1 - est), est, strchr(sl + 1, '\n') + 1);
      FILE *f = fopen(ck, "w");
      CHECK(f && fputs(nt, f) >= 0 && fclose(f) == 0, "cannot rewrite %s", ck);
      free(nt);
      snprintf(log, sizeof log, "%s.forged", dir);
      const int rc5 = run_argv(b.v, log);
      e = slurp(log, NULL);
      CHECK(rc5 == 1 && e &&
                (strstr(e, "does not belong to this objective") ||
                 strstr(e, "the base point evaluates to")),
            "a forged finished checkpoint: exit %d, %s", rc5, e ? e : "(no output)");
      free(e);
      f = fopen(ck, "w");
      CHECK(orig && f && fputs(orig, f) >= 0 && fclose(f) == 0, "cannot restore %s", ck);
    }
    free(ct), free(orig);
  }
  /* a log damaged within a line (its length, which the checkpoint records,
     unchanged): history.csv is refused with the line and field, exit 1 */
  char lg[700];
  snprintf(lg, sizeof lg, "%s/search.log", dir);
  char *t = slurp(lg, NULL);
  char *l2 = t ? strchr(t, '\n') : NULL;           /* line 2 (the start point) after it */
  char *sp = l2 ? strchr(l2 + 1, ' ') : NULL;      /* poll */
  sp = sp ? strchr(sp + 1, ' ') : NULL;            /* evals: delta follows */
  CHECK(sp && sp[1] == '0', "no second log line to damage in %s", lg);
  if (sp && sp[1] == '0') {
    sp[1] = 'Z';
    FILE *f = fopen(lg, "w");
    CHECK(f && fputs(t, f) >= 0 && fclose(f) == 0, "cannot rewrite %s", lg);
    snprintf(log, sizeof log, "%s.badlog", dir);
    const int rc4 = run_argv(b.v, log);
    e = slurp(log, NULL);
    CHECK(rc4 == 1 && e && strstr(e, "search.log:2: the log is damaged at field delta"),
          "a damaged log: exit %d, %s", rc4, e ? e : "(no output)");
    free(e);
  }
  free(t);
}

static void case_badinput(void)
{
  char m[512], out[600], log[700];
  snprintf(m, sizeof m, "%s/normal.yaml", mdir);
  snprintf(out, sizeof out, "%s/bad", scratch);
  snprintf(log, sizeof log, "%s/bad.out", scratch);
  const char *cases[][12] = {
    {"optimise", "--model", "/nonexistent/model.yaml", NULL},
    {"optimise", NULL},
    {"optimise", "--model", m, "--threads", "0", NULL},
    {"optimise", "--model", m, "--delta0", "abc", NULL},
    {"optimise", "--model", m, "--delta-min", "-1", NULL},
    {"optimise", "--model", m, "--vars", "elbow", NULL},
    {"optimise", "--model", m, "--vars", "hip,hip", NULL}, /* named twice */
    {"optimise", "--model", m, "--muscle-solver", "simplex", NULL},
    {"optimise", "--model", m, "--checkpoint", NULL},
    {"optimise", "--model", m, "--bogus", NULL},
    {"optimise", "--model", m, "--time", NULL},
    {"optimise", "--model", m, "--time", "20000", NULL}, /* 2e6 samples at 100 Hz */
    {"tune-gains", "--model", m, NULL},
    {"tune-gains", "--model", m, "--block", "elbow", NULL},
    {"tune-gains", "--model", m, "--block", "pitch", NULL}, /* balance loops off */
    {"optimise", "--model", m, "--screen", "--poll-batch", "4", NULL},
    {"optimise", "--model", m, "--screen", "--screen-delta", "abc", NULL},
    {"optimise", "--model", m, "--screen", "--screen-delta", "-0.1", NULL},
    /* without --screen (short, should it run) */
    {"optimise", "--model", m, "--screen-delta", "0.01", "--max-evals", "1", "--time", "1", NULL},
    {"optimise", "--model", m, "--restarts", "-1", NULL},
    {"optimise", "--model", m, "--restarts", "two", NULL},
    {"optimise", "--model", m, "--start-joints", "hip", NULL},
    {"optimise", "--model", m, "--start", "/nonexistent/start.yaml", NULL},
    {"optimise", "--model", m, "--start", m, "--start-joints", "elbow", NULL},
    {"optimise", "--model", m, "--start", m, "--start-joints", ",,", "--max-evals", "1", "--time",
     "1", NULL}, /* names none (short, should it run) */
    {"optimise", "--model", m, "--delta0", "0.01", "--delta-min", "0.1", NULL},
    {"optimise", "--model", m, "--delta0", "0.01", "--quick", NULL}, /* the quick delta-min */
  };
  /* what each refusal names (the option and its value, or the fault) */
  static const char *const want[] = {
    "/nonexistent/model.yaml:0: (file): cannot read",
    "--model FILE is required",
    "--threads: '0' is not an integer in [1, 1024]",
    "--delta0: 'abc' is not a finite number",
    "--delta-min: '-1' is not a finite number > 0",
    "--vars: 'elbow'",
    "--vars: 'hip,hip' is not a list of hip, knee, ankle, spring, each once",
    "--muscle-solver: 'simplex'",
    "--checkpoint needs a value", /* the --out after it is an option, not its value */
    "unknown option '--bogus'",
    "--time needs a value",
    "20000 s at 100 Hz is 2e+06 samples",
    "--block pitch|velocity|joints is required",
    "--block: 'elbow'",
    "balance.enabled is false",
    "--screen needs complete polling",
    "--screen-delta: 'abc'",
    "--screen-delta: '-0.1'",
    "it needs --screen",
    "--restarts: '-1'",
    "--restarts: 'two'",
    "--start-joints needs --start FILE",
    "/nonexistent/start.yaml:0: (file): cannot read",
    "has no trajectory 'elbow'",
    "',,' names no trajectory",
    "--delta-min 0.1 must be > 0 and at most --delta0 0.01",
    "--delta-min 0.0625 (the --quick default) must be > 0 and at most --delta0 0.01",
  };
  _Static_assert(sizeof want / sizeof want[0] == sizeof cases / sizeof cases[0],
                 "one expected message per case");
  for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
    args a;
    a_init(&a);
    a_add(&a, drv);
    for (int i = 0; cases[c][i]; i++)
      a_add(&a, cases[c][i]);
    a_add(&a, "--out");
    a_add(&a, out);
    const int rc = run_argv(a.v, log);
    char *s = slurp(log, NULL);
    CHECK(rc == 2, "case %zu (%s %s ...): exit %d, expected 2", c, cases[c][0],
          cases[c][1] ? cases[c][1] : "", rc);
    CHECK(s && strstr(s, want[c]), "case %zu: message '%s', expected '%s'", c, s ? s : "",
          want[c]);
    free(s);
  }
  /* a run refused after its output directory was made (a checkpoint in a
     missing directory) leaves no directory behind */
  {
    char never[700], ck[700];
    snprintf(never, sizeof never, "%s/never", scratch);
    snprintf(ck, sizeof ck, "%s/missing/x.ckpt", scratch);
    args a;
    a_init(&a);
    a_add(&a, drv);
    const char *const v[] = {"optimise", "--model", m, "--checkpoint", ck, "--out", never, NULL};
    for (int i = 0; v[i]; i++)
      a_add(&a, v[i]);
    const int rc = run_argv(a.v, log);
    struct stat sb;
    char *msg = slurp(log, NULL);
    /* the refusal is the checkpoint's, which comes after the directory is made */
    CHECK(rc == 2 && stat(never, &sb) != 0 && msg && strstr(msg, "--checkpoint"),
          "a refused run: exit %d, its --out %s: %s", rc,
          stat(never, &sb) == 0 ? "left behind" : "not made", msg ? msg : "(no message)");
    free(msg);
  }
  /* an --out within its own limit whose optimised model's name (--out plus
     the model file's name) is not: refused before the search (the search ran,
     and then the model was not written) */
  {
    char lm[700], lo[1100];
    snprintf(lm, sizeof lm, "%s/normal_walker_with_a_rather_long_name.yaml", scratch);
    char *t = slurp(m, NULL);
    FILE *h = t ? fopen(lm, "w") : NULL;
    if (h) {
      fputs(t, h);
      fclose(h);
    }
    free(t);
    int n = snprintf(lo, sizeof lo, "%s/", scratch);
    for (; n < 995; n++)
      lo[n] = (n % 200) ? 'o' : '/';
    lo[n] = 0;
    args a;
    const char *v[] = {"optimise", "--model", lm, "--max-evals", "1", "--time", "1", "--out", lo,
                       NULL};
    a_command(&a, v);
    const int rc = run_argv(a.v, log);
    char *msg = slurp(log, NULL);
    CHECK(rc == 2 && msg && strstr(msg, "the optimised model: a name of") &&
              !strstr(msg, "evaluations"),
          "a too long optimised model name: exit %d, %s", rc, msg ? msg : "(none)");
    free(msg);
  }
  /* --out onto a regular file (the model file itself): exit 2, named */
  {
    args a;
    a_init(&a);
    a_add(&a, drv);
    const char *v[] = {"optimise", "--model", m, "--max-evals", "1", "--out", m, NULL};
    for (int i = 0; v[i]; i++)
      a_add(&a, v[i]);
    const int rc = run_argv(a.v, log);
    char *msg = slurp(log, NULL);
    CHECK(rc == 2 && msg && strstr(msg, "Not a directory"), "--out onto a file: exit %d, %s", rc,
          msg ? msg : "(none)");
    free(msg);
  }
  /* a checkpoint or log path that cannot be a file: refused before any
     evaluation (no log written), exit 2, with the option and the reason */
  {
    char missing[700], o2[700], fifo[700];
    snprintf(missing, sizeof missing, "%s/no/such/dir/search.ckpt", scratch);
    /* a FIFO of its own, not /dev/null: the code before this check renamed
       its checkpoint over whatever the path named */
    snprintf(fifo, sizeof fifo, "%s/fifo", scratch);
    remove(fifo);
    CHECK(mkfifo(fifo, 0600) == 0, "mkfifo %s: %s", fifo, strerror(errno));
    const char *const cs[][3] = {{"--checkpoint", scratch, "Is a directory"},
                                 {"--log", scratch, "Is a directory"},
                                 {"--checkpoint", missing, "No such file or directory"},
                                 {"--checkpoint", fifo, "not a regular file"},
                                 {"--log", fifo, "not a regular file"}};
    for (size_t c = 0; c < sizeof cs / sizeof cs[0]; c++) {
      snprintf(o2, sizeof o2, "%s/outcheck%zu", scratch, c);
      char lp[800];
      snprintf(lp, sizeof lp, "%s/search.log", o2);
      remove(lp); /* an earlier run's */
      args a;
      a_init(&a);
      a_add(&a, drv);
      const char *v[] = {"optimise", "--model", m, "--max-evals", "1", "--time", "1", "--out",
                         o2, cs[c][0], cs[c][1], NULL};
      for (int i = 0; v[i]; i++)
        a_add(&a, v[i]);
      const int rc = run_argv(a.v, log);
      char *msg = slurp(log, NULL);
      CHECK(rc == 2 && msg && strstr(msg, cs[c][0]) && strstr(msg, cs[c][2]),
            "%s %s: exit %d, %s", cs[c][0], cs[c][1], rc, msg ? msg : "(none)");
      free(msg);
      FILE *lf = fopen(lp, "r");
      CHECK(lf == NULL, "%s %s: the search started (%s written)", cs[c][0], cs[c][1], lp);
      if (lf)
        fclose(lf);
    }
  }
  /* outputs that are one file: the input model under --out, the log as the
     summary, the checkpoint as the optimised model; refused before any work */
  {
    char mdir2[700], mcopy[800], o3[700], lg[800], ck[800];
    snprintf(mdir2, sizeof mdir2, "%s/own_dir", scratch);
    snprintf(mcopy, sizeof mcopy, "%s/normal.yaml", mdir2);
    gu_mkdir(mdir2);
    size_t len = 0;
    char *text = slurp(m, &len);
    FILE *g = fopen(mcopy, "w");
    if (g && text)
      fwrite(text, 1, len, g);
    if (g)
      fclose(g);
    free(text);
    snprintf(o3, sizeof o3, "%s/collide", scratch);
    snprintf(lg, sizeof lg, "%s/summary.json", o3);
    snprintf(ck, sizeof ck, "%s/normal.yaml", o3);
    const char *const cs[][4] = {{mcopy, "--out", mdir2, "overwrite its input"},
                                 {m, "--log", lg, "same file as summary.json"},
                                 {m, "--checkpoint", ck, "same file as the optimised model"}};
    for (size_t c = 0; c < sizeof cs / sizeof cs[0]; c++) {
      args a;
      a_init(&a);
      a_add(&a, drv);
      const char *v[] = {"optimise", "--model", cs[c][0], "--max-evals", "1", "--time", "1",
                         "--out", o3, cs[c][1], cs[c][2], NULL};
      for (int i = 0; v[i]; i++)
        a_add(&a, v[i]);
      const int rc = run_argv(a.v, log);
      char *msg = slurp(log, NULL);
      CHECK(rc == 2 && msg && strstr(msg, cs[c][3]), "%s %s: exit %d, %s", cs[c][1], cs[c][2], rc,
            msg ? msg : "(none)");
      free(msg);
    }
    char *mt = slurp(mcopy, NULL);
    CHECK(mt && !strstr(mt, "# optimised"), "the input model was written over");
    free(mt);
  }
  /* --screen on a walker that does not settle: named, exit 2 */
  {
    char ns[700];
    if (edited_model("nosettle.yaml", "settle: 10.0", "settle: 00.0", ns, sizeof ns) == 0) {
      args a;
      a_init(&a);
      a_add(&a, drv);
      a_add(&a, "optimise");
      a_add(&a, "--model");
      a_add(&a, ns);
      a_add(&a, "--screen");
      a_add(&a, "--out");
      a_add(&a, out);
      const int rc = run_argv(a.v, log);
      char *msg = slurp(log, NULL);
      CHECK(rc == 2 && msg && strstr(msg, "does not settle"),
            "--screen without settling: exit %d, message %s", rc, msg ? msg : "(none)");
      free(msg);
    }
  }
  /* a model file with an error: the reader's message, exit 2 */
  char bad[700];
  snprintf(bad, sizeof bad, "%s/broken.yaml", scratch);
  FILE *f = fopen(bad, "w");
  CHECK(f != NULL, "%s: %s", bad, strerror(errno));
  if (!f)
    return;
  fprintf(f, "name: broken\nbodies:\n  - name: x\n    mass: -1\n");
  fclose(f);
  args a;
  a_init(&a);
  a_add(&a, drv);
  a_add(&a, "optimise");
  a_add(&a, "--model");
  a_add(&a, bad);
  CHECK(run_argv(a.v, log) == 2, "broken model: exit not 2");
}

/* The last history row of the hip search in d is the hip trajectory of the
 * written model m, bit for bit. */
static void hip_is_history(const char *d, const gm_model *m)
{
  char p[700];
  snprintf(p, sizeof p, "%s/history.csv", d);
  char *h = slurp(p, NULL);
  CHECK(h != NULL, "no history");
  if (!h)
    return;
  char *last = NULL;
  for (char *s = h; *s; s++)
    if (*s == '\n' && s[1])
      last = s + 1;
  double v[32];
  int nv = 0;
  for (char *s = last; s && *s && *s != '\n' && nv < 32;) {
    v[nv++] = strtod(s, &s);
    if (*s == ',')
      s++;
  }
  free(h);
  CHECK(nv == 5 + 11, "history row has %d fields", nv);
  const int t = gm_model_traj(m, "hip");
  CHECK(t >= 0 && m->traj[t].nharm == 5, "hip trajectory");
  if (nv == 16 && t >= 0) {
    CHECK(v[5] == m->traj[t].c0, "c0 %.17g vs %.17g", v[5], m->traj[t].c0);
    for (int k = 0; k < 5; k++) {
      CHECK(v[6 + k] == m->traj[t].a[k], "a%d", k + 1);
      CHECK(v[11 + k] == m->traj[t].b[k], "b%d", k + 1);
    }
  }
}

static void case_reader(void)
{
  char d[600];
  run_search("reader", 1, d, sizeof d);
  char p[700];
  snprintf(p, sizeof p, "%s/normal.yaml", d);
  static gm_model m, m0;
  char err[512];
  CHECK(gm_model_load(p, &m, err, sizeof err) == 0, "the written model does not load: %s", err);
  char p0[600];
  snprintf(p0, sizeof p0, "%s/normal.yaml", mdir);
  CHECK(gm_model_load(p0, &m0, err, sizeof err) == 0, "%s", err);
  char *txt = slurp(p, NULL);
  CHECK(txt && !strncmp(txt, "# Written by `gait optimise` from ", 34), "no header comment");
  free(txt);
  /* last history row = the model's hip coefficients */
  hip_is_history(d, &m);
  /* everything else unchanged */
  const int tk = gm_model_traj(&m, "knee");
  CHECK(m.traj[tk].c0 == m0.traj[tk].c0 && m.traj[tk].a[0] == m0.traj[tk].a[0], "knee changed");
  CHECK(!memcmp(&m.ctrl.kp, &m0.ctrl.kp, sizeof m.ctrl.kp), "gains changed");
}

/* The optimised model file for files of other layouts, made from normal.yaml:
 * its trajectories section indented 4 spaces a level and the hip's a list in
 * block style, one value a line with comments; then the same behind a UTF-8
 * byte-order mark with CRLF line ends and the hip's lists cut to 3 harmonics
 * (the search's 5 are written as a whole list).  Oracle: each written file
 * loads and holds the history's last point; the marked lines are the searched
 * ones, their comments replaced; CRLF stays CRLF on every line. */
static void layout_variant(const char *name, int bom_crlf_three)
{
  char m[512], alt[700];
  snprintf(m, sizeof m, "%s/normal.yaml", mdir);
  snprintf(alt, sizeof alt, "%s/%s.yaml", scratch, name);
  char *txt = slurp(m, NULL);
  CHECK(txt != NULL, "%s: cannot read", m);
  if (!txt)
    return;
  FILE *g = fopen(alt, "w");
  CHECK(g != NULL, "%s: cannot write", alt);
  if (!g) {
    free(txt);
    return;
  }
  const char *eol = bom_crlf_three ? "\r\n" : "\n";
  const int nkeep = bom_crlf_three ? 3 : 5;
  if (bom_crlf_three)
    fputs("\xEF\xBB\xBF", g);
  int in_traj = 0, in_hip = 0, blocked = 0;
  for (char *line = txt; *line;) {
    char *nl = strchr(line, '\n');
    const size_t len = nl ? (size_t)(nl - line) : strlen(line);
    size_t ind = 0;
    while (ind < len && line[ind] == ' ')
      ind++;
    if (ind == 0 && len > 0 && line[0] != '#')
      in_traj = !strncmp(line, "trajectories:", 13);
    if (in_traj && ind > 0 && ind < len && line[ind] != '#') {
      in_hip = in_hip ? ind > 4 : !strncmp(line + ind, "hip:", 4);
      const int is_a = !strncmp(line + ind, "a: [", 4), is_b = !strncmp(line + ind, "b: [", 4);
      if (in_hip && (is_a || is_b)) {
        /* a: [v1, ..., v5] -> a: then one "- v" line per value; b: the first
           nkeep values, flow style */
        if (is_a)
          fprintf(g, "%*sa:   # the hip's sines%s", (int)(2 * ind), "", eol);
        else
          fprintf(g, "%*sb: [", (int)(2 * ind), "");
        int k = 0;
        for (char *q = line + ind + 4; q < line + len && *q != ']' && k < nkeep; k++) {
          char *e = q;
          while (e < line + len && *e != ',' && *e != ']')
            e++;
          while (*q == ' ')
            q++;
          if (is_a)
            fprintf(g, "%*s- %.*s   # one-value%s", (int)(2 * ind + 2), "", (int)(e - q), q,
                    eol);
          else
            fprintf(g, "%s%.*s", k ? ", " : "", (int)(e - q), q);
          q = *e == ',' ? e + 1 : e;
        }
        if (is_b)
          fprintf(g, "]%s", eol);
        blocked += is_a;
      } else {
        fprintf(g, "%*s%.*s%s", (int)(2 * ind), "", (int)(len - ind), line + ind, eol);
      }
    } else {
      fprintf(g, "%.*s%s", (int)len, line, eol);
    }
    line = nl ? nl + 1 : line + len;
  }
  free(txt);
  CHECK(fclose(g) == 0 && blocked == 1, "%s: not written as intended", alt);
  char d[600], out[700];
  snprintf(d, sizeof d, "%s/%s", scratch, name);
  args a;
  const char *v[] = {"optimise", "--model", alt, "--time", "1", "--vars", "hip", "--delta-min",
                     "0.0625", "--max-evals", "67", "--threads", "1", "--out", d, NULL};
  a_command(&a, v);
  snprintf(out, sizeof out, "%s.out", d);
  CHECK(run_argv(a.v, out) == 0, "the search of %s: exit not 0 (see %s)", alt, out);
  char p[700];
  snprintf(p, sizeof p, "%s/%s.yaml", d, name);
  static gm_model wm;
  char err[512] = "";
  CHECK(gm_model_load(p, &wm, err, sizeof err) == 0, "%s does not load: %s", p, err);
  hip_is_history(d, &wm);
  size_t wl = 0;
  char *w = slurp(p, &wl);
  int marks = 0, ones = 0, lf = 0, crlf = 0;
  for (const char *q = w; q && (q = strstr(q, "   # optimised")); q++)
    marks++;
  for (const char *q = w; q && (q = strstr(q, "# one-value")); q++)
    ones++;
  for (size_t i = 0; w && i < wl; i++)
    if (w[i] == '\n') {
      lf++;
      crlf += i > 0 && w[i - 1] == '\r';
    }
  /* c0, b and the five a lines (their comments replaced); or c0, a (one line
     now) and b */
  const int want = bom_crlf_three ? 3 : 7;
  CHECK(marks == want && ones == 0,
        "%s: %d lines marked, %d own comments left (%d, 0 expected)", p, marks, ones, want);
  CHECK(lf > 200 && crlf == (bom_crlf_three ? lf : 0), "%s: %d of %d lines end in CRLF", p, crlf,
        lf);
  free(w);
}

static void case_layout(void)
{
  layout_variant("layout", 0);
  layout_variant("layout_bom_crlf_3", 1);
}

/* The number after "key": in a summary.json (NaN when absent). */
static double json_num(const char *s, const char *key)
{
  char k[64];
  snprintf(k, sizeof k, "\"%s\": ", key);
  const char *q = s ? strstr(s, k) : NULL;
  return q ? strtod(q + strlen(k), NULL) : NAN;
}

static void case_restarts(void)
{
  char d[2][600];
  char *sum[2], *logs[2];
  size_t loglen[2];
  for (int k = 0; k < 2; k++) {
    snprintf(d[k], sizeof d[k], "%s/%s", scratch, k ? "restarted" : "plain");
    char m[512];
    snprintf(m, sizeof m, "%s/normal.yaml", mdir);
    args a;
    a_init(&a);
    a_add(&a, drv);
    const char *v[] = {"optimise", "--model", m, "--time", "1", "--vars", "hip", "--delta0",
                       "0.125", "--delta-min", "0.0625", "--out", d[k], NULL};
    for (int i = 0; v[i]; i++)
      a_add(&a, v[i]);
    if (k) {
      a_add(&a, "--restarts");
      a_add(&a, "1");
    }
    char out[1300], p[1300];
    snprintf(out, sizeof out, "%s.out", d[k]);
    CHECK(run_argv(a.v, out) == 0, "%s: exit not 0 (see %s)", d[k], out);
    snprintf(p, sizeof p, "%s/summary.json", d[k]);
    sum[k] = slurp(p, NULL);
    snprintf(p, sizeof p, "%s/search.log", d[k]);
    logs[k] = slurp(p, &loglen[k]);
  }
  CHECK(sum[0] && sum[1] && logs[0] && logs[1], "missing summary or log");
  if (sum[0] && sum[1] && logs[0] && logs[1]) {
    const long acc0 = json_long(sum[0], "accepted"), acc1 = json_long(sum[1], "accepted");
    const long polls0 = json_long(sum[0], "polls"), polls1 = json_long(sum[1], "polls");
    const long r0 = json_long(sum[0], "restarts"), r1 = json_long(sum[1], "restarts");
    /* run without --threads: every processor online (no mpirun here), as the
       summary line on stdout says */
    const long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    char want[64], outp[1300];
    snprintf(want, sizeof want, " s, %ld threads)", ncpu >= 1 && ncpu <= 1024 ? ncpu : 1);
    snprintf(outp, sizeof outp, "%s.out", d[0]);
    char *o = slurp(outp, NULL);
    CHECK(o && strstr(o, want), "%s: no '%s' (processors online %ld)", outp, want, ncpu);
    free(o);
    CHECK(json_long(sum[0], "restarts_max") == 0 && r0 == 0 &&
              json_long(sum[1], "restarts_max") == 1,
          "summary: restarts_max / restarts not as asked (%ld)", r0);
    CHECK(acc0 > 0 && r1 == 1, "%ld accepted in the first cycle, %ld restarts (expected 1: the "
                               "first cycle moved)", acc0, r1);
    CHECK(loglen[0] <= loglen[1] && !memcmp(logs[0], logs[1], loglen[0]),
          "the first cycle's log is not the search without restarts");
    if (acc1 == acc0)
      CHECK(polls1 == polls0 + 2, "a restart cycle without a move took %ld polls, expected 2 "
                                  "(one per step)", polls1 - polls0);
    else
      CHECK(acc1 > acc0 && loglen[1] > loglen[0], "moves not logged (%ld / %ld accepted)", acc1,
            acc0);
    const char *f0 = strstr(sum[0], "\"final\": {"), *f1 = strstr(sum[1], "\"final\": {");
    const double v0 = json_num(f0, "f"), v1 = json_num(f1, "f");
    CHECK(f0 && f1 && v1 <= v0, "restarted answer %.17g worse than %.17g", v1, v0);
    char p[1300];
    snprintf(p, sizeof p, "%s/normal.yaml", d[1]);
    char *hdr = slurp(p, NULL);
    CHECK(hdr && strstr(hdr, "(1 of 1 restarts)"), "%s: the header does not give the restarts",
          p);
    free(hdr);
    snprintf(p, sizeof p, "%s/normal.yaml", d[0]);
    hdr = slurp(p, NULL);
    CHECK(hdr && strstr(hdr, "# Objective phi") && !strstr(hdr, "restarts)"),
          "%s: a search without restarts mentions them in its header", p);
    free(hdr);
  }
  for (int k = 0; k < 2; k++) {
    free(sum[k]);
    free(logs[k]);
  }
}

/* SIGINT mid-search: the search stops after its current poll, exits 130 and
 * says how to continue; --resume then ends as an uninterrupted run.  The
 * walker here does not settle (simulation.settle 0), so a poll is short and
 * the search long enough (about 600 evaluations) to be interrupted. */
static void case_interrupt(void)
{
  char ns[700];
  if (edited_model("nosettle.yaml", "settle: 10.0", "settle: 00.0", ns, sizeof ns))
    return;
  char dir[2][700];
  args a[2];
  for (int k = 0; k < 2; k++) {
    snprintf(dir[k], sizeof dir[k], "%s/%s", scratch, k ? "intr" : "intr_ref");
    a_init(&a[k]);
    a_add(&a[k], drv);
    const char *v[] = {"optimise", "--model", ns, "--time", "1", "--vars", "hip", "--delta-min",
                       "0.0039", "--threads", "1", "--out", dir[k], NULL};
    for (int i = 0; v[i]; i++)
      a_add(&a[k], v[i]);
  }
  char out[800];
  snprintf(out, sizeof out, "%s.out", dir[0]);
  CHECK(run_argv(a[0].v, out) == 0, "reference run: exit not 0 (see %s)", out);
  char ck[800], sp[800];
  snprintf(ck, sizeof ck, "%s/search.ckpt", dir[1]);
  snprintf(sp, sizeof sp, "%s/summary.json", dir[1]);
  unlink(ck);
  unlink(sp); /* of an earlier run of this test */
  snprintf(out, sizeof out, "%s.out", dir[1]);
  fflush(stdout);
  fflush(stderr);
  pid_t pid = fork();
  if (pid == 0) {
    FILE *f = freopen(out, "w", stdout);
    (void)f;
    dup2(fileno(stdout), 2);
    /* as a foreground run gets Ctrl-C: a harness started in the background
       (cmd &) hands its children SIGINT ignored, which the run respects */
    signal(SIGINT, SIG_DFL);
    execv(a[1].v[0], a[1].v);
    _exit(127);
  }
  /* SIGINT once the checkpoint holds a completed poll */
  int sent = 0, st = 0;
  for (int k = 0; k < 20000 && !sent; k++) {
    char *s = slurp(ck, NULL);
    if (s && strstr(s, "\npoll ") && !strstr(s, "\npoll 0\n")) {
      kill(pid, SIGINT);
      sent = 1;
    }
    free(s);
    if (!sent && waitpid(pid, &st, WNOHANG) == pid) {
      pid = -1;
      break;
    }
    struct timespec ts = {0, 1000000};
    nanosleep(&ts, NULL);
  }
  if (pid > 0)
    waitpid(pid, &st, 0);
  CHECK(sent, "the run finished before it could be interrupted");
  CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 128 + SIGINT, "interrupted run: exit %d, expected %d",
        WIFEXITED(st) ? WEXITSTATUS(st) : -1, 128 + SIGINT);
  char *msg = slurp(out, NULL);
  CHECK(msg && strstr(msg, "interrupted after poll") && strstr(msg, "--resume") &&
            strstr(msg, ck),
        "interrupted run: no message naming the checkpoint and --resume (%s)",
        msg ? msg : "(none)");
  /* and one at once, when the signal came (a launcher's SIGKILL may follow) */
  const char *now = msg ? strstr(msg, "interrupted: stopping after the current poll") : NULL;
  CHECK(now && now < strstr(msg, "interrupted after poll") && strstr(now, ck),
        "interrupted run: no message at the signal naming the checkpoint (%s)",
        msg ? msg : "(none)");
  free(msg);
  CHECK(access(sp, F_OK) != 0, "an interrupted run wrote %s", sp);
  a_add(&a[1], "--resume");
  CHECK(run_argv(a[1].v, out) == 0, "resume: exit not 0 (see %s)", out);
  CHECK(same_file(dir[0], dir[1], "search.log"), "resumed log differs");
  CHECK(same_file(dir[0], dir[1], "history.csv"), "resumed history differs");
  CHECK(same_file(dir[0], dir[1], "nosettle.yaml"), "resumed model differs");
  CHECK(same_file(dir[0], dir[1], "search.ckpt"), "resumed checkpoint differs");
}

/* --start FILE: the search starts from FILE's coefficients.  Oracle: the
 * start evaluation equals, bit for bit, that of a search of FILE itself (the
 * same coefficients, the same objective); the summary and the header say
 * where it started; a start file without a trajectory the model has is
 * refused unless --start-joints leaves it out. */
static void case_start(void)
{
  char m[512], alt[700];
  snprintf(m, sizeof m, "%s/normal.yaml", mdir);
  /* the hip's c0, the first c0 of the file (its trajectories' order) */
  /* in a directory whose name has a quote, a backslash, a tab and a newline:
     summary.json must still be JSON and name the file exactly */
  char odd[700];
  snprintf(odd, sizeof odd, "%s/we\"ird\\dir\tnew\nline\rcr", scratch);
  CHECK(mkdir(odd, 0777) == 0 || errno == EEXIST, "%s: %s", odd, strerror(errno));
  if (edited_model("we\"ird\\dir\tnew\nline\rcr/hip_moved.yaml", "c0: -0.101071", "c0: -0.131071",
                   alt, sizeof alt))
    return;
  char d[2][700], *sum[2];
  /* paths: scratch (< 600) plus a short name */
  for (int k = 0; k < 2; k++) {
    snprintf(d[k], sizeof d[k], "%s/%s", scratch, k ? "of_file" : "started");
    args a;
    a_init(&a);
    a_add(&a, drv);
    const char *v[] = {"optimise", "--model", k ? alt : m, "--time", "1", "--vars", "hip",
                       "--max-evals", "1", "--threads", "1", "--out", d[k], NULL};
    for (int i = 0; v[i]; i++)
      a_add(&a, v[i]);
    if (!k) {
      a_add(&a, "--start");
      a_add(&a, alt);
      a_add(&a, "--start-joints");
      a_add(&a, "hip");
    }
    char out[1600], p[1600];
    snprintf(out, sizeof out, "%s.out", d[k]);
    CHECK(run_argv(a.v, out) == 0, "%s: exit not 0 (see %s)", d[k], out);
    snprintf(p, sizeof p, "%s/summary.json", d[k]);
    sum[k] = slurp(p, NULL);
  }
  CHECK(sum[0] && sum[1], "missing summaries");
  if (sum[0] && sum[1]) {
    const char *s0 = strstr(sum[0], "\"start\": {"), *s1 = strstr(sum[1], "\"start\": {");
    const double f0 = json_num(s0, "f"), f1 = json_num(s1, "f");
    CHECK(s0 && s1 && memcmp(&f0, &f1, sizeof f0) == 0,
          "the --start search's start %.17g is not the start file's own %.17g", f0, f1);
    const char *hc = strstr(sum[0], "\"name\": \"hip.c0\", ");
    CHECK(hc && json_num(hc, "start") == strtod("-0.131071", NULL),
          "summary: hip.c0 does not start at the start file's -0.131071 (%.17g)",
          hc ? json_num(hc, "start") : NAN);
    char want[1600], got[1600] = "";
    snprintf(want, sizeof want, "started from %s (hip)", alt);
    CHECK(tj_valid(sum[0]) && tj_valid(sum[1]), "summary.json is not JSON");
    CHECK(tj_string(sum[0], "started_from", got, sizeof got) == 0 && !strcmp(got, want),
          "summary: started_from '%s', not '%s'", got, want);
    CHECK(tj_string(sum[1], "model", got, sizeof got) == 0 && !strcmp(got, alt),
          "summary: model '%s', not '%s'", got, alt);
    CHECK(!strstr(sum[1], "started_from"), "a search without --start says it was started");
  }
  free(sum[0]);
  free(sum[1]);
  char p[1600];
  snprintf(p, sizeof p, "%s/normal.yaml", d[0]);
  char *hdr = slurp(p, NULL);
  CHECK(hdr && strstr(hdr, "started from") && strstr(hdr, "hip_moved.yaml (hip)"),
        "%s: the header does not say where the search started", p);
  free(hdr);
  /* the header names a path with line breaks in it: still a model file */
  {
    static gm_model wm;
    char err[512] = "";
    CHECK(gm_model_load(p, &wm, err, sizeof err) == 0, "the written model does not load: %s",
          err);
  }
  /* a search of the knee started from FILE's hip: the written model carries
     the hip the runs used, marked as taken from the start file, so that it
     reproduces the answer */
  {
    char ds[1200], out[1300];
    snprintf(ds, sizeof ds, "%s/start_knee", scratch);
    args a;
    const char *v[] = {"optimise", "--model", m, "--time", "1", "--vars", "knee", "--max-evals",
                       "1", "--threads", "1", "--start", alt, "--start-joints", "hip", "--out",
                       ds, NULL};
    a_command(&a, v);
    snprintf(out, sizeof out, "%s.out", ds);
    CHECK(run_argv(a.v, out) == 0, "%s: exit not 0 (see %s)", ds, out);
    snprintf(p, sizeof p, "%s/normal.yaml", ds);
    static gm_model wk;
    char err[512] = "";
    CHECK(gm_model_load(p, &wk, err, sizeof err) == 0, "%s does not load: %s", p, err);
    const int th = gm_model_traj(&wk, "hip");
    CHECK(th >= 0 && wk.traj[th].c0 == strtod("-0.131071", NULL),
          "%s: hip c0 %.17g, not the start file's -0.131071", p, th >= 0 ? wk.traj[th].c0 : NAN);
    char *w = slurp(p, NULL);
    CHECK(w && strstr(w, "c0: -0.131071   # from the start file") &&
              strstr(w, "'# from the start file' the others taken from --start"),
          "%s: the start file's hip is not marked as such", p);
    free(w);
  }
  /* the flexible ankle walker's file has no ankle trajectory: refused for
     the normal walker's three unless --start-joints leaves it out */
  char fl[512], log[1600];
  snprintf(fl, sizeof fl, "%s/flexible-ankle.yaml", mdir);
  snprintf(log, sizeof log, "%s/start_refused.out", scratch);
  args a;
  a_init(&a);
  a_add(&a, drv);
  const char *v[] = {"optimise", "--model", m, "--start", fl, "--max-evals", "1", "--out",
                     d[0], NULL};
  for (int i = 0; v[i]; i++)
    a_add(&a, v[i]);
  const int rc = run_argv(a.v, log);
  char *msg = slurp(log, NULL);
  CHECK(rc == 2 && msg && strstr(msg, "no trajectory 'ankle'") && strstr(msg, "--start-joints"),
        "--start without the model's ankle: exit %d, %s", rc, msg ? msg : "(none)");
  free(msg);
}

static void case_tune(void)
{
  char m[512], out[600], log[700];
  snprintf(m, sizeof m, "%s/normal.yaml", mdir);
  snprintf(out, sizeof out, "%s/tune", scratch);
  snprintf(log, sizeof log, "%s/tune.out", scratch);
  args a;
  a_init(&a);
  a_add(&a, drv);
  const char *v[] = {"tune-gains", "--model", m, "--block", "joints", "--time", "1",
                     "--max-evals", "13", "--delta-min", "0.125", "--out", out, NULL};
  for (int i = 0; v[i]; i++)
    a_add(&a, v[i]);
  const int rc = run_argv(a.v, log);
  CHECK(rc == 0, "tune-gains: exit %d (see %s)", rc, log);
  char p[700];
  snprintf(p, sizeof p, "%s/normal.yaml", out);
  static gm_model mm;
  char err[512];
  CHECK(gm_model_load(p, &mm, err, sizeof err) == 0, "tuned model does not load: %s", err);
  snprintf(p, sizeof p, "%s/summary.json", out);
  char *s = slurp(p, NULL);
  /* the default: ordinary polling, every evaluation a proper one */
  CHECK(s && strstr(s, "\"objective\": \"joints\"") && strstr(s, "\"evals\": 13") &&
            strstr(s, "\"screened\": false") && strstr(s, "\"screens\": 0") &&
            strstr(s, "\"fallbacks\": 0"),
        "tune summary");
  free(s);
  /* --balance-on: the written model has the loops on, its line saying why */
  snprintf(out, sizeof out, "%s/tune_pitch", scratch);
  const char *vb[] = {"tune-gains", "--model", m, "--block", "pitch", "--balance-on", "--time",
                      "0.5", "--max-evals", "1", "--threads", "1", "--out", out, NULL};
  a_command(&a, vb);
  CHECK(run_argv(a.v, log) == 0, "tune-gains --balance-on: exit not 0 (see %s)", log);
  snprintf(p, sizeof p, "%s/normal.yaml", out);
  CHECK(gm_model_load(p, &mm, err, sizeof err) == 0 && mm.ctrl.enabled,
        "tune-gains --balance-on: the written model does not have the loops on");
  s = slurp(p, NULL);
  CHECK(s && strstr(s, "enabled: true   # --balance-on") && !strstr(s, "# from the start file"),
        "tune-gains --balance-on: the enabled line is not marked as its");
  free(s);
}

static void case_penalty(void)
{
  static gm_model m;
  char p[600], err[512];
  snprintf(p, sizeof p, "%s/sach.yaml", mdir);
  CHECK(gm_model_load(p, &m, err, sizeof err) == 0, "%s", err);
  /* A walker that certainly falls early, whatever the shipped controller
     achieves: joint gains at a tenth, so the legs fold under the body. */
  m.ctrl.gain_scale *= 0.1;
  for (int i = 0; i < 3; i++)
    m.ctrl.kp_stance[i] *= 0.1, m.ctrl.kd_stance[i] *= 0.1;
  static gobj_problem P, P2;
  gobj_def d = gobj_default_def();
  d.t_end = 2.5;
  CHECK(gobj_problem_init(&P, &m, &d, err, sizeof err) == 0, "%s", err);
  d.t_end = 3.0;
  CHECK(gobj_problem_init(&P2, &m, &d, err, sizeof err) == 0, "%s", err);
  gobj_ctx *c = gobj_ctx_new(&P), *c2 = gobj_ctx_new(&P2);
  gobj_eval e, e2;
  gobj_evaluate(&P, c, P.x0, MS_EXACT, &e);
  gobj_evaluate(&P2, c2, P2.x0, MS_EXACT, &e2);
  fprintf(stderr, "sach 2.5 s: %s, t_final %.3f, f %.6g, P_stab %.3f\n",
          rt_sim_status_str(e.sim_status), e.t_final, e.f, e.p_stab);
  CHECK(e.sim_status != RT_SIM_DONE, "the weakened sach walker was expected to fall within 2.5 s");
  CHECK(e.status == OPT_EVAL_PENALISED, "a fall is a penalised value");
  /* it falls while settling: earlier than any fall in the recorded run */
  CHECK(e.settle_fell && e.settle_t > 0 && e.settle_t < m.sim.settle, "a fall while settling "
        "expected (settle_fell %d at %.3f of %.1f s)", e.settle_fell, e.settle_t, m.sim.settle);
  CHECK(fabs(e.p_stab - (2.5 + m.sim.settle - e.settle_t)) < 1e-12,
        "P_stab = t_end + the settling not reached: %.6f", e.p_stab);
  CHECK(strstr(e.message, "while settling"), "message '%s'", e.message);
  /* a walker weaker still falls sooner, and ranks worse (every settling fall was
     t_end alike before) */
  {
    static gm_model w;
    w = m;
    w.ctrl.gain_scale *= 0.5;
    static gobj_problem Pw;
    d.t_end = 2.5;
    CHECK(gobj_problem_init(&Pw, &w, &d, err, sizeof err) == 0, "%s", err);
    gobj_ctx *cw = gobj_ctx_new(&Pw);
    gobj_eval ew;
    gobj_evaluate(&Pw, cw, Pw.x0, MS_EXACT, &ew);
    CHECK(ew.settle_fell && ew.settle_t < e.settle_t && ew.f > e.f,
          "weaker: fell at %.3f (%d), f %g; weak: %.3f, f %g", ew.settle_t, ew.settle_fell,
          ew.f, e.settle_t, e.f);
    gobj_ctx_free(cw);
  }
  CHECK(e.f >= GOBJ_W_STAB * e.p_stab && isfinite(e.f), "f >= 10000 P_stab");
  CHECK(e2.f > e.f, "a longer time after the fall ranks worse (%g vs %g)", e2.f, e.f);
  /* outside the joint range: worse than any simulated run, not simulated */
  double x[GOBJ_MAXVAR];
  memcpy(x, P.x0, sizeof x);
  x[0] = P.hi[0]; /* hip c0 at its bound: the swing peaks leave the range */
  x[1] = P.hi[1];
  gobj_eval er;
  gobj_evaluate(&P, c, x, MS_EXACT, &er);
  CHECK(er.range_excess > 0 && er.status == OPT_EVAL_PENALISED, "range excess not detected");
  CHECK(er.f > GOBJ_W_STAB * P.def.t_end + 6 * GOBJ_W_VERDICT + GOBJ_W_MUSCLE,
        "range penalty %g not above every simulated value", er.f);
  /* the value depends on x only: again after other evaluations */
  gobj_eval e3;
  x[0] = P.x0[0] + 0.05;
  x[1] = P.x0[1];
  gobj_evaluate(&P, c, x, MS_EXACT, &e3);
  gobj_evaluate(&P, c, P.x0, MS_EXACT, &e3);
  CHECK(!memcmp(&e3.f, &e.f, sizeof e.f), "re-evaluation differs: %.17g vs %.17g", e3.f, e.f);
  gobj_ctx_free(c);
  gobj_ctx_free(c2);
  /* the normal walker survives 1 s: no stability penalty, muscles solved */
  snprintf(p, sizeof p, "%s/normal.yaml", mdir);
  CHECK(gm_model_load(p, &m, err, sizeof err) == 0, "%s", err);
  d.t_end = 1.0;
  CHECK(gobj_problem_init(&P, &m, &d, err, sizeof err) == 0, "%s", err);
  CHECK(P.n == 33, "normal walker: %d variables, expected 33", P.n);
  c = gobj_ctx_new(&P);
  gobj_evaluate(&P, c, P.x0, MS_EXACT, &e);
  CHECK(e.sim_status == RT_SIM_DONE && e.p_stab == 0, "normal 1 s");
  CHECK(e.muscle_bad == 0 && e.muscle_samples > 100, "muscles");
  CHECK(fabs(e.J - e.fatigue / e.distance) <= 1e-12 * e.J, "Phi = fatigue / distance");
  /* screening (gobj_evaluate_from): the recorded run from the state the
     settling run reached is the full evaluation's recorded run, bit for bit;
     the state is really used (another start, another value); a walker that
     does not settle offers no state */
  double y[RT_SIM_MAXY];
  const int ny = gobj_ctx_start(c, y, RT_SIM_MAXY);
  CHECK(ny > 0 && m.sim.settle > 0, "no settled state after a full evaluation (ny %d)", ny);
  gobj_eval es;
  gobj_evaluate_from(&P, c, P.x0, MS_EXACT, y, &es);
  CHECK(!memcmp(&es.f, &e.f, sizeof e.f), "screened from its own settled state: %.17g, full "
        "%.17g", es.f, e.f);
  y[ny / 2] += 0.05; /* a joint velocity (q, then qd, then the controller) */
  gobj_evaluate_from(&P, c, P.x0, MS_EXACT, y, &es);
  CHECK(es.f != e.f && isfinite(es.f), "another start state gives the same value %.17g", es.f);
  opt_problem op = gobj_opt_problem(&P);
  CHECK(op.center_size == RT_SIM_MAXY, "a settling walker offers its state (center_size %d)",
        op.center_size);
  gobj_evaluate(&P, c, P.x0, MS_IPOPT, &e2);
  fprintf(stderr, "normal 1 s: Phi exact %.17g, ipopt %.17g\n", e.J, e2.J);
  CHECK(fabs(e2.J - e.J) <= 1e-6 * e.J, "the two muscle solvers disagree on Phi");
  gobj_ctx_free(c);
  m.sim.settle = 0.0;
  CHECK(gobj_problem_init(&P2, &m, &d, err, sizeof err) == 0, "%s", err);
  op = gobj_opt_problem(&P2);
  CHECK(op.center_size == 0, "a walker that does not settle offers a state (%d)",
        op.center_size);
  /* The walking term is zero exactly when the verdict passes, for a run that
     reaches t_end (docs/optimise.md; a fall is P_stab's): every such
     evaluation above, and each shipped walker's
     start at the --quick run length (3 s) and the default (10 s), which walk,
     so that f is Phi itself.  A 1 s run has no complete stride of a foot:
     it fails the verdict, with the term at least that check's 1. */
  const gobj_eval *const seen[] = {&e, &e2, &e3, &er, &es};
  for (size_t k = 0; k < sizeof seen / sizeof seen[0]; k++)
    if (seen[k]->range_excess == 0 && seen[k]->sim_status == RT_SIM_DONE)
      CHECK(seen[k]->walks == (seen[k]->verdict_excess == 0), "evaluation %zu: walks %d, "
            "verdict excess %g", k, seen[k]->walks, seen[k]->verdict_excess);
  CHECK(!e.walks && e.verdict_excess >= 1.0, "normal 1 s: walks %d, verdict excess %g",
        e.walks, e.verdict_excess);
  static const char *const walker[] = {"normal", "flexible-ankle", "sach"};
  static const double len[] = {3.0, 10.0};
  for (int w = 0; w < 3; w++) {
    snprintf(p, sizeof p, "%s/%s.yaml", mdir, walker[w]);
    CHECK(gm_model_load(p, &m, err, sizeof err) == 0, "%s", err);
    for (int k = 0; k < 2; k++) {
      d.t_end = len[k];
      CHECK(gobj_problem_init(&P, &m, &d, err, sizeof err) == 0, "%s", err);
      c = gobj_ctx_new(&P);
      gobj_evaluate(&P, c, P.x0, MS_EXACT, &e);
      gobj_ctx_free(c);
      fprintf(stderr, "%s %.0f s: walks %d, verdict excess %g, f %.10g, Phi %.10g\n",
              walker[w], len[k], e.walks, e.verdict_excess, e.f, e.J);
      CHECK(e.walks && e.status == OPT_EVAL_OK && e.verdict_excess == 0 && e.f == e.J,
            "%s start, %.0f s runs: walks %d, verdict excess %g, f %.10g, Phi %.10g", walker[w],
            len[k], e.walks, e.verdict_excess, e.f, e.J);
    }
  }
}

int main(int argc, char **argv)
{
  if (argc < 5) {
    fprintf(stderr, "usage: test_gait_opt CASE DRIVER MODELS_DIR SCRATCH [MPIEXEC ...]\n");
    return 2;
  }
  drv = argv[2];
  mdir = argv[3];
  scratch = argv[4];
  {
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s", scratch);
    for (char *q = tmp + 1; *q; q++)
      if (*q == '/') {
        *q = 0;
        mkdir(tmp, 0777);
        *q = '/';
      }
    mkdir(tmp, 0777);
  }
  const char *c = argv[1];
  if (!strcmp(c, "penalty"))
    case_penalty();
  else if (!strcmp(c, "threads"))
    case_threads();
  else if (!strcmp(c, "mpi"))
    case_mpi(argc, argv);
  else if (!strcmp(c, "layout"))
    case_layout();
  else if (!strcmp(c, "resume"))
    case_resume();
  else if (!strcmp(c, "badinput"))
    case_badinput();
  else if (!strcmp(c, "reader"))
    case_reader();
  else if (!strcmp(c, "tune"))
    case_tune();
  else if (!strcmp(c, "restarts"))
    case_restarts();
  else if (!strcmp(c, "interrupt"))
    case_interrupt();
  else if (!strcmp(c, "start"))
    case_start();
  else {
    fprintf(stderr, "unknown case %s\n", c);
    return 2;
  }
  if (failures)
    fprintf(stderr, "%d check(s) failed\n", failures);
  return failures ? 1 : 0;
}
