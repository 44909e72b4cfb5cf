/* ms_exact.c — the exact muscle force distribution: Newton's method on the dual.
 *
 * Normalised problem (see ms.h internals): minimise sum_i w_i x_i^p subject to
 * A x = t, x >= 0, with ||t|| = 1.  Lagrangian L = sum w x^p - lam.(A x - t);
 * minimising over x >= 0 muscle by muscle, with c = A^T lam:
 *
 *     x_i(lam) = (max(0, c_i) / (p w_i))^(1/(p-1))
 *     g(lam)   = lam.t - sum_i (p-1) w_i x_i^p  =  lam.t - sum_i (p-1)/p c_i x_i
 *     grad g   = t - A x(lam)                     (the torque residual r)
 *     -hess g  = A diag(d) A^T,  d_i = dx_i/dc_i = x_i / ((p-1) c_i)  (c_i > 0)
 *
 * g is concave; its maximiser gives the primal optimum x(lam) (strong duality,
 * the constraints are linear).  We maximise it by Newton's method with a
 * Levenberg-Marquardt shift (the Hessian is singular when fewer than n muscles
 * are active), a step cap and an Armijo backtracking line search that tolerates
 * rounding near the optimum.  Infeasibility (t outside the cone of the columns
 * of A) makes g unbounded above: certified either directly (an iterate with
 * A^T lam <= 0 and lam.t > 0 is a Farkas certificate) or, when Newton does not
 * converge, by the nonnegative least-squares check ms_feasibility().
 */
#include <float.h>
#include <math.h>
#include <string.h>
#ifdef EX_DEBUG
#include <stdio.h>
#endif

#include "ms.h"

#define EX_MAXIT 60
#define EX_MAXLS 60
#define EX_DCAP 1e12 /* cap on d_i (d -> infinity as c_i -> 0+ for p > 2) */

typedef struct ex_point {
  double lam[MS_MAX_JOINTS];
  double c[MS_MAX_MUSCLES];
  double x[MS_MAX_MUSCLES];
  double r[MS_MAX_JOINTS]; /* t - A x */
  double g;                /* dual value */
  double gscale;           /* sum of |terms| of g: rounding scale */
  double rinf;             /* ||r||_inf */
  double rscale;           /* max_j sum_i |A_ji| x_i: rounding scale of r */
  int nactive;
} ex_point;

static inline double x_of(double c, double w, double p)
{
  if (p == 3.0)
    return sqrt(c / (3.0 * w));
  if (p == 2.0)
    return c / (2.0 * w);
  return pow(c / (p * w), 1.0 / (p - 1.0));
}

/* Dual value, forces and residual at pt->lam.  mask (NULL: all muscles) fixes
 * the muscles outside it at zero force (the active-set polish). */
static void evaluate(const ms_problem *pb, const double *t, ex_point *pt,
                     const unsigned char *mask)
{
  const int n = pb->n, m = pb->m;
  const double p = pb->p, k = (p - 1.0) / p;
  double g = 0.0, gs = 0.0;
  double rs[MS_MAX_JOINTS];
  for (int j = 0; j < n; j++) {
    g += pt->lam[j] * t[j];
    gs += fabs(pt->lam[j] * t[j]);
    pt->r[j] = t[j];
    rs[j] = 0.0;
  }
  int na = 0;
  for (int i = 0; i < m; i++) {
    double c = 0.0;
    for (int j = 0; j < n; j++)
      c += pb->ahat[j * m + i] * pt->lam[j];
    pt->c[i] = c;
    if (c > 0.0 && (!mask || mask[i])) {
      double x = x_of(c, pb->what[i], p);
      pt->x[i] = x;
      g -= k * c * x;
      gs += k * c * x;
      for (int j = 0; j < n; j++) {
        double a = pb->ahat[j * m + i];
        pt->r[j] -= a * x;
        rs[j] += fabs(a) * x;
      }
      na++;
    } else {
      pt->x[i] = 0.0;
    }
  }
  double rinf = 0.0, rsc = 0.0;
  for (int j = 0; j < n; j++) {
    if (fabs(pt->r[j]) > rinf || pt->r[j] != pt->r[j])
      rinf = pt->r[j] != pt->r[j] ? INFINITY : fabs(pt->r[j]);
    if (rs[j] > rsc)
      rsc = rs[j];
  }
  pt->g = g;
  pt->gscale = gs;
  pt->rinf = rinf;
  pt->rscale = rsc;
  pt->nactive = na;
}

/* Cholesky solve of the n x n SPD system H d = r (H overwritten). 0 or -1. */
static int chol_solve(int n, double *H, const double *r, double *d)
{
  for (int j = 0; j < n; j++) {
    double s = H[j * n + j];
    for (int k = 0; k < j; k++)
      s -= H[j * n + k] * H[j * n + k];
    if (!(s > 0.0))
      return -1;
    s = sqrt(s);
    H[j * n + j] = s;
    for (int i = j + 1; i < n; i++) {
      double v = H[i * n + j];
      for (int k = 0; k < j; k++)
        v -= H[i * n + k] * H[j * n + k];
      H[i * n + j] = v / s;
    }
  }
  for (int i = 0; i < n; i++) {
    double v = r[i];
    for (int k = 0; k < i; k++)
      v -= H[i * n + k] * d[k];
    d[i] = v / H[i * n + i];
  }
  for (int i = n - 1; i >= 0; i--) {
    double v = d[i];
    for (int k = i + 1; k < n; k++)
      v -= H[k * n + i] * d[k];
    d[i] = v / H[i * n + i];
  }
  return 0;
}

/* Cold start: lam = kappa t, kappa fitted so that A x(lam) matches t in size
 * (x is homogeneous of degree 1/(p-1) in lam).  Returns -1 when no muscle pulls
 * along t (A^T t <= 0): then t itself is a Farkas certificate of infeasibility. */
static int cold_start(const ms_problem *pb, const double *t, ex_point *pt)
{
  const int n = pb->n;
  for (int j = 0; j < n; j++)
    pt->lam[j] = t[j];
  evaluate(pb, t, pt, NULL);
  if (pt->nactive == 0)
    return -1;
  double ut = 0.0, uu = 0.0;
  for (int j = 0; j < n; j++) {
    double u = t[j] - pt->r[j]; /* A x */
    ut += u * t[j];
    uu += u * u;
  }
  if (!(ut > 0.0) || !(uu > 0.0))
    return -1;
  double kappa = pow(ut / uu, pb->p - 1.0);
  for (int j = 0; j < n; j++)
    pt->lam[j] = kappa * t[j];
  evaluate(pb, t, pt, NULL);
  return 0;
}

/* Farkas test of an iterate with no active muscle (A^T lam <= 0). */
static int farkas(const ms_problem *pb, const double *t, const ex_point *pt)
{
  double lt = 0.0, ln = 0.0;
  for (int j = 0; j < pb->n; j++) {
    lt += pt->lam[j] * t[j];
    ln += pt->lam[j] * pt->lam[j];
  }
  return lt > 1e-12 * sqrt(ln);
}

typedef enum { EX_CONVERGED, EX_STALLED, EX_INFEASIBLE } ex_result;

/* Newton iterations from pt (already evaluated). */
static ex_result newton(const ms_problem *pb, const double *t, ex_point *pt, int maxit,
                        int *iters, const unsigned char *mask)
{
  double rprev = INFINITY;
  int slow = 0;
  const int n = pb->n, m = pb->m;
  const double q = 1.0 / (pb->p - 1.0);
  ex_point tr;
  for (int it = 0; it < maxit; it++) {
    double goal = 16.0 * DBL_EPSILON * (pt->rscale > 1.0 ? pt->rscale : 1.0);
    if (pt->rinf <= goal)
      return EX_CONVERGED;
    /* Near the answer Newton converges quadratically; when it does not, a
       muscle sits at the kink c_i = 0 (for p > 2, x_i ~ c_i^(1/(p-1)) has an
       infinite slope there and Newton oscillates across it): hand over to
       the active-set polish. */
    if (pt->rinf < 1e-4 && pt->rinf > 0.25 * rprev) {
      if (++slow >= 2)
        return EX_STALLED;
    } else {
      slow = 0;
    }
    rprev = pt->rinf;
    if (pt->nactive == 0) {
      if (farkas(pb, t, pt))
        return EX_INFEASIBLE;
      return EX_STALLED;
    }
    (*iters)++;
#ifdef EX_DEBUG
    fprintf(stderr, "it %d rinf %.3e g %.17g na %d lam", it, pt->rinf, pt->g, pt->nactive);
    for (int j = 0; j < n; j++)
      fprintf(stderr, " %.6g", pt->lam[j]);
    fprintf(stderr, "\n");
#endif
    /* H = A diag(d) A^T + mu I */
    double H[MS_MAX_JOINTS * MS_MAX_JOINTS];
    memset(H, 0, sizeof(double) * n * n);
    for (int i = 0; i < m; i++) {
      if (!(pt->c[i] > 0.0) || (mask && !mask[i]))
        continue;
      double d = q * pt->x[i] / pt->c[i];
      if (d > EX_DCAP)
        d = EX_DCAP;
      for (int j = 0; j < n; j++) {
        double aj = pb->ahat[j * m + i] * d;
        if (aj == 0.0)
          continue;
        for (int k = 0; k <= j; k++)
          H[j * n + k] += aj * pb->ahat[k * m + i];
      }
    }
    double tr_h = 0.0;
    for (int j = 0; j < n; j++) {
      tr_h += H[j * n + j];
      for (int k = 0; k < j; k++)
        H[k * n + j] = H[j * n + k];
    }
    double mu = 1e-12 * tr_h + 1e-300;
    for (int j = 0; j < n; j++)
      H[j * n + j] += mu;
    double dl[MS_MAX_JOINTS];
    if (chol_solve(n, H, pt->r, dl) != 0)
      return EX_STALLED;
    /* Step cap (a trust region on the multipliers). */
    double dn = 0.0, ln = 0.0, slope = 0.0;
    for (int j = 0; j < n; j++) {
      dn += dl[j] * dl[j];
      ln += pt->lam[j] * pt->lam[j];
      slope += dl[j] * pt->r[j];
    }
    dn = sqrt(dn);
    double cap = 1e2 * (sqrt(ln) > 1.0 ? sqrt(ln) : 1.0);
    double alpha = dn > cap ? cap / dn : 1.0;
    if (!(slope > 0.0) || !isfinite(dn))
      return EX_STALLED;
    int accepted = 0;
    for (int ls = 0; ls < EX_MAXLS; ls++) {
      for (int j = 0; j < n; j++)
        tr.lam[j] = pt->lam[j] + alpha * dl[j];
      evaluate(pb, t, &tr, mask);
      double tolg = 64.0 * DBL_EPSILON * (pt->gscale + tr.gscale);
      if (isfinite(tr.g) &&
          (tr.g >= pt->g + 1e-4 * alpha * slope ||
           (tr.g >= pt->g - tolg && tr.rinf < pt->rinf))) {
        accepted = 1;
        break;
      }
      alpha *= 0.5;
    }
    if (!accepted)
      return EX_STALLED;
    *pt = tr;
  }
  double goal = 16.0 * DBL_EPSILON * (pt->rscale > 1.0 ? pt->rscale : 1.0);
  return pt->rinf <= goal ? EX_CONVERGED : EX_STALLED;
}

/* Active-set polish: primal-dual Newton on the KKT system of an active set S,
 *
 *     p w_i F_i^(p-1) - (A^T lam)_i = 0   (i in S),     A_S F_S - t = 0,
 *
 * in the unknowns (F_S, lam).  Unlike the dual iteration, where F_i(lam) ~
 * c_i^(1/(p-1)) has an infinite slope at c_i = 0, this system is polynomial in
 * F, so Newton converges quadratically even when an active muscle's force is
 * tiny.  A force that would go negative leaves S; a muscle outside S with
 * (A^T lam)_i > 0 beyond rounding (a KKT violation) joins it. */
static ex_result polish(const ms_problem *pb, const double *t, ex_point *pt, int maxit,
                        int *iters)
{
  const int n = pb->n, m = pb->m;
  const double p = pb->p;
  unsigned char S[MS_MAX_MUSCLES];
  double F[MS_MAX_MUSCLES], lam[MS_MAX_JOINTS], c[MS_MAX_MUSCLES];
  double xmax = 0.0, cmax = 0.0;
  for (int i = 0; i < m; i++) {
    if (pt->x[i] > xmax)
      xmax = pt->x[i];
    if (pt->c[i] > cmax)
      cmax = pt->c[i];
  }
  if (!(cmax > 0.0) || !(xmax > 0.0))
    return EX_STALLED;
  for (int i = 0; i < m; i++) {
    S[i] = pt->c[i] > 1e-9 * cmax;
    F[i] = S[i] ? (pt->x[i] > 1e-6 * xmax ? pt->x[i] : 1e-6 * xmax) : 0.0;
  }
  memcpy(lam, pt->lam, sizeof(double) * n);
  for (int it = 0; it < 2 * maxit; it++) {
    /* residuals */
    double r1[MS_MAX_MUSCLES], r2[MS_MAX_JOINTS], r2inf = 0.0, r1inf = 0.0, csc = 0.0,
        rsc = 0.0;
    for (int i = 0; i < m; i++) {
      double ci = 0.0;
      for (int j = 0; j < n; j++)
        ci += pb->ahat[j * m + i] * lam[j];
      c[i] = ci;
      if (fabs(ci) > csc)
        csc = fabs(ci);
      r1[i] = S[i] ? p * pb->what[i] * pow(F[i], p - 1.0) - ci : 0.0;
      if (fabs(r1[i]) > r1inf)
        r1inf = fabs(r1[i]);
    }
    for (int j = 0; j < n; j++) {
      double v = -t[j], a = 0.0;
      for (int i = 0; i < m; i++)
        if (S[i]) {
          v += pb->ahat[j * m + i] * F[i];
          a += fabs(pb->ahat[j * m + i]) * F[i];
        }
      r2[j] = v;
      if (fabs(v) > r2inf)
        r2inf = fabs(v);
      if (a > rsc)
        rsc = a;
    }
    if (r2inf <= 16.0 * DBL_EPSILON * (rsc > 1.0 ? rsc : 1.0) &&
        r1inf <= 64.0 * DBL_EPSILON * (csc > 1.0 ? csc : 1.0)) {
      /* converged on S: KKT for the muscles outside it? */
      int viol = 0;
      for (int i = 0; i < m; i++)
        if (!S[i] && c[i] > 1e-12 * csc) {
          S[i] = 1;
          F[i] = 1e-6 * xmax;
          viol = 1;
        }
      if (!viol) {
        memcpy(pt->lam, lam, sizeof(double) * n);
        for (int i = 0; i < m; i++) {
          pt->x[i] = S[i] ? F[i] : 0.0;
          pt->c[i] = c[i];
        }
        pt->rinf = r2inf;
        pt->rscale = rsc;
        return EX_CONVERGED;
      }
      continue;
    }
    (*iters)++;
    /* Schur complement on lam: M dlam = -r2 + A_S H^-1 r1,
       dF_i = ((A^T dlam)_i - r1_i) / H_i, H_i = p (p-1) w_i F_i^(p-2). */
    double M[MS_MAX_JOINTS * MS_MAX_JOINTS], rhs[MS_MAX_JOINTS], hinv[MS_MAX_MUSCLES];
    memset(M, 0, sizeof(double) * n * n);
    for (int j = 0; j < n; j++)
      rhs[j] = -r2[j];
    for (int i = 0; i < m; i++) {
      if (!S[i])
        continue;
      double H = p * (p - 1.0) * pb->what[i] * (p == 2.0 ? 1.0 : pow(F[i], p - 2.0));
      double hi = H > 0.0 ? 1.0 / H : EX_DCAP;
      if (hi > EX_DCAP)
        hi = EX_DCAP;
      hinv[i] = hi;
      for (int j = 0; j < n; j++) {
        double aj = pb->ahat[j * m + i];
        if (aj == 0.0)
          continue;
        rhs[j] += aj * hi * r1[i];
        for (int k = 0; k <= j; k++)
          M[j * n + k] += aj * hi * pb->ahat[k * m + i];
      }
    }
    double tr = 0.0;
    for (int j = 0; j < n; j++) {
      tr += M[j * n + j];
      for (int k = 0; k < j; k++)
        M[k * n + j] = M[j * n + k];
    }
    for (int j = 0; j < n; j++)
      M[j * n + j] += 1e-13 * tr + 1e-300;
    double dl[MS_MAX_JOINTS];
    if (chol_solve(n, M, rhs, dl) != 0)
      return EX_STALLED;
    /* step; a force that would cross zero leaves the active set */
    int dropped = 0;
    double dF[MS_MAX_MUSCLES];
    for (int i = 0; i < m; i++) {
      if (!S[i])
        continue;
      double v = -r1[i];
      for (int j = 0; j < n; j++)
        v += pb->ahat[j * m + i] * dl[j];
      dF[i] = v * hinv[i];
      if (F[i] + dF[i] <= 0.0)
        dropped = 1;
    }
    for (int j = 0; j < n; j++)
      lam[j] += dl[j];
    for (int i = 0; i < m; i++) {
      if (!S[i])
        continue;
      if (F[i] + dF[i] <= 0.0) {
        /* move at most to 1/10 of the way to zero; drop when already tiny */
        if (F[i] < 1e-12 * xmax) {
          S[i] = 0;
          F[i] = 0.0;
        } else {
          F[i] *= 0.1;
        }
      } else {
        F[i] += dF[i];
      }
    }
    (void)dropped;
  }
  return EX_STALLED;
}

int ms_exact_solve_(ms_problem *pb, const double *t, double tol_hat, double *x,
                    ms_info *info)
{
  const int n = pb->n, m = pb->m;
  const int maxit = pb->max_iter > 0 ? pb->max_iter : EX_MAXIT;
  /* tol_hat: residual accepted when Newton stalls (caller's tolerance / ||tau||). */
  ex_point pt;
  int iters = 0;
  ex_result res = EX_STALLED;
  for (int attempt = 0; attempt < 2; attempt++) {
    int warm = attempt == 0 && pb->warm_start && pb->have_lam;
    if (attempt == 0 && !warm)
      attempt = 1;
    if (warm) {
      memcpy(pt.lam, pb->lam, sizeof(double) * n);
      evaluate(pb, t, &pt, NULL);
      if (pt.nactive == 0 && cold_start(pb, t, &pt) != 0)
        goto infeasible;
    } else {
      if (attempt == 1 && pb->warm_start && pb->have_lam)
        info->retried = 1;
      if (cold_start(pb, t, &pt) != 0)
        goto infeasible;
    }
    res = newton(pb, t, &pt, maxit, &iters, NULL);
    if (res == EX_STALLED)
      res = polish(pb, t, &pt, maxit, &iters);
    if (res != EX_STALLED)
      break;
  }
  info->iters = iters;
  if (res == EX_INFEASIBLE)
    goto infeasible;
  if (res == EX_CONVERGED || pt.rinf <= tol_hat) {
    memcpy(x, pt.x, sizeof(double) * m);
    memcpy(pb->lam, pt.lam, sizeof(double) * n);
    memcpy(info->lambda, pt.lam, sizeof(double) * n);
    pb->have_lam = 1;
    return MS_OK;
  }
  /* Not converged: infeasible or a genuine failure?  Decide independently. */
  pb->have_lam = 0;
  return ms_feasibility(pb, t, NULL) > 1e-9 ? MS_INFEASIBLE : MS_FAILED;
infeasible:
  info->iters = iters;
  pb->have_lam = 0;
  return MS_INFEASIBLE;
}
