/* gm_model.h — the in-memory form of one walker model file.
 *
 * One model file (models/*.yaml) describes a planar walker completely: its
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
 * This struct is plain data: produced by gm_model_load(), read (never written)
 * by the generator, the runtime and the optimiser; freed by gm_model_free().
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

typedef enum gm_joint_type {
  GM_JOINT_ROOT = 0,  /* free planar root: coordinates x, y, pitch */
  GM_JOINT_DRIVEN,    /* revolute, actuated by a controller torque */
  GM_JOINT_PASSIVE,   /* revolute, torsional spring-damper, no actuator */
  GM_JOINT_WELD       /* fixed at weld_angle; no coordinate */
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
} gm_body;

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
  int side;                     /* +1 right, -1 left */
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
 * + b_k cos(2 pi k t/T), mapped to the model coordinate by q = sign*theta + offset. */
typedef struct gm_trajectory {
  char joint[GM_NAME_MAX];      /* generic joint name: "hip", "knee", "ankle" */
  int nharm;                    /* harmonics, <= GM_MAX_FOURIER */
  double c0;
  double a[GM_MAX_FOURIER];
  double b[GM_MAX_FOURIER];
  double sign;                  /* +1 or -1: thesis angle -> model coordinate */
  double offset;                /* rad, added after the sign */
  int line;
} gm_trajectory;

/* Balance and joint controller, thesis Chapter 6 (units as stated per field). */
typedef struct gm_controller {
  double v_des;        /* m/s, desired trunk speed */
  double kp_vel;       /* rad per (m/s) */
  double ki_vel;       /* rad per m */
  double kp_pitch;     /* s per rad */
  double ki_pitch;     /* 1 per rad (s/(s rad)) */
  double theta1_nom;   /* rad, nominal pitch measure */
  double kp[GM_MAX_TRAJ];  /* N m/rad per generic joint, same order as trajectories */
  double kd[GM_MAX_TRAJ];  /* N m s/rad */
  int enabled;         /* 0: joint PD only, balance loops off */
  /* Room for the extensions the runtime issue introduces; unknown keys in the
     model file are still an error. */
  double extra[16];
  char extra_name[16][GM_NAME_MAX];
  int nextra;
} gm_controller;

typedef struct gm_sim {
  double t_end;        /* s */
  double rtol, atol;   /* stepper tolerances */
  double out_rate;     /* Hz, output samples */
  double period;       /* s, gait period */
  double gravity;      /* m/s^2, > 0, acting along -y */
} gm_sim;

typedef struct gm_model {
  char path[512];               /* file it was read from */
  char name[GM_NAME_MAX];       /* model name, e.g. "normal" (C identifier) */
  uint64_t file_hash;           /* FNV-1a 64 of the file bytes */
  int nbody;
  gm_body bodies[GM_MAX_BODIES];   /* parents before children */
  int ncontact;
  gm_contact contacts[GM_MAX_CONTACTS];
  int nmuscle;
  gm_muscle muscles[GM_MAX_MUSCLES];
  int ntraj;
  gm_trajectory traj[GM_MAX_TRAJ];
  gm_contact_law contact;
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

/* Index of the body / contact / muscle with that name, or -1. */
int gm_model_body(const gm_model *m, const char *name);

#endif
