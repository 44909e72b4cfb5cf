/* test_muscle_threads.c — the Ipopt muscle solver from several threads at
 * once, as the optimiser's and the study's worker threads use it (the exact
 * method's fallback, or MS_IPOPT).  Ipopt's linear solver MUMPS keeps global
 * state and is not thread-safe (concurrent solves crash in
 * DMUMPS_LOAD_INIT), so ms_ipopt.c serialises the calls that reach it.
 * Each thread owns its problem and solves the same torque samples (50, or
 * argv[1]; warm-started from its previous sample); every thread's forces must equal
 * the single-threaded run's bit for bit, and every solve must succeed.
 * Synthetic leg: 3 joints, 9 muscles, every joint with muscles on both sides
 * (so every torque is feasible). */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ms.h"
#include "test_check.h"

#define NJ 3
#define NM 9
#define NS 50 /* at most */
#define NT 4

static const double arm[NJ * NM] = {
    /* hip */ 0.05, -0.06, 0.04, 0.0, 0.0, -0.03, 0.0, 0.0, 0.0,
    /* knee */ -0.04, 0.03, 0.0, 0.045, -0.02, 0.0, -0.03, 0.0, 0.0,
    /* ankle */ 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.05, -0.04, 0.045};
static const double pcsa[NM] = {30e-4, 25e-4, 40e-4, 90e-4, 15e-4, 20e-4, 35e-4, 12e-4, 60e-4};
static double tau[NS][NJ];
static double ref[NS][NM];
static int ns = NS;

typedef struct job {
  double F[NS][NM];
  int nbad;
  char err[256];
} job;

static int solve_all(double F[NS][NM], int *nbad, char *err, size_t errlen)
{
  ms_def d = ms_default_def();
  d.njoint = NJ;
  d.nmuscle = NM;
  d.arm = arm;
  d.pcsa = pcsa;
  d.method = MS_IPOPT;
  ms_problem *pb = ms_new(&d, err, errlen);
  if (!pb) return 1;
  *nbad = 0;
  for (int k = 0; k < ns; k++) {
    ms_info info;
    if (ms_solve(pb, tau[k], F[k], &info) != MS_OK) ++*nbad;
  }
  ms_free(pb);
  return 0;
}

static void *worker(void *arg)
{
  job *j = arg;
  if (solve_all(j->F, &j->nbad, j->err, sizeof j->err)) j->nbad = -1;
  return NULL;
}

int main(int argc, char **argv)
{
  if (argc > 1) {
    ns = atoi(argv[1]);
    if (ns < 1 || ns > NS) {
      fprintf(stderr, "usage: test_muscle_threads [samples 1..%d]\n", NS);
      return 2;
    }
  }
  unsigned s = 12345u;
  for (int k = 0; k < NS; k++)
    for (int i = 0; i < NJ; i++) {
      s = s * 1103515245u + 12345u;
      tau[k][i] = 150.0 * ((double)(s >> 8) / 16777216.0 - 0.5);
    }
  char err[256];
  int nbad = 0;
  if (solve_all(ref, &nbad, err, sizeof err)) {
    fprintf(stderr, "FAIL: %s\n", err);
    return 1;
  }
  CHECK(nbad == 0, "single thread: %d of %d samples not solved", nbad, ns);
  static job jobs[NT];
  pthread_t th[NT];
  for (int t = 0; t < NT; t++)
    CHECK(pthread_create(&th[t], NULL, worker, &jobs[t]) == 0, "pthread_create %d", t);
  for (int t = 0; t < NT; t++) pthread_join(th[t], NULL);
  for (int t = 0; t < NT; t++) {
    CHECK(jobs[t].nbad == 0, "thread %d: %d samples not solved %s", t, jobs[t].nbad, jobs[t].err);
    int diff = 0;
    for (int k = 0; k < ns; k++)
      diff += memcmp(jobs[t].F[k], ref[k], sizeof ref[k]) != 0;
    CHECK(diff == 0, "thread %d: %d of %d samples differ from the single-threaded run", t, diff,
          ns);
  }
  printf("%d threads x %d Ipopt solves%s\n", NT, ns, failures ? "" : ": all equal to one thread's");
  return failures != 0;
}
