/* gait_obj.h — the walker's objective functions for the pattern search
 * (`gait optimise`, `gait tune-gains`, the study's optimisation hook).
 *
 * A candidate x (the search variables, see gait_obj_var) is written into a
 * private copy of the model (gm_model), the simulation model is built from it
 * (rt_sim_model_init), the walker is simulated for t_end seconds, the walking
 * verdict is applied, and (for the gait objective) the joint torques are
 * distributed over the muscles to give Φ = fatigue / distance (thesis Eq. 5.11).
 *
 * Objectives (mode):
 *   GOBJ_PHI     Φ = fatigue / distance                        (thesis 3.2, 7)
 *   GOBJ_PITCH   ∫ (θ1_mea − θ1_des)² dt                       (Eq. 6.5)
 *   GOBJ_VEL     ∫ (V_mea − V_des)² dt                         (Eq. 6.7)
 *   GOBJ_JOINTS  ∫ Σ_joints (q_des − q)² dt over both legs     (joint PD block)
 * each plus the same penalties (docs/optimise.md, "The walker's objective"):
 *   f = J + W_STAB·P_stab + W_VERDICT·V + W_MUSCLE·(bad muscle samples / samples)
 *       (+ W_RANGE·(t_end + excess) without simulating, when a trajectory leaves
 *        the human joint range)
 * with P_stab = t_end − t_failure (thesis Eq. 6.5-6.7), V the summed relative
 * excess of the walking verdict's checks outside their ranges.  Every failure is
 * a value (OPT_EVAL_PENALISED), never a crash; OPT_EVAL_FATAL only when memory
 * or the model itself fails.
 *
 * Threading: a gobj_problem is read-only once built and shared by all workers;
 * each worker owns a gobj_ctx (gobj_ctx_new), which holds the model copy, the
 * simulation model, the muscle problems and the result buffers.  An
 * evaluation resets everything it uses (muscle warm starts included), so the
 * value is a function of x alone: bit-identical for any thread or rank count.
 */
#ifndef GAIT_OBJ_H
#define GAIT_OBJ_H

#include <stddef.h>

#include "gm_model.h"
#include "ms.h"
#include "opt_search.h"
#include "rt_sim_run.h"
#include "rt_verdict.h"

#define GOBJ_MAXVAR 48
#define GOBJ_NHARM 5          /* harmonics per joint searched (thesis: A1..A5, B1..B5) */
#define GOBJ_NCOEF_JOINT 11   /* C0, A1..A5, B1..B5 */

/* penalty weights */
#define GOBJ_W_STAB 10000.0   /* per second of P_stab (thesis Eq. 6.5-6.7) */
#define GOBJ_W_VERDICT 100.0  /* per unit of relative verdict excess */
#define GOBJ_W_MUSCLE 1000.0  /* times the fraction of leg-samples not solved */
#define GOBJ_W_RANGE 10000.0  /* per rad outside the joint range, plus t_end s */

/* Screened polling (opt_settings.screen) for a walker that settles: polls at
 * Δ <= this are screened (with the thesis schedule 0.25 / 2^k: 0.0078 and
 * 0.0039 rad), where a candidate's recorded run from the base point's settled
 * state ranks the candidates as their full evaluations do; the larger steps
 * are polled ordinarily (docs/optimise.md, "Screened polling"). */
#define GOBJ_SCREEN_DELTA 0.008

typedef enum gobj_mode { GOBJ_PHI = 0, GOBJ_PITCH, GOBJ_VEL, GOBJ_JOINTS } gobj_mode;

/* What a search variable is. */
typedef enum gobj_kind {
  GOBJ_V_C0 = 0, GOBJ_V_A, GOBJ_V_B,   /* trajectory coefficient (rad) */
  GOBJ_V_SPRING_K, GOBJ_V_SPRING_C, GOBJ_V_SPRING_REST, /* passive ankle, both legs */
  GOBJ_V_KP, GOBJ_V_KD,                /* controller.joints gains of a trajectory */
  GOBJ_V_KP_PITCH, GOBJ_V_KI_PITCH, GOBJ_V_KP_VEL, GOBJ_V_KI_VEL
} gobj_kind;

typedef struct gobj_var {
  gobj_kind kind;
  int traj;                 /* gm_model.traj index (coefficients, gains), else -1 */
  int harm;                 /* harmonic index 0..4 (A, B), else 0 */
  char name[32];            /* "hip.c0", "knee.a3", "ankle.k", "hip.kp", "kp_pitch" */
  double lo, hi;            /* bounds (physical units) */
  double scale;             /* step multiplier: step = Δ·scale (physical units) */
} gobj_var;

/* Human joint ranges in the thesis's angle convention (rad), the bounds every
 * trajectory must stay inside (docs/optimise.md). */
typedef struct gobj_range { double lo, hi; } gobj_range;
extern const gobj_range gobj_joint_range[3]; /* hip, knee, ankle */

/* Settings (d = gobj_default_def(); set fields; gobj_problem_init). */
typedef struct gobj_def {
  gobj_mode mode;
  double t_end;             /* s, simulated time per evaluation */
  ms_method muscle_solver;  /* MS_EXACT (default) or MS_IPOPT */
  const char *plant;        /* NULL: generated when built in */
  double phase0;            /* initial pattern phase (default 0.25, as gait simulate) */
  /* variables: which groups (GOBJ_PHI: hip, knee, ankle coefficients and the
     passive ankle's spring; others: the gains of that block) */
  int use_joint[3];         /* hip, knee, ankle coefficients (GOBJ_PHI) */
  int use_spring;           /* passive ankle k, c, rest (GOBJ_PHI; when the model has one) */
} gobj_def;

gobj_def gobj_default_def(void);

typedef struct gobj_problem {
  gobj_def def;
  gm_model model;           /* the start model (read only) */
  rt_verdict_limits limits; /* for t_end (rt_verdict_limits_for) */
  int ankle_body[2];        /* passive ankle bodies (both legs), -1 */
  int n;
  gobj_var var[GOBJ_MAXVAR];
  double x0[GOBJ_MAXVAR], lo[GOBJ_MAXVAR], hi[GOBJ_MAXVAR], scale[GOBJ_MAXVAR];
} gobj_problem;

/* Build the problem from a loaded model.  Returns 0, or -1 with a message
 * (nothing to optimise, start point outside the bounds, ...). */
int gobj_problem_init(gobj_problem *P, const gm_model *m, const gobj_def *d, char *err,
                      size_t errlen);

/* What P's objective is besides x, for opt_settings.identity: the model
 * file's bytes (its FNV-1a hash) and every setting an evaluation depends on
 * (mode, run length, start phase, muscle solver, plant, variable groups, the
 * controller switched on), and the objective's version in the code.  Never 0. */
uint64_t gobj_identity(const gobj_problem *P);

/* Write x into a copy of the model (m_out = P->model with x applied). */
void gobj_apply(const gobj_problem *P, const double *x, gm_model *m_out);

/* Everything one evaluation found. */
typedef struct gobj_eval {
  double f;                 /* the (penalised) objective */
  int status;               /* opt_eval_status */
  double J;                 /* Φ or the tracking integral */
  double fatigue;           /* MPa s (Eq. 5.10, both legs) */
  double distance;          /* m */
  double p_stab;            /* s, t_end − t_failure; a fall while settling:
                               t_end + the settling time it did not reach */
  double verdict_excess;    /* V */
  double range_excess;      /* rad outside the joint ranges (then not simulated) */
  long muscle_bad, muscle_samples;
  int walks;                /* walking verdict */
  rt_sim_status sim_status;
  double t_final;
  int settle_fell;          /* fell while settling (no recorded run) ... */
  double settle_t;          /* ... at this time of the settling run, s */
  double speed;             /* m/s, mean over the verdict window */
  char message[OPT_MSG_LEN];
} gobj_eval;

typedef struct gobj_ctx gobj_ctx;

/* Per-worker data; NULL when out of memory. */
gobj_ctx *gobj_ctx_new(const gobj_problem *P);
void gobj_ctx_free(gobj_ctx *c);
/* Report the muscle stage of this context's next evaluations on p (one
 * update per sample; NULL: none).  For the one-off evaluations a person waits
 * for (the optimiser's certificate), not for a search's workers. */
struct gu_progress;
void gobj_ctx_set_progress(gobj_ctx *c, struct gu_progress *p);

/* Evaluate x with muscle solver `method` (the gait objective; others ignore
 * it).  Fills e; returns e->f. */
double gobj_evaluate(const gobj_problem *P, gobj_ctx *c, const double *x, ms_method method,
                     gobj_eval *e);

/* The same from a given start state (y_start: the recorded run starts from
 * it, without settling: a state captured by gobj_ctx_start, for this
 * problem's model, possibly of another candidate), or as gobj_evaluate when
 * y_start is NULL. */
double gobj_evaluate_from(const gobj_problem *P, gobj_ctx *c, const double *x,
                          ms_method method, const double *y_start, gobj_eval *e);
/* The state the last evaluation's recorded run started from (after settling,
 * the settled state) into y[max]: returns its length, or 0 when that run did
 * not start (not simulated, fell while settling) or max is too small. */
int gobj_ctx_start(const gobj_ctx *c, double *y, int max);

/* The opt_problem callbacks (user = const gobj_problem *). */
double gobj_opt_f(const double *x, void *user, opt_eval_info *info);
void *gobj_opt_ctx_create(int worker, void *user);
void gobj_opt_ctx_destroy(void *ctx, void *user);
/* p.n, x0, bounds, scale, f, user, ctx_* from P. */
opt_problem gobj_opt_problem(const gobj_problem *P);

/* Write model m (P's model with x applied) as a model file: the input file's
 * text with every value the runs used that the text does not hold substituted
 * in place, at the scalars the YAML parser locates (gm_model_spans: any
 * layout); the searched values' lines are marked "# optimised", those taken
 * from --start FILE "# from the start file", in place of their comments; a
 * header comment names the source, the objective and its value.  The result
 * is read back with the model reader and every trajectory coefficient, gain
 * and spring value compared bit for bit with what the runs used before it is
 * committed atomically.  Returns 0 or -1 with a message. */
int gobj_write_model(const gobj_problem *P, const double *x, const char *path,
                     const char *header, char *err, size_t errlen);
/* Before a search: can the model file take the searched values?  Builds the
 * file for the start point with every searched value moved a little (one ulp
 * toward 0; a 0 to 2^-20) and reads it back (nothing is written).  0, or -1
 * with the reason. */
int gobj_check_writable(const gobj_problem *P, char *err, size_t errlen);

const char *gobj_mode_name(gobj_mode m);

#endif
