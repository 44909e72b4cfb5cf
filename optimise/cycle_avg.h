/* cycle_avg.h — gait-cycle averaging of time series (thesis 7.1.1).
 *
 * A stride runs from one right heel contact to the next.  Two definitions of
 * "heel contact" are supported:
 *   - events:   the simulated heel strikes (rt_sim_result.hs[0]), the usual
 *               definition in gait analysis;
 *   - pattern:  the EXPECTED heel contacts of the original kinematics, the
 *               thesis's choice for every figure of Chapter 7 (7.1.1): the
 *               instants at which the right leg's pattern phase
 *               (t + t_ofs(t)) / period crosses an integer (t_ofs is the
 *               controller's clock offset, rt_ctrl.h).  Then t = 0 % is the
 *               expected contact and the real contact may fall earlier or
 *               later, which the GRF plots show.
 * Strides that start before t_skip (the transient) are dropped.  Each stride
 * is resampled linearly to CYCLE_NPT points at 0, 1, ..., 100 % and the mean
 * and sample standard deviation (n - 1; 0 for one stride) taken per point.
 *
 * Pure functions; no allocation, no globals.
 */
#ifndef CYCLE_AVG_H
#define CYCLE_AVG_H

#define CYCLE_NPT 101      /* points per cycle: 0..100 % */
#define CYCLE_MAXSTRIDE 256

typedef enum cycle_def { CYCLE_EVENTS = 0, CYCLE_PATTERN = 1 } cycle_def;

/* Stride boundaries from heel-strike times hs[nhs] (s, increasing): the
 * strikes at or after t_skip, at most max.  Returns their number. */
int cycle_bounds_events(int nhs, const double *hs, double t_skip, double *bounds, int max);

/* Stride boundaries from the pattern clock: times where
 * (t + t_ofs) / period + phase_shift crosses an integer (linear interpolation
 * between samples), at or after t_skip.  n samples of t (s, increasing) and
 * t_ofs (s; NULL = 0).  phase_shift 0 for the right leg, -left_phase for the
 * left.  Returns the number of boundaries (<= max). */
int cycle_bounds_pattern(int n, const double *t, const double *t_ofs, double period,
                         double phase_shift, double t_skip, double *bounds, int max);

/* When a foot's contact begins and ends relative to the pattern clock (thesis
 * 7.1.1: "heel contact may occur earlier or later"): the rising and falling
 * crossings of fy[n] (N, vertical force on the foot) through thr (N, linear
 * interpolation between samples), for contacts that begin at or after t_skip,
 * end inside the samples and last at least a tenth of the period (a brief
 * touch in swing is not a stance).  Each crossing's pattern phase
 * (t + t_ofs) / period + phase_shift, as % of the cycle in [0, 100), is
 * averaged on the circle (so 99 % and 1 % average to 0 %).  Returns the number
 * of contacts averaged (0: *hc_pct = *to_pct = NaN). */
int cycle_contact_timing(int n, const double *t, const double *t_ofs, const double *fy,
                         double thr, double period, double phase_shift, double t_skip,
                         double *hc_pct, double *to_pct);

/* Mean and SD over strides. */
typedef struct cycle_stat {
  int nstride;               /* strides averaged (nbound - 1, minus any not covered) */
  double pct[CYCLE_NPT];     /* % gait cycle, 0..100 */
  double mean[CYCLE_NPT];    /* unit of y */
  double sd[CYCLE_NPT];      /* unit of y, sample SD (0 when nstride == 1) */
} cycle_stat;

/* Average y (n samples at t) over the strides [bounds[k], bounds[k+1]].
 * Strides not fully covered by the samples are skipped; so are strides with a
 * non-finite value.  Returns nstride (0: nothing averaged, mean/sd = NaN). */
int cycle_average(int n, const double *t, const double *y, int nbound, const double *bounds,
                  cycle_stat *out);

/* Linear interpolation of y(t) at tq (t increasing; clamps at the ends).
 * *hint: index to start the search from (may be NULL). */
double cycle_interp(int n, const double *t, const double *y, double tq, int *hint);

#endif
