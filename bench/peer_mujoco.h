/* peer_mujoco.h — MuJoCo as a peer: the same walker loaded from our MJCF,
 * evaluated and stepped in OUR coordinates (the map to qpos/qvel is inside).
 * Without MuJoCo at build time every function reports it missing. */
#ifndef PEER_MUJOCO_H
#define PEER_MUJOCO_H

#include <stddef.h>

#include "peer_chain.h"

typedef struct peer_mj peer_mj;

int peer_mj_available(void);           /* 1 when built with MuJoCo */
const char *peer_mj_version(void);     /* "2.2.2" or "missing" */

/* MuJoCo's warnings and errors are routed here instead of MuJoCo's default
 * (printing and appending to MUJOCO_LOG.TXT in the current directory): the
 * hooks mju_user_warning / mju_user_error are installed by peer_mj_new.
 * Warnings are counted and the first and last kept for the report; an error
 * is fatal in MuJoCo (its handler must not return), so the hook prints it to
 * stderr naming MuJoCo and exits with status 1.  Returns the number of
 * warnings so far; first/last (may be NULL) get their text. */
long peer_mj_warnings(char *first, char *last, size_t len);
/* Calls mju_warning once and checks that the hook saw it (not counted).
 * 1 routed, 0 not (or MuJoCo missing). */
int peer_mj_hook_check(void);

/* Load the MJCF text (peer_mjcf_write of c).  NULL with a message on error. */
peer_mj *peer_mj_new(const peer_chain *c, const char *xml, char *err, size_t errlen);
void peer_mj_free(peer_mj *p);

/* M [nq*nq] row-major in our coordinates at q (mj_fwdPosition + mj_fullM). */
int peer_mj_mass(peer_mj *p, const double *q, double *M);
/* qdd [nq] at (q, qd) with applied generalised force Q [nq] (ours), by
 * mj_forward with Q in qfrc_applied. */
int peer_mj_fwd(peer_mj *p, const double *q, const double *qd, const double *Q,
                double *qdd);

/* Timing: ncall calls cycling through nstate states (qs, qds [nstate*nq],
 * ours); each call sets qpos/qvel and evaluates.  what: 0 mj_forward,
 * 1 mj_fwdPosition + mj_fullM, 2 mj_kinematics + mj_comPos + mj_crb +
 * mj_fullM, 3 mj_step (the model's integrator, state restored each call).
 * Returns the wall time in s. */
double peer_mj_time(peer_mj *p, int what, const double *qs, const double *qds, int nstate,
                    long ncall);

/* Fixed-step run from (q0, qd0) to t_end with the force callback applied in
 * every force evaluation (mjcb_passive, so RK4's stages see their own state
 * and time).  integrator: 0 semi-implicit Euler, 1 RK4.  dt_out must be a
 * multiple of dt; qout [nout*nq] gets q at t = k dt_out, k = 1..nout. */
int peer_mj_simulate(peer_mj *p, int integrator, double dt, double t_end, const double *q0,
                     const double *qd0, peer_force_fn f, void *user, int nout, double dt_out,
                     double *qout, peer_run_stats *st);

#endif
