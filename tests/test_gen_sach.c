/* test_gen_sach.c — the SACH weld reaction torque, two independent ways.
 *
 * 1. Free virtual coordinate: a twin of the SACH model whose ankles are
 *    passive joints with no spring (so the ankle angle is a real coordinate),
 *    derived on its own and evaluated with the interpreter (gen_eval).  Held
 *    at the weld angle with zero ankle rate and acceleration, the twin's
 *    ankle residual row with zero ankle torque is the torque the weld must
 *    carry, and its other rows are the SACH residual.
 * 2. Newton-Euler on each foot, from the emitted kinematics only: with the
 *    foot's COM acceleration and angular acceleration by central differences
 *    of `bodies` along the motion, the ankle point from `frames` and the
 *    contact points from `contact_pos`, the torque on the foot about the
 *    ankle A is
 *      tw = I alpha + (r_g - A) x m (a_g + g e_y) - sum_c (r_c - A) x f_c.
 * Both must equal sach_weld (sign: the torque the weld exerts on the foot,
 * CCW positive).
 * usage: test_gen_sach SOURCE_DIR */
#include "gen_expr.h"
#include "test_gen_common.h"

typedef struct vals {
  const double *q, *qd, *qdd, *p, *tau, *f;
} vals;

static double symval(void *user, int family, uint32_t index)
{
  const vals *v = user;
  switch (family) {
  case GEN_FAM_Q: return v->q[index];
  case GEN_FAM_QD: return v->qd[index];
  case GEN_FAM_QDD: return v->qdd[index];
  case GEN_FAM_P: return v->p[index];
  case GEN_FAM_TAU: return v->tau[index];
  case GEN_FAM_F: return v->f[index];
  default: return NAN;
  }
}

static double cross(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: test_gen_sach SOURCE_DIR\n");
    return 2;
  }
  static tg_model t;
  if (tg_load(&t, argv[1], "sach") != 0)
    return 1;
  const gen_desc *d = t.d;
  const int n = d->nq, nc = d->ncontact;
  if (d->nweld < 1) {
    fprintf(stderr, "sach: no reaction welds\n");
    return 1;
  }

  /* The twin: reaction welds become free passive joints. */
  static gm_model twin;
  twin = t.m;
  for (int w = 0; w < d->nweld; w++) {
    gm_body *b = &twin.bodies[d->weld_frame[w]];
    b->joint = GM_JOINT_PASSIVE;
    b->weld_reaction = 0;
    b->spring_k = b->spring_c = 0;
  }
  char err[1024];
  gen_graph *g = gen_graph_new(0);
  gen_mech s;
  if (gen_mech_derive(&s, g, &twin, err, sizeof err) != 0) {
    fprintf(stderr, "twin: %s\n", err);
    return 1;
  }
  const gen_layout *L = &s.L;
  /* coordinate map: sach index -> twin index; twin index of each weld */
  int map[TG_MAXQ], wq[GM_MAX_BODIES];
  for (int i = 0; i < n; i++) {
    map[i] = -1;
    for (int j = 0; j < L->nq; j++)
      if (!strcmp(d->q_names[i], L->q_names[j]))
        map[i] = j;
    if (map[i] < 0) {
      fprintf(stderr, "twin has no coordinate %s\n", d->q_names[i]);
      return 1;
    }
  }
  for (int w = 0; w < d->nweld; w++)
    wq[w] = L->frame_q[d->weld_frame[w]];
  double pt[GEN_MAXP];
  for (int i = 0; i < L->np; i++)
    if (gen_param_value(&twin, L->p_names[i], &pt[i]) != 0) {
      fprintf(stderr, "twin: no value for %s\n", L->p_names[i]);
      return 1;
    }

  double worst1 = 0, worst2 = 0;
  for (int st = 0; st < 300; st++) {
    tg_state x;
    tg_random_state(d, &x);
    double tw[GM_MAX_BODIES], R[TG_MAXQ];
    d->weld(x.q, x.qd, x.qdd, t.p, x.f, tw);
    d->residual(x.q, x.qd, x.qdd, t.p, x.tau, x.f, R);

    /* 1: the twin, held at the weld angle */
    double q2[TG_MAXQ] = {0}, qd2[TG_MAXQ] = {0}, qdd2[TG_MAXQ] = {0}, tau2[TG_MAXQ] = {0};
    for (int i = 0; i < n; i++) {
      q2[map[i]] = x.q[i];
      qd2[map[i]] = x.qd[i];
      qdd2[map[i]] = x.qdd[i];
      tau2[map[i]] = x.tau[i];
    }
    for (int w = 0; w < d->nweld; w++)
      q2[wq[w]] = twin.bodies[d->weld_frame[w]].weld_angle;
    double Rt[TG_MAXQ];
    vals v = {q2, qd2, qdd2, pt, tau2, x.f};
    gen_eval(g, s.out[GEN_OUT_R], L->nq, symval, &v, Rt);
    for (int w = 0; w < d->nweld; w++) {
      double e = fabs(Rt[wq[w]] - tw[w]) / (1 + fabs(tw[w]));
      if (e > worst1)
        worst1 = e;
      if (e > 1e-10)
        tg_fail("state %d: weld %s: sach_weld %.15g, twin ankle row %.15g", st, d->weld_names[w],
                tw[w], Rt[wq[w]]);
    }
    double Rm[TG_MAXQ];
    for (int i = 0; i < n; i++)
      Rm[i] = Rt[map[i]];
    tg_compare("residual vs twin rows", "sach", R, Rm, n, 0, 1e-10, 1e-9);

    /* 2: Newton-Euler on each foot */
    const double h = 1e-5, grav = t.m.sim.gravity;
    double qa[TG_MAXQ], qda[TG_MAXQ], X[3 * GM_MAX_BODIES], V[3 * GM_MAX_BODIES];
    double Vp[3 * GM_MAX_BODIES], Vm[3 * GM_MAX_BODIES], F[3 * GM_MAX_BODIES], pos[TG_MAXC];
    for (int i = 0; i < n; i++) {
      qa[i] = x.q[i] + h * x.qd[i];
      qda[i] = x.qd[i] + h * x.qdd[i];
    }
    d->bodies(qa, qda, t.p, X, Vp);
    for (int i = 0; i < n; i++) {
      qa[i] = x.q[i] - h * x.qd[i];
      qda[i] = x.qd[i] - h * x.qdd[i];
    }
    d->bodies(qa, qda, t.p, X, Vm);
    d->bodies(x.q, x.qd, t.p, X, V);
    d->frames(x.q, t.p, F);
    d->contact_pos(x.q, t.p, pos);
    for (int w = 0; w < d->nweld; w++) {
      int k = d->weld_frame[w], b = d->frame_body[k];
      if (d->body_frame[b] != k) {
        tg_fail("weld %s: child is not its own body", d->weld_names[w]);
        continue;
      }
      /* the foot body may carry lumped parts: use the lump's mass and inertia
         from the model (here the foot alone: check) */
      int members = 0;
      for (int j = 0; j < d->nframe; j++)
        members += d->frame_body[j] == b;
      if (members != 1) {
        tg_fail("weld %s: foot carries lumped bodies; Newton-Euler check not set up", d->weld_names[w]);
        continue;
      }
      const gm_body *fb = &t.m.bodies[k];
      double ax = (Vp[3 * b] - Vm[3 * b]) / (2 * h), ay = (Vp[3 * b + 1] - Vm[3 * b + 1]) / (2 * h);
      double al = (Vp[3 * b + 2] - Vm[3 * b + 2]) / (2 * h);
      double Ax = F[3 * k], Ay = F[3 * k + 1];
      double ne = fb->izz * al + cross(X[3 * b] - Ax, X[3 * b + 1] - Ay, fb->mass * ax,
                                       fb->mass * (ay + grav));
      for (int c = 0; c < nc; c++)
        if (d->contact_body[c] == b)
          ne -= cross(pos[2 * c] - Ax, pos[2 * c + 1] - Ay, x.f[2 * c], x.f[2 * c + 1]);
      double e = fabs(ne - tw[w]) / (1 + fabs(tw[w]));
      if (e > worst2)
        worst2 = e;
      if (e > 1e-6)
        tg_fail("state %d: weld %s: sach_weld %.12g, Newton-Euler on the foot %.12g", st,
                d->weld_names[w], tw[w], ne);
    }
  }
  if (!tg_failures)
    printf("sach: %d reaction welds, 300 states: weld torque equals the free-coordinate twin "
           "(max rel. diff %.1e) and Newton-Euler on the foot (%.1e)\n",
           d->nweld, worst1, worst2);
  gen_mech_free(&s);
  gen_graph_free(g);
  if (tg_failures) {
    fprintf(stderr, "%d failure(s)\n", tg_failures);
    return 1;
  }
  return 0;
}
