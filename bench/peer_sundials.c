/* peer_sundials.c — CVODE and IDA peers (see peer_sundials.h). */
#include "peer_sundials.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gu_util.h"

#ifdef GAIT_HAVE_SUNDIALS
#include <cvode/cvode.h>
#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_version.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

int peer_sun_available(void) { return 1; }

const char *peer_sun_version(void)
{
  static char v[32];
  if (SUNDIALSGetVersion(v, (int)sizeof v))
    return "?";
  return v;
}

typedef struct cb_ctx {
  peer_rhs_fn f;
  peer_res_fn F;
  peer_rhs_jac_fn fjac;
  peer_res_jac_fn Fjac;
  void *user;
  long n;
} cb_ctx;

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector yd, void *ud)
{
  cb_ctx *c = ud;
  c->n++;
  return c->f(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd), c->user) ? 1 : 0;
}

static int ida_res(sunrealtype t, N_Vector y, N_Vector yd, N_Vector r, void *ud)
{
  cb_ctx *c = ud;
  c->n++;
  return c->F(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd), N_VGetArrayPointer(r),
              c->user)
             ? 1
             : 0;
}

/* Dense SUNMatrix data are column-major with leading dimension ny, the
 * storage our callbacks write. */
static int cv_jac(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector t1,
                  N_Vector t2, N_Vector t3)
{
  cb_ctx *c = ud;
  (void)t1, (void)t2, (void)t3;
  return c->fjac(t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy), SUNDenseMatrix_Data(J),
                 c->user)
             ? 1
             : 0;
}

static int ida_jac(sunrealtype t, sunrealtype cj, N_Vector y, N_Vector yd, N_Vector r,
                   SUNMatrix J, void *ud, N_Vector t1, N_Vector t2, N_Vector t3)
{
  cb_ctx *c = ud;
  (void)r, (void)t1, (void)t2, (void)t3;
  return c->Fjac(t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd), cj, SUNDenseMatrix_Data(J),
                 c->user)
             ? 1
             : 0;
}

static void silent_err(int code, const char *module, const char *fn, char *msg, void *ud)
{
  peer_run_stats *st = ud;
  (void)code;
  snprintf(st->message, sizeof st->message, "%s %s: %.100s", module, fn, msg);
}

int peer_cvode_run(int ny, peer_rhs_fn f, peer_rhs_jac_fn jac, void *user, const double *y0,
                   const peer_sun_opts *o, double *yout, peer_run_stats *st)
{
  memset(st, 0, sizeof *st);
  SUNContext ctx;
  if (SUNContext_Create(NULL, &ctx)) {
    st->failed = 1;
    snprintf(st->message, sizeof st->message, "SUNContext_Create failed");
    return 1;
  }
  cb_ctx cb = {f, NULL, jac, NULL, user, 0};
  N_Vector y = N_VNew_Serial(ny, ctx);
  memcpy(N_VGetArrayPointer(y), y0, sizeof(double) * (size_t)ny);
  void *mem = CVodeCreate(CV_BDF, ctx);
  SUNMatrix A = SUNDenseMatrix(ny, ny, ctx);
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
  int rc = CVodeInit(mem, cv_rhs, 0.0, y);
  rc |= CVodeSStolerances(mem, o->rtol, o->atol);
  rc |= CVodeSetUserData(mem, &cb);
  rc |= CVodeSetLinearSolver(mem, LS, A);
  if (jac)
    rc |= CVodeSetJacFn(mem, cv_jac);
  rc |= CVodeSetMaxNumSteps(mem, 10000000);
  rc |= CVodeSetErrHandlerFn(mem, silent_err, st);
  if (o->h_max > 0)
    rc |= CVodeSetMaxStep(mem, o->h_max);
  rc |= CVodeSetStopTime(mem, o->t_end);
  double t0 = gu_now(), t = 0.0;
  if (rc) {
    st->failed = 1;
  } else {
    for (int k = 0; k < o->nout; k++) {
      double tk = (k + 1) * o->dt_out;
      if (tk > o->t_end * (1 + 1e-12))
        break;
      int r = CVode(mem, tk, y, &t, CV_NORMAL);
      if (r < 0) {
        st->failed = 1;
        break;
      }
      memcpy(yout + (size_t)k * (size_t)o->nsave, N_VGetArrayPointer(y),
             sizeof(double) * (size_t)o->nsave);
    }
  }
  st->wall = gu_now() - t0;
  long ns = 0;
  CVodeGetNumSteps(mem, &ns);
  st->steps = ns;
  CVodeGetNumJacEvals(mem, &ns);
  st->jac_evals = ns;
  st->force_evals = cb.n;
  st->t_reached = t;
  CVodeFree(&mem);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(y);
  SUNContext_Free(&ctx);
  return st->failed;
}

int peer_ida_run(int ny, peer_res_fn F, peer_res_jac_fn jac, void *user, const double *y0,
                 const double *yd0, const peer_sun_opts *o, double *yout,
                 peer_run_stats *st)
{
  memset(st, 0, sizeof *st);
  SUNContext ctx;
  if (SUNContext_Create(NULL, &ctx)) {
    st->failed = 1;
    return 1;
  }
  cb_ctx cb = {NULL, F, NULL, jac, user, 0};
  N_Vector y = N_VNew_Serial(ny, ctx), yd = N_VNew_Serial(ny, ctx);
  memcpy(N_VGetArrayPointer(y), y0, sizeof(double) * (size_t)ny);
  memcpy(N_VGetArrayPointer(yd), yd0, sizeof(double) * (size_t)ny);
  void *mem = IDACreate(ctx);
  SUNMatrix A = SUNDenseMatrix(ny, ny, ctx);
  SUNLinearSolver LS = SUNLinSol_Dense(y, A, ctx);
  int rc = IDAInit(mem, ida_res, 0.0, y, yd);
  rc |= IDASStolerances(mem, o->rtol, o->atol);
  rc |= IDASetUserData(mem, &cb);
  rc |= IDASetLinearSolver(mem, LS, A);
  if (jac)
    rc |= IDASetJacFn(mem, ida_jac);
  rc |= IDASetMaxNumSteps(mem, 10000000);
  rc |= IDASetErrHandlerFn(mem, silent_err, st);
  if (o->h_max > 0)
    rc |= IDASetMaxStep(mem, o->h_max);
  rc |= IDASetStopTime(mem, o->t_end);
  double t0 = gu_now(), t = 0.0;
  if (rc) {
    st->failed = 1;
  } else {
    for (int k = 0; k < o->nout; k++) {
      double tk = (k + 1) * o->dt_out;
      if (tk > o->t_end * (1 + 1e-12))
        break;
      int r = IDASolve(mem, tk, &t, y, yd, IDA_NORMAL);
      if (r < 0) {
        st->failed = 1;
        break;
      }
      memcpy(yout + (size_t)k * (size_t)o->nsave, N_VGetArrayPointer(y),
             sizeof(double) * (size_t)o->nsave);
    }
  }
  st->wall = gu_now() - t0;
  long ns = 0;
  IDAGetNumSteps(mem, &ns);
  st->steps = ns;
  IDAGetNumJacEvals(mem, &ns);
  st->jac_evals = ns;
  st->force_evals = cb.n;
  st->t_reached = t;
  IDAFree(&mem);
  SUNLinSolFree(LS);
  SUNMatDestroy(A);
  N_VDestroy(y);
  N_VDestroy(yd);
  SUNContext_Free(&ctx);
  return st->failed;
}

#else

int peer_sun_available(void) { return 0; }
const char *peer_sun_version(void) { return "missing"; }
int peer_cvode_run(int ny, peer_rhs_fn f, peer_rhs_jac_fn jac, void *user, const double *y0,
                   const peer_sun_opts *o, double *yout, peer_run_stats *st)
{
  (void)ny, (void)f, (void)jac, (void)user, (void)y0, (void)o, (void)yout;
  memset(st, 0, sizeof *st);
  st->failed = 1;
  snprintf(st->message, sizeof st->message, "SUNDIALS was not found when gait was built");
  return 1;
}
int peer_ida_run(int ny, peer_res_fn F, peer_res_jac_fn jac, void *user, const double *y0,
                 const double *yd0, const peer_sun_opts *o, double *yout,
                 peer_run_stats *st)
{
  (void)ny, (void)F, (void)jac, (void)user, (void)y0, (void)yd0, (void)o, (void)yout;
  memset(st, 0, sizeof *st);
  st->failed = 1;
  snprintf(st->message, sizeof st->message, "SUNDIALS was not found when gait was built");
  return 1;
}
#endif
