/* bench_opt — optimiser throughput: evaluations per second of the pattern
 * search on a synthetic objective costing a few ms of CPU, with 1 and 2
 * worker threads and, when MPI is built, `mpirun -np 2`; parallel efficiency
 * relative to one thread; and a check that every configuration found the same
 * point (bit for bit).
 *   bench_opt [--ms M] [--evals E]   cost of one evaluation (default 5 ms),
 *                                    evaluation budget per run (default 96) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_opt_common.h"

typedef struct row {
  char config[32];
  int workers;
  long evals;
  double seconds;
  uint64_t hash;
} row;

static void print_row(const row *r, double rate1)
{
  double rate = r->evals / r->seconds;
  printf("%-18s %7d %7ld %9.3f %10.1f %10.2f %11.0f%%  %016llx\n", r->config, r->workers,
         r->evals, r->seconds, rate, 1000.0 * r->seconds / r->evals * r->workers,
         100.0 * rate / (rate1 * r->workers), (unsigned long long)r->hash);
}

int main(int argc, char **argv)
{
  double ms = 5;
  long evals = 96;
  for (int a = 1; a < argc; a++) {
    if (strcmp(argv[a], "--ms") == 0 && a + 1 < argc && gu_parse_double(argv[a + 1], &ms) == 0 &&
        ms > 0 && ms < 1000) {
      a++;
    } else if (strcmp(argv[a], "--evals") == 0 && a + 1 < argc &&
               gu_parse_int(argv[a + 1], 1, 1000000, &evals) == 0) {
      a++;
    } else {
      fprintf(stderr, "usage: bench_opt [--ms M] [--evals E]\n");
      return 2;
    }
  }
  /* Calibrate the busy loop to about `ms` per evaluation. */
  bench_obj o = {200000};
  double x0[BENCH_N] = {0, 0, 0, 0}, x[BENCH_N];
  opt_eval_info info;
  memset(&info, 0, sizeof info);
  volatile double sink = 0;
  double t = gu_now();
  sink += bench_f(x0, &o, &info);
  t = gu_now() - t;
  o.iters = (long)((double)o.iters * (ms * 1e-3) / (t > 1e-6 ? t : 1e-6));
  t = gu_now();
  sink += bench_f(x0, &o, &info);
  double one = gu_now() - t;
  (void)sink;

  row rows[4];
  int nrows = 0;
  for (int threads = 1; threads <= 2; threads++) {
    opt_problem p;
    opt_settings s;
    bench_setup(&o, x0, &p, &s, threads, evals);
    opt_result r;
    opt_search(&p, &s, x, &r);
    row *w = &rows[nrows++];
    snprintf(w->config, sizeof w->config, "threads %d", threads);
    w->workers = threads;
    w->evals = r.evals;
    w->seconds = r.seconds;
    w->hash = bench_hash(x);
  }
#ifdef BENCH_MPIEXEC
  {
    /* The MPI run reports its own timing (mpirun start-up excluded). */
    char cmd[2048];
    setenv("OMPI_MCA_btl_vader_single_copy_mechanism", "none", 0);
    snprintf(cmd, sizeof cmd, "%s %s -np 2 %s %ld %ld 2>/dev/null", BENCH_MPIEXEC,
             BENCH_MPI_FLAGS, BENCH_OPT_MPI, o.iters, evals);
    FILE *pp = popen(cmd, "r");
    row *w = &rows[nrows];
    unsigned long long h = 0;
    if (pp && fscanf(pp, "mpi %d %ld %lf %llx", &w->workers, &w->evals, &w->seconds, &h) == 4) {
      snprintf(w->config, sizeof w->config, "mpirun -np 2");
      w->hash = h;
      nrows++;
    } else {
      fprintf(stderr, "bench_opt: the MPI run failed: %s\n", cmd);
    }
    if (pp)
      pclose(pp);
  }
#endif
  printf("optimiser throughput: n=%d, complete polling, %ld-evaluation budget, "
         "one evaluation %.2f ms (busy loop of %ld steps)\n\n",
         BENCH_N, evals, one * 1e3, o.iters);
  printf("%-18s %7s %7s %9s %10s %10s %12s  %s\n", "configuration", "workers", "evals",
         "seconds", "evals/s", "ms/eval/w", "efficiency", "final point hash");
  double rate1 = rows[0].evals / rows[0].seconds;
  int same = 1;
  for (int i = 0; i < nrows; i++) {
    print_row(&rows[i], rate1);
    same &= rows[i].hash == rows[0].hash;
  }
  printf("\nfinal points %s\n", same ? "identical in every configuration" : "DIFFER");
  return same ? 0 : 1;
}
