/* gait_obj_study.c — the study's optimisation hook (gait_obj_study.h). */
#include "gait_obj_study.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gait_obj.h"

gobj_study_cfg gobj_study_default_cfg(int quick)
{
  gobj_study_cfg c;
  c.threads = 1;
  c.screen = 0;
  c.screen_delta = GOBJ_SCREEN_DELTA;
  c.restarts = 0;
  c.interrupt = NULL;
  c.quick = quick;
  c.max_evals = quick ? -1 : 0; /* -1: 1 + 2n, set once n is known */
  c.ckpt_dir = NULL;
  c.resume = 0;
  return c;
}

typedef struct hook_user {
  const gobj_problem *P;
  study_opt_out *out;
} hook_user;

/* The objective, also recording every evaluation's value in its eval_id's slot
 * (distinct slots per evaluation: no two workers write the same one). */
static double hook_f(const double *x, void *user, opt_eval_info *info)
{
  hook_user *u = user;
  const double f = gobj_opt_f(x, (void *)u->P, info);
  if (info->eval_id >= 0 && info->eval_id < STUDY_MAXHIST) {
    u->out->hist_obj[info->eval_id] = f;
    u->out->hist_eval[info->eval_id] = info->eval_id;
    u->out->hist_poll[info->eval_id] = info->poll;
  }
  return f;
}

static void *hook_ctx_create(int worker, void *user)
{
  return gobj_opt_ctx_create(worker, (void *)((hook_user *)user)->P);
}

static void hook_ctx_destroy(void *ctx, void *user)
{
  gobj_opt_ctx_destroy(ctx, (void *)((hook_user *)user)->P);
}

/* The walker's problem and search settings, as the study runs them (the
 * checkpoint path in ckpt [1200] when cfg has a directory).  0, or 1 with
 * why in err. */
static int study_search(const gm_model *m, const study_opts *o, const gobj_study_cfg *cfg,
                        gobj_problem *P, opt_problem *p, opt_settings *s, char *ckpt,
                        char *err, size_t errlen)
{
  gobj_def d = gobj_default_def();
  d.mode = GOBJ_PHI;
  d.t_end = cfg->quick ? 3.0 : o->t_end;
  d.phase0 = o->phase0;
  d.plant = o->plant;
  d.use_spring = 1; /* a passive ankle's k, c and rest angle too (thesis 4.1.5.1) */
  if (gobj_problem_init(P, m, &d, err, errlen))
    return 1;
  *p = gobj_opt_problem(P);
  *s = opt_default_settings();
  s->delta_min = cfg->quick ? 0.0625 : 0.0025;
  s->threads = cfg->threads > 0 ? cfg->threads : 1;
  s->screen = cfg->screen && p->center_size > 0;
  s->screen_delta = cfg->screen_delta;
  s->restarts = cfg->restarts;
  s->interrupt = cfg->interrupt;
  s->max_evals = cfg->max_evals < 0 ? 1 + 2L * P->n : cfg->max_evals;
  if (cfg->ckpt_dir) {
    snprintf(ckpt, 1200, "%s/%s.ckpt", cfg->ckpt_dir, m->name);
    s->checkpoint = ckpt;
    s->resume = cfg->resume;
    s->identity = gobj_identity(P); /* another model file or run length: refused */
  }
  return 0;
}

int gobj_study_check_resume(const gm_model *m, const study_opts *o, const gobj_study_cfg *cfg,
                            char *err, size_t errlen)
{
  if (!cfg->ckpt_dir || !cfg->resume)
    return 0;
  gobj_problem *P = malloc(sizeof *P);
  int rc = -1;
  opt_problem p;
  opt_settings s;
  char ckpt[1200];
  if (!P)
    snprintf(err, errlen, "out of memory");
  else if (study_search(m, o, cfg, P, &p, &s, ckpt, err, errlen))
    rc = 0; /* the search would not run: the study says so in its turn */
  else if (opt_checkpoint_values(&p, &s, NULL, 0, err, (int)errlen) >= 0)
    rc = 0; /* none (starts afresh) or one this search resumes */
  free(P);
  return rc;
}

int gobj_study_optimise(const gm_model *m, const rt_sim_model *sm, const study_opts *o,
                        void *user, study_opt_out *out)
{
  const gobj_study_cfg dflt = gobj_study_default_cfg(0);
  const gobj_study_cfg *cfg = user ? user : &dflt;
  memset(out, 0, sizeof *out);
  out->ncoef = study_coef_get(sm, out->coef);
  gobj_problem *P = malloc(sizeof *P);
  if (!P) {
    snprintf(out->message, sizeof out->message, "optimisation not run: out of memory");
    return 1;
  }
  char err[256];
  opt_problem p;
  opt_settings s;
  char ckpt[1200];
  if (study_search(m, o, cfg, P, &p, &s, ckpt, err, sizeof err)) {
    snprintf(out->message, sizeof out->message, "optimisation not run: %.200s", err);
    free(P);
    return 1;
  }
  hook_user hu = {P, out};
  p.f = hook_f;
  p.user = &hu;
  p.ctx_create = hook_ctx_create;
  p.ctx_destroy = hook_ctx_destroy;
  char label[96];
  snprintf(label, sizeof label, "study: %s", m->name);
  s.progress = -1; /* a progress line per walker on a terminal */
  s.progress_label = label;
  double x[GOBJ_MAXVAR];
  opt_result r;
  for (long k = 0; k < STUDY_MAXHIST; k++)
    out->hist_eval[k] = -1;
  const opt_status st = opt_search(&p, &s, x, &r);
  if (st == OPT_ERR_IO || st == OPT_ERR_INPUT || st == OPT_INTERRUPTED) {
    snprintf(out->message, sizeof out->message, "%.240s", r.message);
    free(P);
    return st == OPT_INTERRUPTED ? -2 : st == OPT_ERR_IO ? -3 : -1;
  }
  if (r.resumed && s.checkpoint) {
    /* the earlier sessions' evaluations, from the checkpoint's evaluated
       points (this session's are recorded already, the same values) */
    double *f = malloc(sizeof(double) * STUDY_MAXHIST);
    char msg[256] = "out of memory";
    const long nf = f ? opt_checkpoint_values(&p, &s, f, STUDY_MAXHIST, msg, (int)sizeof msg) : -1;
    if (nf < 0) { /* the history would be incomplete: an error, not a silent gap */
      snprintf(out->message, sizeof out->message, "objective history: %.220s", msg);
      free(f);
      free(P);
      return -1;
    }
    for (long k = 0; k < nf && k < STUDY_MAXHIST; k++)
      if (out->hist_eval[k] < 0) {
        out->hist_obj[k] = f[k];
        out->hist_eval[k] = k;
        out->hist_poll[k] = -1;
      }
    free(f);
  }
  out->nhist = r.evals < STUDY_MAXHIST ? (int)r.evals : STUDY_MAXHIST;
  out->obj0 = out->nhist > 0 ? out->hist_obj[0] : NAN;
  out->obj1 = r.f;
  out->converged = st == OPT_CONVERGED;
  out->restarts_max = s.restarts;
  out->restarts = r.restarts;
  const int ok = st == OPT_CONVERGED || (st == OPT_MAX_EVALS && r.accepted > 0);
  if (ok) {
    gm_model *mo = malloc(sizeof *mo);
    if (!mo) {
      free(P);
      snprintf(out->message, sizeof out->message, "optimisation not used: out of memory");
      return 1;
    }
    gobj_apply(P, x, mo);
    int k = 0;
    static const char *const jn[3] = {"hip", "knee", "ankle"};
    for (int j = 0; j < 3; j++) {
      if (!sm->ctrl.have[j])
        continue;
      const int t = gm_model_traj(mo, jn[j]);
      const gm_trajectory *T = t >= 0 ? &mo->traj[t] : NULL;
      out->coef[k++] = T ? T->c0 : 0.0;
      for (int h = 0; h < 5; h++)
        out->coef[k++] = T && h < T->nharm ? T->a[h] : 0.0;
      for (int h = 0; h < 5; h++)
        out->coef[k++] = T && h < T->nharm ? T->b[h] : 0.0;
    }
    if (P->ankle_body[0] >= 0) {
      const gm_body *B = &mo->bodies[P->ankle_body[0]];
      out->have_spring = 1;
      out->spring[0] = B->spring_k;
      out->spring[1] = B->spring_c;
      out->spring[2] = B->spring_rest;
    }
    free(mo);
    out->ncoef = k;
    out->ran = 1;
  }
  char screened[96] = "";
  if (cfg->screen)
    snprintf(screened, sizeof screened, s.screen ? ", %ld screened" : ", unscreened: no settling",
             r.screens);
  if (s.restarts > 0) {
    const size_t len = strlen(screened);
    snprintf(screened + len, sizeof screened - len, ", %ld of %d restarts", r.restarts,
             s.restarts);
  }
  snprintf(out->message, sizeof out->message,
           "%spattern search over %d variables (%.3g s runs, delta 0.25 -> %.4g): %s, %ld "
           "evaluations%s, %ld polls, %ld accepted; f %.6g -> %.6g%s",
           ok ? "" : "optimisation not used: ", P->n, P->def.t_end, s.delta_min, opt_status_name(st),
           r.evals, screened, r.polls, r.accepted, out->obj0, out->obj1,
           r.f_status == OPT_EVAL_PENALISED ? " (penalised: the answer fails the walking verdict)"
                                            : "");
  free(P);
  return ok ? 0 : 1;
}
