/* mech_energy.c — mechanical-energy estimates of thesis 2.3.1 (see mech_energy.h). */
#include "mech_energy.h"

#include <math.h>
#include <stddef.h>

static void seg_energy(const me_segments *s, int k, int i, double *ke, double *re, double *pe)
{
  const double *v = s->vcom + (size_t)(k * s->nb + i) * 2;
  const double w = s->omega[(size_t)k * s->nb + i];
  const double y = s->com[(size_t)(k * s->nb + i) * 2 + 1];
  *ke = 0.5 * s->mass[i] * (v[0] * v[0] + v[1] * v[1]);
  *re = 0.5 * s->izz[i] * w * w;
  *pe = s->mass[i] * s->g * y;
}

static double com_energy(const me_segments *s, int k)
{
  double M = 0, y = 0, vx = 0, vy = 0;
  for (int i = 0; i < s->nb; i++) {
    const double m = s->mass[i];
    const size_t o = (size_t)(k * s->nb + i) * 2;
    M += m;
    y += m * s->com[o + 1];
    vx += m * s->vcom[o];
    vy += m * s->vcom[o + 1];
  }
  if (!(M > 0))
    return NAN;
  y /= M;
  vx /= M;
  vy /= M;
  return M * s->g * y + 0.5 * M * vx * vx + 0.5 * M * vy * vy;
}

double me_com_work(const me_segments *s)
{
  double w = 0;
  for (int k = 1; k < s->ns; k++)
    w += fabs(com_energy(s, k) - com_energy(s, k - 1));
  return w;
}

double me_seg_no_transfer(const me_segments *s)
{
  double w = 0;
  for (int i = 0; i < s->nb; i++) {
    double ke0, re0, pe0;
    seg_energy(s, 0, i, &ke0, &re0, &pe0);
    for (int k = 1; k < s->ns; k++) {
      double ke, re, pe;
      seg_energy(s, k, i, &ke, &re, &pe);
      w += fabs(ke - ke0) + fabs(re - re0) + fabs(pe - pe0);
      ke0 = ke;
      re0 = re;
      pe0 = pe;
    }
  }
  return w;
}

double me_seg_within(const me_segments *s)
{
  double w = 0;
  for (int i = 0; i < s->nb; i++) {
    double ke, re, pe;
    seg_energy(s, 0, i, &ke, &re, &pe);
    double e0 = ke + re + pe;
    for (int k = 1; k < s->ns; k++) {
      seg_energy(s, k, i, &ke, &re, &pe);
      const double e = ke + re + pe;
      w += fabs(e - e0);
      e0 = e;
    }
  }
  return w;
}

double me_seg_between(const me_segments *s)
{
  double w = 0, e0 = 0;
  for (int k = 0; k < s->ns; k++) {
    double e = 0;
    for (int i = 0; i < s->nb; i++) {
      double ke, re, pe;
      seg_energy(s, k, i, &ke, &re, &pe);
      e += ke + re + pe;
    }
    if (k > 0)
      w += fabs(e - e0);
    e0 = e;
  }
  return w;
}

double me_joint_power(int nj, const double *M, const double *thd)
{
  double p = 0;
  for (int j = 0; j < nj; j++)
    p += M[j] * thd[j];
  return p;
}

double me_joint_power_work(int ns, int nj, const double *t, const double *M, const double *thd)
{
  double w = 0;
  for (int k = 1; k < ns; k++) {
    const double p0 = fabs(me_joint_power(nj, M + (size_t)(k - 1) * nj, thd + (size_t)(k - 1) * nj));
    const double p1 = fabs(me_joint_power(nj, M + (size_t)k * nj, thd + (size_t)k * nj));
    w += 0.5 * (p0 + p1) * (t[k] - t[k - 1]);
  }
  return w;
}
