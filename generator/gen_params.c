/* gen_params.c — parameters and structure hash of a model, as the emitted
 * descriptors (gen_desc.h) name them.  Used by the generator and the runtime. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gen_desc.h"
#include "gen_mech.h"

uint64_t gen_structure_hash(const gm_model *m)
{
  gen_layout *L = malloc(sizeof *L);
  char err[256];
  uint64_t h = 0;
  if (L && gen_layout_build(m, L, err, sizeof err) == 0)
    h = gen_layout_hash(m, L);
  free(L);
  return h;
}

int gen_param_value(const gm_model *m, const char *name, double *out)
{
  if (!strcmp(name, "gravity")) {
    *out = m->sim.gravity;
    return 0;
  }
  const char *dot = strrchr(name, '.');
  if (!dot || dot == name || (size_t)(dot - name) >= GM_NAME_MAX)
    return -1;
  char owner[GM_NAME_MAX];
  memcpy(owner, name, (size_t)(dot - name));
  owner[dot - name] = '\0';
  const char *what = dot + 1;
  for (int k = 0; k < m->nbody; k++) {
    const gm_body *b = &m->bodies[k];
    if (strcmp(b->name, owner))
      continue;
    if (!strcmp(what, "mass")) *out = b->mass;
    else if (!strcmp(what, "izz")) *out = b->izz;
    else if (!strcmp(what, "com_x")) *out = b->com[0];
    else if (!strcmp(what, "com_y")) *out = b->com[1];
    else if (!strcmp(what, "joint_x")) *out = b->joint_pos[0];
    else if (!strcmp(what, "joint_y")) *out = b->joint_pos[1];
    else if (!strcmp(what, "weld_angle")) *out = b->weld_angle;
    else return -1;
    return 0;
  }
  for (int c = 0; c < m->ncontact; c++) {
    const gm_contact *ct = &m->contacts[c];
    if (strcmp(ct->name, owner))
      continue;
    if (!strcmp(what, "x")) *out = ct->pos[0];
    else if (!strcmp(what, "y")) *out = ct->pos[1];
    else return -1;
    return 0;
  }
  return -1;
}

int gen_params_fill(const gen_desc *d, const gm_model *m, double *p, char *err,
                    size_t errlen)
{
  uint64_t h = gen_structure_hash(m);
  if (h != d->structure_hash) {
    snprintf(err, errlen,
             "%s: model structure (hash %016llx) does not match generated code '%s' "
             "(hash %016llx, from %s); regenerate",
             m->path, (unsigned long long)h, d->name, (unsigned long long)d->structure_hash,
             d->model_file);
    return -1;
  }
  for (int i = 0; i < d->np_model; i++) {
    if (gen_param_value(m, d->p_names[i], &p[i]) != 0) {
      snprintf(err, errlen, "%s: model has no parameter '%s' needed by '%s'", m->path,
               d->p_names[i], d->name);
      return -1;
    }
  }
  if (d->params && d->np > d->np_model)
    d->params(p, p + d->np_model);
  return 0;
}
