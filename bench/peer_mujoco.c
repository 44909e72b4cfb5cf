/* peer_mujoco.c — MuJoCo peer (see peer_mujoco.h and peer_model.c for the
 * plane and coordinate choice). */
#include "peer_mujoco.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gu_util.h"

#ifdef GAIT_HAVE_MUJOCO
#include <mujoco/mujoco.h>

struct peer_mj {
  mjModel *m;
  mjData *d;
  int nq;
  int qadr[PEER_MAXQ];   /* our coordinate -> qpos index */
  int dadr[PEER_MAXQ];   /* our coordinate -> dof index */
  double M[PEER_MAXQ * PEER_MAXQ];
  /* force callback during peer_mj_simulate */
  peer_force_fn force;
  void *user;
  long nforce;
  int force_failed;
};

int peer_mj_available(void) { return 1; }

const char *peer_mj_version(void) { return mj_versionString(); }

/* MuJoCo's message hooks are process-wide function pointers; so is what they
 * record (one benchmark per process). */
static long g_nwarn;
static char g_warn_first[200], g_warn_last[200];

static void warn_hook(const char *msg)
{
  if (g_nwarn++ == 0)
    snprintf(g_warn_first, sizeof g_warn_first, "%s", msg);
  snprintf(g_warn_last, sizeof g_warn_last, "%s", msg);
}

static void error_hook(const char *msg)
{
  fprintf(stderr, "gait bench: MuJoCo error: %s\n", msg);
  fflush(NULL);
  exit(1);
}

long peer_mj_warnings(char *first, char *last, size_t len)
{
  if (first && len)
    snprintf(first, len, "%s", g_warn_first);
  if (last && len)
    snprintf(last, len, "%s", g_warn_last);
  return g_nwarn;
}

int peer_mj_hook_check(void)
{
  const long n0 = g_nwarn;
  char f0[sizeof g_warn_first], l0[sizeof g_warn_last];
  memcpy(f0, g_warn_first, sizeof f0);
  memcpy(l0, g_warn_last, sizeof l0);
  mju_warning("gait bench: probe of the warning hook");
  const int ok = g_nwarn == n0 + 1 && strstr(g_warn_last, "probe of the warning hook") != NULL;
  g_nwarn = n0;
  memcpy(g_warn_first, f0, sizeof f0);
  memcpy(g_warn_last, l0, sizeof l0);
  return ok;
}

peer_mj *peer_mj_new(const peer_chain *c, const char *xml, char *err, size_t errlen)
{
  mju_user_warning = warn_hook;
  mju_user_error = error_hook;
  mjVFS *vfs = calloc(1, sizeof *vfs);
  peer_mj *p = calloc(1, sizeof *p);
  if (!vfs || !p) {
    snprintf(err, errlen, "mujoco: out of memory");
    free(vfs);
    free(p);
    return NULL;
  }
  mj_defaultVFS(vfs);
  const char *fname = "gait_peer.xml";
  size_t len = strlen(xml);
  if (mj_makeEmptyFileVFS(vfs, fname, (int)len) != 0) {
    snprintf(err, errlen, "mujoco: cannot make the in-memory MJCF file");
    free(vfs);
    free(p);
    return NULL;
  }
  int fi = mj_findFileVFS(vfs, fname);
  memcpy(vfs->filedata[fi], xml, len);
  char merr[1000] = "";
  p->m = mj_loadXML(fname, vfs, merr, sizeof merr);
  mj_deleteVFS(vfs);
  free(vfs);
  if (!p->m) {
    snprintf(err, errlen, "mujoco: %s", merr);
    free(p);
    return NULL;
  }
  p->d = mj_makeData(p->m);
  p->nq = c->nq;
  if (p->m->nq != c->nq || p->m->nv != c->nq) {
    snprintf(err, errlen, "mujoco: model has nq %d nv %d, expected %d", p->m->nq, p->m->nv,
             c->nq);
    peer_mj_free(p);
    return NULL;
  }
  static const char *const rootj[3] = {"root_x", "root_y", "root_pitch"};
  for (int i = 0; i < c->nq; i++)
    p->qadr[i] = -1;
  for (int e = -2; e < c->nbody; e++) {
    const char *jn = e < 0 ? rootj[e + 2] : e == 0 ? rootj[2] : c->joint_name[e];
    int qi = e < 0 ? e + 2 : c->qidx[e];
    int id = mj_name2id(p->m, mjOBJ_JOINT, jn);
    if (id < 0) {
      snprintf(err, errlen, "mujoco: joint %s missing", jn);
      peer_mj_free(p);
      return NULL;
    }
    p->qadr[qi] = p->m->jnt_qposadr[id];
    p->dadr[qi] = p->m->jnt_dofadr[id];
  }
  return p;
}

void peer_mj_free(peer_mj *p)
{
  if (!p)
    return;
  if (p->d)
    mj_deleteData(p->d);
  if (p->m)
    mj_deleteModel(p->m);
  free(p);
}

static void set_state(peer_mj *p, const double *q, const double *qd)
{
  for (int i = 0; i < p->nq; i++) {
    p->d->qpos[p->qadr[i]] = q[i];
    p->d->qvel[p->dadr[i]] = qd ? qd[i] : 0.0;
  }
}

int peer_mj_mass(peer_mj *p, const double *q, double *M)
{
  const int n = p->nq, nv = p->m->nv;
  set_state(p, q, NULL);
  mj_fwdPosition(p->m, p->d);
  mj_fullM(p->m, p->M, p->d->qM);
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++)
      M[i * n + j] = p->M[p->dadr[i] * nv + p->dadr[j]];
  return 0;
}

int peer_mj_fwd(peer_mj *p, const double *q, const double *qd, const double *Q, double *qdd)
{
  set_state(p, q, qd);
  for (int i = 0; i < p->nq; i++)
    p->d->qfrc_applied[p->dadr[i]] = Q ? Q[i] : 0.0;
  mj_forward(p->m, p->d);
  for (int i = 0; i < p->nq; i++)
    qdd[i] = p->d->qacc[p->dadr[i]];
  mju_zero(p->d->qfrc_applied, p->m->nv);
  return 0;
}

double peer_mj_time(peer_mj *p, int what, const double *qs, const double *qds, int nstate,
                    long ncall)
{
  const mjModel *m = p->m;
  mjData *d = p->d;
  const int n = p->nq;
  double t0 = gu_now();
  for (long k = 0; k < ncall; k++) {
    const int s = (int)(k % nstate);
    set_state(p, qs + s * n, qds + s * n);
    switch (what) {
    case 0:
      mj_forward(m, d);
      break;
    case 1:
      mj_fwdPosition(m, d);
      mj_fullM(m, p->M, d->qM);
      break;
    case 2:
      mj_kinematics(m, d);
      mj_comPos(m, d);
      mj_crb(m, d);
      mj_fullM(m, p->M, d->qM);
      break;
    default:
      d->time = 0;
      mj_step(m, d);
      break;
    }
  }
  return gu_now() - t0;
}

/* MuJoCo's force hook is a process-wide callback; the run in progress is
 * found through this pointer (one run at a time, as in MuJoCo's samples). */
static peer_mj *g_run;

static void passive_cb(const mjModel *m, mjData *d)
{
  peer_mj *p = g_run;
  if (!p || !p->force)
    return;
  (void)m;
  double q[PEER_MAXQ], qd[PEER_MAXQ], Q[PEER_MAXQ];
  for (int i = 0; i < p->nq; i++) {
    q[i] = d->qpos[p->qadr[i]];
    qd[i] = d->qvel[p->dadr[i]];
  }
  p->nforce++;
  if (p->force(d->time, q, qd, Q, p->user)) {
    p->force_failed = 1;
    return;
  }
  for (int i = 0; i < p->nq; i++)
    d->qfrc_passive[p->dadr[i]] += Q[i];
}

int peer_mj_simulate(peer_mj *p, int integrator, double dt, double t_end, const double *q0,
                     const double *qd0, peer_force_fn f, void *user, int nout, double dt_out,
                     double *qout, peer_run_stats *st)
{
  mjModel *m = p->m;
  mjData *d = p->d;
  memset(st, 0, sizeof *st);
  m->opt.timestep = dt;
  m->opt.integrator = integrator ? mjINT_RK4 : mjINT_EULER;
  mj_resetData(m, d);
  set_state(p, q0, qd0);
  d->time = 0.0;
  p->force = f;
  p->user = user;
  p->nforce = 0;
  p->force_failed = 0;
  g_run = p;
  mjfGeneric old = mjcb_passive;
  mjcb_passive = passive_cb;
  const long nwarn0 = g_nwarn;
  const long per_out = lround(dt_out / dt);
  const long nstep = lround(t_end / dt);
  double t0 = gu_now();
  int k = 0;
  for (long s = 1; s <= nstep; s++) {
    mj_step(m, d);
    st->steps++;
    if (p->force_failed || d->warning[mjWARN_BADQACC].number > 0 ||
        d->warning[mjWARN_BADQPOS].number > 0 || d->warning[mjWARN_BADQVEL].number > 0) {
      st->failed = 1;
      snprintf(st->message, sizeof st->message, "unstable at t = %.4g s%s%.100s", s * dt,
               g_nwarn > nwarn0 ? "; MuJoCo: " : "", g_nwarn > nwarn0 ? g_warn_last : "");
      break;
    }
    if (s % per_out == 0 && k < nout) {
      for (int i = 0; i < p->nq; i++)
        qout[k * p->nq + i] = d->qpos[p->qadr[i]];
      k++;
    }
  }
  st->wall = gu_now() - t0;
  /* a fixed step: MuJoCo's own clock must have advanced dt per mj_step */
  if (!st->failed && fabs(d->time - (double)nstep * dt) > 1e-9 * t_end + 1e-12) {
    st->failed = 1;
    snprintf(st->message, sizeof st->message,
             "MuJoCo's clock reached %.9g s after %ld steps of %.3g s, not %.9g s", d->time,
             nstep, dt, (double)nstep * dt);
  }
  mjcb_passive = old;
  g_run = NULL;
  st->force_evals = p->nforce;
  st->t_reached = st->failed ? d->time : nstep * dt;
  for (int i = 0; i < p->nq && !st->failed; i++)
    if (!isfinite(d->qpos[p->qadr[i]]))
      st->failed = 1;
  return st->failed ? 1 : 0;
}

#else /* no MuJoCo */

int peer_mj_available(void) { return 0; }
const char *peer_mj_version(void) { return "missing"; }
int peer_mj_hook_check(void) { return 0; }
long peer_mj_warnings(char *first, char *last, size_t len)
{
  if (first && len)
    first[0] = 0;
  if (last && len)
    last[0] = 0;
  return 0;
}
peer_mj *peer_mj_new(const peer_chain *c, const char *xml, char *err, size_t errlen)
{
  (void)c;
  (void)xml;
  snprintf(err, errlen, "MuJoCo was not found when gait was built");
  return NULL;
}
void peer_mj_free(peer_mj *p) { (void)p; }
int peer_mj_mass(peer_mj *p, const double *q, double *M)
{
  (void)p, (void)q, (void)M;
  return -1;
}
int peer_mj_fwd(peer_mj *p, const double *q, const double *qd, const double *Q, double *qdd)
{
  (void)p, (void)q, (void)qd, (void)Q, (void)qdd;
  return -1;
}
double peer_mj_time(peer_mj *p, int what, const double *qs, const double *qds, int nstate,
                    long ncall)
{
  (void)p, (void)what, (void)qs, (void)qds, (void)nstate, (void)ncall;
  return -1.0;
}
int peer_mj_simulate(peer_mj *p, int integrator, double dt, double t_end, const double *q0,
                     const double *qd0, peer_force_fn f, void *user, int nout, double dt_out,
                     double *qout, peer_run_stats *st)
{
  (void)p, (void)integrator, (void)dt, (void)t_end, (void)q0, (void)qd0, (void)f;
  (void)user, (void)nout, (void)dt_out, (void)qout;
  memset(st, 0, sizeof *st);
  st->failed = 1;
  return -1;
}
#endif
