/* opt_mpi.h — the pattern search with candidates evaluated across MPI ranks
 * (built only when an MPI library is found: GAIT_HAVE_MPI).
 *
 * Every rank calls opt_mpi_search with the same problem and settings.  Rank 0
 * runs the search (checkpoint, log and progress line are rank 0's); each poll
 * its candidates are broadcast and candidate j is evaluated by rank
 * j mod size (a fixed assignment), on that rank's s->threads threads; results
 * are gathered into their candidates' slots, so the answer is the same bits as
 * opt_search with one thread, for any number of ranks and threads.  Worker
 * indices passed to ctx_create are rank·threads + t.  When it returns, every
 * rank holds the same status, point and result.
 *
 * The caller initialises MPI (MPI_Init_thread with MPI_THREAD_FUNNELED when
 * s->threads > 1: only the calling thread makes MPI calls) and finalises it.
 * Ranks are assumed to share one architecture (results travel as bytes). */
#ifndef OPT_MPI_H
#define OPT_MPI_H

#include <mpi.h>

#include "opt_search.h"

opt_status opt_mpi_search(const opt_problem *p, const opt_settings *s, MPI_Comm comm,
                          double *x_out, opt_result *r);

#endif
