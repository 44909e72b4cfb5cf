/* peer_model.c — the effective planar tree of a model file (peer_chain.h) and
 * its MJCF form for MuJoCo.
 *
 * MJCF plane.  MuJoCo's gravity is along -z, so the walker moves in MuJoCo's
 * x-z plane: our (x, y, z) = MuJoCo (x, z, -y).  Rotations CCW about our +z
 * are rotations about MuJoCo's -y, so every hinge has axis "0 -1 0" and a
 * positive MuJoCo angle is a positive (CCW) angle of ours.  The root gets
 * slide x (axis 1 0 0), slide z (axis 0 0 1, our y) and hinge pitch, in that
 * order, so qpos of the root is exactly our (x, y, pitch); joint hinges are
 * relative, like ours.
 *
 * Inertia.  MuJoCo needs a full 3-D inertia satisfying the triangle
 * inequality (it rejects A + B < C), so a planar izz alone is not accepted;
 * the two out-of-plane principal moments are set equal to izz.  They never
 * enter the dynamics: every hinge axis is the same principal axis, the
 * angular velocity stays along it, and omega x (I omega) = 0.
 *
 * Contacts are off (no geoms; contype/conaffinity 0 would do the same; the
 * contact flag is disabled as well), no damping, armature, stiffness or
 * limits, so M(q) and qdd are those of the bare tree.  Contact points are
 * sites, for reading positions.
 */
#include "peer_model.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "rt_plant.h"

int peer_chain_from_model(const gm_model *m, peer_chain *c, char *err, size_t errlen)
{
  rt_plant p;
  memset(c, 0, sizeof *c);
  if (rt_plant_numeric(&p, m, err, errlen))
    return -1;
  if (p.nheld > 0) {
    snprintf(err, errlen, "%s: welds with weld_reaction are not exported to the peers",
             m->path);
    return -1;
  }
  if (p.nbody > PEER_MAXB || m->ncontact > PEER_MAXC) {
    snprintf(err, errlen, "%s: too many bodies or contacts for the peer exporters", m->path);
    return -1;
  }
  snprintf(c->name, sizeof c->name, "%s", m->name);
  c->nbody = p.nbody;
  c->nq = p.nq;
  c->gravity = m->sim.gravity;
  for (int e = 0; e < p.nbody; e++) {
    const gm_body *B = &m->bodies[p.body_gm[e]];
    snprintf(c->body_name[e], PEER_NAME, "%s", B->name);
    snprintf(c->joint_name[e], PEER_NAME, "%s", e == 0 ? "root" : B->joint_name);
    c->parent[e] = p.num.parent[e];
    c->jpos[e][0] = p.num.jpos[e][0];
    c->jpos[e][1] = p.num.jpos[e][1];
    c->aoff[e] = p.num.aoff[e];
    c->mass[e] = p.num.mass[e];
    c->com[e][0] = p.num.com[e][0];
    c->com[e][1] = p.num.com[e][1];
    c->izz[e] = p.num.izz[e];
    c->qidx[e] = p.num.free_of_full[p.num.coord[e]];
    if (c->qidx[e] < 0 || c->qidx[e] >= c->nq) {
      snprintf(err, errlen, "%s: body %s has no free coordinate", m->path, B->name);
      return -1;
    }
  }
  c->ncontact = m->ncontact;
  for (int k = 0; k < m->ncontact; k++) {
    snprintf(c->contact_name[k], PEER_NAME, "%s", m->contacts[k].name);
    c->contact_body[k] = p.contact_body[k];
    c->cpos[k][0] = p.num.cpos[k][0];
    c->cpos[k][1] = p.num.cpos[k][1];
  }
  return 0;
}

typedef struct sbuf {
  char *b;
  size_t len, pos;
  int over;
} sbuf;

static void put(sbuf *s, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  size_t room = s->pos < s->len ? s->len - s->pos : 0;
  int w = vsnprintf(s->b + (s->pos < s->len ? s->pos : s->len), room, fmt, ap);
  va_end(ap);
  if (w < 0 || (size_t)w >= room)
    s->over = 1;
  if (w > 0)
    s->pos += (size_t)w;
}

static void body_xml(const peer_chain *c, sbuf *s, int e, int depth)
{
  const int ind = 2 * depth + 4;
  /* frame: translation (jx, 0, jy), rotation aoff about -y */
  const double qa = cos(0.5 * c->aoff[e]), qb = -sin(0.5 * c->aoff[e]);
  if (e == 0)
    put(s, "%*s<body name=\"%s\" pos=\"0 0 0\">\n", ind, "", c->body_name[e]);
  else
    put(s, "%*s<body name=\"%s\" pos=\"%.17g 0 %.17g\" quat=\"%.17g 0 %.17g 0\">\n", ind, "",
        c->body_name[e], c->jpos[e][0], c->jpos[e][1], qa, qb);
  if (e == 0) {
    put(s, "%*s<joint name=\"root_x\" type=\"slide\" axis=\"1 0 0\"/>\n", ind + 2, "");
    put(s, "%*s<joint name=\"root_y\" type=\"slide\" axis=\"0 0 1\"/>\n", ind + 2, "");
    put(s, "%*s<joint name=\"root_pitch\" type=\"hinge\" axis=\"0 -1 0\"/>\n", ind + 2, "");
  } else {
    put(s, "%*s<joint name=\"%s\" type=\"hinge\" axis=\"0 -1 0\"/>\n", ind + 2, "",
        c->joint_name[e]);
  }
  put(s,
      "%*s<inertial pos=\"%.17g 0 %.17g\" mass=\"%.17g\" "
      "diaginertia=\"%.17g %.17g %.17g\"/>\n",
      ind + 2, "", c->com[e][0], c->com[e][1], c->mass[e], c->izz[e], c->izz[e], c->izz[e]);
  for (int k = 0; k < c->ncontact; k++)
    if (c->contact_body[k] == e)
      put(s, "%*s<site name=\"%s\" pos=\"%.17g 0 %.17g\"/>\n", ind + 2, "",
          c->contact_name[k], c->cpos[k][0], c->cpos[k][1]);
  for (int ch = e + 1; ch < c->nbody; ch++)
    if (c->parent[ch] == e)
      body_xml(c, s, ch, depth + 1);
  put(s, "%*s</body>\n", ind, "");
}

int peer_mjcf_write(const peer_chain *c, const peer_mjcf_opts *o, char *buf, size_t len)
{
  sbuf s = {buf, len, 0, 0};
  if (len)
    buf[0] = 0;
  put(&s, "<mujoco model=\"%s\">\n", c->name);
  put(&s,
      "  <!-- written by gait bench from %s: the planar walker in MuJoCo's x-z plane.\n"
      "       Our (x, y, z) = MuJoCo (x, z, -y); hinge axes 0 -1 0, so angles are CCW\n"
      "       seen from the walker's right, as in the model file.  Welded segments are\n"
      "       lumped; out-of-plane inertias equal izz (triangle inequality; they do not\n"
      "       enter planar dynamics).  Contacts off, no damping or armature: the\n"
      "       benchmark applies its own contact and controller forces. -->\n",
      o && o->source ? o->source : c->name);
  put(&s, "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n");
  put(&s, "  <option timestep=\"%.17g\" integrator=\"%s\" gravity=\"0 0 %.17g\">\n",
      o && o->timestep > 0 ? o->timestep : 1e-4,
      o && o->integrator ? o->integrator : "Euler", -c->gravity);
  put(&s, "    <flag contact=\"disable\"/>\n  </option>\n");
  put(&s, "  <default><joint damping=\"0\" armature=\"0\" stiffness=\"0\" limited=\"false\"/>"
          "</default>\n");
  put(&s, "  <worldbody>\n");
  body_xml(c, &s, 0, 0);
  put(&s, "  </worldbody>\n</mujoco>\n");
  return s.over ? -1 : (int)s.pos;
}
