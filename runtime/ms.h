/* ms.h — muscle force distribution (thesis Chapter 5) and the fatigue cost.
 *
 * Per leg and output sample: given joint torques tau (n), find muscle forces
 * F (m) that
 *
 *     minimise   sum_i w_i F_i^p,   w_i = 1 / PCSA_i^p   (sum of stress^p)
 *     subject to A F = tau,  F >= 0  (and F <= Fmax, Ipopt method only)
 *
 * A (n x m) holds the moment arms: A[j*m + i] is the arm of muscle i about
 * joint j, signed so that a positive force gives that sign of torque.  Any sign
 * convention works as long as A and tau use the same one.
 *
 * Two solvers behind one interface:
 *   MS_EXACT  Newton's method on the concave dual in the n multipliers (see
 *             docs/muscles.md for the derivation); exact KKT answer, residual
 *             at rounding level, about a microsecond per sample.
 *   MS_IPOPT  Ipopt (interior point) on the primal, exact gradient and diagonal
 *             Hessian; optional upper bounds F <= Fmax; warm-started from the
 *             previous sample; also a batched form (all samples as one NLP).
 *
 * An ms_problem holds the read-only problem data AND the mutable warm-start
 * state and scratch: use one per thread.  ms_solve never allocates (the Ipopt
 * method allocates inside Ipopt).  A failed or infeasible sample is reported
 * in ms_info (never a silent zero): F is set to NaN and the caller penalises.
 *
 * Units: SI throughout (arms m, PCSA m^2, forces N, torques N m); the objective
 * reported in ms_info is sum (F_i/PCSA_i)^p in Pa^p.
 */
#ifndef MS_H
#define MS_H

#include <stddef.h>
#include <stdio.h>

#define MS_MAX_JOINTS 8
#define MS_MAX_MUSCLES 32
#define MS_FAIL_KEEP 16 /* failures whose details ms_stats keeps */

typedef enum ms_method { MS_EXACT = 0, MS_IPOPT = 1 } ms_method;

typedef enum ms_status {
  MS_OK = 0,         /* converged, residual within tolerance */
  MS_INFEASIBLE = 1, /* no F >= 0 (<= Fmax) with A F = tau (certified) */
  MS_FAILED = 2,     /* solver did not converge or reported an error */
  MS_BAD_INPUT = 3   /* non-finite torque */
} ms_status;

/* Problem definition (Box2D style: d = ms_default_def(); set fields; ms_new). */
typedef struct ms_def {
  int njoint;          /* n, 1..MS_MAX_JOINTS */
  int nmuscle;         /* m, 1..MS_MAX_MUSCLES */
  const double *arm;   /* n x m row-major, m (metres); copied */
  const double *pcsa;  /* m, m^2, > 0; copied */
  const double *fmax;  /* m, N, upper bounds, or NULL for none (MS_IPOPT only) */
  double p;            /* objective exponent, 2 <= p <= 16 (default 3) */
  ms_method method;    /* default MS_EXACT */
  double tol;          /* accepted residual ||A F - tau||_inf, N m (default 1e-9) */
  int warm_start;      /* 1 (default): start from the previous sample's answer */
  int max_iter;        /* Newton iterations (exact) / Ipopt iterations; 0 = default */
  double ipopt_tol;    /* Ipopt 'tol' (default 1e-13; mu_min = 1e-3 of it) */
  int fallback;        /* exact method: 1 (default) solves a sample the dual
                          Newton does not (MS_FAILED) again with Ipopt, and
                          flags it in ms_info.fallback; certified infeasible
                          samples stay infeasible.  0: the exact method alone */
} ms_def;

ms_def ms_default_def(void);

/* Result of one solve. */
typedef struct ms_info {
  ms_status status;
  int iters;           /* Newton iterations / Ipopt iterations (all attempts) */
  int retried;         /* 1 if a cold restart was needed */
  int ipopt_status;    /* Ipopt ApplicationReturnStatus of the last attempt (MS_IPOPT) */
  double residual;     /* ||A F - tau||_inf, N m (NaN when F is NaN) */
  double objective;    /* sum_i (F_i / PCSA_i)^p, Pa^p */
  double lambda[MS_MAX_JOINTS]; /* dual multipliers (exact method; normalised) */
  int fallback;        /* 1: the exact method failed and Ipopt solved the sample */
} ms_info;

typedef struct ms_problem ms_problem;

/* Create / free.  On error returns NULL and writes a message into err. */
ms_problem *ms_new(const ms_def *def, char *err, size_t errlen);
void ms_free(ms_problem *pb);

/* Solve one sample: tau (n, N m) -> F (m, N).  Returns info->status (MS_OK = 0).
 * tau = 0 exactly gives F = 0.  On failure F is filled with NaN. */
int ms_solve(ms_problem *pb, const double *tau, double *F, ms_info *info);

/* Forget the warm-start state (next solve is a cold start). */
void ms_reset(ms_problem *pb);

/* Batched Ipopt form: all nsample samples as one block-diagonal NLP
 * (nsample*m variables).  tau is nsample x n, F is nsample x m (row-major).
 * status (optional, nsample) receives per-sample statuses; info the overall one.
 * Works for either method of pb (always uses Ipopt); allocates.  Returns the
 * overall status. */
int ms_solve_batch(ms_problem *pb, int nsample, const double *tau, double *F,
                   ms_status *status, ms_info *info);

/* A run of nsample samples in time order (tau nsample x n, F nsample x m,
 * info nsample), as ms_solve called for each in turn would give them (to the
 * solver's tolerance).  With the Ipopt method: batched NLPs of up to 2048
 * samples (ms_solve_batch; one Ipopt start-up per batch instead of one per
 * sample, about 7 x faster), then the samples they leave unsolved one by one
 * from a cold start; a batched sample's info has its own residual and
 * objective, the batch's Ipopt status, and the batch's iterations on its
 * first sample only.  With the exact method:
 * ms_solve per sample.  Returns the number of samples not solved, or -1 when
 * out of memory (nothing solved). */
long ms_solve_run(ms_problem *pb, int nsample, const double *tau, double *F, ms_info *info);

/* Feasibility check independent of the solvers: nonnegative least squares
 * min ||A F - tau|| over F >= 0 (Lawson-Hanson).  Returns the residual norm
 * relative to ||tau|| (0 when tau = 0); > ~1e-9 means infeasible, and then
 * y = tau - A F is a Farkas certificate (A^T y <= 0, tau . y > 0). Ignores Fmax. */
double ms_feasibility(const ms_problem *pb, const double *tau, double *F_nnls);

int ms_njoint(const ms_problem *pb);
int ms_nmuscle(const ms_problem *pb);
double ms_objective(const ms_problem *pb, const double *F); /* sum (F/PCSA)^p */
const char *ms_status_name(ms_status s);

/* ---- Counting and reporting failures over a run -------------------------- */
typedef struct ms_failure {
  double t;                    /* s, sample time */
  double tau[MS_MAX_JOINTS];   /* N m */
  ms_status status;
  int ipopt_status;
} ms_failure;

typedef struct ms_stats {
  long nsample;      /* samples recorded */
  long nok, nzero;   /* solved (nzero of them had tau = 0) */
  long ninfeasible, nfailed, nbad;
  long iters;        /* total solver iterations */
  long nretry;       /* cold restarts */
  long nfallback;    /* samples the exact method left to its Ipopt fallback (in nok) */
  double max_residual; /* N m, over solved samples */
  int njoint;
  int nkept;         /* failures kept in fail[] (first MS_FAIL_KEEP) */
  ms_failure fail[MS_FAIL_KEEP];
} ms_stats;

void ms_stats_init(ms_stats *st, int njoint); /* njoint clamped to 0..MS_MAX_JOINTS */
void ms_stats_add(ms_stats *st, double t, const double *tau, const ms_info *info);
long ms_stats_nbad(const ms_stats *st); /* infeasible + failed + bad input */
/* One line per kept failure, "t=... tau=[...] status", plus a summary line. */
void ms_stats_print(const ms_stats *st, FILE *f, const char *label);

/* ---- Fatigue (thesis Eq. 5.6, 5.10, 5.11) --------------------------------- */

/* Stress unit used by the fatigue numbers, in Pa per unit. */
#define MS_STRESS_PA 1.0
#define MS_STRESS_NCM2 1.0e4 /* N/cm^2 */
#define MS_STRESS_MPA 1.0e6  /* MPa = N/mm^2: `gait muscles` default (docs/muscles.md) */

/* Fatigue rate of one sample, Eq. 5.6 generalised to p:
 * (sum_i sigma_i^p)^(1/p), sigma_i = F_i / PCSA_i / stress_unit.
 * sigp (optional, m) receives sigma_i^p. */
double ms_fatigue_rate(int m, const double *F, const double *pcsa, double p,
                       double stress_unit, double *sigp);

/* Running trapezoid integrals over the samples of a run. */
typedef struct ms_fatigue {
  int m;
  double p, stress_unit;
  double pcsa[MS_MAX_MUSCLES];     /* m^2 */
  long nsample;
  double t_prev, rate_prev;
  double sigp_prev[MS_MAX_MUSCLES];
  double share_prev[MS_MAX_MUSCLES];
  double total;                    /* integral of the rate (Eq. 5.10): the objective */
  double sigp_int[MS_MAX_MUSCLES]; /* per muscle: integral of sigma_i^p dt */
  double share_int[MS_MAX_MUSCLES];/* per muscle: integral of sigma_i^p / rate^(p-1) dt;
                                      sums over muscles to `total` */
} ms_fatigue;

void ms_fatigue_init(ms_fatigue *fa, int m, const double *pcsa, double p,
                     double stress_unit); /* m clamped to 0..MS_MAX_MUSCLES */
/* Add one sample at time t (s, strictly increasing).  Returns 0, or -1 if t
 * does not increase or F is not finite (sample ignored). */
int ms_fatigue_add(ms_fatigue *fa, double t, const double *F);
/* Trapezoid rule of y over t (n samples), Eq. 5.10.  A non-finite sample (an
 * unsolved one, rate NaN) is bridged: the trapezoid runs from the finite
 * sample before it to the one after, as ms_fatigue_add's total does for the
 * samples it is given. */
double ms_trapz(int n, const double *t, const double *y);
/* Phi = fatigue / distance (Eq. 5.11); NaN when distance <= 0. */
double ms_phi(double fatigue, double distance);

/* ---- Internals (shared by ms_*.c; callers use the functions above) ------- */
struct ms_ipopt; /* Ipopt state, ms_ipopt.c */
struct ms_problem {
  int n, m;
  double p;
  ms_method method;
  double tol, ipopt_tol;
  int warm_start, max_iter;
  double arm[MS_MAX_JOINTS * MS_MAX_MUSCLES]; /* n x m, m */
  double pcsa[MS_MAX_MUSCLES];                /* m^2 */
  double fmax[MS_MAX_MUSCLES];                /* N (has_fmax) */
  int has_fmax;
  /* Normalised problem: x = F * arm_scale / ||tau||, ahat = arm / arm_scale,
     what_i = (pcsa_ref / pcsa_i)^p; then ahat x = tau / ||tau||. */
  double arm_scale, pcsa_ref;
  double ahat[MS_MAX_JOINTS * MS_MAX_MUSCLES];
  double what[MS_MAX_MUSCLES];
  double lam[MS_MAX_JOINTS]; /* warm start of the exact method (normalised) */
  int have_lam;
  struct ms_ipopt *ip;       /* method MS_IPOPT, or the exact method's fallback; else NULL */
  int fallback;
};
int ms_exact_solve_(ms_problem *pb, const double *tau_hat, double tol_hat, double *x,
                    ms_info *info);
/* ||A F - tau||_inf (N m); *scale = max_j sum_i |A_ji F_i| + |tau_j|.  A solve is
   accepted when residual <= tol + 64 eps scale. */
double ms_residual_(const ms_problem *pb, const double *F, const double *tau,
                    double *scale);
struct ms_ipopt *ms_ipopt_new_(const ms_problem *pb, char *err, size_t errlen);
void ms_ipopt_free_(struct ms_ipopt *ip);
void ms_ipopt_reset_(struct ms_ipopt *ip);
int ms_ipopt_solve_(ms_problem *pb, const double *tau_hat, double tnorm, double *x,
                    ms_info *info);

#endif
