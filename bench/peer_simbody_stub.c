/* peer_simbody_stub.c — the Simbody peer's C interface when Simbody (or a
 * C++ compiler) was not found: every call reports it missing. */
#include "peer_simbody.h"

#ifndef GAIT_HAVE_SIMBODY
#include <stdio.h>
#include <string.h>

const char *peer_sb_version(void) { return "missing"; }
peer_sb *peer_sb_new(const peer_chain *c, char *err, size_t errlen)
{
  (void)c;
  snprintf(err, errlen, "Simbody was not found when gait was built");
  return NULL;
}
void peer_sb_free(peer_sb *p) { (void)p; }
int peer_sb_mass(peer_sb *p, const double *q, double *M)
{
  (void)p, (void)q, (void)M;
  return -1;
}
int peer_sb_fwd(peer_sb *p, const double *q, const double *qd, const double *Q, double *qdd)
{
  (void)p, (void)q, (void)qd, (void)Q, (void)qdd;
  return -1;
}
double peer_sb_time(peer_sb *p, int what, const double *qs, const double *qds, int nstate,
                    long ncall)
{
  (void)p, (void)what, (void)qs, (void)qds, (void)nstate, (void)ncall;
  return -1.0;
}
int peer_sb_simulate(peer_sb *p, int integrator, double acc, double t_end, const double *q0,
                     const double *qd0, peer_force_fn f, void *user, int nout, double dt_out,
                     double *qout, peer_run_stats *st)
{
  (void)p, (void)integrator, (void)acc, (void)t_end, (void)q0, (void)qd0, (void)f;
  (void)user, (void)nout, (void)dt_out, (void)qout;
  memset(st, 0, sizeof *st);
  st->failed = 1;
  return -1;
}
#else
typedef int peer_simbody_stub_unused; /* ISO C: a translation unit needs a declaration */
#endif
