/* study.h — the study of thesis Chapter 7 (`gait study`): each walker is
 * simulated, its joint torques distributed over its muscles, and everything
 * the study reports (cycle-averaged figures, Tables 7.1 and 7.2, the Chapter 2
 * mechanical-energy table, .mot/CSV exports, report.html) is produced from the
 * in-memory result.  docs/study.md describes every output.
 *
 * A study_walker holds one walker's run; it owns its arrays (study_walker_free).
 * Gait labels: every result says whether it is the "initial gait" (the
 * model's trajectories, as shipped) or the "optimised gait" (coefficients
 * returned by an optimisation hook); nothing unoptimised is ever called
 * optimised.
 */
#ifndef STUDY_H
#define STUDY_H

#include <stddef.h>
#include <stdio.h>

#include "gm_model.h"
#include "rt_sim.h"

#define STUDY_MAXMUS 16      /* muscle groups per leg */
#define STUDY_MAXBODY 16
#define STUDY_MAXSEG 32      /* stick-figure line segments */
#define STUDY_MAXJ 24        /* joints in the joint-power sum */
#define STUDY_NCOEF_JOINT 11 /* c0, a1..a5, b1..b5 */
#define STUDY_MAXCOEF 33     /* 3 joints x 11 (thesis: 33 Fourier coefficients) */
#define STUDY_MAXHIST 65536 /* evaluations in a walker's history figure */

/* Options (d = study_default_opts(); set fields). */
typedef struct study_opts {
  double t_end;        /* s, simulated time (thesis 7.4: about 10 s) */
  double t_skip;       /* s, transient left out of every average and the Chapter 2 table */
  double phase0;       /* initial pattern phase of the right leg */
  int cycle_def;       /* CYCLE_PATTERN (thesis 7.1.1, default) or CYCLE_EVENTS */
  double snap_dt;      /* s, stick-figure snapshot spacing (Fig. 7.2: 0.1 s) */
  int nsnap;           /* snapshots (Fig. 7.2: 15) */
  const char *plant;   /* "generated" / "numeric" / NULL */
} study_opts;

study_opts study_default_opts(void);
/* --quick: short runs for tests (4 s, skip 0.7 s). */
study_opts study_quick_opts(void);

/* Outcome of the optimisation hook. */
typedef struct study_opt_out {
  int ran;                        /* 1: coef holds optimised coefficients */
  int ncoef;                      /* 11 per trajectory present (hip, knee, ankle order) */
  double coef[STUDY_MAXCOEF];     /* rad: per joint c0, a1..a5, b1..b5 (rt_traj layout of
                                     sm->ctrl.traj, thesis Eq. 3.5) */
  int nhist;                      /* objective history, one entry per evaluation */
  double hist_obj[STUDY_MAXHIST]; /* Phi (fatigue / m) of evaluation k */
  long hist_eval[STUDY_MAXHIST];  /* evaluation number */
  long hist_poll[STUDY_MAXHIST];  /* poll number */
  int have_spring;                /* 1: spring holds a passive ankle's optimised values */
  double spring[3];               /* k (N m/rad), c (N m s/rad), rest (rad), both legs */
  double obj0, obj1;              /* objective at start / at the optimum */
  int converged;                  /* 1: the search ran to delta_min (not stopped by its
                                     budget) */
  int restarts_max;               /* opt_settings.restarts of the search */
  long restarts;                  /* restarts it did (a search that did fewer than
                                     restarts_max ended by a cycle without a move) */
  char message[256];              /* what happened, for the report */
} study_opt_out;

/* The optimisation hook: given a walker's model and its simulation model
 * (the model file's values), run the pattern search over the trajectory
 * coefficients and fill out.  Returns 0 when it ran, 1 when no optimisation
 * is available (out->ran = 0, out->message says why), -1 on failure, -2 when
 * the search was interrupted (a signal; out->message says where it stopped),
 * -3 when it could not write a file (its checkpoint). */
typedef int (*study_optimise_fn)(const gm_model *m, const rt_sim_model *sm,
                                 const study_opts *o, void *user, study_opt_out *out);

/* The hook of a study without optimisation (gait study --no-optimise, the
 * default with --quick): reports "optimisation not run: the initial gait
 * (--no-optimise, ...)". */
int study_optimise_unavailable(const gm_model *m, const rt_sim_model *sm,
                               const study_opts *o, void *user, study_opt_out *out);

/* Coefficients of sm's trajectories in the hook's layout; returns ncoef. */
int study_coef_get(const rt_sim_model *sm, double *coef);
/* Write them back (ncoef must match study_coef_get's). Returns 0 or -1. */
int study_coef_set(rt_sim_model *sm, const double *coef, int ncoef);

/* One walker's run: everything the outputs need, per output sample. */
typedef struct study_walker {
  char name[GM_NAME_MAX];     /* model name: normal, flexible_ankle, sach */
  char gait[32];              /* "initial gait" or "optimised gait" */
  int optimised;
  char sim_status[64];        /* rt_sim_status_str */
  char sim_message[256];
  int walks;                  /* walking verdict (rt_verdict) */
  double stance_frac[2];      /* right, left foot: stance time / stride (rt_verdict; NaN
                                 when no complete stride) */
  double mass, body_weight;   /* kg, N */
  double period, left_phase;  /* s, fraction */
  double t_skip;              /* s */
  int ankle_kind;             /* 0 driven, 1 passive (spring-damper), 2 welded */
  int n;                      /* samples */
  double *t, *t_ofs;          /* [n] s */
  double *ang[2][3];          /* [side: 0 right, 1 left][hip, knee, ankle] deg, Winter's
                                 convention: hip + flexion, knee + flexion, ankle + dorsiflexion */
  double *trq[2][3];          /* N m, extensor-positive: hip extensor, knee extensor,
                                 ankle plantarflexor (Winter's added columns) */
  double *grf[2][2];          /* N, ground force on [foot][x forward, y up] */
  double *root[3];            /* root (hip centre) x m, y m, trunk pitch rad (CCW +) */
  double *qmodel[2][3];       /* rad, model coordinates of [side][joint] (held: weld angle) */
  /* muscles (both legs, same groups) */
  int nmus;
  char mus[STUDY_MAXMUS][GM_NAME_MAX]; /* group names without the r_/l_ prefix */
  double *force[2][STUDY_MAXMUS];      /* N [side][muscle] */
  double *frate[2];                    /* fatigue rate per leg (Eq. 5.6, MPa), [n] */
  int muscles_ok;                      /* 1: every sample solved */
  long muscle_bad;                     /* samples not solved */
  char muscle_msg[256];
  double fatigue_total;                /* Eq. 5.10 over the whole run, both legs (MPa s) */
  double fatigue_group[STUDY_MAXMUS];  /* per group, both legs: shares summing to the total */
  double fatigue_group_sigp[STUDY_MAXMUS]; /* per group: integral of sigma^3 (sum form) */
  double distance;                     /* m, trunk COM, whole run */
  /* events */
  int nhs[2];
  double *hs[2];                       /* heel strikes, s: every one of the run */
  /* segments (energy estimates, stick figure) */
  int nbody;
  double bmass[STUDY_MAXBODY], bizz[STUDY_MAXBODY]; /* kg, kg m^2 */
  double *bcom, *bvcom, *bomega;       /* [n][nbody][2] m, m/s; [n][nbody] rad/s */
  int nseg;
  int seg_side[STUDY_MAXSEG];          /* 0 trunk, 1 right, -1 left */
  double *seg;                         /* [n][nseg][4] x0 y0 x1 y1, m */
  int nj;                              /* joints in Eq. 2.16 */
  int jpassive[STUDY_MAXJ];            /* 1: a passive (spring-damper) coordinate */
  double *jtau, *jqd;                  /* [n][nj] N m, rad/s (model convention) */
  /* optimisation */
  study_opt_out *opt;                  /* NULL or the hook's answer */
} study_walker;

/* Allocate the per-sample arrays for n samples (fields zeroed). */
int study_walker_alloc(study_walker *w, int n, int nbody, int nseg, int nj, int nmus);
void study_walker_free(study_walker *w);

/* Simulate model file `path`, distribute torques over muscles and fill w.
 * coef (NULL: the model's trajectories) replaces the trajectory coefficients
 * (then w is labelled "optimised gait").  Returns 0, or -1 with a message in
 * err (bad model file; a walker that falls is a result, not an error). */
int study_walker_run(const char *path, const study_opts *o, const double *coef, int ncoef,
                     study_walker *w, char *err, size_t errlen);

/* Same from a loaded model and a ready simulation model. */
int study_walker_run_sm(const gm_model *m, const rt_sim_model *sm, const study_opts *o,
                        int optimised, study_walker *w, char *err, size_t errlen);

/* Whether data_dir (NULL: "data") holds the reference data the figures draw
 * (Winter's joint angles and ground reaction forces, and his joint moments,
 * with their columns): 0, or -1 with the file and what is wrong in err. */
int study_data_check(const char *data_dir, char *err, size_t errlen);

/* Everything the study writes, for nw walkers, into dir (created). Returns
 * the number of outputs that could not be written (0: all). log receives one
 * line per file written or skipped (may be NULL). */
int study_write_all(const char *dir, study_walker *const *w, int nw, const study_opts *o,
                    const char *data_dir, FILE *log);

/* Run one model file for the study: load it, build the simulation, call the
 * optimisation hook (NULL: study_optimise_unavailable, no optimisation)
 * and simulate the optimised coefficients when it ran, else the initial gait.
 * w->opt receives the hook's answer.  Returns 0, -1 (message in err), -2
 * when the hook was interrupted (err says where), or -3 when the hook could
 * not write a file (its checkpoint: a full disk, say). */
int study_run_model(const char *path, const study_opts *o, study_optimise_fn hook, void *user,
                    study_walker *w, char *err, size_t errlen);

/* The same for a model already read (its messages name m->path). */
int study_run_loaded(const gm_model *m, const study_opts *o, study_optimise_fn hook, void *user,
                     study_walker *w, char *err, size_t errlen);

#endif
