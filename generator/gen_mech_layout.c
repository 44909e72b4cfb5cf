/* gen_mech_layout.c — coordinates, lumped bodies and parameters of a model.
 * Plain data, no symbolic engine: the runtime side uses it too (through
 * gen_structure_hash and gen_params_fill). */
#include <stdio.h>
#include <string.h>

#include "gen_desc.h"
#include "gen_mech.h"
#include "gu_util.h"

static int add_param(gen_layout *L, const char *owner, const char *what)
{
  int i = L->np++;
  if (what)
    snprintf(L->p_names[i], GEN_PNAME_MAX, "%s.%s", owner, what);
  else
    snprintf(L->p_names[i], GEN_PNAME_MAX, "%s", owner);
  return i;
}

int gen_layout_build(const gm_model *m, gen_layout *L, char *err, size_t errlen)
{
  memset(L, 0, sizeof *L);
  if (m->nbody < 1 || m->nbody > GM_MAX_BODIES) {
    snprintf(err, errlen, "%s: model has %d bodies (need 1..%d)", m->path, m->nbody,
             GM_MAX_BODIES);
    return -1;
  }
  if (m->ncontact < 0 || m->ncontact > GM_MAX_CONTACTS) {
    snprintf(err, errlen, "%s: model has %d contacts", m->path, m->ncontact);
    return -1;
  }
  const gm_body *root = &m->bodies[0];
  if (root->parent != -1) {
    snprintf(err, errlen, "%s:%d: %s: the first body must be the root (parent -1)",
             m->path, root->line, root->name);
    return -1;
  }
  switch (root->joint) {
  case GM_JOINT_ROOT:  /* free planar root: x, y, pitch */
    L->root_kind = 0;
    L->nroot = 3;
    strcpy(L->q_names[0], "x");
    strcpy(L->q_names[1], "y");
    strcpy(L->q_names[2], "pitch");
    break;
  case GM_JOINT_PIN:   /* revolute joint to the world: one angle */
    L->root_kind = 1;
    L->nroot = 1;
    snprintf(L->q_names[0], GM_NAME_MAX, "%s", root->joint_name);
    break;
  case GM_JOINT_FIXED: /* welded to the world: no coordinate */
    L->root_kind = 2;
    L->nroot = 0;
    break;
  default:
    snprintf(err, errlen, "%s:%d: %s: the root body's joint must be root, pin or fixed",
             m->path, root->line, root->name);
    return -1;
  }
  L->nq = L->nroot;
  for (int i = 0; i < L->nroot; i++)
    L->q_frame[i] = 0;
  L->frame_q[0] = L->nroot - 1; /* -1 for a fixed root: angle weld_angle */
  L->body_frame[0] = 0;
  L->frame_body[0] = 0;
  L->nbody = 1;

  int weld_of[GM_MAX_BODIES];
  for (int k = 1; k < m->nbody; k++) {
    const gm_body *b = &m->bodies[k];
    weld_of[k] = 0;
    if (b->parent < 0 || b->parent >= k) {
      snprintf(err, errlen, "%s:%d: %s: parent must be an earlier body", m->path, b->line,
               b->name);
      return -1;
    }
    L->frame_q[k] = -1;
    switch (b->joint) {
    case GM_JOINT_DRIVEN:
    case GM_JOINT_PASSIVE:
      if (L->nq >= GEN_MAXQ) {
        snprintf(err, errlen, "%s:%d: %s: too many coordinates", m->path, b->line, b->name);
        return -1;
      }
      L->frame_q[k] = L->nq;
      L->q_frame[L->nq] = k;
      snprintf(L->q_names[L->nq], GM_NAME_MAX, "%s", b->joint_name);
      L->nq++;
      break;
    case GM_JOINT_WELD:
      weld_of[k] = b->weld_reaction ? 1 : 2;
      break;
    default:
      snprintf(err, errlen, "%s:%d: %s: only the first body may have the root joint",
               m->path, b->line, b->name);
      return -1;
    }
    if (weld_of[k] == 2) {
      L->frame_body[k] = L->frame_body[b->parent]; /* lumped into the parent */
    } else {
      L->body_frame[L->nbody] = k;
      L->frame_body[k] = L->nbody++;
    }
  }
  /* Virtual coordinates of the reaction welds come after the real ones. */
  for (int k = 1; k < m->nbody; k++) {
    if (weld_of[k] != 1)
      continue;
    int i = L->nq + L->nvirt;
    if (i >= GEN_MAXQ) {
      snprintf(err, errlen, "%s:%d: %s: too many coordinates", m->path, m->bodies[k].line,
               m->bodies[k].name);
      return -1;
    }
    L->frame_q[k] = i;
    L->q_frame[i] = k;
    snprintf(L->q_names[i], GM_NAME_MAX, "%s", m->bodies[k].joint_name);
    L->weld_frame[L->nvirt] = k;
    L->nvirt++;
  }
  L->nweld = L->nvirt;

  /* Parameters: per body, then per contact, then gravity. */
  for (int k = 0; k < m->nbody; k++) {
    const gm_body *b = &m->bodies[k];
    for (int s = 0; s < GEN_PB_N; s++)
      L->p_body[k][s] = -1;
    L->p_body[k][GEN_PB_MASS] = add_param(L, b->name, "mass");
    L->p_body[k][GEN_PB_IZZ] = add_param(L, b->name, "izz");
    L->p_body[k][GEN_PB_COMX] = add_param(L, b->name, "com_x");
    L->p_body[k][GEN_PB_COMY] = add_param(L, b->name, "com_y");
    if (k > 0 || L->root_kind != 0) {
      L->p_body[k][GEN_PB_JOINTX] = add_param(L, b->name, "joint_x");
      L->p_body[k][GEN_PB_JOINTY] = add_param(L, b->name, "joint_y");
    }
    if ((k > 0 && b->joint == GM_JOINT_WELD) || (k == 0 && L->root_kind == 2))
      L->p_body[k][GEN_PB_WELD] = add_param(L, b->name, "weld_angle");
  }
  for (int c = 0; c < m->ncontact; c++) {
    const gm_contact *ct = &m->contacts[c];
    if (ct->body < 0 || ct->body >= m->nbody) {
      snprintf(err, errlen, "%s:%d: %s: contact body out of range", m->path, ct->line,
               ct->name);
      return -1;
    }
    L->p_contact[c][0] = add_param(L, ct->name, "x");
    L->p_contact[c][1] = add_param(L, ct->name, "y");
  }
  L->p_gravity = add_param(L, "gravity", NULL);
  return 0;
}

static uint64_t hash_str(uint64_t h, const char *s)
{
  return gu_fnv1a(h, s, strlen(s) + 1);
}

static uint64_t hash_int(uint64_t h, long v)
{
  unsigned char b[8];
  for (int i = 0; i < 8; i++)
    b[i] = (unsigned char)((unsigned long long)v >> (8 * i));
  return gu_fnv1a(h, b, sizeof b);
}

uint64_t gen_layout_hash(const gm_model *m, const gen_layout *L)
{
  uint64_t h = hash_str(GU_FNV_INIT, "gait structure");
  h = hash_int(h, GEN_DESC_ABI);
  h = hash_int(h, L->root_kind);
  h = hash_int(h, m->nbody);
  for (int k = 0; k < m->nbody; k++) {
    const gm_body *b = &m->bodies[k];
    h = hash_str(h, b->name);
    h = hash_int(h, b->parent);
    h = hash_int(h, (long)b->joint);
    h = hash_int(h, b->joint == GM_JOINT_WELD ? b->weld_reaction != 0 : 0);
  }
  h = hash_int(h, m->ncontact);
  for (int c = 0; c < m->ncontact; c++) {
    h = hash_str(h, m->contacts[c].name);
    h = hash_int(h, m->contacts[c].body);
  }
  h = hash_int(h, L->nq + L->nvirt);
  for (int i = 0; i < L->nq + L->nvirt; i++)
    h = hash_str(h, L->q_names[i]);
  return h;
}
