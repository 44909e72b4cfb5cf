/* rt_plant_gen.c — the plant on the generator's emitted code (gen_desc.h).
 *
 * The generated descriptor is found in the built-in registry by the model's
 * structure hash; its parameter vector is filled from the model by name
 * (gen_params_fill), so a model whose numbers changed still uses it.  The
 * numeric plant is built alongside for the bookkeeping tables (coordinate
 * kinds, body and contact numbering), and the generated numbering is mapped
 * onto it by names and body indices.
 */
#include "rt_plant.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gen_desc.h"

/* full = 1: every output (plant); 0: without D and the energies
   (plant_step; has_dvel = 0, ke = pe = NaN) */
static int gen_eval_kind(const rt_plant *p, const double *q, const double *qd, rt_plant_out *o,
                         int full)
{
  const rt_plant_genmap *g = &p->gen;
  const gen_desc *d = g->desc;
  const int n = p->nq, nc = p->ncontact, nb = p->nbody;
  double pos_g[2 * RT_PLANT_MAXC], vel_g[2 * RT_PLANT_MAXC];
  double J_g[2 * RT_PLANT_MAXC * RT_PLANT_MAXQ], D_g[2 * RT_PLANT_MAXC * RT_PLANT_MAXQ];
  double X[3 * RT_PLANT_MAXB], V[3 * RT_PLANT_MAXB], c[4], E[2] = {NAN, NAN};
  if (!full && !d->plant_step)
    full = 1;
  /* one call: the trigonometry and kinematics are shared by every output;
     M is n x n row-major like o->M, so it is written in place, and so are the
     contact outputs when the numberings agree (cpos / cvel are [c][2] like
     the generated pos / vel, cJ / cD rows of n like J / D) */
  const int same = g->contact_same;
  double *pos = same ? &o->cpos[0][0] : pos_g, *vel = same ? &o->cvel[0][0] : vel_g;
  double *J = same ? o->cJ : J_g, *D = same ? o->cD : D_g;
  if (full)
    d->plant(q, qd, g->p, o->M, o->bias, pos, vel, J, D, X, V, c, E);
  else
    d->plant_step(q, qd, g->p, o->M, o->bias, pos, vel, J, X, V, c);
  if (!same)
    for (int k = 0; k < nc; k++) {
      const int gk = g->contact[k];
      for (int a = 0; a < 2; a++) {
        o->cpos[k][a] = pos[2 * gk + a];
        o->cvel[k][a] = vel[2 * gk + a];
        const double *Jr = J + (size_t)(2 * gk + a) * n; /* short rows: a loop, not memcpy */
        double *Jo = RT_PLANT_CJ(o, n, k, a);
        for (int j = 0; j < n; j++)
          Jo[j] = Jr[j];
        if (full)
          memcpy(RT_PLANT_CD(o, n, k, a), D + (size_t)(2 * gk + a) * n,
                 sizeof(double) * (size_t)n);
      }
    }
  for (int e = 0; e < nb; e++) {
    const int ge = g->body[e];
    o->body_com[e][0] = X[3 * ge];
    o->body_com[e][1] = X[3 * ge + 1];
    o->phi[e] = X[3 * ge + 2];
    o->omega[e] = V[3 * ge + 2];
    if (e == 0) {
      o->trunk_com[0] = X[3 * ge];
      o->trunk_com[1] = X[3 * ge + 1];
      o->trunk_comv[0] = V[3 * ge];
      o->trunk_comv[1] = V[3 * ge + 1];
    }
  }
  o->com[0] = c[0];
  o->com[1] = c[1];
  o->comv[0] = c[2];
  o->comv[1] = c[3];
  o->ke = E[0];
  o->pe = E[1];
  o->has_dvel = full;
  for (int j = 0; j < n; j++) {
    o->q[j] = q[j];
    o->qd[j] = qd[j];
  }
  return 0;
}

static int gen_eval(const rt_plant *p, const double *q, const double *qd, rt_plant_out *o)
{
  return gen_eval_kind(p, q, qd, o, 1);
}

static int gen_eval_step(const rt_plant *p, const double *q, const double *qd, rt_plant_out *o)
{
  return gen_eval_kind(p, q, qd, o, 0);
}

int rt_plant_generated(rt_plant *p, const gm_model *m, char *err, size_t errlen)
{
  const gen_desc *d = gen_builtin_find(gen_structure_hash(m));
  if (!d)
    return 1;
  if (rt_plant_numeric(p, m, err, errlen))
    return -1;
  rt_plant_genmap *g = &p->gen;
  if (d->nq != p->nq || d->ncontact != p->ncontact || d->nbody != p->nbody ||
      d->nweld != p->nheld || d->np > RT_PLANT_MAXP) {
    snprintf(err, errlen,
             "%s: generated model '%s' does not match (nq %d/%d, contacts %d/%d, bodies "
             "%d/%d, welds %d/%d, np %d)",
             m->path, d->name, d->nq, p->nq, d->ncontact, p->ncontact, d->nbody, p->nbody,
             d->nweld, p->nheld, d->np);
    return -1;
  }
  for (int i = 3; i < p->nq; i++)
    if (d->q_body[i] != p->cgm[i]) {
      snprintf(err, errlen, "%s: generated coordinate %d (%s) is not the plant's", m->path, i,
               d->q_names[i]);
      return -1;
    }
  for (int k = 0; k < p->ncontact; k++) {
    g->contact[k] = -1;
    for (int j = 0; j < d->ncontact; j++)
      if (!strcmp(d->contact_names[j], m->contacts[k].name))
        g->contact[k] = j;
    if (g->contact[k] < 0) {
      snprintf(err, errlen, "%s: contact %s missing in the generated model", m->path,
               m->contacts[k].name);
      return -1;
    }
  }
  g->contact_same = 1;
  for (int k = 0; k < p->ncontact; k++)
    if (g->contact[k] != k)
      g->contact_same = 0;
  for (int e = 0; e < p->nbody; e++) {
    g->body[e] = -1;
    for (int j = 0; j < d->nbody; j++)
      if (d->body_frame[j] == p->body_gm[e])
        g->body[e] = j;
    if (g->body[e] < 0) {
      snprintf(err, errlen, "%s: body %s missing in the generated model", m->path,
               m->bodies[p->body_gm[e]].name);
      return -1;
    }
  }
  for (int h = 0; h < p->nheld; h++) {
    g->weld[h] = -1;
    for (int j = 0; j < d->nweld; j++)
      if (d->weld_frame[j] == p->held_gm[h])
        g->weld[h] = j;
    if (g->weld[h] < 0) {
      snprintf(err, errlen, "%s: weld %s missing in the generated model", m->path,
               m->bodies[p->held_gm[h]].joint_name);
      return -1;
    }
  }
  if (gen_params_fill(d, m, g->p, err, errlen))
    return -1;
  g->np = d->np;
  g->desc = d;
  p->impl = d;
  snprintf(p->kind, sizeof p->kind, "generated");
  p->eval = gen_eval;
  p->eval_step = gen_eval_step;
  return 0;
}

double rt_plant_gen_weld_torque(const rt_plant *p, const rt_plant_out *o, int h,
                                const double *qdd, const double (*f)[2])
{
  const rt_plant_genmap *g = &p->gen;
  const gen_desc *d = g->desc;
  double F[2 * RT_PLANT_MAXC], tw[4];
  for (int k = 0; k < p->ncontact; k++) {
    F[2 * g->contact[k]] = f[k][0];
    F[2 * g->contact[k] + 1] = f[k][1];
  }
  d->weld(o->q, o->qd, qdd, g->p, F, tw);
  return tw[g->weld[h]];
}

int rt_plant_gen_kin(const rt_plant *p, const double *q, const double *qd, rt_plant_out *o)
{
  const rt_plant_genmap *g = &p->gen;
  const gen_desc *d = g->desc;
  double X[3 * RT_PLANT_MAXB], V[3 * RT_PLANT_MAXB], c[4];
  d->bodies(q, qd, g->p, X, V);
  for (int e = 0; e < p->nbody; e++) {
    const int ge = g->body[e];
    o->body_com[e][0] = X[3 * ge];
    o->body_com[e][1] = X[3 * ge + 1];
    o->phi[e] = X[3 * ge + 2];
    o->omega[e] = V[3 * ge + 2];
    if (e == 0) {
      o->trunk_com[0] = X[3 * ge];
      o->trunk_com[1] = X[3 * ge + 1];
      o->trunk_comv[0] = V[3 * ge];
      o->trunk_comv[1] = V[3 * ge + 1];
    }
  }
  d->com(q, qd, g->p, c);
  o->com[0] = c[0];
  o->com[1] = c[1];
  o->comv[0] = c[2];
  o->comv[1] = c[3];
  double pos[2 * RT_PLANT_MAXC];
  d->contact_pos(q, g->p, pos);
  for (int k = 0; k < p->ncontact; k++) {
    o->cpos[k][0] = pos[2 * g->contact[k]];
    o->cpos[k][1] = pos[2 * g->contact[k] + 1];
  }
  return 0;
}

int rt_plant_gen_dres(const rt_plant *p, const double *q, const double *qd, const double *qdd,
                      const double *tau, const double (*f)[2], double *dRdq, double *dRdqd)
{
  const rt_plant_genmap *g = &p->gen;
  const gen_desc *d = g->desc;
  const int n = p->nq;
  double F[2 * RT_PLANT_MAXC], R[RT_PLANT_MAXQ];
  double vq[RT_PLANT_MAXQ * RT_PLANT_MAXQ], vqd[RT_PLANT_MAXQ * RT_PLANT_MAXQ];
  if (d->dRdq_nnz > RT_PLANT_MAXQ * RT_PLANT_MAXQ || d->dRdqd_nnz > RT_PLANT_MAXQ * RT_PLANT_MAXQ)
    return 1;
  for (int k = 0; k < p->ncontact; k++) {
    F[2 * g->contact[k]] = f[k][0];
    F[2 * g->contact[k] + 1] = f[k][1];
  }
  d->residual_jac(q, qd, qdd, g->p, tau, F, R, vq, vqd);
  memset(dRdq, 0, sizeof(double) * (size_t)(n * n));
  memset(dRdqd, 0, sizeof(double) * (size_t)(n * n));
  for (int j = 0; j < n; j++) {
    for (int k = d->dRdq_colptr[j]; k < d->dRdq_colptr[j + 1]; k++)
      dRdq[d->dRdq_rowind[k] * n + j] = vq[k];
    for (int k = d->dRdqd_colptr[j]; k < d->dRdqd_colptr[j + 1]; k++)
      dRdqd[d->dRdqd_rowind[k] * n + j] = vqd[k];
  }
  return 0;
}
