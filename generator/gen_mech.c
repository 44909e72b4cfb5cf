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

/* ---- the pass ------------------------------------------------------------ */

int gen_mech_derive(gen_mech *s, gen_graph *g, const gm_model *m, char *err, size_t errlen)
{
  memset(s, 0, sizeof *s);
  s->g = g;
  s->m = m;
  if (gen_layout_build(m, &s->L, err, errlen) != 0)
    return -1;
  const gen_layout *L = &s->L;
  const int n = L->nq, nall = L->nq + L->nvirt, nb = L->nbody, nf = m->nbody;
  const int nc = m->ncontact;
  s->n = n;
  s->nc = nc;
  ctx C = {g, gen_const(g, 0.0), gen_const(g, 1.0)};
  ctx *c = &C;

  /* Frames in the world. */
  v2 *o = xcalloc((size_t)nf, sizeof *o);
  gen_id *phi = xcalloc((size_t)nf, sizeof *phi), *si = xcalloc((size_t)nf, sizeof *si),
         *co = xcalloc((size_t)nf, sizeof *co);
  /* Frames relative to their lump's top frame (rs, rc: NONE for identity). */
  v2 *ro = xcalloc((size_t)nf, sizeof *ro);
  gen_id *ra = xcalloc((size_t)nf, sizeof *ra), *rs = xcalloc((size_t)nf, sizeof *rs),
         *rc = xcalloc((size_t)nf, sizeof *rc);
  for (int k = 0; k < nf; k++) {
    gen_id qk = L->frame_q[k] >= 0 ? gen_sym(g, GEN_FAM_Q, (uint32_t)L->frame_q[k])
                                   : P(c, L->p_body[k][GEN_PB_WELD]);
    if (k == 0) {
      if (L->root_kind != 0) {
        o[0].x = P(c, L->p_body[0][GEN_PB_JOINTX]);
        o[0].y = P(c, L->p_body[0][GEN_PB_JOINTY]);
      } else {
        o[0].x = gen_sym(g, GEN_FAM_Q, 0);
        o[0].y = gen_sym(g, GEN_FAM_Q, 1);
      }
      phi[0] = qk;
    } else {
      int pa = m->bodies[k].parent;
      v2 jp = {P(c, L->p_body[k][GEN_PB_JOINTX]), P(c, L->p_body[k][GEN_PB_JOINTY])};
      o[k] = vadd(c, o[pa], rot(c, co[pa], si[pa], jp));
      phi[k] = add(c, phi[pa], qk);
    }
    si[k] = gen_sin(g, phi[k]);
    co[k] = gen_cos(g, phi[k]);

    int d = L->frame_body[k];
    if (L->body_frame[d] == k) {
      ro[k].x = ro[k].y = C.zero;
      ra[k] = rs[k] = rc[k] = GEN_NONE;
    } else {
      int pa = m->bodies[k].parent;
      v2 jp = {P(c, L->p_body[k][GEN_PB_JOINTX]), P(c, L->p_body[k][GEN_PB_JOINTY])};
      if (ra[pa] == GEN_NONE) {
        ro[k] = vadd(c, ro[pa], jp);
        ra[k] = qk;
      } else {
        ro[k] = vadd(c, ro[pa], rot(c, rc[pa], rs[pa], jp));
        ra[k] = add(c, ra[pa], qk);
      }
      rs[k] = gen_sin(g, ra[k]);
      rc[k] = gen_cos(g, ra[k]);
    }
  }

/* A point given in frame k's axes, expressed in its lump's top frame. */
#define LUMP_PT(k, vx, vy)                                                          \
  (ra[k] == GEN_NONE ? (v2){(vx), (vy)}                                             \
                     : vadd(c, ro[k], rot(c, rc[k], rs[k], (v2){(vx), (vy)})))

  /* Lumped inertia of each body. */
  gen_id *mass = xcalloc((size_t)nb, sizeof *mass), *izz = xcalloc((size_t)nb, sizeof *izz);
  v2 *lc = xcalloc((size_t)nb, sizeof *lc);
  for (int d = 0; d < nb; d++) {
    int top = L->body_frame[d], members = 0;
    for (int k = 0; k < nf; k++)
      members += L->frame_body[k] == d;
    if (members == 1) {
      mass[d] = P(c, L->p_body[top][GEN_PB_MASS]);
      izz[d] = P(c, L->p_body[top][GEN_PB_IZZ]);
      lc[d].x = P(c, L->p_body[top][GEN_PB_COMX]);
      lc[d].y = P(c, L->p_body[top][GEN_PB_COMY]);
      continue;
    }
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
    mass[d] = mt;
    lc[d].x = gen_div(g, mx, mt);
    lc[d].y = gen_div(g, my, mt);
    gen_id I = GEN_NONE;
    for (int k = 0; k < nf; k++) {
      if (L->frame_body[k] != d)
        continue;
      gen_id mk = P(c, L->p_body[k][GEN_PB_MASS]);
      v2 ck = LUMP_PT(k, P(c, L->p_body[k][GEN_PB_COMX]), P(c, L->p_body[k][GEN_PB_COMY]));
      gen_id dx = sub(c, ck.x, lc[d].x), dy = sub(c, ck.y, lc[d].y);
      gen_id t = add(c, P(c, L->p_body[k][GEN_PB_IZZ]),
                     mul(c, mk, add(c, mul(c, dx, dx), mul(c, dy, dy))));
      I = I == GEN_NONE ? t : add(c, I, t);
    }
    izz[d] = I;
  }

  /* Body COM, angle; contact points. */
  v2 *r = xcalloc((size_t)nb, sizeof *r);
  gen_id *bphi = xcalloc((size_t)nb, sizeof *bphi);
  for (int d = 0; d < nb; d++) {
    int top = L->body_frame[d];
    r[d] = vadd(c, o[top], rot(c, co[top], si[top], lc[d]));
    bphi[d] = phi[top];
  }
  v2 *pc = xcalloc((size_t)(nc ? nc : 1), sizeof *pc);
  for (int k = 0; k < nc; k++) {
    int fr = m->contacts[k].body, top = L->body_frame[L->frame_body[fr]];
    v2 lp = LUMP_PT(fr, P(c, L->p_contact[k][0]), P(c, L->p_contact[k][1]));
    pc[k] = vadd(c, o[top], rot(c, co[top], si[top], lp));
  }
#undef LUMP_PT

  /* Velocities and accelerations (total time derivatives). */
  gen_dt_ctx *dt1 = gen_dt_begin(g, 1), *dt0 = gen_dt_begin(g, 0);
  v2 *v = xcalloc((size_t)nb, sizeof *v), *a = xcalloc((size_t)nb, sizeof *a),
     *a0 = xcalloc((size_t)nb, sizeof *a0);
  gen_id *om = xcalloc((size_t)nb, sizeof *om), *al = xcalloc((size_t)nb, sizeof *al),
         *al0 = xcalloc((size_t)nb, sizeof *al0);
  for (int d = 0; d < nb; d++) {
    v[d].x = gen_dt(dt1, r[d].x);
    v[d].y = gen_dt(dt1, r[d].y);
    a[d].x = gen_dt(dt1, v[d].x);
    a[d].y = gen_dt(dt1, v[d].y);
    a0[d].x = gen_dt(dt0, v[d].x);
    a0[d].y = gen_dt(dt0, v[d].y);
    om[d] = gen_dt(dt1, bphi[d]);
    al[d] = gen_dt(dt1, om[d]);
    al0[d] = gen_dt(dt0, om[d]);
  }
  v2 *vc = xcalloc((size_t)(nc ? nc : 1), sizeof *vc);
  for (int k = 0; k < nc; k++) {
    vc[k].x = gen_dt(dt1, pc[k].x);
    vc[k].y = gen_dt(dt1, pc[k].y);
  }
  gen_dt_end(dt1);
  gen_dt_end(dt0);

  /* Jacobians with respect to every coordinate (virtual ones included). */
  v2 *J = xcalloc((size_t)nb * nall, sizeof *J);   /* [d][i] */
  gen_id *W = xcalloc((size_t)nb * nall, sizeof *W);
  v2 *Jc = xcalloc((size_t)(nc ? nc : 1) * nall, sizeof *Jc);
  for (int i = 0; i < nall; i++) {
    gen_diff_ctx *dc = gen_diff_begin(g, GEN_FAM_Q, (uint32_t)i);
    for (int d = 0; d < nb; d++) {
      J[d * nall + i].x = gen_diff(dc, r[d].x);
      J[d * nall + i].y = gen_diff(dc, r[d].y);
      W[d * nall + i] = gen_diff(dc, bphi[d]);
    }
    for (int k = 0; k < nc; k++) {
      Jc[k * nall + i].x = gen_diff(dc, pc[k].x);
      Jc[k * nall + i].y = gen_diff(dc, pc[k].y);
    }
    gen_diff_end(dc);
  }

  /* Per-body inertial-plus-gravity forces: m (a + g e_y), I alpha. */
  gen_id grav = P(c, L->p_gravity);
  v2 *Fb = xcalloc((size_t)nb, sizeof *Fb), *Fb0 = xcalloc((size_t)nb, sizeof *Fb0);
  gen_id *Tb = xcalloc((size_t)nb, sizeof *Tb), *Tb0 = xcalloc((size_t)nb, sizeof *Tb0);
  for (int d = 0; d < nb; d++) {
    Fb[d].x = mul(c, mass[d], a[d].x);
    Fb[d].y = mul(c, mass[d], add(c, a[d].y, grav));
    Tb[d] = mul(c, izz[d], al[d]);
    Fb0[d].x = mul(c, mass[d], a0[d].x);
    Fb0[d].y = mul(c, mass[d], add(c, a0[d].y, grav));
    Tb0[d] = mul(c, izz[d], al0[d]);
  }

  /* Generalised contact forces (Jc^T f)_i, residual rows, bias, M. */
  gen_id *M = alloc_out(s, GEN_OUT_M, n * n);
  gen_id *bias = alloc_out(s, GEN_OUT_BIAS, n);
  gen_id *Qo = alloc_out(s, GEN_OUT_Q, n);
  gen_id *R = alloc_out(s, GEN_OUT_R, n);
  gen_id *weld = alloc_out(s, GEN_OUT_WELD, L->nvirt);
  for (int i = 0; i < nall; i++) {
    gen_id qc = C.zero;
    for (int k = 0; k < nc; k++) {
      v2 j = Jc[k * nall + i];
      gen_id fx = gen_sym(g, GEN_FAM_F, (uint32_t)(2 * k));
      gen_id fy = gen_sym(g, GEN_FAM_F, (uint32_t)(2 * k + 1));
      qc = add(c, qc, add(c, mul(c, j.x, fx), mul(c, j.y, fy)));
    }
    gen_id ri = C.zero, bi = C.zero;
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
  for (int i = 0; i < n; i++) {
    for (int j = i; j < n; j++) {
      gen_id e = C.zero;
      for (int d = 0; d < nb; d++) {
        v2 ji = J[d * nall + i], jj = J[d * nall + j];
        gen_id t = mul(c, mass[d], add(c, mul(c, ji.x, jj.x), mul(c, ji.y, jj.y)));
        t = add(c, t, mul(c, izz[d], mul(c, W[d * nall + i], W[d * nall + j])));
        e = add(c, e, t);
      }
      M[i * n + j] = M[j * n + i] = e;
    }
  }

  /* Contacts, bodies, COM, frames, energy, momentum. */
  gen_id *cpos = alloc_out(s, GEN_OUT_CPOS, 2 * nc);
  gen_id *cvel = alloc_out(s, GEN_OUT_CVEL, 2 * nc);
  for (int k = 0; k < nc; k++) {
    cpos[2 * k] = pc[k].x;
    cpos[2 * k + 1] = pc[k].y;
    cvel[2 * k] = vc[k].x;
    cvel[2 * k + 1] = vc[k].y;
  }
  gen_id *bx = alloc_out(s, GEN_OUT_BODYX, 3 * nb);
  gen_id *bv = alloc_out(s, GEN_OUT_BODYV, 3 * nb);
  gen_id mt = C.zero, mx = C.zero, my = C.zero, px = C.zero, py = C.zero;
  gen_id ke = C.zero, pe = C.zero;
  for (int d = 0; d < nb; d++) {
    bx[3 * d] = r[d].x;
    bx[3 * d + 1] = r[d].y;
    bx[3 * d + 2] = bphi[d];
    bv[3 * d] = v[d].x;
    bv[3 * d + 1] = v[d].y;
    bv[3 * d + 2] = om[d];
    mt = add(c, mt, mass[d]);
    mx = add(c, mx, mul(c, mass[d], r[d].x));
    my = add(c, my, mul(c, mass[d], r[d].y));
    px = add(c, px, mul(c, mass[d], v[d].x));
    py = add(c, py, mul(c, mass[d], v[d].y));
    gen_id v2sum = add(c, mul(c, v[d].x, v[d].x), mul(c, v[d].y, v[d].y));
    ke = add(c, ke, add(c, mul(c, mass[d], v2sum), mul(c, izz[d], mul(c, om[d], om[d]))));
    pe = add(c, pe, mul(c, mass[d], r[d].y));
  }
  gen_id *com = alloc_out(s, GEN_OUT_COM, 4);
  gen_id inv_mt = gen_div(g, C.one, mt);
  com[0] = mul(c, mx, inv_mt);
  com[1] = mul(c, my, inv_mt);
  com[2] = mul(c, px, inv_mt);
  com[3] = mul(c, py, inv_mt);
  gen_id *en = alloc_out(s, GEN_OUT_ENERGY, 2);
  en[0] = mul(c, gen_const(g, 0.5), ke);
  en[1] = mul(c, grav, pe);
  gen_id *mo = alloc_out(s, GEN_OUT_MOMENTUM, 3);
  gen_id Lz = C.zero;
  for (int d = 0; d < nb; d++) {
    gen_id dx = sub(c, r[d].x, com[0]), dy = sub(c, r[d].y, com[1]);
    gen_id cr = sub(c, mul(c, dx, v[d].y), mul(c, dy, v[d].x));
    Lz = add(c, Lz, add(c, mul(c, mass[d], cr), mul(c, izz[d], om[d])));
  }
  mo[0] = px;
  mo[1] = py;
  mo[2] = Lz;
  gen_id *fr = alloc_out(s, GEN_OUT_FRAMES, 3 * nf);
  for (int k = 0; k < nf; k++) {
    fr[3 * k] = o[k].x;
    fr[3 * k + 1] = o[k].y;
    fr[3 * k + 2] = phi[k];
  }

  /* Hold the reaction welds at their angle: q_w = weld_angle, qd_w = qdd_w = 0. */
  if (L->nvirt > 0) {
    weld_map wm = {g, L};
    gen_subst_ctx *sc = gen_subst_begin(g, weld_fn, &wm);
    for (int o2 = 0; o2 < GEN_NOUT; o2++)
      for (int i = 0; i < s->len[o2]; i++)
        s->out[o2][i] = gen_subst(sc, s->out[o2][i]);
    gen_subst_end(sc);
  }

  free(o); free(phi); free(si); free(co);
  free(ro); free(ra); free(rs); free(rc);
  free(mass); free(izz); free(lc); free(r); free(bphi); free(pc);
  free(v); free(a); free(a0); free(om); free(al); free(al0); free(vc);
  free(J); free(W); free(Jc); free(Fb); free(Fb0); free(Tb); free(Tb0);
  return 0;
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
