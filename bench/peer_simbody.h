/* peer_simbody.h — Simbody as a peer, behind a C interface (the C++ lives in
 * peer_simbody.cc, built as the shared library gait_peer_simbody by
 * bench/peers/CMakeLists.txt when Simbody and a C++ compiler are found).
 *
 * The walker is built by API calls from the same peer_chain: Simbody's
 * natural plane is ours (x forward, y up, rotations about z), so the root is
 * a MobilizedBody::Planar (Simbody q = rotation, x, y) and each joint a
 * MobilizedBody::Pin about z, with the fixed offset aoff in the inboard frame.
 * Everything crosses this interface in OUR coordinates. */
#ifndef PEER_SIMBODY_H
#define PEER_SIMBODY_H

#include <stddef.h>

#include "peer_chain.h"

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__) && defined(__cplusplus)
#pragma GCC visibility push(default)
#endif

typedef struct peer_sb peer_sb;

const char *peer_sb_version(void);   /* "3.7" */

peer_sb *peer_sb_new(const peer_chain *c, char *err, size_t errlen);
void peer_sb_free(peer_sb *p);

/* M [nq*nq] row-major at q (realize(Position), calcM). */
int peer_sb_mass(peer_sb *p, const double *q, double *M);
/* qdd [nq] at (q, qd) with applied generalised force Q [nq] (ours, may be
 * NULL), by realize(Acceleration). */
int peer_sb_fwd(peer_sb *p, const double *q, const double *qd, const double *Q,
                double *qdd);

/* Timing: ncall calls cycling through nstate states; each sets q and u and
 * realizes.  what: 0 realize(Acceleration), 1 realize(Position) + calcM.
 * Returns the wall time in s (< 0 on error). */
double peer_sb_time(peer_sb *p, int what, const double *qs, const double *qds, int nstate,
                    long ncall);

/* Run from (q0, qd0) to t_end with f applied as a custom force element.
 * integrator: 0 Runge-Kutta-Merson (error controlled, accuracy = acc),
 * 1 Runge-Kutta 3 (error controlled; CPodes BDF aborts in Debian's 3.7), 2 semi-explicit Euler, fixed step acc (s).
 * qout [nout*nq] gets q at t = k dt_out, k = 1..nout. */
int peer_sb_simulate(peer_sb *p, int integrator, double acc, double t_end, const double *q0,
                     const double *qd0, peer_force_fn f, void *user, int nout, double dt_out,
                     double *qout, peer_run_stats *st);

#if defined(__GNUC__) && defined(__cplusplus)
#pragma GCC visibility pop
#endif

#ifdef __cplusplus
}
#endif

#endif
