/* bench_sim_probe.c — analysis tool for the walking controller.
 *
 * usage: bench_sim_probe MODEL [kin] [key=value ...]
 *   kin        print the kinematic walk of the pattern (configuration =
 *              pattern(t), trunk upright, lowest point on the floor): per 2 %
 *              of the stride the four contact points' heights relative to the
 *              lowest, the support point and the hip's speed over it; then the
 *              kinematic stride length and speed.
 *   otherwise  run the walker and print the verdict and one line per heel
 *              strike: time, foot, step length, thigh angles and targets,
 *              trunk speed, peak vertical force and joint torques since the
 *              previous heel strike.
 * Overrides (applied after the model file): controller parameters by their
 * rt_ctrl_params name (c_v, c_d, kp_trunk, k_clock, ...), kp.hip / kd.knee
 * ..., contact cmax dmax k v_slip n_smooth, off.<joint> (trajectory offset), amp.<joint>
 * (scale of the harmonics), t_end, phase, rtol, atol, settle, settle_phase, spring_k,
 * spring_rest.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rt_verdict.h"

static const char *const JN[3] = {"hip", "knee", "ankle"};

static int set(rt_sim_model *sm, rt_sim_opts *o, const char *kv)
{
  char key[64];
  const char *eq = strchr(kv, '=');
  if (!eq || eq - kv >= (long)sizeof key)
    return -1;
  memcpy(key, kv, (size_t)(eq - kv));
  key[eq - kv] = 0;
  char *end;
  const double v = strtod(eq + 1, &end);
  if (end == eq + 1 || *end || !isfinite(v))
    return -1; /* not a number: refused by the caller, with the argument */
  rt_ctrl_params *p = &sm->ctrl.p;
#define F(name)                                                                              \
  if (!strcmp(key, #name)) {                                                                 \
    p->name = v;                                                                             \
    return 0;                                                                                \
  }
  F(v_des) F(kp_vel) F(ki_vel) F(kp_pitch) F(ki_pitch) F(theta1_nom) F(pitch_sign)
  F(tofs_tau) F(tofs_max) F(kp_trunk) F(kd_trunk) F(pitch_des) F(c_v) F(c_d) F(d_nom)
  F(k_lean) F(k_clock) F(rate_max) F(blend) F(stance_end) F(swing_tau_max) F(lean_max) F(phase_hs) F(resync_rate)
  F(handover) F(min_swing)
#undef F
  if (!strcmp(key, "balance")) { p->balance = (int)v; return 0; }
  if (!strcmp(key, "contact_switch")) { p->contact_switch = (int)v; return 0; }
  for (int j = 0; j < 3; j++) {
    char b[32];
    snprintf(b, sizeof b, "kp.%s", JN[j]);
    if (!strcmp(key, b)) { p->kp[j] = v; return 0; }
    snprintf(b, sizeof b, "kd.%s", JN[j]);
    if (!strcmp(key, b)) { p->kd[j] = v; return 0; }
    snprintf(b, sizeof b, "kps.%s", JN[j]);
    if (!strcmp(key, b)) { p->kp_st[j] = v; return 0; }
    snprintf(b, sizeof b, "kds.%s", JN[j]);
    if (!strcmp(key, b)) { p->kd_st[j] = v; return 0; }
    snprintf(b, sizeof b, "off.%s", JN[j]);
    if (!strcmp(key, b)) { sm->ctrl.traj[j].offset = v; return 0; }
    snprintf(b, sizeof b, "c0.%s", JN[j]);
    if (!strcmp(key, b)) { sm->ctrl.traj[j].c0 = v; return 0; }
    snprintf(b, sizeof b, "amp.%s", JN[j]);
    if (!strcmp(key, b)) {
      for (int k = 0; k < sm->ctrl.traj[j].nh; k++) {
        sm->ctrl.traj[j].a[k] *= v;
        sm->ctrl.traj[j].b[k] *= v;
      }
      return 0;
    }
  }
  if (!strcmp(key, "cmax")) { sm->contact.cmax = v; return 0; }
  if (!strcmp(key, "dmax")) { sm->contact.dmax = v; return 0; }
  if (!strcmp(key, "k")) { sm->contact.k = v; return 0; }
  if (!strcmp(key, "v_slip")) { sm->contact.v_slip = v; return 0; }
  if (!strcmp(key, "n_smooth")) { sm->contact.n_smooth = v; return 0; }
  if (!strcmp(key, "atol")) { o->atol = v; return 0; }
  if (!strcmp(key, "settle")) { o->settle = v; return 0; }
  if (!strcmp(key, "t_end")) { o->t_end = v; return 0; }
  if (!strcmp(key, "phase")) { o->phase0 = v; return 0; }
  if (!strcmp(key, "settle_phase")) { o->settle_phase = v; return 0; }
  if (!strcmp(key, "rtol")) { o->rtol = v; return 0; }
  if (!strcmp(key, "spring_k") || !strcmp(key, "spring_rest")) {
    for (int i = 0; i < sm->nq; i++)
      if (sm->plant.ckind[i] == RT_COORD_PASSIVE) {
        if (key[7] == 'k') sm->spring_k[i] = v;
        else sm->spring_rest[i] = v;
      }
    return 0;
  }
  return -1;
}

static void kin(const rt_sim_model *sm)
{
  static rt_sim_data d;
  const rt_plant *p = &sm->plant;
  const rt_ctrl *c = &sm->ctrl;
  const int N = 200;
  double stride = 0.0, ds = 0.0, clr = 1.0;
  /* per sample: right/left foot on the floor (lowest point within 2 mm),
   * flat (heel and toe within 3 mm), heel down, toe down */
  static unsigned char on[2][200], flat[2][200], heel[2][200], toe[2][200];
  int verbose = 0;
  (void)verbose;
  printf("  ph   r_heel  r_toe  l_heel  l_toe  (m above the lowest)  support  v_hip\n");
  for (int i = 0; i < N; i++) {
    const double ph = (double)i / N;
    double y[RT_SIM_MAXY];
    memset(y, 0, sizeof y);
    double *q = y, *qd = y + sm->nq;
    rt_ctrl_targets tg;
    rt_ctrl_targets_eval(c, 0.0, ph * c->period, &tg);
    for (int s = 0; s < 2; s++)
      for (int j = 0; j < 3; j++) {
        int k = c->coord[s][j];
        if (k < 0 || !c->have[j])
          continue;
        q[k] = tg.q_des[s][j];
        qd[k] = tg.qd_des[s][j];
      }
    for (int k = 3; k < sm->nq; k++)
      if (p->ckind[k] == RT_COORD_PASSIVE)
        q[k] = sm->spring_rest[k];
    p->eval(p, q, qd, &d.po);
    int lo = 0;
    for (int k = 1; k < p->ncontact; k++)
      if (d.po.cpos[k][1] < d.po.cpos[lo][1])
        lo = k;
    const double vh = -d.po.cvel[lo][0];
    stride += vh * c->period / N;
    for (int f = 0; f < 2; f++) {
      const double hh = d.po.cpos[2 * f][1] - d.po.cpos[lo][1];
      const double tt = d.po.cpos[2 * f + 1][1] - d.po.cpos[lo][1];
      heel[f][i] = hh < 0.002;
      toe[f][i] = tt < 0.002;
      on[f][i] = heel[f][i] || toe[f][i];
      flat[f][i] = hh < 0.003 && tt < 0.003;
    }
    {
      double mr = fmin(d.po.cpos[0][1], d.po.cpos[1][1]), ml = fmin(d.po.cpos[2][1], d.po.cpos[3][1]);
      if (fabs(mr - ml) < 0.002)
        ds += 1.0 / N;
      (void)ml;
      if (ph > 0.6 && ph < 0.95 && mr - d.po.cpos[lo][1] < clr)
        clr = mr - d.po.cpos[lo][1];
    }
    if (i % 4 == 0) {
      printf("%5.2f", ph);
      for (int k = 0; k < p->ncontact; k++)
        printf(" %7.4f", d.po.cpos[k][1] - d.po.cpos[lo][1]);
      printf("   %-8s %6.3f\n", sm->plant.model->contacts[lo].name, vh);
    }
  }
  /* Phase intervals (cyclic) of each flag, right foot then left. */
  const char *const fn[2] = {"right", "left"};
  for (int f = 0; f < 2; f++) {
    const unsigned char *fl[4] = {on[f], flat[f], heel[f], toe[f]};
    const char *const nm[4] = {"on the floor", "flat (heel, toe < 3 mm)", "heel down",
                               "toe down"};
    for (int g = 0; g < 4; g++) {
      printf("  %-5s %-24s", fn[f], nm[g]);
      int any = 0;
      for (int i = 0; i < N; i++) {
        const int prev = fl[g][(i + N - 1) % N];
        if (fl[g][i] && !prev) {
          int j = i;
          while (fl[g][(j + 1) % N] && (j + 1) % N != i)
            j++;
          printf(" %.3f-%.3f", (double)i / N, (double)((j + 1) % N) / N);
          any = 1;
        }
      }
      if (!any)
        printf(fl[g][0] ? " always" : " never");
      printf("\n");
    }
  }
  printf("kinematic stride %.3f m, speed %.3f m/s at clock rate 1; double support "
         "(both feet within 2 mm) %.3f of the stride; right foot's swing clearance (60-95 %%) %.4f m\n",
         stride, stride / c->period, ds, clr);
}

int main(int argc, char **argv)
{
  static gm_model m;
  static rt_sim_model sm;
  static rt_sim_result r;
  char err[512];
  if (argc < 2) {
    fprintf(stderr, "usage: bench_sim_probe MODEL [kin] [key=value ...]\n");
    return 2;
  }
  if (gm_model_load(argv[1], &m, err, sizeof err) ||
      rt_sim_model_init(&sm, &m, NULL, err, sizeof err)) {
    fprintf(stderr, "%s\n", err);
    return 2;
  }
  rt_sim_opts o = rt_sim_opts_default(&m);
  o.rtol = 1e-6;
  int do_kin = 0, quiet = 0;
  double trace0 = -1.0, trace1 = -1.0;
  for (int i = 2; i < argc; i++) {
    if (!strcmp(argv[i], "kin"))
      do_kin = 1;
    else if (!strcmp(argv[i], "quiet"))
      quiet = 1;
    else if (!strncmp(argv[i], "trace=", 6)) /* trace=T0,T1: samples in [T0, T1] */
      sscanf(argv[i] + 6, "%lf,%lf", &trace0, &trace1);
    else if (set(&sm, &o, argv[i])) {
      fprintf(stderr,
              "bench_sim_probe: override '%s': unknown key, or a value that is not a number\n",
              argv[i]);
      return 2;
    }
  }
  if (do_kin) {
    kin(&sm);
    return 0;
  }
  rt_sim_run(&sm, &o, &r);
  rt_verdict_limits L = rt_verdict_limits_for(rt_verdict_prosthetic(&m), o.t_end);
  rt_verdict v;
  rt_verdict_eval(&r, &L, &v);
  if (!quiet) {
    printf("   t     foot step_m  thigh_lead(tgt)  thigh_trail(tgt)  v_trunk  Fy_BW  tau hip knee ankle  tofs\n");
    /* merge heel strikes */
    int i = 0, j = 0, ks = 0;
    while (i < r.nhs[0] || j < r.nhs[1]) {
      int f = (j >= r.nhs[1] || (i < r.nhs[0] && r.hs[0][i] < r.hs[1][j])) ? 0 : 1;
      double th = f == 0 ? r.hs[0][i++] : r.hs[1][j++];
      while (ks < r.nsamp - 1 && r.s[ks + 1].t <= th)
        ks++;
      static int kprev = 0;
      const rt_sim_sample *s = &r.s[ks];
      double fy = 0, tq[3] = {0, 0, 0};
      for (int k = kprev; k <= ks; k++) {
        for (int ft = 0; ft < 2; ft++)
          fy = fmax(fy, r.s[k].foot_f[ft][1]);
        for (int jj = 0; jj < 3; jj++)
          for (int sd = 0; sd < 2; sd++) {
            int cc = sm.ctrl.coord[sd][jj];
            if (cc >= 0)
              tq[jj] = fmax(tq[jj], fabs(r.s[k].tau[cc]));
          }
      }
      kprev = ks;
      /* heel x of each foot: contacts 0,1 right (heel, toe), 2,3 left */
      int hl = f == 0 ? 0 : 2, ho = f == 0 ? 2 : 0;
      double step = s->cpos[hl][0] - s->cpos[ho][0];
      const int tb[2] = {sm.thigh_body[0], sm.thigh_body[1]};
      (void)tb;
      /* absolute thigh = pitch + hip */
      double thl = s->q[2] + s->q[sm.ctrl.coord[f][0]];
      double tht = s->q[2] + s->q[sm.ctrl.coord[1 - f][0]];
      printf("%6.3f  %s  %6.3f   %6.3f(%6.3f)   %6.3f(%6.3f)   %6.3f  %5.2f  %5.0f %5.0f %5.0f  %6.3f\n",
             th, f ? "L" : "R", step, thl, s->q_des[f][0], tht, s->q_des[1 - f][0], s->trunk_v,
             fy / r.body_weight, tq[0], tq[1], tq[2], s->t_ofs);
    }
  }
  if (trace1 > trace0) {
    printf("   t     phase_R phase_L  Fy_R/BW Fy_L/BW  heelR_y toeR_y heelL_y toeL_y  thighR(tgt) thighL(tgt) tau_hipR tau_hipL\n");
    for (int k = 0; k < r.nsamp; k++) {
      const rt_sim_sample *s = &r.s[k];
      if (s->t < trace0 || s->t > trace1)
        continue;
      const int hr = sm.ctrl.coord[0][0], hl = sm.ctrl.coord[1][0];
      printf("%6.3f  %6.3f %6.3f  %6.2f %6.2f  %7.4f %7.4f %7.4f %7.4f  %6.3f(%6.3f) %6.3f(%6.3f) %7.1f %7.1f\n",
             s->t, rt_ctrl_phase(&sm.ctrl, s->t, s->t_ofs, RT_RIGHT),
             rt_ctrl_phase(&sm.ctrl, s->t, s->t_ofs, RT_LEFT), s->foot_f[0][1] / r.body_weight,
             s->foot_f[1][1] / r.body_weight, s->cpos[0][1], s->cpos[1][1], s->cpos[2][1],
             s->cpos[3][1], s->q[2] + s->q[hr], s->q_des[0][0], s->q[2] + s->q[hl],
             s->q_des[1][0], s->tau[hr], s->tau[hl]);
    }
  }
  {
    /* ankle: peak |torque| and angle range over the verdict's window (the
       flexible-ankle stiffness of thesis 4.1.5.1 is their ratio) */
    double tmax = 0, qlo = 1e9, qhi = -1e9;
    const double t0 = r.t_final - 7.0 > 0 ? r.t_final - 7.0 : 0.0;
    for (int k = 0; k < r.nsamp; k++)
      for (int sd = 0; sd < 2; sd++) {
        const int cc = sm.ctrl.coord[sd][RT_ANKLE];
        if (cc < 0 || r.s[k].t < t0)
          continue;
        tmax = fmax(tmax, fabs(r.s[k].tau[cc]));
        qlo = fmin(qlo, r.s[k].q[cc]);
        qhi = fmax(qhi, r.s[k].q[cc]);
      }
    if (qhi >= qlo)
      printf("ankle over %.1f-%.1f s: peak |torque| %.1f N m, angle %.4f .. %.4f rad (range %.4f; "
             "ratio %.1f N m/rad)\n", t0, r.t_final, tmax, qlo, qhi, qhi - qlo, tmax / (qhi - qlo));
  }
  printf("%s: %s at %.2f s, %d contact switches\n", m.name, rt_sim_status_str(r.status),
         r.t_final, r.nswitch);
  for (int k = 0; k < v.ncheck; k++)
    printf("  [%s] %-20s %s\n", v.c[k].pass ? "pass" : "FAIL", v.c[k].name, v.c[k].detail);
  printf("verdict: %s\n", v.walks ? "WALKS" : "does not walk");
  printf("stepper: %ld steps, %ld residuals, %ld Newton matrices, %.1f ms\n", r.steps,
         r.res_evals, r.jac_evals, 1e3 * r.wall);
  rt_sim_result_free(&r);
  return v.walks ? 0 : 1;
}
