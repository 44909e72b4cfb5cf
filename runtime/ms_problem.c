/* ms_problem.c — the muscle problem object, the solve entry point shared by
 * both methods (normalisation, zero and bad torques, residual check, NaN on
 * failure), the independent feasibility check and the failure statistics. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>

#include "ms.h"

ms_def ms_default_def(void)
{
  ms_def d;
  memset(&d, 0, sizeof d);
  d.p = 3.0;
  d.method = MS_EXACT;
  d.tol = 1e-9;
  d.warm_start = 1;
  d.max_iter = 0;
  d.ipopt_tol = 1e-13;
  d.fallback = 1;
  return d;
}

ms_problem *ms_new(const ms_def *def, char *err, size_t errlen)
{
  if (err && errlen)
    err[0] = '\0';
#define FAIL(...)                                                                  \
  do {                                                                             \
    if (err && errlen)                                                             \
      snprintf(err, errlen, __VA_ARGS__);                                          \
    return NULL;                                                                   \
  } while (0)
  if (!def)
    FAIL("ms_new: no definition");
  const int n = def->njoint, m = def->nmuscle;
  if (n < 1 || n > MS_MAX_JOINTS)
    FAIL("muscle problem: %d joints (1..%d allowed)", n, MS_MAX_JOINTS);
  if (m < 1 || m > MS_MAX_MUSCLES)
    FAIL("muscle problem: %d muscles (1..%d allowed)", m, MS_MAX_MUSCLES);
  if (!def->arm || !def->pcsa)
    FAIL("muscle problem: moment arms and PCSA are required");
  if (!(def->p >= 2.0) || !isfinite(def->p) || def->p > 16.0)
    FAIL("muscle problem: exponent p = %g (2 <= p <= 16 allowed)", def->p);
  if (!(def->tol > 0.0))
    FAIL("muscle problem: tolerance %g must be > 0", def->tol);
  if (def->method != MS_EXACT && def->method != MS_IPOPT)
    FAIL("muscle problem: unknown method %d", (int)def->method);
  if (def->fmax && def->method != MS_IPOPT)
    FAIL("muscle problem: upper bounds Fmax need the ipopt method");
  double amax = 0.0, pmax = 0.0;
  for (int i = 0; i < m; i++) {
    if (!(def->pcsa[i] > 0.0) || !isfinite(def->pcsa[i]))
      FAIL("muscle %d: PCSA %g m^2 must be finite and > 0", i, def->pcsa[i]);
    if (def->fmax && !(def->fmax[i] > 0.0 && isfinite(def->fmax[i])))
      FAIL("muscle %d: Fmax %g N must be finite and > 0 (omit fmax for no bound)", i,
           def->fmax[i]);
    if (def->pcsa[i] > pmax)
      pmax = def->pcsa[i];
    int any = 0;
    for (int j = 0; j < n; j++) {
      double a = def->arm[j * m + i];
      if (!isfinite(a))
        FAIL("muscle %d, joint %d: moment arm is not finite", i, j);
      if (a != 0.0)
        any = 1;
      if (fabs(a) > amax)
        amax = fabs(a);
    }
    if (!any)
      FAIL("muscle %d crosses no joint (all moment arms zero)", i);
  }
  for (int i = 0; i < m; i++) /* the solvers' weights (pmax / pcsa_i)^p must be numbers */
    if (!isfinite(pow(pmax / def->pcsa[i], def->p)))
      FAIL("muscle %d: PCSA %g m^2 beside the largest %g m^2 overflows the weight at p = %g",
           i, def->pcsa[i], pmax, def->p);
#undef FAIL
  ms_problem *pb = calloc(1, sizeof *pb);
  if (!pb) {
    if (err && errlen)
      snprintf(err, errlen, "muscle problem: out of memory");
    return NULL;
  }
  pb->n = n;
  pb->m = m;
  pb->p = def->p;
  pb->method = def->method;
  pb->tol = def->tol;
  pb->ipopt_tol = def->ipopt_tol > 0.0 ? def->ipopt_tol : 1e-13;
  pb->warm_start = def->warm_start;
  pb->max_iter = def->max_iter;
  pb->arm_scale = amax;
  pb->pcsa_ref = pmax;
  memcpy(pb->arm, def->arm, sizeof(double) * n * m);
  memcpy(pb->pcsa, def->pcsa, sizeof(double) * m);
  if (def->fmax) {
    memcpy(pb->fmax, def->fmax, sizeof(double) * m);
    pb->has_fmax = 1;
  }
  for (int k = 0; k < n * m; k++)
    pb->ahat[k] = pb->arm[k] / amax;
  for (int i = 0; i < m; i++)
    pb->what[i] = pow(pmax / pb->pcsa[i], pb->p);
  pb->fallback = def->fallback && def->method == MS_EXACT;
  if (pb->method == MS_IPOPT || pb->fallback) {
    pb->ip = ms_ipopt_new_(pb, err, errlen);
    if (!pb->ip) {
      free(pb);
      return NULL;
    }
  }
  return pb;
}

void ms_free(ms_problem *pb)
{
  if (!pb)
    return;
  if (pb->ip)
    ms_ipopt_free_(pb->ip);
  free(pb);
}

#define MS_RUN_CHUNK 2048 /* samples per batched NLP in ms_solve_run */

long ms_solve_run(ms_problem *pb, int ns, const double *tau, double *F, ms_info *info)
{
  const int n = pb->n, m = pb->m;
  long bad = 0;
  if (ns <= 0)
    return 0;
  ms_status *st = NULL;
  ms_info bi;
  int c0 = 0, c1 = 0; /* the batch chunk holding samples c0..c1-1 */
  if (pb->method == MS_IPOPT) {
    st = malloc(sizeof(ms_status) * (size_t)(ns < MS_RUN_CHUNK ? ns : MS_RUN_CHUNK));
    if (!st)
      return -1;
  }
  for (int k = 0; k < ns; k++) {
    ms_info *ik = &info[k];
    if (st && k == c1) {
      /* the next chunk of samples as one NLP (bounded memory; the blocks
         are independent, so chunking does not change the answers) */
      c0 = k;
      c1 = ns - k < MS_RUN_CHUNK ? ns : k + MS_RUN_CHUNK;
      ms_solve_batch(pb, c1 - c0, tau + (size_t)c0 * n, F + (size_t)c0 * m, st, &bi);
      ms_reset(pb); /* one-by-one solves start cold */
    }
    if (st && st[k - c0] == MS_OK) {
      memset(ik, 0, sizeof *ik);
      ik->status = MS_OK;
      ik->iters = k == c0 ? bi.iters : 0;
      ik->ipopt_status = bi.ipopt_status;
      double sc;
      ik->residual = ms_residual_(pb, F + (size_t)k * m, tau + (size_t)k * n, &sc);
      ik->objective = ms_objective(pb, F + (size_t)k * m);
    } else {
      ms_solve(pb, tau + (size_t)k * n, F + (size_t)k * m, ik);
    }
    bad += ik->status != MS_OK;
  }
  free(st);
  return bad;
}

void ms_reset(ms_problem *pb)
{
  pb->have_lam = 0;
  if (pb->ip)
    ms_ipopt_reset_(pb->ip);
}

int ms_njoint(const ms_problem *pb) { return pb->n; }
int ms_nmuscle(const ms_problem *pb) { return pb->m; }

double ms_objective(const ms_problem *pb, const double *F)
{
  double s = 0.0;
  for (int i = 0; i < pb->m; i++) {
    double sig = F[i] / pb->pcsa[i];
    s += pb->p == 3.0 ? sig * sig * sig : pow(fabs(sig), pb->p);
  }
  return s;
}

const char *ms_status_name(ms_status s)
{
  switch (s) {
  case MS_OK: return "ok";
  case MS_INFEASIBLE: return "infeasible";
  case MS_FAILED: return "failed";
  case MS_BAD_INPUT: return "bad-input";
  }
  return "?";
}

static double norm2(int n, const double *v)
{
  double s = 0.0, mx = 0.0;
  for (int j = 0; j < n; j++)
    if (fabs(v[j]) > mx)
      mx = fabs(v[j]);
  if (mx == 0.0)
    return 0.0;
  for (int j = 0; j < n; j++)
    s += (v[j] / mx) * (v[j] / mx);
  return mx * sqrt(s);
}

/* ||A F - tau||_inf; *scale receives max_j sum_i |A_ji F_i| (rounding scale). */
double ms_residual_(const ms_problem *pb, const double *F, const double *tau,
                    double *scale)
{
  double r = 0.0, sc = 0.0;
  for (int j = 0; j < pb->n; j++) {
    double s = -tau[j], a = fabs(tau[j]);
    for (int i = 0; i < pb->m; i++) {
      s += pb->arm[j * pb->m + i] * F[i];
      a += fabs(pb->arm[j * pb->m + i] * F[i]);
    }
    if (!(fabs(s) <= r))
      r = fabs(s); /* also propagates NaN */
    if (a > sc)
      sc = a;
  }
  *scale = sc;
  return r;
}

/* The forces of the normalised solution x (tau = ts x the unit torque), kept
 * when they meet the torques: within tol, or at rounding level for torques so
 * large that tol (N m) is below what double precision resolves.  MS_OK or
 * MS_FAILED; info->residual set. */
static int accept(const ms_problem *pb, const double *x, double ts, const double *tau,
                  double *F, ms_info *info)
{
  const double s = ts / pb->arm_scale;
  for (int i = 0; i < pb->m; i++)
    F[i] = (x[i] > 0.0 ? x[i] : 0.0) * s;
  double sc;
  info->residual = ms_residual_(pb, F, tau, &sc);
  return info->residual <= pb->tol + 64.0 * DBL_EPSILON * sc ? MS_OK : MS_FAILED;
}

int ms_solve(ms_problem *pb, const double *tau, double *F, ms_info *info)
{
  ms_info local;
  if (!info)
    info = &local;
  memset(info, 0, sizeof *info);
  const int n = pb->n, m = pb->m;
  for (int j = 0; j < n; j++) {
    if (!isfinite(tau[j])) {
      for (int i = 0; i < m; i++)
        F[i] = NAN;
      info->status = MS_BAD_INPUT;
      info->residual = info->objective = NAN;
      return info->status;
    }
  }
  double ts = norm2(n, tau);
  if (ts == 0.0) {
    for (int i = 0; i < m; i++)
      F[i] = 0.0;
    info->status = MS_OK;
    return MS_OK;
  }
  double th[MS_MAX_JOINTS], x[MS_MAX_MUSCLES];
  for (int j = 0; j < n; j++)
    th[j] = tau[j] / ts;
  int st;
  if (pb->method == MS_IPOPT)
    st = ms_ipopt_solve_(pb, th, ts, x, info);
  else
    st = ms_exact_solve_(pb, th, pb->tol / ts, x, info);
  if (st == MS_OK)
    st = accept(pb, x, ts, tau, F, info);
  if (st == MS_FAILED && pb->fallback) {
    /* the dual Newton stalls on some degenerate samples (a muscle at the
       edge of the active set with a near-zero multiplier), or at high p
       ends with forces that miss the torques by more than tol (the
       flexible walker's prosthetic leg at p = 7-8: 1-4 of 2002 samples):
       Ipopt solves the same sample from scratch */
    const int it = info->iters;
    memset(info, 0, sizeof *info);
    st = ms_ipopt_solve_(pb, th, ts, x, info);
    info->iters += it;
    info->fallback = 1;
    if (st == MS_OK)
      st = accept(pb, x, ts, tau, F, info);
  }
  if (st != MS_OK) {
    for (int i = 0; i < m; i++)
      F[i] = NAN;
    info->residual = info->objective = NAN;
  } else {
    info->objective = ms_objective(pb, F);
  }
  info->status = (ms_status)st;
  return st;
}

/* ---- Nonnegative least squares (Lawson and Hanson 1974, ch. 23) ---------- */

/* Least squares on the columns in P: z = argmin ||A_P z - t||, via the normal
 * equations (the columns Lawson-Hanson keeps in P are independent). */
static int ls_on_set(const ms_problem *pb, const int *P, int np, const double *t,
                     double *z)
{
  const int n = pb->n, m = pb->m;
  double G[MS_MAX_MUSCLES * MS_MAX_MUSCLES], b[MS_MAX_MUSCLES];
  for (int a = 0; a < np; a++) {
    b[a] = 0.0;
    for (int j = 0; j < n; j++)
      b[a] += pb->ahat[j * m + P[a]] * t[j];
    for (int c = 0; c <= a; c++) {
      double s = 0.0;
      for (int j = 0; j < n; j++)
        s += pb->ahat[j * m + P[a]] * pb->ahat[j * m + P[c]];
      G[a * np + c] = G[c * np + a] = s;
    }
  }
  double tr = 0.0;
  for (int a = 0; a < np; a++)
    tr += G[a * np + a];
  for (int a = 0; a < np; a++)
    G[a * np + a] += 1e-14 * tr;
  /* Cholesky */
  for (int j = 0; j < np; j++) {
    double s = G[j * np + j];
    for (int k = 0; k < j; k++)
      s -= G[j * np + k] * G[j * np + k];
    if (!(s > 0.0))
      return -1;
    s = sqrt(s);
    G[j * np + j] = s;
    for (int i = j + 1; i < np; i++) {
      double v = G[i * np + j];
      for (int k = 0; k < j; k++)
        v -= G[i * np + k] * G[j * np + k];
      G[i * np + j] = v / s;
    }
  }
  for (int i = 0; i < np; i++) {
    double v = b[i];
    for (int k = 0; k < i; k++)
      v -= G[i * np + k] * z[k];
    z[i] = v / G[i * np + i];
  }
  for (int i = np - 1; i >= 0; i--) {
    double v = z[i];
    for (int k = i + 1; k < np; k++)
      v -= G[k * np + i] * z[k];
    z[i] = v / G[i * np + i];
  }
  return 0;
}

double ms_feasibility(const ms_problem *pb, const double *tau, double *F_nnls)
{
  const int n = pb->n, m = pb->m;
  double ts = norm2(n, tau);
  for (int j = 0; j < n; j++) /* norm2 may pass over a NaN: such tau has no answer */
    if (!isfinite(tau[j]))
      ts = NAN;
  double x[MS_MAX_MUSCLES] = {0};
  if (ts == 0.0 || !isfinite(ts)) {
    if (F_nnls)
      for (int i = 0; i < m; i++)
        F_nnls[i] = ts == 0.0 ? 0.0 : NAN;
    return ts == 0.0 ? 0.0 : NAN;
  }
  double t[MS_MAX_JOINTS], r[MS_MAX_JOINTS];
  for (int j = 0; j < n; j++)
    t[j] = tau[j] / ts;
  int inP[MS_MAX_MUSCLES] = {0}, banned[MS_MAX_MUSCLES] = {0};
  for (int outer = 0; outer < 3 * m + 3; outer++) {
    for (int j = 0; j < n; j++) {
      r[j] = t[j];
      for (int i = 0; i < m; i++)
        r[j] -= pb->ahat[j * m + i] * x[i];
    }
    int best = -1;
    double wbest = 1e-13;
    for (int i = 0; i < m; i++) {
      if (inP[i] || banned[i])
        continue;
      double w = 0.0;
      for (int j = 0; j < n; j++)
        w += pb->ahat[j * m + i] * r[j];
      if (w > wbest) {
        wbest = w;
        best = i;
      }
    }
    if (best < 0)
      break;
    inP[best] = 1;
    for (int inner = 0; inner < 3 * m + 3; inner++) {
      int P[MS_MAX_MUSCLES], np = 0;
      for (int i = 0; i < m; i++)
        if (inP[i])
          P[np++] = i;
      double z[MS_MAX_MUSCLES];
      if (np == 0 || ls_on_set(pb, P, np, t, z) != 0) {
        inP[best] = 0;
        banned[best] = 1;
        break;
      }
      int allpos = 1;
      for (int a = 0; a < np; a++)
        if (!(z[a] > 0.0))
          allpos = 0;
      if (allpos) {
        for (int a = 0; a < np; a++)
          x[P[a]] = z[a];
        for (int i = 0; i < m; i++)
          banned[i] = 0;
        break;
      }
      if (inner == 0 && !(z[np - 1] > 0.0) && P[np - 1] == best && x[best] == 0.0) {
        /* rounding: the entering column does not help after all */
        int ok = 1;
        for (int a = 0; a < np - 1; a++)
          if (!(z[a] > 0.0))
            ok = 0;
        if (ok) {
          inP[best] = 0;
          banned[best] = 1;
          break;
        }
      }
      double alpha = 1.0;
      for (int a = 0; a < np; a++) {
        if (z[a] <= 0.0) {
          double d = x[P[a]] - z[a];
          double al = d > 0.0 ? x[P[a]] / d : 0.0;
          if (al < alpha)
            alpha = al;
        }
      }
      for (int a = 0; a < np; a++) {
        x[P[a]] += alpha * (z[a] - x[P[a]]);
        if (x[P[a]] <= 1e-15) {
          x[P[a]] = 0.0;
          inP[P[a]] = 0;
        }
      }
    }
  }
  for (int j = 0; j < n; j++) {
    r[j] = t[j];
    for (int i = 0; i < m; i++)
      r[j] -= pb->ahat[j * m + i] * x[i];
  }
  if (F_nnls)
    for (int i = 0; i < m; i++)
      F_nnls[i] = x[i] * ts / pb->arm_scale;
  return norm2(n, r);
}

/* ---- Statistics ----------------------------------------------------------- */

void ms_stats_init(ms_stats *st, int njoint)
{
  memset(st, 0, sizeof *st);
  /* clamped to 0..MS_MAX_JOINTS: a failure keeps that many torques */
  st->njoint = njoint < 0 ? 0 : njoint > MS_MAX_JOINTS ? MS_MAX_JOINTS : njoint;
}

void ms_stats_add(ms_stats *st, double t, const double *tau, const ms_info *info)
{
  st->nsample++;
  st->iters += info->iters;
  st->nretry += info->retried;
  st->nfallback += info->status == MS_OK && info->fallback;
  switch (info->status) {
  case MS_OK: {
    st->nok++;
    int zero = 1;
    for (int j = 0; j < st->njoint; j++)
      if (tau[j] != 0.0)
        zero = 0;
    st->nzero += zero;
    if (info->residual > st->max_residual)
      st->max_residual = info->residual;
    return;
  }
  case MS_INFEASIBLE: st->ninfeasible++; break;
  case MS_FAILED: st->nfailed++; break;
  case MS_BAD_INPUT: st->nbad++; break;
  }
  if (st->nkept < MS_FAIL_KEEP) {
    ms_failure *f = &st->fail[st->nkept++];
    f->t = t;
    for (int j = 0; j < st->njoint && j < MS_MAX_JOINTS; j++)
      f->tau[j] = tau[j];
    f->status = info->status;
    f->ipopt_status = info->ipopt_status;
  }
}

long ms_stats_nbad(const ms_stats *st)
{
  return st->ninfeasible + st->nfailed + st->nbad;
}

void ms_stats_print(const ms_stats *st, FILE *f, const char *label)
{
  for (int k = 0; k < st->nkept; k++) {
    const ms_failure *fl = &st->fail[k];
    fprintf(f, "%s: t=%.6g s: torque [", label, fl->t);
    for (int j = 0; j < st->njoint; j++)
      fprintf(f, "%s%.6g", j ? ", " : "", fl->tau[j]);
    fprintf(f, "] N m: %s", ms_status_name(fl->status));
    if (fl->ipopt_status)
      fprintf(f, " (ipopt status %d)", fl->ipopt_status);
    fputc('\n', f);
  }
  long nb = ms_stats_nbad(st);
  if (nb > st->nkept)
    fprintf(f, "%s: ... %ld more failed samples not listed\n", label, nb - st->nkept);
  fprintf(f,
          "%s: %ld samples: %ld solved (%ld zero torque), %ld infeasible, %ld failed, "
          "%ld bad input; max residual %.3g N m; %ld iterations, %ld restarts",
          label, st->nsample, st->nok, st->nzero, st->ninfeasible, st->nfailed, st->nbad,
          st->max_residual, st->iters, st->nretry);
  if (st->nfallback)
    fprintf(f, "; %ld solved by the Ipopt fallback", st->nfallback);
  fputc('\n', f);
}
