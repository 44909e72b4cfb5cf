/* gm_lookup.c — name look-ups and small queries on a loaded gm_model. */
#include "gm_model.h"

#include <string.h>

void gm_model_free(gm_model *m) { (void)m; }

int gm_model_body(const gm_model *m, const char *name) {
  for (int i = 0; i < m->nbody; i++)
    if (strcmp(m->bodies[i].name, name) == 0) return i;
  return -1;
}

int gm_model_joint(const gm_model *m, const char *joint_name) {
  for (int i = 0; i < m->nbody; i++)
    if (strcmp(m->bodies[i].joint_name, joint_name) == 0) return i;
  return -1;
}

int gm_model_contact(const gm_model *m, const char *name) {
  for (int i = 0; i < m->ncontact; i++)
    if (strcmp(m->contacts[i].name, name) == 0) return i;
  return -1;
}

int gm_model_muscle(const gm_model *m, const char *name) {
  for (int i = 0; i < m->nmuscle; i++)
    if (strcmp(m->muscles[i].name, name) == 0) return i;
  return -1;
}

int gm_model_traj(const gm_model *m, const char *joint) {
  for (int i = 0; i < m->ntraj; i++)
    if (strcmp(m->traj[i].joint, joint) == 0) return i;
  return -1;
}

int gm_model_ncoord(const gm_model *m) {
  int n = 0;
  for (int i = 0; i < m->nbody; i++) {
    switch (m->bodies[i].joint) {
    case GM_JOINT_ROOT: n += 3; break;
    case GM_JOINT_PIN:
    case GM_JOINT_DRIVEN:
    case GM_JOINT_PASSIVE: n += 1; break;
    case GM_JOINT_WELD:
    case GM_JOINT_FIXED: break;
    }
  }
  return n;
}

const char *gm_joint_type_name(gm_joint_type t) {
  switch (t) {
  case GM_JOINT_ROOT: return "root";
  case GM_JOINT_DRIVEN: return "driven";
  case GM_JOINT_PASSIVE: return "passive";
  case GM_JOINT_WELD: return "weld";
  case GM_JOINT_PIN: return "pin";
  case GM_JOINT_FIXED: return "fixed";
  }
  return "?";
}
