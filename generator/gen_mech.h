/* gen_mech.h — closed-form planar multibody mechanics on the symbolic engine.
 *
 * From a gm_model the derivation builds, in one gen_graph, the expressions of
 * every output the emitted code provides (see gen_desc.h for their meaning
 * and shapes).  It runs as passes, in this order (gen_driver lists them):
 *
 *   derive         coordinates and layout, kinematics (frames, COM, contact
 *                  points), velocities and accelerations, M, bias, Q, the
 *                  residual, contact Jacobians, energies, momenta, COM, weld
 *                  reaction torques;
 *   differentiate  d(contact velocity)/dq, dR/dq, dR/dqd (gen_diff);
 *   bake           (optional) parameters replaced by the model's numbers;
 *   factor         forward dynamics: a symbolic U D U^T factorisation of M
 *                  in leaves-first order (no fill-in on a tree), whose
 *                  structural zeros vanish by constant folding;
 *   hoist          every maximal subexpression of parameters only becomes a
 *                  derived parameter p[np + k], computed once per parameter
 *                  set (gen_desc params()) instead of in every call;
 *
 * after which gen_cfile emits the C.  Every pass only adds nodes and replaces
 * the output roots; the graph stays valid (gen_graph_check) between passes.
 *
 * Coordinates (gen_layout): the root's (free: x, y, pitch; pin: one angle),
 * then one relative angle per driven or passive joint in body order, then
 * one VIRTUAL angle per weld with weld_reaction (not a coordinate of the
 * emitted code: the derivation uses it and then substitutes q_w = weld_angle,
 * qd_w = qdd_w = 0; its residual row is the weld reaction torque).  Welds
 * without weld_reaction are lumped into their parent body (mass sum,
 * mass-weighted COM, parallel-axis inertia, all symbolic in the parameters).
 *
 * Formulation (GEN_FORM_COMPOSITE, the emitted code): every coordinate is a
 * translation of the free root or a rotation of a body's subtree about its
 * joint point, so Jacobians are geometric (J_di = e_z x (r_d - p_i)); M comes
 * from composite inertias about the joints (M_ij = Ic_j + (p_j - p_i) . h_j),
 * the residual rows from the Newton-Euler backward pass (subtree moments about
 * each joint of m (a + g e_y), I alpha and the contact forces), velocities
 * and accelerations from the recursive rigid-body formulas.  The textbook form
 * (GEN_FORM_LAGRANGE: J = dr/dq by gen_diff, velocities as total time
 * derivatives gen_dt, M = sum m J^T J + I W^T W, Kane's residual
 * R_i = sum_b J_bi . m_b (a_b + g e_y) + I_b W_bi alpha_b - tau_i - (Jc^T f)_i)
 * is kept as an independent oracle for the tests.
 */
#ifndef GEN_MECH_H
#define GEN_MECH_H

#include <stddef.h>
#include "gen_expr.h"
#include "gm_model.h"

/* Symbol families (gen_sym family argument). */
typedef enum gen_family {
  GEN_FAM_Q = 0,  /* coordinates, index 0..nq-1 (then virtual weld angles) */
  GEN_FAM_QD,     /* their first time derivatives */
  GEN_FAM_QDD,    /* second time derivatives */
  GEN_FAM_P,      /* parameters, index into gen_layout.p_names */
  GEN_FAM_TAU,    /* generalised force per coordinate */
  GEN_FAM_F,      /* contact forces: 2 c = fx, 2 c + 1 = fy of contact c */
  GEN_NFAMILY
} gen_family;

extern const char *const gen_family_names[GEN_NFAMILY]; /* "q", "qd", ... */

#define GEN_MAXQ (GM_MAX_BODIES + 3)
#define GEN_MAXP (GM_MAX_BODIES * 7 + GM_MAX_CONTACTS * 2 + 1)
#define GEN_PNAME_MAX (GM_NAME_MAX + 12)

/* Body parameter slots (gen_layout.p_body[k][slot]; -1: not a parameter). */
enum { GEN_PB_MASS = 0, GEN_PB_IZZ, GEN_PB_COMX, GEN_PB_COMY, GEN_PB_JOINTX,
       GEN_PB_JOINTY, GEN_PB_WELD, GEN_PB_N };

/* Coordinates, bodies and parameters of a model (no symbolic engine needed;
 * the runtime side uses it through gen_structure_hash). */
typedef struct gen_layout {
  int root_kind;                    /* 0 free root (x, y, pitch), 1 pin (one
                                       angle), 2 fixed to the world (none) */
  int nroot;                        /* 3, 1 or 0 */
  int nq;                           /* coordinates of the emitted code */
  int nvirt;                        /* virtual weld coordinates (after nq) */
  char q_names[GEN_MAXQ][GM_NAME_MAX]; /* [nq + nvirt] */
  int q_frame[GEN_MAXQ];            /* model body whose joint it is (root: 0) */
  int frame_q[GM_MAX_BODIES];       /* coordinate of model body k's joint, -1 */
  int nbody;                        /* bodies after lumping */
  int body_frame[GM_MAX_BODIES];    /* top model body of each lump */
  int frame_body[GM_MAX_BODIES];    /* lump each model body belongs to */
  int nweld;                        /* == nvirt */
  int weld_frame[GM_MAX_BODIES];    /* model body of each reaction weld */
  int np;
  char p_names[GEN_MAXP][GEN_PNAME_MAX];
  int p_body[GM_MAX_BODIES][GEN_PB_N];
  int p_contact[GM_MAX_CONTACTS][2];
  int p_gravity;
} gen_layout;

/* Returns 0, or -1 with a message (model cannot be represented). */
int gen_layout_build(const gm_model *m, gen_layout *L, char *err, size_t errlen);

/* Outputs (families of roots), in emission order. */
typedef enum gen_output {
  GEN_OUT_M = 0,    /* [n*n] row-major, both triangles (same ids) */
  GEN_OUT_BIAS,     /* [n] */
  GEN_OUT_Q,        /* [n] generalised forces tau + Jc^T f */
  GEN_OUT_CPOS,     /* [2 nc] */
  GEN_OUT_CVEL,     /* [2 nc] */
  GEN_OUT_BODYX,    /* [3 nbody] COM x, y, angle */
  GEN_OUT_BODYV,    /* [3 nbody] COM vx, vy, angular velocity */
  GEN_OUT_COM,      /* [4] whole-body COM x, y, vx, vy */
  GEN_OUT_FRAMES,   /* [3 nframe] frame origin x, y, angle of every model body */
  GEN_OUT_ENERGY,   /* [2] kinetic, potential */
  GEN_OUT_MOMENTUM, /* [3] px, py, angular momentum about the COM */
  GEN_OUT_WELD,     /* [nweld] weld reaction torques */
  GEN_OUT_R,        /* [n] residual */
  GEN_OUT_CJAC,     /* [2 nc * n] d cpos / dq */
  GEN_OUT_CDVEL,    /* [2 nc * n] d cvel / dq (differentiate) */
  GEN_OUT_DRDQ,     /* [n*n] dense, row-major (differentiate) */
  GEN_OUT_DRDQD,    /* [n*n] dense, row-major (differentiate) */
  GEN_OUT_FWD,      /* [n] qdd of forward dynamics (factor) */
  GEN_OUT_PARAMS,   /* [np_derived] derived parameters (hoist); their values
                       are the symbols p[L.np + k] in every other output */
  GEN_NOUT
} gen_output;

extern const char *const gen_output_names[GEN_NOUT];

typedef struct gen_mech {
  gen_graph *g;            /* not owned */
  const gm_model *m;       /* not owned */
  gen_layout L;
  int n;                   /* == L.nq */
  int nc;                  /* contacts */
  int baked;
  int np_derived;          /* derived parameters (hoist) */
  gen_id *out[GEN_NOUT];   /* roots of each output (malloc'd) */
  int len[GEN_NOUT];       /* number of roots (0 before the pass that builds it) */
} gen_mech;

/* Pass "derive".  g may be naive (gen_graph_new(1)).  Returns 0 or -1 with a
 * message in err.  gen_mech_derive uses GEN_FORM_COMPOSITE. */
enum {
  GEN_FORM_COMPOSITE = 0, /* geometric Jacobians, composite inertias, Newton-Euler
                             backward pass (the emitted code) */
  GEN_FORM_LAGRANGE       /* symbolic Jacobians J = dr/dq, M = sum m J^T J + I W^T W,
                             Kane's residual (an independent oracle for tests) */
};
int gen_mech_derive(gen_mech *s, gen_graph *g, const gm_model *m, char *err,
                    size_t errlen);
int gen_mech_derive_opts(gen_mech *s, gen_graph *g, const gm_model *m, int formulation,
                         char *err, size_t errlen);
/* Pass "differentiate". */
int gen_mech_differentiate(gen_mech *s, char *err, size_t errlen);
/* Pass "bake": every parameter symbol replaced by the model's value. */
int gen_mech_bake(gen_mech *s, char *err, size_t errlen);
/* Pass "factor". */
int gen_mech_factor(gen_mech *s, char *err, size_t errlen);
/* Pass "hoist" (no-op on baked or naive graphs). */
int gen_mech_hoist(gen_mech *s, char *err, size_t errlen);
void gen_mech_free(gen_mech *s);

/* All current roots, concatenated in output order (malloc'd; *n set). */
gen_id *gen_mech_all_roots(const gen_mech *s, int *n);

/* Total time derivative of expressions: d/dt with dq_i/dt = qd_i and, when
 * second = 1, dqd_i/dt = qdd_i (else qd is held constant).  Parameters, tau
 * and f are constants.  Memoised within one context; the result is a node of
 * g (works on naive graphs too: known zeros are never built). */
typedef struct gen_dt_ctx gen_dt_ctx;
gen_dt_ctx *gen_dt_begin(gen_graph *g, int second);
gen_id gen_dt(gen_dt_ctx *c, gen_id expr);
void gen_dt_end(gen_dt_ctx *c);

/* Structure hash from a layout (gen_structure_hash() in gen_desc.h builds the
 * layout first). */
uint64_t gen_layout_hash(const gm_model *m, const gen_layout *L);

#endif
