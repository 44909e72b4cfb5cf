/* rt_musc.h — a model's legs as muscle force distribution problems.
 *
 * The one place that turns a model file's muscles (gm_model.muscles: moment
 * arms per joint crossed, PCSA, side) into one ms_problem per leg, maps each
 * leg's joints to the columns of a torque vector (plant coordinates in a
 * simulation, CSV columns in `gait muscles`), distributes a sample's joint
 * torques and integrates the fatigue (thesis Eq. 5.6, 5.10).  Used by
 * `gait simulate`, `gait muscles`, the optimiser's objective and the study.
 *
 * Plain data plus solver handles; one rt_musc per thread (the solvers keep a
 * warm start).  No allocation per sample.
 */
#ifndef RT_MUSC_H
#define RT_MUSC_H

#include <stddef.h>

#include "gm_model.h"
#include "ms.h"

#define RT_MUSC_NLEG 2 /* right (side +1) = 0, left (side -1) = 1 */

/* Column of the torque vector that carries the named joint's torque, or -1
 * when the joint has no torque column (for example a welded ankle). */
typedef int (*rt_musc_column_fn)(void *user, const char *joint_name);

typedef struct rt_musc_leg {
  int n, m;                          /* joints (rows), muscles */
  int column[MS_MAX_JOINTS];         /* torque-vector column of each row */
  char joint[MS_MAX_JOINTS][GM_NAME_MAX]; /* joint name of each row */
  int muscle[MS_MAX_MUSCLES];        /* index into gm_model.muscles */
  double arm[MS_MAX_JOINTS * MS_MAX_MUSCLES]; /* n x m row-major, m */
  double pcsa[MS_MAX_MUSCLES];       /* m^2 */
  ms_problem *pb;                    /* NULL when the leg has no muscles */
  ms_fatigue fa;                     /* running fatigue integrals */
  ms_stats st;                       /* solves, failures (with t and tau) */
} rt_musc_leg;

typedef struct rt_musc {
  int nmuscle;                       /* gm_model.nmuscle */
  double p;                          /* objective exponent */
  double stress_unit;                /* Pa per fatigue stress unit (MS_STRESS_*) */
  rt_musc_leg leg[RT_MUSC_NLEG];
  /* rt_musc_run's workspace for one leg's run, kept between runs (an
     optimiser evaluates thousands): cap samples of torques, forces, infos */
  int wk_cap;
  double *wk_tau, *wk_F;
  ms_info *wk_info;
  /* NULL, or called by rt_musc_run after each leg's solve (a leg's samples
     are one NLP under Ipopt: its progress line counts legs) */
  void (*on_leg)(void *user, int legs_done, int legs);
  void *on_leg_user;
} rt_musc;

typedef struct rt_musc_def {
  ms_method method;                  /* MS_EXACT (default) or MS_IPOPT */
  double p;                          /* default 3 */
  double stress_unit;                /* default MS_STRESS_MPA (docs/muscles.md) */
  int use_fmax;                      /* 1: F <= Fmax bounds (Ipopt only) */
} rt_musc_def;

rt_musc_def rt_musc_default_def(void);

/* The column function of a simulation's torques: user is the run's
 * rt_sim_model (const struct rt_sim_model *); a joint's column is its plant
 * coordinate (rt_plant_coord), -1 when it has none. */
int rt_musc_sim_column(void *user, const char *joint_name);

/* Build both legs.  A muscle crossing a joint that has no torque column is an
 * error (message names the muscle and joint).  Returns 0 or -1. */
int rt_musc_init(rt_musc *mu, const gm_model *m, const rt_musc_def *def,
                 rt_musc_column_fn column, void *user, char *err, size_t errlen);

/* Distribute one sample.  tau: the torque vector (N m, model sign convention),
 * indexed by column.  F: nmuscle forces (N) by gm_model muscle index, NaN for
 * a leg whose solve failed.  rate[leg]: Eq. 5.6 fatigue rate (NaN on
 * failure; 0 for a leg without muscles).  The fatigue integrals skip failed
 * samples (they are counted in leg[].st).  Returns the number of legs whose
 * solve failed (0, 1 or 2). */
int rt_musc_sample(rt_musc *mu, double t, const double *tau, double *F,
                   double rate[RT_MUSC_NLEG]);

/* A whole run at once: ns samples at times t[k] with torque vectors tau[k]
 * (indexed by column, as for rt_musc_sample).  The same forces, statistics
 * and fatigue integrals as rt_musc_sample called for k = 0..ns-1, to the
 * solver's tolerance; each leg's samples go through ms_solve_run (with the
 * Ipopt method one batched NLP, about 7 x faster than one solve per sample).
 * F (ns x nmuscle) and rate (ns x RT_MUSC_NLEG) may be NULL.  Returns the
 * number of failed leg solves, or -1 when out of memory (a leg's samples
 * are then not recorded). */
long rt_musc_run(rt_musc *mu, int ns, const double *t, const double *const *tau, double *F,
                 double *rate);

/* rt_musc_run over a simulation's samples (their times and torque vectors). */
struct rt_sim_result;
long rt_musc_run_sim(rt_musc *mu, const struct rt_sim_result *r, double *F, double *rate);

/* Restart the integrals and statistics (and the warm start) for a new run. */
void rt_musc_reset(rt_musc *mu);

/* Sums over both legs after a run. */
double rt_musc_fatigue(const rt_musc *mu);     /* Eq. 5.10 total (the objective) */
long rt_musc_failures(const rt_musc *mu);      /* samples not solved, both legs */
/* Per gm_model muscle: integral of sigma^p (share = 0) or the share that sums
 * to the total (share = 1); out has nmuscle entries. */
void rt_musc_breakdown(const rt_musc *mu, int share, double *out);

void rt_musc_free(rt_musc *mu);

#endif
