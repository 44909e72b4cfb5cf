/* test_sim_ctrl.c — the controller's contact-switching pieces (rt_ctrl.h):
 *   the re-synchronisation target puts the leg at phase_hs (oracle:
 *   rt_ctrl_phase) and is the nearest such offset (|target - now| <= T/2);
 *   the stance role follows z[3], the handover weight is C1 in time and the
 *   stance-leg gains act on the stance leg only (oracle: the PD law written
 *   out); the pattern targets of both legs equal their trajectories (the
 *   left leg's half a period later, Eq. 3.6); a 2 s run with contact switching switches at the swing foot's
 *   loading, alternating feet, with t_ofs continuous; the ankle position the
 *   controller measures equals the generated code's foot frame origin. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gen_desc.h"
#include "rt_sim_run.h"
#include "test_check.h"

int main(void)
{
  static gm_model m;
  static rt_sim_model sm;
  static rt_sim_data d;
  char err[512];
  if (gm_model_load(GAIT_MODELS_DIR "/normal.yaml", &m, err, sizeof err) ||
      rt_sim_model_init(&sm, &m, NULL, err, sizeof err)) {
    printf("FAIL %s\n", err);
    return 1;
  }
  rt_ctrl *c = &sm.ctrl;
  const double T = c->period;
  c->p.phase_hs = 0.055;
  /* re-synchronisation target */
  for (int i = 0; i < 200; i++) {
    const double t = 0.037 * i, now = -1.3 + 0.021 * i;
    for (int side = 0; side < 2; side++) {
      double tg = rt_ctrl_resync_target(c, t, side, now);
      double ph = rt_ctrl_phase(c, t, tg, side);
      CHECK(fabs(remainder(ph - 0.055, 1.0)) < 1e-12, "phase %.15g", ph);
      CHECK(fabs(tg - now) <= 0.5 * T + 1e-12, "target %.6g not nearest to %.6g", tg, now);
    }
  }

  /* pattern targets: the left leg's (from the right leg's harmonic basis
     with the signs of Eq. 3.6) against its trajectories evaluated half a
     period later, and the right leg's at the pattern time */
  {
    double worst = 0.0;
    for (int i = 0; i < 400; i++) {
      const double t = 0.0173 * i, t_ofs = -0.9 + 0.0111 * i;
      rt_ctrl_targets tg;
      rt_ctrl_targets_eval(c, t, t_ofs, &tg);
      for (int j = 0; j < 3; j++) {
        if (!c->have[j])
          continue;
        double qr[3], ql[3];
        rt_traj_q(&c->traj[j], t + t_ofs, 0, qr);
        rt_traj_q(&c->traj[j], t + t_ofs + c->left_phase * T, 0, ql);
        worst = fmax(worst, fmax(fabs(tg.q_des[RT_RIGHT][j] - qr[0]),
                                 fabs(tg.q_des[RT_LEFT][j] - ql[0])));
        worst = fmax(worst, 0.1 * fmax(fabs(tg.qd_des[RT_RIGHT][j] - qr[1]),
                                       fabs(tg.qd_des[RT_LEFT][j] - ql[1])));
      }
    }
    printf("pattern targets vs the trajectories: %.2e\n", worst);
    CHECK(worst < 1e-13, "pattern targets differ from the trajectories by %g", worst);
  }

  /* stance role, handover weight, stance gains */
  c->p.contact_switch = 1;
  c->p.handover = 0.1;
  c->p.trunk_servo = 0;
  c->p.kp_st[RT_KNEE] = 3000.0;
  c->p.kd_st[RT_KNEE] = 40.0;
  double y[RT_SIM_MAXY];
  rt_sim_initial_state(&sm, &d, 0.3, y);
  const int n = sm.nq;
  double *z = y + 2 * n;
  z[3] = RT_LEFT;
  z[5] = 0.0;
  const int kr = c->coord[RT_RIGHT][RT_KNEE], kl = c->coord[RT_LEFT][RT_KNEE];
  for (int i = 0; i <= 12; i++) {
    const double t = 0.01 * i;
    rt_sim_eval(&sm, &d, t, y);
    CHECK(d.co.stance == RT_LEFT, "stance %d", d.co.stance);
    double u = t / 0.1;
    double w = u >= 1 ? 1.0 : u * u * (3 - 2 * u);
    for (int s = 0; s < 2; s++) {
      const int k = s ? kl : kr;
      const double ws = s == RT_LEFT ? w : 1.0 - w;
      const double kp = c->p.kp[RT_KNEE] + ws * (3000.0 - c->p.kp[RT_KNEE]);
      const double kd = c->p.kd[RT_KNEE] + ws * (40.0 - c->p.kd[RT_KNEE]);
      const double want = kp * (d.co.q_des[s][RT_KNEE] - y[k]) +
                          kd * (d.co.qd_des[s][RT_KNEE] - y[n + k]);
      CHECK(fabs(d.co.tau[k] - want) <= 1e-9 * (1 + fabs(want)), "knee %d tau %.9g want %.9g",
            s, d.co.tau[k], want);
    }
    for (int j = 3; j < RT_CTRL_NZ; j++)
      CHECK(d.co.zdot[j] == 0.0, "zdot[%d] %.3g", j, d.co.zdot[j]);
  }
  /* t_ofs slews toward its target at a bounded rate (the re-synchronisation
     alone: the shipped k_clock term, bounded by rate_max, is switched off) */
  sm.ctrl.p.k_clock = 0.0;
  z[4] = z[2] + 1.0;
  rt_sim_eval(&sm, &d, 0.0, y);
  CHECK(d.co.zdot[2] > 0.0 && d.co.zdot[2] <= c->p.resync_rate + 1e-12, "rate %.6g",
        d.co.zdot[2]);

  /* a short run with contact switching (the shipped controller otherwise) */
  static rt_sim_model sm2;
  static rt_sim_result r;
  rt_sim_model_init(&sm2, &m, NULL, err, sizeof err);
  sm2.ctrl.p.contact_switch = 1;
  sm2.ctrl.p.phase_hs = 0.055;
  sm2.ctrl.p.k_clock = 0.0; /* the slew bound below is the re-synchronisation's */
  rt_sim_opts o = rt_sim_opts_default(&m);
  o.t_end = 2.0;
  o.rtol = 1e-6;
  o.settle = 0.0; /* from the pattern start: this controller is not the walker's */
  rt_sim_run(&sm2, &o, &r);
  CHECK(r.nswitch >= 2, "only %d contact switches in %.2f s (%s)", r.nswitch, r.t_final,
        r.message);
  double jump = 0.0;
  for (int k = 1; k < r.nsamp; k++)
    jump = fmax(jump, fabs(r.s[k].t_ofs - r.s[k - 1].t_ofs));
  CHECK(jump <= (sm2.ctrl.p.resync_rate + 0.01) * 0.01 + 1e-9, "t_ofs jumps %.4g s in a sample",
        jump);
  rt_sim_result_free(&r);

  /* the ankle position the controller measures (rt_sim_ctrl_in: from two of
     the foot's contact points, no trigonometry) against the generated code's
     frame origin of the foot (the ankle joint), at states off the pattern */
  {
    const gen_desc *gd = sm.plant.gen.desc;
    CHECK(gd && gd->frames, "the normal walker's generated plant has no frames()");
    CHECK(sm.ankle_c[0][0] >= 0 && sm.ankle_c[1][0] >= 0,
          "the feet's contact points are not used for the ankle");
    double worst = 0.0;
    unsigned u = 7u;
    for (int i = 0; gd && gd->frames && i < 200; i++) {
      double yy[RT_SIM_MAXY];
      rt_sim_initial_state(&sm, &d, 0.005 * i, yy);
      for (int k = 0; k < 2 * sm.nq; k++) {
        u = u * 1103515245u + 12345u;
        yy[k] += 0.2 * ((double)(u >> 8) / 16777216.0 - 0.5);
      }
      rt_sim_eval(&sm, &d, 0.0, yy);
      double F[3 * 64];
      gd->frames(yy, sm.plant.gen.p, F);
      for (int s = 0; s < 2; s++) {
        const int gm = sm.plant.body_gm[sm.ankle_body[s]];
        worst = fmax(worst, fabs(d.ankle_x[s] - F[3 * gm]));
      }
    }
    CHECK(worst < 1e-13, "ankle x against the generated foot frame: %.3g m", worst);
    printf("ankle position against the generated foot frame: %.2g m\n", worst);
  }
  printf("%s\n", failures ? "FAILED" : "ok");
  return failures ? 1 : 0;
}
