/* peer_chain.h — the walker as the peer engines see it: a planar tree of
 * effective rigid bodies (welded bodies without weld_reaction already lumped
 * into their parent, as our generated code and the numeric plant do), built
 * from one gm_model.  Plain data, no pointers, shared by the MJCF writer
 * (peer_mjcf.c), the MuJoCo driver (peer_mujoco.c) and the Simbody builder
 * (peer_simbody.cc, C++), so the three engines are built from the same numbers.
 *
 * Conventions are gm_model.h's: x forward, y up, z out of the page (seen from
 * the walker's right), angles CCW positive, body frame origin at its joint,
 * phi_child = phi_parent + aoff + q.
 *
 * Our coordinates (gen_desc.h, rt_plant.h): q = (x, y, pitch, one relative
 * angle per joint in effective-body order), free planar root only.
 */
#ifndef PEER_CHAIN_H
#define PEER_CHAIN_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define PEER_MAXB 16
#define PEER_MAXC 16
#define PEER_MAXQ (PEER_MAXB + 2)
#define PEER_NAME 48

typedef struct peer_chain {
  char name[PEER_NAME];              /* model name */
  int nbody;                         /* effective bodies, root = 0 */
  int nq;                            /* 3 + nbody - 1 */
  char body_name[PEER_MAXB][PEER_NAME];
  char joint_name[PEER_MAXB][PEER_NAME]; /* joint to the parent; "root" for 0 */
  int parent[PEER_MAXB];             /* effective parent, -1 for the root;
                                        parents come before children */
  double jpos[PEER_MAXB][2];         /* joint position in the parent's frame, m */
  double aoff[PEER_MAXB];            /* fixed angle offset to the parent, rad */
  double mass[PEER_MAXB];            /* kg */
  double com[PEER_MAXB][2];          /* COM in the body frame, m */
  double izz[PEER_MAXB];             /* kg m^2 about the COM */
  int qidx[PEER_MAXB];               /* our coordinate of the body's joint
                                        (root: 2, the pitch) */
  double gravity;                    /* m/s^2 along -y */
  int ncontact;
  char contact_name[PEER_MAXC][PEER_NAME];
  int contact_body[PEER_MAXC];       /* effective body */
  double cpos[PEER_MAXC][2];         /* in that body's frame, m */
} peer_chain;

/* Generalised force in OUR coordinates at (t, q, qd): Q [nq].  Returns 0, or
 * non-zero when the forces cannot be evaluated (the run stops). */
typedef int (*peer_force_fn)(double t, const double *q, const double *qd, double *Q,
                             void *user);

/* Trajectory recording shared by the engines' simulate functions. */
typedef struct peer_run_stats {
  long steps;         /* integrator steps taken */
  long force_evals;   /* calls of the force callback (or residual / rhs) */
  long jac_evals;     /* Jacobian / Newton-matrix evaluations (implicit solvers) */
  double wall;        /* s, whole run */
  double t_reached;   /* s */
  int failed;         /* 1: blew up (non-finite state) or integrator error */
  char message[160];
} peer_run_stats;

#ifdef __cplusplus
}
#endif

#endif
