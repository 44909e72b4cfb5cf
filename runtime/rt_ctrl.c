/* rt_ctrl.c — walking controller (see rt_ctrl.h and docs/model-notes.md). */
#include "rt_ctrl.h"
#include "gen_math.h"

#include <math.h>
#include <string.h>

double rt_ctrl_phase(const rt_ctrl *c, double t, double t_ofs, int side)
{
  double s = (t + t_ofs) / c->period + (side == RT_LEFT ? c->left_phase : 0.0);
  s -= floor(s);
  return s;
}

double rt_ctrl_smoothstep(double u)
{
  if (u <= 0.0)
    return 0.0;
  if (u >= 1.0)
    return 1.0;
  return u * u * (3.0 - 2.0 * u);
}

double rt_ctrl_resync_target(const rt_ctrl *c, double t, int side, double t_ofs_now)
{
  const double T = c->period;
  double v = (c->p.phase_hs - (side == RT_LEFT ? c->left_phase : 0.0)) * T - t;
  v -= T * floor((v - t_ofs_now) / T + 0.5);
  return v;
}

void rt_ctrl_targets_eval(const rt_ctrl *c, double t, double t_ofs, rt_ctrl_targets *tg)
{
  tg->t = t;
  tg->t_ofs = t_ofs;
  int nh = 0, shared = 1;
  for (int j = 0; j < 3; j++)
    if (c->have[j]) {
      if (c->traj[j].nh > nh)
        nh = c->traj[j].nh;
      if (c->traj[j].period != c->traj[0].period || !c->have[0])
        shared = 0;
    }
  /* the left leg half a period behind (Eq. 3.6): its harmonic k is the
     right leg's times (-1)^k (sin k(x + pi) = (-1)^k sin kx, cos alike) */
  const int mirror = shared && c->left_phase == 0.5 && c->period == c->traj[0].period;
  rt_traj_basis b;
  if (mirror) {
    /* both legs from the right leg's basis, even and odd harmonics apart */
    rt_traj_basis_set(&b, c->traj[0].period, nh, t + t_ofs);
    for (int j = 0; j < 3; j++) {
      double qr[2] = {0, 0}, ql[2] = {0, 0};
      if (c->have[j])
        rt_traj_qv_basis_pair(&c->traj[j], &b, qr, ql);
      tg->q_des[RT_RIGHT][j] = qr[0];
      tg->qd_des[RT_RIGHT][j] = qr[1];
      tg->q_des[RT_LEFT][j] = ql[0];
      tg->qd_des[RT_LEFT][j] = ql[1];
    }
    return;
  }
  for (int s = 0; s < 2; s++) {
    const double ts = t + t_ofs + (s == RT_LEFT ? c->left_phase * c->period : 0.0);
    if (shared)
      rt_traj_basis_set(&b, c->traj[0].period, nh, ts);
    for (int j = 0; j < 3; j++) {
      double qq[3] = {0, 0, 0};
      if (c->have[j]) {
        if (shared)
          rt_traj_qv_basis(&c->traj[j], &b, qq);
        else
          rt_traj_q(&c->traj[j], ts, 0, qq);
      }
      tg->q_des[s][j] = qq[0];
      tg->qd_des[s][j] = qq[1];
    }
  }
}

void rt_ctrl_eval(const rt_ctrl *c, int nq, const rt_ctrl_in *in, const double *z,
                  rt_ctrl_out *out)
{
  rt_ctrl_targets tg;
  rt_ctrl_targets_eval(c, in->t, z[2], &tg);
  rt_ctrl_eval_targets(c, nq, in, z, &tg, out);
}

void rt_ctrl_eval_targets(const rt_ctrl *c, int nq, const rt_ctrl_in *in, const double *z,
                          const rt_ctrl_targets *tg, rt_ctrl_out *out)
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
    for (int j = 0; j < 3; j++) {
      out->q_des[s][j] = tg->q_des[s][j];
      out->qd_des[s][j] = tg->qd_des[s][j];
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
    cmd = p->tofs_max * gen_tanh(cmd / p->tofs_max);
    rate = (cmd - t_ofs) / p->tofs_tau;
    out->zdot[0] = verr;
    out->zdot[1] = th1_err;
    out->zdot[2] = rate;
  } else {
    out->zdot[0] = out->zdot[1] = out->zdot[2] = 0.0;
    if (p->k_clock != 0.0 && p->rate_max > 0.0)
      rate = p->rate_max * gen_tanh(p->k_clock * (p->v_des - in->v_com) / p->rate_max);
    if (p->contact_switch && p->resync_rate > 0.0)
      rate += p->resync_rate * gen_tanh((z[4] - t_ofs) / (p->tofs_tau * p->resync_rate));
    out->zdot[2] = rate;
  }
  out->zdot[3] = out->zdot[4] = out->zdot[5] = 0.0;
  for (int s = 0; s < 2; s++)
    for (int j = 0; j < 3; j++)
      out->qd_des[s][j] *= 1.0 + rate;

  /* Which leg the hip law treats as stance: the one whose pattern phase is
     in the first half of the stride (from its heel strike on). */
  const double ph_r = rt_ctrl_phase(c, in->t, t_ofs, RT_RIGHT);
  int st = ph_r < 0.5 ? RT_RIGHT : RT_LEFT;
  /* Stance weight sg[s] of each leg for the knee and ankle gains (1: stance
     gains) and the weight a[s] of its hip's stance law (a[0] + a[1] = 1; the
     swing law acts with 1 - a[s]).  Without contact switching both come from
     the pattern phase: the knee and ankle of a leg take the stance gains from
     its heel strike (phase 0, ramped in over `blend`) until stance_end (its
     toe-off, ramped out over `blend`), so both legs have them in double
     support; the hips hand the stance law (the trunk servo) from the
     trailing to the leading leg over [0.5, stance_end + blend] of the
     trailing leg's phase (C1), so the trailing hip's swing law ramps in
     across double support instead of switching on.  With stance_end 0.5
     both reduce to the single handover of `blend`. */
  double sg[2], a[2];
  if (p->contact_switch) {
    st = z[3] > 0.5 ? RT_LEFT : RT_RIGHT;
    a[st] = p->handover > 0.0 ? rt_ctrl_smoothstep((in->t - z[5]) / p->handover) : 1.0;
    a[1 - st] = 1.0 - a[st];
    sg[0] = a[0];
    sg[1] = a[1];
  } else {
    const double te = p->stance_end > 0.5 ? p->stance_end : 0.5;
    const double b = p->blend > 0.0 ? p->blend : 0.0;
    const double D = te + b - 0.5; /* trunk-servo transfer window */
    for (int s = 0; s < 2; s++) {
      const double ph = s == RT_RIGHT ? ph_r : rt_ctrl_phase(c, in->t, t_ofs, RT_LEFT);
      if (ph < 0.5)
        sg[s] = b > 0.0 ? rt_ctrl_smoothstep(ph / b) : 1.0;
      else
        sg[s] = b > 0.0 ? 1.0 - rt_ctrl_smoothstep((ph - te) / b) : (ph < te ? 1.0 : 0.0);
    }
    if (D > 0.0)
      a[RT_RIGHT] = ph_r < 0.5 ? rt_ctrl_smoothstep(ph_r / D)
                               : 1.0 - rt_ctrl_smoothstep((ph_r - 0.5) / D);
    else
      a[RT_RIGHT] = ph_r < 0.5 ? 1.0 : 0.0;
    a[RT_LEFT] = 1.0 - a[RT_RIGHT];
  }
  out->stance = st;

  /* Knees and ankles: Eq. 6.8 (stance-leg gains blended in by w). */
  for (int s = 0; s < 2; s++)
    for (int j = RT_KNEE; j <= RT_ANKLE; j++) {
      const int k = c->coord[s][j];
      if (k < 0)
        continue;
      const double kp = p->kp_st[j] > 0.0 ? p->kp[j] + sg[s] * (p->kp_st[j] - p->kp[j]) : p->kp[j];
      const double kd = p->kd_st[j] > 0.0 ? p->kd[j] + sg[s] * (p->kd_st[j] - p->kd[j]) : p->kd[j];
      out->tau[k] = kp * (out->q_des[s][j] - in->q[k]) + kd * (out->qd_des[s][j] - in->qd[k]);
      out->dtau_dq[k] = -kp;
      out->dtau_dqd[k] = -kd;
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
      out->dtau_dq[kh[s]] = -p->kp[RT_HIP];
      out->dtau_dqd[kh[s]] = -p->kd[RT_HIP];
    }
    return;
  }
  for (int s = 0; s < 2; s++) /* the trunk servo reads measurements only */
    if (kh[s] >= 0)
      out->dtau_dq[kh[s]] = out->dtau_dqd[kh[s]] = 0.0;
  /* Trunk servo through the stance hip; swing thigh in world angles.  The
     swing law of leg s acts with weight 1 - a[s]; the stance law (what the
     trunk needs beyond the swing laws) with a[s]. */
  double pdes = p->pitch_des;
  if (p->k_lean != 0.0 && p->lean_max > 0.0)
    pdes += p->lean_max * gen_tanh(p->k_lean * (in->v_com - p->v_des) / p->lean_max);
  const double tau_tr = p->kp_trunk * (pdes - in->pitch) - p->kd_trunk * in->pitch_rate;
  double trk[2], rest = -tau_tr;
  for (int s = 0; s < 2; s++) {
    const int o = 1 - s; /* the other leg is the stance leg while s swings */
    double tgt = out->q_des[s][RT_HIP] + (p->hip_absolute ? 0.0 : p->pitch_des);
    const double d = in->com_x - in->ankle_x[o];
    tgt += (1.0 - a[s]) * (p->c_v * (in->v_com - p->v_des) + p->c_d * (d - p->d_nom));
    trk[s] = p->kp[RT_HIP] * (tgt - in->thigh[s]) +
             p->kd[RT_HIP] * (out->qd_des[s][RT_HIP] - in->thigh_rate[s]);
    if (p->swing_tau_max > 0.0)
      trk[s] = p->swing_tau_max * gen_tanh(trk[s] / p->swing_tau_max);
    rest -= (1.0 - a[s]) * trk[s];
  }
  for (int s = 0; s < 2; s++)
    if (kh[s] >= 0)
      out->tau[kh[s]] = (1.0 - a[s]) * trk[s] + a[s] * rest;
}
