/* bench_opt_mpi — the MPI row of bench_opt (started by it under mpirun):
 *   bench_opt_mpi ITERS EVALS   prints "mpi <ranks> <evals> <seconds> <point hash>" */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>

#include "bench_opt_common.h"
#include "opt_mpi.h"

int main(int argc, char **argv)
{
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int rank, size;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  bench_obj o = {argc > 1 ? atol(argv[1]) : 1000000};
  double x0[BENCH_N] = {0, 0, 0, 0}, x[BENCH_N];
  opt_problem p;
  opt_settings s;
  bench_setup(&o, x0, &p, &s, 1, argc > 2 ? atol(argv[2]) : 96);
  opt_result r;
  MPI_Barrier(MPI_COMM_WORLD);
  opt_status st = opt_mpi_search(&p, &s, MPI_COMM_WORLD, x, &r);
  if (rank == 0 && st != OPT_ERR_INPUT && st != OPT_ERR_WORKER)
    printf("mpi %d %ld %.6f %016llx\n", size, r.evals, r.seconds,
           (unsigned long long)bench_hash(x));
  MPI_Finalize();
  return 0;
}
