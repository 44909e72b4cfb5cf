/* peer_sundials.h — SUNDIALS 6 (CVODE BDF and IDA, dense direct solver) on
 * our equations: CVODE on the explicit form yd = f(t, y) (our forward
 * dynamics), IDA on the implicit residual F(t, y, yd) = 0 (our residual).
 * Without SUNDIALS at build time every function reports it missing. */
#ifndef PEER_SUNDIALS_H
#define PEER_SUNDIALS_H

#include <stddef.h>

#include "peer_chain.h"

int peer_sun_available(void);
const char *peer_sun_version(void);    /* "6.4.1" or "missing" */

typedef int (*peer_rhs_fn)(double t, const double *y, double *yd, void *user);
typedef int (*peer_res_fn)(double t, const double *y, const double *yd, double *F,
                           void *user);
/* Explicit-form Jacobian df/dy at (t, y) with fy = f(t, y) already evaluated:
 * dense column-major J [ny*ny] (J[i + j*ny] = df_i/dy_j), every entry written. */
typedef int (*peer_rhs_jac_fn)(double t, const double *y, const double *fy, double *J,
                               void *user);
/* Implicit-form Newton matrix dF/dy + cj dF/dyd at (t, y, yd): dense
 * column-major J [ny*ny], every entry written. */
typedef int (*peer_res_jac_fn)(double t, const double *y, const double *yd, double cj,
                               double *J, void *user);

typedef struct peer_sun_opts {
  double rtol, atol;      /* scalar tolerances */
  double h_max;           /* s, 0 = none */
  double t_end;           /* s */
  int nout;               /* samples at t = k dt_out, k = 1..nout */
  double dt_out;          /* s */
  int nsave;              /* leading components of y saved per sample */
} peer_sun_opts;

/* CVODE, BDF, Newton with the dense linear solver; Jacobian jac, or
 * CVODE's difference quotients when jac is NULL.  yout [nout*nsave].
 * Returns 0, 1 on failure (st->message); st->jac_evals counts the Jacobian
 * evaluations (user or difference-quotient). */
int peer_cvode_run(int ny, peer_rhs_fn f, peer_rhs_jac_fn jac, void *user, const double *y0,
                   const peer_sun_opts *o, double *yout, peer_run_stats *st);

/* IDA with the dense linear solver; Newton matrix jac, or IDA's difference
 * quotients when NULL; yd0 must be consistent. */
int peer_ida_run(int ny, peer_res_fn F, peer_res_jac_fn jac, void *user, const double *y0,
                 const double *yd0, const peer_sun_opts *o, double *yout,
                 peer_run_stats *st);

#endif
