/* rt_verdict.h — "does it walk?": the checks applied to a finished run.
 *
 * Walking, defined (the shipped walkers' numbers against it: docs/model-notes.md,
 * "Status"):
 *   no fall for the whole run (t_end >= 10 s for the shipped walkers);
 *   at least 16 heel strikes, alternating left/right;
 *   stance fraction per foot in [0.55, 0.72] (complete strides, last 7 s);
 *   mean trunk speed in [v_lo, v_hi] over the last 7 s
 *     (normal: 1.2 +- 0.15 m/s; prosthetic walkers: 0.8 .. 1.35 m/s);
 *   the legs' clock rate 1 + d t_ofs/dt averaged per stride in [0.7, 1.3];
 *   peak vertical force per foot <= 1.6 body weights;
 *   peak |joint torque| per joint <= 3 x Winter's peak, scaled by mass
 *     (Winter 2009 App. A, 56.7 kg: ankle 89.8, knee 37.8, hip 54.4 N m).
 * A run shorter than 10 s: rt_verdict_limits_for.
 */
#ifndef RT_VERDICT_H
#define RT_VERDICT_H

#include "rt_sim_run.h"

#define RT_VERDICT_NCHECK 8

typedef struct rt_verdict_limits {
  double v_lo, v_hi;         /* m/s */
  int min_heel_strikes;      /* 16 */
  double stance_lo, stance_hi;
  double rate_lo, rate_hi;
  double grf_max_bw;
  double torque_factor;
  double window;             /* s, trailing window for speed / stance */
} rt_verdict_limits;

typedef struct rt_verdict_check {
  const char *name;
  int pass;
  double value, lo, hi;      /* the measured value and its allowed range */
  char detail[160];
} rt_verdict_check;

typedef struct rt_verdict {
  int walks;                       /* every check passed */
  int ncheck;
  rt_verdict_check c[RT_VERDICT_NCHECK];
  double distance;                 /* m, trunk COM travel */
  double mean_speed;               /* m/s, last `window` seconds */
  double stance_frac[2];           /* right, left */
  double grf_peak_bw[2];
  double rate_min, rate_max;       /* per-stride clock rates */
} rt_verdict;

/* Winter's peak moments (N m) for 56.7 kg, hip, knee, ankle. */
extern const double rt_verdict_winter_peak[3];
#define RT_VERDICT_WINTER_MASS 56.7

rt_verdict_limits rt_verdict_limits_normal(void);
rt_verdict_limits rt_verdict_limits_prosthetic(void);

/* The limits for a run of t_end seconds: the 10 s limits above (the
 * prosthetic walkers' speed range when prosthetic), with the heel-strike
 * count scaled by t_end / 10 s (rounded up, at least 2) for a shorter run.
 * The speed and stance window stays the trailing 7 s: a shorter run is judged
 * whole.  What gait simulate, gait study and the optimiser's objective judge a
 * run of that length by. */
rt_verdict_limits rt_verdict_limits_for(int prosthetic, double t_end);

/* Whether m is judged as a prosthetic walker (the relaxed speed range): a leg
 * body on a passive (flexible ankle) or welded (SACH) joint. */
int rt_verdict_prosthetic(const gm_model *m);

void rt_verdict_eval(const rt_sim_result *r, const rt_verdict_limits *L, rt_verdict *v);

#endif
