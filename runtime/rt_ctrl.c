/* rt_ctrl.c — walking controller (see rt_ctrl.h and docs/model-notes.md). */
#include "rt_ctrl.h"

#include <math.h>
#include <string.h>

double rt_ctrl_phase(const rt_ctrl *c, double t, double t_ofs, int side)
{
  double s = (t + t_ofs) / c->period + (side == RT_LEFT ? c->left_phase : 0.0);
  s -= floor(s);
  return s;
}

void rt_ctrl_eval(const rt_ctrl *c, int nq, const rt_ctrl_in *in, const double *z,
                  rt_ctrl_out *out)
{
  const rt_ctrl_params *p = &c->p;
  memset(out->tau, 0, sizeof(double) * (size_t)nq);
  const double t_ofs = z[2];
  out->t_ofs = t_ofs;

  /* Balance loops (6.2, 6.3) and the clock rate. */
  double rate = 0.0;
  double th1_des = p->theta1_nom;
  const double verr = in->v_trunk - p->v_des;
  if (p->balance)
    th1_des = p->theta1_nom - p->kp_vel * verr - p->ki_vel * z[0];

  /* Targets at the pattern time; the derivative uses the clock rate. */
  double th_hip_kin[2] = {0, 0};
  for (int s = 0; s < 2; s++) {
    const double ts = in->t + t_ofs + (s == RT_LEFT ? c->left_phase * c->period : 0.0);
    for (int j = 0; j < 3; j++) {
      double qq[3] = {0, 0, 0};
      if (c->have[j])
        rt_traj_q(&c->traj[j], ts, 0, qq);
      out->q_des[s][j] = qq[0];
      out->qd_des[s][j] = qq[1];
    }
    th_hip_kin[s] = out->q_des[s][RT_HIP];
  }
  /* theta_1, Eq. 6.1, thesis sign (+ = thighs extended beyond the pattern,
     i.e. the body pitched forward).  For a relative hip pattern the thigh's
     pattern angle is pitch_des + q_des. */
  double th1 = 0.0;
  for (int s = 0; s < 2; s++) {
    double kin = th_hip_kin[s] + (p->hip_absolute ? 0.0 : p->pitch_des);
    th1 += -(in->thigh[s] - kin);
  }
  th1 *= 0.5;
  const double th1_err = th1 - th1_des;
  out->theta1 = th1;
  out->theta1_des = th1_des;
  if (p->balance) {
    double cmd = -p->pitch_sign * (p->kp_pitch * th1_err + p->ki_pitch * z[1]);
    cmd = p->tofs_max * tanh(cmd / p->tofs_max);
    rate = (cmd - t_ofs) / p->tofs_tau;
    out->zdot[0] = verr;
    out->zdot[1] = th1_err;
    out->zdot[2] = rate;
  } else {
    out->zdot[0] = out->zdot[1] = out->zdot[2] = 0.0;
  }
  for (int s = 0; s < 2; s++)
    for (int j = 0; j < 3; j++)
      out->qd_des[s][j] *= 1.0 + rate;

  /* Which leg the hip law treats as stance: the one whose pattern phase is
     in the first half of the stride (from its heel strike on). */
  const double ph_r = rt_ctrl_phase(c, in->t, t_ofs, RT_RIGHT);
  const int st = ph_r < 0.5 ? RT_RIGHT : RT_LEFT;
  const int sw = 1 - st;
  out->stance = st;

  /* Knees and ankles: Eq. 6.8. */
  for (int s = 0; s < 2; s++)
    for (int j = RT_KNEE; j <= RT_ANKLE; j++) {
      const int k = c->coord[s][j];
      if (k < 0)
        continue;
      out->tau[k] = p->kp[j] * (out->q_des[s][j] - in->q[k]) +
                    p->kd[j] * (out->qd_des[s][j] - in->qd[k]);
    }
  /* Hips. */
  const int kh[2] = {c->coord[0][RT_HIP], c->coord[1][RT_HIP]};
  if (!p->trunk_servo) {
    for (int s = 0; s < 2; s++) {
      if (kh[s] < 0)
        continue;
      double qdes = out->q_des[s][RT_HIP] - (p->hip_absolute ? p->pitch_des : 0.0);
      out->tau[kh[s]] = p->kp[RT_HIP] * (qdes - in->q[kh[s]]) +
                        p->kd[RT_HIP] * (out->qd_des[s][RT_HIP] - in->qd[kh[s]]);
    }
    return;
  }
  /* Trunk servo through the stance hip; swing thigh in world angles. */
  double tgt = out->q_des[sw][RT_HIP] + (p->hip_absolute ? 0.0 : p->pitch_des);
  const double d = in->com_x - in->ankle_x[st];
  tgt += p->c_v * (in->v_com - p->v_des) + p->c_d * (d - p->d_nom);
  const double tau_sw = p->kp[RT_HIP] * (tgt - in->thigh[sw]) +
                        p->kd[RT_HIP] * (out->qd_des[sw][RT_HIP] - in->thigh_rate[sw]);
  const double tau_tr = p->kp_trunk * (p->pitch_des - in->pitch) - p->kd_trunk * in->pitch_rate;
  if (kh[sw] >= 0)
    out->tau[kh[sw]] = tau_sw;
  if (kh[st] >= 0)
    out->tau[kh[st]] = -tau_tr - tau_sw;
}
