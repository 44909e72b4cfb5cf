/* ms_ipopt.c — the muscle force distribution by Ipopt (C interface).
 *
 * Works on the normalised problem of ms.h (x = F * arm_scale / ||tau||, unit
 * torque t): minimise sum_b sum_i w_i x_bi^p subject to A x_b - t_b = 0 and
 * x >= 0 (and x_b - u_b <= 0 when Fmax is given, u_b = Fmax * arm_scale /
 * ||tau_b||), for nb blocks.  One block is the per-sample solve; nb = number
 * of samples is the batched form (objective and constraints separate per
 * block, so its answer equals the per-sample answers).  Torques enter through
 * the constraint functions, not the bounds, because the C interface copies
 * the bounds once at creation; so one IpoptProblem is built and re-solved.
 *
 * Exact derivatives: gradient p w x^(p-1); Hessian of the Lagrangian is the
 * diagonal obj_factor p (p-1) w x^(p-2) (the constraints are linear); the
 * Jacobian is constant (jac_c_constant, jac_d_constant).
 *
 * Ipopt 3.11 facts (docs/muscles.md): its return status is always checked;
 * a cold start is strictly inside the bounds (never F = 0, where the objective
 * is degenerate); a warm start uses the previous sample's primal and dual
 * point pushed strictly inside the bounds, and a failed warm start is retried
 * cold before a failure is reported.
 *
 * Threads: Ipopt's linear solver MUMPS (Debian's sequential build) keeps
 * global state and is not thread-safe: two solves at once in one process
 * crash ("PB allocation in DMUMPS_LOAD_INIT", then a Fortran deallocation
 * error or a segmentation fault; coin-or/Ipopt issue 733), which the
 * optimiser's and the study's worker threads hit when the exact method's
 * fallback ran in two of them.  Every call that can reach MUMPS (creating,
 * solving, freeing a problem) therefore holds one process-wide mutex.  The
 * calls are rare in the exact method's runs (its fallback) and each thread
 * still owns its problem, so the answers do not depend on the scheduling
 * (tests/test_muscle_threads.c).
 */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <coin/IpStdCInterface.h>
#include <pthread.h>

#include "ms.h"

static pthread_mutex_t ipopt_lock = PTHREAD_MUTEX_INITIALIZER;

static IpoptProblem create_locked(int n, double *xl, double *xu, int m, double *gl, double *gu,
                                  int nj, int nh, Eval_F_CB f, Eval_G_CB g, Eval_Grad_F_CB gr,
                                  Eval_Jac_G_CB jac, Eval_H_CB h)
{
  pthread_mutex_lock(&ipopt_lock);
  IpoptProblem p = CreateIpoptProblem(n, xl, xu, m, gl, gu, nj, nh, 0, f, g, gr, jac, h);
  pthread_mutex_unlock(&ipopt_lock);
  return p;
}

static void free_locked(IpoptProblem p)
{
  pthread_mutex_lock(&ipopt_lock);
  FreeIpoptProblem(p);
  pthread_mutex_unlock(&ipopt_lock);
}

static enum ApplicationReturnStatus solve_locked(IpoptProblem p, double *x, double *g,
                                                 double *obj, double *mg, double *zl,
                                                 double *zu, void *ud)
{
  pthread_mutex_lock(&ipopt_lock);
  const enum ApplicationReturnStatus st = IpoptSolve(p, x, g, obj, mg, zl, zu, ud);
  pthread_mutex_unlock(&ipopt_lock);
  return st;
}

typedef struct ip_data {
  const ms_problem *pb;
  int nb;        /* blocks */
  double *th;    /* nb x n unit torques */
  double *ub;    /* nb x m scaled upper bounds, or NULL */
  int iters;     /* iterations of the current solve (intermediate callback) */
} ip_data;

struct ms_ipopt {
  IpoptProblem prob;
  ip_data ud;
  int nv, nc;
  double th[MS_MAX_JOINTS];
  double ub[MS_MAX_MUSCLES];
  double x[MS_MAX_MUSCLES], zl[MS_MAX_MUSCLES], zu[MS_MAX_MUSCLES];
  double mg[MS_MAX_JOINTS + MS_MAX_MUSCLES];
  double g[MS_MAX_JOINTS + MS_MAX_MUSCLES];
  int have_warm;
  int warm_on; /* current value of the warm_start_init_point option */
};

/* ---- Callbacks ------------------------------------------------------------ */

static inline double powp(double x, double p)
{
  if (p == 3.0)
    return x * x * x;
  if (p == 2.0)
    return x * x;
  return x > 0.0 ? pow(x, p) : 0.0;
}

static Bool cb_f(Index nv, Number *x, Bool new_x, Number *obj, UserDataPtr u)
{
  (void)new_x;
  const ip_data *d = u;
  const ms_problem *pb = d->pb;
  const int m = pb->m;
  double s = 0.0;
  for (Index k = 0; k < nv; k++)
    s += pb->what[k % m] * powp(x[k], pb->p);
  *obj = s;
  return isfinite(s);
}

static Bool cb_grad(Index nv, Number *x, Bool new_x, Number *gr, UserDataPtr u)
{
  (void)new_x;
  const ip_data *d = u;
  const ms_problem *pb = d->pb;
  const int m = pb->m;
  const double p = pb->p;
  for (Index k = 0; k < nv; k++)
    gr[k] = p * pb->what[k % m] * powp(x[k], p - 1.0);
  return 1;
}

static Bool cb_g(Index nv, Number *x, Bool new_x, Index nc, Number *g, UserDataPtr u)
{
  (void)new_x;
  (void)nv;
  (void)nc;
  const ip_data *d = u;
  const ms_problem *pb = d->pb;
  const int n = pb->n, m = pb->m;
  for (int b = 0; b < d->nb; b++) {
    const double *xb = x + (size_t)b * m;
    for (int j = 0; j < n; j++) {
      double s = -d->th[(size_t)b * n + j];
      for (int i = 0; i < m; i++)
        s += pb->ahat[j * m + i] * xb[i];
      g[(size_t)b * n + j] = s;
    }
  }
  if (d->ub) {
    double *gu = g + (size_t)d->nb * n;
    for (size_t k = 0; k < (size_t)d->nb * m; k++)
      gu[k] = x[k] - d->ub[k];
  }
  return 1;
}

static Bool cb_jac(Index nv, Number *x, Bool new_x, Index nc, Index nele, Index *irow,
                   Index *jcol, Number *val, UserDataPtr u)
{
  (void)x;
  (void)new_x;
  (void)nv;
  (void)nc;
  (void)nele;
  const ip_data *d = u;
  const ms_problem *pb = d->pb;
  const int n = pb->n, m = pb->m;
  Index e = 0;
  for (int b = 0; b < d->nb; b++)
    for (int j = 0; j < n; j++)
      for (int i = 0; i < m; i++) {
        double a = pb->ahat[j * m + i];
        if (a == 0.0)
          continue;
        if (val) {
          val[e] = a;
        } else {
          irow[e] = b * n + j;
          jcol[e] = b * m + i;
        }
        e++;
      }
  if (d->ub) {
    for (int k = 0; k < d->nb * m; k++) {
      if (val) {
        val[e] = 1.0;
      } else {
        irow[e] = d->nb * n + k;
        jcol[e] = k;
      }
      e++;
    }
  }
  return 1;
}

static Bool cb_h(Index nv, Number *x, Bool new_x, Number objf, Index nc, Number *lam,
                 Bool new_lam, Index nele, Index *irow, Index *jcol, Number *val,
                 UserDataPtr u)
{
  (void)new_x;
  (void)nc;
  (void)lam;
  (void)new_lam;
  (void)nele;
  const ip_data *d = u;
  const ms_problem *pb = d->pb;
  const int m = pb->m;
  const double p = pb->p;
  for (Index k = 0; k < nv; k++) {
    if (val) {
      double xk = x[k];
      double h = p == 2.0 ? 1.0 : (p == 3.0 ? xk : (xk > 0.0 ? pow(xk, p - 2.0) : 0.0));
      val[k] = objf * p * (p - 1.0) * pb->what[k % m] * h;
    } else {
      irow[k] = k;
      jcol[k] = k;
    }
  }
  return 1;
}

static Bool cb_iter(Index alg_mod, Index iter, Number obj, Number inf_pr, Number inf_du,
                    Number mu, Number d_norm, Number reg, Number a_du, Number a_pr,
                    Index ls, UserDataPtr u)
{
  (void)alg_mod;
  (void)obj;
  (void)inf_pr;
  (void)inf_du;
  (void)mu;
  (void)d_norm;
  (void)reg;
  (void)a_du;
  (void)a_pr;
  (void)ls;
  ip_data *d = u;
  d->iters = iter;
  return 1;
}

/* ---- Problem construction ------------------------------------------------- */

static int nnz_arm(const ms_problem *pb)
{
  int e = 0;
  for (int k = 0; k < pb->n * pb->m; k++)
    e += pb->ahat[k] != 0.0;
  return e;
}

static IpoptProblem make_problem(const ms_problem *pb, int nb, int with_ub)
{
  const int n = pb->n, m = pb->m;
  const int nv = nb * m, nc = nb * n + (with_ub ? nb * m : 0);
  double *xl = malloc(sizeof(double) * nv), *xu = malloc(sizeof(double) * nv);
  double *gl = malloc(sizeof(double) * nc), *gu = malloc(sizeof(double) * nc);
  IpoptProblem prob = NULL;
  if (xl && xu && gl && gu) {
    for (int k = 0; k < nv; k++) {
      xl[k] = 0.0;
      xu[k] = 2e19;
    }
    for (int k = 0; k < nc; k++) {
      gl[k] = k < nb * n ? 0.0 : -2e19;
      gu[k] = 0.0;
    }
    int nj = nb * nnz_arm(pb) + (with_ub ? nb * m : 0);
    prob = create_locked(nv, xl, xu, nc, gl, gu, nj, nv, cb_f, cb_g, cb_grad, cb_jac, cb_h);
  }
  free(xl);
  free(xu);
  free(gl);
  free(gu);
  if (!prob)
    return NULL;
  int ok = 1;
  ok &= AddIpoptIntOption(prob, "print_level", 0);
  ok &= AddIpoptStrOption(prob, "sb", "yes");
  /* A batch (nb blocks in one NLP) stops at 1e-12 at the tightest: at 1e-13
     the walkers' 1001-sample legs ended at status 3 (search direction too
     small) or at the iteration limit in 5 of 12 runs (normal, flexible,
     SACH at p = 3 and 8), and were then solved one by one (5 000-8 000
     iterations instead of 30-110); at 1e-12 all 12 solve, their forces
     within 4e-7 N of the exact solver's (bench_muscle; largest 1121 N), and
     each sample's residual is still checked against tol below. */
  const double tol = nb > 1 && pb->ipopt_tol < 1e-12 ? 1e-12 : pb->ipopt_tol;
  ok &= AddIpoptNumOption(prob, "tol", tol);
  ok &= AddIpoptNumOption(prob, "constr_viol_tol", 1e-12);
  ok &= AddIpoptNumOption(prob, "compl_inf_tol", tol);
  ok &= AddIpoptNumOption(prob, "mu_min", 1e-3 * tol);
  ok &= AddIpoptNumOption(prob, "acceptable_tol", 1e-9);
  /* the problem is normalised already (forces by the largest PCSA, torques by
     their norm); Ipopt's gradient-based scaling would shrink the objective by
     its gradient at the start, which for p = 8 (weights (PCSA_max/PCSA_i)^8)
     flattened it until the search direction became too small on ordinary
     walking torques (status 3) */
  ok &= AddIpoptStrOption(prob, "nlp_scaling_method", "none");
  ok &= AddIpoptStrOption(prob, "mu_strategy", "adaptive");
  ok &= AddIpoptStrOption(prob, "hessian_constant", "no");
  ok &= AddIpoptStrOption(prob, "jac_c_constant", "yes");
  ok &= AddIpoptStrOption(prob, "jac_d_constant", "yes");
  ok &= AddIpoptNumOption(prob, "bound_relax_factor", 0.0);
  ok &= AddIpoptStrOption(prob, "linear_solver", "mumps");
  ok &= AddIpoptIntOption(prob, "max_iter", pb->max_iter > 0 ? pb->max_iter : 200);
  ok &= AddIpoptNumOption(prob, "warm_start_bound_push", 1e-9);
  ok &= AddIpoptNumOption(prob, "warm_start_bound_frac", 1e-9);
  ok &= AddIpoptNumOption(prob, "warm_start_slack_bound_push", 1e-9);
  ok &= AddIpoptNumOption(prob, "warm_start_slack_bound_frac", 1e-9);
  ok &= AddIpoptNumOption(prob, "warm_start_mult_bound_push", 1e-9);
  ok &= AddIpoptStrOption(prob, "warm_start_init_point", "no");
  SetIntermediateCallback(prob, cb_iter);
  if (!ok) {
    free_locked(prob);
    return NULL;
  }
  return prob;
}

static void set_warm(IpoptProblem prob, int on, int *state)
{
  if (*state == on)
    return;
  AddIpoptStrOption(prob, "warm_start_init_point", on ? "yes" : "no");
  /* warm: start the barrier parameter near where the last solve ended */
  AddIpoptNumOption(prob, "mu_init", on ? 1e-9 : 0.1);
  *state = on;
}

/* Cold start strictly inside the bounds, from the problem data only. */
static void cold_point(const ms_problem *pb, const double *t, const double *ub, double *x)
{
  for (int i = 0; i < pb->m; i++) {
    double c = 0.0;
    for (int j = 0; j < pb->n; j++)
      c += pb->ahat[j * pb->m + i] * t[j];
    x[i] = 0.3 + (c > 0.0 ? c : 0.0);
    if (ub && x[i] > 0.5 * ub[i])
      x[i] = 0.5 * ub[i];
  }
}

struct ms_ipopt *ms_ipopt_new_(const ms_problem *pb, char *err, size_t errlen)
{
  struct ms_ipopt *ip = calloc(1, sizeof *ip);
  if (!ip) {
    snprintf(err, errlen, "muscle problem: out of memory");
    return NULL;
  }
  ip->prob = make_problem(pb, 1, pb->has_fmax);
  if (!ip->prob) {
    if (err && errlen)
      snprintf(err, errlen, "muscle problem: Ipopt problem could not be created");
    free(ip);
    return NULL;
  }
  ip->nv = pb->m;
  ip->nc = pb->n + (pb->has_fmax ? pb->m : 0);
  ip->ud.pb = pb;
  ip->ud.nb = 1;
  ip->ud.th = ip->th;
  ip->ud.ub = pb->has_fmax ? ip->ub : NULL;
  ip->warm_on = 0;
  return ip;
}

void ms_ipopt_free_(struct ms_ipopt *ip)
{
  if (!ip)
    return;
  free_locked(ip->prob);
  free(ip);
}

void ms_ipopt_reset_(struct ms_ipopt *ip) { ip->have_warm = 0; }

static int ok_status(enum ApplicationReturnStatus s)
{
  return s == Solve_Succeeded || s == Solved_To_Acceptable_Level;
}

int ms_ipopt_solve_(ms_problem *pb, const double *t, double tnorm, double *xout,
                    ms_info *info)
{
  struct ms_ipopt *ip = pb->ip;
  const int n = pb->n, m = pb->m;
  memcpy(ip->th, t, sizeof(double) * n);
  if (pb->has_fmax)
    for (int i = 0; i < m; i++)
      ip->ub[i] = pb->fmax[i] * pb->arm_scale / tnorm;
  double x[MS_MAX_MUSCLES], zl[MS_MAX_MUSCLES], zu[MS_MAX_MUSCLES];
  double mg[MS_MAX_JOINTS + MS_MAX_MUSCLES];
  enum ApplicationReturnStatus st = Internal_Error;
  int iters = 0;
  for (int attempt = 0; attempt < 2; attempt++) {
    int warm = attempt == 0 && pb->warm_start && ip->have_warm;
    if (attempt == 0 && !warm)
      attempt = 1; /* a cold first attempt is the only one */
    if (warm) {
      double xmax = 0.0;
      for (int i = 0; i < m; i++)
        if (ip->x[i] > xmax)
          xmax = ip->x[i];
      double push = 1e-8 * (xmax > 1.0 ? xmax : 1.0);
      for (int i = 0; i < m; i++) {
        x[i] = ip->x[i] > push ? ip->x[i] : push;
        if (pb->has_fmax && x[i] > ip->ub[i] - push)
          x[i] = ip->ub[i] > 2.0 * push ? ip->ub[i] - push : 0.5 * ip->ub[i];
        zl[i] = ip->zl[i] > 1e-12 ? ip->zl[i] : 1e-12;
        zu[i] = 0.0;
      }
      memcpy(mg, ip->mg, sizeof(double) * ip->nc);
      for (int k = n; k < ip->nc; k++)
        if (mg[k] < 1e-12)
          mg[k] = 1e-12; /* inequality multipliers strictly positive */
    } else {
      cold_point(pb, t, pb->has_fmax ? ip->ub : NULL, x);
      memset(zl, 0, sizeof zl);
      memset(zu, 0, sizeof zu);
      memset(mg, 0, sizeof mg);
    }
    set_warm(ip->prob, warm, &ip->warm_on);
    ip->ud.iters = 0;
    double obj = 0.0;
    st = solve_locked(ip->prob, x, ip->g, &obj, mg, zl, zu, &ip->ud);
    iters += ip->ud.iters;
    if (ok_status(st))
      break;
    if (st == Infeasible_Problem_Detected && !warm)
      break;
    if (warm)
      info->retried = 1;
  }
  info->iters = iters;
  info->ipopt_status = (int)st;
  if (ok_status(st)) {
    memcpy(ip->x, x, sizeof(double) * m);
    memcpy(ip->zl, zl, sizeof(double) * m);
    memcpy(ip->zu, zu, sizeof(double) * m);
    memcpy(ip->mg, mg, sizeof(double) * ip->nc);
    ip->have_warm = 1;
    memcpy(xout, x, sizeof(double) * m);
    return MS_OK;
  }
  ip->have_warm = 0;
  if (st == Infeasible_Problem_Detected)
    return MS_INFEASIBLE;
  if (!pb->has_fmax && ms_feasibility(pb, t, NULL) > 1e-9)
    return MS_INFEASIBLE;
  return MS_FAILED;
}

/* ---- Batched form --------------------------------------------------------- */

int ms_solve_batch(ms_problem *pb, int ns, const double *tau, double *F, ms_status *status,
                   ms_info *info)
{
  ms_info local;
  if (!info)
    info = &local;
  memset(info, 0, sizeof *info);
  const int n = pb->n, m = pb->m;
  int *blk = malloc(sizeof(int) * (ns > 0 ? ns : 1));    /* sample of each block */
  double *tn = malloc(sizeof(double) * (ns > 0 ? ns : 1)); /* ||tau|| per block */
  double *th = malloc(sizeof(double) * (size_t)(ns > 0 ? ns : 1) * n);
  double *ub = pb->has_fmax ? malloc(sizeof(double) * (size_t)(ns > 0 ? ns : 1) * m) : NULL;
  double *x = malloc(sizeof(double) * (size_t)(ns > 0 ? ns : 1) * m);
  int overall = MS_OK, nb = 0;
  if (!blk || !tn || !th || !x || (pb->has_fmax && !ub)) {
    overall = MS_FAILED;
    for (int s = 0; s < ns; s++) {
      if (status)
        status[s] = MS_FAILED;
      for (int i = 0; i < m; i++)
        F[(size_t)s * m + i] = NAN;
    }
    goto done;
  }
  for (int s = 0; s < ns; s++) {
    const double *ts = tau + (size_t)s * n;
    double *Fs = F + (size_t)s * m;
    int finite = 1;
    double mx = 0.0, nrm = 0.0;
    for (int j = 0; j < n; j++) {
      if (!isfinite(ts[j]))
        finite = 0;
      else if (fabs(ts[j]) > mx)
        mx = fabs(ts[j]);
    }
    if (!finite) {
      if (status)
        status[s] = MS_BAD_INPUT;
      overall = MS_BAD_INPUT;
      for (int i = 0; i < m; i++)
        Fs[i] = NAN;
      continue;
    }
    if (mx == 0.0) {
      if (status)
        status[s] = MS_OK;
      for (int i = 0; i < m; i++)
        Fs[i] = 0.0;
      continue;
    }
    for (int j = 0; j < n; j++)
      nrm += (ts[j] / mx) * (ts[j] / mx);
    nrm = mx * sqrt(nrm);
    blk[nb] = s;
    tn[nb] = nrm;
    for (int j = 0; j < n; j++)
      th[(size_t)nb * n + j] = ts[j] / nrm;
    if (ub)
      for (int i = 0; i < m; i++)
        ub[(size_t)nb * m + i] = pb->fmax[i] * pb->arm_scale / nrm;
    nb++;
  }
  if (nb > 0) {
    IpoptProblem prob = make_problem(pb, nb, pb->has_fmax);
    enum ApplicationReturnStatus st = Internal_Error;
    if (prob) {
      ip_data ud = {pb, nb, th, ub, 0};
      for (int b = 0; b < nb; b++)
        cold_point(pb, th + (size_t)b * n, ub ? ub + (size_t)b * m : NULL,
                   x + (size_t)b * m);
      st = solve_locked(prob, x, NULL, NULL, NULL, NULL, NULL, &ud);
      info->iters = ud.iters;
      free_locked(prob);
    }
    info->ipopt_status = (int)st;
    for (int b = 0; b < nb; b++) {
      int s = blk[b];
      const double *ts = tau + (size_t)s * n;
      double *Fs = F + (size_t)s * m;
      int sst = MS_OK;
      if (ok_status(st)) {
        double fs = tn[b] / pb->arm_scale;
        for (int i = 0; i < m; i++) {
          double xi = x[(size_t)b * m + i];
          Fs[i] = (xi > 0.0 ? xi : 0.0) * fs;
        }
        double sc, r = ms_residual_(pb, Fs, ts, &sc);
        if (!(r <= pb->tol + 64.0 * DBL_EPSILON * sc))
          sst = MS_FAILED;
        else if (r > info->residual)
          info->residual = r;
      } else {
        sst = (!pb->has_fmax && ms_feasibility(pb, ts, NULL) > 1e-9) ? MS_INFEASIBLE
              : st == Infeasible_Problem_Detected && pb->has_fmax ? MS_INFEASIBLE
                                                                  : MS_FAILED;
      }
      if (sst != MS_OK) {
        for (int i = 0; i < m; i++)
          Fs[i] = NAN;
        if (overall == MS_OK || sst == MS_FAILED)
          overall = sst;
      } else {
        info->objective += ms_objective(pb, Fs);
      }
      if (status)
        status[s] = (ms_status)sst;
    }
  }
done:
  if (overall != MS_OK)
    info->residual = info->objective = NAN;
  info->status = (ms_status)overall;
  free(blk);
  free(tn);
  free(th);
  free(ub);
  free(x);
  return overall;
}
