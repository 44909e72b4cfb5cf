/* test_gen_outputs.c — the emitted functions of every built-in model agree
 * with each other and with independent computations, at 1000 random states:
 *   - M is symmetric and positive definite (a Cholesky factorisation of it
 *     succeeds with positive pivots); entries outside M's pattern are zero;
 *   - forward dynamics equals a dense Gaussian elimination with partial
 *     pivoting of M qdd = Q - bias (an independent solver);
 *   - residual = M qdd + bias - Q, genforce = tau + J^T f, contact velocity
 *     = J qd, kinetic energy = qd^T M qd / 2, linear momentum = total mass x
 *     COM velocity, and the combined functions (contact_all, newton) equal
 *     the single ones (plant = mass, bias, contact_all, bodies, com, energy;
 *     plant_step = plant without contact_dvel and energy);
 *   - the baked variant equals the symbolic code at the model's numbers.
 * usage: test_gen_outputs SOURCE_DIR [model ...] */
#include "test_gen_common.h"

#define NSTATE 1000

static int cholesky_ok(int n, const double *M, double *minpiv)
{
  double L[TG_MAXQ * TG_MAXQ];
  *minpiv = INFINITY;
  for (int j = 0; j < n; j++) {
    double d = M[j * n + j];
    for (int k = 0; k < j; k++)
      d -= L[j * n + k] * L[j * n + k];
    if (!(d > 0))
      return 0;
    if (d < *minpiv)
      *minpiv = d;
    L[j * n + j] = sqrt(d);
    for (int i = j + 1; i < n; i++) {
      double s = M[i * n + j];
      for (int k = 0; k < j; k++)
        s -= L[i * n + k] * L[j * n + k];
      L[i * n + j] = s / L[j * n + j];
    }
  }
  return 1;
}

static void check_model(const char *src, const char *name)
{
  static tg_model t;
  if (tg_load(&t, src, name) != 0) {
    tg_fail("%s: cannot load", name);
    return;
  }
  const gen_desc *d = t.d;
  const int n = d->nq, nc = d->ncontact, nr = 2 * nc;
  const double *p = t.p;
  int fails0 = tg_failures;
  double total_mass = 0;
  for (int k = 0; k < t.m.nbody; k++)
    total_mass += t.m.bodies[k].mass;

  /* M's pattern: listed entries, rows ascending, symmetric. */
  if (d->M_colptr[0] != 0 || d->M_colptr[n] != d->M_nnz)
    tg_fail("%s: M_colptr ends", name);
  int inpat[TG_MAXQ * TG_MAXQ] = {0};
  for (int j = 0; j < n; j++)
    for (int k = d->M_colptr[j]; k < d->M_colptr[j + 1]; k++) {
      if (k > d->M_colptr[j] && d->M_rowind[k] <= d->M_rowind[k - 1])
        tg_fail("%s: M_rowind not ascending in column %d", name, j);
      inpat[d->M_rowind[k] * n + j] = 1;
    }

  double minpiv_all = INFINITY;
  for (int s = 0; s < NSTATE && tg_failures == fails0; s++) {
    tg_state x;
    tg_random_state(d, &x);
    double M[TG_MAXQ * TG_MAXQ], b[TG_MAXQ], Q[TG_MAXQ], R[TG_MAXQ], J[TG_MAXC * TG_MAXQ];
    double pos[TG_MAXC], vel[TG_MAXC], D[TG_MAXC * TG_MAXQ];
    d->mass(x.q, p, M);
    d->bias(x.q, x.qd, p, b);
    d->genforce(x.q, p, x.tau, x.f, Q);
    d->residual(x.q, x.qd, x.qdd, p, x.tau, x.f, R);
    d->contact_jac(x.q, p, J);
    d->contact_pos(x.q, p, pos);
    d->contact_vel(x.q, x.qd, p, vel);
    d->contact_dvel(x.q, x.qd, p, D);
    double scaleM = tg_maxabs(M, n * n);

    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) {
        if (M[i * n + j] != M[j * n + i])
          tg_fail("%s: state %d: M not symmetric at (%d, %d)", name, s, i, j);
        if (!inpat[i * n + j] && M[i * n + j] != 0)
          tg_fail("%s: state %d: M(%d, %d) = %g outside the pattern", name, s, i, j,
                  M[i * n + j]);
      }
    double minpiv;
    if (!cholesky_ok(n, M, &minpiv))
      tg_fail("%s: state %d: M is not positive definite", name, s);
    else if (minpiv < minpiv_all)
      minpiv_all = minpiv;

    /* residual = M qdd + bias - Q */
    double r2[TG_MAXQ];
    for (int i = 0; i < n; i++) {
      double acc = b[i] - Q[i];
      for (int j = 0; j < n; j++)
        acc += M[i * n + j] * x.qdd[j];
      r2[i] = acc;
    }
    double sR = tg_maxabs(r2, n) + tg_maxabs(Q, n);
    tg_compare("residual vs M qdd + bias - Q", name, R, r2, n, 0, 1e-10, 1e-12 * sR);

    /* genforce = tau + J^T f */
    double q2[TG_MAXQ];
    for (int i = 0; i < n; i++) {
      double acc = x.tau[i];
      for (int r = 0; r < nr; r++)
        acc += J[r * n + i] * x.f[r];
      q2[i] = acc;
    }
    tg_compare("genforce vs tau + J^T f", name, Q, q2, n, 0, 1e-12, 1e-12 * tg_maxabs(Q, n));

    /* contact velocity = J qd */
    double v2[TG_MAXC];
    for (int r = 0; r < nr; r++) {
      double acc = 0;
      for (int j = 0; j < n; j++)
        acc += J[r * n + j] * x.qd[j];
      v2[r] = acc;
    }
    tg_compare("contact_vel vs J qd", name, vel, v2, nr, 0, 1e-12, 1e-13);

    /* forward dynamics vs an independent dense solver */
    double rhs[TG_MAXQ], qa[TG_MAXQ], qb[TG_MAXQ];
    for (int i = 0; i < n; i++)
      rhs[i] = Q[i] - b[i];
    d->fwd(x.q, x.qd, p, x.tau, x.f, qa);
    if (tg_solve(n, M, rhs, qb) != 0)
      tg_fail("%s: state %d: dense solver: singular M", name, s);
    else
      tg_compare("fwd vs dense solve", name, qa, qb, n, 0, 1e-8, 1e-10 * tg_maxabs(qb, n));
    double R0[TG_MAXQ];
    d->residual(x.q, x.qd, qa, p, x.tau, x.f, R0);
    double zero[TG_MAXQ] = {0};
    tg_compare("residual at fwd qdd", name, R0, zero, n, 0, 0,
               1e-10 * (tg_maxabs(rhs, n) + scaleM * tg_maxabs(qa, n)));

    /* combined functions */
    double pos2[TG_MAXC], vel2[TG_MAXC], J2[TG_MAXC * TG_MAXQ], D2[TG_MAXC * TG_MAXQ];
    d->contact_all(x.q, x.qd, p, pos2, vel2, J2, D2);
    tg_compare("contact_all pos", name, pos2, pos, nr, 0, 0, 0);
    tg_compare("contact_all vel", name, vel2, vel, nr, 0, 0, 0);
    tg_compare("contact_all J", name, J2, J, nr * n, n, 0, 0);
    tg_compare("contact_all D", name, D2, D, nr * n, n, 0, 0);
    double Ra[TG_MAXQ], dqa[TG_MAXQ * TG_MAXQ], dqda[TG_MAXQ * TG_MAXQ];
    double Rb[TG_MAXQ], dqb[TG_MAXQ * TG_MAXQ], dqdb[TG_MAXQ * TG_MAXQ], Mb[TG_MAXQ * TG_MAXQ];
    d->residual_jac(x.q, x.qd, x.qdd, p, x.tau, x.f, Ra, dqa, dqda);
    d->newton(x.q, x.qd, x.qdd, p, x.tau, x.f, Rb, dqb, dqdb, Mb);
    tg_compare("residual_jac R vs residual", name, Ra, R, n, 0, 1e-14, 1e-12 * sR);
    tg_compare("newton R", name, Rb, Ra, n, 0, 0, 0);
    tg_compare("newton dRdq", name, dqb, dqa, d->dRdq_nnz, 0, 0, 0);
    tg_compare("newton dRdqd", name, dqdb, dqda, d->dRdqd_nnz, 0, 0, 0);
    tg_compare("newton M", name, Mb, M, n * n, n, 1e-14, 0);
    {
      double Mp[TG_MAXQ * TG_MAXQ], bp[TG_MAXQ], pp[TG_MAXC], vp[TG_MAXC];
      double Jp[TG_MAXC * TG_MAXQ], Dp[TG_MAXC * TG_MAXQ], Xp[3 * GM_MAX_BODIES],
          Vp[3 * GM_MAX_BODIES], X1[3 * GM_MAX_BODIES], V1[3 * GM_MAX_BODIES], cp[4], c1[4],
          Ep[2], E1[2];
      d->plant(x.q, x.qd, p, Mp, bp, pp, vp, Jp, Dp, Xp, Vp, cp, Ep);
      d->bodies(x.q, x.qd, p, X1, V1);
      d->com(x.q, x.qd, p, c1);
      d->energy(x.q, x.qd, p, E1);
      tg_compare("plant M", name, Mp, M, n * n, n, 1e-14, 0);
      tg_compare("plant bias", name, bp, b, n, 0, 1e-14, 1e-14);
      tg_compare("plant pos", name, pp, pos, nr, 0, 1e-15, 0);
      tg_compare("plant vel", name, vp, vel, nr, 0, 1e-15, 0);
      tg_compare("plant J", name, Jp, J, nr * n, n, 1e-15, 0);
      tg_compare("plant D", name, Dp, D, nr * n, n, 1e-15, 0);
      tg_compare("plant X", name, Xp, X1, 3 * d->nbody, 0, 1e-15, 0);
      tg_compare("plant V", name, Vp, V1, 3 * d->nbody, 0, 1e-15, 0);
      tg_compare("plant com", name, cp, c1, 4, 0, 1e-15, 0);
      tg_compare("plant energy", name, Ep, E1, 2, 0, 1e-15, 0);
      /* plant_step: the same outputs without D and E */
      double Ms[TG_MAXQ * TG_MAXQ], bs[TG_MAXQ], ps[TG_MAXC], vs[TG_MAXC];
      double Js[TG_MAXC * TG_MAXQ], Xs[3 * GM_MAX_BODIES], Vs[3 * GM_MAX_BODIES], cs[4];
      d->plant_step(x.q, x.qd, p, Ms, bs, ps, vs, Js, Xs, Vs, cs);
      tg_compare("plant_step M", name, Ms, M, n * n, n, 1e-14, 0);
      tg_compare("plant_step bias", name, bs, b, n, 0, 1e-14, 1e-14);
      tg_compare("plant_step pos", name, ps, pos, nr, 0, 1e-15, 0);
      tg_compare("plant_step vel", name, vs, vel, nr, 0, 1e-15, 0);
      tg_compare("plant_step J", name, Js, J, nr * n, n, 1e-15, 0);
      tg_compare("plant_step X", name, Xs, X1, 3 * d->nbody, 0, 1e-15, 0);
      tg_compare("plant_step V", name, Vs, V1, 3 * d->nbody, 0, 1e-15, 0);
      tg_compare("plant_step com", name, cs, c1, 4, 0, 1e-15, 0);
    }

    /* energy and momentum against M and COM */
    double E[2], h[3], c[4];
    d->energy(x.q, x.qd, p, E);
    d->momentum(x.q, x.qd, p, h);
    d->com(x.q, x.qd, p, c);
    double ke = 0;
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++)
        ke += 0.5 * x.qd[i] * M[i * n + j] * x.qd[j];
    if (!tg_close(E[0], ke, 1e-10, 1e-12))
      tg_fail("%s: state %d: kinetic energy %.17g vs qd^T M qd / 2 = %.17g", name, s, E[0], ke);
    if (!tg_close(h[0], total_mass * c[2], 1e-10, 1e-12) ||
        !tg_close(h[1], total_mass * c[3], 1e-10, 1e-12))
      tg_fail("%s: state %d: momentum (%g, %g) vs m v_com (%g, %g)", name, s, h[0], h[1],
              total_mass * c[2], total_mass * c[3]);
    /* potential energy: sum m g y of the model's bodies, from the frames */
    double F[3 * GM_MAX_BODIES], pe = 0;
    d->frames(x.q, p, F);
    for (int k = 0; k < t.m.nbody; k++) {
      const gm_body *bk = &t.m.bodies[k];
      double ph = F[3 * k + 2];
      double y = F[3 * k + 1] + sin(ph) * bk->com[0] + cos(ph) * bk->com[1];
      pe += bk->mass * t.m.sim.gravity * y;
    }
    if (!tg_close(E[1], pe, 1e-10, 1e-10))
      tg_fail("%s: state %d: potential energy %.17g vs sum m g y over model bodies %.17g",
              name, s, E[1], pe);
  }
  if (tg_failures == fails0)
    printf("%s: %d states: M symmetric positive definite (smallest Cholesky pivot %.3g), "
           "fwd, residual, genforce, contact, energy, momentum consistent\n",
           name, NSTATE, minpiv_all);
}

/* Baked code equals symbolic code at the model's numbers. */
static void check_baked(const char *src, const char *sym, const char *baked)
{
  static tg_model t;
  const gen_desc *db = gen_builtin_find_name(baked);
  if (!db) { /* generated/CMakeLists.txt builds it whenever models/normal.yaml exists */
    tg_fail("%s: not among the built-in models", baked);
    return;
  }
  if (tg_load(&t, src, sym) != 0) {
    tg_fail("%s: cannot load", sym);
    return;
  }
  const gen_desc *d = t.d;
  int n = d->nq;
  if (db->nq != n || db->structure_hash != d->structure_hash || !db->baked)
    tg_fail("%s: descriptor does not match %s", baked, sym);
  if (db->dRdq_nnz > d->dRdq_nnz)
    tg_fail("%s: baked pattern larger than symbolic", baked);
  for (int s = 0; s < 200; s++) {
    tg_state x;
    tg_random_state(d, &x);
    double a[TG_MAXQ * TG_MAXQ], b[TG_MAXQ * TG_MAXQ];
    d->mass(x.q, t.p, a);
    db->mass(x.q, NULL, b);
    tg_compare("baked M", baked, b, a, n * n, n, 1e-12, 1e-12);
    d->fwd(x.q, x.qd, t.p, x.tau, x.f, a);
    db->fwd(x.q, x.qd, NULL, x.tau, x.f, b);
    tg_compare("baked fwd", baked, b, a, n, 0, 1e-9, 1e-9);
    double R[TG_MAXQ], dq[TG_MAXQ * TG_MAXQ], dqd[TG_MAXQ * TG_MAXQ];
    double Rb[TG_MAXQ], dqb[TG_MAXQ * TG_MAXQ], dqdb[TG_MAXQ * TG_MAXQ];
    d->residual_jac(x.q, x.qd, x.qdd, t.p, x.tau, x.f, R, dq, dqd);
    db->residual_jac(x.q, x.qd, x.qdd, NULL, x.tau, x.f, Rb, dqb, dqdb);
    tg_compare("baked R", baked, Rb, R, n, 0, 1e-10, 1e-9);
    tg_csc_dense(n, d->dRdq_colptr, d->dRdq_rowind, dq, a);
    tg_csc_dense(n, db->dRdq_colptr, db->dRdq_rowind, dqb, b);
    tg_compare("baked dRdq", baked, b, a, n * n, n, 1e-10, 1e-9);
    tg_csc_dense(n, d->dRdqd_colptr, d->dRdqd_rowind, dqd, a);
    tg_csc_dense(n, db->dRdqd_colptr, db->dRdqd_rowind, dqdb, b);
    tg_compare("baked dRdqd", baked, b, a, n * n, n, 1e-10, 1e-9);
  }
  printf("%s: equals %s at the model's numbers\n", baked, sym);
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: test_gen_outputs SOURCE_DIR [model ...]\n");
    return 2;
  }
  if (argc > 2) {
    for (int i = 2; i < argc; i++)
      check_model(argv[1], argv[i]);
  } else {
    for (int i = 0; gen_builtin_models[i]; i++)
      if (!gen_builtin_models[i]->baked)
        check_model(argv[1], gen_builtin_models[i]->name);
    check_baked(argv[1], "normal", "normal_baked");
  }
  if (tg_failures) {
    fprintf(stderr, "%d failure(s)\n", tg_failures);
    return 1;
  }
  return 0;
}
