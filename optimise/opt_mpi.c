/* opt_mpi.c — MPI evaluation back end (see opt_mpi.h). */
#include "opt_mpi.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "opt_pool.h"

enum { CMD_STOP = 0, CMD_BATCH = 1 };

/* One evaluated candidate as it travels back to rank 0. */
typedef struct mpi_rec {
  double f;
  int32_t status;
  char msg[OPT_MSG_LEN];
} mpi_rec;

typedef struct mpi_ev {
  MPI_Comm comm;
  int rank, size, n;
  int cap;                  /* largest batch: 2n */
  opt_pool *pool;
  double *x;                /* [cap][n] whole batch (broadcast) */
  long long *ids;           /* [cap] */
  double *lx;               /* [cap][n] this rank's share */
  long *lid;                /* [cap] */
  double *lf;               /* [cap] */
  int *ls;                  /* [cap] */
  char (*lmsg)[OPT_MSG_LEN];/* [cap] */
  mpi_rec *send;            /* [cap] */
  mpi_rec *recv;            /* [size·cap] (rank 0) */
} mpi_ev;

/* Broadcast a batch of m points (rank 0 fills x, ids), evaluate this rank's
 * share, gather to rank 0.  Collective. */
static void exchange(mpi_ev *E, int m, long long poll)
{
  int n = E->n;
  MPI_Bcast(E->x, m * n, MPI_DOUBLE, 0, E->comm);
  MPI_Bcast(E->ids, m, MPI_LONG_LONG, 0, E->comm);
  int per = (m + E->size - 1) / E->size;
  int lm = 0;
  for (int j = E->rank; j < m; j += E->size) {
    memcpy(E->lx + (size_t)lm * (size_t)n, E->x + (size_t)j * (size_t)n,
           (size_t)n * sizeof *E->x);
    E->lid[lm] = (long)E->ids[j];
    lm++;
  }
  opt_batch b = {lm, n, E->lx, E->lid, (long)poll, E->lf, E->ls, E->lmsg};
  char err[OPT_MSG_LEN];
  opt_pool_run(E->pool, &b, err, (int)sizeof err);
  memset(E->send, 0, (size_t)per * sizeof *E->send);
  for (int t = 0; t < lm; t++) {
    E->send[t].f = E->lf[t];
    E->send[t].status = E->ls[t];
    memcpy(E->send[t].msg, E->lmsg[t], OPT_MSG_LEN);
  }
  int bytes = per * (int)sizeof(mpi_rec);
  MPI_Gather(E->send, bytes, MPI_BYTE, E->recv, bytes, MPI_BYTE, 0, E->comm);
}

static int rank0_run(void *self, opt_batch *b, char *err, int errlen)
{
  (void)err;
  (void)errlen;
  mpi_ev *E = self;
  if (b->m <= 0)
    return 0;
  long long hdr[3] = {CMD_BATCH, b->m, b->poll};
  MPI_Bcast(hdr, 3, MPI_LONG_LONG, 0, E->comm);
  memcpy(E->x, b->x, (size_t)b->m * (size_t)b->n * sizeof *E->x);
  for (int j = 0; j < b->m; j++)
    E->ids[j] = b->eval_id[j];
  exchange(E, b->m, b->poll);
  int per = (b->m + E->size - 1) / E->size;
  for (int j = 0; j < b->m; j++) {
    const mpi_rec *rec = &E->recv[(size_t)(j % E->size) * (size_t)per + (size_t)(j / E->size)];
    b->f[j] = rec->f;
    b->status[j] = rec->status;
    memcpy(b->msg[j], rec->msg, OPT_MSG_LEN);
    b->msg[j][OPT_MSG_LEN - 1] = '\0';
  }
  return 0;
}

static void free_ev(mpi_ev *E)
{
  opt_pool_free(E->pool);
  free(E->x);
  free(E->ids);
  free(E->lx);
  free(E->lid);
  free(E->lf);
  free(E->ls);
  free(E->lmsg);
  free(E->send);
  free(E->recv);
}

opt_status opt_mpi_search(const opt_problem *p, const opt_settings *s, MPI_Comm comm,
                          double *x_out, opt_result *r)
{
  memset(r, 0, sizeof *r);
  r->fatal_eval_id = -1;
  if (opt_check(p, s, r->message, (int)sizeof r->message) != 0)
    return r->status = OPT_ERR_INPUT;
  if (s->threads < 1) {
    snprintf(r->message, sizeof r->message, "threads = %d: must be >= 1", s->threads);
    return r->status = OPT_ERR_INPUT;
  }
  memcpy(x_out, p->x0, (size_t)p->n * sizeof *x_out);
  mpi_ev E;
  memset(&E, 0, sizeof E);
  E.comm = comm;
  MPI_Comm_rank(comm, &E.rank);
  MPI_Comm_size(comm, &E.size);
  /* The rank again, by a prefix sum: a process that also loads sequential
   * MUMPS can have its stub MPI_Comm_rank (always 0) shadow the real one. */
  int one = 1, upto = 0;
  MPI_Scan(&one, &upto, 1, MPI_INT, MPI_SUM, comm);
  int rank_ok = upto - 1 == E.rank, all_rank_ok = 0;
  MPI_Allreduce(&rank_ok, &all_rank_ok, 1, MPI_INT, MPI_MIN, comm);
  if (!all_rank_ok) {
    snprintf(r->message, sizeof r->message,
             "MPI_Comm_rank says %d, the communicator says %d: a stub MPI (sequential "
             "MUMPS?) shadows the MPI library; link libmpi first",
             E.rank, upto - 1);
    return r->status = OPT_ERR_WORKER;
  }
  E.n = p->n;
  E.cap = 2 * p->n;
  size_t cap = (size_t)E.cap, n = (size_t)p->n;
  char msg[OPT_MSG_LEN] = "out of memory";
  E.pool = opt_pool_new(p, s->threads, E.rank * s->threads, msg, (int)sizeof msg);
  E.x = malloc(cap * n * sizeof *E.x);
  E.ids = malloc(cap * sizeof *E.ids);
  E.lx = malloc(cap * n * sizeof *E.lx);
  E.lid = malloc(cap * sizeof *E.lid);
  E.lf = malloc(cap * sizeof *E.lf);
  E.ls = malloc(cap * sizeof *E.ls);
  E.lmsg = malloc(cap * sizeof *E.lmsg);
  E.send = malloc(cap * sizeof *E.send);
  E.recv = E.rank == 0 ? malloc((size_t)E.size * cap * sizeof *E.recv) : NULL;
  int ok = E.pool && E.x && E.ids && E.lx && E.lid && E.lf && E.ls && E.lmsg && E.send &&
           (E.rank != 0 || E.recv);
  int all_ok = 0;
  MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_MIN, comm);
  if (!all_ok) {
    free_ev(&E);
    snprintf(r->message, sizeof r->message, "rank %d: %s", E.rank,
             ok ? "another rank's workers could not start" : msg);
    return r->status = OPT_ERR_WORKER;
  }
  if (E.rank == 0) {
    opt_evaluator ev = {rank0_run, &E, E.size * s->threads};
    opt_search_with(p, s, &ev, x_out, r);
    long long hdr[3] = {CMD_STOP, 0, 0};
    MPI_Bcast(hdr, 3, MPI_LONG_LONG, 0, comm);
  } else {
    for (;;) {
      long long hdr[3];
      MPI_Bcast(hdr, 3, MPI_LONG_LONG, 0, comm);
      if (hdr[0] != CMD_BATCH)
        break;
      exchange(&E, (int)hdr[1], hdr[2]);
    }
  }
  /* Every rank returns rank 0's answer. */
  MPI_Bcast(x_out, p->n, MPI_DOUBLE, 0, comm);
  MPI_Bcast(r, (int)sizeof *r, MPI_BYTE, 0, comm);
  free_ev(&E);
  return r->status;
}
