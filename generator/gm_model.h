/* gm_model.h — the in-memory form of one walker model file.
 *
 * One model file (models/<name>.yaml) describes a planar walker completely: its
 * bodies and joints (structure, which the generator turns into code), and all
 * numbers (masses, lengths, contact, controller, trajectory, muscle and
 * simulation parameters), which stay run-time parameters.
 *
 * Conventions (every consumer relies on them):
 *   - World frame: x forward (walking direction), y up, angles counter-clockwise
 *     positive seen from the walker's right side (z out of the page).
 *   - Each body has a frame whose origin is its joint to the parent (for the
 *     root: the point the root coordinates x, y locate).  With every angle zero
 *     the walker stands upright: body-frame x forward, y up.
 *   - Body absolute angle phi_b = phi_parent + q_joint (+ weld angle for welds).
 *   - Lengths in metres, masses in kg, inertias in kg m^2, angles in radians,
 *     unless a field comment says otherwise.
 *
 * This struct is plain data with no heap pointers: produced by gm_model_load(),
 * read (never written) by the generator, the runtime and the optimiser; copy it
 * with memcpy.  gm_model_free() exists for symmetry and does nothing.
 *
 * The file format, every key and its unit: docs/model-format.md.
 */
#ifndef GM_MODEL_H
#define GM_MODEL_H

#include <stddef.h>
#include <stdint.h>

#define GM_NAME_MAX 48   /* longest body/joint/muscle name, including NUL */
#define GM_MAX_BODIES 32
#define GM_MAX_CONTACTS 16
#define GM_MAX_MUSCLES 32
#define GM_MAX_JOINTS 32  /* joints that muscles may cross */
#define GM_MAX_FOURIER 8  /* harmonics per trajectory */
#define GM_MAX_TRAJ 16
#define GM_MAX_NESTING 64          /* [ and { levels in a model file */
#define GM_MAX_FILE (4L << 20)     /* bytes of a model file */

typedef enum gm_joint_type {
  GM_JOINT_ROOT = 0,  /* free planar root: coordinates x, y, pitch */
  GM_JOINT_DRIVEN,    /* revolute, actuated by a controller torque */
  GM_JOINT_PASSIVE,   /* revolute, torsional spring-damper, no actuator */
  GM_JOINT_WELD,      /* fixed at weld_angle; no coordinate */
  GM_JOINT_PIN,       /* root only: revolute joint to the world at joint_pos
                         (world frame); one coordinate, the body's absolute
                         angle.  Actuated when `actuated` is 1. */
  GM_JOINT_FIXED      /* root only: welded to the world at joint_pos (world
                         frame), absolute angle weld_angle; no coordinate */
} gm_joint_type;

typedef struct gm_body {
  char name[GM_NAME_MAX];       /* unique, e.g. "trunk", "r_thigh" */
  char joint_name[GM_NAME_MAX]; /* joint to the parent, e.g. "r_hip"; "root" */
  int parent;                   /* index into gm_model.bodies, -1 for the root */
  gm_joint_type joint;
  double mass;                  /* kg, > 0 */
  double izz;                   /* kg m^2 about the centre of mass, > 0 */
  double length;                /* m, > 0 (drawing, muscle geometry) */
  double com[2];                /* centre of mass in the body frame, m */
  double joint_pos[2];          /* joint position in the PARENT's frame, m */
  double weld_angle;            /* rad, relative angle held by a GM_JOINT_WELD */
  int weld_reaction;            /* 1: keep this welded body separate and emit the
                                   torque the weld carries (SACH ankle);
                                   0: lump it into its parent */
  double spring_k;              /* N m/rad, GM_JOINT_PASSIVE */
  double spring_c;              /* N m s/rad, GM_JOINT_PASSIVE */
  double spring_rest;           /* rad, GM_JOINT_PASSIVE rest angle */
  int side;                     /* 0 none, +1 right leg, -1 left leg */
  int line;                     /* model-file line where the body is defined */
  int actuated;                 /* 1: a controller torque acts on this joint's
                                   coordinate (every GM_JOINT_DRIVEN, and a
                                   GM_JOINT_PIN declared `driven: true`) */
} gm_body;
/* For the root (parent -1): GM_JOINT_ROOT has joint_pos = {0, 0} (the root
 * coordinates x, y locate the body-frame origin); GM_JOINT_PIN and
 * GM_JOINT_FIXED give the pivot in the WORLD frame. */

typedef struct gm_contact {
  char name[GM_NAME_MAX];       /* e.g. "r_heel" */
  int body;                     /* index into bodies */
  double pos[2];                /* in the body frame, m */
  int line;
} gm_contact;

typedef struct gm_muscle {
  char name[GM_NAME_MAX];       /* e.g. "r_soleus" */
  double pcsa;                  /* physiological cross-section, m^2 (> 0) */
  double fmax;                  /* N, maximum isometric force (0: none given) */
  int njoint;                   /* joints crossed */
  int joint_body[GM_MAX_JOINTS];/* child body index of each joint crossed */
  double arm[GM_MAX_JOINTS];    /* moment arm, m, signed: + force gives + torque
                                   on that joint's coordinate (model convention) */
  int side;                     /* +1 right, -1 left, 0 not a leg muscle */
  int line;
} gm_muscle;

/* Foot-floor contact law, thesis Eq. 4.1-4.2 (SI units). */
typedef struct gm_contact_law {
  double k;           /* N / m^e, spring coefficient */
  double e;           /* spring exponent */
  double cmax;        /* N s/m, maximum damping */
  double dmax;        /* m, penetration at full damping */
  double mu;          /* friction coefficient */
  double v_slip;      /* m/s, friction smoothing transition velocity */
  double floor_y;     /* m, floor height */
} gm_contact_law;

/* One joint trajectory, thesis Eq. 3.5: theta(t) = c0 + sum_k a_k sin(2 pi k t/T)
 * + b_k cos(2 pi k t/T), mapped to the model coordinate by q = sign*theta + offset.
 * T = gm_sim.period.  A leg joint's trajectory drives both legs: the right leg
 * at t, the left leg at t + left_phase*T (left_phase = 0.5 is thesis Eq. 3.6). */
typedef struct gm_trajectory {
  char joint[GM_NAME_MAX];      /* generic joint name: "hip", "knee", "ankle";
                                   or the exact name of a non-leg joint */
  int nharm;                    /* harmonics, <= GM_MAX_FOURIER */
  double c0;                    /* rad (thesis angle convention) */
  double a[GM_MAX_FOURIER];     /* rad, [nharm] */
  double b[GM_MAX_FOURIER];     /* rad, [nharm] */
  double sign;                  /* +1 or -1: thesis angle -> model coordinate */
  double offset;                /* rad, added after the sign */
  int nbody;                    /* 2 for a leg joint, 1 otherwise */
  int body[2];                  /* child body index of each joint driven:
                                   [0] right (or the only one), [1] left */
  int line;
} gm_trajectory;

/* Balance and joint controller, thesis Chapter 6 (units as stated per field).
 * Adding a scalar key: add a double (or int flag) field here and one row to the
 * `balance` field table in gm_model.c (key, offset, required, range); the
 * reader, the unknown-key suggestions and the range check follow from it. */
typedef struct gm_controller {
  int enabled;         /* 1: balance loops (thesis 6.3.1) on; 0: joint PD only
                          (also 0 when the file has no controller.balance) */
  double v_des;        /* m/s, desired trunk speed */
  double kp_vel;       /* rad per (m/s), Eq. 6.2 */
  double ki_vel;       /* rad per m, Eq. 6.2 */
  double kp_pitch;     /* s per rad, Eq. 6.3 */
  double ki_pitch;     /* 1 per rad (s/(s rad)), Eq. 6.3 */
  double theta1_nom;   /* rad, nominal pitch measure, Eq. 6.2 */
  /* Runtime keys (docs/model-notes.md; all optional, defaults = the thesis's
     controller without extensions). */
  double pitch_sign;   /* +1 / -1, sign convention of Eq. 6.3 (default 1) */
  double tofs_tau;     /* s, lag of t_ofs behind its command (default 0.05) */
  double tofs_max;     /* s, |t_ofs command| limit (default 0.5) */
  int hip_absolute;    /* 1: the hip trajectory is the thigh's absolute angle */
  int trunk_servo;     /* 1: the stance hip servoes the trunk pitch */
  double kp_trunk;     /* N m/rad */
  double kd_trunk;     /* N m s/rad */
  double pitch_des;    /* rad, trunk pitch target (CCW +: lean back) */
  double c_v;          /* rad per (m/s), swing-thigh placement on v_com - v_des */
  double c_d;          /* rad per m, placement on COM-ahead-of-stance-ankle - d_nom */
  double d_nom;        /* m */
  double k_lean;       /* rad per (m/s), trunk pitch target += k_lean (v_com - v_des) */
  double lean_max;     /* rad, limit of that term (default 0.3) */
  double k_clock;      /* 1/(m/s), legs' clock rate from the speed error (loops off) */
  double rate_max;     /* clock-rate deviation limit (default 0.25) */
  double blend;        /* fraction of the period for the stance-role handover */
  double stance_end;   /* pattern phase until which the trailing leg keeps the stance gains (default 0.5) */
  double swing_tau_max; /* N m, saturation (tanh) of the swing hip law (0: none) */
  double gain_scale;   /* factor on every controller.joints gain (default 1) */
  int contact_switch;  /* 1: stance role switches on the swing foot's contact and
                          the pattern's phase is re-synchronised there */
  double phase_hs;     /* pattern phase of a leg at its heel strike (contact_switch) */
  double resync_rate;  /* |d t_ofs/dt| limit of the re-synchronisation, (0, 0.3] */
  double handover;     /* s, stance-role handover after a contact switch (0: at once) */
  double min_swing;    /* fraction of the period a leg swings before its contact counts */
  double kp_stance[3]; /* N m/rad, stance-leg gains replacing kp x gain_scale (0: keep) */
  double kd_stance[3]; /* N m s/rad */
  double kp[GM_MAX_TRAJ];  /* N m/rad, [ntraj], same order as gm_model.traj */
  double kd[GM_MAX_TRAJ];  /* N m s/rad, [ntraj] */
} gm_controller;

/* At most this many output samples per run (t_end x out_rate, and the
   settling run's settle x GM_SETTLE_RATE; a sample is about 1.3 KB, so
   1.3 GB; at 100 Hz, 10 000 s of walking): the model reader refuses more, and
   so does rt_sim_run for a run's options. */
#define GM_MAX_SAMPLES 1e6
/* Hz, the samples the (unrecorded) settling run keeps (rt_sim_run) */
#define GM_SETTLE_RATE 10.0
/* A settling time a run can take: 0 (none), or long enough for the settling
 * run's two samples at GM_SETTLE_RATE. */
#define GM_SETTLE_OK(s) ((s) == 0.0 || (s) * GM_SETTLE_RATE >= 1.0)

typedef struct gm_sim {
  double t_end;        /* s */
  double rtol, atol;   /* stepper tolerances */
  double out_rate;     /* Hz, output samples */
  double period;       /* s, gait period (0 when the model has no trajectories) */
  double gravity;      /* m/s^2, > 0, acting along -y */
  double left_phase;   /* fraction of the period by which the left leg's
                          trajectories are shifted, [0, 1) */
  double settle;       /* s, >= 0: unrecorded settling run before the recorded
                          one, which starts on the walker's limit cycle (0: from
                          the pattern start); optional, default 0 */
} gm_sim;

typedef struct gm_model {
  char path[512];               /* file it was read from */
  char name[GM_NAME_MAX];       /* model name, e.g. "normal" (C identifier) */
  int name_line;                /* model-file line of name: */
  uint64_t file_hash;           /* FNV-1a 64 of the file bytes */
  int nbody;
  gm_body bodies[GM_MAX_BODIES];   /* parents before children */
  int ncontact;
  gm_contact contacts[GM_MAX_CONTACTS];
  int nmuscle;
  gm_muscle muscles[GM_MAX_MUSCLES];
  int ntraj;
  gm_trajectory traj[GM_MAX_TRAJ];
  gm_contact_law contact;       /* all zero when the model has no contacts */
  gm_controller ctrl;
  gm_sim sim;
} gm_model;

/* Load and validate a model file.  On success returns 0 and fills *m.  On any
 * error returns non-zero and writes one message "FILE:LINE: FIELD: what is
 * wrong" (no trailing newline) into err (size errlen). Never aborts. */
int gm_model_load(const char *path, gm_model *m, char *err, size_t errlen);

/* The same from a memory buffer; `path` is used only in messages. */
int gm_model_load_mem(const char *path, const char *buf, size_t len, gm_model *m,
                      char *err, size_t errlen);

/* A recorded run's samples end at its end: t_end x out_rate is a whole number
 * (within 1e-9 relative).  The reader checks the file's values with it, the
 * runtime a run's (rt_sim_grid_check). */
int gm_samples_whole(double t_end, double out_rate);

/* Where in a model file's text the values that `gait optimise` writes back
 * stand: byte offsets [start, end) of each scalar (start -1: not in the file)
 * and the sequence node of each coefficient list.  For a text that
 * gm_model_load_mem accepted as m; gm_model_spans reads it again, whatever
 * its layout (block or flow style, any indentation).  Returns 0, or -1 with a
 * message. */
typedef struct gm_span {
  long start, end;
} gm_span;
typedef struct gm_spans {
  gm_span c0[GM_MAX_TRAJ];                 /* trajectories.joints.J.c0 */
  gm_span a[GM_MAX_TRAJ][GM_MAX_FOURIER];  /* .a[i] */
  gm_span b[GM_MAX_TRAJ][GM_MAX_FOURIER];  /* .b[i] */
  gm_span a_list[GM_MAX_TRAJ], b_list[GM_MAX_TRAJ]; /* the whole a and b lists (a block
                                              list: from its first '-' to its last item) */
  int na[GM_MAX_TRAJ], nb[GM_MAX_TRAJ];    /* their lengths in the file */
  gm_span kp[GM_MAX_TRAJ], kd[GM_MAX_TRAJ]; /* controller.joints.J.kp, .kd */
  gm_span spring[GM_MAX_BODIES][3];        /* a leg body's passive joint: k, c, rest
                                              (indexed by the r_ body of the legs) */
  gm_span balance[5];                      /* kp_pitch, ki_pitch, kp_vel, ki_vel, enabled */
} gm_spans;
int gm_model_spans(const char *buf, size_t len, const gm_model *m, gm_spans *out, char *err,
                   size_t errlen);

/* Does nothing (the struct owns no heap memory); kept for symmetry. */
void gm_model_free(gm_model *m);

/* Index of the body / contact / muscle / trajectory with that name, or -1.
 * gm_model_joint looks up a body by its joint name ("r_knee"); gm_model_traj by
 * the trajectory's joint name ("knee"). */
int gm_model_body(const gm_model *m, const char *name);
int gm_model_joint(const gm_model *m, const char *joint_name);
int gm_model_contact(const gm_model *m, const char *name);
int gm_model_muscle(const gm_model *m, const char *name);
int gm_model_traj(const gm_model *m, const char *joint);

/* Number of generalised coordinates: 3 for a free root, 1 for a pin root,
 * 0 for a fixed root, plus 1 per driven or passive joint. */
int gm_model_ncoord(const gm_model *m);

/* "root", "driven", "passive", "weld", "pin", "fixed" (the file's spelling). */
const char *gm_joint_type_name(gm_joint_type t);

#endif
