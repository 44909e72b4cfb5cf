/* cmd_simulate.c — `gait simulate`: run one walker and judge whether it walks. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "gait_cli.h"
#include "gu_progress.h"
#include "rt_musc.h"
#include "gm_model.h"
#include "gu_util.h"
#include "rt_sim_run.h"
#include "rt_verdict.h"

static void usage(FILE *f)
{
  fprintf(f,
          "usage: gait simulate --model FILE [options]\n\n"
          "Forward-dynamics walking simulation (BDF stepper) and the walking verdict\n"
          "(no fall, at least 16 alternating heel strikes in 10 s, stance fraction, speed\n"
          "and clock rate over the last 7 s, peak vertical force, joint torques).  A run\n"
          "of T < 10 s needs ceil(1.6 T) heel strikes, at least 2, and one under 7 s is\n"
          "judged whole, as the optimiser judges its runs.\n\n"
          "  --model FILE        model file (models/normal.yaml, ...)\n"
          "  --time T            simulated time, s (default: the file's t_end)\n"
          "  --out DIR           write samples.csv (the output samples), events.csv (heel\n"
          "                      strikes, toe-offs) and summary.json into DIR\n"
          "                      (docs/outputs.md has every column and key)\n"
          "  --rtol R            relative tolerance (default: the file's)\n"
          "  --atol A            absolute tolerance (default: the file's)\n"
          "  --plant KIND        generated | numeric (default: generated when built in)\n"
          "  --klu               KLU linear solver (analytic Newton matrix)\n"
          "  --newton KIND       analytic | differences (default: analytic on the\n"
          "                      generated plant)\n"
          "  --phase P           initial pattern phase of the right leg (default 0.25)\n"
          "  --settle T          walk T s unrecorded first and start the recorded run\n"
          "                      from that run's state at the start phase (on the\n"
          "                      limit cycle); 0 = from the pattern (default: the\n"
          "                      file's simulation.settle)\n"
          "  --settle-phase P    pattern phase the settling run starts from (default\n"
          "                      0.25; the recorded run starts at --phase)\n"
          "  --muscle-solver S   exact (default) | ipopt: muscle force distribution\n"
          "  --no-muscles        skip the muscle force distribution and fatigue\n"
          "  --quiet             print only the verdict line (summary.json, with --out,\n"
          "                      has the rest)\n"
          "exit status: 0 walks, 1 ran but does not walk (fell / failed a check) or its\n"
          "             muscles could not carry some samples' torques, 2 bad usage or input\n");
}

/* Muscle results of a run: forces per sample and muscle, fatigue rate per leg. */
typedef struct sim_muscles {
  int on;               /* 0: not computed (--no-muscles) */
  int nm;               /* gm_model.nmuscle */
  double *F;            /* nsamp x nm, N (NaN where a leg's solve failed) */
  double *rate;         /* nsamp x 2, Eq. 5.6 rate per leg */
  double fatigue;       /* Eq. 5.10 total over both legs */
  double phi;           /* fatigue / distance, Eq. 5.11 */
  long failures;        /* leg-samples not solved */
  double sigp[GM_MAX_MUSCLES], share[GM_MAX_MUSCLES];
  const char *solver;
  double stress_unit;   /* Pa per unit */
} sim_muscles;

/* Distribute every sample's joint torques over the model's muscles. */
static int run_muscles(const gm_model *m, const rt_sim_model *sm, const rt_sim_result *r,
                       double distance, ms_method method, int progress, sim_muscles *out)
{
  rt_musc mu;
  rt_musc_def def = rt_musc_default_def();
  def.method = method;
  char err[512];
  if (rt_musc_init(&mu, m, &def, rt_musc_sim_column, (void *)sm, err, sizeof err)) {
    fprintf(stderr, "gait simulate: %s\n", err);
    return -1;
  }
  out->on = 1;
  out->nm = m->nmuscle;
  out->solver = method == MS_IPOPT ? "ipopt" : "exact";
  out->stress_unit = def.stress_unit;
  out->F = malloc(sizeof(double) * (size_t)(r->nsamp > 0 ? r->nsamp : 1) * (size_t)(out->nm ? out->nm : 1));
  out->rate = malloc(sizeof(double) * (size_t)(r->nsamp > 0 ? r->nsamp : 1) * 2);
  if (!out->F || !out->rate) {
    rt_musc_free(&mu);
    free(out->F);
    free(out->rate);
    out->F = out->rate = NULL;
    fprintf(stderr, "gait simulate: out of memory\n");
    return -1;
  }
  gu_progress pr;
  if (progress)
    gu_progress_start(&pr, method == MS_IPOPT ? "muscles (ipopt)" : "muscles", "legs");
  else
    gu_progress_start_on(&pr, NULL, "", "");
  /* the run per leg (rt_musc_run: Ipopt as batched NLPs), counted by legs */
  gu_progress_update(&pr, 0, 2, NULL);
  mu.on_leg = gu_progress_count;
  mu.on_leg_user = &pr;
  const long rc = rt_musc_run_sim(&mu, r, out->F, out->rate);
  gu_progress_end(&pr);
  if (rc < 0) {
    rt_musc_free(&mu);
    free(out->F);
    free(out->rate);
    out->F = out->rate = NULL;
    fprintf(stderr, "gait simulate: out of memory\n");
    return -1;
  }
  out->fatigue = rt_musc_fatigue(&mu);
  out->phi = ms_phi(out->fatigue, distance);
  out->failures = rt_musc_failures(&mu);
  rt_musc_breakdown(&mu, 0, out->sigp);
  rt_musc_breakdown(&mu, 1, out->share);
  for (int s = 0; s < RT_MUSC_NLEG; s++)
    if (mu.leg[s].pb && ms_stats_nbad(&mu.leg[s].st))
      ms_stats_print(&mu.leg[s].st, stderr, s ? "left leg muscles" : "right leg muscles");
  rt_musc_free(&mu);
  return 0;
}

/* Coordinate i's name in the samples' columns: the free root's x, y, pitch,
 * then each joint's name from the model file. */
static const char *coord_name(const gm_model *m, const rt_sim_model *sm, int i)
{
  switch (sm->plant.ckind[i]) {
  case RT_COORD_ROOT_X: return "x";
  case RT_COORD_ROOT_Y: return "y";
  case RT_COORD_ROOT_PITCH: return "pitch";
  default: return m->bodies[sm->plant.cgm[i]].joint_name;
  }
}

static int coord_is_length(const rt_sim_model *sm, int i)
{
  return sm->plant.ckind[i] == RT_COORD_ROOT_X || sm->plant.ckind[i] == RT_COORD_ROOT_Y;
}

/* events.csv: every heel strike and toe-off of the recorded run, in time
 * order (a tie: right foot first, heel strike first). */
static int write_events(const char *dir, const rt_sim_result *r)
{
  char path[1024];
  snprintf(path, sizeof path, "%s/events.csv", dir);
  gu_out o;
  if (gu_out_open(&o, path)) {
    fprintf(stderr, "gait simulate: %s: %s\n", path, strerror(errno));
    return -1;
  }
  fprintf(o.f, "t_s,foot,event\n");
  int k[2][2] = {{0, 0}, {0, 0}}; /* [foot][0 heel strike, 1 toe-off] next */
  for (;;) {
    int bs = -1, be = -1;
    double bt = INFINITY;
    for (int s = 0; s < 2; s++)
      for (int e = 0; e < 2; e++) {
        const int n = e ? r->nto[s] : r->nhs[s];
        if (k[s][e] < n) {
          const double t = e ? r->to[s][k[s][e]] : r->hs[s][k[s][e]];
          if (t < bt) {
            bt = t;
            bs = s;
            be = e;
          }
        }
      }
    if (bs < 0)
      break;
    fprintf(o.f, "%.6f,%s,%s\n", bt, bs ? "left" : "right", be ? "toe_off" : "heel_strike");
    k[bs][be]++;
  }
  if (gu_out_commit(&o)) {
    fprintf(stderr, "gait simulate: %s: %s\n", path, strerror(errno));
    return -1;
  }
  return 0;
}

static int write_outputs(const char *dir, const gm_model *m, const rt_sim_model *sm,
                         const rt_sim_result *r, const rt_verdict *v, const sim_muscles *mus)
{
  char path[1024]; /* dir: made by run() before the simulation */
  gu_out o;
  const int n = sm->nq;
  /* an earlier run's set goes first: a write that fails below leaves part of
     this run's set, never this run's files beside an earlier run's */
  static const char *const set[3] = {"samples.csv", "events.csv", "summary.json"};
  for (int k = 0; k < 3; k++) {
    snprintf(path, sizeof path, "%s/%s", dir, set[k]);
    gu_remove_regular(path);
  }
  snprintf(path, sizeof path, "%s/samples.csv", dir);
  if (gu_out_open(&o, path)) {
    fprintf(stderr, "gait simulate: %s: %s\n", path, strerror(errno));
    return -1;
  }
  /* named columns with their units (docs/outputs.md): q_<coordinate>_<unit>, ... */
  fprintf(o.f, "t_s");
  for (int i = 0; i < n; i++)
    fprintf(o.f, ",q_%s_%s", coord_name(m, sm, i), coord_is_length(sm, i) ? "m" : "rad");
  for (int i = 0; i < n; i++)
    fprintf(o.f, ",qd_%s_%s", coord_name(m, sm, i), coord_is_length(sm, i) ? "m_s" : "rad_s");
  static const char *const jn[3] = {"hip", "knee", "ankle"};
  for (int s = 0; s < 2; s++)
    for (int j = 0; j < 3; j++)
      fprintf(o.f, ",%s_%s_des_rad", s ? "l" : "r", jn[j]);
  fprintf(o.f, ",t_ofs_s,theta1_rad,theta1_des_rad");
  for (int i = 0; i < n; i++)
    fprintf(o.f, ",tau_%s_%s", coord_name(m, sm, i), coord_is_length(sm, i) ? "N" : "Nm");
  for (int h = 0; h < sm->plant.nheld; h++)
    fprintf(o.f, ",weld_%s_Nm", m->bodies[sm->plant.held_gm[h]].joint_name);
  fprintf(o.f, ",grf_r_x_N,grf_r_y_N,grf_l_x_N,grf_l_y_N");
  for (int c = 0; c < sm->plant.ncontact; c++)
    fprintf(o.f, ",%s_fx_N,%s_fy_N,%s_x_m,%s_y_m", m->contacts[c].name, m->contacts[c].name,
            m->contacts[c].name, m->contacts[c].name);
  fprintf(o.f, ",trunk_x_m,trunk_v_m_s,pitch_rad");
  if (mus->on) {
    for (int i = 0; i < mus->nm; i++)
      fprintf(o.f, ",F_%s_N", m->muscles[i].name);
    for (int i = 0; i < mus->nm; i++)
      fprintf(o.f, ",sigma_%s_MPa", m->muscles[i].name);
    fprintf(o.f, ",fatigue_rate_r_MPa,fatigue_rate_l_MPa");
  }
  fputc('\n', o.f);
  for (int k = 0; k < r->nsamp; k++) {
    const rt_sim_sample *s = &r->s[k];
    fprintf(o.f, "%.6f", s->t);
    for (int i = 0; i < n; i++)
      fprintf(o.f, ",%.9g", s->q[i]);
    for (int i = 0; i < n; i++)
      fprintf(o.f, ",%.9g", s->qd[i]);
    for (int sd = 0; sd < 2; sd++)
      for (int j = 0; j < 3; j++)
        fprintf(o.f, ",%.9g", s->q_des[sd][j]);
    fprintf(o.f, ",%.9g,%.9g,%.9g", s->t_ofs, s->theta1, s->theta1_des);
    for (int i = 0; i < n; i++)
      fprintf(o.f, ",%.9g", s->tau[i]);
    for (int h = 0; h < sm->plant.nheld; h++)
      fprintf(o.f, ",%.9g", s->weld[h]);
    fprintf(o.f, ",%.9g,%.9g,%.9g,%.9g", s->foot_f[0][0], s->foot_f[0][1], s->foot_f[1][0],
            s->foot_f[1][1]);
    for (int c = 0; c < sm->plant.ncontact; c++)
      fprintf(o.f, ",%.9g,%.9g,%.9g,%.9g", s->f[c][0], s->f[c][1], s->cpos[c][0],
              s->cpos[c][1]);
    fprintf(o.f, ",%.9g,%.9g,%.9g", s->trunk_x, s->trunk_v, s->pitch);
    if (mus->on) {
      const double *F = mus->F + (size_t)k * mus->nm;
      for (int i = 0; i < mus->nm; i++)
        fprintf(o.f, ",%.9g", F[i]);
      for (int i = 0; i < mus->nm; i++)
        fprintf(o.f, ",%.9g", F[i] / m->muscles[i].pcsa / mus->stress_unit);
      fprintf(o.f, ",%.9g,%.9g", mus->rate[2 * k], mus->rate[2 * k + 1]);
    }
    fputc('\n', o.f);
  }
  if (gu_out_commit(&o)) {
    fprintf(stderr, "gait simulate: %s: %s\n", path, strerror(errno));
    return -1;
  }
  if (write_events(dir, r))
    return -1;
  snprintf(path, sizeof path, "%s/summary.json", dir);
  if (gu_out_open(&o, path)) {
    fprintf(stderr, "gait simulate: %s: %s\n", path, strerror(errno));
    return -1;
  }
  FILE *f = o.f;
  fputs("{\n  ", f);
  gu_json_kstr(f, "model", m->name, ",\n  ");
  gu_json_kstr(f, "plant", sm->plant.kind, ",\n  ");
  gu_json_kstr(f, "status", rt_sim_status_str(r->status), ",\n  ");
  gu_json_kstr(f, "message", r->message, ",\n  ");
  gu_json_knum(f, "t_final", "%.6f", r->t_final, ",\n  ");
  gu_json_knum(f, "settled_s", "%.6f", r->settled, ",\n  ");
  /* how far the settling got: settled_s, or where the walker fell in it */
  gu_json_knum(f, "settle_t", "%.6f", r->settle_fell ? r->settle_t : r->settled, ",\n");
  fprintf(f, "  \"settle_fell\": %s,\n  \"walks\": %s,\n  ", r->settle_fell ? "true" : "false",
          v->walks ? "true" : "false");
  gu_json_knum(f, "distance_m", "%.6f", v->distance, ",\n  ");
  gu_json_knum(f, "mean_speed_mps", "%.6f", v->mean_speed, ",\n  ");
  fputs("\"stance_fraction\": {", f);
  gu_json_knum(f, "right", "%.4f", v->stance_frac[0], ", ");
  gu_json_knum(f, "left", "%.4f", v->stance_frac[1], "},\n");
  for (int s = 0; s < 2; s++) {
    fprintf(f, "  \"%s_heel_strikes\": [", s ? "left" : "right");
    for (int k = 0; k < r->nhs[s]; k++)
      fprintf(f, "%s%.4f", k ? ", " : "", r->hs[s][k]);
    fprintf(f, "],\n  \"%s_toe_offs\": [", s ? "left" : "right");
    for (int k = 0; k < r->nto[s]; k++)
      fprintf(f, "%s%.4f", k ? ", " : "", r->to[s][k]);
    fprintf(f, "],\n");
  }
  if (mus->on) {
    fputs("  \"muscles\": {", f);
    gu_json_kstr(f, "solver", mus->solver, ", ");
    gu_json_kstr(f, "stress_unit", "MPa", ", ");
    gu_json_knum(f, "fatigue", "%.9g", mus->fatigue, ", ");
    gu_json_knum(f, "phi", "%.9g", mus->phi, ", ");
    fprintf(f, "\"failed_leg_samples\": %ld,\n    \"per_muscle\": [", mus->failures);
    for (int i = 0; i < mus->nm; i++) {
      fputs(i ? ",\n      {" : "\n      {", f);
      gu_json_kstr(f, "name", m->muscles[i].name, ", ");
      gu_json_knum(f, "int_sigma3", "%.9g", mus->sigp[i], ", ");
      gu_json_knum(f, "share", "%.9g", mus->share[i], "}");
    }
    fprintf(f, "]},\n");
  } else {
    fputs("  \"muscles\": null,\n", f); /* --no-muscles, or a model without muscles */
  }
  fprintf(f, "  \"checks\": [\n");
  for (int i = 0; i < v->ncheck; i++) {
    fputs("    {", f);
    gu_json_kstr(f, "name", v->c[i].name, ", ");
    fprintf(f, "\"pass\": %s, ", v->c[i].pass ? "true" : "false");
    gu_json_knum(f, "value", "%.6g", v->c[i].value, ", ");
    gu_json_knum(f, "lo", "%.6g", v->c[i].lo, ", ");
    gu_json_knum(f, "hi", "%.6g", v->c[i].hi, ", ");
    gu_json_kstr(f, "detail", v->c[i].detail, i + 1 < v->ncheck ? "},\n" : "}\n");
  }
  fprintf(o.f, "  ],\n  \"stepper\": {\"steps\": %ld, \"residuals\": %ld, \"jacobians\": %ld, "
               "\"factorizations\": %ld, \"wall_s\": %.4f}\n}\n",
          r->steps, r->res_evals, r->jac_evals, r->factorizations, r->wall);
  if (gu_out_commit(&o)) {
    fprintf(stderr, "gait simulate: %s: %s\n", path, strerror(errno));
    return -1;
  }
  return 0;
}

/* the options that take a value (a flag that is none of these nor a switch
   is unknown, whatever follows it) */
static int takes_value(const char *a)
{
  static const char *const V[] = {"--model", "--out", "--plant", "--newton", "--muscle-solver",
                                  "--time", "--rtol", "--atol", "--phase", "--settle-phase",
                                  "--settle"};
  for (size_t k = 0; k < sizeof V / sizeof V[0]; k++)
    if (!strcmp(a, V[k]))
      return 1;
  return 0;
}

static int run(int argc, char **argv)
{
  const char *model = NULL, *out = NULL, *plant = NULL, *newton = NULL;
  double t_end = -1, rtol = -1, atol = -1, phase = 0.25, settle = -1, settle_phase = -1;
  int quiet = 0, klu = 0, muscles = 1;
  ms_method msolver = MS_EXACT;
  int solver_given = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *val = i + 1 < argc && !gu_is_option(argv[i + 1]) ? argv[i + 1] : NULL;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      usage(stdout);
      return GAIT_EXIT_OK;
    } else if (!strcmp(a, "--quiet")) {
      quiet = 1;
      continue;
    } else if (!strcmp(a, "--klu")) {
      klu = 1;
      continue;
    } else if (!strcmp(a, "--no-muscles")) {
      muscles = 0;
      continue;
    }
    if (!takes_value(a)) {
      fprintf(stderr, "gait simulate: unknown option '%s' (see --help)\n", a);
      return GAIT_EXIT_USAGE;
    }
    if (!val) {
      fprintf(stderr, "gait simulate: %s needs a value (see --help)\n", a);
      return GAIT_EXIT_USAGE;
    }
    i++;
    double *dst = NULL;
    if (!strcmp(a, "--model"))
      model = val;
    else if (!strcmp(a, "--out"))
      out = val;
    else if (!strcmp(a, "--plant"))
      plant = val;
    else if (!strcmp(a, "--newton"))
      newton = val;
    else if (!strcmp(a, "--muscle-solver")) {
      solver_given = 1;
      if (!strcmp(val, "exact"))
        msolver = MS_EXACT;
      else if (!strcmp(val, "ipopt"))
        msolver = MS_IPOPT;
      else {
        fprintf(stderr, "gait simulate: --muscle-solver: '%s' is not exact or ipopt\n", val);
        return GAIT_EXIT_USAGE;
      }
    }
    else if (!strcmp(a, "--time"))
      dst = &t_end;
    else if (!strcmp(a, "--rtol"))
      dst = &rtol;
    else if (!strcmp(a, "--atol"))
      dst = &atol;
    else if (!strcmp(a, "--phase"))
      dst = &phase;
    else if (!strcmp(a, "--settle-phase"))
      dst = &settle_phase;
    else if (!strcmp(a, "--settle")) {
      if (gu_parse_double(val, &settle) || !(settle >= 0.0) || !isfinite(settle) ||
          !GM_SETTLE_OK(settle)) {
        fprintf(stderr, "gait simulate: --settle: '%s' is not 0 (no settling) or a finite number "
                "of at least %g s (the settling run samples at %g Hz)\n", val,
                1.0 / GM_SETTLE_RATE, (double)GM_SETTLE_RATE);
        return GAIT_EXIT_USAGE;
      }
    }
    else {
      fprintf(stderr, "gait simulate: unknown option '%s' (see --help)\n", a);
      return GAIT_EXIT_USAGE;
    }
    /* phases in [0, 1), rtol in (0, 1) as simulation.rtol in a model file, others > 0 */
    const int is_phase = dst == &phase || dst == &settle_phase, below1 = is_phase || dst == &rtol;
    if (dst && (gu_parse_double(val, dst) || !(*dst > 0 || is_phase) || (below1 && !(*dst < 1)) ||
                (is_phase && !(*dst >= 0)))) {
      fprintf(stderr, "gait simulate: %s: '%s' is not a valid value (%s)\n", a, val,
              is_phase ? "0 <= phase < 1" : dst == &rtol ? "0 < rtol < 1, as simulation.rtol "
              "in a model file" : "a finite number > 0");
      return GAIT_EXIT_USAGE;
    }
  }
  if (!model) {
    fprintf(stderr, "gait simulate: --model FILE is required (see --help)\n");
    return GAIT_EXIT_USAGE;
  }
  if (newton && strcmp(newton, "analytic") && strcmp(newton, "differences")) {
    fprintf(stderr, "gait simulate: --newton: '%s' is not analytic or differences\n", newton);
    return GAIT_EXIT_USAGE;
  }
  static gm_model m;
  static rt_sim_model sm;
  char err[512];
  if (gm_model_load(model, &m, err, sizeof err)) {
    fprintf(stderr, "%s\n", err);
    return GAIT_EXIT_USAGE;
  }
  if (rt_sim_model_init(&sm, &m, plant, err, sizeof err)) {
    fprintf(stderr, "gait simulate: %s\n", err);
    return GAIT_EXIT_USAGE;
  }
  /* muscles: the option (--no-muscles) and the model's (none: said, not
     printed as Phi = 0) */
  const int distribute = muscles && m.nmuscle > 0;
  if (distribute) { /* the muscle model checked before the run, not after it */
    rt_musc mu;
    rt_musc_def def = rt_musc_default_def();
    if (rt_musc_init(&mu, &m, &def, rt_musc_sim_column, (void *)&sm, err, sizeof err)) {
      fprintf(stderr, "gait simulate: %s\n", err);
      return GAIT_EXIT_USAGE;
    }
    rt_musc_free(&mu);
  }
  if (out && strlen(out) > 1000) { /* its files' names would not fit */
    fprintf(stderr, "gait simulate: --out: a directory name of %zu characters (at most 1000)\n",
            strlen(out));
    return GAIT_EXIT_USAGE;
  }
  if (out && gu_mkdir(out)) { /* before the run, not after it */
    fprintf(stderr, "gait simulate: --out %s: %s\n", out, strerror(errno));
    return GAIT_EXIT_USAGE;
  }
  rt_sim_opts o = rt_sim_opts_default(&m);
  if (solver_given && !muscles) {
    fprintf(stderr, "gait simulate: --muscle-solver chooses the solver of the muscle force "
                    "distribution, which --no-muscles skips\n");
    return GAIT_EXIT_USAGE;
  }
  if (settle_phase >= 0.0 && !((settle >= 0.0 ? settle : o.settle) > 0.0)) {
    fprintf(stderr, "gait simulate: --settle-phase sets where a settling run starts, and this "
                    "run does not settle (%s)\n",
            settle >= 0.0 ? "--settle 0" : "the file's simulation.settle is 0");
    return GAIT_EXIT_USAGE;
  }
  if (t_end > 0)
    o.t_end = t_end;
  if (rtol > 0)
    o.rtol = rtol;
  if (atol > 0)
    o.atol = atol;
  o.phase0 = phase;
  if (settle >= 0.0)
    o.settle = settle;
  if (settle_phase >= 0.0)
    o.settle_phase = settle_phase;
  o.klu = klu;
  o.newton = !newton ? 0 : !strcmp(newton, "analytic") ? 2 : 1;
  o.progress = !quiet && gu_stderr_is_tty();
  static rt_sim_result r;
  rt_sim_run(&sm, &o, &r);
  if (r.status == RT_SIM_BAD_INPUT) {
    fprintf(stderr, "gait simulate: %s\n", r.message);
    rt_sim_result_free(&r);
    return GAIT_EXIT_USAGE;
  }
  rt_verdict_limits L = rt_verdict_limits_for(rt_verdict_prosthetic(&m), o.t_end);
  rt_verdict v;
  rt_verdict_eval(&r, &L, &v);
  if (!quiet) {
    if (r.settle_fell)
      printf("%s (%s plant): %s while settling, at %.3f of %.1f s: no recorded run (this "
             "start does not reach the walker's limit cycle; try another --phase or --settle "
             "0)\n", m.name, sm.plant.kind, rt_sim_status_str(r.status), r.settle_t, r.settled);
    else
      printf("%s (%s plant): %s at t = %.3f s, distance %.2f m\n", m.name, sm.plant.kind,
             rt_sim_status_str(r.status), r.t_final, v.distance);
    if (r.settled > 0 && !r.settle_fell)
      printf("  started on the limit cycle: after %.1f s of settling from the pattern start "
             "(%.2f s wall)\n", r.settled, r.settle_wall);
    for (int i = 0; i < v.ncheck; i++)
      printf("  [%s] %-20s %s\n", v.c[i].pass ? "pass" : "FAIL", v.c[i].name, v.c[i].detail);
    printf("  stepper: %ld steps, %ld residuals, %ld Jacobians, %ld factorisations, %.2f s wall\n",
           r.steps, r.res_evals, r.jac_evals, r.factorizations, r.wall);
  }
  sim_muscles mus;
  memset(&mus, 0, sizeof mus);
  if (distribute && run_muscles(&m, &sm, &r, v.distance, msolver, !quiet, &mus)) {
    rt_sim_result_free(&r);
    return GAIT_EXIT_USAGE;
  }
  char phi[48] = "none (no distance walked)";
  if (isfinite(mus.phi))
    snprintf(phi, sizeof phi, "%.6g per m", mus.phi);
  if (mus.on && !quiet)
    printf("muscles (%s solver): fatigue %.6g MPa s, distance %.3f m, Phi = %s%s\n",
           mus.solver, mus.fatigue, v.distance, phi,
           mus.failures ? " (some samples not solved: see above; the fatigue integral bridges "
                          "them)" : "");
  else if (muscles && !distribute && !quiet)
    printf("muscles: the model has none (legs.muscles): no fatigue or Phi\n");
  if (mus.failures)
    printf("verdict: %s, but %ld of %ld leg-samples of the muscles not solved (exit 1)\n",
           v.walks ? "WALKS" : "does not walk", mus.failures, 2L * r.nsamp);
  else
    printf("verdict: %s\n", v.walks ? "WALKS" : "does not walk");
  int rc = v.walks ? GAIT_EXIT_OK : GAIT_EXIT_FAIL;
  if (mus.failures)
    rc = GAIT_EXIT_FAIL;
  if (out && write_outputs(out, &m, &sm, &r, &v, &mus)) {
    /* the run worked, its files did not get written (a full disk, a size
       limit): a failure, not bad usage */
    fprintf(stderr, "gait simulate: the outputs in %s are incomplete (exit 1)\n", out);
    rc = GAIT_EXIT_FAIL;
  }
  free(mus.F);
  free(mus.rate);
  rt_sim_result_free(&r);
  return rc;
}

const gait_command gait_cmd_simulate = {"simulate", "walking simulation and the walking verdict",
                                        run};
