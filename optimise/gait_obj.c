/* gait_obj.c — the walker's objectives for the pattern search (gait_obj.h). */
#include "gait_obj.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gu_progress.h"
#include "gu_util.h"
#include "rt_musc.h"
#include "rt_sim.h"

/* Thesis convention (hip + = extension, knee + = flexion, ankle + =
 * dorsiflexion), rad.  Hip (the thigh's absolute angle when hip_absolute): 115
 * deg flexion to 30 deg extension; knee: 5 deg hyperextension to 140 deg
 * flexion; ankle: 50 deg plantarflexion to 30 deg dorsiflexion (Winter 2009 /
 * clinical ranges of motion, rounded outward). */
const gobj_range gobj_joint_range[3] = {
  {-2.0071, 0.5236}, /* hip   -115 .. +30 deg */
  {-0.0873, 2.4435}, /* knee    -5 .. 140 deg */
  {-0.8727, 0.5236}, /* ankle  -50 .. +30 deg */
};

static const char *const JN[3] = {"hip", "knee", "ankle"};

gobj_def gobj_default_def(void)
{
  gobj_def d;
  memset(&d, 0, sizeof d);
  d.mode = GOBJ_PHI;
  d.t_end = 10.0;
  d.muscle_solver = MS_EXACT;
  d.plant = NULL;
  d.phase0 = 0.25;
  d.use_joint[0] = d.use_joint[1] = d.use_joint[2] = 1;
  d.use_spring = 1;
  return d;
}

const char *gobj_mode_name(gobj_mode m)
{
  switch (m) {
  case GOBJ_PHI: return "phi";
  case GOBJ_PITCH: return "pitch";
  case GOBJ_VEL: return "velocity";
  case GOBJ_JOINTS: return "joints";
  }
  return "?";
}

static int traj_generic(const gm_trajectory *T)
{
  for (int j = 0; j < 3; j++)
    if (!strcmp(T->joint, JN[j]))
      return j;
  return -1;
}

static int add_var(gobj_problem *P, gobj_kind k, int traj, int harm, const char *name,
                   double x0, double lo, double hi, double scale, char *err, size_t errlen)
{
  if (P->n >= GOBJ_MAXVAR) {
    snprintf(err, errlen, "more than %d search variables", GOBJ_MAXVAR);
    return -1;
  }
  if (!(x0 >= lo && x0 <= hi)) {
    snprintf(err, errlen,
             "%s: the start value %.6g is outside the bounds [%.6g, %.6g] (docs/optimise.md)",
             name, x0, lo, hi);
    return -1;
  }
  gobj_var *v = &P->var[P->n];
  v->kind = k;
  v->traj = traj;
  v->harm = harm;
  snprintf(v->name, sizeof v->name, "%s", name);
  v->lo = lo;
  v->hi = hi;
  v->scale = scale;
  P->x0[P->n] = x0;
  P->lo[P->n] = lo;
  P->hi[P->n] = hi;
  P->scale[P->n] = scale;
  P->n++;
  return 0;
}

/* Most and least anatomical angle (thesis convention) of trajectory T (its
 * first GOBJ_NHARM harmonics) over one period: theta + offset * sign on a
 * grid of 256 points. */
static void traj_extent(const gm_trajectory *T, double *mn, double *mx)
{
  *mn = INFINITY;
  *mx = -INFINITY;
  const int N = 256, nh = T->nharm < GOBJ_NHARM ? T->nharm : GOBJ_NHARM;
  for (int i = 0; i < N; i++) {
    const double w = 6.283185307179586 * i / N;
    double th = T->c0 + T->offset * T->sign;
    for (int k = 0; k < nh; k++)
      th += T->a[k] * sin((k + 1) * w) + T->b[k] * cos((k + 1) * w);
    if (th < *mn)
      *mn = th;
    if (th > *mx)
      *mx = th;
  }
}

static double gain_hi(double x0) { return x0 > 0 ? 10.0 * x0 : 10.0; }
static double gain_scale_of(double x0) { return x0 > 0 ? x0 : 1.0; }

int gobj_problem_init(gobj_problem *P, const gm_model *m, const gobj_def *d, char *err,
                      size_t errlen)
{
  memset(P, 0, sizeof *P);
  P->def = *d;
  memcpy(&P->model, m, sizeof *m);
  P->ankle_body[0] = P->ankle_body[1] = -1;
  for (int b = 0; b < m->nbody; b++) {
    const gm_body *B = &m->bodies[b];
    if (!B->side)
      continue;
    if (B->joint == GM_JOINT_PASSIVE && !strcmp(B->joint_name + 2, "ankle"))
      P->ankle_body[B->side > 0 ? 0 : 1] = b;
  }
  if (!(d->t_end > 0) || !isfinite(d->t_end)) {
    snprintf(err, errlen, "simulated time %g: must be a finite number > 0", d->t_end);
    return -1;
  }
  char why[200];
  if (rt_sim_samples_check(d->t_end, m->sim.out_rate, why, sizeof why) ||
      rt_sim_grid_check(d->t_end, m->sim.out_rate, why, sizeof why)) { /* every run */
    snprintf(err, errlen, "simulated time: %s", why);
    return -1;
  }
  P->limits = rt_verdict_limits_for(rt_verdict_prosthetic(m), d->t_end);
  char nm[32];
  if (d->mode == GOBJ_PHI) {
    for (int t = 0; t < m->ntraj; t++) {
      const gm_trajectory *T = &m->traj[t];
      const int j = traj_generic(T);
      if (j < 0 || !d->use_joint[j])
        continue;
      /* a trajectory of a joint that is not driven (a welded or passive
         ankle) moves nothing: not a variable */
      if (T->nbody < 1 || m->bodies[T->body[0]].joint != GM_JOINT_DRIVEN)
        continue;
      const gobj_range R = gobj_joint_range[j];
      const double amp = 0.5 * (R.hi - R.lo);
      double a[GOBJ_NHARM] = {0}, b[GOBJ_NHARM] = {0};
      for (int k = 0; k < GOBJ_NHARM && k < T->nharm; k++) {
        a[k] = T->a[k];
        b[k] = T->b[k];
      }
      double mn, mx;
      traj_extent(T, &mn, &mx);
      if (mn < R.lo || mx > R.hi) {
        snprintf(err, errlen,
                 "%s: the start trajectory of the %s spans [%.4f, %.4f] rad, outside the "
                 "joint range [%.4f, %.4f] (docs/optimise.md)",
                 m->path, JN[j], mn, mx, R.lo, R.hi);
        return -1;
      }
      snprintf(nm, sizeof nm, "%s.c0", JN[j]);
      if (add_var(P, GOBJ_V_C0, t, 0, nm, T->c0, R.lo, R.hi, 1.0, err, errlen))
        return -1;
      for (int k = 0; k < GOBJ_NHARM; k++) {
        snprintf(nm, sizeof nm, "%s.a%d", JN[j], k + 1);
        if (add_var(P, GOBJ_V_A, t, k, nm, a[k], -amp, amp, 1.0, err, errlen))
          return -1;
      }
      for (int k = 0; k < GOBJ_NHARM; k++) {
        snprintf(nm, sizeof nm, "%s.b%d", JN[j], k + 1);
        if (add_var(P, GOBJ_V_B, t, k, nm, b[k], -amp, amp, 1.0, err, errlen))
          return -1;
      }
    }
    if (d->use_spring && P->ankle_body[0] >= 0) {
      const gm_body *B = &m->bodies[P->ankle_body[0]];
      /* stiffness 10..2000 N m/rad in steps of 100 Δ; damping 0..20 N m s/rad
         in steps of Δ; rest angle within ±20 deg in steps of Δ rad */
      if (add_var(P, GOBJ_V_SPRING_K, -1, 0, "ankle.k", B->spring_k, 10.0, 2000.0, 100.0, err,
                  errlen) ||
          add_var(P, GOBJ_V_SPRING_C, -1, 0, "ankle.c", B->spring_c, 0.0, 20.0, 1.0, err,
                  errlen) ||
          add_var(P, GOBJ_V_SPRING_REST, -1, 0, "ankle.rest", B->spring_rest, -0.3491, 0.3491,
                  1.0, err, errlen))
        return -1;
    }
  } else if (d->mode == GOBJ_JOINTS) {
    for (int t = 0; t < m->ntraj; t++) {
      const int j = traj_generic(&m->traj[t]);
      if (j < 0)
        continue;
      const double kp = m->ctrl.kp[t], kd = m->ctrl.kd[t];
      snprintf(nm, sizeof nm, "%s.kp", JN[j]);
      if (add_var(P, GOBJ_V_KP, t, 0, nm, kp, 0.0, gain_hi(kp), gain_scale_of(kp), err, errlen))
        return -1;
      snprintf(nm, sizeof nm, "%s.kd", JN[j]);
      if (add_var(P, GOBJ_V_KD, t, 0, nm, kd, 0.0, gain_hi(kd), gain_scale_of(kd), err, errlen))
        return -1;
    }
  } else {
    const int pitch = d->mode == GOBJ_PITCH;
    const double g1 = pitch ? m->ctrl.kp_pitch : m->ctrl.kp_vel;
    const double g2 = pitch ? m->ctrl.ki_pitch : m->ctrl.ki_vel;
    if (add_var(P, pitch ? GOBJ_V_KP_PITCH : GOBJ_V_KP_VEL, -1, 0, pitch ? "kp_pitch" : "kp_vel",
                g1, 0.0, gain_hi(g1), gain_scale_of(g1), err, errlen) ||
        add_var(P, pitch ? GOBJ_V_KI_PITCH : GOBJ_V_KI_VEL, -1, 0, pitch ? "ki_pitch" : "ki_vel",
                g2, 0.0, gain_hi(g2), gain_scale_of(g2), err, errlen))
      return -1;
  }
  if (P->n == 0) {
    snprintf(err, errlen, "%s: no search variables (the model has none of the selected ones)",
             m->path);
    return -1;
  }
  return 0;
}

void gobj_apply(const gobj_problem *P, const double *x, gm_model *mo)
{
  memcpy(mo, &P->model, sizeof *mo);
  for (int i = 0; i < P->n; i++) {
    const gobj_var *v = &P->var[i];
    gm_trajectory *T = v->traj >= 0 ? &mo->traj[v->traj] : NULL;
    if (T && (v->kind == GOBJ_V_C0 || v->kind == GOBJ_V_A || v->kind == GOBJ_V_B) &&
        T->nharm < GOBJ_NHARM) {
      for (int k = T->nharm; k < GOBJ_NHARM; k++)
        T->a[k] = T->b[k] = 0.0;
      T->nharm = GOBJ_NHARM;
    }
    switch (v->kind) {
    case GOBJ_V_C0: T->c0 = x[i]; break;
    case GOBJ_V_A: T->a[v->harm] = x[i]; break;
    case GOBJ_V_B: T->b[v->harm] = x[i]; break;
    case GOBJ_V_SPRING_K:
    case GOBJ_V_SPRING_C:
    case GOBJ_V_SPRING_REST:
      for (int s = 0; s < 2; s++) {
        if (P->ankle_body[s] < 0)
          continue;
        gm_body *B = &mo->bodies[P->ankle_body[s]];
        if (v->kind == GOBJ_V_SPRING_K)
          B->spring_k = x[i];
        else if (v->kind == GOBJ_V_SPRING_C)
          B->spring_c = x[i];
        else
          B->spring_rest = x[i];
      }
      break;
    case GOBJ_V_KP: mo->ctrl.kp[v->traj] = x[i]; break;
    case GOBJ_V_KD: mo->ctrl.kd[v->traj] = x[i]; break;
    case GOBJ_V_KP_PITCH: mo->ctrl.kp_pitch = x[i]; break;
    case GOBJ_V_KI_PITCH: mo->ctrl.ki_pitch = x[i]; break;
    case GOBJ_V_KP_VEL: mo->ctrl.kp_vel = x[i]; break;
    case GOBJ_V_KI_VEL: mo->ctrl.ki_vel = x[i]; break;
    }
  }
}

/* ---- per-worker context ------------------------------------------------- */

struct gobj_ctx {
  gm_model m;                 /* the candidate's model */
  rt_sim_model sm;
  rt_sim_result r;
  rt_musc mus[2];             /* per muscle solver [MS_EXACT, MS_IPOPT]: the legs' problems */
  int mus_ok[2];              /* mus[k] built */
  int sim_ok;                 /* simulation model built */
  int have_start;             /* r.y_start holds the last recorded run's start */
  gu_progress *progress;      /* muscle stage's progress line, or NULL */
  char err[256];
};

/* The legs' muscle problems for one solver, built on first use (the muscle
 * geometry is the model's and does not change between candidates). */
static rt_musc *leg_muscles(gobj_ctx *c, ms_method method, char *err, size_t errlen)
{
  if (!c->mus_ok[method]) {
    rt_musc_def d = rt_musc_default_def();
    d.method = method;
    if (rt_musc_init(&c->mus[method], &c->m, &d, rt_musc_sim_column, &c->sm, err, errlen))
      return NULL;
    c->mus_ok[method] = 1;
  }
  return &c->mus[method];
}

gobj_ctx *gobj_ctx_new(const gobj_problem *P)
{
  gobj_ctx *c = calloc(1, sizeof *c);
  if (!c)
    return NULL;
  memcpy(&c->m, &P->model, sizeof c->m);
  if (rt_sim_model_init(&c->sm, &c->m, P->def.plant, c->err, sizeof c->err) == 0 &&
      leg_muscles(c, MS_EXACT, c->err, sizeof c->err))
    c->sim_ok = 1;
  return c;
}

void gobj_ctx_free(gobj_ctx *c)
{
  if (!c)
    return;
  for (int k = 0; k < 2; k++)
    if (c->mus_ok[k])
      rt_musc_free(&c->mus[k]);
  rt_sim_result_free(&c->r);
  free(c);
}

void gobj_ctx_set_progress(gobj_ctx *c, gu_progress *p) { c->progress = p; }

uint64_t gobj_identity(const gobj_problem *P)
{
  const gobj_def *d = &P->def;
  /* The objective's version: raised whenever the code gives another f for
   * the same x, model file and settings, so that a checkpoint holding the
   * older values is refused rather than resumed with the two mixed.
   * 2: runs shorter than 10 s judged by the verdict's window (08d43d7);
   * 3: a fall while settling penalised by when it fell. */
  uint64_t h = gu_fnv1a(GU_FNV_INIT, "gait-obj 3", 10);
  h = gu_fnv1a(h, &P->model.file_hash, sizeof P->model.file_hash);
  const int iv[7] = {(int)d->mode, (int)d->muscle_solver, d->use_joint[0], d->use_joint[1],
                     d->use_joint[2], d->use_spring, P->model.ctrl.enabled};
  h = gu_fnv1a(h, iv, sizeof iv);
  const double dv[2] = {d->t_end, d->phase0};
  h = gu_fnv1a(h, dv, sizeof dv);
  const char *plant = d->plant ? d->plant : "";
  h = gu_fnv1a(h, plant, strlen(plant) + 1);
  /* every trajectory's coefficients as the search starts from them: the ones
     not searched are not in x0, and `--start FILE` replaces them (a resume
     with another --start would mix two objectives in one search) */
  for (int j = 0; j < P->model.ntraj; j++) {
    const gm_trajectory *t = &P->model.traj[j];
    h = gu_fnv1a(h, &t->nharm, sizeof t->nharm);
    h = gu_fnv1a(h, &t->c0, sizeof t->c0);
    h = gu_fnv1a(h, t->a, sizeof(double) * (size_t)t->nharm);
    h = gu_fnv1a(h, t->b, sizeof(double) * (size_t)t->nharm);
  }
  return h ? h : 1;
}

/* ---- evaluation ---------------------------------------------------------- */

/* Saturated relative distance of value from [lo, hi]: 0 inside, e/(1+e)
 * outside with e = distance / s; 1 when the value is not a number. */
static double excess(double v, double lo, double hi, double s)
{
  if (!isfinite(v))
    return 1.0;
  double e = 0;
  if (v < lo)
    e = (lo - v) / s;
  else if (v > hi)
    e = (v - hi) / s;
  return e / (1.0 + e);
}

/* Summed verdict excess over the checks other than "no fall" (P_stab covers
 * falls), each in [0, 1]: V in [0, 6]. */
static double verdict_excess(const rt_sim_result *r, const rt_verdict *v,
                             const rt_verdict_limits *L)
{
  double V = 0;
  /* heel strikes: missing ones and same-foot repeats, relative to the minimum */
  int rep = 0;
  {
    int i = 0, j = 0, last = -1;
    while (i < r->nhs[0] || j < r->nhs[1]) {
      const int f = (j >= r->nhs[1] || (i < r->nhs[0] && r->hs[0][i] < r->hs[1][j])) ? 0 : 1;
      if (f == last)
        rep++;
      last = f;
      if (f == 0)
        i++;
      else
        j++;
    }
  }
  const double nh = r->nhs[0] + r->nhs[1];
  const double hs_min = L->min_heel_strikes;
  {
    double e = (nh < hs_min ? hs_min - nh : 0) / hs_min + rep / hs_min;
    V += e / (1.0 + e);
  }
  const double sw = L->stance_hi - L->stance_lo;
  V += fmax(excess(v->stance_frac[0], L->stance_lo, L->stance_hi, sw),
            excess(v->stance_frac[1], L->stance_lo, L->stance_hi, sw));
  V += excess(v->mean_speed, L->v_lo, L->v_hi, L->v_hi - L->v_lo);
  const double rw = L->rate_hi - L->rate_lo;
  V += fmax(excess(v->rate_min, L->rate_lo, L->rate_hi, rw),
            excess(v->rate_max, L->rate_lo, L->rate_hi, rw));
  V += excess(fmax(v->grf_peak_bw[0], v->grf_peak_bw[1]), 0, L->grf_max_bw, L->grf_max_bw);
  for (int i = 0; i < v->ncheck; i++)
    if (!strcmp(v->c[i].name, "joint torques"))
      V += excess(v->c[i].value, 0, 1.0, 1.0);
  return V;
}

static double range_excess(const gm_model *m)
{
  double ex = 0;
  for (int t = 0; t < m->ntraj; t++) {
    const gm_trajectory *T = &m->traj[t];
    const int j = traj_generic(T);
    if (j < 0)
      continue;
    double mn, mx;
    traj_extent(T, &mn, &mx);
    if (mn < gobj_joint_range[j].lo)
      ex += gobj_joint_range[j].lo - mn;
    if (mx > gobj_joint_range[j].hi)
      ex += mx - gobj_joint_range[j].hi;
  }
  return ex;
}

double gobj_evaluate(const gobj_problem *P, gobj_ctx *c, const double *x, ms_method method,
                     gobj_eval *e)
{
  return gobj_evaluate_from(P, c, x, method, NULL, e);
}

int gobj_ctx_start(const gobj_ctx *c, double *y, int max)
{
  if (!c->have_start || c->r.ny > max)
    return 0;
  memcpy(y, c->r.y_start, sizeof(double) * (size_t)c->r.ny);
  return c->r.ny;
}

double gobj_evaluate_from(const gobj_problem *P, gobj_ctx *c, const double *x,
                          ms_method method, const double *y_start, gobj_eval *e)
{
  memset(e, 0, sizeof *e);
  c->have_start = 0;
  e->status = OPT_EVAL_OK;
  const double T = P->def.t_end;
  if (!c->sim_ok) {
    e->status = OPT_EVAL_FATAL;
    e->f = NAN;
    snprintf(e->message, sizeof e->message, "simulation model: %.140s", c->err);
    return e->f;
  }
  gobj_apply(P, x, &c->m);
  /* joints outside the human range: not simulated, worse than any run */
  e->range_excess = range_excess(&c->m);
  if (e->range_excess > 0) {
    e->status = OPT_EVAL_PENALISED;
    e->p_stab = T;
    e->f = GOBJ_W_RANGE * (T + 1.0 + e->range_excess);
    e->J = NAN;
    e->sim_status = RT_SIM_BAD_INPUT;
    snprintf(e->message, sizeof e->message, "trajectory %.4f rad outside the joint range",
             e->range_excess);
    return e->f;
  }
  char err[256];
  if (rt_sim_model_init(&c->sm, &c->m, P->def.plant, err, sizeof err)) {
    /* a candidate the simulation cannot be built for (e.g. a parameter the
       builder rejects) is a failed candidate, not a broken search */
    e->status = OPT_EVAL_PENALISED;
    e->p_stab = T;
    e->f = GOBJ_W_RANGE * (T + 1.0);
    e->sim_status = RT_SIM_BAD_INPUT;
    snprintf(e->message, sizeof e->message, "%.150s", err);
    return e->f;
  }
  rt_sim_opts o = rt_sim_opts_default(&c->m);
  o.t_end = T;
  o.phase0 = P->def.phase0;
  o.progress = 0;
  rt_sim_result *r = &c->r;
  rt_sim_result_free(r);
  memset(r, 0, sizeof *r);
  if (y_start) {
    o.settle = 0.0; /* the recorded run starts from the given state */
    rt_sim_run_from(&c->sm, &o, y_start, r);
  } else {
    rt_sim_run(&c->sm, &o, r);
  }
  c->have_start = r->status != RT_SIM_BAD_INPUT && !r->settle_fell;
  e->sim_status = r->status;
  e->t_final = r->t_final;
  e->settle_fell = r->settle_fell;
  e->settle_t = r->settle_t;
  if (r->status != RT_SIM_DONE && r->settle_fell) {
    /* a fall while settling is earlier than any fall in the recorded run:
       P_stab = T + the settling it missed, continuous with a fall at t = 0 */
    const double missed = r->settled - r->settle_t;
    e->p_stab = T + (missed > 0 ? missed : 0.0);
    snprintf(e->message, sizeof e->message, "%s while settling, at %.3f of %.1f s",
             rt_sim_status_str(r->status), r->settle_t, r->settled);
  } else if (r->status != RT_SIM_DONE) {
    const double tf = r->status == RT_SIM_BAD_INPUT ? 0.0 : r->t_final;
    e->p_stab = T - tf > 0 ? T - tf : 0.0;
    snprintf(e->message, sizeof e->message, "%s at t = %.3f s", rt_sim_status_str(r->status),
             r->t_final);
  }
  rt_verdict v;
  rt_verdict_eval(r, &P->limits, &v);
  e->walks = v.walks;
  e->speed = v.mean_speed;
  e->distance = v.distance;
  e->verdict_excess = r->nsamp >= 2 ? verdict_excess(r, &v, &P->limits) : 6.0;
  /* the objective proper */
  double J = 0;
  const rt_sim_model *sm = &c->sm;
  if (P->def.mode == GOBJ_PHI) {
    rt_musc *mu = leg_muscles(c, method, err, sizeof err);
    if (!mu) {
      e->status = OPT_EVAL_FATAL;
      e->f = NAN;
      snprintf(e->message, sizeof e->message, "muscle solver: %.140s", err);
      return e->f;
    }
    rt_musc_reset(mu); /* no warm start carried from another evaluation */
    /* the whole run per leg (rt_musc_run: Ipopt as batched NLPs); a progress
       line (the certificate's) counts the legs as they are solved */
    mu->on_leg = c->progress ? gu_progress_count : NULL;
    mu->on_leg_user = c->progress;
    if (c->progress)
      gu_progress_update(c->progress, 0, RT_MUSC_NLEG, NULL);
    if (rt_musc_run_sim(mu, r, NULL, NULL) < 0) {
      e->status = OPT_EVAL_FATAL;
      e->f = NAN;
      snprintf(e->message, sizeof e->message, "muscle solver: out of memory");
      return e->f;
    }
    long ns = 0;
    for (int s = 0; s < RT_MUSC_NLEG; s++)
      ns += (long)r->nsamp * (mu->leg[s].pb != NULL);
    const double fat = rt_musc_fatigue(mu);
    const long bad = rt_musc_failures(mu);
    e->fatigue = fat;
    e->muscle_bad = bad;
    e->muscle_samples = ns;
    /* distance floor 0.05 m/s x t_end: standing still is not a cheap gait */
    const double dmin = 0.05 * T;
    J = fat / (e->distance > dmin ? e->distance : dmin);
  } else {
    for (int k = 0; k + 1 < r->nsamp; k++) {
      const rt_sim_sample *a = &r->s[k], *b = &r->s[k + 1];
      double ya = 0, yb = 0;
      if (P->def.mode == GOBJ_PITCH) {
        ya = (a->theta1 - a->theta1_des) * (a->theta1 - a->theta1_des);
        yb = (b->theta1 - b->theta1_des) * (b->theta1 - b->theta1_des);
      } else if (P->def.mode == GOBJ_VEL) {
        const double vd = sm->ctrl.p.v_des;
        ya = (a->trunk_v - vd) * (a->trunk_v - vd);
        yb = (b->trunk_v - vd) * (b->trunk_v - vd);
      } else {
        for (int s = 0; s < 2; s++)
          for (int j = 0; j < 3; j++) {
            const int q = sm->ctrl.coord[s][j];
            if (q < 0)
              continue;
            ya += (a->q_des[s][j] - a->q[q]) * (a->q_des[s][j] - a->q[q]);
            yb += (b->q_des[s][j] - b->q[q]) * (b->q_des[s][j] - b->q[q]);
          }
      }
      J += 0.5 * (ya + yb) * (b->t - a->t);
    }
  }
  e->J = J;
  const double mus = e->muscle_samples ? (double)e->muscle_bad / e->muscle_samples : 0.0;
  double f = J + GOBJ_W_STAB * e->p_stab + GOBJ_W_VERDICT * e->verdict_excess + GOBJ_W_MUSCLE * mus;
  if (!isfinite(f))
    f = GOBJ_W_RANGE * (T + 1.0); /* e.g. a non-finite tracking integral */
  e->f = f;
  if (r->status != RT_SIM_DONE || !v.walks || e->muscle_bad > 0) {
    e->status = OPT_EVAL_PENALISED;
    if (!e->message[0])
      snprintf(e->message, sizeof e->message, "%s",
               !v.walks ? "fails the walking verdict" : "muscle samples not solved");
  }
  return f;
}

/* ---- opt_problem glue ---------------------------------------------------- */

double gobj_opt_f(const double *x, void *user, opt_eval_info *info)
{
  const gobj_problem *P = user;
  gobj_eval e;
  gobj_evaluate_from(P, info->ctx, x, P->def.muscle_solver, info->center, &e);
  if (info->center_out && !info->center) {
    const int ny = gobj_ctx_start(info->ctx, info->center_out, RT_SIM_MAXY);
    if (ny > 0) {
      for (int i = ny; i < RT_SIM_MAXY; i++)
        info->center_out[i] = 0.0;
      info->center_written = 1;
    }
  }
  info->status = e.status;
  if (e.message[0])
    snprintf(info->message, sizeof info->message, "%s", e.message);
  return e.f;
}

void *gobj_opt_ctx_create(int worker, void *user)
{
  (void)worker;
  return gobj_ctx_new(user);
}

void gobj_opt_ctx_destroy(void *ctx, void *user)
{
  (void)user;
  gobj_ctx_free(ctx);
}

opt_problem gobj_opt_problem(const gobj_problem *P)
{
  opt_problem p = opt_default_problem();
  p.n = P->n;
  p.x0 = P->x0;
  p.lower = P->lo;
  p.upper = P->hi;
  p.scale = P->scale;
  p.f = gobj_opt_f;
  p.user = (void *)P;
  p.ctx_create = gobj_opt_ctx_create;
  p.ctx_destroy = gobj_opt_ctx_destroy;
  /* screened polling pays only when an evaluation settles first: a
     candidate is screened by its recorded run alone, from the state the
     base point settled to */
  p.center_size = P->model.sim.settle > 0 ? RT_SIM_MAXY : 0;
  return p;
}
