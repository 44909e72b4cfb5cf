/* test_gen_naive.c — the emitted code equals the unsimplified graph.
 *
 * The same derivation (derive, differentiate, factor) runs on a naive graph
 * (gen_graph_new(1): no folding, no identities, no sharing by construction),
 * which is evaluated with the engine's interpreter (gen_eval).  So does the
 * textbook formulation (GEN_FORM_LAGRANGE: symbolic Jacobians dr/dq,
 * M = sum m J^T J + I W^T W, Kane's residual, velocities by differentiation),
 * an independent derivation of the same equations.  Every output
 * family of every built-in model's emitted code must agree with it at random
 * states and randomly perturbed parameters (the emitted code gets them
 * through its derived-parameter function), and the baked variant at the
 * model's own numbers.  Outside the fixed sparsity patterns the naive values
 * must vanish.
 * usage: test_gen_naive SOURCE_DIR [MODEL [BAKED]]   (default: every model) */
#include "gen_expr.h"
#include "test_gen_common.h"

#define NSTATE 30

typedef struct vals {
  const tg_state *x;
  const double *p;
} vals;

static double symval(void *user, int family, uint32_t index)
{
  const vals *v = user;
  switch (family) {
  case GEN_FAM_Q: return v->x->q[index];
  case GEN_FAM_QD: return v->x->qd[index];
  case GEN_FAM_QDD: return v->x->qdd[index];
  case GEN_FAM_P: return v->p[index];
  case GEN_FAM_TAU: return v->x->tau[index];
  case GEN_FAM_F: return v->x->f[index];
  default: return NAN;
  }
}

/* The emitted outputs, in gen_output order and gen_mech's dense layouts. */
static void run_emitted(const gen_desc *d, const tg_state *x, const double *p, double **o)
{
  const int n = d->nq;
  double dq[TG_MAXQ * TG_MAXQ], dqd[TG_MAXQ * TG_MAXQ], R2[TG_MAXQ];
  d->mass(x->q, p, o[GEN_OUT_M]);
  d->bias(x->q, x->qd, p, o[GEN_OUT_BIAS]);
  d->genforce(x->q, p, x->tau, x->f, o[GEN_OUT_Q]);
  d->contact_pos(x->q, p, o[GEN_OUT_CPOS]);
  d->contact_vel(x->q, x->qd, p, o[GEN_OUT_CVEL]);
  d->bodies(x->q, x->qd, p, o[GEN_OUT_BODYX], o[GEN_OUT_BODYV]);
  d->com(x->q, x->qd, p, o[GEN_OUT_COM]);
  d->frames(x->q, p, o[GEN_OUT_FRAMES]);
  d->energy(x->q, x->qd, p, o[GEN_OUT_ENERGY]);
  d->momentum(x->q, x->qd, p, o[GEN_OUT_MOMENTUM]);
  if (d->nweld)
    d->weld(x->q, x->qd, x->qdd, p, x->f, o[GEN_OUT_WELD]);
  d->residual(x->q, x->qd, x->qdd, p, x->tau, x->f, o[GEN_OUT_R]);
  d->contact_jac(x->q, p, o[GEN_OUT_CJAC]);
  d->contact_dvel(x->q, x->qd, p, o[GEN_OUT_CDVEL]);
  d->residual_jac(x->q, x->qd, x->qdd, p, x->tau, x->f, R2, dq, dqd);
  tg_csc_dense(n, d->dRdq_colptr, d->dRdq_rowind, dq, o[GEN_OUT_DRDQ]);
  tg_csc_dense(n, d->dRdqd_colptr, d->dRdqd_rowind, dqd, o[GEN_OUT_DRDQD]);
  d->fwd(x->q, x->qd, p, x->tau, x->f, o[GEN_OUT_FWD]);
}

static void perturb(const gen_layout *L, const double *p0, double *p)
{
  for (int i = 0; i < L->np; i++) {
    const char *nm = L->p_names[i];
    size_t k = strlen(nm);
    int positive = (k > 5 && !strcmp(nm + k - 5, ".mass")) || (k > 4 && !strcmp(nm + k - 4, ".izz")) ||
                   !strcmp(nm, "gravity");
    p[i] = positive ? p0[i] * (1 + tg_urand(-0.2, 0.2)) : p0[i] + tg_urand(-0.03, 0.03);
  }
}

static void check_model(const char *src, const char *name, const char *baked, int form)
{
  static tg_model t;
  if (tg_load(&t, src, name) != 0) {
    tg_fail("%s: cannot load", name);
    return;
  }
  const gen_desc *d = t.d, *db = baked ? gen_builtin_find_name(baked) : NULL;
  char err[1024];
  gen_graph *g = gen_graph_new(1);
  gen_mech s;
  if (gen_mech_derive_opts(&s, g, &t.m, form, err, sizeof err) != 0 ||
      gen_mech_differentiate(&s, err, sizeof err) != 0 || gen_mech_factor(&s, err, sizeof err) != 0) {
    tg_fail("%s: naive derivation: %s", name, err);
    gen_graph_free(g);
    return;
  }
  if (gen_graph_check(g, err, sizeof err) != 0)
    tg_fail("%s: naive graph check: %s", name, err);
  if (s.n != d->nq || s.L.np != d->np_model || s.nc != d->ncontact)
    tg_fail("%s: naive layout differs from the descriptor", name);
  int fails0 = tg_failures;

  int nroots = 0;
  gen_id *roots = gen_mech_all_roots(&s, &nroots);
  double *naive = calloc((size_t)nroots + 1, sizeof *naive);
  double *em = calloc((size_t)nroots + 1, sizeof *em);
  double *o[GEN_NOUT];
  int off = 0;
  for (int k = 0; k < GEN_NOUT; k++) {
    o[k] = em + off;
    off += s.len[k];
  }
  double p0[GEN_MAXP], pb[GEN_MAXP];
  memcpy(p0, t.p, sizeof(double) * (size_t)s.L.np);
  static double pe[GEN_MAXP * 8];
  for (int st = 0; st < NSTATE && tg_failures == fails0; st++) {
    tg_state x;
    tg_random_state(d, &x);
    int use_baked = db && st % 2 == 1;
    if (use_baked)
      memcpy(pb, p0, sizeof(double) * (size_t)s.L.np); /* the model's own numbers */
    else
      perturb(&s.L, p0, pb);
    memcpy(pe, pb, sizeof(double) * (size_t)s.L.np);
    if (d->np > d->np_model)
      d->params(pe, pe + d->np_model);
    vals v = {&x, pb};
    if (gen_eval(g, roots, nroots, symval, &v, naive) != 0) {
      tg_fail("%s: gen_eval failed", name);
      break;
    }
    const gen_desc *dd = use_baked ? db : d;
    run_emitted(dd, &x, use_baked ? NULL : pe, o);
    int k0 = 0;
    for (int k = 0; k < GEN_NOUT; k++) {
      if (k == GEN_OUT_PARAMS || s.len[k] == 0) {
        k0 += s.len[k];
        continue;
      }
      double scale = tg_maxabs(naive + k0, s.len[k]);
      int ncol = (k == GEN_OUT_M || k == GEN_OUT_DRDQ || k == GEN_OUT_DRDQD ||
                  k == GEN_OUT_CJAC || k == GEN_OUT_CDVEL) ? s.n : 0;
      char what[96];
      snprintf(what, sizeof what, "%s%s vs naive %s graph (state %d)", gen_output_names[k],
               use_baked ? " (baked)" : "", form ? "Lagrange" : "composite", st);
      tg_compare(what, dd->name, o[k], naive + k0, s.len[k], ncol, 1e-9, 1e-11 * (1 + scale));
      k0 += s.len[k];
    }
  }
  if (tg_failures == fails0)
    printf("%s: %d states: every output equals the naive graph of the %s formulation (%u "
           "nodes)%s%s\n", name, NSTATE, form ? "Lagrange" : "composite",
           (unsigned)gen_graph_size(g), db ? "; so does " : "", db ? db->name : "");
  free(roots);
  free(naive);
  free(em);
  gen_mech_free(&s);
  gen_graph_free(g);
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    fprintf(stderr, "usage: test_gen_naive SOURCE_DIR [MODEL [BAKED]]\n");
    return 2;
  }
  if (argc > 2) {
    for (int form = 0; form < 2; form++)
      check_model(argv[1], argv[2], argc > 3 ? argv[3] : NULL, form);
  } else {
    for (int i = 0; gen_builtin_models[i]; i++) {
      const gen_desc *d = gen_builtin_models[i];
      if (d->baked)
        continue;
      char bn[96];
      snprintf(bn, sizeof bn, "%s_baked", d->name);
      for (int form = 0; form < 2; form++)
        check_model(argv[1], d->name, gen_builtin_find_name(bn) ? bn : NULL, form);
    }
  }
  if (tg_failures) {
    fprintf(stderr, "%d failure(s)\n", tg_failures);
    return 1;
  }
  return 0;
}
