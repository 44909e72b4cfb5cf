/* rt_verdict.c — walking verdict (see rt_verdict.h). */
#include "rt_verdict.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* data/winter2009_appendixA_joint_moments_every3rd.csv: max |M| of
   M_hip_on_thigh, M_knee_on_leg, M_ankle_on_foot over the stride. */
const double rt_verdict_winter_peak[3] = {54.4, 37.8, 89.8};

rt_verdict_limits rt_verdict_limits_normal(void)
{
  rt_verdict_limits L = {1.05, 1.35, 16, 0.55, 0.72, 0.7, 1.3, 1.6, 3.0, 7.0};
  return L;
}

rt_verdict_limits rt_verdict_limits_prosthetic(void)
{
  rt_verdict_limits L = rt_verdict_limits_normal();
  L.v_lo = 0.8;
  return L;
}

rt_verdict_limits rt_verdict_limits_for(int prosthetic, double t_end)
{
  rt_verdict_limits L = prosthetic ? rt_verdict_limits_prosthetic() : rt_verdict_limits_normal();
  if (t_end < 10.0) {
    const int hs = (int)ceil(L.min_heel_strikes * t_end / 10.0);
    L.min_heel_strikes = hs < 2 ? 2 : hs;
  }
  return L;
}

int rt_verdict_prosthetic(const gm_model *m)
{
  for (int b = 0; b < m->nbody; b++)
    if (m->bodies[b].side &&
        (m->bodies[b].joint == GM_JOINT_PASSIVE || m->bodies[b].joint == GM_JOINT_WELD))
      return 1;
  return 0;
}

static rt_verdict_check *add(rt_verdict *v, const char *name, double val, double lo,
                             double hi)
{
  rt_verdict_check *c = &v->c[v->ncheck++];
  c->name = name;
  c->value = val;
  c->lo = lo;
  c->hi = hi;
  c->pass = isfinite(val) && val >= lo && val <= hi;
  c->detail[0] = 0;
  return c;
}

/* trunk x at time t from the samples (linear interpolation). */
static double trunk_x_at(const rt_sim_result *r, double t)
{
  if (r->nsamp == 0)
    return NAN;
  if (t <= r->s[0].t)
    return r->s[0].trunk_x;
  for (int i = 1; i < r->nsamp; i++)
    if (r->s[i].t >= t) {
      const rt_sim_sample *a = &r->s[i - 1], *b = &r->s[i];
      double w = (t - a->t) / (b->t - a->t);
      return a->trunk_x + w * (b->trunk_x - a->trunk_x);
    }
  return r->s[r->nsamp - 1].trunk_x;
}

void rt_verdict_eval(const rt_sim_result *r, const rt_verdict_limits *L, rt_verdict *v)
{
  memset(v, 0, sizeof *v);
  const double T = r->t_final;
  const double t0 = T - L->window > 0 ? T - L->window : 0.0;
  v->distance = r->nsamp ? r->s[r->nsamp - 1].trunk_x - r->s[0].trunk_x : 0.0;
  v->mean_speed = T > t0 ? (trunk_x_at(r, T) - trunk_x_at(r, t0)) / (T - t0) : NAN;

  rt_verdict_check *c = add(v, "no fall", r->status == RT_SIM_DONE ? 1 : 0, 1, 1);
  snprintf(c->detail, sizeof c->detail, "%s%s%.120s", rt_sim_status_str(r->status),
           r->message[0] ? ": " : "", r->message);

  /* heel strikes, alternation */
  int nh = r->nhs[0] + r->nhs[1];
  int alt = 1;
  {
    int i = 0, j = 0, last = -1;
    while (i < r->nhs[0] || j < r->nhs[1]) {
      int f = (j >= r->nhs[1] || (i < r->nhs[0] && r->hs[0][i] < r->hs[1][j])) ? 0 : 1;
      if (f == last)
        alt = 0;
      last = f;
      if (f == 0)
        i++;
      else
        j++;
    }
  }
  c = add(v, "heel strikes", nh, L->min_heel_strikes, 1e9);
  if (!alt)
    c->pass = 0;
  snprintf(c->detail, sizeof c->detail, "right %d, left %d, %s (at least %d)", r->nhs[0],
           r->nhs[1], alt ? "alternating" : "NOT alternating", L->min_heel_strikes);

  /* stance fraction per foot: over complete strides (heel strike to heel
     strike) inside the window, time with the foot loaded / stride time; a
     foot without one has none (NaN), and then the check fails, whichever
     foot it is */
  for (int f = 0; f < 2; f++) {
    double st = 0, tot = 0;
    for (int k = 0; k + 1 < r->nhs[f]; k++) {
      double a = r->hs[f][k], b = r->hs[f][k + 1];
      if (a < t0)
        continue;
      double off = NAN;
      for (int m = 0; m < r->nto[f]; m++)
        if (r->to[f][m] > a) {
          off = r->to[f][m];
          break;
        }
      if (!(off <= b))
        off = b; /* never lifted: stance the whole stride */
      st += off - a;
      tot += b - a;
    }
    v->stance_frac[f] = tot > 0 ? st / tot : NAN;
  }
  const double sr = v->stance_frac[0], sl = v->stance_frac[1];
  const int both = isfinite(sr) && isfinite(sl);
  c = add(v, "stance fraction", both ? fmin(sr, sl) : NAN, L->stance_lo, L->stance_hi);
  if (!(both && fmax(sr, sl) <= L->stance_hi))
    c->pass = 0;
  {
    char a[16] = "none", b[16] = "none";
    if (isfinite(sr))
      snprintf(a, sizeof a, "%.3f", sr);
    if (isfinite(sl))
      snprintf(b, sizeof b, "%.3f", sl);
    snprintf(c->detail, sizeof c->detail, "right %s, left %s (limits %.2f-%.2f)%s", a, b,
             L->stance_lo, L->stance_hi,
             both ? "" : " (a foot without a complete stride in the window)");
  }

  c = add(v, "mean speed", v->mean_speed, L->v_lo, L->v_hi);
  if (isfinite(v->mean_speed))
    snprintf(c->detail, sizeof c->detail, "%.3f m/s over %.1f-%.1f s (limits %.2f-%.2f m/s)",
             v->mean_speed, t0, T, L->v_lo, L->v_hi);
  else
    snprintf(c->detail, sizeof c->detail, "none: no time walked (run ended at %.2f s)", T);

  /* clock rate per stride (right heel strikes) */
  v->rate_min = 1e9;
  v->rate_max = -1e9;
  int ns = 0;
  for (int k = 0; k + 1 < r->nhs[0]; k++) {
    double dt = r->hs[0][k + 1] - r->hs[0][k];
    double rate = 1.0 + (r->hs_tofs[0][k + 1] - r->hs_tofs[0][k]) / dt;
    if (rate < v->rate_min)
      v->rate_min = rate;
    if (rate > v->rate_max)
      v->rate_max = rate;
    ns++;
  }
  if (!ns)
    v->rate_min = v->rate_max = NAN;
  c = add(v, "clock rate", v->rate_min, L->rate_lo, L->rate_hi);
  if (!(v->rate_max <= L->rate_hi))
    c->pass = 0;
  if (ns)
    snprintf(c->detail, sizeof c->detail, "per stride %.3f .. %.3f (limits %.2f-%.2f)",
             v->rate_min, v->rate_max, L->rate_lo, L->rate_hi);
  else
    snprintf(c->detail, sizeof c->detail, "none: fewer than two right heel strikes");

  for (int f = 0; f < 2; f++)
    v->grf_peak_bw[f] = r->peak_fy[f] / r->body_weight;
  double g = v->grf_peak_bw[0] > v->grf_peak_bw[1] ? v->grf_peak_bw[0] : v->grf_peak_bw[1];
  c = add(v, "peak vertical force", g, 0, L->grf_max_bw);
  snprintf(c->detail, sizeof c->detail, "right %.2f BW, left %.2f BW (at most %.2f BW)",
           v->grf_peak_bw[0], v->grf_peak_bw[1], L->grf_max_bw);

  /* torques */
  static const char *const jn[3] = {"hip", "knee", "ankle"};
  double worst = 0;
  char buf[160] = "";
  size_t len = 0;
  for (int j = 0; j < 3; j++) {
    double lim = L->torque_factor * rt_verdict_winter_peak[j] * r->mass / RT_VERDICT_WINTER_MASS;
    double pk = fmax(r->peak_tau[0][j], r->peak_tau[1][j]);
    if (pk / lim > worst)
      worst = pk / lim;
    len += (size_t)snprintf(buf + len, sizeof buf - len, "%s%s %.0f/%.0f N m",
                            j ? ", " : "", jn[j], pk, lim);
    if (len >= sizeof buf)
      len = sizeof buf - 1;
  }
  c = add(v, "joint torques", worst, 0, 1.0);
  snprintf(c->detail, sizeof c->detail, "%s", buf);

  v->walks = 1;
  for (int i = 0; i < v->ncheck; i++)
    if (!v->c[i].pass)
      v->walks = 0;
}
