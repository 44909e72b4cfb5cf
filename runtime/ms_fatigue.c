/* ms_fatigue.c — fatigue rate (thesis Eq. 5.6), its trapezoid integral over a
 * run (Eq. 5.10), the per-muscle breakdowns, and Phi = fatigue / distance
 * (Eq. 5.11).  See docs/muscles.md for which number is the objective. */
#include <math.h>
#include <string.h>

#include "ms.h"

double ms_fatigue_rate(int m, const double *F, const double *pcsa, double p,
                       double stress_unit, double *sigp)
{
  double s = 0.0;
  for (int i = 0; i < m; i++) {
    double sig = F[i] / pcsa[i] / stress_unit;
    double v = p == 3.0 ? sig * sig * sig : pow(fabs(sig), p);
    if (p == 3.0 && v < 0.0)
      v = -v; /* forces are >= 0; keep the measure a norm regardless */
    if (sigp)
      sigp[i] = v;
    s += v;
  }
  return p == 3.0 ? cbrt(s) : pow(s, 1.0 / p);
}

void ms_fatigue_init(ms_fatigue *fa, int m, const double *pcsa, double p,
                     double stress_unit)
{
  memset(fa, 0, sizeof *fa);
  fa->m = m > MS_MAX_MUSCLES ? MS_MAX_MUSCLES : m < 0 ? 0 : m; /* clamped to 0..MS_MAX_MUSCLES */
  fa->p = p;
  fa->stress_unit = stress_unit;
  if (fa->m > 0)
    memcpy(fa->pcsa, pcsa, sizeof(double) * (size_t)fa->m);
}

int ms_fatigue_add(ms_fatigue *fa, double t, const double *F)
{
  const int m = fa->m;
  if (!isfinite(t) || (fa->nsample > 0 && !(t > fa->t_prev)))
    return -1;
  for (int i = 0; i < m; i++)
    if (!isfinite(F[i]))
      return -1;
  double sigp[MS_MAX_MUSCLES], share[MS_MAX_MUSCLES];
  double rate = ms_fatigue_rate(m, F, fa->pcsa, fa->p, fa->stress_unit, sigp);
  double rp1 = rate > 0.0 ? pow(rate, fa->p - 1.0) : 0.0;
  for (int i = 0; i < m; i++)
    share[i] = rp1 > 0.0 ? sigp[i] / rp1 : 0.0;
  if (fa->nsample > 0) {
    double h = 0.5 * (t - fa->t_prev);
    fa->total += h * (fa->rate_prev + rate);
    for (int i = 0; i < m; i++) {
      fa->sigp_int[i] += h * (fa->sigp_prev[i] + sigp[i]);
      fa->share_int[i] += h * (fa->share_prev[i] + share[i]);
    }
  }
  fa->t_prev = t;
  fa->rate_prev = rate;
  memcpy(fa->sigp_prev, sigp, sizeof(double) * m);
  memcpy(fa->share_prev, share, sizeof(double) * m);
  fa->nsample++;
  return 0;
}

double ms_trapz(int n, const double *t, const double *y)
{
  double s = 0.0, tp = NAN, yp = 0.0;
  for (int k = 0; k < n; k++) {
    if (!isfinite(y[k]) || !isfinite(t[k]))
      continue; /* bridged, as ms_fatigue_add bridges a sample never added */
    if (isfinite(tp))
      s += 0.5 * (yp + y[k]) * (t[k] - tp);
    tp = t[k];
    yp = y[k];
  }
  return s;
}

double ms_phi(double fatigue, double distance)
{
  return distance > 0.0 ? fatigue / distance : NAN;
}
