/* study_driver.c — one model through the study pipeline (see study.h). */
#include <stdlib.h>
#include <string.h>

#include "study.h"

int study_run_model(const char *path, const study_opts *o, study_optimise_fn hook, void *user,
                    study_walker *w, char *err, size_t errlen)
{
  gm_model *m = malloc(sizeof *m);
  memset(w, 0, sizeof *w);
  if (!m) {
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  const int rc = gm_model_load(path, m, err, errlen)
                     ? -1
                     : study_run_loaded(m, o, hook, user, w, err, errlen);
  free(m);
  return rc;
}

int study_run_loaded(const gm_model *m, const study_opts *o, study_optimise_fn hook, void *user,
                     study_walker *w, char *err, size_t errlen)
{
  const char *path = m->path;
  rt_sim_model *sm = malloc(sizeof *sm);
  study_opt_out *op = calloc(1, sizeof *op);
  int rc = -1;
  memset(w, 0, sizeof *w);
  if (!sm || !op) {
    snprintf(err, errlen, "out of memory");
    goto out;
  }
  if (rt_sim_model_init(sm, m, o->plant, err, errlen))
    goto out;
  const int hr = (hook ? hook : study_optimise_unavailable)(m, sm, o, user, op);
  if (hr == -2) {
    snprintf(err, errlen, "%s: search %s", path, op->message);
    rc = -2;
    goto out;
  }
  if (hr < 0) {
    snprintf(err, errlen, "%s: optimisation failed: %s", path, op->message);
    if (hr == -3)
      rc = -3; /* a file it could not write (its checkpoint): not bad input */
    goto out;
  }
  int optimised = 0;
  if (hr == 0 && op->ran) {
    if (study_coef_set(sm, op->coef, op->ncoef)) {
      snprintf(err, errlen, "%s: the optimiser returned %d coefficients, the model has %d", path,
               op->ncoef, study_coef_get(sm, (double[STUDY_MAXCOEF]){0}));
      goto out;
    }
    if (op->have_spring)
      for (int i = 0; i < sm->nq; i++)
        if (sm->plant.ckind[i] == RT_COORD_PASSIVE) {
          sm->spring_k[i] = op->spring[0];
          sm->spring_c[i] = op->spring[1];
          sm->spring_rest[i] = op->spring[2];
        }
    optimised = 1;
  } else {
    op->ran = 0;
  }
  if (study_walker_run_sm(m, sm, o, optimised, w, err, errlen))
    goto out;
  w->opt = op;
  op = NULL;
  rc = 0;
out:
  free(op);
  free(sm);
  return rc;
}
