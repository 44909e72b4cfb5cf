/* rt_musc.c — a model's legs as muscle force distribution problems (rt_musc.h). */
#include "rt_musc.h"
#include "rt_sim_run.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int rt_musc_sim_column(void *user, const char *joint_name)
{
  return rt_plant_coord(&((const rt_sim_model *)user)->plant, joint_name);
}

rt_musc_def rt_musc_default_def(void)
{
  rt_musc_def d;
  memset(&d, 0, sizeof d);
  d.method = MS_EXACT;
  d.p = 3.0;
  d.stress_unit = MS_STRESS_MPA;
  d.use_fmax = 0;
  return d;
}

/* Row of the leg that carries `joint`, adding it when new; -1 when full. */
static int leg_row(rt_musc_leg *L, const char *joint, int column)
{
  for (int r = 0; r < L->n; r++)
    if (L->column[r] == column)
      return r;
  if (L->n >= MS_MAX_JOINTS)
    return -1;
  L->column[L->n] = column;
  snprintf(L->joint[L->n], GM_NAME_MAX, "%s", joint);
  return L->n++;
}

static int build_leg(rt_musc_leg *L, const gm_model *m, int want_side, const rt_musc_def *def,
                     rt_musc_column_fn column, void *user, char *err, size_t errlen)
{
  int row_of[MS_MAX_MUSCLES][GM_MAX_JOINTS];
  double fmax[MS_MAX_MUSCLES];
  int have_fmax = 1;
  for (int k = 0; k < m->nmuscle; k++) {
    const gm_muscle *mu = &m->muscles[k];
    if (mu->side != want_side)
      continue;
    if (L->m >= MS_MAX_MUSCLES) {
      snprintf(err, errlen, "%s: more than %d muscles on one leg", m->path, MS_MAX_MUSCLES);
      return -1;
    }
    const int i = L->m++;
    L->muscle[i] = k;
    L->pcsa[i] = mu->pcsa;
    fmax[i] = mu->fmax;
    if (!(mu->fmax > 0))
      have_fmax = 0;
    for (int q = 0; q < mu->njoint; q++) {
      const char *jn = m->bodies[mu->joint_body[q]].joint_name;
      const int c = column(user, jn);
      if (c < 0) {
        snprintf(err, errlen, "%s:%d: muscle %s crosses %s, which carries no joint torque",
                 m->path, mu->line, mu->name, jn);
        return -1;
      }
      const int r = leg_row(L, jn, c);
      if (r < 0) {
        snprintf(err, errlen, "%s: more than %d joints on one leg", m->path, MS_MAX_JOINTS);
        return -1;
      }
      row_of[i][q] = r;
    }
  }
  if (L->m == 0)
    return 0;
  for (int i = 0; i < L->m; i++) {
    const gm_muscle *mu = &m->muscles[L->muscle[i]];
    for (int q = 0; q < mu->njoint; q++)
      L->arm[row_of[i][q] * L->m + i] += mu->arm[q];
  }
  if (def->use_fmax && !have_fmax) {
    snprintf(err, errlen, "%s: Fmax bounds asked for, but not every muscle has fmax", m->path);
    return -1;
  }
  ms_def d = ms_default_def();
  d.njoint = L->n;
  d.nmuscle = L->m;
  d.arm = L->arm;
  d.pcsa = L->pcsa;
  d.fmax = def->use_fmax ? fmax : NULL;
  d.p = def->p;
  d.method = def->method;
  L->pb = ms_new(&d, err, errlen);
  if (!L->pb)
    return -1;
  ms_fatigue_init(&L->fa, L->m, L->pcsa, def->p, def->stress_unit);
  ms_stats_init(&L->st, L->n);
  return 0;
}

int rt_musc_init(rt_musc *mu, const gm_model *m, const rt_musc_def *def,
                 rt_musc_column_fn column, void *user, char *err, size_t errlen)
{
  memset(mu, 0, sizeof *mu);
  rt_musc_def dd = def ? *def : rt_musc_default_def();
  if (!(dd.p >= 2.0) || !isfinite(dd.p) || !(dd.stress_unit > 0)) {
    snprintf(err, errlen, "muscles: exponent p must be >= 2 and the stress unit > 0");
    return -1;
  }
  /* each leg's joint torques are shared among that leg's muscles: a muscle
     outside the legs would be left out of every solve (a model without
     muscles has none to share them: its fatigue is 0) */
  for (int k = 0; k < m->nmuscle; k++)
    if (m->muscles[k].side == 0) {
      snprintf(err, errlen,
               "%s:%d: muscles: '%s' is not a leg muscle; the walking runtime shares each "
               "leg's joint torques among that leg's muscles (legs.muscles), so it would be "
               "ignored",
               m->path, m->muscles[k].line, m->muscles[k].name);
      return -1;
    }
  mu->nmuscle = m->nmuscle;
  mu->p = dd.p;
  mu->stress_unit = dd.stress_unit;
  for (int s = 0; s < RT_MUSC_NLEG; s++)
    if (build_leg(&mu->leg[s], m, s == 0 ? 1 : -1, &dd, column, user, err, errlen)) {
      rt_musc_free(mu);
      return -1;
    }
  return 0;
}

/* Record leg s's solved (or failed) sample: the tail of rt_musc_sample. */
static int record(rt_musc *mu, rt_musc_leg *L, double t, const double *tl, const double *Fl,
                  const ms_info *info, double *F, double *rate)
{
  ms_stats_add(&L->st, t, tl, info);
  if (F)
    for (int i = 0; i < L->m; i++)
      F[L->muscle[i]] = Fl[i];
  if (info->status != MS_OK) {
    if (rate)
      *rate = NAN;
    return 1;
  }
  if (rate)
    *rate = ms_fatigue_rate(L->m, Fl, L->pcsa, mu->p, mu->stress_unit, NULL);
  ms_fatigue_add(&L->fa, t, Fl);
  return 0;
}

int rt_musc_sample(rt_musc *mu, double t, const double *tau, double *F, double rate[RT_MUSC_NLEG])
{
  int bad = 0;
  for (int s = 0; s < RT_MUSC_NLEG; s++) {
    rt_musc_leg *L = &mu->leg[s];
    rate[s] = 0.0;
    if (!L->pb)
      continue;
    double tl[MS_MAX_JOINTS], Fl[MS_MAX_MUSCLES];
    for (int r = 0; r < L->n; r++)
      tl[r] = tau[L->column[r]];
    ms_info info;
    ms_solve(L->pb, tl, Fl, &info);
    bad += record(mu, L, t, tl, Fl, &info, F, &rate[s]);
  }
  return bad;
}

long rt_musc_run(rt_musc *mu, int ns, const double *t, const double *const *tau, double *F,
                 double *rate)
{
  if (ns <= 0)
    return 0;
  const size_t nm = (size_t)mu->nmuscle;
  if (F)
    for (size_t k = 0; k < (size_t)ns * nm; k++)
      F[k] = NAN; /* muscles on no leg's problem stay NaN */
  /* per leg: its rows of every sample, then ms_solve_run, in the kept
     workspace (grown to the longest run so far) */
  if (ns > mu->wk_cap) {
    double *a = realloc(mu->wk_tau, sizeof(double) * (size_t)ns * MS_MAX_JOINTS);
    if (a)
      mu->wk_tau = a;
    double *b = realloc(mu->wk_F, sizeof(double) * (size_t)ns * MS_MAX_MUSCLES);
    if (b)
      mu->wk_F = b;
    ms_info *c = realloc(mu->wk_info, sizeof(ms_info) * (size_t)ns);
    if (c)
      mu->wk_info = c;
    if (!a || !b || !c)
      return -1;
    mu->wk_cap = ns;
  }
  double *tl = mu->wk_tau, *Fl = mu->wk_F;
  ms_info *info = mu->wk_info;
  long bad = 0;
  int nlegs = 0, legs_done = 0;
  for (int s = 0; s < RT_MUSC_NLEG; s++)
    nlegs += mu->leg[s].pb != NULL;
  for (int s = 0; s < RT_MUSC_NLEG && bad >= 0; s++) {
    rt_musc_leg *L = &mu->leg[s];
    if (!L->pb) {
      if (rate)
        for (int k = 0; k < ns; k++)
          rate[(size_t)k * RT_MUSC_NLEG + s] = 0.0;
      continue;
    }
    const int n = L->n, m = L->m;
    for (int k = 0; k < ns; k++)
      for (int r = 0; r < n; r++)
        tl[(size_t)k * n + r] = tau[k][L->column[r]];
    if (ms_solve_run(L->pb, ns, tl, Fl, info) < 0) {
      bad = -1;
      break;
    }
    for (int k = 0; k < ns; k++)
      bad += record(mu, L, t[k], tl + (size_t)k * n, Fl + (size_t)k * m, &info[k],
                    F ? F + (size_t)k * nm : NULL, rate ? rate + (size_t)k * RT_MUSC_NLEG + s : NULL);
    if (mu->on_leg)
      mu->on_leg(mu->on_leg_user, ++legs_done, nlegs);
  }
  return bad;
}

long rt_musc_run_sim(rt_musc *mu, const rt_sim_result *r, double *F, double *rate)
{
  const int ns = r->nsamp;
  double *t = malloc(sizeof(double) * (size_t)(ns > 0 ? ns : 1));
  const double **tau = malloc(sizeof(double *) * (size_t)(ns > 0 ? ns : 1));
  long rc = -1;
  if (t && tau) {
    for (int k = 0; k < ns; k++) {
      t[k] = r->s[k].t;
      tau[k] = r->s[k].tau;
    }
    rc = rt_musc_run(mu, ns, t, tau, F, rate);
  }
  free(t);
  free(tau);
  return rc;
}

void rt_musc_reset(rt_musc *mu)
{
  for (int s = 0; s < RT_MUSC_NLEG; s++) {
    rt_musc_leg *L = &mu->leg[s];
    if (!L->pb)
      continue;
    ms_reset(L->pb);
    ms_fatigue_init(&L->fa, L->m, L->pcsa, mu->p, mu->stress_unit);
    ms_stats_init(&L->st, L->n);
  }
}

double rt_musc_fatigue(const rt_musc *mu)
{
  double f = 0.0;
  for (int s = 0; s < RT_MUSC_NLEG; s++)
    if (mu->leg[s].pb)
      f += mu->leg[s].fa.total;
  return f;
}

long rt_musc_failures(const rt_musc *mu)
{
  long n = 0;
  for (int s = 0; s < RT_MUSC_NLEG; s++)
    if (mu->leg[s].pb)
      n += ms_stats_nbad(&mu->leg[s].st);
  return n;
}

void rt_musc_breakdown(const rt_musc *mu, int share, double *out)
{
  for (int k = 0; k < mu->nmuscle; k++)
    out[k] = 0.0;
  for (int s = 0; s < RT_MUSC_NLEG; s++) {
    const rt_musc_leg *L = &mu->leg[s];
    for (int i = 0; L->pb && i < L->m; i++)
      out[L->muscle[i]] = share ? L->fa.share_int[i] : L->fa.sigp_int[i];
  }
}

void rt_musc_free(rt_musc *mu)
{
  for (int s = 0; s < RT_MUSC_NLEG; s++) {
    ms_free(mu->leg[s].pb);
    mu->leg[s].pb = NULL;
  }
  free(mu->wk_tau);
  free(mu->wk_F);
  free(mu->wk_info);
  mu->wk_tau = mu->wk_F = NULL;
  mu->wk_info = NULL;
  mu->wk_cap = 0;
}
