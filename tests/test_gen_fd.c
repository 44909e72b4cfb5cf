/* test_gen_fd.c — every emitted Jacobian against central finite differences
 * of the emitted functions themselves, for every built-in model:
 *   dR/dq, dR/dqd (residual_jac, CSC)        vs  residual
 *   contact Jacobian J = d pos/dq            vs  contact_pos
 *   d vel/dq (contact_dvel)                  vs  contact_vel
 *   d vel/dqd = J                            vs  contact_vel
 *   body velocities V = dX/dt                vs  bodies (X along q + t qd)
 *   weld torques                             affine in qdd
 * Entries outside the fixed CSC patterns must be zero in the differences too.
 * A difference passes when |analytic - fd| <= 1e-6 max(|a|, |fd|) + atol,
 * atol = 1e-7 (1 + max |f|) (central-difference error with h = 1e-5 on
 * functions of size max |f|); the first failing (i, j) is reported.
 * usage: test_gen_fd SOURCE_DIR [model ...] */
#include "test_gen_common.h"

#define NSTATE 100
#define H 1e-5
#define RTOL 1e-6

typedef struct fdctx {
  const gen_desc *d;
  const double *p;
  tg_state x;
} fdctx;

/* Output families differentiated here: f(q, qd) -> out[m]. */
enum { F_RES, F_POS, F_VEL, F_BODYX };

static int fam_len(const gen_desc *d, int fam)
{
  switch (fam) {
  case F_RES: return d->nq;
  case F_POS:
  case F_VEL: return 2 * d->ncontact;
  default: return 3 * d->nbody;
  }
}

static void eval(const fdctx *c, int fam, const double *q, const double *qd, double *out)
{
  const gen_desc *d = c->d;
  double V[3 * GM_MAX_BODIES];
  switch (fam) {
  case F_RES: d->residual(q, qd, c->x.qdd, c->p, c->x.tau, c->x.f, out); break;
  case F_POS: d->contact_pos(q, c->p, out); break;
  case F_VEL: d->contact_vel(q, qd, c->p, out); break;
  default: d->bodies(q, qd, c->p, out, V); break;
  }
}

/* Central differences of family fam w.r.t. q (wrt = 0) or qd (wrt = 1):
 * fd[i * n + j] = d out_i / d x_j. */
static void fd_jac(const fdctx *c, int fam, int wrt, double *fd, double *scale)
{
  const int n = c->d->nq, m = fam_len(c->d, fam);
  double q[TG_MAXQ], qd[TG_MAXQ], op[TG_MAXQ * 3 + TG_MAXC], om[TG_MAXQ * 3 + TG_MAXC];
  double f0[TG_MAXQ * 3 + TG_MAXC];
  eval(c, fam, c->x.q, c->x.qd, f0);
  *scale = tg_maxabs(f0, m);
  for (int j = 0; j < n; j++) {
    memcpy(q, c->x.q, sizeof q);
    memcpy(qd, c->x.qd, sizeof qd);
    double *v = wrt ? qd : q;
    double x0 = v[j];
    v[j] = x0 + H;
    eval(c, fam, q, qd, op);
    v[j] = x0 - H;
    eval(c, fam, q, qd, om);
    for (int i = 0; i < m; i++)
      fd[i * n + j] = (op[i] - om[i]) / (2 * H);
  }
}

static int compare_jac(const char *model, const char *what, int s, const double *a,
                       const double *fd, int m, int n, double scale)
{
  double atol = 1e-7 * (1 + scale);
  for (int i = 0; i < m; i++)
    for (int j = 0; j < n; j++)
      if (!tg_close(a[i * n + j], fd[i * n + j], RTOL, atol)) {
        tg_fail("%s: %s: state %d: first mismatch at (%d, %d): analytic %.12g, finite "
                "difference %.12g (atol %.3g)",
                model, what, s, i, j, a[i * n + j], fd[i * n + j], atol);
        return -1;
      }
  return 0;
}

static void check_model(const char *src, const char *name)
{
  static tg_model t;
  if (tg_load(&t, src, name) != 0) {
    tg_fail("%s: cannot load", name);
    return;
  }
  const gen_desc *d = t.d;
  const int n = d->nq, nr = 2 * d->ncontact, nb = d->nbody;
  int fails0 = tg_failures;
  fdctx c;
  memset(&c, 0, sizeof c);
  c.d = d;
  c.p = t.p;
  double worst = 0;
  for (int s = 0; s < NSTATE && tg_failures == fails0; s++) {
    tg_random_state(d, &c.x);
    double R[TG_MAXQ], dq[TG_MAXQ * TG_MAXQ], dqd[TG_MAXQ * TG_MAXQ];
    double A[TG_MAXQ * TG_MAXQ], fd[(TG_MAXQ * 3 + TG_MAXC) * TG_MAXQ], scale;
    d->residual_jac(c.x.q, c.x.qd, c.x.qdd, t.p, c.x.tau, c.x.f, R, dq, dqd);

    tg_csc_dense(n, d->dRdq_colptr, d->dRdq_rowind, dq, A);
    fd_jac(&c, F_RES, 0, fd, &scale);
    compare_jac(name, "dR/dq", s, A, fd, n, n, scale);
    tg_csc_dense(n, d->dRdqd_colptr, d->dRdqd_rowind, dqd, A);
    fd_jac(&c, F_RES, 1, fd, &scale);
    compare_jac(name, "dR/dqd", s, A, fd, n, n, scale);

    if (nr > 0) {
      double J[TG_MAXC * TG_MAXQ], D[TG_MAXC * TG_MAXQ];
      d->contact_jac(c.x.q, t.p, J);
      d->contact_dvel(c.x.q, c.x.qd, t.p, D);
      fd_jac(&c, F_POS, 0, fd, &scale);
      compare_jac(name, "contact_jac (d pos/dq)", s, J, fd, nr, n, scale);
      fd_jac(&c, F_VEL, 0, fd, &scale);
      compare_jac(name, "contact_dvel (d vel/dq)", s, D, fd, nr, n, scale);
      fd_jac(&c, F_VEL, 1, fd, &scale);
      compare_jac(name, "d vel/dqd = contact_jac", s, J, fd, nr, n, scale);
    }

    /* body velocities: V = d X / dt along q(t) = q + t qd */
    {
      double X[3 * GM_MAX_BODIES], V[3 * GM_MAX_BODIES], Xp[3 * GM_MAX_BODIES],
          Xm[3 * GM_MAX_BODIES], Vd[3 * GM_MAX_BODIES], qq[TG_MAXQ];
      d->bodies(c.x.q, c.x.qd, t.p, X, V);
      for (int i = 0; i < n; i++)
        qq[i] = c.x.q[i] + H * c.x.qd[i];
      d->bodies(qq, c.x.qd, t.p, Xp, Vd);
      for (int i = 0; i < n; i++)
        qq[i] = c.x.q[i] - H * c.x.qd[i];
      d->bodies(qq, c.x.qd, t.p, Xm, Vd);
      for (int i = 0; i < 3 * nb; i++)
        Vd[i] = (Xp[i] - Xm[i]) / (2 * H);
      compare_jac(name, "body velocity vs d(bodies X)/dt", s, V, Vd, 3 * nb, 1,
                  tg_maxabs(V, 3 * nb));
    }

    /* the weld torque is affine in qdd (its slope is the weld's row of the
       full mass matrix): equal steps give equal changes */
    if (d->nweld > 0) {
      double t0[GM_MAX_BODIES], t1[GM_MAX_BODIES], t2[GM_MAX_BODIES], qdd[TG_MAXQ];
      d->weld(c.x.q, c.x.qd, c.x.qdd, t.p, c.x.f, t0);
      for (int j = 0; j < n; j++) {
        memcpy(qdd, c.x.qdd, sizeof qdd);
        qdd[j] += 1.0;
        d->weld(c.x.q, c.x.qd, qdd, t.p, c.x.f, t1);
        qdd[j] += 1.0;
        d->weld(c.x.q, c.x.qd, qdd, t.p, c.x.f, t2);
        for (int w = 0; w < d->nweld; w++)
          if (!tg_close(t2[w] - t1[w], t1[w] - t0[w], 1e-9, 1e-9 * (1 + fabs(t0[w]))))
            tg_fail("%s: weld torque %d not affine in qdd[%d]", name, w, j);
      }
    }
    if (scale > worst)
      worst = scale;
  }
  if (tg_failures == fails0)
    printf("%s: %d states: dR/dq, dR/dqd, contact J, d vel/dq, d vel/dqd, body velocities "
           "match central differences (rtol %g)\n",
           name, NSTATE, RTOL);
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: test_gen_fd SOURCE_DIR [model ...]\n");
    return 2;
  }
  if (argc > 2) {
    for (int i = 2; i < argc; i++)
      check_model(argv[1], argv[i]);
  } else {
    for (int i = 0; gen_builtin_models[i]; i++)
      if (!gen_builtin_models[i]->baked)
        check_model(argv[1], gen_builtin_models[i]->name);
  }
  if (tg_failures) {
    fprintf(stderr, "%d failure(s)\n", tg_failures);
    return 1;
  }
  return 0;
}
