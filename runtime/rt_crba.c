/* rt_crba.c — numeric planar multibody dynamics straight from gm_model.
 *
 * Independent of the generator: it is the oracle the generated equations are
 * tested against, and a plant the simulation can run on by itself.
 *
 * Method.  Welded bodies without weld_reaction are lumped into their parent
 * (mass, COM and inertia combined by the parallel-axis theorem).  Each
 * remaining ("effective") body e has an absolute angle phi_e, origin o_e,
 * COM p_e.  Every angular coordinate k (root pitch or a joint) rotates all
 * bodies below it about its joint point o_k, so the Jacobians are
 *     d p / d qd_x = (1,0),  d p / d qd_y = (0,1),
 *     d p / d qd_k = ez x (p - o_k)        (k an ancestor joint of the body),
 *     d phi / d qd_k = 1.
 * The composite inertia is M = sum_e m_e Jp_e^T Jp_e + I_e Jw_e^T Jw_e, and
 * the bias is the generalised force of the velocity-product accelerations
 * (qdd = 0) plus gravity: bias = sum_e Jp_e^T m_e (a0_e + g ey), where a0 is
 * propagated down the tree as a0_child = a0_parent - w_parent^2 r (planar
 * bodies have no velocity-product angular acceleration).  This is the same
 * M qdd + bias that Newton-Euler gives, in O(nb n^2), cheap at n ~ 10.
 */
#include "rt_plant.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int rt_crba_eval(const rt_plant *p, const double *q, const double *qd, rt_plant_out *o);

static void rot(double a, const double v[2], double out[2])
{
  const double c = cos(a), s = sin(a);
  out[0] = c * v[0] - s * v[1];
  out[1] = s * v[0] + c * v[1];
}

int rt_plant_numeric(rt_plant *p, const gm_model *m, char *err, size_t errlen)
{
  memset(p, 0, sizeof *p);
  p->model = m;
  snprintf(p->kind, sizeof p->kind, "numeric");
  rt_crba_model *n = &p->num;
  if (m->nbody < 1 || m->nbody > GM_MAX_BODIES) {
    snprintf(err, errlen, "%s: %d bodies (1 to %d)", m->path, m->nbody, GM_MAX_BODIES);
    return -1;
  }
  if (m->bodies[0].joint != GM_JOINT_ROOT) { /* gait generate and inspect take the others */
    snprintf(err, errlen, "%s:%d: %s: the walking runtime needs a free root (joint type root: "
             "x, y, pitch); this model's root is a %s joint", m->path, m->bodies[0].line,
             m->bodies[0].name, gm_joint_type_name(m->bodies[0].joint));
    return -1;
  }
  /* Per gm body: effective body and the transform body frame -> eff frame. */
  int eff[GM_MAX_BODIES];
  double tang[GM_MAX_BODIES], tpos[GM_MAX_BODIES][2];
  int ne = 0;
  double msum[RT_PLANT_MAXB] = {0}, mc[RT_PLANT_MAXB][2] = {{0}};
  for (int b = 0; b < m->nbody; b++) {
    const gm_body *B = &m->bodies[b];
    int lumped = (B->joint == GM_JOINT_WELD && !B->weld_reaction);
    if (b > 0 && (B->parent < 0 || B->parent >= b)) {
      snprintf(err, errlen, "%s: body %s: parent must come first", m->path, B->name);
      return -1;
    }
    if (lumped) {
      int pb = B->parent;
      eff[b] = eff[pb];
      double r[2];
      rot(tang[pb], B->joint_pos, r);
      tpos[b][0] = tpos[pb][0] + r[0];
      tpos[b][1] = tpos[pb][1] + r[1];
      tang[b] = tang[pb] + B->weld_angle;
    } else {
      if (ne >= RT_PLANT_MAXB) {
        snprintf(err, errlen, "%s: more than %d moving bodies", m->path, RT_PLANT_MAXB);
        return -1;
      }
      int e = ne++;
      eff[b] = e;
      tang[b] = 0.0;
      tpos[b][0] = tpos[b][1] = 0.0;
      p->body_gm[e] = b;
      if (b == 0) {
        n->parent[e] = -1;
        n->coord[e] = 2;
        n->aoff[e] = 0.0;
      } else {
        int pb = B->parent;
        n->parent[e] = eff[pb];
        double r[2];
        rot(tang[pb], B->joint_pos, r);
        n->jpos[e][0] = tpos[pb][0] + r[0];
        n->jpos[e][1] = tpos[pb][1] + r[1];
        n->aoff[e] = tang[pb];
        n->coord[e] = 2 + e;
      }
    }
    /* mass and first moment in the effective frame */
    double c[2];
    rot(tang[b], B->com, c);
    c[0] += tpos[b][0];
    c[1] += tpos[b][1];
    int e = eff[b];
    msum[e] += B->mass;
    mc[e][0] += B->mass * c[0];
    mc[e][1] += B->mass * c[1];
  }
  for (int e = 0; e < ne; e++) {
    n->mass[e] = msum[e];
    n->com[e][0] = mc[e][0] / msum[e];
    n->com[e][1] = mc[e][1] / msum[e];
  }
  for (int b = 0; b < m->nbody; b++) {
    const gm_body *B = &m->bodies[b];
    int e = eff[b];
    double c[2];
    rot(tang[b], B->com, c);
    double dx = c[0] + tpos[b][0] - n->com[e][0], dy = c[1] + tpos[b][1] - n->com[e][1];
    n->izz[e] += B->izz + B->mass * (dx * dx + dy * dy);
    p->total_mass += B->mass;
  }
  p->nbody = ne;
  n->nfull = 3 + ne - 1;
  if (n->nfull > RT_PLANT_MAXQ) {
    snprintf(err, errlen, "%s: more than %d coordinates", m->path, RT_PLANT_MAXQ);
    return -1;
  }
  /* free / held coordinates */
  int nf = 0, nh = 0;
  for (int k = 0; k < n->nfull; k++) {
    rt_coord_kind kind;
    int gb = -1, e = -1;
    if (k < 3) {
      kind = (rt_coord_kind)k;
      gb = 0;
      e = (k == 2) ? 0 : -1;
    } else {
      e = k - 2;
      gb = p->body_gm[e];
      const gm_body *B = &m->bodies[gb];
      kind = B->joint == GM_JOINT_DRIVEN    ? RT_COORD_DRIVEN
             : B->joint == GM_JOINT_PASSIVE ? RT_COORD_PASSIVE
                                            : RT_COORD_HELD;
    }
    if (kind == RT_COORD_HELD) {
      if (nh >= 4) {
        snprintf(err, errlen, "%s: more than 4 welds with reaction", m->path);
        return -1;
      }
      p->held_gm[nh] = gb;
      p->held_value[nh] = m->bodies[gb].weld_angle;
      n->free_of_full[k] = -(nh + 1);
      nh++;
    } else {
      n->free_of_full[k] = nf;
      n->full_of_free[nf] = k;
      p->ckind[nf] = kind;
      p->cbody[nf] = e;
      p->cgm[nf] = gb;
      nf++;
    }
  }
  /* held coordinates: aoff already includes the parent welds; the held value
     is the weld angle itself, entered as q below. */
  p->nq = nf;
  p->nheld = nh;
  for (int e = 0; e < ne; e++) {
    memset(n->anc[e], 0, sizeof n->anc[e]);
    for (int a = e; a >= 0; a = n->parent[a])
      n->anc[e][a] = 1;
  }
  p->ncontact = m->ncontact;
  for (int c = 0; c < m->ncontact; c++) {
    int b = m->contacts[c].body;
    int e = eff[b];
    double r[2];
    rot(tang[b], m->contacts[c].pos, r);
    n->cpos[c][0] = tpos[b][0] + r[0];
    n->cpos[c][1] = tpos[b][1] + r[1];
    p->contact_body[c] = e;
    p->foot_of_contact[c] = m->bodies[b].side;
  }
  p->gravity = m->sim.gravity;
  p->eval = NULL; /* set below */


  p->eval = rt_crba_eval;
  return 0;
}

/* Full-coordinate forward kinematics and dynamics. */
int rt_crba_eval(const rt_plant *p, const double *q, const double *qd, rt_plant_out *o)
{
  const rt_crba_model *n = &p->num;
  const int nb = p->nbody, nfull = n->nfull, nf = p->nq;
  double Q[RT_PLANT_MAXQ], QD[RT_PLANT_MAXQ];
  for (int k = 0; k < nfull; k++) {
    int f = n->free_of_full[k];
    if (f >= 0) {
      Q[k] = q[f];
      QD[k] = qd[f];
    } else {
      Q[k] = p->held_value[-f - 1];
      QD[k] = 0.0;
    }
  }
  double org[RT_PLANT_MAXB][2], vo[RT_PLANT_MAXB][2], a0[RT_PLANT_MAXB][2];
  double phi[RT_PLANT_MAXB], w[RT_PLANT_MAXB];
  for (int e = 0; e < nb; e++) {
    int pa = n->parent[e];
    if (pa < 0) {
      org[e][0] = Q[0];
      org[e][1] = Q[1];
      vo[e][0] = QD[0];
      vo[e][1] = QD[1];
      a0[e][0] = a0[e][1] = 0.0;
      phi[e] = Q[2];
      w[e] = QD[2];
    } else {
      double r[2];
      rot(phi[pa], n->jpos[e], r);
      org[e][0] = org[pa][0] + r[0];
      org[e][1] = org[pa][1] + r[1];
      vo[e][0] = vo[pa][0] - w[pa] * r[1];
      vo[e][1] = vo[pa][1] + w[pa] * r[0];
      a0[e][0] = a0[pa][0] - w[pa] * w[pa] * r[0];
      a0[e][1] = a0[pa][1] - w[pa] * w[pa] * r[1];
      phi[e] = phi[pa] + n->aoff[e] + Q[n->coord[e]];
      w[e] = w[pa] + QD[n->coord[e]];
    }
  }
  /* full M and bias */
  double Mf[RT_PLANT_MAXQ][RT_PLANT_MAXQ];
  double bf[RT_PLANT_MAXQ];
  memset(Mf, 0, sizeof Mf);
  memset(bf, 0, sizeof bf);
  const double g = p->gravity;
  double mtot = 0, com[2] = {0, 0}, comv[2] = {0, 0};
  double ke = 0, pe = 0;
  for (int e = 0; e < nb; e++) {
    double r[2];
    rot(phi[e], n->com[e], r);
    double pc[2] = {org[e][0] + r[0], org[e][1] + r[1]};
    double vc[2] = {vo[e][0] - w[e] * r[1], vo[e][1] + w[e] * r[0]};
    double ac[2] = {a0[e][0] - w[e] * w[e] * r[0], a0[e][1] - w[e] * w[e] * r[1]};
    /* Jacobian of the COM: columns over full coordinates */
    double Jx[RT_PLANT_MAXQ], Jy[RT_PLANT_MAXQ], Jw[RT_PLANT_MAXQ];
    memset(Jx, 0, sizeof(double) * nfull);
    memset(Jy, 0, sizeof(double) * nfull);
    memset(Jw, 0, sizeof(double) * nfull);
    Jx[0] = 1.0;
    Jy[1] = 1.0;
    for (int a = 0; a < nb; a++) {
      if (!n->anc[e][a])
        continue;
      int k = n->coord[a];
      Jx[k] = -(pc[1] - org[a][1]);
      Jy[k] = pc[0] - org[a][0];
      Jw[k] = 1.0;
    }
    const double me = n->mass[e], Ie = n->izz[e];
    for (int i = 0; i < nfull; i++) {
      if (Jx[i] == 0.0 && Jy[i] == 0.0 && Jw[i] == 0.0)
        continue;
      for (int j = 0; j <= i; j++)
        Mf[i][j] += me * (Jx[i] * Jx[j] + Jy[i] * Jy[j]) + Ie * Jw[i] * Jw[j];
      bf[i] += me * (Jx[i] * ac[0] + Jy[i] * (ac[1] + g));
    }
    mtot += me;
    com[0] += me * pc[0];
    com[1] += me * pc[1];
    comv[0] += me * vc[0];
    comv[1] += me * vc[1];
    ke += 0.5 * (me * (vc[0] * vc[0] + vc[1] * vc[1]) + Ie * w[e] * w[e]);
    pe += me * g * pc[1];
    o->phi[e] = phi[e];
    o->omega[e] = w[e];
    o->body_com[e][0] = pc[0];
    o->body_com[e][1] = pc[1];
    if (e == 0) {
      o->trunk_com[0] = pc[0];
      o->trunk_com[1] = pc[1];
      o->trunk_comv[0] = vc[0];
      o->trunk_comv[1] = vc[1];
    }
  }
  for (int i = 0; i < nfull; i++)
    for (int j = i + 1; j < nfull; j++)
      Mf[i][j] = Mf[j][i];
  for (int i = 0; i < nfull; i++) {
    int fi = n->free_of_full[i];
    if (fi >= 0) {
      for (int j = 0; j < nfull; j++) {
        int fj = n->free_of_full[j];
        if (fj >= 0)
          o->M[fi * nf + fj] = Mf[i][j];
      }
      o->bias[fi] = bf[i];
    } else {
      int h = -fi - 1;
      for (int j = 0; j < nfull; j++) {
        int fj = n->free_of_full[j];
        if (fj >= 0)
          o->held_M[h][fj] = Mf[i][j];
      }
      o->held_bias[h] = bf[i];
    }
  }
  o->com[0] = com[0] / mtot;
  o->com[1] = com[1] / mtot;
  o->comv[0] = comv[0] / mtot;
  o->comv[1] = comv[1] / mtot;
  o->ke = ke;
  o->pe = pe;
  o->has_dvel = 0;
  /* contact points */
  for (int c = 0; c < p->ncontact; c++) {
    int e = p->contact_body[c];
    double r[2];
    rot(phi[e], n->cpos[c], r);
    double pc[2] = {org[e][0] + r[0], org[e][1] + r[1]};
    o->cpos[c][0] = pc[0];
    o->cpos[c][1] = pc[1];
    o->cvel[c][0] = vo[e][0] - w[e] * r[1];
    o->cvel[c][1] = vo[e][1] + w[e] * r[0];
    double *cjx = RT_PLANT_CJ(o, nf, c, 0), *cjy = RT_PLANT_CJ(o, nf, c, 1);
    for (int j = 0; j < nf; j++)
      cjx[j] = cjy[j] = 0.0;
    for (int h = 0; h < p->nheld; h++)
      o->held_cJ[c][0][h] = o->held_cJ[c][1][h] = 0.0;
    cjx[n->free_of_full[0]] = 1.0;
    cjy[n->free_of_full[1]] = 1.0;
    for (int a = 0; a < nb; a++) {
      if (!n->anc[e][a])
        continue;
      int k = n->coord[a];
      double jx = -(pc[1] - org[a][1]), jy = pc[0] - org[a][0];
      int f = n->free_of_full[k];
      if (f >= 0) {
        cjx[f] = jx;
        cjy[f] = jy;
      } else {
        o->held_cJ[c][0][-f - 1] = jx;
        o->held_cJ[c][1][-f - 1] = jy;
      }
    }
  }
  return 0;
}

int rt_plant_coord(const rt_plant *p, const char *joint_name)
{
  for (int i = 3; i < p->nq; i++)
    if (!strcmp(p->model->bodies[p->cgm[i]].joint_name, joint_name))
      return i;
  return -1;
}

double rt_plant_gen_weld_torque(const rt_plant *p, const rt_plant_out *o, int h,
                                const double *qdd, const double (*f)[2]);

double rt_plant_weld_torque(const rt_plant *p, const rt_plant_out *o, int h,
                            const double *qdd, const double (*f)[2])
{
  if (p->gen.desc)
    return rt_plant_gen_weld_torque(p, o, h, qdd, f);
  double t = o->held_bias[h];
  for (int j = 0; j < p->nq; j++)
    t += o->held_M[h][j] * qdd[j];
  for (int c = 0; c < p->ncontact; c++)
    t -= o->held_cJ[c][0][h] * f[c][0] + o->held_cJ[c][1][h] * f[c][1];
  /* The weld holds the coordinate: the reaction it supplies equals what the
     unconstrained equation would lack. */
  return t;
}
