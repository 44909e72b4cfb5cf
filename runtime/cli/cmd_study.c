/* cmd_study.c — `gait study`: the study of thesis Chapter 7 for the shipped
 * walkers; every output is described in docs/study.md. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <sys/stat.h>

#include "cycle_avg.h"
#include "gait_cli.h"
#include "gait_obj.h"
#include "gait_obj_study.h"
#include "gu_util.h"
#include "study.h"

static void usage(FILE *f)
{
  fprintf(f,
          "usage: gait study [--out DIR] [--quick] [--models a,b,c] [options]\n\n"
          "Simulate each walker, distribute its joint torques over its muscles and write\n"
          "the study's figures (Fig. 7.2-7.10), Tables 7.1 and 7.2 beside the thesis's\n"
          "values, the Chapter 2 mechanical-energy table, .mot and CSV exports and one\n"
          "self-contained report.html into DIR.\n\n"
          "  --out DIR          output directory (default out/study)\n"
          "  --quick            short runs (4 s, first 0.7 s left out) for tests\n"
          "  --models LIST      comma-separated model names or files: NAME is\n"
          "                     <models-dir>/NAME.yaml, or with _ as - (default\n"
          "                     normal,flexible-ankle,sach)\n"
          "  --models-dir DIR   where model names are looked up (default models, or the\n"
          "                     source tree's when there is no ./models)\n"
          "  --data DIR         reference data (Winter's tables; default data, or the\n"
          "                     source tree's when there is no ./data)\n"
          "  --time T           simulated time, s (default 10, quick 4)\n"
          "  --skip T           transient left out of averages, s (default 2, quick 0.7)\n"
          "  --cycle C          pattern (default: t = 0 at the expected heel contact of\n"
          "                     the kinematics, thesis 7.1.1) | events (simulated strikes)\n"
          "\n"
          "  --optimise         optimise each walker first (default, except with --quick)\n"
          "  --no-optimise      show the initial gaits (no pattern search)\n"
          "  --opt-evals N      evaluation budget of each walker's pattern search\n"
          "                     (default: none; quick: the start and one poll)\n"
          "  --opt-threads N    evaluation threads of the search (default: the\n"
          "                     processors online; the answer does not depend on it)\n"
          "  --screen           screened polling at the small steps (gait optimise\n"
          "                     --screen; default off: every candidate settled and\n"
          "                     run in full)\n"
          "  --screen-delta D   with --screen: the steps screened, delta <= D (default\n"
          "                     0.008; 0: every step)\n"
          "  --restarts R       after each walker's search, poll again from delta 0.25 at\n"
          "                     its answer, up to R times (gait optimise --restarts;\n"
          "                     default 0)\n"
          "  --resume           continue each walker's search from DIR/checkpoints\n"
          "                     (written after every poll; a finished search returns\n"
          "                     its answer at once): a killed study loses at most one\n"
          "                     poll, and ends where an uninterrupted one would\n\n"
          "With --optimise each walker is optimised from its model file first (gait\n"
          "optimise's search over the trajectory coefficients; with --quick: delta-min\n"
          "0.0625, 3 s runs); only a search that converged or improved is labelled\n"
          "\"optimised gait\", everything else \"initial gait\".\n"
          "exit status: 0 every output written, 1 some output missing, 2 bad usage or input,\n"
          "128 + the signal's number when interrupted (Ctrl-C, SIGTERM: the walker's search\n"
          "stops after its current poll; --resume continues the study)\n");
}

static int run(int argc, char **argv)
{
  const char *out = "out/study", *models = "normal,flexible-ankle,sach", *mdir = "models",
             *data = "data", *cyc = "pattern";
  int quick = 0, no_opt = -1, resume = 0, screen = 0; /* no_opt -1: optimise unless --quick */
  int optimise_given = 0; /* --optimise or --no-optimise */
  int mdir_given = 0, data_given = 0;
  double screen_delta = GOBJ_SCREEN_DELTA;
  int screen_delta_given = 0;
  long opt_evals = 0, opt_threads = gu_ncpu(), restarts = 0;
  const char *opt_given = NULL; /* --opt-evals or --opt-threads, when given */
  double t_end = -1, skip = -1;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      usage(stdout);
      return GAIT_EXIT_OK;
    }
    if (!strcmp(a, "--quick")) {
      quick = 1;
      continue;
    }
    if (!strcmp(a, "--resume")) {
      resume = 1;
      continue;
    }
    if (!strcmp(a, "--screen")) {
      screen = 1;
      continue;
    }
    if (!strcmp(a, "--no-optimise") || !strcmp(a, "--optimise")) {
      if (optimise_given && no_opt != (a[2] == 'n')) {
        fprintf(stderr, "gait study: --optimise and --no-optimise: give one\n");
        return GAIT_EXIT_USAGE;
      }
      no_opt = a[2] == 'n';
      optimise_given = 1;
      continue;
    }
    if (!strcmp(a, "--restarts") && i + 1 < argc) {
      if (gu_parse_int(argv[++i], 0, 1000, &restarts)) {
        fprintf(stderr, "gait study: --restarts: '%s' is not an integer in [0, 1000]\n", argv[i]);
        return GAIT_EXIT_USAGE;
      }
      continue;
    }
    if ((!strcmp(a, "--opt-evals") || !strcmp(a, "--opt-threads")) && i + 1 < argc) {
      long *lp = a[6] == 'e' ? &opt_evals : &opt_threads;
      opt_given = a[6] == 'e' ? "--opt-evals" : "--opt-threads";
      if (gu_parse_int(argv[++i], 1, a[6] == 'e' ? 1000000000L : 1024, lp)) {
        fprintf(stderr, "gait study: %s: '%s' is not a valid count\n", a, argv[i]);
        return GAIT_EXIT_USAGE;
      }
      continue;
    }
    static const char *const V[] = {"--out", "--models", "--models-dir", "--data", "--cycle",
                                    "--screen-delta", "--time", "--skip", "--restarts",
                                    "--opt-evals", "--opt-threads"};
    int takes = 0;
    for (size_t k = 0; k < sizeof V / sizeof V[0]; k++)
      takes |= !strcmp(a, V[k]);
    if (!takes) {
      fprintf(stderr, "gait study: unknown option '%s' (see --help)\n", a);
      return GAIT_EXIT_USAGE;
    }
    if (i + 1 >= argc || gu_is_option(argv[i + 1])) {
      fprintf(stderr, "gait study: %s needs a value (see --help)\n", a);
      return GAIT_EXIT_USAGE;
    }
    const char *v = argv[++i];
    if (!strcmp(a, "--out"))
      out = v;
    else if (!strcmp(a, "--models"))
      models = v;
    else if (!strcmp(a, "--models-dir"))
      mdir = v, mdir_given = 1;
    else if (!strcmp(a, "--data"))
      data = v, data_given = 1;
    else if (!strcmp(a, "--cycle"))
      cyc = v;
    else if (!strcmp(a, "--screen-delta")) {
      screen_delta_given = 1;
      if (gu_parse_double(v, &screen_delta) || !(screen_delta >= 0) || !isfinite(screen_delta)) {
        fprintf(stderr, "gait study: --screen-delta: '%s' is not a finite number >= 0\n", v);
        return GAIT_EXIT_USAGE;
      }
    }
    else if (!strcmp(a, "--time") || !strcmp(a, "--skip")) {
      double *d = a[2] == 't' ? &t_end : &skip;
      if (gu_parse_double(v, d) || !(*d >= 0) || (d == &t_end && !(*d > 0))) {
        fprintf(stderr, "gait study: %s: '%s' is not a valid time\n", a, v);
        return GAIT_EXIT_USAGE;
      }
    } else {
      fprintf(stderr, "gait study: unknown option '%s' (see --help)\n", a);
      return GAIT_EXIT_USAGE;
    }
  }
  study_opts o = quick ? study_quick_opts() : study_default_opts();
  if (t_end > 0)
    o.t_end = t_end;
  if (skip >= 0)
    o.t_skip = skip;
  if (!(o.t_skip < o.t_end)) {
    fprintf(stderr, "gait study: --skip %.3g%s must be less than the run time %.3g s%s\n",
            o.t_skip, skip >= 0 ? "" : quick ? " (the --quick default)" : " (the default)",
            o.t_end, t_end > 0 ? "" : " (the default)");
    return GAIT_EXIT_USAGE;
  }
  if (!strcmp(cyc, "pattern"))
    o.cycle_def = CYCLE_PATTERN;
  else if (!strcmp(cyc, "events"))
    o.cycle_def = CYCLE_EVENTS;
  else {
    fprintf(stderr, "gait study: --cycle: '%s' is not pattern or events\n", cyc);
    return GAIT_EXIT_USAGE;
  }
  if (no_opt < 0)
    no_opt = quick;
  if (resume && no_opt) {
    fprintf(stderr, "gait study: --resume continues the walkers' searches: it needs "
                    "--optimise (the default without --quick)\n");
    return GAIT_EXIT_USAGE;
  }
  if (screen_delta_given && !screen) {
    fprintf(stderr, "gait study: --screen-delta sets the steps --screen screens: it needs "
                    "--screen\n");
    return GAIT_EXIT_USAGE;
  }
  if (screen && no_opt) {
    fprintf(stderr, "gait study: --screen screens the walkers' searches: it needs --optimise "
                    "(the default without --quick)\n");
    return GAIT_EXIT_USAGE;
  }
  if (opt_given && no_opt) {
    fprintf(stderr, "gait study: %s sets the walkers' searches: it needs --optimise (the "
                    "default without --quick)\n", opt_given);
    return GAIT_EXIT_USAGE;
  }
  if (restarts > 0 && no_opt) {
    fprintf(stderr, "gait study: --restarts %ld restarts the walkers' searches: it needs "
                    "--optimise (the default without --quick)\n", restarts);
    return GAIT_EXIT_USAGE;
  }
#ifdef GAIT_SOURCE_DIR
  /* run from outside the source tree without --models-dir / --data: the
     built-in models and data of the tree this tool was built from, said so */
  {
    int bi = 0;
    if (!mdir_given) {
      mdir = gu_default_dir(mdir, GAIT_SOURCE_DIR "/models", &bi);
      if (bi)
        fprintf(stderr, "gait study: no ./models here: the built-in models in %s\n", mdir);
    }
    if (!data_given) {
      data = gu_default_dir(data, GAIT_SOURCE_DIR "/data", &bi);
      if (bi)
        fprintf(stderr, "gait study: no ./data here: the built-in data in %s\n", data);
    }
  }
#endif
  /* the reference data the figures draw, before any work (else they would be
     drawn without it, at the end) */
  {
    char err[1300];
    if (study_data_check(data, err, sizeof err)) {
      fprintf(stderr, "gait study: --data %s: %s\n", data, err);
      return GAIT_EXIT_USAGE;
    }
  }
  /* models: every file read, and the names told apart, before any work (a
     bad file or a repeated name found after the first walker's search would
     cost its minutes, and two models of one name would write the same
     files and checkpoint) */
  char list[1024], paths[8][1024];
  snprintf(list, sizeof list, "%s", models);
  int np = 0;
  char *save = NULL;
  for (char *name = strtok_r(list, ",", &save); name; name = strtok_r(NULL, ",", &save)) {
    if (np >= 8) {
      fprintf(stderr, "gait study: --models: at most 8 models\n");
      return GAIT_EXIT_USAGE;
    }
    char *path = paths[np];
    if (strchr(name, '/') || strstr(name, ".yaml"))
      snprintf(path, sizeof paths[np], "%s", name);
    else {
      /* DIR/NAME.yaml; when there is none, a model's name (flexible_ankle)
         finds its file (flexible-ankle.yaml) */
      snprintf(path, sizeof paths[np], "%s/%s.yaml", mdir, name);
      if (access(path, F_OK) != 0)
        for (char *p = path + strlen(mdir) + 1; *p && strcmp(p, ".yaml"); p++)
          if (*p == '_')
            *p = '-';
    }
    np++;
  }
  gm_model *ms[8] = {NULL}; /* the models read here are the ones studied */
  int rc = GAIT_EXIT_OK;
  for (int i = 0; i < np && rc == GAIT_EXIT_OK; i++) {
    char err[1024];
    ms[i] = malloc(sizeof *ms[i]);
    if (!ms[i]) {
      fprintf(stderr, "gait study: out of memory\n");
      rc = GAIT_EXIT_FAIL;
    } else if (gm_model_load(paths[i], ms[i], err, sizeof err)) {
      fprintf(stderr, "gait study: %s\n", err);
      rc = GAIT_EXIT_USAGE;
    }
    for (int j = 0; j < i && rc == GAIT_EXIT_OK; j++)
      if (!strcmp(ms[j]->name, ms[i]->name)) {
        fprintf(stderr, "gait study: %s: name '%s' is also %s's: the study names each "
                        "walker's files and checkpoint by its model's name, so the two "
                        "need different names (the model file's 'name')\n",
                paths[i], ms[i]->name, paths[j]);
        rc = GAIT_EXIT_USAGE;
      }
  }
  /* each walker's search checkpoints into DIR/checkpoints after every poll,
     so an interrupted study loses at most one poll (gait study --resume) */
  char ckdir[1100];
  snprintf(ckdir, sizeof ckdir, "%s/checkpoints", out);
  if (rc == GAIT_EXIT_OK && strlen(out) > 900) { /* its files' names would not fit */
    fprintf(stderr, "gait study: --out: a directory name of %zu characters (at most 900)\n",
            strlen(out));
    rc = GAIT_EXIT_USAGE;
  }
  if (rc == GAIT_EXIT_OK && gu_mkdir(out)) {
    fprintf(stderr, "gait study: --out %s: %s\n", out, strerror(errno));
    rc = GAIT_EXIT_USAGE;
  }
  if (rc == GAIT_EXIT_OK) { /* writable: found now, not when the first figure is drawn */
    char probe[1200];
    snprintf(probe, sizeof probe, "%s/report.html", out);
    if (gu_out_check(probe) && errno != EINVAL) {
      /* the report's own name (a directory there, say), or the directory */
      fprintf(stderr, "gait study: --out %s: %s: %s\n", out,
              errno == EISDIR ? probe : "cannot write into it", strerror(errno));
      rc = GAIT_EXIT_USAGE;
    }
  }
  int lock_fd = -1; /* one study or search at a time writes into a directory */
  if (rc == GAIT_EXIT_OK && (lock_fd = gu_dir_lock(out)) < 0) {
    fprintf(stderr, "gait study: --out %s: %s\n", out,
            errno == EWOULDBLOCK ? "another study or search is writing into this directory "
                                   "(it holds the directory's lock): wait for it to end, or "
                                   "give another --out"
                                 : strerror(errno));
    rc = GAIT_EXIT_USAGE;
  }
  if (rc == GAIT_EXIT_OK) {
    /* a study or search killed outright (SIGKILL) left its temporary files */
    const int nst = gu_clean_stale_tmp(out);
    if (nst > 0)
      fprintf(stderr, "gait study: removed %d temporary file(s) an interrupted run left in %s\n",
              nst, out);
  }
  if (rc == GAIT_EXIT_OK && !no_opt && gu_mkdir(ckdir)) {
    fprintf(stderr, "gait study: %s: %s\n", ckdir, strerror(errno));
    rc = GAIT_EXIT_USAGE;
  }
  /* an interrupt outside the searches (a walker's simulation, the outputs)
     removes the file being written and says so */
  gu_cleanup_arm("\ngait study: interrupted: the outputs written so far (the 'wrote' lines) "
                 "are whole, the rest not written (an earlier run's files of their names are "
                 "that run's); the searches' checkpoints are kept (--resume)\n");
  study_walker *w[8];
  int nw = 0;
  gobj_study_cfg ocfg = gobj_study_default_cfg(quick); /* every walker's search */
  ocfg.threads = (int)opt_threads;
  ocfg.ckpt_dir = ckdir;
  ocfg.resume = resume;
  ocfg.screen = screen;
  ocfg.screen_delta = screen_delta;
  ocfg.restarts = (int)restarts;
  ocfg.interrupt = gu_interrupt_flag();
  if (opt_evals > 0)
    ocfg.max_evals = opt_evals;
  /* every checkpoint a resume would read, before any walker runs (a damaged
     last one was found after the others' searches) */
  for (int i = 0; i < np && rc == GAIT_EXIT_OK && resume && !no_opt; i++) {
    char err[1024];
    if (gobj_study_check_resume(ms[i], &o, &ocfg, err, sizeof err)) {
      fprintf(stderr, "gait study: %s\n", err);
      rc = GAIT_EXIT_USAGE;
    }
  }
  for (int i = 0; i < np && rc == GAIT_EXIT_OK; i++) {
    const char *path = paths[i];
    w[nw] = calloc(1, sizeof *w[nw]);
    char err[1024];
    if (!w[nw]) {
      rc = GAIT_EXIT_FAIL;
      break;
    }
    gu_interrupt_arm(); /* Ctrl-C, SIGTERM: the search stops after its current poll */
    char note[2200];
    snprintf(note, sizeof note, "\ngait study: interrupted: stopping after the current poll (a "
             "second signal stops at once); to continue, the same command with --resume (the "
             "searches' checkpoints are in %s)\n", ckdir);
    gu_interrupt_note(note);
    const int failed = study_run_loaded(ms[i], &o, no_opt ? NULL : gobj_study_optimise, &ocfg,
                                        w[nw], err, sizeof err);
    gu_interrupt_disarm();
    if (failed == -2) {
      fprintf(stderr, "gait study: %s\n  to continue the study: the same command with --resume "
                      "(the searches' checkpoints are in %s)\n", err, ckdir);
      free(w[nw]);
      rc = 128 + (int)*ocfg.interrupt;
      break;
    }
    if (failed) {
      fprintf(stderr, "gait study: %s\n", err);
      free(w[nw]);
      rc = failed == -3 ? GAIT_EXIT_FAIL : GAIT_EXIT_USAGE; /* -3: a write failed */
      break;
    }
    if (*ocfg.interrupt) { /* came after the search, while the walker was simulated */
      fprintf(stderr, "gait study: interrupted after %s\n  to continue the study: the same "
                      "command with --resume (the searches' checkpoints are in %s)\n",
              path, ckdir);
      study_walker_free(w[nw]);
      free(w[nw]);
      rc = 128 + (int)*ocfg.interrupt;
      break;
    }
    printf("%s: %s, simulated %.2f s (%s), distance %.2f m, fatigue %.4g MPa s\n", w[nw]->name,
           w[nw]->gait, w[nw]->t[w[nw]->n - 1], w[nw]->sim_status, w[nw]->distance,
           w[nw]->fatigue_total);
    if (w[nw]->opt && w[nw]->opt->message[0])
      printf("  %s\n", w[nw]->opt->message);
    fflush(stdout); /* each walker's line as it finishes, also into a file or pipe */
    nw++;
  }
  if (rc == GAIT_EXIT_OK) {
    printf("writing %s:\n", out);
    const int nfail = study_write_all(out, w, nw, &o, data, stdout);
    if (nfail) {
      fprintf(stderr, "gait study: %d output(s) could not be written (listed above)\n", nfail);
      rc = GAIT_EXIT_FAIL;
    }
  }
  for (int i = 0; i < nw; i++) {
    study_walker_free(w[i]);
    free(w[i]);
  }
  for (int i = 0; i < np; i++)
    free(ms[i]);
  if (lock_fd >= 0)
    close(lock_fd);
  return rc;
}

const gait_command gait_cmd_study = {"study", "the thesis's study: figures, tables, report",
                                     run};
