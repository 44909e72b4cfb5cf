/* rt_plant.h — the mechanical plant as the simulation sees it.
 *
 * A plant is a planar multibody model with nq free generalised coordinates
 * q = (x, y, pitch of the root, one angle per driven or passive joint) and a
 * few "held" coordinates (welds that report their reaction torque, e.g. the
 * SACH ankle), which are not free: they stay at their weld angle.
 *
 * Two implementations sit behind this interface:
 *   - "numeric" (rt_crba.c): forward kinematics and a Jacobian-based
 *     composite-inertia M(q) and velocity-product/gravity bias, evaluated
 *     directly from the gm_model numbers; an oracle and a fallback.
 *   - "generated" (rt_plant_gen.c): the closed-form code emitted by the
 *     generator (gen_desc.h), when a generated model of that name exists.
 *
 * Conventions are those of gm_model.h: x forward, y up, angles CCW positive,
 * body frame origin at its joint, phi_b = phi_parent + q_b.
 *
 * Equation of motion (free coordinates):
 *     M(q) qdd + bias(q, qd) = tau + sum_c Jc(q)^T f_c
 * where bias includes gravity and velocity-product terms, tau the generalised
 * joint torques (zero on the root rows), f_c the force on contact point c.
 *
 * The model struct is read-only after rt_plant_init; all results go into the
 * caller's rt_plant_out (no allocation in eval).
 */
#ifndef RT_PLANT_H
#define RT_PLANT_H

#include "gm_model.h"

#define RT_PLANT_MAXQ 24   /* free + held coordinates */
#define RT_PLANT_MAXB 16   /* effective (non-lumped) bodies */
#define RT_PLANT_MAXC GM_MAX_CONTACTS

typedef enum rt_coord_kind {
  RT_COORD_ROOT_X = 0,
  RT_COORD_ROOT_Y,
  RT_COORD_ROOT_PITCH,
  RT_COORD_DRIVEN,
  RT_COORD_PASSIVE,
  RT_COORD_HELD     /* weld with reaction: not free */
} rt_coord_kind;

/* Results of one evaluation at (q, qd). Shapes in comments; n = nq (free). */
typedef struct rt_plant_out {
  double M[RT_PLANT_MAXQ * RT_PLANT_MAXQ]; /* n x n, row-major, kg, kg m, kg m^2; exactly
                                              symmetric (both plants write M[i][j] and
                                              M[j][i] from one value; rt_sim_residual
                                              relies on it) */
  double bias[RT_PLANT_MAXQ];              /* n, N or N m */
  double cpos[RT_PLANT_MAXC][2];           /* contact point positions, m */
  double cvel[RT_PLANT_MAXC][2];           /* velocities, m/s */
  /* d(vel)/d(qd): 2 rows of n per point, row 2 c + a (a = 0: x, 1: y) at
     cJ + (2 c + a) n (RT_PLANT_CJ), the generated code's own layout, so the
     generated plant writes it in place */
  double cJ[RT_PLANT_MAXC * 2 * RT_PLANT_MAXQ];
  double com[2], comv[2];                  /* whole-body COM position m, velocity m/s */
  double trunk_com[2], trunk_comv[2];      /* root body COM, m, m/s */
  double phi[RT_PLANT_MAXB];               /* absolute angle of each effective body, rad */
  double omega[RT_PLANT_MAXB];             /* rad/s */
  double body_com[RT_PLANT_MAXB][2];       /* m */
  double ke, pe;                           /* kinetic, potential (g y) energy, J */
  /* Held coordinates: the generalised reaction torque on each is
     held_M[h] . qdd + held_bias[h] - tau_h - sum Jc_h^T f  (see rt_plant_weld_torque) */
  double held_M[4][RT_PLANT_MAXQ];         /* row of the full M for held coord h, n */
  double held_bias[4];
  double held_cJ[RT_PLANT_MAXC][2][4];     /* contact Jacobian columns of held coords */
  /* Generated plant only (has_dvel = 1): d(cvel)/dq per point, 2 x n, and the
     state the evaluation was made at (for the weld torque). */
  int has_dvel;
  double cD[RT_PLANT_MAXC * 2 * RT_PLANT_MAXQ]; /* rows like cJ (RT_PLANT_CD) */
  double q[RT_PLANT_MAXQ], qd[RT_PLANT_MAXQ];
} rt_plant_out;

/* row a (0: x, 1: y) of contact point c's cJ / cD, n = nq */
#define RT_PLANT_CJ(o, n, c, a) ((o)->cJ + (size_t)(2 * (c) + (a)) * (size_t)(n))
#define RT_PLANT_CD(o, n, c, a) ((o)->cD + (size_t)(2 * (c) + (a)) * (size_t)(n))

#define RT_PLANT_MAXP 256  /* generated plant: parameter vector length */

/* Generated plant: the descriptor and its index maps onto this plant's
   numbering (coordinates agree; contacts, bodies and welds are mapped). */
typedef struct rt_plant_genmap {
  const void *desc;                /* const gen_desc * */
  int np;
  double p[RT_PLANT_MAXP];         /* parameters filled from the model */
  int contact[RT_PLANT_MAXC];      /* plant contact c -> generated contact */
  int contact_same;                /* contact[c] == c for every c: positions,
                                      velocities and cJ / cD are written in place */
  int body[RT_PLANT_MAXB];         /* effective body e -> generated body */
  int weld[4];                     /* held coordinate h -> generated weld */
} rt_plant_genmap;

/* Numeric model: effective bodies after lumping welds without reaction. */
typedef struct rt_crba_model {
  int nfull;                           /* coordinates incl. held: 3 + nbody-1 */
  int parent[RT_PLANT_MAXB];           /* effective parent, -1 root */
  int coord[RT_PLANT_MAXB];            /* full coordinate index of its joint (root: 2) */
  double jpos[RT_PLANT_MAXB][2];       /* joint position in the parent's frame, m */
  double aoff[RT_PLANT_MAXB];          /* rad, phi = phi_parent + aoff + q */
  double mass[RT_PLANT_MAXB];          /* kg */
  double com[RT_PLANT_MAXB][2];        /* m, body frame */
  double izz[RT_PLANT_MAXB];           /* kg m^2 about the COM */
  double cpos[RT_PLANT_MAXC][2];       /* contact point in its effective body frame */
  int free_of_full[RT_PLANT_MAXQ];     /* full index -> free index, or -(h+1) held */
  int full_of_free[RT_PLANT_MAXQ];
  int anc[RT_PLANT_MAXB][RT_PLANT_MAXB]; /* anc[e][a] = 1 when a is e or an ancestor */
} rt_crba_model;

typedef struct rt_plant {
  const gm_model *model;
  char kind[16];          /* "numeric" or "generated" */
  int nq;                 /* free coordinates */
  int nheld;              /* held coordinates (<= 4) */
  int nbody;              /* effective bodies (root = 0) */
  int ncontact;
  double total_mass;      /* kg */
  double gravity;         /* m/s^2 */
  /* Free coordinate i: kind, effective body it moves, gm body index. */
  rt_coord_kind ckind[RT_PLANT_MAXQ];
  int cbody[RT_PLANT_MAXQ];      /* effective body whose joint this is (-1 root x,y) */
  int cgm[RT_PLANT_MAXQ];        /* gm_model body index of that joint */
  int held_gm[4];                /* gm body of each held coordinate */
  double held_value[4];          /* rad, the weld angle */
  int body_gm[RT_PLANT_MAXB];    /* gm body index of each effective body */
  int contact_body[RT_PLANT_MAXC]; /* effective body of each contact */
  int foot_of_contact[RT_PLANT_MAXC]; /* +1 right, -1 left, 0 other */
  /* implementation */
  int (*eval)(const struct rt_plant *p, const double *q, const double *qd, rt_plant_out *o);
  /* The same without cD and the energies (has_dvel = 0, ke = pe = NaN): what
     a residual evaluation reads; NULL = eval (numeric plant). */
  int (*eval_step)(const struct rt_plant *p, const double *q, const double *qd,
                   rt_plant_out *o);
  const void *impl;        /* generated: descriptor */
  rt_crba_model num;       /* numeric model (filled for both kinds: the
                              simulation uses its tables for bookkeeping) */
  rt_plant_genmap gen;     /* generated kind only */
} rt_plant;

/* Build the numeric plant for model m (m must outlive the plant). Returns 0,
 * or -1 with a message in err when the model cannot be represented
 * (too many bodies/coordinates). */
int rt_plant_numeric(rt_plant *p, const gm_model *m, char *err, size_t errlen);

/* Build the generated plant if the generator emitted code for this model
 * (matching name); returns 0, 1 when there is none, -1 on mismatch (err). */
int rt_plant_generated(rt_plant *p, const gm_model *m, char *err, size_t errlen);

/* Generated plant only: kinematics without dynamics (body_com, phi, omega,
 * trunk and whole-body COM, contact positions cpos into o); and the residual's partials dR/dq,
 * dR/dqd at (q, qd, qdd) with tau [n] and f [ncontact][2] held fixed, dense
 * row-major n x n.  Return 0, 1 on failure. */
int rt_plant_gen_kin(const rt_plant *p, const double *q, const double *qd, rt_plant_out *o);
int rt_plant_gen_dres(const rt_plant *p, const double *q, const double *qd, const double *qdd,
                      const double *tau, const double (*f)[2], double *dRdq, double *dRdqd);

/* Index of the free coordinate of joint `name` (gm joint_name), or -1. */
int rt_plant_coord(const rt_plant *p, const char *joint_name);

/* Reaction torque on held coordinate h (N m), given qdd (free, n), the joint
 * torque on it (0) and the contact forces f[c][2]. */
double rt_plant_weld_torque(const rt_plant *p, const rt_plant_out *o, int h,
                            const double *qdd, const double (*f)[2]);

#endif
