/* opt_mpi.h — the pattern search with candidates evaluated across MPI ranks
 * (built only when an MPI library is found: GAIT_HAVE_MPI).
 *
 * Every rank calls opt_mpi_search with the same problem and settings.  Rank 0
 * runs the search (checkpoint, log and progress line are rank 0's); each poll
 * its candidates are broadcast and handed out as they are asked for: rank 0's
 * own s->threads worker threads take one at a time, and every other rank asks
 * rank 0 for s->threads at a time (sending back the previous ones' results),
 * so a rank whose candidates fell early takes more instead of waiting.  Each
 * result goes into its candidate's slot, so the answer is the same bits as
 * opt_search with one thread, for any number of ranks and threads.  Worker
 * indices passed to ctx_create are rank·threads + t.  When it returns, every
 * rank holds the same status, point and result.
 *
 * The caller initialises MPI with MPI_Init_thread(..., MPI_THREAD_FUNNELED,
 * ...) (rank 0 evaluates on threads of its own while the calling thread, the
 * only one that makes MPI calls, serves the other ranks) and finalises it.
 * Ranks are assumed to share one architecture (results travel as bytes). */
#ifndef OPT_MPI_H
#define OPT_MPI_H

#include <mpi.h>

#include "opt_search.h"

opt_status opt_mpi_search(const opt_problem *p, const opt_settings *s, MPI_Comm comm,
                          double *x_out, opt_result *r);

#endif
