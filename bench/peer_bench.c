/* peer_bench.c — `gait bench` (see peer_bench.h, docs/benchmarks.md).
 *
 * 1. Agreement: M(q) and qdd at 100 random states from our code (numeric
 *    plant rt_crba, and the generated code when built in), MuJoCo and
 *    Simbody, in our coordinates; worst relative difference must be <= 1e-9
 *    or no timing is printed.
 * 2. Dynamics timing: ns per call, medians of batches with min-max.
 * 3. Whole simulation, same forces: our contact law and controller
 *    (rt_sim_eval) applied in every engine; error against a tight-tolerance
 *    reference versus wall time (work-precision).
 * 4. The driven pendulum of thesis 3.1.2 (bench_pendulum.c).
 */
#include "peer_bench.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/utsname.h>

#include "bdf.h"
#include "gm_model.h"
#include "gu_util.h"
#include "peer_model.h"
#include "peer_mujoco.h"
#include "peer_plot.h"
#include "peer_simbody.h"
#include "peer_sundials.h"
#include "rt_plant.h"
#include "rt_sim.h"

#ifdef GAIT_HAVE_GENERATED
#include "gen_desc.h"
#endif

#ifndef GAIT_BENCH_MODELS_DIR
#define GAIT_BENCH_MODELS_DIR "models"
#endif

#define NAGREE 100
#define AGREE_TOL 1e-9
#define NTSTATE 64

/* ---- small helpers ------------------------------------------------------ */

static unsigned long long g_rng = 0x9e3779b97f4a7c15ull;
static double urand(double lo, double hi)
{
  g_rng = g_rng * 6364136223846793005ull + 1442695040888963407ull;
  return lo + (hi - lo) * ((double)(g_rng >> 11) / 9007199254740992.0);
}

static int lu_solve(double *A, int n, double *b)
{
  for (int k = 0; k < n; k++) {
    int piv = k;
    for (int i = k + 1; i < n; i++)
      if (fabs(A[i * n + k]) > fabs(A[piv * n + k]))
        piv = i;
    if (!(fabs(A[piv * n + k]) > 0))
      return 1;
    if (piv != k) {
      for (int j = 0; j < n; j++) {
        double t = A[k * n + j];
        A[k * n + j] = A[piv * n + j];
        A[piv * n + j] = t;
      }
      double t = b[k];
      b[k] = b[piv];
      b[piv] = t;
    }
    for (int i = k + 1; i < n; i++) {
      double l = A[i * n + k] / A[k * n + k];
      for (int j = k + 1; j < n; j++)
        A[i * n + j] -= l * A[k * n + j];
      b[i] -= l * b[k];
    }
  }
  for (int i = n - 1; i >= 0; i--) {
    double s = b[i];
    for (int j = i + 1; j < n; j++)
      s -= A[i * n + j] * b[j];
    b[i] = s / A[i * n + i];
  }
  return 0;
}

static double rel_diff(const double *a, const double *b, int n)
{
  double d = 0, s = 0;
  for (int i = 0; i < n; i++) {
    if (fabs(a[i] - b[i]) > d || isnan(a[i]))
      d = isnan(a[i]) ? INFINITY : fabs(a[i] - b[i]);
    if (fabs(b[i]) > s)
      s = fabs(b[i]);
  }
  return s > 0 ? d / s : d;
}

static int cmp_d(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

typedef struct tstat {
  double med, min, max;   /* per call, s */
} tstat;

static tstat stats_of(double *v, int n)
{
  qsort(v, (size_t)n, sizeof *v, cmp_d);
  tstat t = {n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]), v[0], v[n - 1]};
  return t;
}

/* ---- the bench's state ---------------------------------------------------- */

typedef struct bench {
  gm_model m;
  rt_plant num;            /* numeric plant (oracle) */
  rt_plant_out po;
  rt_sim_model sm;         /* the simulation, walking profile */
  rt_sim_data sd;
  peer_chain chain;
  char *xml;
  peer_mj *mj;
  peer_sb *sb;
  int nq;
#ifdef GAIT_HAVE_GENERATED
  const gen_desc *gd;
  const gen_desc *gdb;     /* baked variant (numbers folded in), or NULL */
  double p[512];
#endif
  int have_gen;
  FILE *csv;               /* all figures, one CSV */
  double max_zdot;         /* controller states the peers hold fixed */
} bench;

static void csv_row(bench *b, const char *section, const char *engine, const char *setting,
                    const char *quantity, double value, const char *unit)
{
  if (b->csv)
    fprintf(b->csv, "%s,%s,%s,%s,%.9g,%s\n", section, engine, setting, quantity, value, unit);
}

/* ours: numeric M and qdd */
static void ours_num(bench *b, const double *q, const double *qd, const double *Q, double *M,
                     double *qdd)
{
  const int n = b->nq;
  b->num.eval(&b->num, q, qd, &b->po);
  memcpy(M, b->po.M, sizeof(double) * (size_t)(n * n));
  if (qdd) {
    double A[PEER_MAXQ * PEER_MAXQ];
    memcpy(A, b->po.M, sizeof(double) * (size_t)(n * n));
    for (int i = 0; i < n; i++)
      qdd[i] = Q[i] - b->po.bias[i];
    lu_solve(A, n, qdd);
  }
}

#ifdef GAIT_HAVE_GENERATED
static void ours_gen(bench *b, const double *q, const double *qd, const double *Q, double *M,
                     double *qdd)
{
  double f[2 * GM_MAX_CONTACTS] = {0};
  b->gd->mass(q, b->p, M);
  if (qdd)
    b->gd->fwd(q, qd, b->p, Q, f, qdd);
}
#endif

static void random_state(int n, double *q, double *qd, double *Q)
{
  for (int i = 0; i < n; i++) {
    q[i] = i == 1 ? urand(0.5, 1.5) : urand(-1.2, 1.2);
    if (qd)
      qd[i] = urand(-3, 3);
    if (Q)
      Q[i] = urand(-100, 100);
  }
}

/* ---- 1. agreement ------------------------------------------------------- */

typedef struct agree {
  const char *name;
  double dM, dqdd;   /* worst relative difference against the numeric plant */
  int ran;
} agree;

static int run_agreement(bench *b, agree *res, int *nres)
{
  const int n = b->nq;
  int k = 0;
  agree *gen = NULL, *mj = NULL, *sb = NULL;
  if (b->have_gen) {
    gen = &res[k++];
    gen->name = "ours generated";
  }
  if (b->mj) {
    mj = &res[k++];
    mj->name = "MuJoCo";
  }
  if (b->sb) {
    sb = &res[k++];
    sb->name = "Simbody";
  }
  *nres = k;
  for (int i = 0; i < k; i++)
    res[i].dM = res[i].dqdd = 0, res[i].ran = 1;
  g_rng = 12345;
  for (int s = 0; s < NAGREE; s++) {
    double q[PEER_MAXQ], qd[PEER_MAXQ], Q[PEER_MAXQ];
    double M0[PEER_MAXQ * PEER_MAXQ], a0[PEER_MAXQ], M1[PEER_MAXQ * PEER_MAXQ], a1[PEER_MAXQ];
    random_state(n, q, qd, Q);
    ours_num(b, q, qd, Q, M0, a0);
#define CMP(slot)                                                                        \
  do {                                                                                   \
    double dm = rel_diff(M1, M0, n * n), da = rel_diff(a1, a0, n);                       \
    if (dm > (slot)->dM || isnan(dm))                                                    \
      (slot)->dM = isnan(dm) ? INFINITY : dm;                                            \
    if (da > (slot)->dqdd || isnan(da))                                                  \
      (slot)->dqdd = isnan(da) ? INFINITY : da;                                          \
  } while (0)
#ifdef GAIT_HAVE_GENERATED
    if (gen) {
      ours_gen(b, q, qd, Q, M1, a1);
      CMP(gen);
    }
#endif
    if (mj) {
      peer_mj_mass(b->mj, q, M1);
      peer_mj_fwd(b->mj, q, qd, Q, a1);
      CMP(mj);
    }
    if (sb) {
      if (peer_sb_mass(b->sb, q, M1) || peer_sb_fwd(b->sb, q, qd, Q, a1)) {
        sb->dM = sb->dqdd = INFINITY;
      } else {
        CMP(sb);
      }
    }
#undef CMP
  }
  (void)gen;
  int ok = 1;
  printf("\n1. Agreement at %d random states (q, qd, applied generalised force), worst\n"
         "   relative difference against our numeric plant (rt_crba), tolerance %.0e:\n\n",
         NAGREE, AGREE_TOL);
  printf("   %-16s %14s %14s  %s\n", "engine", "M(q)", "qdd", "verdict");
  for (int i = 0; i < k; i++) {
    int pass = res[i].dM <= AGREE_TOL && res[i].dqdd <= AGREE_TOL;
    ok &= pass;
    printf("   %-16s %14.3e %14.3e  %s\n", res[i].name, res[i].dM, res[i].dqdd,
           pass ? "agree" : "DISAGREE");
    csv_row(b, "agreement", res[i].name, "100 states", "M_rel_diff", res[i].dM, "1");
    csv_row(b, "agreement", res[i].name, "100 states", "qdd_rel_diff", res[i].dqdd, "1");
  }
  return ok;
}

/* ---- 2. dynamics timing ---------------------------------------------------- */

typedef struct timed {
  const char *name;
  tstat t;
  int ran;
} timed;

static double g_sink;

/* one batch of ncall evaluations of kind `what`; returns seconds */
static double time_batch(bench *b, int what, const double *qs, const double *qds,
                         const double *Qs, long ncall)
{
  const int n = b->nq;
  double t0 = gu_now(), acc = 0;
  double M[PEER_MAXQ * PEER_MAXQ], A[PEER_MAXQ * PEER_MAXQ], qdd[PEER_MAXQ];
  switch (what) {
  case 0: /* numeric plant: eval + LU solve */
    for (long k = 0; k < ncall; k++) {
      int s = (int)(k % NTSTATE);
      b->num.eval(&b->num, qs + s * n, qds + s * n, &b->po);
      memcpy(A, b->po.M, sizeof(double) * (size_t)(n * n));
      for (int i = 0; i < n; i++)
        qdd[i] = Qs[s * n + i] - b->po.bias[i];
      lu_solve(A, n, qdd);
      acc += qdd[0];
    }
    break;
#ifdef GAIT_HAVE_GENERATED
  case 1: { /* generated fwd */
    double f[2 * GM_MAX_CONTACTS] = {0};
    for (long k = 0; k < ncall; k++) {
      int s = (int)(k % NTSTATE);
      b->gd->fwd(qs + s * n, qds + s * n, b->p, Qs + s * n, f, qdd);
      acc += qdd[0];
    }
    break;
  }
  case 2: { /* generated residual + Jacobians + M (newton) */
    double f[2 * GM_MAX_CONTACTS] = {0}, R[PEER_MAXQ];
    double dq[PEER_MAXQ * PEER_MAXQ], dqd[PEER_MAXQ * PEER_MAXQ];
    for (long k = 0; k < ncall; k++) {
      int s = (int)(k % NTSTATE);
      b->gd->newton(qs + s * n, qds + s * n, qds + ((s + 1) % NTSTATE) * n, b->p,
                    Qs + s * n, f, R, dq, dqd, M);
      acc += R[0] + M[0];
    }
    break;
  }
  case 4: { /* baked generated fwd */
    double f[2 * GM_MAX_CONTACTS] = {0};
    for (long k = 0; k < ncall; k++) {
      int s = (int)(k % NTSTATE);
      b->gdb->fwd(qs + s * n, qds + s * n, NULL, Qs + s * n, f, qdd);
      acc += qdd[0];
    }
    break;
  }
  case 3: /* generated M alone */
    for (long k = 0; k < ncall; k++) {
      int s = (int)(k % NTSTATE);
      b->gd->mass(qs + s * n, b->p, M);
      acc += M[0];
    }
    break;
#endif
  case 10: case 11: case 12: case 13:
    return peer_mj_time(b->mj, what - 10, qs, qds, NTSTATE, ncall);
  case 20: case 21:
    return peer_sb_time(b->sb, what - 20, qs, qds, NTSTATE, ncall);
  default:
    break;
  }
  g_sink += acc;
  (void)M;
  return gu_now() - t0;
}

static tstat time_kind(bench *b, int what, const double *qs, const double *qds,
                       const double *Qs)
{
  /* calibrate: a batch of about 20 ms, 15 batches */
  long ncall = 64;
  for (;;) {
    double t = time_batch(b, what, qs, qds, Qs, ncall);
    if (t < 0) {
      tstat bad = {-1, -1, -1};
      return bad;
    }
    if (t > 0.01 || ncall > (1L << 26))
      break;
    ncall *= 2;
  }
  double v[15];
  for (int r = 0; r < 15; r++)
    v[r] = time_batch(b, what, qs, qds, Qs, ncall) / (double)ncall;
  return stats_of(v, 15);
}

static void run_timing(bench *b)
{
  const int n = b->nq;
  static double qs[NTSTATE * PEER_MAXQ], qds[NTSTATE * PEER_MAXQ], Qs[NTSTATE * PEER_MAXQ];
  g_rng = 777;
  for (int s = 0; s < NTSTATE; s++)
    random_state(n, qs + s * n, qds + s * n, Qs + s * n);
  struct {
    int what;
    const char *name;
    int ok;
  } kinds[] = {
    {1, "ours: generated fwd (qdd)", b->have_gen},
    {2, "ours: generated residual+Jacobians+M", b->have_gen},
    {3, "ours: generated M(q)", b->have_gen},
    {4, "ours: baked generated fwd (qdd)", b->have_gen > 1},
    {0, "ours: numeric plant + LU (qdd)", 1},
    {10, "MuJoCo mj_forward", b->mj != NULL},
    {11, "MuJoCo mj_fwdPosition+mj_fullM", b->mj != NULL},
    {12, "MuJoCo kinematics+comPos+crb+fullM", b->mj != NULL},
    {13, "MuJoCo mj_step (Euler)", b->mj != NULL},
    {20, "Simbody realize(Acceleration)", b->sb != NULL},
    {21, "Simbody realize(Position)+calcM", b->sb != NULL},
  };
  const int nk = (int)(sizeof kinds / sizeof kinds[0]);
  tstat t[16];
  printf("\n2. Dynamics evaluation, per call (median of 15 batches, min-max), same 64\n"
         "   random states cycled in every engine, setting the state included:\n\n");
  printf("   %-40s %10s %18s\n", "evaluation", "median", "min - max");
  for (int k = 0; k < nk; k++) {
    if (!kinds[k].ok) {
      printf("   %-40s %10s\n", kinds[k].name, "n/a");
      t[k].med = -1;
      continue;
    }
    t[k] = time_kind(b, kinds[k].what, qs, qds, Qs);
    printf("   %-40s %8.0f ns %8.0f - %-8.0f\n", kinds[k].name, t[k].med * 1e9,
           t[k].min * 1e9, t[k].max * 1e9);
    csv_row(b, "dynamics", kinds[k].name, "per call", "median", t[k].med * 1e9, "ns");
    csv_row(b, "dynamics", kinds[k].name, "per call", "min", t[k].min * 1e9, "ns");
    csv_row(b, "dynamics", kinds[k].name, "per call", "max", t[k].max * 1e9, "ns");
  }
  /* ratios against the targets: ours = generated fwd, else numeric */
  const double ours = t[0].med > 0 ? t[0].med : t[4].med;
  const char *ours_name = t[0].med > 0 ? "generated fwd" : "numeric plant (no generated code)";
  printf("\n   Ratios (same run), ours = %s:\n", ours_name);
  if (t[5].med > 0) {
    printf("   mj_forward / ours                  %7.1fx   (target >= 10x)  %s\n",
           t[5].med / ours, t[5].med / ours >= 10 ? "met" : "NOT met");
    csv_row(b, "ratio", "MuJoCo", "mj_forward/ours", "ratio", t[5].med / ours, "x");
  }
  if (t[9].med > 0) {
    printf("   Simbody realize(Acc) / ours        %7.1fx   (target >= 50x)  %s\n",
           t[9].med / ours, t[9].med / ours >= 50 ? "met" : "NOT met");
    csv_row(b, "ratio", "Simbody", "realize(Acceleration)/ours", "ratio", t[9].med / ours,
            "x");
  }
  if (t[6].med > 0 && t[2].med > 0)
    printf("   MuJoCo M (fwdPosition+fullM) / ours M  %7.1fx\n", t[6].med / t[2].med);
  if (t[3].med > 0 && t[5].med > 0)
    printf("   mj_forward / ours baked            %7.1fx\n", t[5].med / t[3].med);
  printf("   For scale, before our code existed: mj_forward ~3.1 us, mj_step 3.3 us,\n"
         "   Simbody realize(Acceleration) ~12 us.\n");
}

/* ---- 3. whole simulation --------------------------------------------------- */

typedef struct force_ctx {
  bench *b;
  double z[RT_CTRL_NZ];
  long n;
} force_ctx;

/* Our contact and controller forces as a generalised force Q = tau + Jc^T f. */
static int our_forces(double t, const double *q, const double *qd, double *Q, void *user)
{
  force_ctx *c = user;
  bench *b = c->b;
  const int n = b->nq;
  double y[RT_SIM_MAXY];
  memcpy(y, q, sizeof(double) * (size_t)n);
  memcpy(y + n, qd, sizeof(double) * (size_t)n);
  memcpy(y + 2 * n, c->z, sizeof c->z);
  c->n++;
  if (rt_sim_eval(&b->sm, &b->sd, t, y))
    return 1;
  for (int i = 0; i < n; i++)
    Q[i] = b->sd.rhs[i] + b->sd.po.bias[i];
  for (int k = 0; k < RT_CTRL_NZ; k++)
    if (fabs(b->sd.co.zdot[k]) > b->max_zdot)
      b->max_zdot = fabs(b->sd.co.zdot[k]);
  return 0;
}

static int sim_rhs(double t, const double *y, double *yd, void *user)
{
  bench *b = user;
  return rt_sim_deriv(&b->sm, &b->sd, t, y, yd);
}

static int sim_res(double t, const double *y, const double *yd, double *F, void *user)
{
  bench *b = user;
  return rt_sim_residual(&b->sm, &b->sd, t, y, yd, F);
}

typedef struct ours_ctx {
  bench *b;
  rt_sim_data d;
} ours_ctx;

static int ours_res(double t, const double *y, const double *yd, double *F, void *user)
{
  ours_ctx *c = user;
  return rt_sim_residual(&c->b->sm, &c->d, t, y, yd, F);
}

/* Our BDF stepper on the implicit form; qout [nout*nq]. */
static int run_ours(bench *b, double rtol, double atol, double t_end, int nout, double dt_out,
                    const double *y0, double *qout, peer_run_stats *st)
{
  memset(st, 0, sizeof *st);
  static ours_ctx c;
  c.b = b;
  const int ny = b->sm.ny, n = b->nq;
  double yd0[RT_SIM_MAXY];
  rt_sim_deriv(&b->sm, &c.d, 0.0, y0, yd0);
  bdf_config cfg = bdf_config_default();
  cfg.n = ny;
  cfg.residual = ours_res;
  cfg.user = &c;
  cfg.rtol = rtol;
  cfg.atol = atol;
  cfg.h_max = dt_out;
  cfg.max_steps = 10000000;
  bdf_status bs;
  char msg[256];
  bdf *s = bdf_new(&cfg, &bs, msg, sizeof msg);
  if (!s) {
    st->failed = 1;
    snprintf(st->message, sizeof st->message, "%.150s", msg);
    return 1;
  }
  double t0 = gu_now(), t = 0;
  bdf_init(s, 0.0, y0, yd0);
  bdf_set_stop_time(s, t_end);
  for (int k = 0; k < nout; k++) {
    double tk = (k + 1) * dt_out, y[RT_SIM_MAXY];
    bs = bdf_step_to(s, tk, &t);
    if (bs < 0) {
      st->failed = 1;
      snprintf(st->message, sizeof st->message, "%.150s", bdf_last_message(s));
      break;
    }
    bdf_interp(s, t, y, NULL);
    memcpy(qout + (size_t)k * (size_t)n, y, sizeof(double) * (size_t)n);
  }
  st->wall = gu_now() - t0;
  bdf_stats S;
  bdf_stats_get(s, &S);
  st->steps = S.steps;
  st->force_evals = S.res_evals;
  st->t_reached = t;
  bdf_free(s);
  return st->failed;
}

/* error of a run against the reference: max over samples and coordinates of
 * |q - q_ref| / range of q_ref over the run */
static double traj_error(const double *q, const double *qref, const double *range, int nout,
                         int n, int nvalid)
{
  if (nvalid < nout)
    return INFINITY;
  double e = 0;
  for (int k = 0; k < nout; k++)
    for (int i = 0; i < n; i++) {
      double d = fabs(q[k * n + i] - qref[k * n + i]) / range[i];
      if (!(d <= e))
        e = isnan(d) ? INFINITY : (d > e ? d : e);
    }
  return e;
}

typedef struct wp_point {
  char engine[40];
  char setting[32];
  double param;        /* tolerance or step */
  double err, wall, wall_engine; /* wall_engine: minus our force evaluations */
  long steps, nforce;
  int failed;
} wp_point;

#define MAXWP 96

static int run_sim(bench *b, int quick, wp_point *wp, int *nwp, double *horizon_out)
{
  const int n = b->nq, ny = b->sm.ny;
  double y0[RT_SIM_MAXY];
  rt_sim_initial_state(&b->sm, &b->sd, 0.25, y0);
  const double dt_out = 0.01;
  double T = quick ? 0.2 : 10.0;
  int nout = (int)lround(T / dt_out);
  double *qref = calloc((size_t)nout * (size_t)n, sizeof(double));
  double *qrun = calloc((size_t)nout * (size_t)n, sizeof(double));
  double *yrun = calloc((size_t)nout * (size_t)ny, sizeof(double));
  peer_run_stats st;
  int np = 0, ok = 1;
  /* reference: ours at rtol 1e-10 */
  run_ours(b, 1e-10, 1e-11, T, nout, dt_out, y0, qref, &st);
  if (st.failed && !quick) {
    /* fall back to the horizon the reference reaches */
    T = floor(st.t_reached * 10) / 10 - 0.1;
    nout = (int)lround(T / dt_out);
    if (nout < 10) {
      printf("   reference run failed at t = %.3f s: %s\n", st.t_reached, st.message);
      free(qref), free(qrun), free(yrun);
      return 0;
    }
    run_ours(b, 1e-10, 1e-11, T, nout, dt_out, y0, qref, &st);
  }
  /* does it walk?  trunk height at the end */
  double ymin = 1e9;
  for (int k = 0; k < nout; k++)
    if (qref[k * n + 1] < ymin)
      ymin = qref[k * n + 1];
  double range[PEER_MAXQ];
  for (int i = 0; i < n; i++) {
    double lo = 1e300, hi = -1e300;
    for (int k = 0; k < nout; k++) {
      lo = fmin(lo, qref[k * n + i]);
      hi = fmax(hi, qref[k * n + i]);
    }
    range[i] = hi - lo > 1e-3 ? hi - lo : 1e-3;
  }
  *horizon_out = T;
  printf("\n3. Whole simulation, same forces (our contact law and controller, walking\n"
         "   profile): %.2f s from the pattern at phase 0.25; reference = our BDF at\n"
         "   rtol 1e-10 (%ld steps, %.2f s wall); hip height ranges %.3f..%.3f m, x %.2f m.\n",
         T, st.steps, st.wall, ymin, qref[(nout - 1) * n + 1], qref[(nout - 1) * n]);
  printf("   error = max over 100 Hz samples and coordinates of |q - q_ref| / (range\n"
         "   of that coordinate over the reference run).\n");
  /* force evaluation cost (charged to the peers' wall time; subtracted in
     the "engine" column) */
  force_ctx fc = {b, {y0[2 * n], y0[2 * n + 1], y0[2 * n + 2]}, 0};
  double tf;
  {
    double Q[PEER_MAXQ];
    long nc = 20000;
    double t0 = gu_now();
    for (long k = 0; k < nc; k++)
      our_forces(0.001 * (double)(k % 100), y0, y0 + n, Q, &fc);
    tf = (gu_now() - t0) / (double)nc;
  }
  printf("   our force evaluation (rt_sim_eval, %s plant): %.0f ns per call\n",
         b->sm.plant.kind, tf * 1e9);
  csv_row(b, "simulation", "ours", "rt_sim_eval", "force_eval", tf * 1e9, "ns");

  /* the sweeps */
  static const double tol_full[] = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8};
  static const double tol_quick[] = {1e-4, 1e-7};
  static const double dte_full[] = {1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5};
  static const double dte_quick[] = {2e-4, 2e-5};
  static const double dtr_full[] = {2e-3, 1e-3, 5e-4, 2e-4, 1e-4, 5e-5};
  static const double dtr_quick[] = {5e-4, 5e-5};
  static const double acc_full[] = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7};
  static const double acc_quick[] = {1e-3, 1e-6};
  static const double dts_full[] = {1e-3, 2e-4, 5e-5};
  const double *tol = quick ? tol_quick : tol_full;
  const int ntol = quick ? 2 : 6;
  const double *dte = quick ? dte_quick : dte_full;
  const int ndte = quick ? 2 : 7;
  const double *dtr = quick ? dtr_quick : dtr_full;
  const int ndtr = quick ? 2 : 6;
  const double *acc = quick ? acc_quick : acc_full;
  const int nacc = quick ? 2 : 5;

  for (int engine = 0; engine < 8; engine++) {
    int cnt = 0;
    const double *par = tol;
    const char *ename = "", *pname = "rtol";
    switch (engine) {
    case 0: ename = "ours BDF"; par = tol; cnt = ntol; break;
    case 1: ename = "CVODE BDF"; par = tol; cnt = peer_sun_available() ? ntol : 0; break;
    case 2: ename = "IDA"; par = tol; cnt = peer_sun_available() ? ntol : 0; break;
    case 3: ename = "MuJoCo Euler"; par = dte; cnt = b->mj ? ndte : 0; pname = "dt"; break;
    case 4: ename = "MuJoCo RK4"; par = dtr; cnt = b->mj ? ndtr : 0; pname = "dt"; break;
    case 5: ename = "Simbody RK-Merson"; par = acc; cnt = b->sb ? nacc : 0; pname = "accuracy"; break;
    case 6: ename = "Simbody RK3"; par = acc; cnt = b->sb && !quick ? nacc : 0; pname = "accuracy"; break;
    case 7: ename = "Simbody semi-expl. Euler"; par = dts_full; cnt = b->sb && !quick ? 3 : 0; pname = "dt"; break;
    }
    for (int j = 0; j < cnt && np < MAXWP; j++) {
      wp_point *w = &wp[np];
      memset(w, 0, sizeof *w);
      snprintf(w->engine, sizeof w->engine, "%s", ename);
      snprintf(w->setting, sizeof w->setting, "%s %.0e", pname, par[j]);
      w->param = par[j];
      fc.n = 0;
      int nvalid = nout;
      peer_sun_opts so = {par[j], 0.1 * par[j], dt_out, T, nout, dt_out, 0};
      switch (engine) {
      case 0:
        run_ours(b, par[j], 0.1 * par[j], T, nout, dt_out, y0, qrun, &st);
        break;
      case 1:
      case 2: {
        so.nsave = ny;
        double yd0[RT_SIM_MAXY];
        rt_sim_deriv(&b->sm, &b->sd, 0.0, y0, yd0);
        if (engine == 1)
          peer_cvode_run(ny, sim_rhs, b, y0, &so, yrun, &st);
        else
          peer_ida_run(ny, sim_res, b, y0, yd0, &so, yrun, &st);
        for (int k = 0; k < nout; k++)
          memcpy(qrun + k * n, yrun + (size_t)k * (size_t)ny, sizeof(double) * (size_t)n);
        break;
      }
      case 3:
      case 4:
        peer_mj_simulate(b->mj, engine == 4, par[j], T, y0, y0 + n, our_forces, &fc, nout,
                         dt_out, qrun, &st);
        break;
      default:
        peer_sb_simulate(b->sb, engine - 5, par[j], T, y0, y0 + n, our_forces, &fc, nout,
                         dt_out, qrun, &st);
        break;
      }
      if (st.failed)
        nvalid = 0;
      w->failed = st.failed;
      w->err = traj_error(qrun, qref, range, nout, n, nvalid);
      w->wall = st.wall;
      w->steps = st.steps;
      w->nforce = engine >= 3 ? fc.n : st.force_evals;
      w->wall_engine = engine >= 3 ? st.wall - (double)fc.n * tf : st.wall;
      np++;
    }
  }
  *nwp = np;
  printf("\n   %-26s %-15s %11s %10s %10s %10s %9s\n", "engine", "setting", "error", "wall s",
         "engine s", "steps", "forces");
  for (int i = 0; i < np; i++) {
    wp_point *w = &wp[i];
    if (w->failed || !isfinite(w->err))
      printf("   %-26s %-15s %11s %10.3f %10s %10ld %9ld  unstable/failed\n", w->engine,
             w->setting, "-", w->wall, "-", w->steps, w->nforce);
    else
      printf("   %-26s %-15s %11.3e %10.3f %10.3f %10ld %9ld\n", w->engine, w->setting, w->err,
             w->wall, w->wall_engine, w->steps, w->nforce);
    csv_row(b, "work_precision", w->engine, w->setting, "error", w->err, "1");
    csv_row(b, "work_precision", w->engine, w->setting, "wall", w->wall, "s");
    csv_row(b, "work_precision", w->engine, w->setting, "wall_engine", w->wall_engine, "s");
    csv_row(b, "work_precision", w->engine, w->setting, "steps", (double)w->steps, "1");
  }
  /* convergence check per engine: finest setting closer than coarsest, and
     the finest of the tolerance-driven ones close to the reference */
  printf("\n   Convergence toward the reference as the tolerance / step shrinks:\n");
  for (int i = 0; i < np;) {
    int j = i;
    while (j < np && !strcmp(wp[j].engine, wp[i].engine))
      j++;
    double e0 = wp[i].err, e1 = wp[j - 1].err;
    int conv = isfinite(e1) && (e1 < e0 || !isfinite(e0)) && e1 < 1e-2;
    printf("   %-26s %s -> %s: %.2e -> %.2e  %s\n", wp[i].engine, wp[i].setting,
           wp[j - 1].setting, e0, e1, conv ? "converges" : "DOES NOT CONVERGE");
    ok &= conv;
    /* stability limit */
    for (int k = i; k < j; k++)
      if (wp[k].failed || !isfinite(wp[k].err)) {
        printf("   %-26s   unstable at %s\n", "", wp[k].setting);
      }
    i = j;
  }
  /* time to reach 1e-6 */
  printf("\n   Wall time to reach error <= 1e-6 (cheapest setting that does):\n");
  double best_ours = -1, best_cvode = -1, best_peer = -1;
  for (int i = 0; i < np;) {
    int j = i;
    double best = -1;
    const char *bs = "";
    while (j < np && !strcmp(wp[j].engine, wp[i].engine)) {
      if (wp[j].err <= 1e-6 && (best < 0 || wp[j].wall < best)) {
        best = wp[j].wall;
        bs = wp[j].setting;
      }
      j++;
    }
    if (best >= 0)
      printf("   %-26s %8.3f s  (%s)\n", wp[i].engine, best, bs);
    else
      printf("   %-26s   not reached\n", wp[i].engine);
    if (!strcmp(wp[i].engine, "ours BDF"))
      best_ours = best;
    else if (!strcmp(wp[i].engine, "CVODE BDF"))
      best_cvode = best;
    else if (strstr(wp[i].engine, "MuJoCo") || strstr(wp[i].engine, "Simbody"))
      if (best >= 0 && (best_peer < 0 || best < best_peer))
        best_peer = best;
    i = j;
  }
  if (best_ours > 0) {
    if (best_cvode > 0)
      printf("   CVODE / ours            %6.2fx  (target > 1x)   %s\n", best_cvode / best_ours,
             best_cvode > best_ours ? "met" : "NOT met");
    if (best_peer > 0)
      printf("   best MuJoCo/Simbody / ours %6.2fx  (target >= 10x) %s\n",
             best_peer / best_ours, best_peer >= 10 * best_ours ? "met" : "NOT met");
    else
      printf("   no MuJoCo or Simbody setting reached 1e-6\n");
  }
  if (b->max_zdot > 0)
    printf("   note: controller states changed (|zdot| up to %.3g); the peers held them fixed\n",
           b->max_zdot);
  free(qref), free(qrun), free(yrun);
  return ok;
}

/* ---- machine ------------------------------------------------------------------ */

static void machine(FILE *f)
{
  struct utsname u;
  char cpu[256] = "?";
  FILE *c = fopen("/proc/cpuinfo", "r");
  if (c) {
    char line[512];
    while (fgets(line, sizeof line, c))
      if (!strncmp(line, "model name", 10)) {
        char *p = strchr(line, ':');
        if (p) {
          snprintf(cpu, sizeof cpu, "%s", p + 2);
          cpu[strcspn(cpu, "\n")] = 0;
        }
        break;
      }
    fclose(c);
  }
  if (uname(&u) == 0)
    fprintf(f, "machine: %s, %s %s %s\n", cpu, u.sysname, u.release, u.machine);
  fprintf(f, "compiler: %s; build: %s\n", __VERSION__,
#ifdef NDEBUG
          "release"
#else
          "assertions on"
#endif
  );
  fprintf(f, "peers: MuJoCo %s, Simbody %s, SUNDIALS %s\n", peer_mj_version(),
#ifdef GAIT_HAVE_SIMBODY
          peer_sb_version(),
#else
          "missing",
#endif
          peer_sun_version());
}

/* ---- driver --------------------------------------------------------------------- */

static FILE *open_out(const char *dir, const char *name, gu_out *o)
{
  char path[1024];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  if (gu_out_open(o, path))
    return NULL;
  return o->f;
}

int peer_bench_run(const peer_bench_opts *o)
{
  static bench B;
  bench *b = &B;
  setvbuf(stdout, NULL, _IOLBF, 0); /* a long run's lines as they come */
  char err[512];
  char path[1024];
  snprintf(path, sizeof path, "%s", o->model ? o->model : GAIT_BENCH_MODELS_DIR "/normal.yaml");
  if (gm_model_load(path, &b->m, err, sizeof err)) {
    fprintf(stderr, "gait bench: %s\n", err);
    return 2;
  }
  if (rt_plant_numeric(&b->num, &b->m, err, sizeof err) ||
      peer_chain_from_model(&b->m, &b->chain, err, sizeof err) ||
      rt_sim_model_init(&b->sm, &b->m, NULL, err, sizeof err)) {
    fprintf(stderr, "gait bench: %s\n", err);
    return 2;
  }
  rt_sim_walking_profile(&b->sm, NULL, 0);
  b->nq = b->num.nq;
#ifdef GAIT_HAVE_GENERATED
  b->gd = gen_builtin_find_name(b->m.name);
  if (b->gd && b->gd->np <= (int)(sizeof b->p / sizeof b->p[0]) &&
      gen_params_fill(b->gd, &b->m, b->p, err, sizeof err) == 0 && b->gd->nq == b->nq)
    b->have_gen = 1;
  {
    char bn[64];
    snprintf(bn, sizeof bn, "%.40s_baked", b->m.name);
    b->gdb = b->have_gen ? gen_builtin_find_name(bn) : NULL;
    if (b->gdb && b->gdb->nq == b->nq && b->gdb->baked &&
        b->gdb->file_hash == b->m.file_hash)
      b->have_gen = 2;
  }
#endif
  gu_out csvo, mjo;
  if (o->out_dir) {
    if (mkdir(o->out_dir, 0777) && errno != EEXIST) {
      fprintf(stderr, "gait bench: --out %s: %s\n", o->out_dir, strerror(errno));
      return 2;
    }
    b->csv = open_out(o->out_dir, "bench.csv", &csvo);
    if (!b->csv) {
      fprintf(stderr, "gait bench: cannot write into %s: %s\n", o->out_dir, strerror(errno));
      return 2;
    }
    fprintf(b->csv, "section,engine,setting,quantity,value,unit\n");
  }
  peer_mjcf_opts mo = {1e-4, "Euler", path};
  size_t xl = 1 << 16;
  b->xml = malloc(xl);
  if (peer_mjcf_write(&b->chain, &mo, b->xml, xl) < 0) {
    fprintf(stderr, "gait bench: MJCF too long\n");
    return 2;
  }
  if (o->out_dir) {
    FILE *f = open_out(o->out_dir, "normal.xml", &mjo);
    if (f) {
      fputs(b->xml, f);
      gu_out_commit(&mjo);
    }
  }
  printf("gait bench: %s (%d coordinates, %d effective bodies, %d contacts)\n", b->m.name,
         b->nq, b->chain.nbody, b->chain.ncontact);
  machine(stdout);
  printf("ours: %s\n", b->have_gen ? "generated code (gait_generated) and numeric plant"
                                   : "numeric plant only (no generated code built in)");
  int missing = 0;
  b->mj = peer_mj_new(&b->chain, b->xml, err, sizeof err);
  if (!b->mj) {
    printf("MuJoCo: %s\n", err);
    missing = 1;
  }
#ifdef GAIT_HAVE_SIMBODY
  b->sb = peer_sb_new(&b->chain, err, sizeof err);
  if (!b->sb) {
    printf("Simbody: %s\n", err);
    missing = 1;
  }
#else
  printf("Simbody: not found when gait was built\n");
  missing = 1;
#endif
  if (!peer_sun_available()) {
    printf("SUNDIALS: not found when gait was built\n");
    missing = 1;
  }
  if (missing && o->quick) {
    printf("gait bench --quick: a peer engine is missing; skipped\n");
    return PEER_BENCH_SKIP;
  }

  agree ag[4];
  int nag = 0;
  int agree_ok = run_agreement(b, ag, &nag);
  int rc = 0;
  if (!agree_ok) {
    printf("\nThe engines DISAGREE: no timings are printed.\n");
    rc = 1;
  } else if (!o->quick) {
    run_timing(b);
  }
  static wp_point wp[MAXWP];
  int nwp = 0;
  double horizon = 0;
  if (agree_ok && !o->no_sim) {
    if (!run_sim(b, o->quick, wp, &nwp, &horizon))
      rc = 1;
    if (o->out_dir && nwp > 0 && !o->quick) {
      char png[1100];
      snprintf(png, sizeof png, "%s/work_precision.png", o->out_dir);
      peer_plot_series ser[MAXWP];
      int ns = 0;
      for (int i = 0; i < nwp;) {
        int j = i;
        while (j < nwp && !strcmp(wp[j].engine, wp[i].engine))
          j++;
        peer_plot_series *s = &ser[ns++];
        memset(s, 0, sizeof *s);
        snprintf(s->name, sizeof s->name, "%s", wp[i].engine);
        for (int k = i; k < j; k++)
          if (isfinite(wp[k].err) && wp[k].err > 0 && s->n < PEER_PLOT_MAXP) {
            s->x[s->n] = wp[k].wall;
            s->y[s->n] = wp[k].err;
            s->n++;
          }
        i = j;
      }
      char title[128];
      snprintf(title, sizeof title, "%.47s walker, %.1f s, same forces", b->m.name, horizon);
      if (peer_plot_loglog(png, title, "wall time (s)", "trajectory error", ser, ns, err,
                           sizeof err))
        printf("   plot: %s\n", err);
      else
        printf("   plot: %s\n", png);
    }
  }
  if (!o->no_pendulum) {
    if (bench_pendulum_run(stdout, b->csv, o->quick))
      rc = 1;
  }
  if (b->csv) {
    if (gu_out_commit(&csvo))
      fprintf(stderr, "gait bench: writing bench.csv failed\n");
    gu_out mo2;
    FILE *f = open_out(o->out_dir, "machine.txt", &mo2);
    if (f) {
      machine(f);
      gu_out_commit(&mo2);
    }
  }
  peer_mj_free(b->mj);
#ifdef GAIT_HAVE_SIMBODY
  peer_sb_free(b->sb);
#endif
  free(b->xml);
  (void)nag;
  return rc;
}
