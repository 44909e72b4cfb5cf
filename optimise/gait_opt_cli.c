/* gait_opt_cli.c — `gait optimise` / `gait tune-gains` (gait_opt_cli.h). */
#include "gait_opt_cli.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gait_obj.h"
#include "rt_musc.h"
#include "gu_progress.h"
#include "gu_util.h"

#define EXIT_OK 0
#define EXIT_FAIL 1
#define EXIT_USAGE 2

static void usage(int tune, FILE *f)
{
  const char *cmd = tune ? "gait tune-gains" : "gait optimise";
  if (tune)
    fprintf(f,
            "usage: gait tune-gains --model FILE --block pitch|velocity|joints [options]\n\n"
            "Controller gain tuning by pattern search (thesis 6.3.2):\n"
            "  pitch     kp_pitch, ki_pitch:  int (theta1_mea - theta1_des)^2 dt + 10000 P_stab (Eq. 6.5)\n"
            "  velocity  kp_vel, ki_vel:      int (V_mea - V_des)^2 dt + 10000 P_stab (Eq. 6.7)\n"
            "  joints    kp, kd of each joint: int sum (q_des - q)^2 dt + 10000 P_stab\n"
            "each plus the walking-verdict penalty (docs/optimise.md).\n\n"
            "  --block B           pitch | velocity | joints (required)\n"
            "  --balance-on        switch the balance loops on (required for pitch and\n"
            "                      velocity when the model has them off; the written\n"
            "                      model then has controller.balance.enabled: true)\n");
  else
    fprintf(f,
            "usage: gait optimise --model FILE [options]\n\n"
            "Gait optimisation by pattern search (thesis 3.2): minimises\n"
            "Phi = fatigue / distance over the trajectories' Fourier coefficients (C0,\n"
            "A1..A5, B1..B5 per joint; both legs share them) and, for a passive ankle,\n"
            "its stiffness, damping and rest angle, with the penalties of\n"
            "docs/optimise.md (falls: 10000 P_stab; walking verdict; muscles).\n\n"
            "  --vars LIST         hip,knee,ankle,spring (default: all the model has)\n"
            "  --muscle-solver S   exact (default) | ipopt; the answer is re-evaluated\n"
            "                      with the other one (certificate)\n"
            "  --start FILE        start from FILE's trajectory coefficients (e.g. another\n"
            "                      walker's optimised model file) instead of the model's\n"
            "  --start-joints LIST the trajectories taken from FILE (default: all the\n"
            "                      model has), e.g. hip,knee\n");
  fprintf(f,
          "  --model FILE        model file (required)\n"
          "  --out DIR           output directory (default %s-<model>)\n"
          "  --time T            simulated seconds per evaluation (default 10, quick 3)\n"
          "  --quick             coarse search: delta-min 0.0625, 3 s runs\n"
          "  --threads N         evaluation threads per process (default: the processors\n"
          "                      online; 1 per rank under mpirun; the answer does not\n"
          "                      depend on it)\n"
          "  --checkpoint FILE   rewritten atomically after every poll (default\n"
          "                      DIR/search.ckpt)\n"
          "  --resume            continue from the checkpoint when it exists (a killed\n"
          "                      run loses at most one poll; without --resume a run\n"
          "                      starts afresh)\n"
          "  --log FILE          accepted points (default DIR/search.log)\n"
          "  --delta0 D          initial step (default 0.25), in each variable's scale:\n"
          "                      rad for angles, x 100 N m/rad for an ankle's k, and for\n"
          "                      tune-gains a fraction of each gain's start value\n"
          "  --delta-min D       final step, in the same scale (default 0.0025)\n"
          "  --max-evals N       evaluation budget (default none)\n"
          "  --poll-batch K      opportunistic polling in chunks of K (default 0: complete)\n"
          "  --screen            screened polling for a model that settles (default: off,\n"
          "                      every candidate settled and run in full): the polls at\n"
          "                      delta <= --screen-delta rank their candidates by the\n"
          "                      recorded run from the base point's settled state, about\n"
          "                      1.8x cheaper, and evaluate the best ones in full; the\n"
          "                      answer can differ (docs/optimise.md)\n"
          "  --screen-delta D    screen the polls at delta <= D (default 0.008; 0: every\n"
          "                      poll, as gait study --screen-delta 0)\n"
          "  --restarts R        once delta falls below delta-min, poll again from\n"
          "                      delta0 at the best point, up to R times; a cycle that\n"
          "                      moves nowhere ends the search (default 0: none; the\n"
          "                      answer is never worse than without)\n"
          "  --plant KIND        generated | numeric (default: generated when the tool\n"
          "                      has the model's generated code, else numeric)\n"
          "  --quiet             no summary on stdout, no progress line\n"
          "MPI: mpirun -np N %s ... (rank 0 writes every file).\n"
          "writes DIR/<model file name> (the optimised model), DIR/history.csv,\n"
          "DIR/summary.json, and DIR/search.log and DIR/search.ckpt as it goes.\n"
          "exit status: 0 search finished (converged or budget), 1 the search failed,\n"
          "             2 bad usage or input, 128 + the signal's number when interrupted\n"
          "             (Ctrl-C, SIGTERM: the search stops after its current poll and\n"
          "             --resume continues it; a second signal stops it at once)\n",
          tune ? "tune" : "opt", cmd);
}

static int parse_vars(const char *s, gobj_def *d)
{
  d->use_joint[0] = d->use_joint[1] = d->use_joint[2] = 0;
  d->use_spring = 0;
  char buf[256];
  snprintf(buf, sizeof buf, "%s", s);
  char *save = NULL;
  int n = 0;
  for (char *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save), n++) {
    int *use = !strcmp(t, "hip")      ? &d->use_joint[0]
               : !strcmp(t, "knee")   ? &d->use_joint[1]
               : !strcmp(t, "ankle")  ? &d->use_joint[2]
               : !strcmp(t, "spring") ? &d->use_spring
                                      : NULL;
    if (!use || *use) /* unknown, or named twice */
      return -1;
    *use = 1;
  }
  return n ? 0 : -1;
}

static const char *base_name(const char *p)
{
  const char *s = strrchr(p, '/');
  return s ? s + 1 : p;
}

/* history.csv from the log of accepted points (gait-opt log 1). */
static int write_history(const char *logpath, const char *path, const gobj_problem *P,
                         char *err, size_t errlen)
{
  size_t len = 0;
  char *txt = gu_read_file(logpath, &len);
  if (!txt) {
    snprintf(err, errlen, "%.900s: %s", logpath, strerror(errno));
    return -1;
  }
  gu_out o;
  if (gu_out_open(&o, path)) {
    snprintf(err, errlen, "%.900s: %s", path, strerror(errno));
    free(txt);
    return -1;
  }
  fprintf(o.f, "poll,evals,delta,f,penalised");
  for (int i = 0; i < P->n; i++)
    fprintf(o.f, ",%s", P->var[i].name);
  fprintf(o.f, "\n");
  /* every field read back whole: a damaged log is named, not turned into
     zeros (or cut at a NUL byte) */
  int line = 0, plain = 0; /* plain: field says what, not a field's name */
  const char *field = NULL;
  for (char *ln = txt, *next; ln < txt + len && !field; ln = next) {
    line++;
    char *eol = memchr(ln, '\n', (size_t)(txt + len - ln));
    next = eol ? eol + 1 : txt + len;
    if (eol)
      *eol = 0;
    if (memchr(ln, 0, (size_t)(next - ln - (eol ? 1 : 0)))) {
      field = "a NUL byte", plain = 1;
      break;
    }
    if (ln[0] == '#' || (!eol && !ln[0]))
      continue;
    char *p = ln, *e;
    errno = 0;
    const long poll = strtol(p, &e, 10);
    if (e == p || errno || poll < 0) {
      field = "poll";
      break;
    }
    const long ev = strtol(p = e, &e, 10);
    if (e == p || errno || ev < 0) {
      field = "evals";
      break;
    }
    const double delta = strtod(p = e, &e);
    if (e == p || !(delta > 0) || !isfinite(delta)) {
      field = "delta";
      break;
    }
    const double f = strtod(p = e, &e);
    if (e == p || isnan(f)) {
      field = "f";
      break;
    }
    fprintf(o.f, "%ld,%ld,%.17g,%.17g,%d", poll, ev, delta, f, strstr(e, "penalised") != NULL);
    for (int i = 0; i < P->n && !field; i++) {
      const double x = strtod(p = e, &e);
      if (e == p || !isfinite(x))
        field = P->var[i].name;
      fprintf(o.f, ",%.17g", x);
    }
    while (*e == ' ')
      e++;
    if (!field && *e && *e != '#')
      field = "the end of the line", plain = 1;
    fprintf(o.f, "\n");
  }
  if (field) {
    snprintf(err, errlen, "%.900s:%d: the log is damaged at %s%s; history.csv not written",
             logpath, line, plain ? "" : "field ", field);
    free(txt);
    gu_out_abort(&o);
    return -1;
  }
  free(txt);
  if (gu_out_commit(&o)) {
    snprintf(err, errlen, "%.900s: %s", path, strerror(errno));
    return -1;
  }
  return 0;
}

static void json_eval(FILE *f, const char *key, const gobj_eval *e, const char *end)
{
  fprintf(f, "  \"%s\": {", key);
  gu_json_knum(f, "f", "%.17g", e->f, ", ");
  fprintf(f, "\"penalised\": %s, ", e->status == OPT_EVAL_PENALISED ? "true" : "false");
  gu_json_knum(f, "objective", "%.17g", e->J, ", ");
  gu_json_knum(f, "fatigue_MPa_s", "%.10g", e->fatigue, ", ");
  gu_json_knum(f, "distance_m", "%.10g", e->distance, ", ");
  gu_json_knum(f, "p_stab_s", "%.10g", e->p_stab, ", ");
  gu_json_knum(f, "verdict_excess", "%.10g", e->verdict_excess, ", ");
  gu_json_knum(f, "range_excess_rad", "%.10g", e->range_excess, ", ");
  fprintf(f, "\"muscle_bad\": %ld, \"muscle_samples\": %ld, \"walks\": %s, ", e->muscle_bad,
          e->muscle_samples, e->walks ? "true" : "false");
  gu_json_kstr(f, "sim_status", rt_sim_status_str(e->sim_status), ", ");
  gu_json_knum(f, "t_final_s", "%.6f", e->t_final, ", ");
  gu_json_knum(f, "speed_mps", "%.6g", e->speed, ", ");
  gu_json_kstr(f, "message", e->message, "}");
  fprintf(f, "%s\n", end);
}

static void print_eval(const char *label, const gobj_eval *e, gobj_mode mode)
{
  printf("  %-10s f = %.10g%s: %s = %.6g", label, e->f,
         e->status == OPT_EVAL_PENALISED ? " (penalised)" : "",
         mode == GOBJ_PHI ? "Phi" : "J", isfinite(e->J) ? e->J : NAN);
  if (mode == GOBJ_PHI)
    printf(" (fatigue %.5g MPa s / distance %.3f m, %ld of %ld muscle samples unsolved)",
           e->fatigue, e->distance, e->muscle_bad, e->muscle_samples);
  printf("\n             P_stab %.3f s, verdict excess %.4f, %s, %s\n", e->p_stab,
         e->verdict_excess, e->walks ? "walks" : "does not walk",
         e->message[0] ? e->message : rt_sim_status_str(e->sim_status));
}

/* --start FILE [--start-joints LIST]: the search starts from FILE's Fourier
 * coefficients (c0, a, b) of the listed trajectories (default: every
 * trajectory m has) instead of m's own.  0, or -1 with a message naming the
 * file and the joint.  said: "started from FILE (hip, knee)" for the outputs. */
static int start_from(const char *cmd, gm_model *m, const char *model, const char *file,
                      const char *joints, char *said, size_t saidlen)
{
  gm_model *src = malloc(sizeof *src);
  char err[1024];
  if (!src) {
    fprintf(stderr, "%s: out of memory\n", cmd);
    return -1;
  }
  if (gm_model_load(file, src, err, sizeof err)) {
    fprintf(stderr, "%s: --start: %s\n", cmd, err);
    free(src);
    return -1;
  }
  char list[512] = "";
  if (joints && strlen(joints) >= sizeof list) {
    fprintf(stderr, "%s: --start-joints: a list of %zu characters (at most %zu)\n", cmd,
            strlen(joints), sizeof list - 1);
    free(src);
    return -1;
  }
  if (joints)
    snprintf(list, sizeof list, "%s", joints);
  else
    for (int t = 0; t < m->ntraj; t++)
      snprintf(list + strlen(list), sizeof list - strlen(list), "%s%s", t ? "," : "",
               m->traj[t].joint);
  int rc = 0, n = 0;
  size_t len = (size_t)snprintf(said, saidlen, "started from %s (", file);
  char *save = NULL;
  for (char *j = strtok_r(list, ",", &save); j && !rc; j = strtok_r(NULL, ",", &save)) {
    const int t = gm_model_traj(m, j), u = gm_model_traj(src, j);
    if (t < 0 || u < 0) {
      fprintf(stderr, "%s: --start: %s has no trajectory '%s' (trajectories.joints)%s\n", cmd,
              t < 0 ? model : file, j, joints ? "" : "; name the joints with --start-joints");
      rc = -1;
    } else if (m->traj[t].nharm != src->traj[u].nharm) {
      fprintf(stderr, "%s: --start: %s:%d: trajectories.joints.%s has %d harmonics, %s has %d\n",
              cmd, file, src->traj[u].line, j, src->traj[u].nharm, model, m->traj[t].nharm);
      rc = -1;
    } else {
      m->traj[t].c0 = src->traj[u].c0;
      memcpy(m->traj[t].a, src->traj[u].a, sizeof m->traj[t].a);
      memcpy(m->traj[t].b, src->traj[u].b, sizeof m->traj[t].b);
      if (len < saidlen)
        len += (size_t)snprintf(said + len, saidlen - len, "%s%s", n++ ? ", " : "", j);
    }
  }
  if (!rc && n == 0) { /* "", ",," */
    fprintf(stderr, "%s: --start-joints: '%s' names no trajectory (e.g. hip,knee)\n", cmd,
            joints ? joints : "");
    rc = -1;
  }
  if (len < saidlen)
    snprintf(said + len, saidlen - len, ")");
  free(src);
  return rc;
}

/* A launched rank that echoes another (gopt_backend.echo_rank) sends what it
 * would print before the search starts to /dev/null: its messages about the
 * options and files are that rank's, word for word. */
static int g_saved_fd[2] = {-1, -1};

static void silence(void)
{
  const int null = open("/dev/null", O_WRONLY);
  if (null < 0)
    return;
  fflush(stdout);
  fflush(stderr);
  for (int k = 0; k < 2; k++) {
    g_saved_fd[k] = dup(k + 1);
    if (g_saved_fd[k] >= 0)
      dup2(null, k + 1);
  }
  close(null);
}

static void unsilence(void)
{
  fflush(stdout);
  fflush(stderr);
  for (int k = 0; k < 2; k++)
    if (g_saved_fd[k] >= 0) {
      dup2(g_saved_fd[k], k + 1);
      close(g_saved_fd[k]);
      g_saved_fd[k] = -1;
    }
}

/* Whether the parent process's stderr (mpirun's, for a rank it started on
 * this machine) is a terminal, through Linux's /proc; 0 when it cannot be told
 * (another system, a rank on another machine).  Opening a pipe or file end
 * write-only and without blocking changes nothing of it. */
static int parent_stderr_is_tty(void)
{
  char path[64];
  snprintf(path, sizeof path, "/proc/%ld/fd/2", (long)getppid());
  const int fd = open(path, O_WRONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    return 0;
  const int t = isatty(fd);
  close(fd);
  return t;
}

static int cli_main(int tune, int argc, char **argv, const gopt_backend *be);

int gopt_cli_main(int tune, int argc, char **argv, const gopt_backend *be)
{
  if (be->echo_rank && be->echo_rank()) {
    silence();
    /* a silenced rank's interrupt says nothing either (gait's own note went
       to the stderr it kept when armed) */
    gu_cleanup_arm(NULL);
  }
  const int rc = cli_main(tune, argc, argv, be);
  unsilence();
  return rc;
}

static int cli_main(int tune, int argc, char **argv, const gopt_backend *be)
{
  const char *cmd = tune ? "gait tune-gains" : "gait optimise";
  const char *model = NULL, *out = NULL, *ckpt = NULL, *logf = NULL, *vars = NULL,
             *solver = NULL, *block = NULL, *plant = NULL, *start = NULL, *start_joints = NULL;
  double t_end = -1, delta0 = 0.25, delta_min = -1, screen_delta = GOBJ_SCREEN_DELTA;
  int screen_delta_given = 0;
  long threads = 0, max_evals = 0, poll_batch = 0, restarts = 0; /* threads 0: the default */
  int resume = 0, quick = 0, quiet = 0, balance_on = 0, screen = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      usage(tune, stdout);
      return EXIT_OK;
    }
    if (!strcmp(a, "--resume")) {
      resume = 1;
      continue;
    }
    if (!strcmp(a, "--quick")) {
      quick = 1;
      continue;
    }
    if (!strcmp(a, "--quiet")) {
      quiet = 1;
      continue;
    }
    if (!strcmp(a, "--screen")) {
      screen = 1;
      continue;
    }
    if (tune && !strcmp(a, "--balance-on")) {
      balance_on = 1;
      continue;
    }
    const char *v = i + 1 < argc && !gu_is_option(argv[i + 1]) ? argv[i + 1] : NULL;
    const char **sp = NULL;
    double *dp = NULL;
    long *lp = NULL, llo = 0, lhi = 0;
    if (!strcmp(a, "--model"))
      sp = &model;
    else if (!strcmp(a, "--out"))
      sp = &out;
    else if (!strcmp(a, "--checkpoint"))
      sp = &ckpt;
    else if (!strcmp(a, "--log"))
      sp = &logf;
    else if (!strcmp(a, "--plant"))
      sp = &plant;
    else if (!tune && !strcmp(a, "--vars"))
      sp = &vars;
    else if (!tune && !strcmp(a, "--muscle-solver"))
      sp = &solver;
    else if (!tune && !strcmp(a, "--start"))
      sp = &start;
    else if (!tune && !strcmp(a, "--start-joints"))
      sp = &start_joints;
    else if (tune && !strcmp(a, "--block"))
      sp = &block;
    else if (!strcmp(a, "--time"))
      dp = &t_end;
    else if (!strcmp(a, "--delta0"))
      dp = &delta0;
    else if (!strcmp(a, "--delta-min"))
      dp = &delta_min;
    else if (!strcmp(a, "--screen-delta"))
      dp = &screen_delta, screen_delta_given = 1;
    else if (!strcmp(a, "--threads"))
      lp = &threads, llo = 1, lhi = 1024;
    else if (!strcmp(a, "--max-evals"))
      lp = &max_evals, llo = 1, lhi = 1000000000L;
    else if (!strcmp(a, "--poll-batch"))
      lp = &poll_batch, llo = 0, lhi = 100000;
    else if (!strcmp(a, "--restarts"))
      lp = &restarts, llo = 0, lhi = 1000;
    else {
      fprintf(stderr, "%s: unknown option '%s' (see --help)\n", cmd, a);
      return EXIT_USAGE;
    }
    if (!v) {
      fprintf(stderr, "%s: %s needs a value (see --help)\n", cmd, a);
      return EXIT_USAGE;
    }
    i++;
    if (sp)
      *sp = v;
    else if (dp && (gu_parse_double(v, dp) || !isfinite(*dp) || *dp < 0 ||
                    (*dp == 0 && dp != &screen_delta))) { /* --screen-delta 0: every poll */
      fprintf(stderr, "%s: %s: '%s' is not a finite number %s 0\n", cmd, a, v,
              dp == &screen_delta ? ">=" : ">");
      return EXIT_USAGE;
    } else if (lp && gu_parse_int(v, llo, lhi, lp)) {
      fprintf(stderr, "%s: %s: '%s' is not an integer in [%ld, %ld]\n", cmd, a, v, llo, lhi);
      return EXIT_USAGE;
    }
  }
  if (!model) {
    fprintf(stderr, "%s: --model FILE is required (see --help)\n", cmd);
    return EXIT_USAGE;
  }
  if (threads == 0)
    threads = be->default_threads ? be->default_threads() : 1;
  gobj_def d = gobj_default_def();
  d.plant = plant;
  if (plant && strcmp(plant, "generated") && strcmp(plant, "numeric")) {
    fprintf(stderr, "%s: --plant: '%s' is not generated or numeric\n", cmd, plant);
    return EXIT_USAGE;
  }
  if (tune) {
    if (!block) {
      fprintf(stderr, "%s: --block pitch|velocity|joints is required\n", cmd);
      return EXIT_USAGE;
    }
    if (!strcmp(block, "pitch"))
      d.mode = GOBJ_PITCH;
    else if (!strcmp(block, "velocity"))
      d.mode = GOBJ_VEL;
    else if (!strcmp(block, "joints"))
      d.mode = GOBJ_JOINTS;
    else {
      fprintf(stderr, "%s: --block: '%s' is not pitch, velocity or joints\n", cmd, block);
      return EXIT_USAGE;
    }
  } else {
    if (vars && parse_vars(vars, &d)) {
      fprintf(stderr, "%s: --vars: '%s' is not a list of hip, knee, ankle, spring, each once\n",
              cmd, vars);
      return EXIT_USAGE;
    }
    if (solver) {
      if (!strcmp(solver, "exact"))
        d.muscle_solver = MS_EXACT;
      else if (!strcmp(solver, "ipopt"))
        d.muscle_solver = MS_IPOPT;
      else {
        fprintf(stderr, "%s: --muscle-solver: '%s' is not exact or ipopt\n", cmd, solver);
        return EXIT_USAGE;
      }
    }
  }
  d.t_end = t_end > 0 ? t_end : quick ? 3.0 : 10.0;
  const int delta_min_given = delta_min >= 0;
  if (delta_min < 0)
    delta_min = quick ? 0.0625 : 0.0025;
  if (!(delta_min > 0) || delta_min > delta0) { /* said with the options' names */
    fprintf(stderr, "%s: --delta-min %g%s must be > 0 and at most --delta0 %g\n", cmd, delta_min,
            delta_min_given ? "" : quick ? " (the --quick default)" : " (the default)", delta0);
    return EXIT_USAGE;
  }

  gm_model *m = malloc(sizeof *m);
  gobj_problem *P = malloc(sizeof *P);
  int rc = EXIT_FAIL;
  int lock_fd = -1;                /* the output directory's lock */
  char made_dir[1024] = "";        /* the output directory, when this run made it */
  char err[1024];
  if (!m || !P) {
    fprintf(stderr, "%s: out of memory\n", cmd);
    free(m);
    free(P);
    return EXIT_FAIL;
  }
  if (gm_model_load(model, m, err, sizeof err)) {
    fprintf(stderr, "%s\n", err);
    rc = EXIT_USAGE;
    goto out;
  }
  char started[600] = "";
  if (start_joints && !start) {
    fprintf(stderr, "%s: --start-joints needs --start FILE\n", cmd);
    rc = EXIT_USAGE;
    goto out;
  }
  if (start && start_from(cmd, m, model, start, start_joints, started, sizeof started)) {
    rc = EXIT_USAGE;
    goto out;
  }
  if (tune && d.mode != GOBJ_JOINTS && !m->ctrl.enabled) {
    if (!balance_on) {
      fprintf(stderr,
              "%s: %s: controller.balance.enabled is false, so the %s gains have no effect; "
              "pass --balance-on to tune them with the loops on\n",
              cmd, model, block);
      rc = EXIT_USAGE;
      goto out;
    }
    m->ctrl.enabled = 1;
  }
  if (gobj_problem_init(P, m, &d, err, sizeof err)) {
    fprintf(stderr, "%s: %s\n", cmd, err);
    rc = EXIT_USAGE;
    goto out;
  }
  if (gobj_check_writable(P, err, sizeof err)) { /* before the search, not after it */
    fprintf(stderr, "%s: %s\n", cmd, err);
    rc = EXIT_USAGE;
    goto out;
  }
  {
    /* the model must build into a simulation */
    rt_sim_model *sm = malloc(sizeof *sm);
    int bad = !sm || rt_sim_model_init(sm, m, plant, err, sizeof err);
    if (!bad) { /* the legs' muscles (every evaluation builds them) */
      rt_musc mu;
      rt_musc_def md = rt_musc_default_def();
      bad = rt_musc_init(&mu, m, &md, rt_musc_sim_column, sm, err, sizeof err) != 0;
      if (!bad)
        rt_musc_free(&mu);
    }
    if (!bad && !tune && m->nmuscle == 0) { /* and Phi needs some */
      snprintf(err, sizeof err, "%s: the model has no muscles (legs.muscles): Phi = fatigue / "
               "distance would be 0 for every gait", model);
      bad = 1;
    }
    if (!bad && plant) {
      /* --plant naming the plant the default would build is the default: the
         same search, so the same checkpoint identity (gobj_identity) */
      char kind[16];
      snprintf(kind, sizeof kind, "%s", sm->plant.kind);
      char e2[256];
      if (rt_sim_model_init(sm, m, NULL, e2, sizeof e2) == 0 && !strcmp(kind, sm->plant.kind))
        P->def.plant = NULL;
    }
    free(sm);
    if (bad && sm && !strncmp(err, model, strlen(model))) { /* the message names the file */
      fprintf(stderr, "%s: %s\n", cmd, err);
      rc = EXIT_USAGE;
      goto out;
    }
    if (bad) {
      fprintf(stderr, "%s: %s: %s\n", cmd, model, sm ? err : "out of memory");
      rc = EXIT_USAGE;
      goto out;
    }
  }
  {
    /* names that would not fit the paths built from them */
    const char *const nm[3] = {"--out", "--log", "--checkpoint"};
    const char *const val[3] = {out, logf, ckpt};
    for (int k = 0; k < 3; k++)
      if (val[k] && strlen(val[k]) > 1000) {
        fprintf(stderr, "%s: %s: a name of %zu characters (at most 1000)\n", cmd, nm[k],
                strlen(val[k]));
        rc = EXIT_USAGE;
        goto out;
      }
  }
  char outdir[1024], logpath[1200];
  if (out)
    snprintf(outdir, sizeof outdir, "%s", out);
  else
    snprintf(outdir, sizeof outdir, "%s-%s", tune ? "tune" : "opt", m->name);
  snprintf(logpath, sizeof logpath, "%s", logf ? logf : "");
  char ckpath[1200];
  if (!ckpt) { /* always checkpointed: a killed run continues with --resume */
    snprintf(ckpath, sizeof ckpath, "%s/search.ckpt", outdir);
    ckpt = ckpath;
  }

  opt_problem p = gobj_opt_problem(P);
  opt_settings s = opt_default_settings();
  s.delta0 = delta0;
  s.delta_min = delta_min;
  s.poll_batch = (int)poll_batch;
  s.max_evals = max_evals;
  s.threads = (int)threads;
  s.progress_label = tune ? "tune-gains" : "optimise";
  if (screen && p.center_size == 0) {
    fprintf(stderr, "%s: --screen: %s does not settle (simulation.settle is 0): there is no "
                    "settled state to screen candidates from\n", cmd, model);
    rc = EXIT_USAGE;
    goto out;
  }
  if (screen_delta_given && !screen) {
    fprintf(stderr, "%s: --screen-delta sets the steps --screen screens: it needs --screen\n",
            cmd);
    rc = EXIT_USAGE;
    goto out;
  }
  if (screen && poll_batch > 0) {
    fprintf(stderr, "%s: --screen needs complete polling (--poll-batch 0), got --poll-batch %ld\n",
            cmd, poll_batch);
    rc = EXIT_USAGE;
    goto out;
  }
  s.screen = screen;
  s.screen_delta = screen_delta;
  s.restarts = (int)restarts;
  s.checkpoint = ckpt;
  s.resume = resume;
  s.identity = gobj_identity(P); /* a checkpoint of another model or setting is refused */
  if (opt_check(&p, &s, err, sizeof err)) {
    fprintf(stderr, "%s: %s\n", cmd, err);
    rc = EXIT_USAGE;
    goto out;
  }
  /* before MPI starts, so every rank takes the same way out */
  struct stat od;
  if (stat(outdir, &od) != 0)
    snprintf(made_dir, sizeof made_dir, "%s", outdir); /* removed again if refused below */
  if (gu_mkdir(outdir)) {
    fprintf(stderr, "%s: %s: %s\n", cmd, outdir, strerror(errno));
    rc = EXIT_USAGE;
    goto out;
  }
  if (!logf)
    snprintf(logpath, sizeof logpath, "%s/search.log", outdir);
  /* the files the search writes, before it evaluates anything (a directory,
     a missing or unwritable directory: refused, not found at the first poll).
     Both must be regular files: a resume reads the checkpoint and cuts the
     log back, and history.csv is made from the log. */
  char mout[1400], hout[1400], sout[1400];
  snprintf(mout, sizeof mout, "%s/%s", outdir, base_name(model));
  snprintf(hout, sizeof hout, "%s/history.csv", outdir);
  snprintf(sout, sizeof sout, "%s/summary.json", outdir);
  const char *const what[6] = {"--checkpoint", "--log", "the optimised model", "history.csv",
                               "summary.json", "--model"};
  const char *const file[6] = {ckpt, logpath, mout, hout, sout, model};
  for (int k = 0; k < 5; k++) /* what gu_out can name: found now, not after the search */
    if (strlen(file[k]) >= sizeof(((gu_out *)0)->path)) {
      fprintf(stderr, "%s: %s: a name of %zu characters (at most %zu): %.60s...\n", cmd,
              what[k], strlen(file[k]), sizeof(((gu_out *)0)->path) - 1, file[k]);
      rc = EXIT_USAGE;
      goto out;
    }
  for (int k = 0; k < 5; k++)
    if (gu_out_check(file[k]) && (k < 2 || errno != EINVAL)) { /* the last three: streams too */
      fprintf(stderr, "%s: %s %s: %s\n", cmd, what[k], file[k],
              errno == EINVAL ? "not a regular file (a search reads it back)" : strerror(errno));
      rc = EXIT_USAGE;
      goto out;
    }
  /* no file written twice, and the input model never written over */
  for (int k = 0; k < 5; k++)
    for (int j = k + 1; j < 6; j++)
      if (gu_same_path(file[k], file[j])) {
        fprintf(stderr, "%s: %s %s is the same file as %s %s%s\n", cmd, what[k], file[k],
                what[j], file[j], j == 5 ? ": the search would overwrite its input (another "
                "--out)" : "");
        rc = EXIT_USAGE;
        goto out;
      }
  /* One search at a time writes into a directory: a second one would cut the
     log the first appends to.  Rank 0 alone takes the lock (a refusal there
     ends the launch before the others start). */
  if (!(be->follower_rank && be->follower_rank())) {
    lock_fd = gu_dir_lock(outdir);
    if (lock_fd < 0) {
      if (errno == EWOULDBLOCK)
        made_dir[0] = 0; /* the run holding it may have just made it */
      fprintf(stderr, "%s: %s: %s\n", cmd, outdir,
              errno == EWOULDBLOCK ? "another search or study is writing into this directory "
                                     "(it holds the directory's lock): wait for it to end, "
                                     "or give another --out"
                                   : strerror(errno));
      rc = EXIT_USAGE;
      goto out;
    }
    /* a search killed outright (SIGKILL) left its temporary files */
    const int nst = gu_clean_stale_tmp(outdir);
    if (nst > 0)
      fprintf(stderr, "%s: removed %d temporary file(s) an interrupted run left in %s\n", cmd,
              nst, outdir);
  }
  if (resume && access(ckpt, F_OK) != 0 && !(be->echo_rank && be->echo_rank()))
    fprintf(stderr, "%s: --resume: no checkpoint %s: starting afresh\n", cmd, ckpt);
  made_dir[0] = 0; /* from here on the directory holds this run's files */
  int rank = 0, ranks = 1;
  const int started_ok = be->start((int)threads, &rank, &ranks, err, sizeof err) == 0;
  unsilence(); /* from here on rank 0 alone speaks */
  if (!started_ok) {
    fprintf(stderr, "%s: %s\n", cmd, err);
    goto out;
  }
  s.log = logpath;
  if (rank != 0 || quiet)
    s.progress = 0; /* --quiet: no progress line either, as gait simulate --quiet */
  else if (ranks > 1)
    /* a rank's stderr is mpirun's pipe, whatever mpirun's own stderr is: the
       progress line when that is a terminal (the stdout test used before let
       the line into a file: `mpirun ... > out.txt 2> err.txt`) */
    s.progress = isatty(STDERR_FILENO) || parent_stderr_is_tty();
  char note[2200];
  snprintf(note, sizeof note, "\n%s: interrupted: stopping after the current poll (a second "
           "signal stops at once); the checkpoint %s keeps every finished poll: to continue, "
           "the same command with --resume\n", cmd, ckpt);
  struct stat ckst;
  if (rank == 0 && !resume && stat(ckpt, &ckst) == 0)
    fprintf(stderr, "%s: %s is an earlier search's checkpoint: starting afresh and "
                    "overwriting it (--resume continues it)\n", cmd, ckpt);
  double x[GOBJ_MAXVAR];
  opt_result r;
  /* after the search (the answer's evaluation, the outputs): an interrupt
     removes the file being written, says so, and ends the run */
  char cnote[300];
  snprintf(cnote, sizeof cnote, "\n%s: interrupted after the search: the outputs written so "
           "far are whole, the rest not written; the checkpoint holds the finished search "
           "(--resume)\n", cmd);
  gu_cleanup_arm(rank == 0 ? cnote : NULL);
  s.interrupt = gu_interrupt_flag(); /* Ctrl-C, SIGTERM: stop between polls */
  gu_interrupt_arm();
  if (rank == 0)
    gu_interrupt_note(note);
  opt_status st = be->search(&p, &s, x, &r);
  gu_interrupt_disarm();
  be->stop();
  if (st == OPT_INTERRUPTED) {
    if (rank == 0)
      fprintf(stderr, "%s: %s\n  to continue it: the same command with --resume\n", cmd,
              r.message);
    rc = 128 + (int)*s.interrupt;
    goto out;
  }
  if (*s.interrupt && rank == 0 && (st == OPT_CONVERGED || st == OPT_MAX_EVALS))
    /* the signal came during the last poll: its note said "stopping after
       the current poll", and that poll ended the search */
    fprintf(stderr, "%s: that poll was the search's last (%s): nothing to resume; the answer "
                    "and its outputs are written as usual\n",
            cmd, st == OPT_CONVERGED ? "converged" : "evaluation budget reached");
  if (rank != 0) {
    rc = st == OPT_CONVERGED || st == OPT_MAX_EVALS ? EXIT_OK
         : st == OPT_ERR_INPUT                      ? EXIT_USAGE
                                                    : EXIT_FAIL;
    goto out;
  }
  if (st == OPT_ERR_INPUT) {
    fprintf(stderr, "%s: %s\n", cmd, r.message);
    rc = EXIT_USAGE;
    goto out;
  }
  if (st != OPT_CONVERGED && st != OPT_MAX_EVALS && st != OPT_FATAL) {
    fprintf(stderr, "%s: %s: %s\n", cmd, opt_status_name(st), r.message);
    goto out;
  }
  if (st == OPT_FATAL)
    fprintf(stderr, "%s: the search stopped at evaluation %ld: %s\n", cmd, r.fatal_eval_id,
            r.message);
  /* the answer in detail, and its certificate with the other muscle solver */
  gobj_ctx *c = gobj_ctx_new(P);
  if (!c) {
    fprintf(stderr, "%s: out of memory\n", cmd);
    goto out;
  }
  gobj_eval e0, e1, ec;
  gobj_evaluate(P, c, P->x0, d.muscle_solver, &e0);
  gobj_evaluate(P, c, x, d.muscle_solver, &e1);
  const ms_method other = d.muscle_solver == MS_EXACT ? MS_IPOPT : MS_EXACT;
  const int certify = d.mode == GOBJ_PHI;
  if (certify) {
    /* the slow one (Ipopt: a few ms per sample): a progress line on a terminal */
    gu_progress pr;
    char label[64];
    snprintf(label, sizeof label, "%s: certificate (%s)", cmd,
             other == MS_IPOPT ? "ipopt" : "exact");
    if (quiet)
      gu_progress_start_on(&pr, NULL, label, "legs");
    else
      gu_progress_start(&pr, label, "legs");
    gobj_ctx_set_progress(c, &pr);
    gobj_evaluate(P, c, x, other, &ec);
    gobj_ctx_set_progress(c, NULL);
    gu_progress_end(&pr);
  }
  gobj_ctx_free(c);
  /* evaluations are deterministic: an answer that evaluates to another value
     was not found by this objective (a damaged or foreign checkpoint) */
  const int same = st == OPT_FATAL || !memcmp(&e1.f, &r.f, sizeof(double));
  if (!same)
    fprintf(stderr, "%s: re-evaluating the answer gives %.17g, the search had %.17g: %s; the "
                    "outputs below are written, but do not trust them (exit 1)\n",
            cmd, e1.f, r.f,
            r.resumed ? "the search's record (its checkpoint) does not belong to this objective"
                      : "the objective is not deterministic");
  /* outputs */
  char header[1024];
  int werr = 0;
  char restarted[64] = "";
  if (s.restarts > 0)
    snprintf(restarted, sizeof restarted, " (%ld of %d restarts)", r.restarts, s.restarts);
  snprintf(header, sizeof header,
           "Written by `%s` from %s (FNV-1a %016llx)%s%s.\n"
           "Objective %s, %d variables, %.3g s runs, delta %.4g -> %.4g%s: %s after %ld "
           "evaluations, %ld polls.\n"
           "f = %.10g at the start, %.10g here%s; lines marked '# optimised' hold the "
           "searched values%s.",
           cmd, model, (unsigned long long)m->file_hash, started[0] ? ", " : "", started,
           gobj_mode_name(d.mode), P->n, d.t_end, delta0, delta_min, restarted,
           opt_status_name(st), r.evals, r.polls, e0.f, r.f,
           r.f_status == OPT_EVAL_PENALISED ? " (penalised: see summary.json)" : "",
           started[0] ? ", '# from the start file' the others taken from --start" : "");
  /* an output this run could not write: its namesake from an earlier run is
     removed, so that the directory never shows that one beside this run's */
  if (gobj_write_model(P, x, mout, header, err, sizeof err)) {
    fprintf(stderr, "%s: %s\n", cmd, err);
    gu_remove_regular(mout);
    werr++;
  }
  if (write_history(logpath, hout, P, err, sizeof err)) {
    fprintf(stderr, "%s: %s\n", cmd, err);
    gu_remove_regular(hout);
    werr++;
  }
  gu_out o;
  if (gu_out_open(&o, sout)) {
    fprintf(stderr, "%s: %s: %s\n", cmd, sout, strerror(errno));
    gu_remove_regular(sout);
    werr++;
  } else {
    FILE *f = o.f;
    fputs("{\n  ", f);
    gu_json_kstr(f, "command", cmd, ",\n  ");
    gu_json_kstr(f, "model", model, ",\n  ");
    gu_json_kstr(f, "objective", gobj_mode_name(d.mode), ",\n  ");
    if (started[0])
      gu_json_kstr(f, "started_from", started, ",\n  ");
    gu_json_kstr(f, "status", opt_status_name(st), ",\n  ");
    gu_json_kstr(f, "message", r.message, ",\n");
    fprintf(f,
            "  \"t_end_s\": %g,\n  \"delta0\": %g,\n  \"delta_min\": %g,\n  \"delta_final\": %g,\n"
            "  \"polls\": %ld,\n  \"evals\": %ld,\n  \"cache_hits\": %ld,\n  \"skipped\": %ld,\n"
            "  \"failures\": %ld,\n  \"accepted\": %ld,\n  \"screened\": %s,\n"
            "  \"screens\": %ld,\n  \"rejected\": %ld,\n  \"fallbacks\": %ld,\n"
            "  \"restarts_max\": %d,\n"
            "  \"restarts\": %ld,\n  \"resumed\": %s,\n"
            "  \"muscle_solver\": \"%s\",\n",
            d.t_end, delta0, delta_min, r.delta, r.polls, r.evals, r.cache_hits, r.skipped,
            r.failures, r.accepted, s.screen ? "true" : "false", r.screens, r.rejected,
            r.fallbacks, s.restarts, r.restarts, r.resumed ? "true" : "false",
            d.muscle_solver == MS_IPOPT ? "ipopt" : "exact");
    fprintf(f, "  \"variables\": [");
    for (int i = 0; i < P->n; i++) {
      fputs(i ? ", {" : "{", f);
      gu_json_kstr(f, "name", P->var[i].name, ", ");
      gu_json_knum(f, "start", "%.17g", P->x0[i], ", ");
      gu_json_knum(f, "final", "%.17g", x[i], ", ");
      gu_json_knum(f, "lo", "%g", P->lo[i], ", ");
      gu_json_knum(f, "hi", "%g", P->hi[i], ", ");
      gu_json_knum(f, "scale", "%g", P->scale[i], "}");
    }
    fprintf(f, "],\n");
    json_eval(f, "start", &e0, ",");
    json_eval(f, "final", &e1, certify ? "," : "");
    if (certify) {
      json_eval(f, other == MS_IPOPT ? "final_ipopt" : "final_exact", &ec, ",");
      const double dphi = ec.J - e1.J;
      fputs("  \"certificate\": {", f);
      gu_json_kstr(f, "solver", other == MS_IPOPT ? "ipopt" : "exact", ", ");
      gu_json_knum(f, "phi", "%.17g", ec.J, ", ");
      gu_json_knum(f, "difference", "%.6g", dphi, ", ");
      gu_json_knum(f, "relative", "%.6g", e1.J != 0 ? fabs(dphi / e1.J) : fabs(dphi), "}\n");
    }
    fprintf(f, "}\n");
    if (gu_out_commit(&o)) {
      fprintf(stderr, "%s: %s: %s\n", cmd, sout, strerror(errno));
      gu_remove_regular(sout);
      werr++;
    }
  }
  if (!quiet) {
    char workers[64];
    if (ranks > 1)
      snprintf(workers, sizeof workers, "%d ranks x %ld thread%s", ranks, threads,
               threads == 1 ? "" : "s");
    else
      snprintf(workers, sizeof workers, "%ld thread%s", threads, threads == 1 ? "" : "s");
    printf("%s: %s, %s: %ld evaluations and %ld screenings (%ld this session, %.1f s, %s), "
           "%ld polls, %ld accepted, %ld penalised, final delta %.4g",
           cmd, m->name, opt_status_name(st), r.evals, r.screens, r.session_evals, r.seconds,
           workers, r.polls, r.accepted, r.failures, r.delta);
    if (s.restarts > 0)
      printf(", %ld of %d restarts", r.restarts, s.restarts);
    printf("\n");
    if (st == OPT_MAX_EVALS) /* why the budget stopped it, e.g. before a poll that did not fit */
      printf("  stopped by the %s; a poll is never cut short (--poll-batch K polls in chunks "
             "of K)\n", r.message);
    print_eval("start:", &e0, d.mode);
    print_eval("answer:", &e1, d.mode);
    if (certify)
      printf("  certificate (%s muscle solver): Phi = %.10g, difference %.3g (relative %.3g)\n",
             other == MS_IPOPT ? "ipopt" : "exact", ec.J, ec.J - e1.J,
             e1.J != 0 ? fabs((ec.J - e1.J) / e1.J) : 0.0);
    if (werr)
      printf("  %d of the outputs not written (above)\n", werr);
    else
      printf("  wrote %s, %s, %s\n", mout, hout, sout);
  }
  rc = st == OPT_FATAL || werr || !same ? EXIT_FAIL : EXIT_OK;
out:
  if (made_dir[0])
    rmdir(made_dir); /* refused before writing anything: as it was (fails when not empty) */
  if (lock_fd >= 0)
    close(lock_fd);
  free(m);
  free(P);
  return rc;
}
