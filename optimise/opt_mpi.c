/* opt_mpi.c — MPI evaluation back end (see opt_mpi.h). */
#include "opt_mpi.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "opt_pool.h"

enum { CMD_STOP = 0, CMD_BATCH = 1 };
enum { TAG_WORK = 11, TAG_ASSIGN = 12 };

/* Each rank other than 0 keeps one request ahead of its work (it asks for
 * the next candidates before it evaluates the current ones), so rank 0's
 * MPI thread only has to answer within an evaluation's time: it looks for
 * requests every POLL_NS, which costs its evaluating threads nothing. */
#define POLL_NS 1000000L
#define AHEAD 2 /* requests a rank has in flight at a batch's start */

/* One evaluated candidate as it travels back to rank 0. */
typedef struct mpi_rec {
  double f;
  int32_t j;                /* its index in the batch */
  int32_t status;
  char msg[OPT_MSG_LEN];
} mpi_rec;

typedef struct mpi_ev {
  MPI_Comm comm;
  int rank, size, n;
  int cap;                  /* largest batch: 2n */
  int threads;              /* workers per rank: a request asks for this many */
  opt_pool *pool;           /* rank 0: asynchronous; other ranks: ordinary */
  double *x;                /* [cap][n] whole batch (broadcast) */
  long long *ids;           /* [cap] */
  double *lx;               /* [threads][n] this rank's current share */
  long *lid;                /* [threads] */
  double *lf;               /* [threads] */
  int *ls;                  /* [threads] */
  char (*lmsg)[OPT_MSG_LEN];/* [threads] */
  int *assign;              /* [threads] candidate indices handed out / received */
  mpi_rec *send;            /* [threads] */
  mpi_rec *recv;            /* rank 0: [size][threads], one request buffer per rank */
  MPI_Request *req;         /* rank 0: [size-1] */
  int *due, *ended;         /* rank 0: [size] per-batch message bookkeeping */
  int cn;                   /* opt_problem.center_size */
  double *center;           /* [cn] a screening batch's base-point state */
  int has_center;           /* the current batch is a screening one */
} mpi_ev;

/* A rank other than 0, after the batch's broadcast.  It sends AHEAD
 * requests at once, then: takes the oldest answer (up to `threads` candidate
 * indices), evaluates them, and sends their results with the next request.
 * The first empty answer ends its batch; rank 0 answers nothing after it,
 * and knows how many messages to expect: AHEAD + one per non-empty answer. */
static void remote_batch(mpi_ev *E, long poll)
{
  int n = E->n;
  for (int a = 0; a < AHEAD; a++)
    MPI_Send(E->send, 0, MPI_BYTE, 0, TAG_WORK, E->comm);
  for (;;) {
    MPI_Status st;
    MPI_Recv(E->assign, E->threads, MPI_INT, 0, TAG_ASSIGN, E->comm, &st);
    int k = 0;
    MPI_Get_count(&st, MPI_INT, &k);
    if (k <= 0)
      return;
    for (int t = 0; t < k; t++) {
      int j = E->assign[t];
      memcpy(E->lx + (size_t)t * (size_t)n, E->x + (size_t)j * (size_t)n,
             (size_t)n * sizeof *E->x);
      E->lid[t] = (long)E->ids[j];
    }
    opt_batch b = {k, n, E->lx, E->lid, poll, E->lf, E->ls, E->lmsg,
                   E->has_center ? E->center : NULL, NULL, NULL, E->cn};
    char err[OPT_MSG_LEN];
    opt_pool_run(E->pool, &b, err, (int)sizeof err);
    memset(E->send, 0, (size_t)k * sizeof *E->send);
    for (int t = 0; t < k; t++) {
      E->send[t].f = E->lf[t];
      E->send[t].j = E->assign[t];
      E->send[t].status = E->ls[t];
      memcpy(E->send[t].msg, E->lmsg[t], OPT_MSG_LEN);
    }
    MPI_Send(E->send, k * (int)sizeof(mpi_rec), MPI_BYTE, 0, TAG_WORK, E->comm);
  }
}

static void post_request(mpi_ev *E, int r)
{
  MPI_Irecv(E->recv + (size_t)r * (size_t)E->threads, E->threads * (int)sizeof(mpi_rec),
            MPI_BYTE, r, TAG_WORK, E->comm, &E->req[r - 1]);
}

/* Rank 0: broadcast the batch, let its own threads take candidates one at a
 * time while this thread hands the others out to the ranks that ask, each
 * result into its candidate's slot. */
static int rank0_run(void *self, opt_batch *b, char *err, int errlen)
{
  (void)err;
  (void)errlen;
  mpi_ev *E = self;
  if (b->m <= 0)
    return 0;
  if (b->center_out) {
    /* an evaluation that leaves its state (one point at a time, in a
       screened search): here, on rank 0's own workers */
    opt_pool_start(E->pool, b);
    opt_pool_wait(E->pool);
    return 0;
  }
  long long hdr[4] = {CMD_BATCH, b->m, b->poll, b->center != NULL};
  MPI_Bcast(hdr, 4, MPI_LONG_LONG, 0, E->comm);
  if (b->center)
    MPI_Bcast((void *)b->center, E->cn, MPI_DOUBLE, 0, E->comm);
  memcpy(E->x, b->x, (size_t)b->m * (size_t)b->n * sizeof *E->x);
  for (int j = 0; j < b->m; j++)
    E->ids[j] = b->eval_id[j];
  MPI_Bcast(E->x, b->m * b->n, MPI_DOUBLE, 0, E->comm);
  MPI_Bcast(E->ids, b->m, MPI_LONG_LONG, 0, E->comm);
  opt_pool_start(E->pool, b);
  /* Per rank: messages still to come (AHEAD, plus one per non-empty answer,
   * until the empty one has been sent). */
  int *due = E->due, *ended = E->ended, active = E->size - 1;
  for (int r = 1; r < E->size; r++) {
    due[r] = AHEAD;
    ended[r] = 0;
    post_request(E, r);
  }
  while (active > 0) {
    int idx = MPI_UNDEFINED, flag = 0;
    MPI_Status st;
    MPI_Testany(E->size - 1, E->req, &idx, &flag, &st);
    if (!flag || idx == MPI_UNDEFINED) {
      struct timespec ts = {0, POLL_NS};
      nanosleep(&ts, NULL);
      continue;
    }
    int r = idx + 1, bytes = 0;
    MPI_Get_count(&st, MPI_BYTE, &bytes);
    int nres = bytes / (int)sizeof(mpi_rec);
    const mpi_rec *rec = E->recv + (size_t)r * (size_t)E->threads;
    for (int t = 0; t < nres; t++) {
      int j = rec[t].j;
      b->f[j] = rec[t].f;
      b->status[j] = rec[t].status;
      memcpy(b->msg[j], rec[t].msg, OPT_MSG_LEN);
      b->msg[j][OPT_MSG_LEN - 1] = '\0';
    }
    if (nres > 0)
      opt_pool_finished_elsewhere(E->pool, nres);
    due[r]--;
    if (!ended[r]) {
      int k = 0, j;
      while (k < E->threads && (j = opt_pool_claim(E->pool)) >= 0)
        E->assign[k++] = j;
      MPI_Send(E->assign, k, MPI_INT, r, TAG_ASSIGN, E->comm);
      if (k > 0)
        due[r]++;
      else
        ended[r] = 1;
    }
    if (due[r] > 0)
      post_request(E, r);
    else
      active--;
  }
  opt_pool_wait(E->pool);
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
  free(E->assign);
  free(E->send);
  free(E->recv);
  free(E->req);
  free(E->due);
  free(E->ended);
  free(E->center);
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
  /* Every rank must run the same search: another --vars, run length, model
   * file (edited, or another node's) or thread count on one rank would mix
   * objectives or mismatch the buffers exchanged below. */
  {
    const unsigned long long mine[2] = {(unsigned long long)opt_problem_hash(p, s),
                                        (unsigned long long)s->threads};
    unsigned long long lo[2], hi[2];
    MPI_Allreduce(mine, lo, 2, MPI_UNSIGNED_LONG_LONG, MPI_MIN, comm);
    MPI_Allreduce(mine, hi, 2, MPI_UNSIGNED_LONG_LONG, MPI_MAX, comm);
    if (lo[0] != hi[0] || lo[1] != hi[1]) {
      snprintf(r->message, sizeof r->message,
               "the ranks do not run the same search (%s differs between ranks: the "
               "command line, the model file or --threads); every rank needs the same",
               lo[0] != hi[0] ? "the problem hash" : "the thread count");
      return r->status = OPT_ERR_INPUT;
    }
  }
  E.n = p->n;
  E.cap = 2 * p->n;
  E.threads = s->threads;
  E.cn = p->center_size > 0 ? p->center_size : 0;
  E.center = E.cn > 0 ? malloc((size_t)E.cn * sizeof *E.center) : NULL;
  size_t cap = (size_t)E.cap, n = (size_t)p->n, T = (size_t)s->threads;
  char msg[OPT_MSG_LEN] = "out of memory";
  E.pool = E.rank == 0 ? opt_pool_new_async(p, s->threads, 0, msg, (int)sizeof msg)
                       : opt_pool_new(p, s->threads, E.rank * s->threads, msg, (int)sizeof msg);
  E.x = malloc(cap * n * sizeof *E.x);
  E.ids = malloc(cap * sizeof *E.ids);
  E.lx = malloc(T * n * sizeof *E.lx);
  E.lid = malloc(T * sizeof *E.lid);
  E.lf = malloc(T * sizeof *E.lf);
  E.ls = malloc(T * sizeof *E.ls);
  E.lmsg = malloc(T * sizeof *E.lmsg);
  E.assign = malloc(T * sizeof *E.assign);
  E.send = malloc(T * sizeof *E.send);
  E.recv = E.rank == 0 ? malloc((size_t)E.size * T * sizeof *E.recv) : NULL;
  E.req = E.rank == 0 && E.size > 1 ? malloc((size_t)(E.size - 1) * sizeof *E.req) : NULL;
  E.due = E.rank == 0 ? malloc((size_t)E.size * sizeof *E.due) : NULL;
  E.ended = E.rank == 0 ? malloc((size_t)E.size * sizeof *E.ended) : NULL;
  int ok = E.pool && E.x && E.ids && E.lx && E.lid && E.lf && E.ls && E.lmsg && E.assign &&
           E.send && (E.cn == 0 || E.center) &&
           (E.rank != 0 || (E.recv && E.due && E.ended && (E.size == 1 || E.req)));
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
    long long hdr[4] = {CMD_STOP, 0, 0, 0};
    MPI_Bcast(hdr, 4, MPI_LONG_LONG, 0, comm);
  } else {
    for (;;) {
      long long hdr[4];
      MPI_Bcast(hdr, 4, MPI_LONG_LONG, 0, comm);
      if (hdr[0] != CMD_BATCH)
        break;
      E.has_center = hdr[3] != 0;
      if (E.has_center)
        MPI_Bcast(E.center, E.cn, MPI_DOUBLE, 0, comm);
      MPI_Bcast(E.x, (int)hdr[1] * p->n, MPI_DOUBLE, 0, comm);
      MPI_Bcast(E.ids, (int)hdr[1], MPI_LONG_LONG, 0, comm);
      remote_batch(&E, (long)hdr[2]);
    }
  }
  /* Every rank returns rank 0's answer. */
  MPI_Bcast(x_out, p->n, MPI_DOUBLE, 0, comm);
  MPI_Bcast(r, (int)sizeof *r, MPI_BYTE, 0, comm);
  free_ev(&E);
  return r->status;
}
