/* gen_mech.c — pass "derive": kinematics and dynamics of a planar tree.
 *
 * Notation: frames k are model bodies; bodies d are lumps (a model body and
 * every welded, non-reaction descendant).  Coordinates i < nall = nq + nvirt
 * include the virtual angles of the reaction welds, substituted away at the
 * end of the pass.  See gen_mech.h for the formulation. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gen_desc.h"
#include "gen_mech.h"

const char *const gen_family_names[GEN_NFAMILY] = {"q", "qd", "qdd", "p", "tau", "f"};

const char *const gen_output_names[GEN_NOUT] = {
  "M",      "bias",   "Q",        "cpos", "cvel", "bodyx",  "bodyv", "com",   "frames",
  "energy", "momentum", "weld",   "R",    "cjac", "cdvel", "dRdq",  "dRdqd", "fwd",
  "params"};

static void *xcalloc(size_t n, size_t size)
{
  void *p = calloc(n ? n : 1, size);
  if (!p) {
    fprintf(stderr, "gen_mech: out of memory\n");
    abort();
  }
  return p;
}

static gen_id *alloc_out(gen_mech *s, gen_output o, int n)
{
  free(s->out[o]);
  s->out[o] = xcalloc((size_t)n, sizeof(gen_id));
  s->len[o] = n;
  return s->out[o];
}

/* Small vector helpers on the graph. */
typedef struct v2 {
  gen_id x, y;
} v2;

typedef struct ctx {
  gen_graph *g;
  gen_id zero, one;
} ctx;

static gen_id P(ctx *c, int i) { return gen_sym(c->g, GEN_FAM_P, (uint32_t)i); }
static gen_id add(ctx *c, gen_id a, gen_id b) { return gen_add(c->g, a, b); }
static gen_id sub(ctx *c, gen_id a, gen_id b) { return gen_sub(c->g, a, b); }
static gen_id mul(ctx *c, gen_id a, gen_id b) { return gen_mul(c->g, a, b); }

/* R(angle) v with the angle's cosine and sine. */
static v2 rot(ctx *c, gen_id co, gen_id si, v2 v)
{
  v2 r;
  r.x = sub(c, mul(c, co, v.x), mul(c, si, v.y));
  r.y = add(c, mul(c, si, v.x), mul(c, co, v.y));
  return r;
}

static v2 vadd(ctx *c, v2 a, v2 b)
{
  v2 r = {add(c, a.x, b.x), add(c, a.y, b.y)};
  return r;
}

/* ---- total time derivative -------------------------------------------- */

#define DT_UNSET GEN_NONE
#define DT_ZERO ((gen_id)0xfffffffeu)

struct gen_dt_ctx {
  gen_graph *g;
  int second;
  gen_id *memo;
  uint32_t cap;
};

gen_dt_ctx *gen_dt_begin(gen_graph *g, int second)
{
  gen_dt_ctx *c = xcalloc(1, sizeof *c);
  c->g = g;
  c->second = second;
  return c;
}

void gen_dt_end(gen_dt_ctx *c)
{
  if (!c)
    return;
  free(c->memo);
  free(c);
}

static gen_id dt_rec(gen_dt_ctx *c, gen_id id)
{
  if (id < c->cap && c->memo[id] != DT_UNSET)
    return c->memo[id];
  gen_graph *g = c->g;
  gen_node x = *gen_node_at(g, id); /* copy: constructors may move the array */
  gen_id r = DT_ZERO, da, db;
  switch ((gen_op)x.op) {
  case GEN_CONST:
    break;
  case GEN_SYM:
    if (x.family == GEN_FAM_Q)
      r = gen_sym(g, GEN_FAM_QD, x.index);
    else if (x.family == GEN_FAM_QD && c->second)
      r = gen_sym(g, GEN_FAM_QDD, x.index);
    break;
  case GEN_ADD:
    da = dt_rec(c, x.a);
    db = dt_rec(c, x.b);
    if (da == DT_ZERO)
      r = db;
    else if (db == DT_ZERO)
      r = da;
    else
      r = gen_add(g, da, db);
    break;
  case GEN_NEG:
    da = dt_rec(c, x.a);
    if (da != DT_ZERO)
      r = gen_neg(g, da);
    break;
  case GEN_MUL: {
    da = dt_rec(c, x.a);
    db = dt_rec(c, x.b);
    gen_id t1 = da == DT_ZERO ? DT_ZERO : gen_mul(g, da, x.b);
    gen_id t2 = db == DT_ZERO ? DT_ZERO : gen_mul(g, x.a, db);
    if (t1 == DT_ZERO)
      r = t2;
    else if (t2 == DT_ZERO)
      r = t1;
    else
      r = gen_add(g, t1, t2);
    break;
  }
  case GEN_DIV: {
    /* d(a/b) = (da - (a/b) db) / b */
    da = dt_rec(c, x.a);
    db = dt_rec(c, x.b);
    if (da == DT_ZERO && db == DT_ZERO)
      break;
    gen_id num;
    if (db == DT_ZERO)
      num = da;
    else if (da == DT_ZERO)
      num = gen_neg(g, gen_mul(g, id, db));
    else
      num = gen_sub(g, da, gen_mul(g, id, db));
    r = gen_div(g, num, x.b);
    break;
  }
  case GEN_SIN:
    da = dt_rec(c, x.a);
    if (da != DT_ZERO)
      r = gen_mul(g, gen_cos(g, x.a), da);
    break;
  case GEN_COS:
    da = dt_rec(c, x.a);
    if (da != DT_ZERO)
      r = gen_neg(g, gen_mul(g, gen_sin(g, x.a), da));
    break;
  case GEN_SQRT:
    da = dt_rec(c, x.a);
    if (da != DT_ZERO)
      r = gen_div(g, da, gen_mul(g, gen_const(g, 2.0), id));
    break;
  default:
    fprintf(stderr, "gen_dt: unknown op %d\n", x.op);
    abort();
  }
  if (id >= c->cap) {
    uint32_t ncap = gen_graph_size(g) + 1024;
    gen_id *nm = realloc(c->memo, (size_t)ncap * sizeof *nm);
    if (!nm) {
      fprintf(stderr, "gen_dt: out of memory\n");
      abort();
    }
    for (uint32_t i = c->cap; i < ncap; i++)
      nm[i] = DT_UNSET;
    c->memo = nm;
    c->cap = ncap;
  }
  c->memo[id] = r;
  return r;
}

gen_id gen_dt(gen_dt_ctx *c, gen_id expr)
{
  gen_id r = dt_rec(c, expr);
  return r == DT_ZERO ? gen_const(c->g, 0.0) : r;
}

/* ---- weld substitution --------------------------------------------------- */

typedef struct weld_map {
  gen_graph *g;
  const gen_layout *L;
} weld_map;

static gen_id weld_fn(void *user, int family, uint32_t index)
{
  weld_map *w = user;
  const gen_layout *L = w->L;
  if (index < (uint32_t)L->nq || index >= (uint32_t)(L->nq + L->nvirt))
    return GEN_NONE;
  if (family == GEN_FAM_Q) {
    int k = L->q_frame[index];
    return gen_sym(w->g, GEN_FAM_P, (uint32_t)L->p_body[k][GEN_PB_WELD]);
  }
  if (family == GEN_FAM_QD || family == GEN_FAM_QDD)
    return gen_const(w->g, 0.0);
  return GEN_NONE;
}

/* ---- kinematics shared by both formulations ------------------------------ */

typedef struct kin {
  int n, nall, nb, nf, nc;
  /* bodies d < nb */
  int *parent;     /* parent body, -1 for the root */
  int *coord;      /* coordinate moving the body (real or virtual), -1 */
  gen_id *phi, *si, *co; /* absolute angle of the body frame, its sine, cosine */
  v2 *rel;         /* joint point p_d relative to the root origin */
  v2 *jl;          /* joint point in the parent's lump frame (parameters) */
  v2 *w;           /* p_d - p_parent = R(phi_parent) jl */
  gen_id *mass, *izz;
  v2 *lc;          /* COM in the lump frame */
  v2 *u;           /* r_d - p_d = R(phi_d) lc */
  v2 *r, *v, *a, *a0; /* world COM, its velocity, acceleration, at qdd = 0 */
  gen_id *om, *al, *al0;
  v2 o;            /* root origin in the world */
  /* contacts c < nc */
  int *cbody;
  v2 *e;           /* pc - p_d in world axes */
  v2 *pc, *vc;     /* world position, velocity */
  /* model frames k < nf */
  v2 *fo;          /* frame origin, world */
  gen_id *fphi;
} kin;

static void kin_free(kin *K)
{
  free(K->parent); free(K->coord); free(K->phi); free(K->si); free(K->co);
  free(K->rel); free(K->jl); free(K->w); free(K->mass); free(K->izz); free(K->lc);
  free(K->u); free(K->r); free(K->v); free(K->a); free(K->a0); free(K->om);
  free(K->al); free(K->al0); free(K->cbody); free(K->e); free(K->pc); free(K->vc);
  free(K->fo); free(K->fphi);
}

static void kin_build(kin *K, ctx *c, const gm_model *m, const gen_layout *L, int recursive)
{
  gen_graph *g = c->g;
  const int nb = L->nbody, nf = m->nbody, nc = m->ncontact;
  memset(K, 0, sizeof *K);
  K->n = L->nq;
  K->nall = L->nq + L->nvirt;
  K->nb = nb;
  K->nf = nf;
  K->nc = nc;
#define ALLOC(f, cnt) K->f = xcalloc((size_t)(cnt), sizeof *K->f)
  ALLOC(parent, nb); ALLOC(coord, nb); ALLOC(phi, nb); ALLOC(si, nb); ALLOC(co, nb);
  ALLOC(rel, nb); ALLOC(jl, nb); ALLOC(w, nb); ALLOC(mass, nb); ALLOC(izz, nb);
  ALLOC(lc, nb); ALLOC(u, nb); ALLOC(r, nb); ALLOC(v, nb); ALLOC(a, nb); ALLOC(a0, nb);
  ALLOC(om, nb); ALLOC(al, nb); ALLOC(al0, nb); ALLOC(cbody, nc); ALLOC(e, nc);
  ALLOC(pc, nc); ALLOC(vc, nc); ALLOC(fo, nf); ALLOC(fphi, nf);
#undef ALLOC

  /* Each frame relative to its lump's top frame (ra = NONE: the identity). */
  v2 *ro = xcalloc((size_t)nf, sizeof *ro);
  gen_id *ra = xcalloc((size_t)nf, sizeof *ra), *rs = xcalloc((size_t)nf, sizeof *rs),
         *rc = xcalloc((size_t)nf, sizeof *rc);
  for (int k = 0; k < nf; k++) {
    int d = L->frame_body[k];
    if (L->body_frame[d] == k) {
      ro[k].x = ro[k].y = c->zero;
      ra[k] = rs[k] = rc[k] = GEN_NONE;
      continue;
    }
    int pa = m->bodies[k].parent;
    v2 jp = {P(c, L->p_body[k][GEN_PB_JOINTX]), P(c, L->p_body[k][GEN_PB_JOINTY])};
    gen_id wa = P(c, L->p_body[k][GEN_PB_WELD]);
    if (ra[pa] == GEN_NONE) {
      ro[k] = vadd(c, ro[pa], jp);
      ra[k] = wa;
    } else {
      ro[k] = vadd(c, ro[pa], rot(c, rc[pa], rs[pa], jp));
      ra[k] = add(c, ra[pa], wa);
    }
    rs[k] = gen_sin(g, ra[k]);
    rc[k] = gen_cos(g, ra[k]);
  }
#define LUMP_PT(k, vx, vy)                                                          \
  (ra[k] == GEN_NONE ? (v2){(vx), (vy)}                                             \
                     : vadd(c, ro[k], rot(c, rc[k], rs[k], (v2){(vx), (vy)})))

  /* Bodies: joint point, angle, lumped inertia, COM. */
  if (L->root_kind == 0) {
    K->o.x = gen_sym(g, GEN_FAM_Q, 0);
    K->o.y = gen_sym(g, GEN_FAM_Q, 1);
  } else {
    K->o.x = P(c, L->p_body[0][GEN_PB_JOINTX]);
    K->o.y = P(c, L->p_body[0][GEN_PB_JOINTY]);
  }
  for (int d = 0; d < nb; d++) {
    int top = L->body_frame[d];
    gen_id qk = L->frame_q[top] >= 0 ? gen_sym(g, GEN_FAM_Q, (uint32_t)L->frame_q[top])
                                     : P(c, L->p_body[top][GEN_PB_WELD]);
    K->coord[d] = L->frame_q[top];
    if (d == 0) {
      K->parent[d] = -1;
      K->rel[d].x = K->rel[d].y = c->zero;
      K->jl[d] = K->rel[d];
      K->w[d] = K->rel[d];
      K->phi[d] = qk;
    } else {
      int pf = m->bodies[top].parent, pb = L->frame_body[pf];
      K->parent[d] = pb;
      K->jl[d] = LUMP_PT(pf, P(c, L->p_body[top][GEN_PB_JOINTX]),
                         P(c, L->p_body[top][GEN_PB_JOINTY]));
      K->w[d] = rot(c, K->co[pb], K->si[pb], K->jl[d]);
      K->rel[d] = vadd(c, K->rel[pb], K->w[d]);
      K->phi[d] = ra[pf] == GEN_NONE ? add(c, K->phi[pb], qk)
                                     : add(c, add(c, K->phi[pb], ra[pf]), qk);
    }
    K->si[d] = gen_sin(g, K->phi[d]);
    K->co[d] = gen_cos(g, K->phi[d]);

    int members = 0;
    for (int k = 0; k < nf; k++)
      members += L->frame_body[k] == d;
    if (members == 1) {
      K->mass[d] = P(c, L->p_body[top][GEN_PB_MASS]);
      K->izz[d] = P(c, L->p_body[top][GEN_PB_IZZ]);
      K->lc[d].x = P(c, L->p_body[top][GEN_PB_COMX]);
      K->lc[d].y = P(c, L->p_body[top][GEN_PB_COMY]);
    } else {
      gen_id mt = GEN_NONE, mx = GEN_NONE, my = GEN_NONE;
      for (int k = 0; k < nf; k++) {
        if (L->frame_body[k] != d)
          continue;
        gen_id mk = P(c, L->p_body[k][GEN_PB_MASS]);
        v2 ck = LUMP_PT(k, P(c, L->p_body[k][GEN_PB_COMX]), P(c, L->p_body[k][GEN_PB_COMY]));
        mt = mt == GEN_NONE ? mk : add(c, mt, mk);
        mx = mx == GEN_NONE ? mul(c, mk, ck.x) : add(c, mx, mul(c, mk, ck.x));
        my = my == GEN_NONE ? mul(c, mk, ck.y) : add(c, my, mul(c, mk, ck.y));
      }
      K->mass[d] = mt;
      K->lc[d].x = gen_div(g, mx, mt);
      K->lc[d].y = gen_div(g, my, mt);
      gen_id I = GEN_NONE;
      for (int k = 0; k < nf; k++) {
        if (L->frame_body[k] != d)
          continue;
        gen_id mk = P(c, L->p_body[k][GEN_PB_MASS]);
        v2 ck = LUMP_PT(k, P(c, L->p_body[k][GEN_PB_COMX]), P(c, L->p_body[k][GEN_PB_COMY]));
        gen_id dx = sub(c, ck.x, K->lc[d].x), dy = sub(c, ck.y, K->lc[d].y);
        gen_id t = add(c, P(c, L->p_body[k][GEN_PB_IZZ]),
                       mul(c, mk, add(c, mul(c, dx, dx), mul(c, dy, dy))));
        I = I == GEN_NONE ? t : add(c, I, t);
      }
      K->izz[d] = I;
    }
    K->u[d] = rot(c, K->co[d], K->si[d], K->lc[d]);
    K->r[d] = vadd(c, vadd(c, K->o, K->rel[d]), K->u[d]);
  }
  for (int k = 0; k < nc; k++) {
    int fr = m->contacts[k].body, d = L->frame_body[fr];
    K->cbody[k] = d;
    v2 lp = LUMP_PT(fr, P(c, L->p_contact[k][0]), P(c, L->p_contact[k][1]));
    K->e[k] = rot(c, K->co[d], K->si[d], lp);
    K->pc[k] = vadd(c, vadd(c, K->o, K->rel[K->cbody[k]]), K->e[k]);
  }
  for (int k = 0; k < nf; k++) {
    int d = L->frame_body[k];
    v2 p = vadd(c, K->o, K->rel[d]);
    if (ra[k] == GEN_NONE) {
      K->fo[k] = p;
      K->fphi[k] = K->phi[d];
    } else {
      K->fo[k] = vadd(c, p, rot(c, K->co[d], K->si[d], ro[k]));
      K->fphi[k] = add(c, K->phi[d], ra[k]);
    }
  }
#undef LUMP_PT
  free(ro); free(ra); free(rs); free(rc);

  if (!recursive) {
    /* Velocities and accelerations: total time derivatives of the positions. */
    gen_dt_ctx *dt1 = gen_dt_begin(g, 1), *dt0 = gen_dt_begin(g, 0);
    for (int d = 0; d < nb; d++) {
      K->v[d].x = gen_dt(dt1, K->r[d].x);
      K->v[d].y = gen_dt(dt1, K->r[d].y);
      K->a[d].x = gen_dt(dt1, K->v[d].x);
      K->a[d].y = gen_dt(dt1, K->v[d].y);
      K->a0[d].x = gen_dt(dt0, K->v[d].x);
      K->a0[d].y = gen_dt(dt0, K->v[d].y);
      K->om[d] = gen_dt(dt1, K->phi[d]);
      K->al[d] = gen_dt(dt1, K->om[d]);
      K->al0[d] = gen_dt(dt0, K->om[d]);
    }
    for (int k = 0; k < nc; k++) {
      K->vc[k].x = gen_dt(dt1, K->pc[k].x);
      K->vc[k].y = gen_dt(dt1, K->pc[k].y);
    }
    gen_dt_end(dt1);
    gen_dt_end(dt0);
    return;
  }
  /* The same by the recursive rigid-body formulas (fewer operations): for a
   * vector w fixed in a body turning at omega, w' = omega e_z x w and
   * w'' = alpha e_z x w - omega^2 w. */
  v2 *vp = xcalloc((size_t)nb, sizeof *vp), *ap = xcalloc((size_t)nb, sizeof *ap),
     *a0p = xcalloc((size_t)nb, sizeof *a0p);
  gen_id *om2 = xcalloc((size_t)nb, sizeof *om2);
#define ZCROSS(s, w) ((v2){gen_neg(g, mul(c, (s), (w).y)), mul(c, (s), (w).x)})
#define SCALE(s, w) ((v2){mul(c, (s), (w).x), mul(c, (s), (w).y)})
#define VSUB(a, b) ((v2){sub(c, (a).x, (b).x), sub(c, (a).y, (b).y)})
  for (int d = 0; d < nb; d++) {
    int q = K->coord[d];
    gen_id qd = q >= 0 ? gen_sym(g, GEN_FAM_QD, (uint32_t)q) : c->zero;
    gen_id qdd = q >= 0 ? gen_sym(g, GEN_FAM_QDD, (uint32_t)q) : c->zero;
    if (d == 0) {
      K->om[0] = qd;
      K->al[0] = qdd;
      if (L->root_kind == 0) {
        vp[0] = (v2){gen_sym(g, GEN_FAM_QD, 0), gen_sym(g, GEN_FAM_QD, 1)};
        ap[0] = (v2){gen_sym(g, GEN_FAM_QDD, 0), gen_sym(g, GEN_FAM_QDD, 1)};
      } else {
        vp[0] = ap[0] = (v2){c->zero, c->zero};
      }
      a0p[0] = (v2){c->zero, c->zero};
    } else {
      int pb = K->parent[d];
      v2 w = K->w[d];
      K->om[d] = add(c, K->om[pb], qd);
      K->al[d] = add(c, K->al[pb], qdd);
      vp[d] = vadd(c, vp[pb], ZCROSS(K->om[pb], w));
      v2 cen = SCALE(om2[pb], w);
      a0p[d] = VSUB(a0p[pb], cen);
      ap[d] = VSUB(vadd(c, ap[pb], ZCROSS(K->al[pb], w)), cen);
    }
    om2[d] = mul(c, K->om[d], K->om[d]);
    K->al0[d] = c->zero;
    v2 u = K->u[d], cen = SCALE(om2[d], u);
    K->v[d] = vadd(c, vp[d], ZCROSS(K->om[d], u));
    K->a0[d] = VSUB(a0p[d], cen);
    K->a[d] = VSUB(vadd(c, ap[d], ZCROSS(K->al[d], u)), cen);
  }
  for (int k = 0; k < nc; k++) {
    int d = K->cbody[k];
    K->vc[k] = vadd(c, vp[d], ZCROSS(K->om[d], K->e[k]));
  }
#undef ZCROSS
#undef SCALE
#undef VSUB
  free(vp); free(ap); free(a0p); free(om2);
}

/* 1 if body a is b or one of its ancestors. */
static int is_anc(const kin *K, int a, int b)
{
  for (; b >= 0; b = K->parent[b])
    if (a == b)
      return 1;
  return 0;
}

/* Coordinate kinds: translation of the free root along x or y, or rotation of
 * a body (and its subtree) about its joint point. */
enum { CK_X, CK_Y, CK_ROT };

static int coord_kind(const gen_layout *L, int i) { return L->root_kind == 0 && i < 2 ? i : CK_ROT; }

static gen_id cross(ctx *c, v2 a, v2 b) { return sub(c, mul(c, a.x, b.y), mul(c, a.y, b.x)); }

/* ---- composite-body formulation (default) ------------------------------------
 * For a rotation coordinate i of body b_i (axis at its joint point p_i, moving
 * the subtree S_i):  J_di = e_z x (r_d - p_i), W_di = 1 for d in S_i.  Hence
 *   M_ij = Ic_j + (p_j - p_i) . h_j          (b_i an ancestor of b_j, or equal)
 *   M_xj = -h_j,y,  M_yj = h_j,x,  M_xx = M_yy = total mass
 * with the composite inertia about the joint Ic_j = sum_{S_j} I_d + m_d |r_d - p_j|^2
 * and first moment h_j = sum_{S_j} m_d (r_d - p_j), accumulated leaves first;
 * and the residual rows are the composite moments about each joint,
 *   R_i = sum_{d in S_i} (r_d - p_i) x F_d + T_d - sum_{c in S_i} (pc - p_i) x f_c - tau_i,
 * accumulated the same way (Newton-Euler backward pass). */
static void dyn_composite(gen_mech *s, ctx *c, const kin *K, const gen_layout *L)
{
  gen_graph *g = c->g;
  const int n = K->n, nall = K->nall, nb = K->nb, nc = K->nc;
  gen_id grav = P(c, L->p_gravity);
  /* bodies of each coordinate */
  int *cb = xcalloc((size_t)nall, sizeof *cb);
  for (int i = 0; i < nall; i++)
    cb[i] = 0;
  for (int d = 0; d < nb; d++)
    if (K->coord[d] >= 0)
      cb[K->coord[d]] = d;

  /* Composite mass, first moment, inertia about the joint (leaves first). */
  gen_id *Mc = xcalloc((size_t)nb, sizeof *Mc), *Ic = xcalloc((size_t)nb, sizeof *Ic);
  v2 *h = xcalloc((size_t)nb, sizeof *h);
  for (int d = 0; d < nb; d++) {
    Mc[d] = K->mass[d];
    h[d].x = mul(c, K->mass[d], K->u[d].x);
    h[d].y = mul(c, K->mass[d], K->u[d].y);
    gen_id c2 = add(c, mul(c, K->lc[d].x, K->lc[d].x), mul(c, K->lc[d].y, K->lc[d].y));
    Ic[d] = add(c, K->izz[d], mul(c, K->mass[d], c2));
  }
  for (int d = nb - 1; d > 0; d--) {
    int pb = K->parent[d];
    v2 w = K->w[d];
    gen_id j2 = add(c, mul(c, K->jl[d].x, K->jl[d].x), mul(c, K->jl[d].y, K->jl[d].y));
    gen_id wh = add(c, mul(c, w.x, h[d].x), mul(c, w.y, h[d].y));
    Ic[pb] = add(c, Ic[pb], add(c, Ic[d], add(c, mul(c, Mc[d], j2),
                                               mul(c, gen_const(g, 2.0), wh))));
    h[pb].x = add(c, h[pb].x, add(c, h[d].x, mul(c, Mc[d], w.x)));
    h[pb].y = add(c, h[pb].y, add(c, h[d].y, mul(c, Mc[d], w.y)));
    Mc[pb] = add(c, Mc[pb], Mc[d]);
  }

  /* p_b - p_a for a an ancestor of b: chain sums of w. */
  v2 *D = xcalloc((size_t)nb * nb, sizeof *D);
  for (int b = 0; b < nb; b++) {
    D[b * nb + b].x = D[b * nb + b].y = c->zero;
    for (int a = K->parent[b]; a >= 0; a = K->parent[a]) {
      /* D[a][b] = D[a][parent(b)] + w_b */
      int pb = K->parent[b];
      D[a * nb + b] = vadd(c, D[a * nb + pb], K->w[b]);
    }
  }

  gen_id *M = alloc_out(s, GEN_OUT_M, n * n);
  for (int i = 0; i < n; i++)
    for (int j = i; j < n; j++) {
      int ki = coord_kind(L, i), kj = coord_kind(L, j);
      gen_id e = c->zero;
      if (ki != CK_ROT && kj != CK_ROT)
        e = ki == kj ? Mc[0] : c->zero;
      else if (ki != CK_ROT || kj != CK_ROT) {
        int t = ki != CK_ROT ? ki : kj, b = cb[ki != CK_ROT ? j : i];
        e = t == CK_X ? gen_neg(g, h[b].y) : h[b].x;
      } else {
        int a = cb[i], b = cb[j];
        if (is_anc(K, b, a)) {
          int t = a;
          a = b;
          b = t;
        }
        if (a == b)
          e = Ic[b];
        else if (is_anc(K, a, b)) {
          v2 dd = D[a * nb + b];
          e = add(c, Ic[b], add(c, mul(c, dd.x, h[b].x), mul(c, dd.y, h[b].y)));
        }
      }
      M[i * n + j] = M[j * n + i] = e;
    }

  /* Backward passes: (force, moment about the joint) of each subtree for
   * (0) the full residual, (1) bias, (2) contact forces only. */
  v2 *Fs[3];
  gen_id *Ns[3];
  for (int pass = 0; pass < 3; pass++) {
    v2 *F = Fs[pass] = xcalloc((size_t)nb, sizeof *F);
    gen_id *N = Ns[pass] = xcalloc((size_t)nb, sizeof *N);
    for (int d = 0; d < nb; d++) {
      if (pass == 2) {
        F[d].x = F[d].y = N[d] = c->zero;
      } else {
        v2 acc = pass == 0 ? K->a[d] : K->a0[d];
        F[d].x = mul(c, K->mass[d], acc.x);
        F[d].y = mul(c, K->mass[d], add(c, acc.y, grav));
        N[d] = add(c, cross(c, K->u[d], F[d]), mul(c, K->izz[d], pass == 0 ? K->al[d] : K->al0[d]));
      }
      if (pass != 1)
        for (int k = 0; k < nc; k++) {
          if (K->cbody[k] != d)
            continue;
          v2 f = {gen_sym(g, GEN_FAM_F, (uint32_t)(2 * k)), gen_sym(g, GEN_FAM_F, (uint32_t)(2 * k + 1))};
          if (pass == 0) { /* applied forces enter the residual with a minus sign */
            F[d] = (v2){sub(c, F[d].x, f.x), sub(c, F[d].y, f.y)};
            N[d] = sub(c, N[d], cross(c, K->e[k], f));
          } else {
            F[d] = vadd(c, F[d], f);
            N[d] = add(c, N[d], cross(c, K->e[k], f));
          }
        }
    }
    for (int d = nb - 1; d > 0; d--) {
      int pb = K->parent[d];
      N[pb] = add(c, N[pb], add(c, N[d], cross(c, K->w[d], F[d])));
      F[pb] = vadd(c, F[pb], F[d]);
    }
  }
  gen_id *bias = alloc_out(s, GEN_OUT_BIAS, n);
  gen_id *Qo = alloc_out(s, GEN_OUT_Q, n);
  gen_id *R = alloc_out(s, GEN_OUT_R, n);
  gen_id *weld = alloc_out(s, GEN_OUT_WELD, L->nvirt);
  for (int i = 0; i < nall; i++) {
    int k = coord_kind(L, i);
    gen_id row[3];
    for (int pass = 0; pass < 3; pass++)
      row[pass] = k == CK_X ? Fs[pass][0].x : k == CK_Y ? Fs[pass][0].y : Ns[pass][cb[i]];
    if (i < n) {
      gen_id tau = gen_sym(g, GEN_FAM_TAU, (uint32_t)i);
      R[i] = sub(c, row[0], tau);
      bias[i] = row[1];
      Qo[i] = add(c, tau, row[2]);
    } else {
      weld[i - n] = row[0];
    }
  }

  /* Contact Jacobians: d pc / d q_i = e_z x (pc - p_i) for rotations. */
  gen_id *J = alloc_out(s, GEN_OUT_CJAC, 2 * nc * n);
  for (int k = 0; k < nc; k++) {
    int d = K->cbody[k];
    for (int i = 0; i < n; i++) {
      int ki = coord_kind(L, i);
      gen_id jx = c->zero, jy = c->zero;
      if (ki == CK_X)
        jx = c->one;
      else if (ki == CK_Y)
        jy = c->one;
      else if (is_anc(K, cb[i], d)) {
        v2 rv = vadd(c, D[cb[i] * nb + d], K->e[k]);
        jx = gen_neg(g, rv.y);
        jy = rv.x;
      }
      J[(2 * k) * n + i] = jx;
      J[(2 * k + 1) * n + i] = jy;
    }
  }
  for (int pass = 0; pass < 3; pass++) {
    free(Fs[pass]);
    free(Ns[pass]);
  }
  free(cb); free(Mc); free(Ic); free(h); free(D);
}

/* ---- Lagrange / Kane formulation (symbolic Jacobians) ------------------------
 * J_bi = d r_b / d q_i and W_bi = d phi_b / d q_i by gen_diff;
 *   M_ij = sum_b m_b J_bi . J_bj + I_b W_bi W_bj,
 *   R_i  = sum_b J_bi . m_b (a_b + g e_y) + W_bi I_b alpha_b - tau_i - (Jc^T f)_i.
 * Kept as an independent formulation for the tests (gen_mech_derive_opts). */
static void dyn_lagrange(gen_mech *s, ctx *c, const kin *K, const gen_layout *L)
{
  gen_graph *g = c->g;
  const int n = K->n, nall = K->nall, nb = K->nb, nc = K->nc;
  gen_id grav = P(c, L->p_gravity);
  v2 *J = xcalloc((size_t)nb * nall, sizeof *J);
  gen_id *W = xcalloc((size_t)nb * nall, sizeof *W);
  v2 *Jc = xcalloc((size_t)(nc ? nc : 1) * nall, sizeof *Jc);
  for (int i = 0; i < nall; i++) {
    gen_diff_ctx *dc = gen_diff_begin(g, GEN_FAM_Q, (uint32_t)i);
    for (int d = 0; d < nb; d++) {
      J[d * nall + i].x = gen_diff(dc, K->r[d].x);
      J[d * nall + i].y = gen_diff(dc, K->r[d].y);
      W[d * nall + i] = gen_diff(dc, K->phi[d]);
    }
    for (int k = 0; k < nc; k++) {
      Jc[k * nall + i].x = gen_diff(dc, K->pc[k].x);
      Jc[k * nall + i].y = gen_diff(dc, K->pc[k].y);
    }
    gen_diff_end(dc);
  }
  v2 *Fb = xcalloc((size_t)nb, sizeof *Fb), *Fb0 = xcalloc((size_t)nb, sizeof *Fb0);
  gen_id *Tb = xcalloc((size_t)nb, sizeof *Tb), *Tb0 = xcalloc((size_t)nb, sizeof *Tb0);
  for (int d = 0; d < nb; d++) {
    Fb[d].x = mul(c, K->mass[d], K->a[d].x);
    Fb[d].y = mul(c, K->mass[d], add(c, K->a[d].y, grav));
    Tb[d] = mul(c, K->izz[d], K->al[d]);
    Fb0[d].x = mul(c, K->mass[d], K->a0[d].x);
    Fb0[d].y = mul(c, K->mass[d], add(c, K->a0[d].y, grav));
    Tb0[d] = mul(c, K->izz[d], K->al0[d]);
  }
  gen_id *M = alloc_out(s, GEN_OUT_M, n * n);
  gen_id *bias = alloc_out(s, GEN_OUT_BIAS, n);
  gen_id *Qo = alloc_out(s, GEN_OUT_Q, n);
  gen_id *R = alloc_out(s, GEN_OUT_R, n);
  gen_id *weld = alloc_out(s, GEN_OUT_WELD, L->nvirt);
  for (int i = 0; i < nall; i++) {
    gen_id qc = c->zero;
    for (int k = 0; k < nc; k++) {
      v2 j = Jc[k * nall + i];
      gen_id fx = gen_sym(g, GEN_FAM_F, (uint32_t)(2 * k));
      gen_id fy = gen_sym(g, GEN_FAM_F, (uint32_t)(2 * k + 1));
      qc = add(c, qc, add(c, mul(c, j.x, fx), mul(c, j.y, fy)));
    }
    gen_id ri = c->zero, bi = c->zero;
    for (int d = 0; d < nb; d++) {
      v2 j = J[d * nall + i];
      gen_id w = W[d * nall + i];
      ri = add(c, ri, add(c, add(c, mul(c, j.x, Fb[d].x), mul(c, j.y, Fb[d].y)),
                          mul(c, w, Tb[d])));
      if (i < n)
        bi = add(c, bi, add(c, add(c, mul(c, j.x, Fb0[d].x), mul(c, j.y, Fb0[d].y)),
                            mul(c, w, Tb0[d])));
    }
    if (i < n) {
      gen_id tau = gen_sym(g, GEN_FAM_TAU, (uint32_t)i);
      gen_id Qi = add(c, tau, qc);
      Qo[i] = Qi;
      R[i] = sub(c, ri, Qi);
      bias[i] = bi;
    } else {
      weld[i - n] = sub(c, ri, qc);
    }
  }
  for (int i = 0; i < n; i++)
    for (int j = i; j < n; j++) {
      gen_id e = c->zero;
      for (int d = 0; d < nb; d++) {
        v2 ji = J[d * nall + i], jj = J[d * nall + j];
        gen_id t = mul(c, K->mass[d], add(c, mul(c, ji.x, jj.x), mul(c, ji.y, jj.y)));
        t = add(c, t, mul(c, K->izz[d], mul(c, W[d * nall + i], W[d * nall + j])));
        e = add(c, e, t);
      }
      M[i * n + j] = M[j * n + i] = e;
    }
  gen_id *cj = alloc_out(s, GEN_OUT_CJAC, 2 * nc * n);
  for (int k = 0; k < nc; k++)
    for (int i = 0; i < n; i++) {
      cj[(2 * k) * n + i] = Jc[k * nall + i].x;
      cj[(2 * k + 1) * n + i] = Jc[k * nall + i].y;
    }
  free(J); free(W); free(Jc); free(Fb); free(Fb0); free(Tb); free(Tb0);
}

/* ---- the pass ------------------------------------------------------------ */

int gen_mech_derive_opts(gen_mech *s, gen_graph *g, const gm_model *m, int formulation,
                         char *err, size_t errlen)
{
  memset(s, 0, sizeof *s);
  s->g = g;
  s->m = m;
  if (gen_layout_build(m, &s->L, err, errlen) != 0)
    return -1;
  const gen_layout *L = &s->L;
  const int n = L->nq, nb = L->nbody, nf = m->nbody, nc = m->ncontact;
  s->n = n;
  s->nc = nc;
  ctx C = {g, gen_const(g, 0.0), gen_const(g, 1.0)};
  ctx *c = &C;
  kin K;
  kin_build(&K, c, m, L, formulation != GEN_FORM_LAGRANGE);
  if (formulation == GEN_FORM_LAGRANGE)
    dyn_lagrange(s, c, &K, L);
  else
    dyn_composite(s, c, &K, L);

  /* Contacts, bodies, COM, frames, energy, momentum. */
  gen_id grav = P(c, L->p_gravity);
  gen_id *cpos = alloc_out(s, GEN_OUT_CPOS, 2 * nc);
  gen_id *cvel = alloc_out(s, GEN_OUT_CVEL, 2 * nc);
  for (int k = 0; k < nc; k++) {
    cpos[2 * k] = K.pc[k].x;
    cpos[2 * k + 1] = K.pc[k].y;
    cvel[2 * k] = K.vc[k].x;
    cvel[2 * k + 1] = K.vc[k].y;
  }
  gen_id *bx = alloc_out(s, GEN_OUT_BODYX, 3 * nb);
  gen_id *bv = alloc_out(s, GEN_OUT_BODYV, 3 * nb);
  gen_id mt = C.zero, mx = C.zero, my = C.zero, px = C.zero, py = C.zero;
  gen_id ke = C.zero, pe = C.zero;
  for (int d = 0; d < nb; d++) {
    bx[3 * d] = K.r[d].x;
    bx[3 * d + 1] = K.r[d].y;
    bx[3 * d + 2] = K.phi[d];
    bv[3 * d] = K.v[d].x;
    bv[3 * d + 1] = K.v[d].y;
    bv[3 * d + 2] = K.om[d];
    v2 rr = vadd(c, K.rel[d], K.u[d]); /* COM relative to the root origin */
    mt = add(c, mt, K.mass[d]);
    mx = add(c, mx, mul(c, K.mass[d], rr.x));
    my = add(c, my, mul(c, K.mass[d], rr.y));
    px = add(c, px, mul(c, K.mass[d], K.v[d].x));
    py = add(c, py, mul(c, K.mass[d], K.v[d].y));
    gen_id v2sum = add(c, mul(c, K.v[d].x, K.v[d].x), mul(c, K.v[d].y, K.v[d].y));
    ke = add(c, ke, add(c, mul(c, K.mass[d], v2sum), mul(c, K.izz[d], mul(c, K.om[d], K.om[d]))));
    pe = add(c, pe, mul(c, K.mass[d], K.r[d].y));
  }
  gen_id inv_mt = gen_div(g, C.one, mt);
  v2 relc = {mul(c, mx, inv_mt), mul(c, my, inv_mt)};
  gen_id *com = alloc_out(s, GEN_OUT_COM, 4);
  com[0] = add(c, K.o.x, relc.x);
  com[1] = add(c, K.o.y, relc.y);
  com[2] = mul(c, px, inv_mt);
  com[3] = mul(c, py, inv_mt);
  gen_id *en = alloc_out(s, GEN_OUT_ENERGY, 2);
  en[0] = mul(c, gen_const(g, 0.5), ke);
  en[1] = mul(c, grav, pe);
  gen_id *mo = alloc_out(s, GEN_OUT_MOMENTUM, 3);
  gen_id Lz = C.zero;
  for (int d = 0; d < nb; d++) {
    v2 rr = vadd(c, K.rel[d], K.u[d]);
    v2 dr = {sub(c, rr.x, relc.x), sub(c, rr.y, relc.y)};
    Lz = add(c, Lz, add(c, mul(c, K.mass[d], cross(c, dr, K.v[d])), mul(c, K.izz[d], K.om[d])));
  }
  mo[0] = px;
  mo[1] = py;
  mo[2] = Lz;
  gen_id *fr = alloc_out(s, GEN_OUT_FRAMES, 3 * nf);
  for (int k = 0; k < nf; k++) {
    fr[3 * k] = K.fo[k].x;
    fr[3 * k + 1] = K.fo[k].y;
    fr[3 * k + 2] = K.fphi[k];
  }
  kin_free(&K);

  /* Hold the reaction welds at their angle: q_w = weld_angle, qd_w = qdd_w = 0. */
  if (L->nvirt > 0) {
    weld_map wm = {g, L};
    gen_subst_ctx *sc = gen_subst_begin(g, weld_fn, &wm);
    for (int o2 = 0; o2 < GEN_NOUT; o2++)
      for (int i = 0; i < s->len[o2]; i++)
        s->out[o2][i] = gen_subst(sc, s->out[o2][i]);
    gen_subst_end(sc);
  }
  return 0;
}

int gen_mech_derive(gen_mech *s, gen_graph *g, const gm_model *m, char *err, size_t errlen)
{
  return gen_mech_derive_opts(s, g, m, GEN_FORM_COMPOSITE, err, errlen);
}

void gen_mech_free(gen_mech *s)
{
  for (int o = 0; o < GEN_NOUT; o++) {
    free(s->out[o]);
    s->out[o] = NULL;
    s->len[o] = 0;
  }
}

gen_id *gen_mech_all_roots(const gen_mech *s, int *n)
{
  int total = 0;
  for (int o = 0; o < GEN_NOUT; o++)
    total += s->len[o];
  gen_id *r = xcalloc((size_t)total, sizeof *r);
  int k = 0;
  for (int o = 0; o < GEN_NOUT; o++)
    for (int i = 0; i < s->len[o]; i++)
      r[k++] = s->out[o][i];
  *n = total;
  return r;
}
