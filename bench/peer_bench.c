/* peer_bench.c — `gait bench` (see peer_bench.h, docs/benchmarks.md).
 *
 * 1. Agreement: M(q) and qdd at 100 random states from our code (numeric
 *    plant rt_crba, and the generated code when built in), MuJoCo and
 *    Simbody, in our coordinates; worst relative difference must be <= 1e-9
 *    or no timing is printed.
 * 2. Dynamics timing: ns per call, interleaved rounds (every kind once per
 *    round), median and min of wall and thread CPU time; ratios against the
 *    targets from the same run.
 * 3. Whole simulation, same forces: our contact law and controller
 *    (rt_sim_eval) applied in every engine; error against a tight-tolerance
 *    reference versus wall time (work-precision).  Ours and IDA get the
 *    simulation's analytic Newton matrix (rt_sim_jac), CVODE the explicit
 *    df/dy derived from it (sim_rhs_jac); the difference-quotient variants
 *    run as extra rows.  The Jacobians are checked against central
 *    differences, the reference against IDA at the same tolerance.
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
#include <time.h>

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
#define JAC_TOL 1e-4    /* analytic Jacobians vs central differences */
#define NTSTATE 64
#define MJ_LOG "MUJOCO_LOG.TXT"   /* MuJoCo's default log file, current directory */
#define TREP 61        /* timing rounds */
#define TBATCH 0.004   /* s, wall time of one timing batch */

/* ---- small helpers ------------------------------------------------------ */

static unsigned long long g_rng = 0x9e3779b97f4a7c15ull;
static double urand(double lo, double hi)
{
  g_rng = g_rng * 6364136223846793005ull + 1442695040888963407ull;
  return lo + (hi - lo) * ((double)(g_rng >> 11) / 9007199254740992.0);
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

/* the convergence check's limits (run_sim) */
#define CONV_FINE 1e-5
#define CONV_ORDER1 0.7
/* like accuracy for the head to head at the best peer's error (run_sim) */
#define MATCH_FACTOR 2.0

static void csv_row(bench *b, const char *section, const char *engine, const char *setting,
                    const char *quantity, double value, const char *unit)
{
  if (!b->csv)
    return;
  /* RFC 4180: names such as "ours BDF (analytic, dense)" hold commas */
  gu_csv_field(b->csv, section, ',');
  gu_csv_field(b->csv, engine, ',');
  gu_csv_field(b->csv, setting, ',');
  gu_csv_field(b->csv, quantity, ',');
  fprintf(b->csv, "%.9g,", value);
  gu_csv_field(b->csv, unit, '\n');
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
    rt_dense_solve(A, n, qdd);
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

/* Kinds of evaluation timed; the order is the table's. */
enum {
  K_FWD, K_FWD_BAKED, K_PLANT, K_PLANT_BAKED, K_NEWTON, K_NEWTON_BAKED, K_MASS, K_NUM,
  K_MJ_FWD, K_MJ_M, K_MJ_CRB, K_MJ_STEP, K_SB_ACC, K_SB_M, NKIND
};

typedef struct tkind {
  const char *name;
  int ok;            /* can run in this build */
  long ncall;        /* calls per batch (calibrated) */
  double wall[TREP], cpu[TREP]; /* per call, s, one per round */
  tstat w, c;        /* wall and thread-CPU statistics */
} tkind;

static double g_sink;

static double thread_cpu(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Output buffers of the generated plant() (shapes in gen_desc.h). */
typedef struct plant_buf {
  double M[PEER_MAXQ * PEER_MAXQ], bias[PEER_MAXQ];
  double pos[2 * GM_MAX_CONTACTS], vel[2 * GM_MAX_CONTACTS];
  double J[2 * GM_MAX_CONTACTS * PEER_MAXQ], D[2 * GM_MAX_CONTACTS * PEER_MAXQ];
  double X[3 * GM_MAX_BODIES], V[3 * GM_MAX_BODIES], c[4], E[2];
} plant_buf;

/* One batch of ncall evaluations of kind `what`, cycling through NTSTATE
 * states; wall and thread-CPU seconds of the batch.  Returns 0, or -1 when
 * the engine cannot run it. */
static int time_batch(bench *b, int what, const double *qs, const double *qds,
                      const double *Qs, long ncall, double *wall, double *cpu)
{
  const int n = b->nq;
  static plant_buf pb;
  double acc = 0, A[PEER_MAXQ * PEER_MAXQ], qdd[PEER_MAXQ];
  double f[2 * GM_MAX_CONTACTS] = {0};
  int bad = 0;
  const double w0 = gu_now(), c0 = thread_cpu();
#ifdef GAIT_HAVE_GENERATED
  const gen_desc *g = b->gd;
  if (what == K_FWD_BAKED || what == K_PLANT_BAKED || what == K_NEWTON_BAKED)
    g = b->gdb;
#endif
  switch (what) {
  case K_NUM: /* numeric plant: eval + LU solve */
    for (long k = 0; k < ncall; k++) {
      int s = (int)(k % NTSTATE);
      b->num.eval(&b->num, qs + s * n, qds + s * n, &b->po);
      memcpy(A, b->po.M, sizeof(double) * (size_t)(n * n));
      for (int i = 0; i < n; i++)
        qdd[i] = Qs[s * n + i] - b->po.bias[i];
      rt_dense_solve(A, n, qdd);
      acc += qdd[0];
    }
    break;
#ifdef GAIT_HAVE_GENERATED
  case K_FWD:
  case K_FWD_BAKED:
    for (long k = 0; k < ncall; k++) {
      int s = (int)(k % NTSTATE);
      g->fwd(qs + s * n, qds + s * n, b->p, Qs + s * n, f, qdd);
      acc += qdd[0];
    }
    break;
  case K_PLANT:
  case K_PLANT_BAKED:
    for (long k = 0; k < ncall; k++) {
      int s = (int)(k % NTSTATE);
      g->plant(qs + s * n, qds + s * n, b->p, pb.M, pb.bias, pb.pos, pb.vel, pb.J, pb.D, pb.X,
               pb.V, pb.c, pb.E);
      acc += pb.M[0] + pb.bias[0];
    }
    break;
  case K_NEWTON:
  case K_NEWTON_BAKED: {
    double R[PEER_MAXQ];
    for (long k = 0; k < ncall; k++) {
      int s = (int)(k % NTSTATE);
      g->newton(qs + s * n, qds + s * n, qds + ((s + 1) % NTSTATE) * n, b->p, Qs + s * n, f, R,
                pb.J, pb.D, pb.M);
      acc += R[0] + pb.M[0];
    }
    break;
  }
  case K_MASS:
    for (long k = 0; k < ncall; k++) {
      int s = (int)(k % NTSTATE);
      b->gd->mass(qs + s * n, b->p, pb.M);
      acc += pb.M[0];
    }
    break;
#endif
  case K_MJ_FWD: case K_MJ_M: case K_MJ_CRB: case K_MJ_STEP:
    bad = peer_mj_time(b->mj, what - K_MJ_FWD, qs, qds, NTSTATE, ncall) < 0;
    break;
  case K_SB_ACC: case K_SB_M:
    bad = peer_sb_time(b->sb, what - K_SB_ACC, qs, qds, NTSTATE, ncall) < 0;
    break;
  default:
    bad = 1;
    break;
  }
  *cpu = thread_cpu() - c0;
  *wall = gu_now() - w0;
  g_sink += acc;
  return bad ? -1 : 0;
}

/* Calls per batch for about TBATCH seconds of wall time. */
static long calibrate(bench *b, int what, const double *qs, const double *qds,
                      const double *Qs)
{
  long ncall = 16;
  for (;;) {
    double w, c;
    if (time_batch(b, what, qs, qds, Qs, ncall, &w, &c))
      return -1;
    if (w > TBATCH || ncall > (1L << 26))
      return ncall;
    ncall *= 2;
  }
}

static void run_timing(bench *b)
{
  const int n = b->nq;
  static double qs[NTSTATE * PEER_MAXQ], qds[NTSTATE * PEER_MAXQ], Qs[NTSTATE * PEER_MAXQ];
  static tkind K[NKIND];
  g_rng = 777;
  for (int s = 0; s < NTSTATE; s++)
    random_state(n, qs + s * n, qds + s * n, Qs + s * n);
  const int gen = b->have_gen >= 1, baked = b->have_gen >= 2;
  const struct {
    const char *name;
    int ok;
  } kinds[NKIND] = {
    [K_FWD] = {"ours: fwd (qdd), symbolic p", gen},
    [K_FWD_BAKED] = {"ours: fwd (qdd), baked", baked},
    [K_PLANT] = {"ours: plant() (M,bias,contacts,...), symb.", gen},
    [K_PLANT_BAKED] = {"ours: plant(), baked", baked},
    [K_NEWTON] = {"ours: newton (R, dR/dq, dR/dqd, M), symb.", gen},
    [K_NEWTON_BAKED] = {"ours: newton, baked", baked},
    [K_MASS] = {"ours: M(q), symbolic p", gen},
    [K_NUM] = {"ours: numeric plant + LU (qdd)", 1},
    [K_MJ_FWD] = {"MuJoCo mj_forward", b->mj != NULL},
    [K_MJ_M] = {"MuJoCo mj_fwdPosition+mj_fullM", b->mj != NULL},
    [K_MJ_CRB] = {"MuJoCo kinematics+comPos+crb+fullM", b->mj != NULL},
    [K_MJ_STEP] = {"MuJoCo mj_step (Euler)", b->mj != NULL},
    [K_SB_ACC] = {"Simbody realize(Acceleration)", b->sb != NULL},
    [K_SB_M] = {"Simbody realize(Position)+calcM", b->sb != NULL},
  };
  double load0[3] = {-1, -1, -1};
  FILE *la = fopen("/proc/loadavg", "r");
  if (la) {
    if (fscanf(la, "%lf %lf %lf", &load0[0], &load0[1], &load0[2]) != 3)
      load0[0] = -1;
    fclose(la);
  }
  for (int k = 0; k < NKIND; k++) {
    K[k].name = kinds[k].name;
    K[k].ok = kinds[k].ok;
    if (K[k].ok && (K[k].ncall = calibrate(b, k, qs, qds, Qs)) < 0)
      K[k].ok = 0;
  }
  /* rounds: every kind once per round, so a change in the machine's load
     hits all engines alike */
  for (int r = 0; r < TREP; r++)
    for (int k = 0; k < NKIND; k++) {
      if (!K[k].ok)
        continue;
      double w, c;
      if (time_batch(b, k, qs, qds, Qs, K[k].ncall, &w, &c)) {
        K[k].ok = 0;
        continue;
      }
      K[k].wall[r] = w / (double)K[k].ncall;
      K[k].cpu[r] = c / (double)K[k].ncall;
    }
  printf("\n2. Dynamics evaluation, ns per call: %d rounds, each timing every kind once\n"
         "   (a batch of ~%.0f ms), 64 random states cycled in every engine, setting the\n"
         "   state included; median and min over the rounds of wall time and of the\n"
         "   thread's CPU time (CLOCK_THREAD_CPUTIME_ID); load average %.2f at the start:\n\n",
         TREP, TBATCH * 1e3, load0[0]);
  printf("   %-44s %9s %9s %9s %9s\n", "evaluation", "wall med", "wall min", "CPU med",
         "CPU min");
  for (int k = 0; k < NKIND; k++) {
    if (!K[k].ok) {
      printf("   %-44s %9s\n", K[k].name, "n/a");
      K[k].w.med = K[k].c.med = -1;
      continue;
    }
    K[k].w = stats_of(K[k].wall, TREP);
    K[k].c = stats_of(K[k].cpu, TREP);
    printf("   %-44s %9.0f %9.0f %9.0f %9.0f\n", K[k].name, K[k].w.med * 1e9, K[k].w.min * 1e9,
           K[k].c.med * 1e9, K[k].c.min * 1e9);
    csv_row(b, "dynamics", K[k].name, "per call", "wall_median", K[k].w.med * 1e9, "ns");
    csv_row(b, "dynamics", K[k].name, "per call", "wall_min", K[k].w.min * 1e9, "ns");
    csv_row(b, "dynamics", K[k].name, "per call", "cpu_median", K[k].c.med * 1e9, "ns");
    csv_row(b, "dynamics", K[k].name, "per call", "cpu_min", K[k].c.min * 1e9, "ns");
  }
  la = fopen("/proc/loadavg", "r");
  if (la) {
    double l1;
    if (fscanf(la, "%lf", &l1) == 1)
      printf("   load average %.2f at the end\n", l1);
    fclose(la);
  }
  csv_row(b, "dynamics", "machine", "start", "loadavg_1min", load0[0], "1");
  /* ratios against the targets: ours = the faster generated fwd (by median
     CPU time), else the numeric plant */
  int ours = K_NUM;
  if (K[K_FWD].ok)
    ours = K_FWD;
  if (K[K_FWD_BAKED].ok && K[K_FWD_BAKED].c.med < K[ours].c.med)
    ours = K_FWD_BAKED;
  if (!K[K_MJ_FWD].ok && !K[K_SB_ACC].ok) {
    printf("\n   No ratios: neither MuJoCo nor Simbody is in this build.\n");
    return;
  }
  printf("\n   Ratios in this run, ours = %s; by median CPU time (by min wall time):\n",
         K[ours].name + (strncmp(K[ours].name, "ours: ", 6) ? 0 : 6));
  const struct {
    int peer;
    const char *label, *csvname;
    double target;
  } R[] = {
    {K_MJ_FWD, "mj_forward / ours", "mj_forward/ours", 10},
    {K_SB_ACC, "Simbody realize(Acc) / ours", "realize(Acceleration)/ours", 50},
  };
  for (int i = 0; i < 2; i++) {
    const tkind *P = &K[R[i].peer];
    if (!P->ok)
      continue;
    const double rc = P->c.med / K[ours].c.med, rw = P->w.min / K[ours].w.min;
    printf("   %-40s %7.1fx (%5.1fx)  target >= %.0fx: %s\n", R[i].label, rc, rw, R[i].target,
           rc >= R[i].target ? "met" : "NOT met");
    csv_row(b, "ratio", R[i].peer == K_MJ_FWD ? "MuJoCo" : "Simbody", R[i].csvname,
            "cpu_median_ratio", rc, "x");
    csv_row(b, "ratio", R[i].peer == K_MJ_FWD ? "MuJoCo" : "Simbody", R[i].csvname,
            "wall_min_ratio", rw, "x");
    if (ours != K_FWD && K[K_FWD].ok) {
      printf("   %-40s %7.1fx (%5.1fx)  (symbolic fwd)\n", "", P->c.med / K[K_FWD].c.med,
             P->w.min / K[K_FWD].w.min);
      csv_row(b, "ratio", R[i].peer == K_MJ_FWD ? "MuJoCo" : "Simbody", R[i].csvname,
              "cpu_median_ratio_symbolic_fwd", P->c.med / K[K_FWD].c.med, "x");
    }
  }
  if (K[K_MJ_M].ok && K[K_MASS].ok) {
    const double r = K[K_MJ_M].c.med / K[K_MASS].c.med;
    printf("   %-40s %7.1fx\n", "MuJoCo M (fwdPosition+fullM) / ours M", r);
    csv_row(b, "ratio", "MuJoCo", "M(fwdPosition+fullM)/ours M", "cpu_median_ratio", r, "x");
  }
  if (K[K_MJ_FWD].ok && K[K_PLANT].ok) {
    const double r = K[K_MJ_FWD].c.med / K[K_PLANT].c.med;
    printf("   %-40s %7.1fx\n", "mj_forward / ours plant() (symbolic)", r);
    csv_row(b, "ratio", "MuJoCo", "mj_forward/ours plant()", "cpu_median_ratio", r, "x");
  }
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
  /* the evaluation our residual makes (no cD, no energies) */
  if (rt_sim_eval_step(&b->sm, &b->sd, t, y))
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
  return rt_sim_deriv_step(&b->sm, &b->sd, t, y, yd);
}

static int sim_res(double t, const double *y, const double *yd, double *F, void *user)
{
  bench *b = user;
  return rt_sim_residual(&b->sm, &b->sd, t, y, yd, F);
}

/* The Newton matrix every implicit solver gets (IDA and ours): the
 * simulation's analytic J = dF/dy + cj dF/dyd (rt_sim_jac), dense
 * column-major. */
static int sim_res_jac(double t, const double *y, const double *yd, double cj, double *J,
                       void *user)
{
  bench *b = user;
  return rt_sim_jac(&b->sm, &b->sd, 0, t, y, yd, cj, NULL, NULL, J);
}

/* CVODE's explicit-form Jacobian df/dy for yd = f(y), from the same pieces:
 * F(y, f(y)) = 0 gives dF/dy + dF/dyd df/dy = 0, and dF/dyd = diag(I, M, I)
 * (only F_v = M yd_v + ... depends on yd, linearly), so
 *     df/dy = -diag(I, M^-1, I) dF/dy,
 * with dF/dy = rt_sim_jac at alpha = 0 evaluated at yd = fy (dR/dq contains
 * dM/dq qdd, so it needs qdd = f_v(y)).  M from the same evaluation, one LU
 * (partial pivoting) for the 2 nq + nz columns. */
static int sim_rhs_jac(double t, const double *y, const double *fy, double *J, void *user)
{
  bench *b = user;
  const int n = b->nq, ny = b->sm.ny;
  if (rt_sim_jac(&b->sm, &b->sd, 0, t, y, fy, 0.0, NULL, NULL, J))
    return 1;
  double A[PEER_MAXQ * PEER_MAXQ];
  int piv[PEER_MAXQ];
  memcpy(A, b->sd.po.M, sizeof(double) * (size_t)(n * n));
  for (int k = 0; k < n; k++) { /* LU with partial pivoting, A row-major */
    int p = k;
    for (int i = k + 1; i < n; i++)
      if (fabs(A[i * n + k]) > fabs(A[p * n + k]))
        p = i;
    piv[k] = p;
    if (!(fabs(A[p * n + k]) > 0))
      return 1;
    if (p != k)
      for (int j = 0; j < n; j++) {
        double tmp = A[k * n + j];
        A[k * n + j] = A[p * n + j];
        A[p * n + j] = tmp;
      }
    for (int i = k + 1; i < n; i++) {
      A[i * n + k] /= A[k * n + k];
      for (int j = k + 1; j < n; j++)
        A[i * n + j] -= A[i * n + k] * A[k * n + j];
    }
  }
  for (int j = 0; j < ny; j++) {
    double *col = J + (size_t)j * (size_t)ny;
    for (int i = 0; i < n; i++)
      col[i] = -col[i];
    for (int i = 2 * n; i < ny; i++)
      col[i] = -col[i];
    double *v = col + n; /* M x = -v */
    for (int k = 0; k < n; k++) {
      if (piv[k] != k) {
        double tmp = v[k];
        v[k] = v[piv[k]];
        v[piv[k]] = tmp;
      }
    }
    for (int i = 0; i < n; i++)
      for (int k = 0; k < i; k++)
        v[i] -= A[i * n + k] * v[k];
    for (int i = n - 1; i >= 0; i--) {
      double sum = v[i];
      for (int k = i + 1; k < n; k++)
        sum -= A[i * n + k] * v[k];
      v[i] = sum / A[i * n + i];
    }
    for (int i = 0; i < n; i++)
      v[i] = -v[i];
  }
  for (int k = 0; k < ny * ny; k++)
    if (!isfinite(J[k]))
      return 1;
  return 0;
}

/* Newton-matrix choice of a run */
enum { JAC_DQ = 0, JAC_DENSE = 1, JAC_KLU = 2 };

typedef struct ours_ctx {
  bench *b;
  rt_sim_data d;
  int cp[RT_SIM_MAXY + 3];
  int ri[RT_SIM_JAC_MAXNNZ];
  int sparse;
} ours_ctx;

static int ours_res(double t, const double *y, const double *yd, double *F, void *user)
{
  ours_ctx *c = user;
  return rt_sim_residual(&c->b->sm, &c->d, t, y, yd, F);
}

static int ours_jac_parts(double t, const double *y, const double *yd, double *A, double *B,
                          void *user)
{
  ours_ctx *c = user;
  return rt_sim_jac_parts(&c->b->sm, &c->d, 0, t, y, yd, c->sparse ? c->cp : NULL,
                          c->sparse ? c->ri : NULL, A, B);
}

/* Our BDF stepper on the implicit form, configured as the walker's runs are
 * (rt_sim_run: Newton matrix kept in parts, kinematic rows eliminated by the
 * dense solver; the same absolute tolerance on every component as the peers
 * get); qout [nout*nq].  jac: JAC_DQ
 * (the stepper's dense difference quotients), JAC_DENSE (rt_sim_jac, dense
 * LU) or JAC_KLU (rt_sim_jac on its CSC pattern, KLU). */
static int run_ours(bench *b, int jac, double rtol, double atol, double t_end, int nout,
                    double dt_out, const double *y0, double *qout, peer_run_stats *st)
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
  c.sparse = jac == JAC_KLU;
  if (jac != JAC_DQ)
    cfg.jacobian_parts = ours_jac_parts;
  cfg.kinematic_rows = n;
  if (jac == JAC_KLU) {
    cfg.linsol = BDF_LINSOL_KLU;
    cfg.nnz = rt_sim_jac_pattern(&b->sm, 0, c.cp, c.ri);
    cfg.col_ptr = c.cp;
    cfg.row_idx = c.ri;
  }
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
  st->jac_evals = S.jac_evals;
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
  int id;              /* engine id (EN_*) */
  double param;        /* tolerance or step */
  double err, wall, wall_engine; /* wall_engine: minus our force evaluations */
  double cpu;          /* thread CPU time of the run, s */
  long steps, nforce, njac;
  int failed, ext_force;
  char message[160];
} wp_point;

#define MAXWP 128

/* A sweep setting as printed: 1e-04, 6.25e-05 (the shortest mantissa that
 * gives the value back to three digits). */
typedef struct par_str {
  char s[16];
} par_str;

static par_str fmt_par(double v)
{
  par_str p;
  for (int d = 0; d <= 2; d++) {
    snprintf(p.s, sizeof p.s, "%.*e", d, v);
    if (fabs(strtod(p.s, NULL) - v) <= 1e-3 * fabs(v))
      break;
  }
  return p;
}
#define HH_REPEAT 4   /* extra runs of the head-to-head settings */

/* The engines of the work-precision sweep, in the table's order. */
enum {
  EN_OURS_ANA, EN_OURS_KLU, EN_OURS_DQ, EN_CVODE_ANA, EN_CVODE_DQ, EN_IDA_ANA, EN_IDA_DQ,
  EN_MJ_EULER, EN_MJ_RK4, EN_SB_RKM, EN_SB_RK3, EN_SB_SEE, EN_COUNT
};

typedef struct engine_def {
  int id;
  const char *name;
  int avail;
  int sub;             /* ours/SUNDIALS: JAC_*; MuJoCo, Simbody: integrator */
  const double *par;
  int cnt;
  const char *pname;
} engine_def;

/* One run of engine E at setting par; qrun [nout*nq]. */
static void run_engine(bench *b, const engine_def *E, double par, double T, int nout,
                       double dt_out, const double *y0, force_ctx *fc, double *qrun,
                       double *yrun, peer_run_stats *st)
{
  const int n = b->nq, ny = b->sm.ny;
  switch (E->id) {
  case EN_OURS_ANA:
  case EN_OURS_KLU:
  case EN_OURS_DQ:
    run_ours(b, E->sub, par, 0.1 * par, T, nout, dt_out, y0, qrun, st);
    break;
  case EN_CVODE_ANA:
  case EN_CVODE_DQ:
  case EN_IDA_ANA:
  case EN_IDA_DQ: {
    peer_sun_opts so = {par, 0.1 * par, dt_out, T, nout, dt_out, ny};
    double yd0[RT_SIM_MAXY];
    rt_sim_deriv(&b->sm, &b->sd, 0.0, y0, yd0);
    if (E->id == EN_CVODE_ANA || E->id == EN_CVODE_DQ)
      peer_cvode_run(ny, sim_rhs, E->sub == JAC_DQ ? NULL : sim_rhs_jac, b, y0, &so, yrun, st);
    else
      peer_ida_run(ny, sim_res, E->sub == JAC_DQ ? NULL : sim_res_jac, b, y0, yd0, &so, yrun,
                   st);
    for (int k = 0; k < nout; k++)
      memcpy(qrun + k * n, yrun + (size_t)k * (size_t)ny, sizeof(double) * (size_t)n);
    break;
  }
  case EN_MJ_EULER:
  case EN_MJ_RK4:
    peer_mj_simulate(b->mj, E->sub, par, T, y0, y0 + n, our_forces, fc, nout, dt_out, qrun, st);
    break;
  default:
    peer_sb_simulate(b->sb, E->sub, par, T, y0, y0 + n, our_forces, fc, nout, dt_out, qrun, st);
    break;
  }
}

/* Largest |A - B| over the largest |B| (dense, nn entries). */
static double mat_rel_diff(const double *A, const double *B, int nn)
{
  double d = 0, s = 0;
  for (int k = 0; k < nn; k++) {
    const double e = fabs(A[k] - B[k]);
    if (!(e <= d))
      d = isnan(e) ? INFINITY : e;
    s = fmax(s, fabs(B[k]));
  }
  return s > 0 ? d / s : d;
}

/* The Jacobians the solvers get, against central differences of the
 * functions they differentiate (rt_sim_deriv for CVODE's df/dy,
 * rt_sim_residual for the Newton matrix at cj), at y0 and at a perturbed
 * state.  Prints and returns the worst relative difference. */
static double check_jacobians(bench *b, const double *y0)
{
  const int ny = b->sm.ny;
  static double Ja[RT_SIM_MAXY * RT_SIM_MAXY], Jd[RT_SIM_MAXY * RT_SIM_MAXY];
  double worst_f = 0, worst_F = 0;
  g_rng = 4242;
  for (int s = 0; s < 2; s++) {
    double y[RT_SIM_MAXY], fy[RT_SIM_MAXY], yp[RT_SIM_MAXY], ym[RT_SIM_MAXY];
    double fp[RT_SIM_MAXY], fm[RT_SIM_MAXY];
    memcpy(y, y0, sizeof(double) * (size_t)ny);
    if (s == 1)
      for (int i = 0; i < 2 * b->nq; i++)
        y[i] += urand(-1e-3, 1e-3);
    const double t = 0.01 * s;
    if (rt_sim_deriv(&b->sm, &b->sd, t, y, fy) || sim_rhs_jac(t, y, fy, Ja, b))
      return INFINITY;
    for (int j = 0; j < ny; j++) {
      const double h = 1e-6 * (1.0 + fabs(y[j]));
      memcpy(yp, y, sizeof(double) * (size_t)ny);
      memcpy(ym, y, sizeof(double) * (size_t)ny);
      yp[j] += h;
      ym[j] -= h;
      if (rt_sim_deriv(&b->sm, &b->sd, t, yp, fp) || rt_sim_deriv(&b->sm, &b->sd, t, ym, fm))
        return INFINITY;
      for (int i = 0; i < ny; i++)
        Jd[i + j * ny] = (fp[i] - fm[i]) / (2 * h);
    }
    worst_f = fmax(worst_f, mat_rel_diff(Ja, Jd, ny * ny));
    /* Newton matrix at cj = 1/(1 ms), at a yd that is not f(y) */
    const double cj = 1e3;
    double yd[RT_SIM_MAXY], Fp[RT_SIM_MAXY], Fm[RT_SIM_MAXY];
    for (int i = 0; i < ny; i++)
      yd[i] = fy[i] + urand(-1, 1);
    if (sim_res_jac(t, y, yd, cj, Ja, b))
      return INFINITY;
    for (int j = 0; j < ny; j++) {
      const double h = 1e-6 * (1.0 + fabs(y[j])), hd = 1e-6 * (1.0 + fabs(yd[j]));
      memcpy(yp, y, sizeof(double) * (size_t)ny);
      memcpy(ym, y, sizeof(double) * (size_t)ny);
      yp[j] += h;
      ym[j] -= h;
      if (sim_res(t, yp, yd, Fp, b) || sim_res(t, ym, yd, Fm, b))
        return INFINITY;
      for (int i = 0; i < ny; i++)
        Jd[i + j * ny] = (Fp[i] - Fm[i]) / (2 * h);
      double ydp[RT_SIM_MAXY], ydm[RT_SIM_MAXY];
      memcpy(ydp, yd, sizeof(double) * (size_t)ny);
      memcpy(ydm, yd, sizeof(double) * (size_t)ny);
      ydp[j] += hd;
      ydm[j] -= hd;
      if (sim_res(t, y, ydp, Fp, b) || sim_res(t, y, ydm, Fm, b))
        return INFINITY;
      for (int i = 0; i < ny; i++)
        Jd[i + j * ny] += cj * (Fp[i] - Fm[i]) / (2 * hd);
    }
    worst_F = fmax(worst_F, mat_rel_diff(Ja, Jd, ny * ny));
  }
  printf("   Jacobian check against central differences (2 states): CVODE's df/dy %.1e,\n"
         "   Newton matrix dF/dy + cj dF/dyd (cj = 1e3) %.1e (largest entry error over\n"
         "   largest entry)\n",
         worst_f, worst_F);
  csv_row(b, "simulation", "jacobian", "df/dy vs central differences", "rel_diff", worst_f, "1");
  csv_row(b, "simulation", "jacobian", "newton vs central differences", "rel_diff", worst_F,
          "1");
  return fmax(worst_f, worst_F);
}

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
  run_ours(b, b->sm.plant.gen.desc ? JAC_DENSE : JAC_DQ, 1e-10, 1e-11, T, nout, dt_out, y0, qref,
           &st);
  if (st.failed && quick) {
    /* the quick check's 0.2 s must be walked whole: a reference cut short
       leaves samples unfilled that every error would be measured against */
    printf("   reference run failed at t = %.3f s: %s\n", st.t_reached, st.message);
    free(qref), free(qrun), free(yrun);
    return 0;
  }
  if (st.failed) {
    /* fall back to the horizon the reference reaches */
    T = floor(st.t_reached * 10) / 10 - 0.1;
    nout = (int)lround(T / dt_out);
    if (nout < 10) {
      printf("   reference run failed at t = %.3f s: %s\n", st.t_reached, st.message);
      free(qref), free(qrun), free(yrun);
      return 0;
    }
    run_ours(b, b->sm.plant.gen.desc ? JAC_DENSE : JAC_DQ, 1e-10, 1e-11, T, nout, dt_out, y0, qref,
           &st);
  }
  /* does it walk?  trunk height at the end */
  double ymin = 1e9, ymax = -1e9;
  for (int k = 0; k < nout; k++) {
    ymin = fmin(ymin, qref[k * n + 1]);
    ymax = fmax(ymax, qref[k * n + 1]);
  }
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
         T, st.steps, st.wall, ymin, ymax, qref[(nout - 1) * n]); /* min..max */
  csv_row(b, "simulation", "reference", "ours rtol 1e-10", "steps", (double)st.steps, "1");
  csv_row(b, "simulation", "reference", "ours rtol 1e-10", "wall", st.wall, "s");
  csv_row(b, "simulation", "reference", "ours rtol 1e-10", "hip_height_min", ymin, "m");
  csv_row(b, "simulation", "reference", "ours rtol 1e-10", "hip_height_max", ymax, "m");
  csv_row(b, "simulation", "reference", "ours rtol 1e-10", "x_final", qref[(nout - 1) * n],
          "m");
  printf("   error = max over 100 Hz samples and coordinates of |q - q_ref| / (range\n"
         "   of that coordinate over the reference run).\n");
  /* force evaluation cost (charged to the peers' wall time; subtracted in
     the "engine" column) */
  force_ctx fc = {b, {0}, 0};
  memcpy(fc.z, y0 + 2 * n, sizeof fc.z); /* every controller state, held */
  double tf = INFINITY;
  for (int r = 0; r < 9; r++) { /* min over batches: robust to a loaded machine */
    double Q[PEER_MAXQ];
    const long nc = 3000;
    double t0 = gu_now();
    for (long k = 0; k < nc; k++)
      our_forces(0.001 * (double)(k % 100), y0, y0 + n, Q, &fc);
    tf = fmin(tf, (gu_now() - t0) / (double)nc);
  }
  printf("   our force evaluation (rt_sim_eval_step, %s plant): %.0f ns per call (min of 9\n"
         "   batches; subtracted per call from the peers' wall time in \"engine s\")\n",
         b->sm.plant.kind, tf * 1e9);
  csv_row(b, "simulation", "ours", "rt_sim_eval_step", "force_eval", tf * 1e9, "ns");
  if (b->sm.plant.gen.desc) {
    const double jd = check_jacobians(b, y0);
    if (!(jd <= JAC_TOL)) {
      printf("   Jacobian check FAILED (> %.0e)\n", JAC_TOL);
      ok = 0;
    }
    if (!quick) {
      /* cost of one Newton matrix: analytic, and the ny residuals a dense
         difference-quotient build needs */
      static double Jb[RT_SIM_MAXY * RT_SIM_MAXY];
      double yd0[RT_SIM_MAXY], F[RT_SIM_MAXY], fy[RT_SIM_MAXY];
      rt_sim_deriv(&b->sm, &b->sd, 0.0, y0, yd0);
      const int nc = 2000;
      double c0 = thread_cpu();
      for (int k = 0; k < nc; k++)
        sim_res_jac(0.0, y0, yd0, 100.0, Jb, b);
      const double tj = (thread_cpu() - c0) / nc;
      c0 = thread_cpu();
      for (int k = 0; k < nc; k++)
        sim_rhs_jac(0.0, y0, yd0, Jb, b);
      const double tjf = (thread_cpu() - c0) / nc;
      c0 = thread_cpu();
      for (int k = 0; k < nc; k++)
        sim_res(0.0, y0, yd0, F, b);
      const double tr = (thread_cpu() - c0) / nc;
      c0 = thread_cpu();
      for (int k = 0; k < nc; k++)
        sim_rhs(0.0, y0, fy, b);
      const double tfx = (thread_cpu() - c0) / nc;
      printf("   thread CPU per call: residual %.2f us, rhs %.2f us; analytic Newton matrix\n"
             "   %.1f us, CVODE's df/dy %.1f us (a dense difference-quotient build: %d\n"
             "   residuals, ~%.1f us)\n",
             tr * 1e6, tfx * 1e6, tj * 1e6, tjf * 1e6, ny, ny * tr * 1e6);
      csv_row(b, "simulation", "ours", "rt_sim_residual", "cpu_per_call", tr * 1e6, "us");
      csv_row(b, "simulation", "ours", "rt_sim_deriv", "cpu_per_call", tfx * 1e6, "us");
      csv_row(b, "simulation", "ours", "rt_sim_jac (Newton matrix)", "cpu_per_call", tj * 1e6,
              "us");
      csv_row(b, "simulation", "CVODE", "df/dy from rt_sim_jac", "cpu_per_call", tjf * 1e6,
              "us");
    }
  }
  if (peer_sun_available() && b->sm.plant.gen.desc) {
    /* the reference against a second solver at the same tolerance */
    peer_sun_opts so = {1e-10, 1e-11, dt_out, T, nout, dt_out, ny};
    double yd0[RT_SIM_MAXY];
    rt_sim_deriv(&b->sm, &b->sd, 0.0, y0, yd0);
    peer_ida_run(ny, sim_res, sim_res_jac, b, y0, yd0, &so, yrun, &st);
    for (int k = 0; k < nout; k++)
      memcpy(qrun + k * n, yrun + (size_t)k * (size_t)ny, sizeof(double) * (size_t)n);
    const double e = traj_error(qrun, qref, range, nout, n, st.failed ? 0 : nout);
    printf("   reference check: IDA at rtol 1e-10 differs from the reference by %.1e\n", e);
    csv_row(b, "simulation", "IDA", "rtol 1e-10", "error_vs_reference", e, "1");
    if (!(e <= 1e-6)) {
      printf("   reference check FAILED (> 1e-6)\n");
      ok = 0;
    }
  }

  /* the sweeps */
  static const double tol_full[] = {1e-3, 1e-4, 1e-5, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8};
  static const double tol_quick[] = {1e-4, 1e-7};
  static const double dte_full[] = {1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5};
  static const double dte_quick[] = {2e-4, 2e-5};
  static const double dtr_full[] = {2e-3, 1e-3, 5e-4, 2e-4, 1e-4, 8e-5, 6.25e-5, 5e-5};
  static const double dtr_quick[] = {5e-4, 5e-5};
  static const double acc_full[] = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7};
  static const double acc_quick[] = {1e-3, 1e-6};
  static const double dts_full[] = {1e-3, 2e-4, 5e-5};
  static const double dts_quick[] = {1e-3, 2e-4};
  const double *tol = quick ? tol_quick : tol_full;
  const int ntol = quick ? 2 : 8;
  const double *dte = quick ? dte_quick : dte_full;
  const int ndte = quick ? 2 : 7;
  const double *dtr = quick ? dtr_quick : dtr_full;
  const int ndtr = quick ? 2 : 8;
  const double *acc = quick ? acc_quick : acc_full;
  const int nacc = quick ? 2 : 5;
  const double *dts = quick ? dts_quick : dts_full;
  const int ndts = quick ? 2 : 3;
  const int sun = peer_sun_available(), mj = b->mj != NULL, sb = b->sb != NULL;
  const int ana = b->sm.plant.gen.desc != NULL; /* rt_sim_jac needs the generated plant */
  const engine_def E[] = {
    {EN_OURS_ANA, "ours BDF (analytic, dense)", ana, JAC_DENSE, tol, ntol, "rtol"},
    {EN_OURS_KLU, "ours BDF (analytic, KLU)", ana, JAC_KLU, tol, ntol, "rtol"},
    {EN_OURS_DQ, "ours BDF (DQ Newton matrix)", 1, JAC_DQ, tol, ntol, "rtol"},
    {EN_CVODE_ANA, "CVODE BDF (analytic df/dy)", sun && ana, JAC_DENSE, tol, ntol, "rtol"},
    {EN_CVODE_DQ, "CVODE BDF (DQ Jacobian)", sun, JAC_DQ, tol, ntol, "rtol"},
    {EN_IDA_ANA, "IDA (analytic Newton matrix)", sun && ana, JAC_DENSE, tol, ntol, "rtol"},
    {EN_IDA_DQ, "IDA (DQ Jacobian)", sun, JAC_DQ, tol, ntol, "rtol"},
    {EN_MJ_EULER, "MuJoCo Euler", mj, 0, dte, ndte, "dt"},
    {EN_MJ_RK4, "MuJoCo RK4", mj, 1, dtr, ndtr, "dt"},
    {EN_SB_RKM, "Simbody RK-Merson", sb, 0, acc, nacc, "accuracy"},
    {EN_SB_RK3, "Simbody RK3", sb, 1, acc, nacc, "accuracy"},
    {EN_SB_SEE, "Simbody semi-expl. Euler", sb, 2, dts, ndts, "dt"},
  };
  const int ne = (int)(sizeof E / sizeof E[0]);
  if (sb)
    printf("   Simbody's error-controlled peers are Runge-Kutta-Merson and Runge-Kutta 3:\n"
           "   its CPodes (BDF) integrator aborts the process in Debian's Simbody 3.7\n"
           "   (nvector_SimTK.h:84, assertion '!treatAsConst').\n");
  if (ana)
    printf("   Jacobians: ours and IDA get the simulation's analytic Newton matrix\n"
           "   (rt_sim_jac, dF/dy + cj dF/dyd), CVODE df/dy = -diag(I, M^-1, I) dF/dy from\n"
           "   the same call; the DQ rows use each solver's own difference quotients.\n");
  for (int e = 0; e < ne; e++) {
    if (!E[e].avail)
      continue;
    for (int j = 0; j < E[e].cnt && np < MAXWP; j++) {
      wp_point *w = &wp[np];
      const double par = E[e].par[j];
      memset(w, 0, sizeof *w);
      snprintf(w->engine, sizeof w->engine, "%s", E[e].name);
      snprintf(w->setting, sizeof w->setting, "%s %s", E[e].pname, fmt_par(par).s);
      w->id = E[e].id;
      w->param = par;
      fc.n = 0;
      const double c0 = thread_cpu();
      run_engine(b, &E[e], par, T, nout, dt_out, y0, &fc, qrun, yrun, &st);
      w->cpu = thread_cpu() - c0;
      w->failed = st.failed;
      w->err = traj_error(qrun, qref, range, nout, n, st.failed ? 0 : nout);
      w->wall = st.wall;
      w->steps = st.steps;
      w->njac = st.jac_evals;
      w->ext_force = E[e].id >= EN_MJ_EULER;
      w->nforce = w->ext_force ? fc.n : st.force_evals;
      w->wall_engine = w->ext_force ? st.wall - (double)fc.n * tf : st.wall;
      snprintf(w->message, sizeof w->message, "%s", st.failed ? st.message : "");
      /* a fixed-step setting must take exactly T / dt steps (Simbody counts
         its own steps; MuJoCo's are our loop's, its clock checked in
         peer_mujoco.c) */
      const int fixed = E[e].id == EN_SB_SEE;
      if (fixed && !st.failed && st.steps != lround(T / par)) {
        printf("   %s at %s took %ld steps, not the %ld of a fixed step: FAILED\n", w->engine,
               w->setting, st.steps, lround(T / par));
        ok = 0;
      }
      np++;
    }
  }
  *nwp = np;
  printf("\n   %-28s %-15s %10s %8s %8s %8s %8s %9s %7s\n", "engine", "setting", "error",
         "wall s", "CPU s", "engine s", "steps", "forces", "Jacs");
  for (int i = 0; i < np; i++) {
    wp_point *w = &wp[i];
    if (w->failed || !isfinite(w->err))
      printf("   %-28s %-15s %10s %8.3f %8.3f %8s %8ld %9ld %7ld  failed: %s\n", w->engine,
             w->setting, "-", w->wall, w->cpu, "-", w->steps, w->nforce, w->njac,
             w->message[0] ? w->message : "unstable");
    else
      printf("   %-28s %-15s %10.3e %8.3f %8.3f %8.3f %8ld %9ld %7ld\n", w->engine, w->setting,
             w->err, w->wall, w->cpu, w->wall_engine, w->steps, w->nforce, w->njac);
    csv_row(b, "work_precision", w->engine, w->setting, "error", w->err, "1");
    csv_row(b, "work_precision", w->engine, w->setting, "wall", w->wall, "s");
    csv_row(b, "work_precision", w->engine, w->setting, "cpu", w->cpu, "s");
    csv_row(b, "work_precision", w->engine, w->setting, "wall_engine", w->wall_engine, "s");
    csv_row(b, "work_precision", w->engine, w->setting, "steps", (double)w->steps, "1");
    csv_row(b, "work_precision", w->engine, w->setting, "force_evals", (double)w->nforce, "1");
    csv_row(b, "work_precision", w->engine, w->setting, "jacobians", (double)w->njac, "1");
  }
  /* convergence check per engine.  A peer fed other forces than ours would
     converge to another trajectory, so closer than coarse is not enough:
     the higher-order and error-controlled engines' finest setting must be
     within CONV_FINE of the reference, and the first-order fixed steps
     (Euler) must show first order between their coarsest and finest finite
     settings (an observed order >= CONV_ORDER1; a plateau has order 0) */
  printf("\n   Convergence toward the reference as the tolerance / step shrinks (finest within\n"
         "   %.0e of the reference; the first-order fixed steps: observed order >= %.1f):\n",
         CONV_FINE, CONV_ORDER1);
  for (int i = 0; i < np;) {
    int j = i;
    while (j < np && wp[j].id == wp[i].id)
      j++;
    const int first_order = wp[i].id == EN_MJ_EULER || wp[i].id == EN_SB_SEE;
    int a = i; /* the coarsest finite setting */
    while (a < j && !(isfinite(wp[a].err) && !wp[a].failed))
      a++;
    double e0 = wp[i].err, e1 = wp[j - 1].err;
    int conv = isfinite(e1) && !wp[j - 1].failed && (e1 < e0 || !isfinite(e0));
    char how[64] = "";
    if (conv && first_order) {
      const double order = a < j - 1 ? log(wp[a].err / e1) / log(wp[a].param / wp[j - 1].param)
                                     : NAN;
      conv = order >= CONV_ORDER1 && e1 < 1e-2;
      snprintf(how, sizeof how, ", order %.2f from %s", order, wp[a].setting);
    } else if (conv) {
      conv = e1 <= CONV_FINE;
    }
    printf("   %-28s %s -> %s: %.2e -> %.2e%s  %s\n", wp[i].engine, wp[i].setting,
           wp[j - 1].setting, e0, e1, how, conv ? "converges" : "DOES NOT CONVERGE");
    ok &= conv;
    for (int k = i; k < j; k++)
      if (wp[k].failed || !isfinite(wp[k].err))
        printf("   %-28s   unstable/failed at %s\n", "", wp[k].setting);
    i = j;
  }
  /* time to reach 1e-6 */
  printf("\n   Time to reach error <= 1e-6 (the setting that does at the least thread CPU):\n");
  int best[EN_COUNT];
  for (int e = 0; e < EN_COUNT; e++)
    best[e] = -1;
  for (int i = 0; i < np; i++)
    if (wp[i].err <= 1e-6 && (best[wp[i].id] < 0 || wp[i].cpu < wp[best[wp[i].id]].cpu))
      best[wp[i].id] = i;
  for (int e = 0; e < ne; e++) {
    if (!E[e].avail)
      continue;
    const int i = best[E[e].id];
    if (i >= 0)
      printf("   %-28s %8.3f s wall %8.3f s CPU  (%s, error %.1e)\n", E[e].name, wp[i].wall,
             wp[i].cpu, wp[i].setting, wp[i].err);
    else
      printf("   %-28s   not reached\n", E[e].name);
    csv_row(b, "reach_1e-6", E[e].name, i >= 0 ? wp[i].setting : "not reached", "wall",
            i >= 0 ? wp[i].wall : -1, "s");
  }
  /* head to head at the settings that reach 1e-6: ours, CVODE with the same
     analytic Jacobian, IDA with the same Newton matrix, and the cheapest
     MuJoCo / Simbody setting (by the sweep's run, thread CPU); each run HH_REPEAT more
     times, rounds interleaved, and compared by the median of its runs (the
     sweep's run included) in wall and in thread CPU time */
  enum { H_OURS, H_CVODE, H_IDA, H_PEER, H_MATCH, H_N };
  int hi[H_N] = {best[EN_OURS_ANA] >= 0 ? best[EN_OURS_ANA] : best[EN_OURS_DQ],
                 best[EN_CVODE_ANA], best[EN_IDA_ANA], -1, -1};
  for (int e = EN_MJ_EULER; e <= EN_SB_SEE; e++)
    if (best[e] >= 0 && (hi[H_PEER] < 0 || wp[best[e]].cpu < wp[hi[H_PEER]].cpu))
      hi[H_PEER] = best[e];
  /* the best peer lands where its fixed step puts it, often far below 1e-6:
     ours is timed also at its cheapest setting with an error within
     MATCH_FACTOR of that run's (H_MATCH; ours' error is not monotone in rtol
     to better than that), so a ratio at like accuracy is printed beside the
     one at the 1e-6 threshold */
  if (hi[H_PEER] >= 0 && hi[H_OURS] >= 0) {
    for (int i = 0; i < np; i++)
      if (wp[i].id == wp[hi[H_OURS]].id && !wp[i].failed &&
          wp[i].err <= MATCH_FACTOR * wp[hi[H_PEER]].err &&
          (hi[H_MATCH] < 0 || wp[i].cpu < wp[hi[H_MATCH]].cpu))
        hi[H_MATCH] = i;
    if (hi[H_MATCH] == hi[H_OURS])
      hi[H_MATCH] = -1; /* the same run: its ratio is the one above */
  }
  double hw[H_N][HH_REPEAT + 1], hc[H_N][HH_REPEAT + 1];
  int hfail[H_N] = {0}; /* a repeat that failed: no ratio from that engine */
  const int hn = quick ? 0 : HH_REPEAT;
  for (int r = 0; r < hn; r++)
    for (int h = 0; h < H_N; h++) {
      const int i = hi[h];
      if (i < 0)
        continue;
      for (int e = 0; e < ne; e++)
        if (E[e].id == wp[i].id) {
          fc.n = 0;
          const double c0 = thread_cpu();
          run_engine(b, &E[e], wp[i].param, T, nout, dt_out, y0, &fc, qrun, yrun, &st);
          hc[h][r] = thread_cpu() - c0;
          hw[h][r] = st.wall;
          if (st.failed) {
            printf("   %s at %s failed in a repeat: %s\n", wp[i].engine, wp[i].setting,
                   st.message);
            hfail[h] = 1;
            ok = 0;
          }
        }
    }
  double hwm[H_N] = {-1, -1, -1, -1, -1}, hcm[H_N] = {-1, -1, -1, -1, -1};
  for (int h = 0; h < H_N; h++) {
    const int i = hi[h];
    if (i < 0 || hfail[h])
      continue;
    hw[h][hn] = wp[i].wall;
    hc[h][hn] = wp[i].cpu;
    tstat sw = stats_of(hw[h], hn + 1), sc = stats_of(hc[h], hn + 1);
    hwm[h] = sw.med;
    hcm[h] = sc.med;
    if (hn > 0) {
      printf("   %-28s %d runs at %s: wall min %.3f median %.3f s, CPU min %.3f median %.3f s\n",
             wp[i].engine, hn + 1, wp[i].setting, sw.min, sw.med, sc.min, sc.med);
      csv_row(b, "head_to_head", wp[i].engine, wp[i].setting, "wall_min", sw.min, "s");
      csv_row(b, "head_to_head", wp[i].engine, wp[i].setting, "wall_median", sw.med, "s");
      csv_row(b, "head_to_head", wp[i].engine, wp[i].setting, "cpu_min", sc.min, "s");
      csv_row(b, "head_to_head", wp[i].engine, wp[i].setting, "cpu_median", sc.med, "s");
    }
  }
  if (!quick) { /* --quick: no timing verdicts (0.2 s runs are too short to time) */
    printf("   Ratios by the median of the %d runs, wall (CPU):\n", hn + 1);
    if (!sun) {
      printf("   CVODE / ours: n/a (SUNDIALS is not in this build)\n");
    } else if (best[EN_OURS_ANA] >= 0 && hwm[H_OURS] > 0 && hwm[H_CVODE] > 0) {
      const double r = hwm[H_CVODE] / hwm[H_OURS], rc = hcm[H_CVODE] / hcm[H_OURS];
      printf("   CVODE / ours, same analytic Jacobian: %.2fx wall (%.2fx CPU)  target > 1x: %s\n",
             r, rc, r > 1 ? "met" : "NOT met");
      csv_row(b, "ratio", "CVODE", "analytic: CVODE/ours at 1e-6", "wall_median_ratio", r, "x");
      csv_row(b, "ratio", "CVODE", "analytic: CVODE/ours at 1e-6", "cpu_median_ratio", rc, "x");
    } else {
      printf("   CVODE / ours, same analytic Jacobian: n/a (one of them did not reach 1e-6)\n");
    }
    if (best[EN_OURS_ANA] >= 0 && hwm[H_OURS] > 0 && hwm[H_IDA] > 0) {
      const double r = hwm[H_IDA] / hwm[H_OURS], rc = hcm[H_IDA] / hcm[H_OURS];
      printf("   IDA / ours, same Newton matrix:       %.2fx wall (%.2fx CPU)\n", r, rc);
      csv_row(b, "ratio", "IDA", "analytic: IDA/ours at 1e-6", "wall_median_ratio", r, "x");
      csv_row(b, "ratio", "IDA", "analytic: IDA/ours at 1e-6", "cpu_median_ratio", rc, "x");
    }
    if (best[EN_OURS_DQ] >= 0 && best[EN_CVODE_DQ] >= 0) {
      const double r = wp[best[EN_CVODE_DQ]].wall / wp[best[EN_OURS_DQ]].wall;
      printf("   CVODE / ours, both difference quotients: %.2fx wall (the sweep's single runs)\n",
             r);
      csv_row(b, "ratio", "CVODE", "difference quotients: CVODE/ours at 1e-6", "wall_ratio", r,
              "x");
    }
    if (!mj && !sb) {
      printf("   MuJoCo / Simbody / ours: n/a (neither is in this build)\n");
    } else if (hwm[H_OURS] > 0 && hwm[H_PEER] > 0) {
      const double r = hwm[H_PEER] / hwm[H_OURS], rc = hcm[H_PEER] / hcm[H_OURS];
      printf("   best MuJoCo/Simbody (%s, %s) / ours %.1fx wall (%.1fx CPU)  target >= 10x: %s\n",
             wp[hi[H_PEER]].engine, wp[hi[H_PEER]].setting, r, rc, r >= 10 ? "met" : "NOT met");
      csv_row(b, "ratio", wp[hi[H_PEER]].engine, "at 1e-6: peer/ours", "wall_median_ratio", r,
              "x");
      csv_row(b, "ratio", wp[hi[H_PEER]].engine, "at 1e-6: peer/ours", "cpu_median_ratio", rc,
              "x");
      printf("   (errors: the peer %.1e, ours %.1e at %s)\n", wp[hi[H_PEER]].err,
             wp[hi[H_OURS]].err, wp[hi[H_OURS]].setting);
      if (hi[H_MATCH] >= 0 && hwm[H_MATCH] > 0) {
        const double rm = hwm[H_PEER] / hwm[H_MATCH], rmc = hcm[H_PEER] / hcm[H_MATCH];
        printf("   the same peer run / ours at like accuracy (%s, error %.1e, within %gx of the "
               "peer's): %.1fx wall (%.1fx CPU)\n",
               wp[hi[H_MATCH]].setting, wp[hi[H_MATCH]].err, MATCH_FACTOR, rm, rmc);
        csv_row(b, "ratio", wp[hi[H_PEER]].engine, "at the peer's error: peer/ours",
                "wall_median_ratio", rm, "x");
        csv_row(b, "ratio", wp[hi[H_PEER]].engine, "at the peer's error: peer/ours",
                "cpu_median_ratio", rmc, "x");
      } else if (wp[hi[H_OURS]].err > wp[hi[H_PEER]].err) {
        printf("   ours at like accuracy (error <= %g x %.1e): %s\n", MATCH_FACTOR,
               wp[hi[H_PEER]].err,
               hi[H_MATCH] < 0 ? "no setting of the sweep reaches it" : "a repeat failed");
      }
    } else if (hwm[H_OURS] > 0) {
      printf("   no MuJoCo or Simbody setting reached 1e-6\n");
    }
  }
  if (b->max_zdot > 0)
    printf("   note: controller states changed (|zdot| up to %.3g); the peers held them fixed\n",
           b->max_zdot);
  if (mj) {
    char w1[200], w2[200];
    long nw = peer_mj_warnings(w1, w2, sizeof w1);
    if (nw > 0)
      printf("   MuJoCo warnings (routed here, not to MUJOCO_LOG.TXT): %ld; first: %s\n", nw, w1);
    else
      printf("   MuJoCo warnings: none\n");
    csv_row(b, "simulation", "MuJoCo", "all runs", "warnings", (double)nw, "1");
  }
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
  /* The peers integrate q and qd only, so every engine gets a force law of
     (t, q, qd) alone: the controller's integrated states must stay constant.
     The speed -> clock-rate loop is such a state; it is switched off here
     (k_clock = 0) for all engines alike, ours included, and the report says so. */
  const double k_clock_file = b->m.ctrl.k_clock;
  b->m.ctrl.k_clock = 0.0;
  /* Contact switching sets controller states at the swing foot's touchdown
     (events of our run loop, rt_sim_run); the peers cannot reproduce them. */
  if (b->m.ctrl.contact_switch) {
    fprintf(stderr,
            "gait bench: %s: controller contact_switch: true is not benchmarked: it sets the "
            "controller's states at touchdown events, which the peers (integrating q and qd "
            "with those states held) cannot reproduce\n",
            path);
    return 2;
  }
  if (rt_plant_numeric(&b->num, &b->m, err, sizeof err) ||
      peer_chain_from_model(&b->m, &b->chain, err, sizeof err) ||
      rt_sim_model_init(&b->sm, &b->m, NULL, err, sizeof err)) {
    fprintf(stderr, "gait bench: %s\n", err);
    return 2;
  }
  b->nq = b->num.nq;
  if (k_clock_file != 0.0)
    printf("note: the same-force comparison runs with the legs' clock loop off (k_clock %g -> 0 "
           "for every engine): the peers integrate q and qd only\n",
           k_clock_file);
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
    if (gu_mkdir(o->out_dir)) {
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
    if (b->csv)
      gu_out_abort(&csvo);
    return 2;
  }
  printf("gait bench: %s (%d coordinates, %d effective bodies, %d contacts)\n", b->m.name,
         b->nq, b->chain.nbody, b->chain.ncontact);
  machine(stdout);
  printf("ours: %s\n", b->have_gen ? "generated code (gait_generated) and numeric plant"
                                   : "numeric plant only (no generated code built in)");
  int missing = 0;
  /* MuJoCo's default message handler appends to MUJOCO_LOG.TXT in the
     current directory; ours routes the messages into this report
     (peer_mj_warnings), checked at the end */
  struct stat log0;
  const int log0_exists = stat(MJ_LOG, &log0) == 0;
  b->mj = peer_mj_new(&b->chain, b->xml, err, sizeof err);
  if (!b->mj) {
    printf("MuJoCo: %s\n", err);
    missing = 1;
  }
  int hook_ok = 1;
  if (b->mj && !peer_mj_hook_check()) {
    printf("MuJoCo: its warnings are NOT routed to this report (mju_user_warning)\n");
    hook_ok = 0;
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
    if (b->csv) /* nothing measured: no bench.csv, and no temporary left */
      gu_out_abort(&csvo);
    return PEER_BENCH_SKIP;
  }
  if (o->out_dir) {
    FILE *f = open_out(o->out_dir, "normal.xml", &mjo);
    if (!f || (fputs(b->xml, f), gu_out_commit(&mjo) != 0)) {
      fprintf(stderr, "gait bench: %s/normal.xml: %s\n", o->out_dir, strerror(errno));
      gu_out_abort(&csvo);
      peer_mj_free(b->mj);
#ifdef GAIT_HAVE_SIMBODY
      peer_sb_free(b->sb);
#endif
      free(b->xml);
      return 2;
    }
  }

  agree ag[4];
  int nag = 0;
  int agree_ok = run_agreement(b, ag, &nag);
  int rc = hook_ok ? 0 : 1;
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
    if (!f || (machine(f), gu_out_commit(&mo2) != 0)) {
      fprintf(stderr, "gait bench: %s/machine.txt: %s\n", o->out_dir, strerror(errno));
      rc = 1;
    }
  }
  peer_mj_free(b->mj);
  {
    struct stat log1;
    const int log1_exists = stat(MJ_LOG, &log1) == 0;
    if (log1_exists && (!log0_exists || log1.st_size != log0.st_size ||
                        log1.st_mtime != log0.st_mtime)) {
      printf("MuJoCo wrote %s into the current directory: its messages escaped the hook\n",
             MJ_LOG);
      rc = 1;
    }
  }
#ifdef GAIT_HAVE_SIMBODY
  peer_sb_free(b->sb);
#endif
  free(b->xml);
  (void)nag;
  return rc;
}
