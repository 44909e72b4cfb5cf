/* opt_search.h — generalised pattern search (Lewis & Torczon; thesis 3.2.2).
 *
 * Coordinate polling x ± Δ·s_i·e_i with complete polling and a fixed
 * tie-break order, Δ halved after an unsuccessful poll from delta0 until it
 * falls below delta_min, box bounds (points outside are never evaluated), a
 * cache of evaluated points, parallel evaluation of each poll (threads, and
 * MPI through opt_mpi.h), checkpoint/resume and a log of accepted points.
 * The answer is a deterministic function of the problem and the settings
 * that define the search (never of the thread or rank count): see
 * docs/optimise.md.
 *
 * Usage (definition structs, Box2D style):
 *   opt_problem p = opt_default_problem();
 *   p.n = 2; p.x0 = x0; p.f = my_objective; p.user = &model;
 *   opt_settings s = opt_default_settings();
 *   s.threads = 4; s.checkpoint = "run.ckpt"; s.log = "run.log";
 *   double x[2]; opt_result r;
 *   opt_status st = opt_search(&p, &s, x, &r);
 */
#ifndef OPT_SEARCH_H
#define OPT_SEARCH_H

#include <signal.h>
#include <stdint.h>

#define OPT_MSG_LEN 160

/* What an objective evaluation reports through info->status. */
typedef enum opt_eval_status {
  OPT_EVAL_OK = 0,         /* the returned value is the objective */
  OPT_EVAL_PENALISED = 1,  /* a failed candidate (fell, solver failure, ...):
                              the returned value is its penalised objective,
                              e.g. Φ + 10000·P_stab (thesis Eq. 6.5-6.7);
                              NaN is taken as +inf */
  OPT_EVAL_FATAL = 2       /* the search cannot go on (out of memory, broken
                              model): the search stops with OPT_FATAL */
} opt_eval_status;

/* Filled by the optimiser before each call; the callback sets status (and
 * may set message).  Valid only during the call. */
typedef struct opt_eval_info {
  int worker;               /* worker index 0..nworkers-1 (threads × ranks) */
  void *ctx;                /* this worker's context from ctx_create, or NULL */
  long eval_id;             /* sequence number of this evaluation in the
                               deterministic order (0 = the start point);
                               the same for any thread/rank count and after
                               resume */
  long poll;                /* poll index (0 = evaluation of the start point) */
  opt_eval_status status;   /* out: OPT_EVAL_OK unless the callback says so */
  char message[OPT_MSG_LEN];/* out: optional reason for a failure */
  /* Screened polling (opt_problem.center_size > 0, opt_settings.screen):
   * center: NULL for an evaluation of the objective proper; otherwise this is
   * a screening evaluation (eval_id -1) and center is the state the poll's
   * base point left (center_size doubles) for the objective to start from.
   * center_out: in an evaluation proper, NULL or where the objective may
   * write this point's state (center_size doubles) for later screening, and
   * then set center_written = 1. */
  const double *center;
  double *center_out;
  int center_written;       /* out */
} opt_eval_info;

/* The objective.  x: [n] candidate point (read only).  user: the problem's
 * shared, read-only data (the model).  Mutable per-evaluation data belongs in
 * info->ctx.  Must be a deterministic function of x for the determinism
 * guarantee to hold.  Called concurrently from several threads. */
typedef double (*opt_objective_fn)(const double *x, void *user, opt_eval_info *info);

/* The problem: what is minimised, where, and how workers get their data. */
typedef struct opt_problem {
  int n;                    /* number of variables, >= 1 */
  const double *x0;         /* [n] start point, inside the bounds */
  const double *lower;      /* [n] lower bounds, or NULL (none); -INFINITY ok */
  const double *upper;      /* [n] upper bounds, or NULL (none); +INFINITY ok */
  const double *scale;      /* [n] per-variable step multiplier s_i > 0
                               (step of variable i = Δ·s_i), or NULL (all 1) */
  opt_objective_fn f;
  void *user;               /* shared read-only data passed to f */
  /* Per-worker context factory (both optional).  ctx_create runs once per
   * worker, in the worker's own thread, before any evaluation; NULL from it
   * is an error (the search returns OPT_ERR_WORKER).  ctx_destroy runs in the
   * same thread when the search ends. */
  void *(*ctx_create)(int worker, void *user);
  void (*ctx_destroy)(void *ctx, void *user);
  /* Screened polling (optional, used when opt_settings.screen is set): the
   * objective can also be evaluated cheaply from a state another point left
   * (info->center), and that cheap value orders a poll's candidates (see
   * opt_settings.screen).  center_size: doubles of that state; 0: none. */
  int center_size;
} opt_problem;

/* How the search runs.  Fields marked [defines] change the answer and are
 * part of the checkpoint's identity; the others do not. */
typedef struct opt_settings {
  double delta0;            /* [defines] initial Δ (thesis: 0.25 rad) */
  double delta_min;         /* [defines] stop once Δ < delta_min (thesis:
                               0.0025 rad); delta0/delta_min <= 2^50 */
  int poll_batch;           /* [defines] 0 = complete polling (all 2n points,
                               then the best); k > 0 = opportunistic in fixed
                               chunks of k candidates: accept the best of the
                               first chunk that improves */
  long max_evals;           /* stop before a poll whose new evaluations would
                               exceed this total (0 = no limit); screening
                               evaluations count, and a screened poll's proper
                               evaluations of its best candidates may go past
                               it */
  int threads;              /* evaluation threads per process (>= 1) */
  const char *checkpoint;   /* file rewritten atomically after every poll, or NULL */
  const char *log;          /* file of accepted points, appended per poll, or NULL */
  int resume;               /* 1: continue from `checkpoint` if it exists */
  int progress;             /* -1: a progress line when stderr is a terminal
                               (default); 0: never; 1: always */
  const char *progress_label; /* the line's first word(s) (NULL: "optimise") */
  int screen;               /* [defines] 1: screened polling (needs
                               opt_problem.center_size > 0; complete polling
                               only): each poll's candidates are screened from
                               the base point's state (info->center), then, in
                               the order of their screening values (ties: the
                               lower index), the candidates screened below the
                               base point's value are evaluated properly one at
                               a time until one is below it, which is accepted;
                               when none is, the ordinary poll follows (the
                               candidates evaluated properly already from the
                               cache), so Δ is halved only as in an ordinary
                               search.  Every accepted value is the objective
                               proper.  0: ordinary polling */
  double screen_delta;      /* [defines] with screen: screen only the polls at
                               Δ <= this (0: every poll); the larger steps are
                               polled ordinarily */
  int restarts;             /* [defines] once Δ falls below delta_min, start
                               polling again at delta0 from the best point, at
                               most this many times; a cycle (delta0 down to
                               delta_min) that accepts no move ends the search,
                               since another would repeat its polls.  The first
                               cycle is the search without restarts, so the
                               answer is never worse than its (0: none, the
                               thesis's search).  Not part of the checkpoint's
                               identity: a checkpoint resumes under any count
                               at least the restarts it has done (a finished
                               search goes on with more) */
  volatile sig_atomic_t *interrupt; /* NULL, or a flag (set by a signal handler):
                               once it is nonzero the search stops before its
                               next poll with OPT_INTERRUPTED; the checkpoint
                               then holds every completed poll, and a resume
                               continues as if uninterrupted */
  uint64_t identity;        /* what the objective is besides x (e.g. a hash of the
                               model file and the run length; 0: none), folded into
                               the checkpoint's hash, so that a resume refuses a
                               checkpoint of another objective */
} opt_settings;

typedef enum opt_status {
  OPT_CONVERGED = 0,        /* Δ fell below delta_min (after the last restart) */
  OPT_MAX_EVALS = 1,        /* the evaluation budget would be exceeded */
  OPT_FATAL = 2,            /* an evaluation reported OPT_EVAL_FATAL */
  OPT_ERR_INPUT = 3,        /* bad problem or settings, or a checkpoint the search
                               cannot resume (message says which) */
  OPT_ERR_IO = 4,           /* checkpoint or log could not be written */
  OPT_ERR_WORKER = 5,       /* a worker could not start (thread, context, MPI) */
  OPT_INTERRUPTED = 6       /* *settings.interrupt was set: stopped between polls */
} opt_status;

typedef struct opt_result {
  opt_status status;
  double f;                 /* objective at the returned point */
  int f_status;             /* opt_eval_status of that value */
  double delta;             /* Δ at the end */
  long polls;               /* polls done (whole run, including before a resume) */
  long evals;               /* objective evaluations (cache hits excluded) */
  long cache_hits;          /* candidates answered from the cache */
  long skipped;             /* candidates outside the bounds (not evaluated) */
  long failures;            /* evaluations that reported OPT_EVAL_PENALISED */
  long accepted;            /* accepted moves */
  long screens;             /* screening evaluations (opt_settings.screen) */
  long rejected;            /* candidates screened below the base point whose
                               proper evaluation was not */
  long fallbacks;           /* screened polls that found nothing, so that the
                               ordinary poll decided */
  long restarts;            /* restarts done (opt_settings.restarts) */
  long session_evals;       /* evaluations done by this call, screening ones
                               included (after a resume, only the new ones) */
  double seconds;           /* wall time of this call */
  int resumed;              /* 1 when the run continued from a checkpoint */
  long fatal_eval_id;       /* eval_id that reported OPT_EVAL_FATAL, else -1 */
  char message[2 * OPT_MSG_LEN]; /* reason for a non-converged status */
} opt_result;

opt_problem opt_default_problem(void);
opt_settings opt_default_settings(void);   /* 0.25, 0.0025, complete, 1 thread */

/* Run the search on this process with s->threads threads.  x_out: [n] the
 * best point found (the start point on an error after the inputs were
 * accepted; untouched when they are refused, OPT_ERR_INPUT).  Returns
 * r->status. */
opt_status opt_search(const opt_problem *p, const opt_settings *s, double *x_out,
                      opt_result *r);

const char *opt_status_name(opt_status st);

/* ---- evaluation back ends (thread pool, MPI) plug in here ---------------- */

/* One batch of candidates; an evaluator fills f, status and msg. */
typedef struct opt_batch {
  int m;                    /* number of candidates */
  int n;                    /* variables per candidate */
  const double *x;          /* [m][n] */
  const long *eval_id;      /* [m] */
  long poll;
  double *f;                /* [m] out */
  int *status;              /* [m] out: opt_eval_status */
  char (*msg)[OPT_MSG_LEN]; /* [m] out */
  const double *center;     /* screening batch: the base point's state, else NULL */
  double *center_out;       /* [m][center_size] for evaluations proper that
                               should leave their state, else NULL; such a batch
                               is evaluated on this process alone */
  int *center_ok;           /* [m] out, with center_out: state written */
  int center_size;
} opt_batch;

typedef struct opt_evaluator {
  /* Evaluate every candidate of b; 0, or -1 when the back end itself failed
   * (message in err). */
  int (*run)(void *self, opt_batch *b, char *err, int errlen);
  void *self;
  int nworkers;             /* for the progress line only */
} opt_evaluator;

/* The search with an explicit evaluator (s->threads is ignored). */
opt_status opt_search_with(const opt_problem *p, const opt_settings *s,
                           const opt_evaluator *ev, double *x_out, opt_result *r);

/* The objective values of the evaluations s->checkpoint holds, in evaluation
 * order (value k is eval_id k's; cache hits are not evaluations): up to max
 * into f.  Returns how many it holds (0 when there is no file), or -1 when it
 * is unreadable or another search's (message in msg). */
long opt_checkpoint_values(const opt_problem *p, const opt_settings *s, double *f, long max,
                           char *msg, int msglen);

/* Validate p and s; 0, or -1 with a message naming the field. */
int opt_check(const opt_problem *p, const opt_settings *s, char *msg, int msglen);

/* Identity of the search definition (n, x0, bounds, scale, delta0,
 * delta_min, poll_batch, and s->identity when set): a checkpoint resumes only
 * a run with the same one. */
uint64_t opt_problem_hash(const opt_problem *p, const opt_settings *s);

#endif
