/* rt_ctrl.h — the walking controller (thesis Chapter 6, with the extensions
 * listed in docs/model-notes.md).
 *
 * Blocks (thesis Fig. 6.3/6.4):
 *   velocity PI   theta1_des = theta1_nom - Kp_vel V_err - Ki_vel int V_err     (6.2)
 *   pitch PI      t_cmd = -s (Kp_pitch th1_err + Ki_pitch int th1_err)         (6.3)
 *                 (s = pitch_sign; t_ofs follows t_cmd through a first-order
 *                 lag tofs_tau, which breaks the algebraic loop theta_1 ->
 *                 t_ofs -> theta_des -> theta_1 and bounds the clock rate)
 *   trajectories  theta_des(t) = theta_kin(t + t_ofs), left leg half a period
 *                 later (6.4, 3.6)
 *   joint PD      tau = Kp (q_des - q) + Kd (qd_des - qd)                       (6.8)
 * Extensions (Pratt's decomposition, thesis 2.5), each switchable:
 *   trunk servo   the stance hip carries tau_st = -tau_trunk - tau_sw, where
 *                 tau_trunk = Kp_trunk (pitch_des - pitch) - Kd_trunk pitch_rate,
 *                 and the swing hip tracks the thigh's ABSOLUTE target angle;
 *   placement     swing thigh target += c_v (v_com - v_des) + c_d (d - d_nom).
 *
 * Contact switching (contact_switch = 1, SIMBICON's state machine): the
 *   stance role passes to the swing leg when its foot touches the floor (the
 *   run loop sets z[3..5] at that accepted step and restarts the stepper),
 *   and the pattern is re-synchronised there: t_ofs slews (|rate| <=
 *   resync_rate) to the value that puts the new stance leg at phase_hs.
 *
 * Controller states z (integrated by the ODE solver):
 *   z[0] = int V_err dt (m), z[1] = int th1_err dt (rad s), z[2] = t_ofs (s);
 *   held between contact events (zdot = 0, set by the run loop):
 *   z[3] = stance leg (0 right, 1 left), z[4] = t_ofs target (s),
 *   z[5] = time of the last stance switch (s).
 * Pure functions of their inputs; no allocation.
 */
#ifndef RT_CTRL_H
#define RT_CTRL_H

#include "rt_traj.h"

#define RT_CTRL_NZ 6

enum { RT_HIP = 0, RT_KNEE = 1, RT_ANKLE = 2 };
enum { RT_RIGHT = 0, RT_LEFT = 1 };

typedef struct rt_ctrl_params {
  /* thesis balance loop (Eq. 6.2, 6.3), SI: rad, s, m */
  int balance;            /* 1: loops on */
  double v_des;           /* m/s */
  double kp_vel;          /* rad per (m/s) */
  double ki_vel;          /* rad per m */
  double kp_pitch;        /* s per rad */
  double ki_pitch;        /* 1 per rad */
  double theta1_nom;      /* rad */
  double pitch_sign;      /* +1 or -1, sign convention of Eq. 6.3 (notes) */
  double tofs_tau;        /* s, lag of t_ofs behind its command (> 0) */
  double tofs_max;        /* s, |t_ofs command| limit (> 0) */
  /* joint PD (Eq. 6.8), per generic joint hip, knee, ankle */
  double kp[3];           /* N m/rad */
  double kd[3];           /* N m s/rad */
  /* extensions */
  int trunk_servo;        /* 1: stance hip servoes the trunk pitch */
  double kp_trunk;        /* N m/rad */
  double kd_trunk;        /* N m s/rad */
  double pitch_des;       /* rad, trunk pitch target (CCW +, so lean forward < 0) */
  double c_v;             /* rad per (m/s): swing thigh target += c_v (v - v_des) */
  double c_d;             /* rad per m:     swing thigh target += c_d (d - d_nom) */
  double d_nom;           /* m, nominal COM-ahead-of-stance-ankle distance */
  double k_lean;          /* rad per (m/s): trunk pitch target += k_lean (v_com - v_des)
                             (lean back when too fast; CCW + = back) */
  double k_clock;         /* 1/(m/s): legs' clock rate 1 + r, r = rate_max tanh(k_clock
                             (v_des - v_com) / rate_max) when the balance loops are off
                             (thesis 6.3: walking too slowly makes the clock run faster) */
  double rate_max;        /* |r| limit, (0, 0.3] */
  double blend;           /* fraction of the period over which the hip laws hand
                             the stance role over after each heel strike (0: switch) */
  double stance_end;      /* pattern phase (>= 0.5) until which the trailing leg keeps
                             its stance knee/ankle gains (its toe-off); the hips hand
                             the stance law (trunk servo) from the trailing to the
                             leading leg over [0.5, stance_end + blend] (C1 blend of
                             the two laws); 0.5: hand over at 0.5 */
  double swing_tau_max;   /* N m, the swing hip law saturates at this torque
                             (T tanh(tau / T)); 0: no limit */
  double lean_max;        /* rad, |lean| limit of that term (tanh), > 0 */
  int contact_switch;     /* 1: stance role from contact events (z[3..5]) */
  double phase_hs;        /* pattern phase of a leg at its heel strike */
  double resync_rate;     /* |d t_ofs/dt| limit of the re-synchronisation */
  double handover;        /* s, stance-role handover after a switch (0: at once) */
  double min_swing;       /* fraction of the period before a swing contact counts */
  double kp_st[3], kd_st[3]; /* stance-leg gains (knee, ankle; hip unused) */
  int hip_absolute;       /* 1: the hip trajectory is the thigh's absolute angle
                             (target of the hip coordinate: q_des - pitch_des
                             without the trunk servo); 0: relative (thesis A.2) */
} rt_ctrl_params;

/* The trajectories and where they act. */
typedef struct rt_ctrl {
  rt_ctrl_params p;
  rt_traj traj[3];        /* hip (thigh absolute for an upright trunk, or
                             relative, see hip_absolute), knee, ankle */
  int have[3];            /* trajectory present */
  double left_phase;      /* fraction of the period, 0.5 (Eq. 3.6) */
  double period;          /* s */
  int coord[2][3];        /* free coordinate of [side][joint], -1: not driven */
} rt_ctrl;

/* What the controller measures (filled by the simulation). */
typedef struct rt_ctrl_in {
  double t;                /* s */
  const double *q, *qd;    /* plant coordinates */
  double pitch, pitch_rate;  /* trunk absolute angle rad, rad/s */
  double thigh[2], thigh_rate[2]; /* absolute thigh angles, rad, rad/s */
  double v_trunk;          /* trunk COM forward speed, m/s */
  double v_com;            /* whole-body COM forward speed, m/s */
  double com_x;            /* m */
  double ankle_x[2];       /* ankle joint x of each leg, m */
} rt_ctrl_in;

typedef struct rt_ctrl_out {
  double tau[24];          /* generalised torque per free coordinate, N m */
  /* the direct partials of the joint laws, d tau_k / d q_k and d tau_k / d qd_k
     with the measurements held (minus the PD gains in use), written at every
     joint coordinate the controller drives (c->coord; 0 where a law does not
     read q_k itself, the trunk-servoed hips), undefined elsewhere */
  double dtau_dq[24], dtau_dqd[24];
  double zdot[RT_CTRL_NZ];
  double q_des[2][3], qd_des[2][3]; /* model-coordinate targets */
  double t_ofs;            /* s */
  double theta1, theta1_des; /* rad */
  int stance;              /* leg the hip law treats as stance: 0 right, 1 left */
} rt_ctrl_out;

/* Pattern phase of a leg in [0,1) at time t with offset t_ofs. */
double rt_ctrl_phase(const rt_ctrl *c, double t, double t_ofs, int side);

/* 0 below 0, 1 above 1, C1 cubic between. */
double rt_ctrl_smoothstep(double u);

/* t_ofs that puts leg `side` at pattern phase phase_hs at time t, nearest
 * to t_ofs_now (contact switching). */
double rt_ctrl_resync_target(const rt_ctrl *c, double t, int side, double t_ofs_now);

/* Evaluate the controller.  nq = plant free coordinates. */
void rt_ctrl_eval(const rt_ctrl *c, int nq, const rt_ctrl_in *in, const double *z,
                  rt_ctrl_out *out);

/* The pattern targets at time t with offset t_ofs (what rt_ctrl_eval reads
 * from the trajectories): they depend on (t, t_ofs) only, so a caller that
 * varies q, qd or the measurements (the Newton matrix's differences) computes
 * them once.  qd_des is the pattern's rate before the clock-rate factor. */
typedef struct rt_ctrl_targets {
  double t, t_ofs;
  double q_des[2][3], qd_des[2][3];
} rt_ctrl_targets;

void rt_ctrl_targets_eval(const rt_ctrl *c, double t, double t_ofs, rt_ctrl_targets *tg);

/* rt_ctrl_eval with the targets given (tg from rt_ctrl_targets_eval at in->t
 * and z[2]); the same result bit for bit. */
void rt_ctrl_eval_targets(const rt_ctrl *c, int nq, const rt_ctrl_in *in, const double *z,
                          const rt_ctrl_targets *tg, rt_ctrl_out *out);

#endif
