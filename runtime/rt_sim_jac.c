/* rt_sim_jac.c — the Newton matrix J = dF/dy + alpha dF/dyd of the walking
 * residual (rt_sim.h) by the chain rule, on a fixed pattern (see rt_sim.h).
 *
 * Rows of F and their partials (n = nq, z the controller states, e the
 * optional force quadratures):
 *   F_q = yd_q - qd                       dq: alpha I       dqd: -I
 *   F_v = M yd_v + bias - tau - Jc^T f    dq: dR/dq - dtau/dq - Jc^T df/dq
 *                                         dqd: dR/dqd + alpha M - dtau/dqd - Jc^T df/dqd
 *                                         dz: -dtau/dz
 *   F_z = yd_z - zdot                     alpha I - dzdot/d(q, qd, z)
 *   F_e = yd_e - sum f                    alpha I - d(sum f)/d(q, qd)
 * with df/dq = df/dpos Jc + df/dvel D, df/dqd = df/dvel Jc (Jc = dpos/dq =
 * dvel/dqd and D = dvel/dq from the generated code, df/dpos and df/dvel
 * from rt_contact), dR/dq and dR/dqd from the generated residual_jac with
 * tau and f held fixed.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gen_desc.h"
#include "gen_math.h"
#include "rt_sim.h"
#include "vec_finite.h"

#define NU 11 /* controller measurements besides q, qd themselves */

static void u_get(const rt_ctrl_in *in, double u[NU])
{
  u[0] = in->pitch;
  u[1] = in->pitch_rate;
  u[2] = in->thigh[0];
  u[3] = in->thigh[1];
  u[4] = in->thigh_rate[0];
  u[5] = in->thigh_rate[1];
  u[6] = in->v_trunk;
  u[7] = in->v_com;
  u[8] = in->com_x;
  u[9] = in->ankle_x[0];
  u[10] = in->ankle_x[1];
}

static void u_set(rt_ctrl_in *in, const double u[NU])
{
  in->pitch = u[0];
  in->pitch_rate = u[1];
  in->thigh[0] = u[2];
  in->thigh[1] = u[3];
  in->thigh_rate[0] = u[4];
  in->thigh_rate[1] = u[5];
  in->v_trunk = u[6];
  in->v_com = u[7];
  in->com_x = u[8];
  in->ankle_x[0] = u[9];
  in->ankle_x[1] = u[10];
}

/* The q-partials of the measurements (u_get's order, and u[NU] = the trunk
 * COM's x) by one-sided differences of the generated kinematics in q (step
 * 1e-6 relative, truncation O(1e-6), plenty for a Newton matrix); o is the
 * plant evaluated at (q, qd). */
static void meas_diff(const rt_sim_model *sm, const rt_plant_out *o, double t, const double *q,
                      const double *qd, double duq[NU + 1][RT_PLANT_MAXQ])
{
  const int n = sm->nq;
  rt_plant_out ko;
  rt_ctrl_in in;
  double u0[NU + 1], up[NU + 1], qq[RT_PLANT_MAXQ];
  rt_sim_ctrl_in(sm, o, t, q, qd, &in);
  u_get(&in, u0);
  u0[NU] = o->trunk_com[0];
  memcpy(qq, q, sizeof(double) * (size_t)n);
  for (int j = 0; j < n; j++) {
    const double x0 = qq[j], h = 1e-6 * (1.0 + fabs(x0));
    qq[j] = x0 + h;
    const double hh = qq[j] - x0; /* the step actually taken */
    rt_plant_gen_kin(&sm->plant, qq, qd, &ko);
    rt_sim_ctrl_in(sm, &ko, t, qq, qd, &in);
    u_get(&in, up);
    up[NU] = ko.trunk_com[0];
    qq[j] = x0;
    for (int k = 0; k <= NU; k++)
      duq[k][j] = (up[k] - u0[k]) / hh;
  }
}

/* The same in closed form from the plant's outputs at (q, qd):
 *   pitch = q[2], pitch rate = qd[2]: e_2 and 0;
 *   thigh angle: the sum of its chain's coordinates (phi_dq), its rate 0;
 *   trunk COM x = q[0] + r_x, r = R(phi_0) c the trunk's rotated COM offset:
 *     e_0 - r_y e_2; its velocity qd[0] - r_y qd[2]: -r_x qd[2] e_2;
 *   ankle x = H_x - (c h_x - s h_y), c = u.(T - H) / |u|^2,
 *     s = u x (T - H) / |u|^2 (rt_sim_ctrl_in), with d(H, T)/dq the
 *     contact Jacobian rows of its two points;
 *   whole-body COM x = q[0] + sum_e [R(phi_e) L_e]_x (L_e = com_lever, rt_sim.h):
 *     e_0 - sum_e phi_dq[e] [R L_e]_y; its velocity qd[0] - sum_e w_e [R L_e]_y
 *     (w_e the body's angular velocity, which depends on qd only):
 *     -sum_e phi_dq[e] w_e [R L_e]_x.
 * rt_sim_jac_meas_check compares this with meas_diff. */
static void meas_closed(const rt_sim_model *sm, const rt_plant_out *o, const double *q,
                        const double *qd, double duq[NU + 1][RT_PLANT_MAXQ])
{
  const rt_plant *p = &sm->plant;
  const int n = sm->nq;
  (void)q; /* the state enters through the plant's outputs o */
  for (int k = 0; k <= NU; k++)
    for (int j = 0; j < n; j++)
      duq[k][j] = 0.0;
  duq[0][2] = 1.0;
  for (int s = 0; s < 2; s++)
    for (int j = 0; j < n; j++)
      duq[2 + s][j] = sm->phi_dq[sm->thigh_body[s]][j];
  double r[2];
  rt_sim_body_com_offset(sm, o, 0, r);
  duq[NU][0] = 1.0;
  duq[NU][2] = -r[1];
  duq[6][2] = -r[0] * qd[2];
  for (int s = 0; s < 2; s++) {
    const int *ac = sm->ankle_c[s];
    const double *h = p->num.cpos[ac[0]];
    const double ux = sm->ankle_u[s][0], uy = sm->ankle_u[s][1];
    const double *Hx = RT_PLANT_CJ(o, n, ac[0], 0), *Hy = RT_PLANT_CJ(o, n, ac[0], 1);
    const double *Tx = RT_PLANT_CJ(o, n, ac[1], 0), *Ty = RT_PLANT_CJ(o, n, ac[1], 1);
    for (int j = 0; j < n; j++) {
      const double dvx = Tx[j] - Hx[j], dvy = Ty[j] - Hy[j];
      const double dc = (ux * dvx + uy * dvy) * sm->ankle_iu2[s];
      const double ds = (ux * dvy - uy * dvx) * sm->ankle_iu2[s];
      duq[9 + s][j] = Hx[j] - (dc * h[0] - ds * h[1]);
    }
  }
  /* the whole-body COM */
  duq[8][0] = 1.0;
  for (int e = 0; e < p->nbody; e++) {
    const double c = gen_cos(o->phi[e]), sn = gen_sin(o->phi[e]);
    const double *L = sm->com_lever[e];
    const double rx = c * L[0] - sn * L[1], ry = sn * L[0] + c * L[1];
    const double w = o->omega[e];
    for (int j = 0; j < n; j++) {
      const double a = sm->phi_dq[e][j];
      if (a == 0.0)
        continue;
      duq[8][j] -= a * ry;
      duq[7][j] -= a * w * rx;
    }
  }
}

double rt_sim_jac_meas_check(rt_sim_model *sm)
{
  sm->meas_closed = 0;
  const rt_plant *p = &sm->plant;
  const int n = sm->nq;
  if (!p->gen.desc || !sm->ctrl_on || n < 3 || p->ckind[0] != RT_COORD_ROOT_X ||
      p->ckind[1] != RT_COORD_ROOT_Y || p->ckind[2] != RT_COORD_ROOT_PITCH)
    return -1.0;
  for (int s = 0; s < 2; s++)
    if (sm->ankle_c[s][0] < 0 || sm->thigh_body[s] < 0)
      return -1.0;
  /* every body's chain (phi_e = phi_parent + aoff + q, rt_crba) and the COM
     levers (see rt_sim.h) */
  const rt_crba_model *nm = &p->num;
  for (int e = 0; e < p->nbody; e++) {
    for (int j = 0; j < RT_PLANT_MAXQ; j++)
      sm->phi_dq[e][j] = 0.0;
    for (int a = 0; a < p->nbody; a++)
      if (nm->anc[e][a]) {
        const int f = nm->free_of_full[nm->coord[a]];
        if (f >= 0 && f < n)
          sm->phi_dq[e][f] += 1.0;
      }
    double L[2] = {nm->mass[e] * nm->com[e][0], nm->mass[e] * nm->com[e][1]};
    for (int ch = 0; ch < p->nbody; ch++) {
      if (nm->parent[ch] != e)
        continue;
      double msub = 0.0;
      for (int b = 0; b < p->nbody; b++)
        if (nm->anc[b][ch])
          msub += nm->mass[b];
      L[0] += msub * nm->jpos[ch][0];
      L[1] += msub * nm->jpos[ch][1];
    }
    sm->com_lever[e][0] = L[0] / p->total_mass;
    sm->com_lever[e][1] = L[1] / p->total_mass;
  }
  /* both ways at three states near the pattern start, velocities varied */
  rt_sim_data *d = calloc(1, sizeof *d);
  if (!d)
    return -1.0;
  double y[RT_SIM_MAXY];
  double worst = 0.0, scale = 0.0;
  int k = 0;
  for (; k < 3; k++) {
    rt_sim_initial_state(sm, d, 0.1 + 0.3 * k, y);
    for (int j = 0; j < n; j++)
      y[n + j] += 0.3 * (k + 1) * ((j % 3) - 1.0);
    if (p->eval(p, y, y + n, &d->po))
      break;
    double a[NU + 1][RT_PLANT_MAXQ], b[NU + 1][RT_PLANT_MAXQ];
    meas_closed(sm, &d->po, y, y + n, a);
    meas_diff(sm, &d->po, 0.0, y, y + n, b);
    for (int r = 0; r <= NU; r++)
      for (int j = 0; j < n; j++) {
        worst = fmax(worst, fabs(a[r][j] - b[r][j]));
        scale = fmax(scale, fabs(b[r][j]));
      }
  }
  free(d);
  sm->meas_closed = k == 3 && worst <= 1e-5 * fmax(1.0, scale);
  return worst / fmax(1.0, scale);
}

int rt_sim_jac_pattern(const rt_sim_model *sm, int nextra, int *col_ptr, int *row_idx)
{
  const int n = sm->nq, ny = sm->ny, N = ny + nextra;
  int nnz = 0;
  for (int j = 0; j < N; j++) {
    col_ptr[j] = nnz;
    if (j < 2 * n) {
      row_idx[nnz++] = j < n ? j : j - n; /* alpha I, or the -I of F_q */
      for (int i = n; i < N; i++) /* F_v, F_z and F_e rows */
        row_idx[nnz++] = i;
    } else if (j < ny) {
      for (int i = n; i < ny; i++)
        row_idx[nnz++] = i;
    } else {
      row_idx[nnz++] = j;
    }
  }
  col_ptr[N] = nnz;
  return nnz;
}

int rt_sim_jac(const rt_sim_model *sm, rt_sim_data *d, int nextra, double t, const double *y,
               const double *yd, double alpha, const int *col_ptr, const int *row_idx,
               double *J)
{
  const rt_plant *p = &sm->plant;
  if (!p->gen.desc || nextra < 0 || nextra > 2)
    return 1;
  const int n = sm->nq, ny = sm->ny, N = ny + nextra, nz = RT_CTRL_NZ;
  const double *q = y, *qd = y + n, *z = y + 2 * n;
  if (rt_sim_eval(sm, d, t, y))
    return 1;
  double A[(RT_SIM_MAXY + 2) * (RT_SIM_MAXY + 2)];
  memset(A, 0, sizeof(double) * (size_t)(N * N));
#define AT(i, j) A[(i) * N + (j)]
  for (int i = 0; i < n; i++) {
    AT(i, i) += alpha;
    AT(i, n + i) -= 1.0;
  }
  double dRq[RT_PLANT_MAXQ * RT_PLANT_MAXQ], dRqd[RT_PLANT_MAXQ * RT_PLANT_MAXQ];
  if (rt_plant_gen_dres(p, q, qd, yd + n, d->tau, (const double (*)[2])d->f, dRq, dRqd))
    return 1;
  const double *M = d->po.M;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) {
      AT(n + i, j) += dRq[i * n + j];
      AT(n + i, n + j) += dRqd[i * n + j] + alpha * M[i * n + j];
    }
  /* contact law */
  if (sm->contact_on)
    for (int c = 0; c < p->ncontact; c++) {
      const rt_contact_force *cf = &d->cf[c];
      double dfq[2][RT_PLANT_MAXQ], dfv[2][RT_PLANT_MAXQ];
      const double *cjx = RT_PLANT_CJ(&d->po, n, c, 0), *cjy = RT_PLANT_CJ(&d->po, n, c, 1);
      const double *cdx = RT_PLANT_CD(&d->po, n, c, 0), *cdy = RT_PLANT_CD(&d->po, n, c, 1);
      for (int a = 0; a < 2; a++)
        for (int j = 0; j < n; j++) {
          dfq[a][j] = cf->dfdp[a][0] * cjx[j] + cf->dfdp[a][1] * cjy[j] +
                      cf->dfdv[a][0] * cdx[j] + cf->dfdv[a][1] * cdy[j];
          dfv[a][j] = cf->dfdv[a][0] * cjx[j] + cf->dfdv[a][1] * cjy[j];
        }
      for (int i = 0; i < n; i++) {
        const double jx = cjx[i], jy = cjy[i];
        if (jx == 0.0 && jy == 0.0)
          continue;
        for (int j = 0; j < n; j++) {
          AT(n + i, j) -= jx * dfq[0][j] + jy * dfq[1][j];
          AT(n + i, n + j) -= jx * dfv[0][j] + jy * dfv[1][j];
        }
      }
      for (int a = 0; a < nextra; a++)
        for (int j = 0; j < n; j++) {
          AT(ny + a, j) -= dfq[a][j];
          AT(ny + a, n + j) -= dfv[a][j];
        }
    }
  for (int a = 0; a < nextra; a++)
    AT(ny + a, ny + a) += alpha;
  /* passive springs: tau = k (rest - q) - c qd */
  for (int i = 0; i < n; i++) {
    AT(n + i, i) += sm->spring_k[i];
    AT(n + i, n + i) += sm->spring_c[i];
  }
  for (int m = 0; m < nz; m++)
    AT(2 * n + m, 2 * n + m) += alpha;
  if (sm->ctrl_on) {
    /* measurements u(q, qd) and their q-partials, in closed form
       (meas_closed) when rt_sim_jac_meas_check selected it, else by
       differences of the generated kinematics (meas_diff).  The position
       measurements do not depend on qd, and each velocity measurement is the
       time derivative of a position one, v = (dpos/dq) qd (rt_sim_ctrl_in),
       so its qd-partials are that position's q-partials.  u[NU] is the trunk
       COM's x, the position whose rate is v_trunk. */
    rt_ctrl_in in0, in;
    rt_sim_ctrl_in(sm, &d->po, t, q, qd, &in0);
    double u0[NU];
    u_get(&in0, u0);
    double duq[NU + 1][RT_PLANT_MAXQ], duv[NU][RT_PLANT_MAXQ];
    if (sm->meas_closed)
      meas_closed(sm, &d->po, q, qd, duq);
    else
      meas_diff(sm, &d->po, t, q, qd, duq);
    /* the position each velocity measurement is the rate of, in u_get's order
       (-1: a position): pitch_rate <- pitch, thigh_rate <- thigh, v_trunk <-
       the trunk COM's x (u[NU]), v_com <- com_x */
    static const int rate_of[NU] = {-1, 0, -1, -1, 2, 3, NU, 8, -1, -1, -1};
    for (int k = 0; k < NU; k++)
      for (int j = 0; j < n; j++)
        duv[k][j] = rate_of[k] >= 0 ? duq[rate_of[k]][j] : 0.0;
    /* controller sensitivities by forward differences of rt_ctrl_eval from
       cm, its value at the point (truncation O(1e-6) relative, like the
       measurements'; plenty for a Newton matrix) */
    rt_ctrl_out cp, cm;
    double zz[RT_CTRL_NZ];
    memcpy(zz, z, sizeof zz);
    /* the pattern targets depend on (t, t_ofs = z[2]) only: once for every
       difference but those in z[2] */
    rt_ctrl_targets tg0;
    rt_ctrl_targets_eval(&sm->ctrl, t, z[2], &tg0);
    rt_ctrl_eval_targets(&sm->ctrl, n, &in0, zz, &tg0, &cm);
    double Tq[RT_PLANT_MAXQ][RT_PLANT_MAXQ], Tv[RT_PLANT_MAXQ][RT_PLANT_MAXQ];
    double Zq[RT_CTRL_NZ][RT_PLANT_MAXQ], Zv[RT_CTRL_NZ][RT_PLANT_MAXQ];
    double Tz[RT_PLANT_MAXQ][RT_CTRL_NZ], Zz[RT_CTRL_NZ][RT_CTRL_NZ];
    for (int i = 0; i < n; i++) /* the n x n and nz x n blocks used */
      for (int j = 0; j < n; j++)
        Tq[i][j] = Tv[i][j] = 0.0;
    for (int m = 0; m < nz; m++)
      for (int j = 0; j < n; j++)
        Zq[m][j] = Zv[m][j] = 0.0;
    /* direct dependence on q, qd (PD terms; u held fixed): the controller
       reads in->q, in->qd only at its joints' coordinates (coord), each law
       its own coordinate, and reports those partials (dtau_dq, dtau_dqd;
       the state derivatives zdot read measurements only) */
    for (int s2 = 0; s2 < 2; s2++)
      for (int jj = 0; jj < 3; jj++) {
        const int k = sm->ctrl.coord[s2][jj];
        if (k >= 0 && k < n) {
          Tq[k][k] = cm.dtau_dq[k];
          Tv[k][k] = cm.dtau_dqd[k];
        }
      }
    /* through the measurements */
    for (int k = 0; k < NU; k++) {
      double uu[NU];
      memcpy(uu, u0, sizeof uu);
      in = in0;
      uu[k] = u0[k] + 1e-6 * (1.0 + fabs(u0[k]));
      const double h = uu[k] - u0[k];
      u_set(&in, uu);
      rt_ctrl_eval_targets(&sm->ctrl, n, &in, zz, &tg0, &cp);
      double dt[RT_PLANT_MAXQ], dzd[RT_CTRL_NZ];
      int any = 0;
      for (int i = 0; i < n; i++) {
        dt[i] = (cp.tau[i] - cm.tau[i]) / h;
        any |= dt[i] != 0.0;
      }
      for (int m = 0; m < nz; m++) {
        dzd[m] = (cp.zdot[m] - cm.zdot[m]) / h;
        any |= dzd[m] != 0.0;
      }
      if (!any)
        continue;
      for (int j = 0; j < n; j++) {
        const double a = duq[k][j], b = duv[k][j];
        if (a == 0.0 && b == 0.0)
          continue;
        for (int i = 0; i < n; i++) {
          Tq[i][j] += dt[i] * a;
          Tv[i][j] += dt[i] * b;
        }
        for (int m = 0; m < nz; m++) {
          Zq[m][j] += dzd[m] * a;
          Zv[m][j] += dzd[m] * b;
        }
      }
    }
    /* controller states */
    for (int m2 = 0; m2 < nz; m2++) {
      const double z0 = zz[m2];
      in = in0;
      zz[m2] = z0 + 1e-6 * (1.0 + fabs(z0));
      const double h = zz[m2] - z0;
      if (m2 == 2)
        rt_ctrl_eval(&sm->ctrl, n, &in, zz, &cp);
      else
        rt_ctrl_eval_targets(&sm->ctrl, n, &in, zz, &tg0, &cp);
      zz[m2] = z0;
      for (int i = 0; i < n; i++)
        Tz[i][m2] = (cp.tau[i] - cm.tau[i]) / h;
      for (int m = 0; m < nz; m++)
        Zz[m][m2] = (cp.zdot[m] - cm.zdot[m]) / h;
    }
    for (int i = 0; i < n; i++) {
      for (int j = 0; j < n; j++) {
        AT(n + i, j) -= Tq[i][j];
        AT(n + i, n + j) -= Tv[i][j];
      }
      for (int m = 0; m < nz; m++)
        AT(n + i, 2 * n + m) -= Tz[i][m];
    }
    for (int m = 0; m < nz; m++) {
      for (int j = 0; j < n; j++) {
        AT(2 * n + m, j) -= Zq[m][j];
        AT(2 * n + m, n + j) -= Zv[m][j];
      }
      for (int m2 = 0; m2 < nz; m2++)
        AT(2 * n + m, 2 * n + m2) -= Zz[m][m2];
    }
  }
  if (!col_ptr) {
    for (int i = 0; i < N; i++)
      for (int j = 0; j < N; j++)
        J[i + j * N] = AT(i, j);
  } else {
    for (int j = 0; j < N; j++)
      for (int k = col_ptr[j]; k < col_ptr[j + 1]; k++)
        J[k] = AT(row_idx[k], j);
  }
#undef AT
  return vec_all_finite(J, (size_t)(col_ptr ? col_ptr[N] : N * N)) ? 0 : 1;
}

int rt_sim_jac_parts(const rt_sim_model *sm, rt_sim_data *d, int nextra, double t,
                     const double *y, const double *yd, const int *col_ptr, const int *row_idx,
                     double *A, double *B)
{
  const int n = sm->nq, N = sm->ny + nextra;
  if (rt_sim_jac(sm, d, nextra, t, y, yd, 0.0, col_ptr, row_idx, A))
    return 1;
  /* B = dF/dyd: I on the q, z and quadrature rows, M on the v rows (the
     alpha terms of rt_sim_jac's row list) */
  const double *M = d->po.M;
  if (!col_ptr) {
    for (int i = 0; i < N; i++)
      if (i < n || i >= 2 * n)
        B[i + (size_t)i * N] = 1.0;
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++)
        B[(n + i) + (size_t)(n + j) * N] = M[i * n + j];
  } else {
    for (int j = 0; j < N; j++)
      for (int k = col_ptr[j]; k < col_ptr[j + 1]; k++) {
        const int i = row_idx[k];
        if (i == j && (i < n || i >= 2 * n))
          B[k] = 1.0;
        else if (i >= n && i < 2 * n && j >= n && j < 2 * n)
          B[k] = M[(i - n) * n + (j - n)];
      }
  }
  return 0;
}
