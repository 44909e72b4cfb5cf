/* MPI evaluation (run as `mpirun -np 2 test_opt_mpi`): the search with its
 * candidates spread over the ranks, with 1 and 2 threads per rank, gives the
 * same final point bit for bit, the same counters, accepted-point log and
 * checkpoint as opt_search with one thread on one process; every rank returns
 * the same answer; worker contexts are per rank and thread; a budget-stopped
 * MPI run resumes without MPI to the same answer; a fatal evaluation on any
 * rank stops every rank cleanly. */
#include <mpi.h>

#include "opt_mpi.h"
#include "test_opt_util.h"

static double g_x0[4] = {-0.4, -0.3, 0.2, 0.1};
static double g_lo[4] = {-1, -1, -1, -1}, g_hi[4] = {1, 1, 1, 1};

static void setup(tobj *o, opt_problem *p, opt_settings *s, int threads)
{
  *p = opt_default_problem();
  p->n = o->n;
  p->x0 = g_x0;
  p->lower = g_lo;
  p->upper = g_hi;
  p->f = tobj_f;
  p->user = o;
  p->ctx_create = tctx_create;
  p->ctx_destroy = tctx_destroy;
  *s = opt_default_settings();
  s->delta_min = 0.004;
  s->threads = threads;
  s->progress = 0;
}

int main(int argc, char **argv)
{
  int provided = 0, rank = 0, size = 1;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  tobj o = tobj_make(TOBJ_WIGGLY, 4);
  /* Evaluations of 0-6 ms: long enough against rank 0's look for requests
   * (every 1 ms) that every rank gets candidates; ranks and threads finish
   * out of order anyway. */
  o.sleep_us = 1000;
  opt_problem p;
  opt_settings s;

  /* The reference: one thread, no MPI (rank 0 only). */
  double xref[4];
  opt_result rref;
  char ref_ckpt[64], ref_log[64];
  if (rank == 0) {
    setup(&o, &p, &s, 1);
    s.checkpoint = tmpname(ref_ckpt, sizeof ref_ckpt, "mpi_ref", "ckpt");
    s.log = tmpname(ref_log, sizeof ref_log, "mpi_ref", "log");
    opt_status st = opt_search(&p, &s, xref, &rref);
    CHECK(st == OPT_CONVERGED && rref.accepted > 10, "reference: %s", opt_status_name(st));
  }
  CHECK(size >= 2, "run under mpirun -np 2 or more (size %d)", size);

  for (int threads = 1; threads <= 2; threads++) {
    char ckpt[64], log[64], tag[32];
    snprintf(tag, sizeof tag, "mpi_t%d", threads);
    setup(&o, &p, &s, threads);
    s.checkpoint = tmpname(ckpt, sizeof ckpt, tag, "ckpt");
    s.log = tmpname(log, sizeof log, tag, "log");
    double x[4];
    opt_result r;
    tally_reset();
    opt_status st = opt_mpi_search(&p, &s, MPI_COMM_WORLD, x, &r);
    CHECK(st == OPT_CONVERGED, "%s rank %d: %s %s", tag, rank, opt_status_name(st), r.message);
    long local[3] = {g_created, g_ctx_evals, g_ctx_errors}, total[3] = {0, 0, 0};
    MPI_Reduce(local, total, 3, MPI_LONG, MPI_SUM, 0, MPI_COMM_WORLD);
    /* Every rank returned rank 0's answer. */
    double x0b[4];
    memcpy(x0b, x, sizeof x0b);
    MPI_Bcast(x0b, 4, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    CHECK(same_bits(x, x0b, 4), "%s rank %d: answer differs from rank 0's", tag, rank);
    if (rank == 0) {
      CHECK(same_bits(x, xref, 4), "%s: final point differs from 1 thread", tag);
      CHECK(memcmp(&r.f, &rref.f, sizeof r.f) == 0, "%s: f %a vs %a", tag, r.f, rref.f);
      CHECK(r.evals == rref.evals && r.polls == rref.polls && r.accepted == rref.accepted &&
                r.cache_hits == rref.cache_hits,
            "%s: counters differ (evals %ld/%ld)", tag, r.evals, rref.evals);
      CHECK(same_file(log, ref_log), "%s: log differs", tag);
      CHECK(same_file(ckpt, ref_ckpt), "%s: checkpoint differs", tag);
      CHECK(total[0] == (long)size * threads, "%s: %ld contexts for %d ranks x %d threads", tag,
            total[0], size, threads);
      CHECK(total[1] == r.evals && total[2] == 0, "%s: contexts saw %ld evaluations (%ld), %ld misuses",
            tag, total[1], r.evals, total[2]);
      CHECK(local[1] < r.evals, "%s: rank 0 evaluated everything", tag);
    }
  }

  /* A budget stop under MPI, resumed on one process without MPI. */
  {
    char ckpt[64], log[64];
    setup(&o, &p, &s, 1);
    s.checkpoint = tmpname(ckpt, sizeof ckpt, "mpi_budget", "ckpt");
    s.log = tmpname(log, sizeof log, "mpi_budget", "log");
    s.max_evals = 40;
    double x[4];
    opt_result r;
    opt_status st = opt_mpi_search(&p, &s, MPI_COMM_WORLD, x, &r);
    CHECK(st == OPT_MAX_EVALS, "budget rank %d: %s", rank, opt_status_name(st));
    if (rank == 0) {
      s.max_evals = 0;
      s.resume = 1;
      st = opt_search(&p, &s, x, &r);
      CHECK(st == OPT_CONVERGED && r.resumed && same_bits(x, xref, 4) &&
                r.evals == rref.evals,
            "budget resume: %s", opt_status_name(st));
      CHECK(same_file(log, ref_log) && same_file(ckpt, ref_ckpt), "budget resume: files differ");
    }
  }

  /* A fatal evaluation (on whichever rank) stops all ranks with the status. */
  {
    tobj of = tobj_make(TOBJ_FATAL, 4);
    of.fatal_x0 = -0.2;
    setup(&of, &p, &s, 2);
    double x[4];
    opt_result r;
    opt_status st = opt_mpi_search(&p, &s, MPI_COMM_WORLD, x, &r);
    CHECK(st == OPT_FATAL && strstr(r.message, "model broke") && r.fatal_eval_id > 0,
          "fatal rank %d: %s %s", rank, opt_status_name(st), r.message);
  }

  int fails = failures, all = 0;
  MPI_Allreduce(&fails, &all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  MPI_Finalize();
  if (all) {
    if (rank == 0)
      fprintf(stderr, "test_opt_mpi: %d checks failed\n", all);
    return 1;
  }
  if (rank == 0)
    printf("test_opt_mpi: all checks passed on %d ranks\n", size);
  return 0;
}
