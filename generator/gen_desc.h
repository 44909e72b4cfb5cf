/* gen_desc.h — the emitted equations of motion as the runtime sees them.
 *
 * For every model the generator emits generated/<name>.{h,c}: a set of
 * straight-line C99 functions and one descriptor `const gen_desc <name>_desc`
 * that lists them with the model's coordinate, parameter, body and contact
 * names and the fixed sparsity patterns.  The runtime works only through this
 * struct, so it can use any generated model (built in, see gen_builtin_*).
 *
 * Coordinates q (n = nq): the root's coordinates first (free planar root:
 * x, y of the root frame origin in world axes and the root's pitch angle;
 * pin root: its one angle; root fixed to the world: none), then one
 * relative angle per driven or passive joint in model body order.  Welded
 * joints have no coordinate.
 * Conventions are those of gm_model.h (x forward, y up, angles CCW, body
 * frame origin at its joint, phi_b = phi_parent + q_b).
 *
 * Equation of motion:
 *     M(q) qdd + bias(q, qd) = Q(q, tau, f) = tau + sum_c Jc(q)^T f_c
 *   M      mass matrix, n x n, symmetric positive definite;
 *   bias   velocity-product terms plus gravity (dV/dq, V = sum m g y);
 *   tau    generalised force per coordinate, n: for a joint coordinate the
 *          joint torque (N m, acting +CCW on the child body and -CCW on the
 *          parent); for root coordinates an external generalised force on
 *          the root (force along x, y at the root origin in N, torque on the
 *          root body in N m; normally 0).  Passive spring-damper torques are
 *          the caller's: add them to tau.
 *   f      contact forces, 2 per contact point (fx, fy in world axes, N),
 *          acting on the contact's body at the point.
 *
 * Residual form (for the implicit stepper):
 *     R(q, qd, qdd, tau, f) = M qdd + bias - Q,   dR/dqdd = M.
 *
 * Array shapes (all double, row-major):
 *   q, qd, qdd, tau [nq];  p [np], filled by gen_params_fill;  f [2 ncontact].
 *   p holds the np_model named model parameters ("r_thigh.mass", ...)
 *   followed by np - np_model derived ones: every subexpression that depends
 *   on parameters only (lumped masses and COMs, sines of weld angles, ...) is
 *   computed once per parameter set by params() instead of in every call.
 *   After changing a named parameter, call params(p, p + np_model) again
 *   (gen_params_fill does).
 *   Dense Jacobians of contact points have 2 ncontact rows (x then y of
 *   point 0, x then y of point 1, ...) and nq columns.
 *   Sparse matrices (dRdq, dRdqd, and the pattern of M) are stored in
 *   compressed sparse column form: column j's entries are
 *   values[colptr[j] .. colptr[j+1]-1] with row indices rowind[...], rows
 *   ascending.  The pattern is fixed at generation time: entries outside it
 *   are exactly zero for every state and parameter value.
 *
 * Baked descriptors (baked = 1) have the model's numbers folded in as
 * constants: p is ignored and may be NULL, and the code is valid only for
 * the numbers of the file it was generated from (file_hash).
 *
 * Every function is pure: no state, no allocation, thread-safe.
 */
#ifndef GEN_DESC_H
#define GEN_DESC_H

#include <stddef.h>
#include <stdint.h>

/* Version of the emitted API; part of the structure hash, so code emitted
 * for another version is never mistaken for a match. */
#define GEN_DESC_ABI 3

struct gm_model;

typedef struct gen_desc {
  const char *name;              /* C prefix, e.g. "normal", "normal_baked" */
  const char *model_file;        /* model file's base name, e.g. "normal.yaml" */
  const char *generator_version; /* e.g. "gaitgen 0.1.0" */
  uint64_t file_hash;            /* gm_model.file_hash of that file */
  uint64_t structure_hash;       /* gen_structure_hash() of that model */
  int abi;                       /* GEN_DESC_ABI it was emitted for */
  int baked;                     /* 1: numbers folded in, p ignored */

  int nq;                        /* generalised coordinates */
  int nroot;                     /* leading root coordinates: 3 free, 1 pin, 0 fixed */
  int np;                        /* parameters: length of p */
  int np_model;                  /* named model parameters, p[0 .. np_model-1] */
  int ncontact;                  /* contact points */
  int nbody;                     /* bodies after lumping (welded bodies without
                                    weld_reaction are part of their parent) */
  int nframe;                    /* model bodies (gm_model.nbody), lumped ones too */
  int nweld;                     /* welds with weld_reaction (reaction outputs) */

  const char *const *q_names;    /* [nq] "x", "y", "pitch" (free root), then joint names */
  const int *q_body;             /* [nq] model body index whose joint it is (root: 0) */
  const char *const *p_names;    /* [np] "<body>.mass", "gravity", ...; the derived
                                    ones are "derived.0", "derived.1", ... */
  const char *const *contact_names; /* [ncontact] model contact names */
  const int *contact_body;       /* [ncontact] body index (0..nbody-1) it moves with */
  const char *const *body_names; /* [nbody] name of the (lump's) top model body */
  const int *body_frame;         /* [nbody] model body index of that body */
  const int *frame_body;         /* [nframe] body (0..nbody-1) each model body is part of */
  const char *const *weld_names; /* [nweld] joint names of the reaction welds */
  const int *weld_frame;         /* [nweld] model body index (child of the weld) */

  /* Fixed sparsity patterns, CSC with nq columns. */
  int M_nnz;                     /* both triangles */
  const int *M_colptr;           /* [nq + 1] */
  const int *M_rowind;           /* [M_nnz] */
  int dRdq_nnz;
  const int *dRdq_colptr;        /* [nq + 1] */
  const int *dRdq_rowind;        /* [dRdq_nnz] */
  int dRdqd_nnz;
  const int *dRdqd_colptr;       /* [nq + 1] */
  const int *dRdqd_rowind;       /* [dRdqd_nnz] */

  /* Derived parameters: pd [np - np_model] from p [np_model]; call with
   * pd = p + np_model. */
  void (*params)(const double *p, double *pd);
  /* M [nq*nq], full (both triangles), kg / kg m / kg m^2. */
  void (*mass)(const double *q, const double *p, double *M);
  /* bias [nq]: velocity-product and gravity terms, N or N m. */
  void (*bias)(const double *q, const double *qd, const double *p, double *bias);
  /* Q [nq] = tau + Jc^T f. */
  void (*genforce)(const double *q, const double *p, const double *tau,
                   const double *f, double *Q);
  /* pos [2 nc] contact-point positions (x, y per point), m. */
  void (*contact_pos)(const double *q, const double *p, double *pos);
  /* vel [2 nc] contact-point velocities, m/s. */
  void (*contact_vel)(const double *q, const double *qd, const double *p, double *vel);
  /* J [2 nc * nq] = d pos / d q = d vel / d qd, row-major. */
  void (*contact_jac)(const double *q, const double *p, double *J);
  /* D [2 nc * nq] = d vel / d q (for the Newton matrix), row-major. */
  void (*contact_dvel)(const double *q, const double *qd, const double *p, double *D);
  /* All four of the above in one call (shares the trigonometry). */
  void (*contact_all)(const double *q, const double *qd, const double *p, double *pos,
                      double *vel, double *J, double *D);
  /* Per body (0..nbody-1): X [3 nbody] = COM x, y (m) and absolute angle
   * (rad); V [3 nbody] = COM vx, vy (m/s) and angular velocity (rad/s). */
  void (*bodies)(const double *q, const double *qd, const double *p, double *X,
                 double *V);
  /* Whole-body COM: c [4] = x, y (m), vx, vy (m/s). */
  void (*com)(const double *q, const double *qd, const double *p, double *c);
  /* Model body frames (0..nframe-1, lumped ones too): F [3 nframe] = frame
   * origin x, y (m) and absolute angle (rad). */
  void (*frames)(const double *q, const double *p, double *F);
  /* E [2] = kinetic, potential energy (J); V = sum m g y. */
  void (*energy)(const double *q, const double *qd, const double *p, double *E);
  /* h [3] = linear momentum px, py (kg m/s), angular momentum about the
   * whole-body COM (kg m^2/s, CCW +). */
  void (*momentum)(const double *q, const double *qd, const double *p, double *h);
  /* tw [nweld]: torque each reaction weld exerts on its child body (N m,
   * CCW +; the parent gets the opposite) to hold the joint at weld_angle:
   * tw = M_w qdd + bias_w - (Jc^T f)_w, where row w belongs to the weld's
   * (virtual) joint coordinate.  NULL when nweld = 0. */
  void (*weld)(const double *q, const double *qd, const double *qdd, const double *p,
               const double *f, double *tw);
  /* R [nq] = M qdd + bias - tau - Jc^T f. */
  void (*residual)(const double *q, const double *qd, const double *qdd, const double *p,
                   const double *tau, const double *f, double *R);
  /* R [nq]; dRdq [dRdq_nnz], dRdqd [dRdqd_nnz] values in their CSC order
   * (dRdq holds tau and f fixed). */
  void (*residual_jac)(const double *q, const double *qd, const double *qdd,
                       const double *p, const double *tau, const double *f, double *R,
                       double *dRdq, double *dRdqd);
  /* As residual_jac, plus M [nq*nq] full (= dR/dqdd). */
  void (*newton)(const double *q, const double *qd, const double *qdd, const double *p,
                 const double *tau, const double *f, double *R, double *dRdq,
                 double *dRdqd, double *M);
  /* Forward dynamics: qdd [nq] = M^-1 (tau + Jc^T f - bias), by an LDL^T
   * factorisation specialised to M's sparsity (no pivoting: M is SPD). */
  void (*fwd)(const double *q, const double *qd, const double *p, const double *tau,
              const double *f, double *qdd);
  /* Everything a simulation step evaluates at one state, in one call (shares
   * the trigonometry and kinematics): mass, bias, contact_all, bodies, com and
   * energy outputs with the shapes above. */
  void (*plant)(const double *q, const double *qd, const double *p, double *M,
                double *bias, double *pos, double *vel, double *J, double *D, double *X,
                double *V, double *c, double *E);
  /* The plant without contact_dvel (D) and energy (E): the outputs a
   * residual evaluation reads (the Newton matrix needs D, the energy
   * checks E; both take the full plant). */
  void (*plant_step)(const double *q, const double *qd, const double *p, double *M,
                     double *bias, double *pos, double *vel, double *J, double *X,
                     double *V, double *c);
} gen_desc;

/* ---- Parameters and structure (generator/gen_params.c) ------------------ */

/* Structure hash of a model: FNV-1a over the bodies' names, parents, joint
 * types and weld_reaction flags, the contacts' names and bodies, the
 * coordinate list and GEN_DESC_ABI.  Numbers (masses, lengths, angles,
 * gains) do not enter it: a model whose numbers changed keeps its hash and
 * can use code generated for the old numbers (unless baked). */
uint64_t gen_structure_hash(const struct gm_model *m);

/* Value of the parameter called `name` ("<body>.mass", "<body>.izz",
 * "<body>.com_x", "<body>.com_y", "<body>.joint_x", "<body>.joint_y",
 * "<body>.weld_angle", "<contact>.x", "<contact>.y", "gravity") in model m.
 * Returns 0, or -1 when the model has no such parameter. */
int gen_param_value(const struct gm_model *m, const char *name, double *out);

/* Fill p [d->np] from model m: the named parameters by name, then the
 * derived ones (d->params).  Returns 0, or -1 with a message in err when m's
 * structure does not match d (structure hash) or a name is missing. */
int gen_params_fill(const gen_desc *d, const struct gm_model *m, double *p, char *err,
                    size_t errlen);

/* ---- Built-in models (library gait_generated) ---------------------------- */

/* Every descriptor compiled into gait_generated, NULL-terminated; symbolic
 * ones first, in the order generated/CMakeLists.txt lists them. */
extern const gen_desc *const gen_builtin_models[];

/* The symbolic (not baked) built-in descriptor with that structure hash, or
 * NULL. */
const gen_desc *gen_builtin_find(uint64_t structure_hash);

/* The built-in descriptor with that name ("normal", "normal_baked"), or NULL. */
const gen_desc *gen_builtin_find_name(const char *name);

#endif
