/* cycle_avg.c — gait-cycle averaging (see cycle_avg.h). */
#include "cycle_avg.h"

#include <math.h>

#define CYC_TWO_PI 6.28318530717958647692

int cycle_bounds_events(int nhs, const double *hs, double t_skip, double *bounds, int max)
{
  int nb = 0;
  for (int k = 0; k < nhs && nb < max; k++)
    if (hs[k] >= t_skip && (nb == 0 || hs[k] > bounds[nb - 1]))
      bounds[nb++] = hs[k];
  return nb;
}

int cycle_bounds_pattern(int n, const double *t, const double *t_ofs, double period,
                         double phase_shift, double t_skip, double *bounds, int max)
{
  if (n < 2 || !(period > 0))
    return 0;
  int nb = 0;
  double s_prev = (t[0] + (t_ofs ? t_ofs[0] : 0.0)) / period + phase_shift;
  for (int k = 1; k < n && nb < max; k++) {
    const double s = (t[k] + (t_ofs ? t_ofs[k] : 0.0)) / period + phase_shift;
    if (!isfinite(s) || !isfinite(s_prev)) {
      s_prev = s;
      continue;
    }
    /* every integer in (s_prev, s] is a crossing (the clock runs forward) */
    for (double c = floor(s_prev) + 1.0; c <= s && nb < max; c += 1.0) {
      const double w = (c - s_prev) / (s - s_prev);
      const double tc = t[k - 1] + w * (t[k] - t[k - 1]);
      if (tc >= t_skip)
        bounds[nb++] = tc;
    }
    s_prev = s;
  }
  return nb;
}

/* pattern phase at time tc between samples k-1 and k, % in [0, 100) */
static double phase_pct(const double *t, const double *t_ofs, int k, double tc, double period,
                        double phase_shift)
{
  const double w = t[k] > t[k - 1] ? (tc - t[k - 1]) / (t[k] - t[k - 1]) : 0.0;
  const double of = t_ofs ? t_ofs[k - 1] + w * (t_ofs[k] - t_ofs[k - 1]) : 0.0;
  const double s = (tc + of) / period + phase_shift;
  return 100.0 * (s - floor(s));
}

static double circ_mean_pct(double sx, double sy)
{
  const double a = atan2(sy, sx) / CYC_TWO_PI;
  return 100.0 * (a - floor(a));
}

int cycle_contact_timing(int n, const double *t, const double *t_ofs, const double *fy,
                         double thr, double period, double phase_shift, double t_skip,
                         double *hc_pct, double *to_pct)
{
  *hc_pct = *to_pct = NAN;
  if (n < 2 || !(period > 0) || !isfinite(thr))
    return 0;
  double hx = 0, hy = 0, ox = 0, oy = 0, t_on = NAN, p_on = NAN;
  int nc = 0;
  for (int k = 1; k < n; k++) {
    const double a = fy[k - 1] - thr, b = fy[k] - thr;
    if (!isfinite(a) || !isfinite(b)) {
      t_on = NAN;
      continue;
    }
    if ((a <= 0) == (b <= 0))
      continue;
    const double tc = t[k - 1] + (a / (a - b)) * (t[k] - t[k - 1]);
    const double ph = phase_pct(t, t_ofs, k, tc, period, phase_shift);
    if (b > 0) { /* rising: a contact begins */
      t_on = tc >= t_skip ? tc : NAN;
      p_on = ph;
    } else if (isfinite(t_on)) { /* falling: it ends */
      if (tc - t_on >= 0.1 * period) {
        hx += cos(CYC_TWO_PI * p_on / 100.0);
        hy += sin(CYC_TWO_PI * p_on / 100.0);
        ox += cos(CYC_TWO_PI * ph / 100.0);
        oy += sin(CYC_TWO_PI * ph / 100.0);
        nc++;
      }
      t_on = NAN;
    }
  }
  if (nc > 0) {
    *hc_pct = circ_mean_pct(hx, hy);
    *to_pct = circ_mean_pct(ox, oy);
  }
  return nc;
}

double cycle_interp(int n, const double *t, const double *y, double tq, int *hint)
{
  if (n <= 0)
    return NAN;
  if (tq <= t[0])
    return y[0];
  if (tq >= t[n - 1])
    return y[n - 1];
  int i = hint && *hint > 0 && *hint < n && t[*hint - 1] <= tq ? *hint - 1 : 0;
  while (i + 1 < n && t[i + 1] < tq)
    i++;
  if (hint)
    *hint = i + 1;
  const double dt = t[i + 1] - t[i];
  const double w = dt > 0 ? (tq - t[i]) / dt : 0.0;
  return y[i] + w * (y[i + 1] - y[i]);
}

int cycle_average(int n, const double *t, const double *y, int nbound, const double *bounds,
                  cycle_stat *out)
{
  double sum[CYCLE_NPT] = {0}, sum2[CYCLE_NPT] = {0}, ref[CYCLE_NPT] = {0};
  int ns = 0;
  for (int j = 0; j < CYCLE_NPT; j++)
    out->pct[j] = 100.0 * j / (CYCLE_NPT - 1);
  for (int k = 0; k + 1 < nbound; k++) {
    const double a = bounds[k], b = bounds[k + 1];
    if (n < 2 || a < t[0] || b > t[n - 1] || !(b > a))
      continue;
    double v[CYCLE_NPT];
    int hint = 0, ok = 1;
    for (int j = 0; j < CYCLE_NPT && ok; j++) {
      v[j] = cycle_interp(n, t, y, a + (b - a) * j / (CYCLE_NPT - 1), &hint);
      ok = isfinite(v[j]);
    }
    if (!ok)
      continue;
    if (ns == 0)
      for (int j = 0; j < CYCLE_NPT; j++)
        ref[j] = v[j];
    /* shifted sums (about the first stride) keep the variance accurate */
    for (int j = 0; j < CYCLE_NPT; j++) {
      const double d = v[j] - ref[j];
      sum[j] += d;
      sum2[j] += d * d;
    }
    ns++;
  }
  out->nstride = ns;
  for (int j = 0; j < CYCLE_NPT; j++) {
    if (ns == 0) {
      out->mean[j] = out->sd[j] = NAN;
      continue;
    }
    const double m = sum[j] / ns;
    out->mean[j] = ref[j] + m;
    const double var = ns > 1 ? (sum2[j] - ns * m * m) / (ns - 1) : 0.0;
    out->sd[j] = var > 0 ? sqrt(var) : 0.0;
  }
  return ns;
}
