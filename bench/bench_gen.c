/* bench_gen.c — the generator and its emitted code, for models/normal.yaml:
 *   ns per call of (a) M and bias, (b) forward dynamics, (c) residual + both
 *   Jacobians (and the Newton set with M), symbolic and baked parameters;
 *   operation counts after sharing (gen_count); generation time; compile time
 *   of the generated C (cc -O2 -c in a child process).
 * Call timings use the thread's CPU time (CLOCK_THREAD_CPUTIME_ID), so that
 * other processes on a shared machine do not inflate them; generation and
 * compile times are wall-clock.  Targets are printed beside the numbers.  Not
 * a test: timings vary with the machine and its load.
 *
 * usage: bench_gen [--repeats N] [--no-compile] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "gen_cfile.h"
#include "gen_desc.h"
#include "gen_expr.h"
#include "gen_mech.h"
#include "gm_model.h"
#include "gu_util.h"

#define NSTATE 64

static volatile double sink;

/* Thread CPU time in seconds: on a shared machine the time slices given to
 * other processes do not count against the code measured. */
static double cpu_now(void)
{
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct states {
  int n, nc;
  double q[NSTATE][GEN_MAXQ], qd[NSTATE][GEN_MAXQ], qdd[NSTATE][GEN_MAXQ];
  double tau[NSTATE][GEN_MAXQ], f[NSTATE][2 * GM_MAX_CONTACTS];
} states;

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static double urand(double lo, double hi)
{
  rng ^= rng << 13;
  rng ^= rng >> 7;
  rng ^= rng << 17;
  return lo + (hi - lo) * (double)(rng >> 11) / 9007199254740992.0;
}

static int cmp_double(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

typedef struct stat3 {
  double med, min, max;
} stat3;

static stat3 summarise(double *v, int n)
{
  qsort(v, (size_t)n, sizeof *v, cmp_double);
  stat3 s = {v[n / 2], v[0], v[n - 1]};
  return s;
}

enum { OP_MB, OP_FWD, OP_RJ, OP_NEWTON, OP_CONTACT, OP_RES, OP_SEP, OP_PLANT };
static const char *const op_names[] = {"M + bias", "forward dynamics", "residual + dR/dq + dR/dqd",
                                       "newton (residual_jac + M)", "contact_all",
                                       "residual only", "6 calls of a plant eval",
                                       "plant (the same, one call)"};

/* ns per call of one operation, over the NSTATE states, `reps` repeats. */
static stat3 time_op(const gen_desc *d, const double *p, const states *S, int op, int reps)
{
  double M[GEN_MAXQ * GEN_MAXQ], b[GEN_MAXQ], R[GEN_MAXQ];
  double dq[GEN_MAXQ * GEN_MAXQ], dqd[GEN_MAXQ * GEN_MAXQ];
  double pos[2 * GM_MAX_CONTACTS], vel[2 * GM_MAX_CONTACTS];
  double J[2 * GM_MAX_CONTACTS * GEN_MAXQ], D[2 * GM_MAX_CONTACTS * GEN_MAXQ];
  double X[3 * GM_MAX_BODIES], V[3 * GM_MAX_BODIES], c[4], E[2];
  double *t = malloc((size_t)reps * sizeof *t);
  /* Calls per repeat: about 2 ms of work. */
  int inner = 200;
  for (int r = -2; r < reps; r++) {
    double t0 = cpu_now();
    for (int k = 0; k < inner; k++) {
      for (int s = 0; s < NSTATE; s++) {
        switch (op) {
        case OP_MB:
          d->mass(S->q[s], p, M);
          d->bias(S->q[s], S->qd[s], p, b);
          sink += M[0] + b[0];
          break;
        case OP_FWD:
          d->fwd(S->q[s], S->qd[s], p, S->tau[s], S->f[s], b);
          sink += b[0];
          break;
        case OP_RJ:
          d->residual_jac(S->q[s], S->qd[s], S->qdd[s], p, S->tau[s], S->f[s], R, dq, dqd);
          sink += R[0] + dq[0] + dqd[0];
          break;
        case OP_NEWTON:
          d->newton(S->q[s], S->qd[s], S->qdd[s], p, S->tau[s], S->f[s], R, dq, dqd, M);
          sink += R[0] + dq[0] + dqd[0] + M[0];
          break;
        case OP_CONTACT:
          d->contact_all(S->q[s], S->qd[s], p, pos, vel, J, D);
          sink += pos[0] + vel[0] + J[0] + D[0];
          break;
        case OP_RES:
          d->residual(S->q[s], S->qd[s], S->qdd[s], p, S->tau[s], S->f[s], R);
          sink += R[0];
          break;
        case OP_SEP:
          d->mass(S->q[s], p, M);
          d->bias(S->q[s], S->qd[s], p, b);
          d->contact_all(S->q[s], S->qd[s], p, pos, vel, J, D);
          d->bodies(S->q[s], S->qd[s], p, X, V);
          d->com(S->q[s], S->qd[s], p, c);
          d->energy(S->q[s], S->qd[s], p, E);
          sink += M[0] + b[0] + pos[0] + X[0] + c[0] + E[0];
          break;
        case OP_PLANT:
          d->plant(S->q[s], S->qd[s], p, M, b, pos, vel, J, D, X, V, c, E);
          sink += M[0] + b[0] + pos[0] + X[0] + c[0] + E[0];
          break;
        }
      }
    }
    double ns = 1e9 * (cpu_now() - t0) / ((double)inner * NSTATE);
    if (r >= 0)
      t[r] = ns;
  }
  stat3 st = summarise(t, reps);
  free(t);
  return st;
}

/* One derivation through every pass; returns ms, fills the op counts. */
static double generate(const gm_model *m, int bake, int reps, gen_opcount cnt[6])
{
  double *t = malloc((size_t)reps * sizeof *t);
  char err[512];
  for (int r = 0; r < reps; r++) {
    double t0 = gu_now();
    gen_graph *g = gen_graph_new(0);
    gen_mech s;
    if (gen_mech_derive(&s, g, m, err, sizeof err) || gen_mech_differentiate(&s, err, sizeof err) ||
        (bake && gen_mech_bake(&s, err, sizeof err)) || gen_mech_factor(&s, err, sizeof err) ||
        gen_mech_hoist(&s, err, sizeof err)) {
      fprintf(stderr, "bench_gen: %s\n", err);
      exit(1);
    }
    FILE *h = fopen("/dev/null", "w"), *c = fopen("/dev/null", "w");
    gen_cfile_opts co = {"/dev/null", bake ? "normal_baked" : "normal", "normal.yaml"};
    if (!h || !c || gen_cfile_emit(&s, &co, h, c, err, sizeof err) != 0) {
      fprintf(stderr, "bench_gen: emit: %s\n", err);
      exit(1);
    }
    fclose(h);
    fclose(c);
    t[r] = 1e3 * (gu_now() - t0);
    if (r == 0) {
      /* Operation counts of each emitted function's outputs. */
      gen_id buf[4 * GEN_MAXQ * GEN_MAXQ + 64];
      int nb;
#define ADD(o) (memcpy(buf + nb, s.out[o], (size_t)s.len[o] * sizeof *buf), nb += s.len[o])
      nb = 0; ADD(GEN_OUT_M); ADD(GEN_OUT_BIAS); gen_count(g, buf, nb, &cnt[OP_MB]);
      nb = 0; ADD(GEN_OUT_FWD); gen_count(g, buf, nb, &cnt[OP_FWD]);
      nb = 0; ADD(GEN_OUT_R); ADD(GEN_OUT_DRDQ); ADD(GEN_OUT_DRDQD);
      gen_count(g, buf, nb, &cnt[OP_RJ]);
      ADD(GEN_OUT_M); gen_count(g, buf, nb, &cnt[OP_NEWTON]);
      nb = 0; ADD(GEN_OUT_CPOS); ADD(GEN_OUT_CVEL); ADD(GEN_OUT_CJAC); ADD(GEN_OUT_CDVEL);
      gen_count(g, buf, nb, &cnt[OP_CONTACT]);
      nb = 0; ADD(GEN_OUT_R); gen_count(g, buf, nb, &cnt[OP_RES]);
#undef ADD
    }
    gen_mech_free(&s);
    gen_graph_free(g);
  }
  stat3 st = summarise(t, reps);
  free(t);
  return st.med;
}

static double children_cpu; /* CPU time of the children waited for so far */

/* Wall time of `cc -O2 -c file` in a child process, seconds (-1 on failure);
 * *cpu gets the child's user + system CPU time. */
static double compile_time(const char *file, double *cpu)
{
  const char *cc = getenv("CC");
  if (!cc || !*cc)
    cc = "cc";
  char out[64];
  snprintf(out, sizeof out, "/tmp/bench_gen_%ld.o", (long)getpid());
  double t0 = gu_now();
  pid_t pid = fork();
  if (pid < 0)
    return -1;
  if (pid == 0) {
    execlp(cc, cc, "-O2", "-std=c11", "-c", file, "-I" GAIT_GEN_INCLUDE, "-I" GAIT_GEN_DIR, "-o",
           out, (char *)NULL);
    _exit(127);
  }
  int st;
  if (waitpid(pid, &st, 0) < 0 || !WIFEXITED(st) || WEXITSTATUS(st) != 0)
    return -1;
  double dt = gu_now() - t0;
  struct rusage ru;
  getrusage(RUSAGE_CHILDREN, &ru); /* cumulative over waited-for children */
  double total = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec +
                 (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
  *cpu = total - children_cpu;
  children_cpu = total;
  remove(out);
  return dt;
}

static void print_counts(const char *label, const gen_opcount *c)
{
  printf("  %-28s total %5u: add %4u mul %4u neg %4u div %3u sin %2u cos %2u sqrt %u\n", label,
         c->total, c->by_op[GEN_ADD], c->by_op[GEN_MUL], c->by_op[GEN_NEG], c->by_op[GEN_DIV],
         c->by_op[GEN_SIN], c->by_op[GEN_COS], c->by_op[GEN_SQRT]);
}

int main(int argc, char **argv)
{
  int reps = 21, do_compile = 1;
  for (int i = 1; i < argc; i++) {
    long v;
    if (!strcmp(argv[i], "--repeats") && i + 1 < argc && gu_parse_int(argv[i + 1], 3, 10000, &v) == 0) {
      reps = (int)v;
      i++;
    } else if (!strcmp(argv[i], "--no-compile")) {
      do_compile = 0;
    } else {
      fprintf(stderr, "usage: bench_gen [--repeats N] [--no-compile]\n");
      return 2;
    }
  }
  const char *path = GAIT_MODELS_DIR "/normal.yaml";
  static gm_model m;
  char err[512];
  if (gm_model_load(path, &m, err, sizeof err) != 0) {
    fprintf(stderr, "%s\n", err);
    return 2;
  }
  const gen_desc *sym = gen_builtin_find_name("normal");
  const gen_desc *bak = gen_builtin_find_name("normal_baked");
  if (!sym || !bak) {
    fprintf(stderr, "bench_gen: normal / normal_baked are not built in\n");
    return 1;
  }
  double *p = calloc((size_t)sym->np, sizeof *p);
  if (gen_params_fill(sym, &m, p, err, sizeof err) != 0) {
    fprintf(stderr, "bench_gen: %s\n", err);
    return 1;
  }
  static states S;
  S.n = sym->nq;
  for (int s = 0; s < NSTATE; s++) {
    for (int i = 0; i < S.n; i++) {
      S.q[s][i] = i < 2 ? urand(-1, 1) : urand(-0.8, 0.8);
      S.qd[s][i] = urand(-2, 2);
      S.qdd[s][i] = urand(-10, 10);
      S.tau[s][i] = i < sym->nroot ? 0 : urand(-50, 50);
    }
    for (int k = 0; k < 2 * sym->ncontact; k++)
      S.f[s][k] = urand(-200, 600);
  }

  printf("bench_gen: models/normal.yaml (%d coordinates, %d contacts, %d bodies after "
         "lumping); median of %d repeats [min - max]\n\n",
         sym->nq, sym->ncontact, sym->nbody, reps);
  static const int ops[] = {OP_MB, OP_FWD, OP_RJ, OP_NEWTON, OP_CONTACT, OP_RES, OP_SEP,
                            OP_PLANT};
  static const char *const target[] = {"", "target <= 300 ns", "target <= 1000 ns", "", "", "",
                                       "", ""};
  stat3 ts[8], tb[8];
  printf("  %-28s %26s %26s\n", "ns per call (CPU time)", "symbolic p", "baked");
  for (int k = 0; k < 8; k++) {
    ts[k] = time_op(sym, p, &S, ops[k], reps);
    tb[k] = time_op(bak, NULL, &S, ops[k], reps);
    printf("  %-28s %8.1f [%7.1f - %7.1f] %8.1f [%7.1f - %7.1f]  %s\n", op_names[ops[k]],
           ts[k].med, ts[k].min, ts[k].max, tb[k].med, tb[k].min, tb[k].max, target[k]);
  }

  gen_opcount cs[6], cb[6];
  memset(cs, 0, sizeof cs);
  memset(cb, 0, sizeof cb);
  int greps = reps < 11 ? reps : 11;
  double gs = generate(&m, 0, greps, cs);
  double gb = generate(&m, 1, greps, cb);
  printf("\noperation counts after sharing (gen_count), symbolic p:\n");
  for (int k = 0; k < 6; k++)
    print_counts(op_names[ops[k]], &cs[k]);
  printf("baked:\n");
  for (int k = 0; k < 6; k++)
    print_counts(op_names[ops[k]], &cb[k]);
  printf("\ngeneration (all passes, emit to /dev/null), median of %d: symbolic %.1f ms, "
         "baked %.1f ms   target < 1000 ms\n", greps, gs, gb);
  if (do_compile) {
    const char *files[] = {GAIT_GEN_DIR "/normal.c", GAIT_GEN_DIR "/normal_baked.c"};
    for (int k = 0; k < 2; k++) {
      double best = 1e30, bcpu = 1e30;
      for (int r = 0; r < 3; r++) {
        double cpu = 0, t = compile_time(files[k], &cpu);
        if (t < 0) {
          best = -1;
          break;
        }
        if (t < best)
          best = t;
        if (cpu < bcpu)
          bcpu = cpu;
      }
      if (best < 0)
        printf("compile: cc -O2 -c %s failed\n", files[k]);
      else
        printf("compile: cc -O2 -c %s: %.2f s wall, %.2f s CPU (best of 3)   target < 5 s\n",
               files[k], best, bcpu);
    }
  }
  printf("\n(sink %g)\n", sink != 0 ? 1.0 : 0.0);
  free(p);
  return 0;
}
