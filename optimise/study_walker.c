/* study_walker.c — one walker's run for the study: simulation, segment
 * kinematics, torques, muscle forces and fatigue (see study.h). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cycle_avg.h"
#include "ms.h"
#include "rt_sim_run.h"
#include "rt_verdict.h"
#include "study.h"
#include "rt_musc.h"

study_opts study_default_opts(void)
{
  study_opts o;
  memset(&o, 0, sizeof o);
  o.t_end = 10.0;
  o.t_skip = 2.0;
  o.phase0 = 0.25;
  o.cycle_def = CYCLE_PATTERN;
  o.snap_dt = 0.1;
  o.nsnap = 15;
  o.plant = NULL;
  return o;
}

study_opts study_quick_opts(void)
{
  study_opts o = study_default_opts();
  o.t_end = 4.0;
  o.t_skip = 0.7;
  return o;
}

int study_optimise_unavailable(const gm_model *m, const rt_sim_model *sm, const study_opts *o,
                               void *user, study_opt_out *out)
{
  (void)m;
  (void)o;
  (void)user;
  memset(out, 0, sizeof *out);
  out->ran = 0;
  out->ncoef = study_coef_get(sm, out->coef);
  snprintf(out->message, sizeof out->message,
           "optimisation not run: the initial gait (--no-optimise, the default with --quick)");
  return 1;
}

int study_coef_get(const rt_sim_model *sm, double *coef)
{
  int k = 0;
  for (int j = 0; j < 3; j++) {
    if (!sm->ctrl.have[j])
      continue;
    const rt_traj *tr = &sm->ctrl.traj[j];
    coef[k++] = tr->c0;
    for (int h = 0; h < 5; h++)
      coef[k++] = h < tr->nh ? tr->a[h] : 0.0;
    for (int h = 0; h < 5; h++)
      coef[k++] = h < tr->nh ? tr->b[h] : 0.0;
  }
  return k;
}

int study_coef_set(rt_sim_model *sm, const double *coef, int ncoef)
{
  int k = 0;
  for (int j = 0; j < 3; j++)
    if (sm->ctrl.have[j])
      k += STUDY_NCOEF_JOINT;
  if (k != ncoef)
    return -1;
  k = 0;
  for (int j = 0; j < 3; j++) {
    if (!sm->ctrl.have[j])
      continue;
    rt_traj *tr = &sm->ctrl.traj[j];
    if (tr->nh < 5)
      tr->nh = 5;
    for (int h = 5; h < tr->nh; h++)
      tr->a[h] = tr->b[h] = 0.0;
    tr->c0 = coef[k++];
    for (int h = 0; h < 5; h++)
      tr->a[h] = coef[k++];
    for (int h = 0; h < 5; h++)
      tr->b[h] = coef[k++];
  }
  return 0;
}

int study_walker_alloc(study_walker *w, int n, int nbody, int nseg, int nj, int nmus)
{
  study_opt_out *keep = w->opt;
  memset(w, 0, sizeof *w);
  w->opt = keep;
  if (n < 1 || nbody > STUDY_MAXBODY || nseg > STUDY_MAXSEG || nj > STUDY_MAXJ ||
      nmus > STUDY_MAXMUS)
    return -1;
  w->n = n;
  w->nbody = nbody;
  w->nseg = nseg;
  w->nj = nj;
  w->nmus = nmus;
  int ok = 1;
#define A_(p, cnt)                                                                        \
  do {                                                                                    \
    (p) = calloc((size_t)(cnt) > 0 ? (size_t)(cnt) : 1, sizeof(double));                  \
    ok = ok && (p);                                                                       \
  } while (0)
  A_(w->t, n);
  A_(w->t_ofs, n);
  for (int s = 0; s < 2; s++) {
    for (int j = 0; j < 3; j++) {
      A_(w->ang[s][j], n);
      A_(w->trq[s][j], n);
      A_(w->qmodel[s][j], n);
    }
    for (int c = 0; c < 2; c++)
      A_(w->grf[s][c], n);
    for (int i = 0; i < nmus; i++)
      A_(w->force[s][i], n);
    A_(w->frate[s], n);
  }
  for (int c = 0; c < 3; c++)
    A_(w->root[c], n);
  A_(w->bcom, (size_t)n * nbody * 2);
  A_(w->bvcom, (size_t)n * nbody * 2);
  A_(w->bomega, (size_t)n * nbody);
  A_(w->seg, (size_t)n * nseg * 4);
  A_(w->jtau, (size_t)n * nj);
  A_(w->jqd, (size_t)n * nj);
#undef A_
  if (!ok) {
    study_walker_free(w);
    return -1;
  }
  return 0;
}

void study_walker_free(study_walker *w)
{
  free(w->t);
  free(w->t_ofs);
  for (int s = 0; s < 2; s++) {
    for (int j = 0; j < 3; j++) {
      free(w->ang[s][j]);
      free(w->trq[s][j]);
      free(w->qmodel[s][j]);
    }
    for (int c = 0; c < 2; c++)
      free(w->grf[s][c]);
    for (int i = 0; i < STUDY_MAXMUS; i++)
      free(w->force[s][i]);
    free(w->frate[s]);
    free(w->hs[s]);
  }
  for (int c = 0; c < 3; c++)
    free(w->root[c]);
  free(w->bcom);
  free(w->bvcom);
  free(w->bomega);
  free(w->seg);
  free(w->jtau);
  free(w->jqd);
  free(w->opt);
  memset(w, 0, sizeof *w);
}

/* World position of every effective body's frame origin (numeric tables). */
static void body_origins(const rt_plant *p, const rt_plant_out *po, double (*org)[2])
{
  const rt_crba_model *nm = &p->num;
  for (int e = 0; e < p->nbody; e++) {
    if (nm->parent[e] < 0) {
      const double c = cos(po->phi[e]), s = sin(po->phi[e]);
      org[e][0] = po->body_com[e][0] - (c * nm->com[e][0] - s * nm->com[e][1]);
      org[e][1] = po->body_com[e][1] - (s * nm->com[e][0] + c * nm->com[e][1]);
    } else {
      const int a = nm->parent[e];
      const double c = cos(po->phi[a]), s = sin(po->phi[a]);
      org[e][0] = org[a][0] + c * nm->jpos[e][0] - s * nm->jpos[e][1];
      org[e][1] = org[a][1] + s * nm->jpos[e][0] + c * nm->jpos[e][1];
    }
  }
}

static void local_to_world(const double *org, double phi, const double *loc, double *out)
{
  const double c = cos(phi), s = sin(phi);
  out[0] = org[0] + c * loc[0] - s * loc[1];
  out[1] = org[1] + s * loc[0] + c * loc[1];
}

/* Count / fill the stick-figure segments of one sample. */
static int stick_segments(const rt_plant *p, const rt_plant_out *po, double *seg, int *side)
{
  const rt_crba_model *nm = &p->num;
  double org[RT_PLANT_MAXB][2];
  body_origins(p, po, org);
  int ns = 0;
#define SEG_(ax, ay, bx, by, sd)                                                          \
  do {                                                                                    \
    if (ns < STUDY_MAXSEG) {                                                              \
      if (seg) {                                                                          \
        seg[ns * 4 + 0] = (ax);                                                           \
        seg[ns * 4 + 1] = (ay);                                                           \
        seg[ns * 4 + 2] = (bx);                                                           \
        seg[ns * 4 + 3] = (by);                                                           \
      }                                                                                   \
      if (side)                                                                           \
        side[ns] = (sd);                                                                  \
      ns++;                                                                               \
    }                                                                                     \
  } while (0)
  for (int e = 0; e < p->nbody; e++) {
    const int sd = p->model->bodies[p->body_gm[e]].side;
    int nchild = 0;
    for (int c = 0; c < p->nbody; c++)
      if (nm->parent[c] == e && p->model->bodies[p->body_gm[c]].side == sd && e > 0) {
        SEG_(org[e][0], org[e][1], org[c][0], org[c][1], sd);
        nchild++;
      }
    if (nchild)
      continue;
    int first = -1, last = -1;
    for (int c = 0; c < p->ncontact; c++)
      if (p->contact_body[c] == e) {
        double w[2];
        local_to_world(org[e], po->phi[e], nm->cpos[c], w);
        if (first < 0) {
          SEG_(org[e][0], org[e][1], w[0], w[1], sd);
          first = c;
        } else {
          double v[2];
          local_to_world(org[e], po->phi[e], nm->cpos[last], v);
          SEG_(v[0], v[1], w[0], w[1], sd);
        }
        last = c;
      }
    if (first >= 0) {
      double w[2];
      local_to_world(org[e], po->phi[e], nm->cpos[last], w);
      SEG_(w[0], w[1], org[e][0], org[e][1], sd);
      continue;
    }
    /* trunk / childless body: from its origin through twice its COM offset */
    const double tip[2] = {2.0 * nm->com[e][0], 2.0 * nm->com[e][1]};
    double w[2];
    local_to_world(org[e], po->phi[e], tip, w);
    SEG_(org[e][0], org[e][1], w[0], w[1], sd);
  }
#undef SEG_
  return ns;
}

/* Model coordinate of [side][joint] at sample s: free coord, held value, or NaN. */
typedef struct joint_src {
  int coord;   /* free coordinate, or -1 */
  int held;    /* held index, or -1 */
  double weld; /* rad, weld angle (welded without reaction) */
  int present; /* 0: no such joint */
} joint_src;

static joint_src find_joint(const gm_model *m, const rt_sim_model *sm, int side, int j)
{
  static const char *const jn[3] = {"hip", "knee", "ankle"};
  char name[GM_NAME_MAX];
  snprintf(name, sizeof name, "%s_%s", side ? "l" : "r", jn[j]);
  joint_src r = {-1, -1, NAN, 0};
  r.coord = rt_plant_coord(&sm->plant, name);
  if (r.coord >= 0) {
    r.present = 1;
    return r;
  }
  for (int h = 0; h < sm->plant.nheld; h++)
    if (!strcmp(m->bodies[sm->plant.held_gm[h]].joint_name, name)) {
      r.held = h;
      r.weld = sm->plant.held_value[h];
      r.present = 1;
      return r;
    }
  for (int b = 0; b < m->nbody; b++)
    if (!strcmp(m->bodies[b].joint_name, name)) {
      r.weld = m->bodies[b].weld_angle;
      r.present = 1;
    }
  return r;
}

/* Study group of each model muscle (its name without the r_/l_ side prefix),
 * adding new groups to w. */
static int muscle_groups(const gm_model *m, study_walker *w, int *group, char *err,
                         size_t errlen)
{
  for (int k = 0; k < m->nmuscle; k++) {
    const char *gname = m->muscles[k].name;
    if ((gname[0] == 'r' || gname[0] == 'l') && gname[1] == '_')
      gname += 2;
    int g = -1;
    for (int i = 0; i < w->nmus; i++)
      if (!strcmp(w->mus[i], gname))
        g = i;
    if (g < 0) {
      if (w->nmus >= STUDY_MAXMUS) {
        snprintf(err, errlen, "%s: more than %d muscle groups", m->name, STUDY_MAXMUS);
        return -1;
      }
      g = w->nmus++;
      snprintf(w->mus[g], GM_NAME_MAX, "%s", gname);
    }
    group[k] = g;
  }
  return 0;
}

int study_walker_run_sm(const gm_model *m, const rt_sim_model *sm, const study_opts *o,
                        int optimised, study_walker *w, char *err, size_t errlen)
{
  rt_sim_opts so = rt_sim_opts_default(m);
  so.t_end = o->t_end;
  so.phase0 = o->phase0;
  so.progress = 0;
  rt_sim_result *r = calloc(1, sizeof *r);
  rt_plant_out *po = malloc(sizeof *po);
  rt_musc *mus = calloc(1, sizeof *mus);
  int mus_ok = 0;
  if (!r || !po || !mus) {
    free(r);
    free(po);
    free(mus);
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  rt_sim_run(sm, &so, r);
  int rc = -1;
  if (r->status == RT_SIM_BAD_INPUT) {
    snprintf(err, errlen, "%s: %s", m->name, r->message);
    goto done;
  }
  if (r->nsamp < 2) {
    snprintf(err, errlen, "%s: the simulation produced %d samples", m->name, r->nsamp);
    goto done;
  }
  const rt_plant *p = &sm->plant;
  int side_tmp[STUDY_MAXSEG];
  double q0[RT_PLANT_MAXQ], qd0[RT_PLANT_MAXQ];
  memcpy(q0, r->s[0].q, sizeof q0);
  memcpy(qd0, r->s[0].qd, sizeof qd0);
  p->eval(p, q0, qd0, po);
  const int nseg = stick_segments(p, po, NULL, side_tmp);
  /* muscles first (group count) */
  study_walker tmpw;
  memset(&tmpw, 0, sizeof tmpw);
  int group[GM_MAX_MUSCLES];
  if (muscle_groups(m, &tmpw, group, err, errlen))
    goto done;
  {
    rt_musc_def md = rt_musc_default_def();
    if (rt_musc_init(mus, m, &md, rt_musc_sim_column, (void *)sm, err, errlen))
      goto done;
    mus_ok = 1;
  }
  if (study_walker_alloc(w, r->nsamp, p->nbody, nseg, sm->nq - 3, tmpw.nmus)) {
    snprintf(err, errlen, "%s: out of memory or too many bodies", m->name);
    goto done;
  }
  memcpy(w->mus, tmpw.mus, sizeof w->mus);
  memcpy(w->seg_side, side_tmp, sizeof w->seg_side);
  for (int i = 3; i < sm->nq; i++)
    w->jpassive[i - 3] = p->ckind[i] == RT_COORD_PASSIVE;
  snprintf(w->name, sizeof w->name, "%s", m->name);
  w->optimised = optimised;
  snprintf(w->gait, sizeof w->gait, "%s", optimised ? "optimised gait" : "initial gait");
  snprintf(w->sim_status, sizeof w->sim_status, "%s", rt_sim_status_str(r->status));
  snprintf(w->sim_message, sizeof w->sim_message, "%s", r->message);
  w->mass = p->total_mass;
  w->body_weight = sm->body_weight;
  w->period = sm->ctrl.period;
  w->left_phase = sm->ctrl.left_phase;
  w->t_skip = o->t_skip;
  for (int b = 0; b < p->nbody; b++) {
    w->bmass[b] = p->num.mass[b];
    w->bizz[b] = p->num.izz[b];
  }
  {
    for (int b = 0; b < m->nbody; b++)
      if (m->bodies[b].side && !strcmp(m->bodies[b].joint_name + 2, "ankle")) {
        if (m->bodies[b].joint == GM_JOINT_PASSIVE)
          w->ankle_kind = 1;
        else if (m->bodies[b].joint == GM_JOINT_WELD)
          w->ankle_kind = 2;
      }
    rt_verdict_limits L = rt_verdict_limits_for(rt_verdict_prosthetic(m), o->t_end);
    rt_verdict v;
    rt_verdict_eval(r, &L, &v);
    w->walks = v.walks;
    w->stance_frac[0] = v.stance_frac[0];
    w->stance_frac[1] = v.stance_frac[1];
  }
  for (int f = 0; f < 2; f++) {
    w->hs[f] = r->nhs[f] ? malloc(sizeof(double) * (size_t)r->nhs[f]) : NULL;
    if (r->nhs[f] && !w->hs[f]) {
      snprintf(err, errlen, "%s: out of memory for the heel strikes", m->name);
      goto done;
    }
    w->nhs[f] = r->nhs[f];
    if (w->nhs[f])
      memcpy(w->hs[f], r->hs[f], sizeof(double) * (size_t)w->nhs[f]);
  }
  joint_src js[2][3];
  for (int s = 0; s < 2; s++)
    for (int j = 0; j < 3; j++)
      js[s][j] = find_joint(m, sm, s, j);
  static const double ang_sign[3] = {1.0, -1.0, 1.0}; /* model -> Winter (knee + = flexion) */
  static const double trq_sign[3] = {-1.0, 1.0, -1.0}; /* model -> extensor-positive */
  const double R2D = 57.29577951308232;
  const double h = 1e-6;
  for (int k = 0; k < r->nsamp; k++) {
    const rt_sim_sample *smp = &r->s[k];
    w->t[k] = smp->t;
    w->t_ofs[k] = smp->t_ofs;
    for (int s = 0; s < 2; s++) {
      for (int j = 0; j < 3; j++) {
        const joint_src *J = &js[s][j];
        double q = NAN, tq = NAN;
        if (J->coord >= 0) {
          q = smp->q[J->coord];
          tq = smp->tau[J->coord];
        } else if (J->held >= 0) {
          q = J->weld;
          tq = smp->weld[J->held];
        } else if (J->present) {
          q = J->weld;
        }
        w->qmodel[s][j][k] = q;
        w->ang[s][j][k] = ang_sign[j] * q * R2D;
        w->trq[s][j][k] = trq_sign[j] * tq;
      }
      w->grf[s][0][k] = smp->foot_f[s][0];
      w->grf[s][1][k] = smp->foot_f[s][1];
    }
    /* segment kinematics: positions at q, velocities by a central difference
       along qd (exact to O(h^2): v = J(q) qd) */
    double qa[RT_PLANT_MAXQ], qb[RT_PLANT_MAXQ];
    for (int i = 0; i < sm->nq; i++) {
      qa[i] = smp->q[i] + h * smp->qd[i];
      qb[i] = smp->q[i] - h * smp->qd[i];
    }
    double comA[RT_PLANT_MAXB][2];
    p->eval(p, qa, smp->qd, po);
    memcpy(comA, po->body_com, sizeof comA);
    p->eval(p, qb, smp->qd, po);
    double comB[RT_PLANT_MAXB][2];
    memcpy(comB, po->body_com, sizeof comB);
    p->eval(p, smp->q, smp->qd, po);
    for (int b = 0; b < p->nbody; b++) {
      const size_t o2 = ((size_t)k * p->nbody + b) * 2;
      w->bcom[o2] = po->body_com[b][0];
      w->bcom[o2 + 1] = po->body_com[b][1];
      w->bvcom[o2] = (comA[b][0] - comB[b][0]) / (2 * h);
      w->bvcom[o2 + 1] = (comA[b][1] - comB[b][1]) / (2 * h);
      w->bomega[(size_t)k * p->nbody + b] = po->omega[b];
    }
    {
      double org[RT_PLANT_MAXB][2];
      body_origins(p, po, org);
      w->root[0][k] = org[0][0];
      w->root[1][k] = org[0][1];
      w->root[2][k] = po->phi[0];
    }
    stick_segments(p, po, w->seg + (size_t)k * nseg * 4, NULL);
    for (int i = 3; i < sm->nq; i++) {
      w->jtau[(size_t)k * w->nj + (i - 3)] = smp->tau[i];
      w->jqd[(size_t)k * w->nj + (i - 3)] = smp->qd[i];
    }
    /* muscles */
    {
      double F[GM_MAX_MUSCLES], rate[RT_MUSC_NLEG];
      rt_musc_sample(mus, smp->t, smp->tau, F, rate);
      for (int s = 0; s < RT_MUSC_NLEG; s++) {
        w->frate[s][k] = rate[s];
        const rt_musc_leg *L = &mus->leg[s];
        for (int i = 0; L->pb && i < L->m; i++)
          w->force[s][group[L->muscle[i]]][k] = F[L->muscle[i]];
      }
    }
  }
  w->muscle_bad = rt_musc_failures(mus);
  w->muscles_ok = w->muscle_bad == 0;
  if (w->muscles_ok)
    snprintf(w->muscle_msg, sizeof w->muscle_msg,
             "all %d samples solved (exact dual-Newton solver, p = 3)", w->n);
  else
    snprintf(w->muscle_msg, sizeof w->muscle_msg,
             "%ld of %d leg-samples not solved (infeasible or failed); the fatigue integral "
             "bridges each one (a trapezoid from the solved sample before it to the one after)",
             w->muscle_bad, 2 * w->n);
  w->fatigue_total = rt_musc_fatigue(mus);
  {
    double share[GM_MAX_MUSCLES], sigp[GM_MAX_MUSCLES];
    rt_musc_breakdown(mus, 1, share);
    rt_musc_breakdown(mus, 0, sigp);
    for (int k = 0; k < m->nmuscle; k++) {
      w->fatigue_group[group[k]] += share[k];
      w->fatigue_group_sigp[group[k]] += sigp[k];
    }
  }
  w->distance = r->s[r->nsamp - 1].trunk_x - r->s[0].trunk_x;
  rc = 0;
done:
  if (mus_ok)
    rt_musc_free(mus);
  free(mus);
  free(po);
  rt_sim_result_free(r);
  free(r);
  return rc;
}

int study_walker_run(const char *path, const study_opts *o, const double *coef, int ncoef,
                     study_walker *w, char *err, size_t errlen)
{
  gm_model *m = malloc(sizeof *m);
  rt_sim_model *sm = malloc(sizeof *sm);
  int rc = -1;
  if (!m || !sm) {
    snprintf(err, errlen, "out of memory");
    goto out;
  }
  if (gm_model_load(path, m, err, errlen))
    goto out;
  if (rt_sim_model_init(sm, m, o->plant, err, errlen))
    goto out;
  if (coef && study_coef_set(sm, coef, ncoef)) {
    snprintf(err, errlen, "%s: %d coefficients do not fit its %d trajectories", path, ncoef,
             study_coef_get(sm, (double[STUDY_MAXCOEF]){0}));
    goto out;
  }
  rc = study_walker_run_sm(m, sm, o, coef != NULL, w, err, errlen);
out:
  free(m);
  free(sm);
  return rc;
}
