/* test_muscle.c — muscle force distribution, fatigue and cost.
 *
 * One program, one CTest test per mode:
 *   test_muscle agree DATA_DIR N     exact vs Ipopt on N torque vectors (p = 3),
 *                                    plus p = 2, p = 4 and the prosthetic leg
 *   test_muscle cases                hand-checkable closed forms, zero, infeasible,
 *                                    bad input, homogeneity
 *   test_muscle fatigue              trapezoid rule, breakdowns, Phi
 *   test_muscle batch DATA_DIR N     batched Ipopt NLP vs per-sample solves
 *
 * Oracles: a second solver (Ipopt vs the dual Newton method), closed forms from
 * the KKT conditions, and exact integrals of piecewise-linear functions.
 * Moment arms: thesis Table 5.1 (cm, thesis sign convention: hip + extension,
 * knee + flexion, ankle + plantarflexion), built here directly from the numbers.
 * Torques from Winter (2009) Appendix A in the same convention.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ms.h"
#include "test_check.h"

/* ---- Data ------------------------------------------------------------------ */

enum { NJ = 3, NM = 9 };
/* Table 5.1, cm; rows hip, knee, ankle; muscles in table order. */
static const double table51_cm[NJ][NM] = {
  /* RF    BFL   VAS   BFS   ILI   GLU   GAS   TA    SOL */
  {-4.0, 9.0, 0.0, 0.0, -2.5, 10.0, 0.0, 0.0, 0.0},
  {-4.5, 4.5, -4.5, 4.5, 0.0, 0.0, 6.5, 0.0, 0.0},
  {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 6.0, -4.5, 6.0},
};
enum { RF, BFL, VAS, BFS, ILI, GLU, GAS, TA, SOL };
static double A9[NJ * NM];   /* m */
static double pcsa9[NM];     /* m^2 */

static void build_arms(void)
{
  for (int j = 0; j < NJ; j++)
    for (int i = 0; i < NM; i++)
      A9[j * NM + i] = table51_cm[j][i] * 0.01;
}

/* The header row's column index of `name`, or -1. */
static int col_of(char *header, const char *name)
{
  int k = 0;
  for (char *s = strtok(header, ",\r\n"); s; s = strtok(NULL, ",\r\n"), k++)
    if (!strcmp(s, name))
      return k;
  return -1;
}

static int split(char *line, char **cell, int max)
{
  int k = 0;
  char *s = line;
  while (k < max) {
    cell[k++] = s;
    char *c = strchr(s, ',');
    if (!c)
      break;
    *c = '\0';
    s = c + 1;
  }
  return k;
}

/* PCSA (cm^2 -> m^2) from muscle_strength_9groups.csv. */
static int read_pcsa(const char *dir)
{
  char path[1024], line[4096], hdr[4096];
  snprintf(path, sizeof path, "%s/muscle_strength_9groups.csv", dir);
  FILE *f = fopen(path, "r");
  if (!f)
    return -1;
  int col = -1, nrow = 0;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#')
      continue;
    if (col < 0) {
      strcpy(hdr, line);
      col = col_of(hdr, "PCSAequiv_cm2_at_25Ncm2");
      if (col < 0)
        break;
      continue;
    }
    char *cell[64];
    int nc = split(line, cell, 64);
    if (col < nc && nrow < NM)
      pcsa9[nrow++] = atof(cell[col]) * 1e-4;
  }
  fclose(f);
  return nrow == NM ? 0 : -1;
}

/* Winter's moments, thesis convention: hip = hip extensor moment,
 * knee = -(knee extensor moment), ankle = plantarflexor moment. */
#define WMAX 64
static double wt[WMAX], wtau[WMAX][NJ];
static int nw;

static int read_winter(const char *dir)
{
  char path[1024], line[4096], hdr[4096];
  snprintf(path, sizeof path, "%s/winter2009_appendixA_joint_moments_every3rd.csv", dir);
  FILE *f = fopen(path, "r");
  if (!f)
    return -1;
  int ct = -1, ch = -1, ck = -1, ca = -1, got = 0;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#')
      continue;
    if (!got) {
      got = 1;
      strcpy(hdr, line);
      ct = col_of(hdr, "time_s");
      strcpy(hdr, line);
      ch = col_of(hdr, "M_hip_extensor_Nm");
      strcpy(hdr, line);
      ck = col_of(hdr, "M_knee_extensor_Nm");
      strcpy(hdr, line);
      ca = col_of(hdr, "M_ankle_plantarflexor_Nm");
      if (ct < 0 || ch < 0 || ck < 0 || ca < 0)
        break;
      continue;
    }
    char *cell[64];
    int nc = split(line, cell, 64);
    if (nc <= ca || nw >= WMAX)
      continue;
    wt[nw] = atof(cell[ct]);
    wtau[nw][0] = atof(cell[ch]);
    wtau[nw][1] = -atof(cell[ck]);
    wtau[nw][2] = atof(cell[ca]);
    nw++;
  }
  fclose(f);
  return nw >= 10 ? 0 : -1;
}

/* Winter's torques at stride phase u in [0,1), linear interpolation over the
 * tabulated stride (the last row closes the stride back to the first). */
static void winter_at(double u, double *tau)
{
  u -= floor(u);
  double T = wt[nw - 1] - wt[0];
  double t = wt[0] + u * T;
  int k = 0;
  while (k < nw - 2 && wt[k + 1] < t)
    k++;
  double s = (t - wt[k]) / (wt[k + 1] - wt[k]);
  for (int j = 0; j < NJ; j++)
    tau[j] = (1 - s) * wtau[k][j] + s * wtau[k + 1][j];
}

/* ---- Random numbers (xorshift64*) ------------------------------------------ */
static unsigned long long rng_state = 0x9e3779b97f4a7c15ull;
static double urand(void)
{
  rng_state ^= rng_state >> 12;
  rng_state ^= rng_state << 25;
  rng_state ^= rng_state >> 27;
  return (double)((rng_state * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}
static double nrand(void)
{
  double u1 = urand(), u2 = urand();
  if (u1 < 1e-300)
    u1 = 1e-300;
  return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

static ms_problem *make(int n, int m, const double *A, const double *pcsa, double p,
                        ms_method method, const double *fmax)
{
  ms_def d = ms_default_def();
  d.njoint = n;
  d.nmuscle = m;
  d.arm = A;
  d.pcsa = pcsa;
  d.p = p;
  d.method = method;
  d.fmax = fmax;
  d.fallback = 0; /* the exact method alone: what these tests measure */
  char err[256];
  ms_problem *pb = ms_new(&d, err, sizeof err);
  if (!pb) {
    fprintf(stderr, "ms_new: %s\n", err);
    exit(1);
  }
  return pb;
}

static double resid(int n, int m, const double *A, const double *F, const double *tau)
{
  double r = 0.0;
  for (int j = 0; j < n; j++) {
    double s = -tau[j];
    for (int i = 0; i < m; i++)
      s += A[j * m + i] * F[i];
    if (!(fabs(s) <= r))
      r = fabs(s);
  }
  return r;
}

/* ---- agree ------------------------------------------------------------------ */

typedef struct agree_stats {
  long n, nbad;
  double max_obj_rel, max_f_rel, max_f_small, max_res_exact, max_res_ipopt, min_f;
  double max_kkt;          /* KKT certificate error of the exact solutions */
  double lim_rel, lim_small; /* Ipopt force bounds (depend on p, see agree_run) */
  long exact_iters, ipopt_iters;
} agree_stats;

/* KKT certificate of a solution, independent of both solvers: with
 * g_i = d/dF_i sum (F/PCSA)^p = p (F_i/PCSA_i)^(p-1) / PCSA_i, fit lam by least
 * squares to g_i = (A^T lam)_i over the active muscles (F_i > 0); return the
 * worst of the stationarity error on them and the dual infeasibility
 * max((A^T lam)_i, 0) on the inactive ones, relative to max g. */
static double kkt_error(int n, int m, const double *A, const double *pcsa, double p,
                        const double *F)
{
  double g[MS_MAX_MUSCLES], gmax = 0.0;
  for (int i = 0; i < m; i++) {
    g[i] = F[i] > 0.0 ? p * pow(F[i] / pcsa[i], p - 1.0) / pcsa[i] : 0.0;
    gmax = fmax(gmax, g[i]);
  }
  if (gmax == 0.0)
    return 0.0;
  double M[MS_MAX_JOINTS][MS_MAX_JOINTS + 1] = {{0}};
  for (int i = 0; i < m; i++) {
    if (!(F[i] > 0.0))
      continue;
    for (int j = 0; j < n; j++) {
      for (int k = 0; k < n; k++)
        M[j][k] += A[j * m + i] * A[k * m + i];
      M[j][n] += A[j * m + i] * g[i];
    }
  }
  double tr = 0.0;
  for (int j = 0; j < n; j++)
    tr += M[j][j];
  for (int j = 0; j < n; j++)
    M[j][j] += 1e-14 * tr;
  for (int j = 0; j < n; j++) /* Gauss-Jordan, SPD: no pivoting needed */
    for (int r = 0; r < n; r++) {
      if (r == j)
        continue;
      double f = M[r][j] / M[j][j];
      for (int k = j; k <= n; k++)
        M[r][k] -= f * M[j][k];
    }
  double lam[MS_MAX_JOINTS], err = 0.0;
  for (int j = 0; j < n; j++)
    lam[j] = M[j][n] / M[j][j];
  for (int i = 0; i < m; i++) {
    double c = 0.0;
    for (int j = 0; j < n; j++)
      c += A[j * m + i] * lam[j];
    err = fmax(err, F[i] > 0.0 ? fabs(c - g[i]) : fmax(c, 0.0));
  }
  return err / gmax;
}

/* Compare the two solutions of one torque vector. */
static void compare(agree_stats *as, int n, int m, const double *A, const double *pcsa,
                    double p, const double *tau, const double *Fe, const ms_info *ie,
                    const double *Fi, const ms_info *ii, const char *what, long k)
{
  as->n++;
  as->exact_iters += ie->iters;
  as->ipopt_iters += ii->iters;
  if (ie->status != MS_OK || ii->status != MS_OK) {
    as->nbad++;
    if (as->nbad <= 5)
      fprintf(stderr, "%s sample %ld: tau [%g %g %g]: exact %s, ipopt %s (status %d)\n",
              what, k, tau[0], tau[1], n > 2 ? tau[2] : 0.0, ms_status_name(ie->status),
              ms_status_name(ii->status), ii->ipopt_status);
    return;
  }
  double kk = kkt_error(n, m, A, pcsa, p, Fe);
  if (kk > as->max_kkt)
    as->max_kkt = kk;
  double re = resid(n, m, A, Fe, tau), ri = resid(n, m, A, Fi, tau);
  if (re > as->max_res_exact)
    as->max_res_exact = re;
  if (ri > as->max_res_ipopt)
    as->max_res_ipopt = ri;
  double orel = fabs(ie->objective - ii->objective) /
                fmax(fabs(ie->objective), 1e-300);
  if (orel > as->max_obj_rel)
    as->max_obj_rel = orel;
  double fmx = 0.0;
  for (int i = 0; i < m; i++) {
    fmx = fmax(fmx, Fe[i]);
    as->min_f = fmin(as->min_f, fmin(Fe[i], Fi[i]));
  }
  /* Forces above 0.1 % of the largest: within 1e-6 relative.  Smaller ones
   * (inactive or nearly so): within 1e-5 of the largest force in absolute
   * terms -- an interior-point method leaves a (near-)degenerate inactive
   * muscle at ~(mu / (p w_i))^(1/p), ~1e-6 of the active forces at Ipopt's
   * final mu (docs/muscles.md); the exact solver gives 0 there. */
  const double floor_ = 1e-3 * fmx;
  for (int i = 0; i < m; i++) {
    double d = fabs(Fe[i] - Fi[i]);
    int small = fabs(Fe[i]) < floor_;
    double rel = small ? d / fmax(fmx, 1e-300) : d / fabs(Fe[i]);
    double *mx = small ? &as->max_f_small : &as->max_f_rel;
    double lim = small ? as->lim_small : as->lim_rel;
    if (rel > *mx) {
      *mx = rel;
      if (rel > lim && as->nbad < 5)
        fprintf(stderr, "%s sample %ld muscle %d: exact %.12g ipopt %.12g (max F %.6g)\n",
                what, k, i, Fe[i], Fi[i], fmx);
    }
  }
}

static void report(const agree_stats *as, const char *what)
{
  printf("%-28s %6ld vectors: max |dobj|/obj %.2e, max |dF|/F %.2e (F >= 0.1%% max F), "
         "max |dF|/max F %.2e (smaller F), exact KKT error %.2e, "
         "max residual exact %.2e N m, ipopt %.2e N m, min F %.3g N, "
         "iterations/sample exact %.2f ipopt %.2f, failures %ld\n",
         what, as->n, as->max_obj_rel, as->max_f_rel, as->max_f_small, as->max_kkt, as->max_res_exact,
         as->max_res_ipopt, as->min_f, (double)as->exact_iters / (as->n ? as->n : 1),
         (double)as->ipopt_iters / (as->n ? as->n : 1), as->nbad);
  CHECK(as->nbad == 0, "%s: %ld failures", what, as->nbad);
  CHECK(as->max_obj_rel <= 1e-8, "%s: objective rel diff %.3e", what, as->max_obj_rel);
  CHECK(as->max_f_rel <= as->lim_rel, "%s: force rel diff %.3e", what, as->max_f_rel);
  CHECK(as->max_f_small <= as->lim_small, "%s: small-force diff %.3e of max", what,
        as->max_f_small);
  CHECK(as->max_kkt <= 1e-9, "%s: exact KKT error %.3e", what, as->max_kkt);
  CHECK(as->max_res_exact <= 1e-9, "%s: exact residual %.3e", what, as->max_res_exact);
  CHECK(as->max_res_ipopt <= 1e-9, "%s: ipopt residual %.3e", what, as->max_res_ipopt);
  CHECK(as->min_f >= 0.0, "%s: negative force %.3e", what, as->min_f);
}

/* Torque vector k of a mixed set: the first half follows Winter's stride in
 * time order (phase steps of about 1/100 stride, perturbed, as the walker's
 * samples do; warm starts matter there); the second half is random feasible
 * tau = A F with random F >= 0 (dense: a sparse F gives exactly zero torque at
 * a joint, an exactly degenerate case covered in `cases`). */
static void gen_tau(long k, long N, int n, int m, const double *A, double *tau)
{
  if (k < N / 2) {
    double tw[NJ];
    winter_at(k * 0.0101 + 0.002 * nrand(), tw);
    double sc = 1.0 + 0.2 * nrand();
    for (int j = 0; j < n; j++)
      tau[j] = sc * tw[j] + 3.0 * nrand();
    if (k % 97 == 13) /* near-zero torques now and then */
      for (int j = 0; j < n; j++)
        tau[j] *= 1e-7;
  } else {
    double F[MS_MAX_MUSCLES];
    for (int i = 0; i < m; i++)
      F[i] = 2000.0 * urand();
    for (int j = 0; j < n; j++) {
      tau[j] = 0.0;
      for (int i = 0; i < m; i++)
        tau[j] += A[j * m + i] * F[i];
    }
  }
}

static void agree_run(const char *what, int n, int m, const double *A, const double *pcsa,
                      double p, long N)
{
  ms_problem *pe = make(n, m, A, pcsa, p, MS_EXACT, NULL);
  ms_problem *pi = make(n, m, A, pcsa, p, MS_IPOPT, NULL);
  agree_stats as = {0};
  as.min_f = INFINITY;
  /* Ipopt's accuracy on (near-)degenerate muscles is ~(mu/(p w))^(1/p): it
     worsens with p, so p > 3 gets wider bounds; the exact solutions are held
     to the KKT certificate at every p. */
  as.lim_rel = p > 3.0 ? 1e-3 : 1e-6;
  as.lim_small = p > 3.0 ? 1e-4 : 1e-5;
  double tau[MS_MAX_JOINTS], Fe[MS_MAX_MUSCLES], Fi[MS_MAX_MUSCLES];
  for (long k = 0; k < N; k++) {
    gen_tau(k, N, n, m, A, tau);
    ms_info ie, ii;
    ms_solve(pe, tau, Fe, &ie);
    ms_solve(pi, tau, Fi, &ii);
    compare(&as, n, m, A, pcsa, p, tau, Fe, &ie, Fi, &ii, what, k);
  }
  report(&as, what);
  ms_free(pe);
  ms_free(pi);
}

static int mode_agree(const char *dir, long N)
{
  if (read_pcsa(dir) || read_winter(dir)) {
    fprintf(stderr, "data files not found under %s: skipped\n", dir);
    return 77;
  }
  agree_run("normal leg 3x9, p=3", NJ, NM, A9, pcsa9, 3.0, N);
  long Nsmall = N / 5 > 20 ? N / 5 : 20;
  agree_run("normal leg 3x9, p=2", NJ, NM, A9, pcsa9, 2.0, Nsmall);
  agree_run("normal leg 3x9, p=4", NJ, NM, A9, pcsa9, 4.0, Nsmall);
  agree_run("normal leg 3x9, p=2.5", NJ, NM, A9, pcsa9, 2.5, Nsmall);
  /* Prosthetic leg: hip and knee rows, the six muscles not crossing the ankle. */
  double A6[2 * 6];
  for (int j = 0; j < 2; j++)
    for (int i = 0; i < 6; i++)
      A6[j * 6 + i] = A9[j * NM + i];
  agree_run("prosthetic leg 2x6, p=3", 2, 6, A6, pcsa9, 3.0, Nsmall);
  return failures ? 1 : 0;
}

/* ---- cases ------------------------------------------------------------------ */

static void solve_both(int n, int m, const double *A, const double *pcsa, double p,
                       const double *tau, double *Fe, ms_info *ie, double *Fi, ms_info *ii)
{
  ms_problem *pe = make(n, m, A, pcsa, p, MS_EXACT, NULL);
  ms_problem *pi = make(n, m, A, pcsa, p, MS_IPOPT, NULL);
  ms_solve(pe, tau, Fe, ie);
  ms_solve(pi, tau, Fi, ii);
  ms_free(pe);
  ms_free(pi);
}

static void mode_cases_closed_form(void)
{
  /* Two single-joint muscles of one sign (1 x 2): KKT p w_i F_i^(p-1) = lam a_i
   * with w_i = PCSA_i^-p gives F_i = (lam a_i PCSA_i^p / p)^(1/(p-1)), i.e.
   * F_i proportional to (a_i PCSA_i^p)^(1/(p-1)); for p = 3
   * F_i ~ PCSA_i^(3/2) a_i^(1/2).  The constraint fixes the scale. */
  const double a[2] = {0.06, 0.04}, pc[2] = {205.48e-4, 100.0e-4};
  const double ps[3] = {3.0, 2.0, 4.0};
  for (int k = 0; k < 3; k++) {
    double p = ps[k], tau = 80.0;
    double r0 = pow(a[0] * pow(pc[0], p), 1.0 / (p - 1.0));
    double r1 = pow(a[1] * pow(pc[1], p), 1.0 / (p - 1.0));
    double s = tau / (a[0] * r0 + a[1] * r1);
    double Fx[2] = {s * r0, s * r1};
    if (p == 3.0) {
      double q = pow(pc[0], 1.5) * sqrt(a[0]) / (pow(pc[1], 1.5) * sqrt(a[1]));
      CHECK(fabs(Fx[0] / Fx[1] - q) < 1e-12 * q, "p=3 ratio %.15g vs %.15g", Fx[0] / Fx[1],
            q);
    }
    double Fe[2], Fi[2];
    ms_info ie, ii;
    solve_both(1, 2, a, pc, p, &tau, Fe, &ie, Fi, &ii);
    for (int i = 0; i < 2; i++) {
      CHECK(ie.status == MS_OK && fabs(Fe[i] - Fx[i]) <= 1e-12 * Fx[i],
            "p=%g exact F%d %.15g vs closed form %.15g", p, i, Fe[i], Fx[i]);
      CHECK(ii.status == MS_OK && fabs(Fi[i] - Fx[i]) <= 1e-7 * Fx[i],
            "p=%g ipopt F%d %.15g vs closed form %.15g", p, i, Fi[i], Fx[i]);
    }
    printf("closed-form split p=%g: F = %.10g, %.10g N; exact rel err %.1e, %.1e; "
           "ipopt %.1e, %.1e\n",
           p, Fx[0], Fx[1], fabs(Fe[0] / Fx[0] - 1), fabs(Fe[1] / Fx[1] - 1),
           fabs(Fi[0] / Fx[0] - 1), fabs(Fi[1] / Fx[1] - 1));
  }
}

/* In these single-joint cases the muscles crossing only unloaded joints are
 * exactly degenerate (F_i = 0 with a zero bound multiplier, (A^T lam)_i = 0):
 * an interior-point method approaches them like (mu / (p w_i))^(1/p), which at
 * Ipopt's final mu ~ 1e-11 is ~1e-5 of the active forces.  The exact method
 * gives 0 exactly.  Hence a looser bound for Ipopt here only. */
#define IPOPT_DEGENERATE 1e-4

static void mode_cases_full_leg(void)
{
  double Fe[NM], Fi[NM];
  ms_info ie, ii;
  /* Dorsiflexion torque at the ankle only (thesis ankle - = dorsiflexion): only
   * the tibialis anterior pulls that way, and it crosses no other joint, so
   * F_TA = 20 / 0.045 N and every other force is zero (lam = (0, 0, -), which
   * makes A^T lam <= 0 for every other muscle: the KKT point). */
  double tau1[NJ] = {0.0, 0.0, -20.0};
  solve_both(NJ, NM, A9, pcsa9, 3.0, tau1, Fe, &ie, Fi, &ii);
  CHECK(ie.status == MS_OK && ii.status == MS_OK, "ankle-only: %d %d", ie.status,
        ii.status);
  for (int i = 0; i < NM; i++) {
    double want = i == TA ? 20.0 / 0.045 : 0.0;
    CHECK(fabs(Fe[i] - want) <= 1e-12 * 20.0 / 0.045, "ankle-only exact F[%d] = %.15g",
          i, Fe[i]);
    CHECK(fabs(Fi[i] - want) <= IPOPT_DEGENERATE * 20.0 / 0.045,
          "ankle-only ipopt F[%d] = %.15g", i, Fi[i]);
  }
  /* Knee extension only (thesis knee - = extension): the flexors crossing the
   * knee (BFL, BFS, GAS) pull the wrong way and must stay at zero; vasti and
   * rectus femoris share it; RF's hip flexion is then balanced by a hip
   * extensor.  Check sign-selectivity, the constraint and agreement. */
  double tau2[NJ] = {0.0, -30.0, 0.0};
  solve_both(NJ, NM, A9, pcsa9, 3.0, tau2, Fe, &ie, Fi, &ii);
  CHECK(ie.status == MS_OK && ii.status == MS_OK, "knee-only");
  CHECK(Fe[BFS] == 0.0 && Fe[GAS] == 0.0 && Fe[ILI] == 0.0,
        "knee extension used a flexor: BFS %g GAS %g ILI %g", Fe[BFS], Fe[GAS], Fe[ILI]);
  CHECK(Fe[VAS] > 0.0, "knee extension without the vasti");
  CHECK(resid(NJ, NM, A9, Fe, tau2) <= 1e-9, "knee-only residual");
  for (int i = 0; i < NM; i++)
    CHECK(fabs(Fe[i] - Fi[i]) <= IPOPT_DEGENERATE * 30.0 / 0.045,
          "knee-only F[%d] %.12g vs %.12g", i,
          Fe[i], Fi[i]);
  printf("knee extension 30 N m: VAS %.6g RF %.6g GLU %.6g BFL %.6g N (flexors 0)\n",
         Fe[VAS], Fe[RF], Fe[GLU], Fe[BFL]);
  /* Hip extension only: the hip flexors (RF, ILI) stay at zero. */
  double tau3[NJ] = {40.0, 0.0, 0.0};
  solve_both(NJ, NM, A9, pcsa9, 3.0, tau3, Fe, &ie, Fi, &ii);
  CHECK(ie.status == MS_OK && ii.status == MS_OK, "hip-only");
  CHECK(Fe[ILI] == 0.0, "hip extension used the iliacus: %g", Fe[ILI]);
  for (int i = 0; i < NM; i++)
    CHECK(fabs(Fe[i] - Fi[i]) <= IPOPT_DEGENERATE * 400.0, "hip-only F[%d] %.12g vs %.12g",
          i, Fe[i], Fi[i]);
  /* Zero torque: zero force, exactly, from both. */
  double tau0[NJ] = {0.0, 0.0, 0.0};
  solve_both(NJ, NM, A9, pcsa9, 3.0, tau0, Fe, &ie, Fi, &ii);
  CHECK(ie.status == MS_OK && ii.status == MS_OK, "zero torque status");
  for (int i = 0; i < NM; i++)
    CHECK(Fe[i] == 0.0 && Fi[i] == 0.0, "zero torque F[%d] = %g, %g", i, Fe[i], Fi[i]);
  /* Homogeneity: F(k tau) = k^(1) F(tau) (degree 1 in tau for every p), down
   * to tiny torques. */
  double tau4[NJ] = {25.0, -12.0, 60.0}, F4[NM], Fk[NM];
  ms_problem *pe = make(NJ, NM, A9, pcsa9, 3.0, MS_EXACT, NULL);
  ms_solve(pe, tau4, F4, &ie);
  const double ks[4] = {1e-12, 1e-6, 1e3, 1e8};
  for (int q = 0; q < 4; q++) {
    double tk[NJ];
    for (int j = 0; j < NJ; j++)
      tk[j] = ks[q] * tau4[j];
    ms_reset(pe);
    ms_solve(pe, tk, Fk, &ii);
    CHECK(ii.status == MS_OK, "scaled torque %g status %d", ks[q], ii.status);
    for (int i = 0; i < NM; i++)
      CHECK(fabs(Fk[i] - ks[q] * F4[i]) <= 1e-12 * ks[q] * 1000.0,
            "homogeneity k=%g F[%d] %.15g vs %.15g", ks[q], i, Fk[i], ks[q] * F4[i]);
  }
  /* Non-finite torque: reported, F = NaN. */
  double taun[NJ] = {1.0, NAN, 0.0};
  int st = ms_solve(pe, taun, Fk, &ie);
  CHECK(st == MS_BAD_INPUT && isnan(Fk[0]), "NaN torque: status %d", st);
  ms_free(pe);
}

static void mode_cases_infeasible(void)
{
  /* 2 x 2, both muscles pull both joints the same (positive) way: the cone of
   * the columns (0.05, 0.02) and (0.03, 0.04) holds directions with
   * 0.4 <= tau2/tau1 <= 4/3 only. */
  const double A[4] = {0.05, 0.03, 0.02, 0.04}, pc[2] = {1e-2, 2e-2};
  const double bad[3][2] = {{-10.0, -5.0}, {10.0, -1.0}, {10.0, 2.0}};
  for (int k = 0; k < 3; k++) {
    double Fe[2], Fi[2];
    ms_info ie, ii;
    solve_both(2, 2, A, pc, 3.0, bad[k], Fe, &ie, Fi, &ii);
    CHECK(ie.status == MS_INFEASIBLE, "infeasible %d: exact status %s", k,
          ms_status_name(ie.status));
    CHECK(ii.status == MS_INFEASIBLE, "infeasible %d: ipopt status %s (ipopt %d)", k,
          ms_status_name(ii.status), ii.ipopt_status);
    CHECK(isnan(Fe[0]) && isnan(Fi[0]), "infeasible %d: forces not NaN", k);
    /* The feasibility check's residual gives a Farkas certificate. */
    ms_problem *pe = make(2, 2, A, pc, 3.0, MS_EXACT, NULL);
    double Fn[2];
    double rel = ms_feasibility(pe, bad[k], Fn);
    double y[2] = {bad[k][0] - (A[0] * Fn[0] + A[1] * Fn[1]),
                   bad[k][1] - (A[2] * Fn[0] + A[3] * Fn[1])};
    CHECK(rel > 1e-3, "infeasible %d: nnls residual %g", k, rel);
    CHECK(A[0] * y[0] + A[2] * y[1] <= 1e-12 && A[1] * y[0] + A[3] * y[1] <= 1e-12 &&
              y[0] * bad[k][0] + y[1] * bad[k][1] > 0.0,
          "infeasible %d: not a Farkas certificate", k);
    ms_free(pe);
  }
  /* Inside the cone: the unique solution A^-1 tau. */
  double tau[2] = {10.0, 8.0}, Fe[2], Fi[2];
  ms_info ie, ii;
  solve_both(2, 2, A, pc, 3.0, tau, Fe, &ie, Fi, &ii);
  double det = A[0] * A[3] - A[1] * A[2];
  double Fx[2] = {(A[3] * tau[0] - A[1] * tau[1]) / det,
                  (-A[2] * tau[0] + A[0] * tau[1]) / det};
  for (int i = 0; i < 2; i++) {
    CHECK(ie.status == MS_OK && fabs(Fe[i] - Fx[i]) <= 1e-11 * Fx[i], "2x2 exact F%d", i);
    CHECK(ii.status == MS_OK && fabs(Fi[i] - Fx[i]) <= 1e-7 * Fx[i], "2x2 ipopt F%d", i);
  }
  /* Upper bounds (Ipopt): a knee flexion beyond what the flexors can give is
   * infeasible; a moderate one is solved within the bounds. */
  double fmax[NM];
  for (int i = 0; i < NM; i++)
    fmax[i] = 25e4 * pcsa9[i]; /* 25 N/cm^2 */
  ms_problem *pb = make(NJ, NM, A9, pcsa9, 3.0, MS_IPOPT, fmax);
  double big[NJ] = {0.0, 400.0, 0.0}, F[NM];
  ms_info info;
  int st = ms_solve(pb, big, F, &info);
  CHECK(st == MS_INFEASIBLE, "beyond strength: %s (ipopt %d)", ms_status_name(st),
        info.ipopt_status);
  double mid[NJ] = {30.0, 20.0, 50.0};
  st = ms_solve(pb, mid, F, &info);
  CHECK(st == MS_OK, "bounded solve: %s (ipopt %d)", ms_status_name(st), info.ipopt_status);
  for (int i = 0; i < NM; i++)
    CHECK(F[i] >= 0.0 && F[i] <= fmax[i] * (1 + 1e-9), "bounded F[%d] = %g", i, F[i]);
  ms_free(pb);
}

static void mode_cases_new_errors(void)
{
  char err[256];
  ms_def d = ms_default_def();
  d.njoint = NJ;
  d.nmuscle = NM;
  d.arm = A9;
  d.pcsa = pcsa9;
  d.p = 1.5;
  CHECK(!ms_new(&d, err, sizeof err) && strstr(err, "exponent"), "p=1.5 accepted: %s",
        err);
  d.p = 3.0;
  double fm[NM] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
  d.fmax = fm;
  CHECK(!ms_new(&d, err, sizeof err) && strstr(err, "ipopt"), "fmax with exact: %s", err);
  d.fmax = NULL;
  double pc[NM];
  memcpy(pc, pcsa9, sizeof pc);
  pc[4] = 0.0;
  d.pcsa = pc;
  CHECK(!ms_new(&d, err, sizeof err) && strstr(err, "PCSA"), "zero PCSA: %s", err);
  /* accepted before, and then every solve failed (Ipopt: invalid number) */
  memcpy(pc, pcsa9, sizeof pc);
  pc[4] = 1e-30; /* (pmax / 1e-30)^16 overflows the weight */
  d.p = 16.0;
  CHECK(!ms_new(&d, err, sizeof err) && strstr(err, "overflows"), "PCSA 1e-30 at p 16: %s", err);
  d.p = 3.0;
  d.pcsa = pcsa9;
  d.method = MS_IPOPT;
  fm[2] = INFINITY;
  d.fmax = fm;
  CHECK(!ms_new(&d, err, sizeof err) && strstr(err, "finite"), "Fmax inf accepted: %s", err);
  d.fmax = NULL;
  d.method = MS_EXACT;
  /* a NaN torque has no feasibility (norm2 passed over it, so {NaN, 0, ...} was
     "feasible" with F = 0) */
  ms_problem *pb = ms_new(&d, err, sizeof err);
  CHECK(pb != NULL, "%s", err);
  if (pb) {
    double tau[NJ] = {0}, Fn[NM];
    tau[0] = NAN;
    CHECK(isnan(ms_feasibility(pb, tau, Fn)) && isnan(Fn[0]), "NaN torque feasible");
    ms_free(pb);
  }
  /* sizes out of range are clamped, not used to index */
  ms_stats st;
  ms_stats_init(&st, 12);
  CHECK(st.njoint == MS_MAX_JOINTS, "ms_stats_init(12): njoint %d", st.njoint);
  ms_fatigue fa;
  ms_fatigue_init(&fa, -3, pcsa9, 3.0, 1e6);
  CHECK(fa.m == 0, "ms_fatigue_init(-3): m %d", fa.m);
}

static int mode_cases(void)
{
  for (int i = 0; i < NM; i++) /* fixed PCSA, cm^2 -> m^2 (gait10dof18musc / 25 N/cm^2) */
    pcsa9[i] = (double[]){46.76, 108.0, 200.0, 32.16, 93.68, 77.76, 100.0, 120.0,
                          205.48}[i] * 1e-4;
  mode_cases_closed_form();
  mode_cases_full_leg();
  mode_cases_infeasible();
  mode_cases_new_errors();
  return failures ? 1 : 0;
}

/* ---- fatigue ---------------------------------------------------------------- */

static int mode_fatigue(void)
{
  /* Eq. 5.6 on a known point: sigma = (1, 2, 2) N/cm^2 -> (1 + 8 + 8)^(1/3). */
  const double pc[3] = {1e-4, 2e-4, 3e-4};
  double F[3] = {1.0, 4.0, 6.0}, sp[3];
  double r = ms_fatigue_rate(3, F, pc, 3.0, MS_STRESS_NCM2, sp);
  CHECK(fabs(r - cbrt(17.0)) < 1e-14, "rate %.17g", r);
  CHECK(sp[0] == 1.0 && fabs(sp[1] - 8.0) < 1e-13 && fabs(sp[2] - 8.0) < 1e-13, "sigma^3");
  r = ms_fatigue_rate(3, F, pc, 3.0, MS_STRESS_PA, NULL);
  CHECK(fabs(r / (cbrt(17.0) * 1e4) - 1) < 1e-14, "rate in Pa %.17g", r);
  CHECK(fabs(ms_fatigue_rate(3, F, pc, 2.0, MS_STRESS_NCM2, NULL) - 3.0) < 1e-14, "p=2");

  /* Trapezoid rule, exact for a piecewise-linear rate sampled at its corners:
   * one active muscle, F(t) piecewise linear -> rate = F / PCSA / unit.  Corners
   * at uneven times; the exact integral is the sum of trapezoid areas done by
   * hand below. */
  const double tk[5] = {0.0, 0.013, 0.05, 0.0501, 0.2};
  const double Fk[5] = {0.0, 260.0, 100.0, 100.0, 0.0}; /* N on PCSA 20 cm^2 */
  const double pc1[2] = {20e-4, 10e-4};
  ms_fatigue fa;
  ms_fatigue_init(&fa, 2, pc1, 3.0, MS_STRESS_NCM2);
  for (int k = 0; k < 5; k++) {
    double Fs[2] = {Fk[k], 0.0};
    CHECK(ms_fatigue_add(&fa, tk[k], Fs) == 0, "add %d", k);
  }
  /* rate = F/20 N/cm^2: 0, 13, 5, 5, 0 -> areas 0.013*6.5 + 0.037*9 + 0.0001*5 + 0.1499*2.5 */
  double exact = 0.013 * 6.5 + 0.037 * 9.0 + 0.0001 * 5.0 + 0.1499 * 2.5;
  CHECK(fabs(fa.total - exact) < 1e-14, "trapezoid total %.17g vs %.17g", fa.total, exact);
  CHECK(fabs(fa.share_int[0] - exact) < 1e-14 && fa.share_int[1] == 0.0, "share");
  double rates[5], t5[5];
  for (int k = 0; k < 5; k++) {
    rates[k] = Fk[k] / 20.0;
    t5[k] = tk[k];
  }
  CHECK(fabs(ms_trapz(5, t5, rates) - exact) < 1e-14, "ms_trapz");
  /* an unsolved sample (NaN) is bridged, as the running total bridges a
     sample it is not given: the same samples without it, added one by one */
  {
    ms_fatigue fg;
    ms_fatigue_init(&fg, 2, pc1, 3.0, MS_STRESS_NCM2);
    for (int k = 0; k < 5; k++) {
      double Fs[2] = {Fk[k], 0.0};
      if (k != 2)
        ms_fatigue_add(&fg, tk[k], Fs);
    }
    double rg[5];
    memcpy(rg, rates, sizeof rg);
    rg[2] = NAN;
    /* closed form: 0.013 * 6.5 + (0.037 + 0.0001) * (13 + 5) / 2 + 0.1499 * 2.5 */
    const double bridged = 0.013 * 6.5 + 0.0371 * 9.0 + 0.1499 * 2.5;
    CHECK(fabs(ms_trapz(5, t5, rg) - bridged) < 1e-14 && fabs(fg.total - bridged) < 1e-14,
          "bridged trapezoid %.17g, running total %.17g, exact %.17g", ms_trapz(5, t5, rg),
          fg.total, bridged);
  }
  /* Time must increase; NaN forces are refused. */
  double Fz[2] = {1.0, 1.0}, Fn[2] = {NAN, 0.0};
  CHECK(ms_fatigue_add(&fa, 0.2, Fz) == -1, "repeated time accepted");
  CHECK(ms_fatigue_add(&fa, 0.3, Fn) == -1, "NaN force accepted");

  /* Breakdowns on a many-muscle run: sum of shares = total (Eq. 5.10);
   * sum of per-muscle sigma^3 integrals = trapezoid of the rate cubed. */
  ms_fatigue fb;
  double pcs[4] = {46.76e-4, 108e-4, 200e-4, 32.16e-4};
  ms_fatigue_init(&fb, 4, pcs, 3.0, MS_STRESS_NCM2);
  double ts[101], r3[101];
  for (int k = 0; k <= 100; k++) {
    double t = 0.01 * k, Fm[4];
    for (int i = 0; i < 4; i++)
      Fm[i] = 500.0 * (1.0 + sin(6.28 * t + i)) * (i == 3 && k % 7 == 0 ? 0.0 : 1.0);
    ms_fatigue_add(&fb, t, Fm);
    double rr = ms_fatigue_rate(4, Fm, pcs, 3.0, MS_STRESS_NCM2, NULL);
    ts[k] = t;
    r3[k] = rr * rr * rr;
  }
  double ssum = 0.0, psum = 0.0;
  for (int i = 0; i < 4; i++) {
    ssum += fb.share_int[i];
    psum += fb.sigp_int[i];
  }
  CHECK(fabs(ssum - fb.total) < 1e-12 * fb.total, "shares %.17g vs total %.17g", ssum,
        fb.total);
  double t3 = ms_trapz(101, ts, r3);
  CHECK(fabs(psum - t3) < 1e-12 * t3, "sigma^3 sums %.17g vs %.17g", psum, t3);
  /* Phi = fatigue / distance (Eq. 5.11). */
  CHECK(fabs(ms_phi(2.02, 15.4) - 2.02 / 15.4) < 1e-16, "phi");
  CHECK(isnan(ms_phi(1.0, 0.0)), "phi at zero distance");
  printf("fatigue: trapezoid %.15g (exact %.15g); shares sum %.15g = total %.15g\n",
         fa.total, exact, ssum, fb.total);
  return failures ? 1 : 0;
}

/* ---- batch ------------------------------------------------------------------ */

static int mode_batch(const char *dir, int N)
{
  if (read_pcsa(dir) || read_winter(dir)) {
    fprintf(stderr, "data files not found under %s: skipped\n", dir);
    return 77;
  }
  double *tau = malloc(sizeof(double) * N * NJ);
  double *Fb = malloc(sizeof(double) * N * NM);
  ms_status *st = malloc(sizeof(ms_status) * N);
  for (int k = 0; k < N; k++) {
    winter_at((double)k / N * 2.0, tau + k * NJ); /* two strides */
    if (k == N / 3)
      tau[k * NJ] = tau[k * NJ + 1] = tau[k * NJ + 2] = 0.0;
  }
  ms_problem *pe = make(NJ, NM, A9, pcsa9, 3.0, MS_EXACT, NULL);
  ms_problem *pi = make(NJ, NM, A9, pcsa9, 3.0, MS_IPOPT, NULL);
  ms_info bi;
  int s = ms_solve_batch(pi, N, tau, Fb, st, &bi);
  CHECK(s == MS_OK, "batch status %s (ipopt %d)", ms_status_name(s), bi.ipopt_status);
  double maxd_e = 0.0, maxd_i = 0.0, maxres = 0.0, objsum = 0.0;
  for (int k = 0; k < N; k++) {
    double Fe[NM], Fi[NM];
    ms_info ie, ii;
    ms_solve(pe, tau + k * NJ, Fe, &ie);
    ms_solve(pi, tau + k * NJ, Fi, &ii);
    CHECK(st[k] == MS_OK && ie.status == MS_OK && ii.status == MS_OK, "sample %d", k);
    double fmx = 0.0;
    for (int i = 0; i < NM; i++)
      fmx = fmax(fmx, Fe[i]);
    for (int i = 0; i < NM; i++) {
      double fl = fmax(fabs(Fe[i]), 1e-3 * fmx);
      double de = fl > 0 ? fabs(Fb[k * NM + i] - Fe[i]) / fl : fabs(Fb[k * NM + i]);
      double di = fl > 0 ? fabs(Fb[k * NM + i] - Fi[i]) / fl : fabs(Fb[k * NM + i]);
      maxd_e = fmax(maxd_e, de);
      maxd_i = fmax(maxd_i, di);
    }
    maxres = fmax(maxres, resid(NJ, NM, A9, Fb + k * NM, tau + k * NJ));
    objsum += ie.objective;
  }
  CHECK(maxd_e <= 1e-6, "batch vs exact %.3e", maxd_e);
  CHECK(maxd_i <= 1e-6, "batch vs per-sample ipopt %.3e", maxd_i);
  CHECK(maxres <= 1e-9, "batch residual %.3e", maxres);
  CHECK(fabs(bi.objective - objsum) <= 1e-8 * objsum, "batch objective %.12g vs %.12g",
        bi.objective, objsum);
  for (int i = 0; i < NM; i++)
    CHECK(Fb[(N / 3) * NM + i] == 0.0, "zero-torque sample in batch");
  printf("batch of %d samples: %d Ipopt iterations; max rel diff vs exact %.2e, vs "
         "per-sample ipopt %.2e; max residual %.2e N m\n",
         N, bi.iters, maxd_e, maxd_i, maxres);
  ms_free(pe);
  ms_free(pi);
  free(tau);
  free(Fb);
  free(st);
  return failures ? 1 : 0;
}

int main(int argc, char **argv)
{
  build_arms();
  if (argc >= 2 && !strcmp(argv[1], "agree") && argc == 4)
    return mode_agree(argv[2], atol(argv[3]));
  if (argc >= 2 && !strcmp(argv[1], "cases"))
    return mode_cases();
  if (argc >= 2 && !strcmp(argv[1], "fatigue"))
    return mode_fatigue();
  if (argc >= 2 && !strcmp(argv[1], "batch") && argc == 4)
    return mode_batch(argv[2], atoi(argv[3]));
  fprintf(stderr, "usage: test_muscle agree DATA_DIR N | cases | fatigue | batch DATA_DIR N\n");
  return 2;
}
