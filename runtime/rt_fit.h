/* rt_fit.h — least-squares fit of Fourier joint trajectories (thesis Eq. A.1)
 * to measured joint angles, and the reader for Winter's (2009) Appendix A
 * stride table (data/winter2009_appendixA_joint_angles_grf.csv).
 *
 * The fit is linear in the coefficients, so it is solved directly by a
 * Householder QR of the n x (2 nh + 1) design matrix (columns: 1, sin(k w t),
 * cos(k w t) for k = 1..nh) — the same minimiser lsqcurvefit converges to.
 * See docs/trajectories.md for the conventions and the findings.
 */
#ifndef RT_FIT_H
#define RT_FIT_H

#include <stddef.h>

#include "rt_traj.h"

/* Status codes. */
#define RT_FIT_OK 0
#define RT_FIT_EARG -1   /* bad arguments (n too small for the unknowns, nh range) */
#define RT_FIT_ERANK -2  /* design matrix numerically rank-deficient */
#define RT_FIT_ENOMEM -3
#define RT_FIT_EINPUT -4 /* bad input file (message in err) */

/* Fit theta(t) = c0 + sum_k a_k sin(2 pi k t/period) + b_k cos(2 pi k t/period),
 * k = 1..nh, to samples (t[i] s, y[i] rad), i < n, in the least-squares sense.
 * Needs n >= 2 nh + 1.  On success fills *out (sign +1, offset 0) and, when
 * rms is not NULL, *rms = sqrt(mean residual^2) in the units of y.  Allocates
 * its workspace per call (a fit is not a step-loop operation). */
int rt_fit_fourier(int n, const double *t, const double *y, double period, int nh,
                   rt_traj *out, double *rms);

/* Winter's Appendix A table as read from the CSV file: '#' lines are
 * comments, the first other line is the header, columns are found by name.
 * Required: frame, time_s, hip_deg, knee_deg, ankle_deg.  Optional (NULL when
 * the column is absent): thigh_seg_deg, hat_seg_deg. */
typedef struct rt_fit_data {
  char path[512];
  int header_line;        /* 1-based line of the header */
  int n;                  /* data rows */
  double *frame;          /* frame number (integral) */
  double *time_s;         /* s */
  double *hip_deg;        /* deg, Winter: + = flexion (thigh relative to HAT) */
  double *knee_deg;       /* deg, + = flexion */
  double *ankle_deg;      /* deg, + = dorsiflexion */
  double *thigh_seg_deg;  /* deg, thigh segment absolute angle CCW from +x */
  double *hat_seg_deg;    /* deg, HAT segment absolute angle CCW from +x */
} rt_fit_data;

/* Read the table.  Returns RT_FIT_OK, or RT_FIT_EINPUT / RT_FIT_ENOMEM with
 * one message "FILE:LINE:COLUMN: what is wrong" in err (size errlen).
 * On error *d holds nothing to free (rt_fit_data_free is still safe). */
int rt_fit_read_csv(const char *path, rt_fit_data *d, char *err, size_t errlen);
void rt_fit_data_free(rt_fit_data *d);

/* Which joint angles the fit targets. */
typedef enum rt_fit_jointdef {
  RT_FIT_THESIS = 0,   /* thesis Table A.2: Winter's angles, hip negated
                          (thesis hip + = extension), knee, ankle as Winter */
  RT_FIT_WINTER,       /* Winter's signs unchanged (hip + = flexion) */
  RT_FIT_THIGH_ABS     /* hip := -(thigh_seg_deg - 90): the thigh's absolute
                          angle from the downward vertical for an upright
                          trunk, thesis sign (+ = extension); knee, ankle as
                          RT_FIT_THESIS */
} rt_fit_jointdef;

/* Which samples form the stride and what time each one gets. */
typedef enum rt_fit_timebase {
  RT_FIT_TIME_COLUMN = 0, /* t = time_s - time_s(frame_first) */
  RT_FIT_TIME_RATE,       /* t = (frame - frame_first) / rate_hz */
  RT_FIT_TIME_PERIOD      /* t = (frame - frame_first) * period / (frames per stride) */
} rt_fit_timebase;

typedef struct rt_fit_stride {
  int frame_first;        /* first frame of the stride (right heel contact): 28 */
  int frame_last;         /* last frame used, inclusive: 97 (the next heel contact) */
  int frames_per_stride;  /* frame intervals per period, 69 (RT_FIT_TIME_PERIOD) */
  double period;          /* s, 0.987 */
  double rate_hz;         /* 69.9 (RT_FIT_TIME_RATE) */
  rt_fit_timebase timebase;
} rt_fit_stride;

/* The defaults that reproduce Table A.2 (see docs/trajectories.md). */
rt_fit_stride rt_fit_stride_default(void);

/* Fit hip, knee, ankle (out[0..2], rms[0..2] in rad) for one stride.
 * Returns RT_FIT_OK or an error status with a message in err. */
int rt_fit_table(const rt_fit_data *d, const rt_fit_stride *s, rt_fit_jointdef def,
                 int nh, rt_traj out[3], double rms[3], int *nsamples, char *err,
                 size_t errlen);

/* Table A.2 as printed in the thesis (5 harmonics), for comparison:
 * [joint][coef], joint 0 hip, 1 knee, 2 ankle; coef 0 = C0, then A1, B1, ..., A5, B5. */
extern const double rt_fit_table_a2[3][11];

/* ---- inverse kinematics from Winter's raw markers (joint-def ik) --------- */

/* Winter's Table A.1 marker coordinates (data/raw/WinterTableA1_BMClab.txt):
 * whitespace-separated, lines starting with a non-digit are headers; columns
 * FRAME, TIME (s), then X, Y (cm) of the right-side markers in this order. */
enum {
  RT_FIT_MK_RIB = 0, RT_FIT_MK_HIP, RT_FIT_MK_KNEE, RT_FIT_MK_FIBULA, RT_FIT_MK_ANKLE,
  RT_FIT_MK_HEEL, RT_FIT_MK_MT5, RT_FIT_MK_TOE, RT_FIT_NMK
};

typedef struct rt_fit_markers {
  char path[512];
  int n;                          /* data rows */
  double *frame;                  /* frame number (integral) */
  double *time_s;                 /* s */
  double *x[RT_FIT_NMK];          /* cm, forward (walking in +x) */
  double *y[RT_FIT_NMK];          /* cm, up */
} rt_fit_markers;

int rt_fit_read_markers(const char *path, rt_fit_markers *m, char *err, size_t errlen);
void rt_fit_markers_free(rt_fit_markers *m);

/* Our leg's geometry, model frames (generator/gm_model.h), m. */
typedef struct rt_fit_leg {
  double knee[2];   /* knee joint in the thigh frame: (0, -0.440) */
  double ankle[2];  /* ankle joint in the shank frame: (0, -0.376) */
  double heel[2];   /* heel contact point in the foot frame */
  double toe[2];    /* toe contact point in the foot frame */
} rt_fit_leg;

/* models/normal.yaml's leg (the three shipped model files agree). */
rt_fit_leg rt_fit_leg_default(void);

/* One stride of inverse kinematics.  Winter's markers are scaled by
 * scale = (our hip-to-ankle length at full extension, |knee + ankle|) /
 * (Winter's hip-marker-to-ankle-marker distance at its longest over the
 * stride's frames); per frame, hip = scaled hip marker, ankle = scaled ankle
 * marker, a two-link IK with our thigh and shank (knee in front of the
 * hip-ankle line) gives the thigh's absolute angle and the knee; the foot's
 * absolute angle is the heel-toe marker line's angle minus the heel-toe contact
 * line's angle in our foot frame.  Angles in MODEL coordinates, rad:
 * thigh + = forward (hip flexion for the upright trunk), knee + = extension,
 * ankle + = dorsiflexion.  Arrays are n long, owned by the struct. */
typedef struct rt_fit_ik {
  int n;
  double scale;          /* m per cm of Winter's markers (includes the cm -> m) */
  double winter_len_cm;  /* Winter's longest hip-ankle marker distance */
  int frame_longest;     /* its frame */
  double *t;             /* s from the first frame (stride timebase) */
  double *thigh, *knee, *ankle, *foot; /* model coordinates; foot = absolute */
  double *d_target;      /* scaled hip-ankle marker distance, m */
  double *d_ik;          /* |ankle - hip| of the IK's chain, m */
  double *hip_x, *hip_y; /* scaled hip point, m */
  int nclamped;          /* frames whose scaled distance exceeded the leg (none
                            for frames inside the stride: the scale is set by the
                            longest) */
} rt_fit_ik;

/* How the thigh and knee are found (the foot is the same in both). */
typedef enum rt_fit_ikmode {
  RT_FIT_IK_DISTANCE = 0, /* two-link IK on the scaled hip-ankle marker distance:
                             the chain reproduces the scaled hip and ankle points */
  RT_FIT_IK_DIRECTION     /* knee = the angle between Winter's thigh (hip->knee)
                             and shank (knee->ankle) marker lines; thigh turned
                             so that our hip->ankle line points along Winter's
                             hip->ankle marker line (the distance follows from
                             our segment lengths) */
} rt_fit_ikmode;

int rt_fit_ik_solve(const rt_fit_markers *m, const rt_fit_stride *s, const rt_fit_leg *leg,
                    rt_fit_ikmode mode, rt_fit_ik *ik, char *err, size_t errlen);
void rt_fit_ik_free(rt_fit_ik *ik);

/* rt_fit_ik_solve, then Eq. A.1 fitted to the IK angles in the THESIS
 * convention used by the model files' trajectories (hip + = extension =
 * -thigh, knee + = flexion = -knee, ankle + = dorsiflexion), as rt_fit_table.
 * ik may be NULL (not returned). */
int rt_fit_ik_table(const rt_fit_markers *m, const rt_fit_stride *s, const rt_fit_leg *leg,
                    rt_fit_ikmode mode, int nh, rt_traj out[3], double rms[3], int *nsamples, rt_fit_ik *ik,
                    char *err, size_t errlen);

/* ---- contact-consistent refit -------------------------------------------- */

/* Gait events (fractions of the stride, right heel contact at 0; the left leg
 * half a period later) that the kinematic walk of the pattern must show:
 * trunk upright, lowest foot point on the floor. */
typedef struct rt_fit_events {
  double tol;        /* opposite toe-off: double support is [0, tol] (Winter 0.109) */
  double flat;       /* stance foot flat from here ... (Winter ~0.08) */
  double heel_off;   /* ... to heel-off; then rolling on the toe to 0.5 + tol */
  double clearance;  /* m, swing foot above the floor in mid-swing */
  double w_contact;  /* weight of a contact residual per m against 1 per rad of angle */
} rt_fit_events;

rt_fit_events rt_fit_events_default(void);

/* Refit three 5-harmonic (any nh) patterns, thesis convention (out[0] hip =
 * -thigh absolute, out[1] knee flexion, out[2] ankle dorsiflexion), starting
 * from in[]: Levenberg-Marquardt on the coefficients, minimising the angle
 * residuals against the samples (t[i], yref[j][i]) plus w_contact times the
 * kinematic-walk residuals on a 100-point grid of phases in [0, 0.5):
 *   double support [0, tol]: leading heel and trailing toe at one height and
 *     a constant distance apart (neither slides);
 *   flat [flat, heel_off]: stance heel and toe at one height;
 *   every other foot point at or above the support (floor); the swing foot's
 *     lowest point >= clearance above it from tol + 0.05 to 0.45.
 * Fills stats[0] = angle RMS (rad, all joints), stats[1] = largest contact
 * residual (m) (NULL allowed). */
int rt_fit_consistent(const rt_fit_leg *leg, const rt_fit_events *ev, int n, const double *t,
                      const double *const yref[3], const rt_traj in[3], rt_traj out[3],
                      double stats[2]);

#endif
