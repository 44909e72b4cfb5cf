/* test_gen_engine.c — tests of the symbolic engine (gen_expr.h).
 *
 * Usage: test_gen_engine <case>; each case is its own CTest test.
 * Oracles: hand-derived canonical forms, central finite differences (with
 * Richardson extrapolation) for derivatives, the naive graph for the
 * canonical one, direct evaluation with substituted values for gen_subst.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gen_emit.h"
#include "gen_expr.h"

/* defined in test_gen_engine_rand.c */
#define TGE_NFAM 3
#define TGE_NIDX 3
uint64_t tge_next(uint64_t *s);
double tge_unif(uint64_t *s, double lo, double hi);
double tge_symval(void *user, int family, uint32_t index);
int tge_build(gen_graph *g, uint64_t seed, int nfam, int nsteps, gen_id *pool, double *bound);

static int failures;

#define CHECK(cond)                                                                       \
  do {                                                                                    \
    if (!(cond)) {                                                                        \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond);            \
      failures++;                                                                         \
    }                                                                                     \
  } while (0)

static void check_graph(const gen_graph *g, const char *what)
{
  char err[256];
  if (gen_graph_check(g, err, sizeof err) != 0) {
    fprintf(stderr, "%s: gen_graph_check: %s\n", what, err);
    failures++;
  }
}

static double eval1(const gen_graph *g, gen_id e, double *vals)
{
  double out = NAN;
  if (gen_eval(g, &e, 1, tge_symval, vals, &out) != 0) failures++;
  return out;
}

static void rand_point(uint64_t *s, double *vals)
{
  for (int k = 0; k < TGE_NFAM * TGE_NIDX; k++) vals[k] = tge_unif(s, -1.0, 1.0);
}

/* |x - y| within rel relative error, with absolute floor abs_floor. */
static int close(double x, double y, double rel, double abs_floor)
{
  double d = fabs(x - y), m = fmax(fabs(x), fabs(y));
  return d <= rel * m || d <= abs_floor;
}

/* ---- hash-consing --------------------------------------------------------- */

static void test_hashcons(void)
{
  gen_graph *g = gen_graph_new(0);
  gen_id x = gen_sym(g, 0, 0), y = gen_sym(g, 0, 1), z = gen_sym(g, 1, 0);
  CHECK(gen_sym(g, 0, 0) == x);
  CHECK(x != y && y != z && x != z);
  CHECK(gen_add(g, x, y) == gen_add(g, y, x));
  CHECK(gen_mul(g, x, y) == gen_mul(g, y, x));
  CHECK(gen_div(g, x, y) != gen_div(g, y, x));
  CHECK(gen_const(g, 2.5) == gen_const(g, 2.5));
  CHECK(gen_const(g, 0.0) == gen_const(g, -0.0));
  CHECK(gen_sin(g, x) == gen_sin(g, x));
  CHECK(gen_sin(g, x) != gen_cos(g, x));
  gen_id e1 = gen_mul(g, gen_add(g, gen_sin(g, x), gen_cos(g, y)), gen_sqrt(g, gen_add(g, z, x)));
  uint32_t size = gen_graph_size(g);
  gen_id e2 = gen_mul(g, gen_sqrt(g, gen_add(g, x, z)), gen_add(g, gen_cos(g, y), gen_sin(g, x)));
  CHECK(e1 == e2);
  CHECK(gen_graph_size(g) == size); /* nothing new */
  /* canonical order: constant first, then by id */
  gen_id c = gen_const(g, 3.0);
  const gen_node *n = gen_node_at(g, gen_add(g, x, c));
  CHECK(n->op == GEN_ADD && n->a == c && n->b == x);
  n = gen_node_at(g, gen_mul(g, z, x));
  CHECK(n->op == GEN_MUL && n->a == x && n->b == z);
  check_graph(g, "hashcons");
  gen_graph_free(g);

  /* naive: every call appends */
  g = gen_graph_new(1);
  CHECK(gen_graph_naive(g));
  x = gen_sym(g, 0, 0);
  y = gen_sym(g, 0, 0);
  CHECK(x != y);
  CHECK(gen_add(g, x, y) != gen_add(g, x, y));
  CHECK(gen_const(g, 1.0) != gen_const(g, 1.0));
  size = gen_graph_size(g);
  gen_add(g, x, gen_const(g, 0.0)); /* no identity: two new nodes */
  CHECK(gen_graph_size(g) == size + 2);
  check_graph(g, "hashcons naive");
  gen_graph_free(g);
}

/* ---- folding and identities ---------------------------------------------- */

static int is_node(const gen_graph *g, gen_id id, gen_op op, gen_id a, gen_id b)
{
  const gen_node *n = gen_node_at(g, id);
  return n->op == op && n->a == a && n->b == b;
}

static void test_fold(void)
{
  gen_graph *g = gen_graph_new(0);
  gen_id x = gen_sym(g, 0, 0), y = gen_sym(g, 2, 7);
  gen_id c2 = gen_const(g, 2.0), c3 = gen_const(g, 3.0), zero = gen_const(g, 0.0);
  gen_id one = gen_const(g, 1.0), mone = gen_const(g, -1.0);
  volatile double h = 0.5; /* libm results, not compile-time ones */
  CHECK(gen_is_const(g, gen_add(g, c2, c3), 5.0));
  CHECK(gen_is_const(g, gen_mul(g, c2, c3), 6.0));
  CHECK(gen_is_const(g, gen_div(g, c3, c2), 1.5));
  CHECK(gen_is_const(g, gen_sub(g, c2, c3), -1.0));
  CHECK(gen_is_const(g, gen_neg(g, c3), -3.0));
  CHECK(gen_is_const(g, gen_sin(g, gen_const(g, h)), sin(h)));
  CHECK(gen_is_const(g, gen_cos(g, gen_const(g, h)), cos(h)));
  CHECK(gen_is_const(g, gen_sqrt(g, c2), sqrt(2.0)));
  /* non-finite results are not folded */
  gen_id inf = gen_div(g, one, zero);
  CHECK(is_node(g, inf, GEN_DIV, one, zero));
  gen_id nan = gen_sqrt(g, mone);
  CHECK(is_node(g, nan, GEN_SQRT, mone, GEN_NONE));
  /* identities */
  CHECK(gen_add(g, x, zero) == x);
  CHECK(gen_add(g, zero, x) == x);
  CHECK(gen_mul(g, x, one) == x);
  CHECK(gen_mul(g, one, x) == x);
  CHECK(gen_is_const(g, gen_mul(g, x, zero), 0.0));
  CHECK(gen_is_const(g, gen_mul(g, zero, gen_sin(g, y)), 0.0));
  gen_id nx = gen_neg(g, x);
  CHECK(is_node(g, nx, GEN_NEG, x, GEN_NONE));
  CHECK(gen_mul(g, x, mone) == nx);
  CHECK(gen_mul(g, mone, x) == nx);
  CHECK(gen_neg(g, nx) == x);
  CHECK(gen_div(g, x, one) == x);
  CHECK(gen_is_const(g, gen_div(g, zero, y), 0.0));
  CHECK(gen_is_const(g, gen_add(g, x, nx), 0.0));
  CHECK(gen_is_const(g, gen_add(g, nx, x), 0.0));
  CHECK(gen_is_const(g, gen_sub(g, y, y), 0.0));
  CHECK(gen_add(g, x, x) == gen_mul(g, c2, x));
  /* negations float up and cancel */
  gen_id xy = gen_mul(g, x, y);
  CHECK(gen_mul(g, nx, y) == gen_neg(g, xy));
  CHECK(gen_mul(g, y, nx) == gen_neg(g, xy));
  CHECK(gen_mul(g, nx, gen_neg(g, y)) == xy);
  CHECK(gen_mul(g, gen_const(g, -2.0), x) == gen_neg(g, gen_mul(g, c2, x)));
  CHECK(gen_div(g, nx, y) == gen_neg(g, gen_div(g, x, y)));
  CHECK(gen_div(g, x, gen_neg(g, y)) == gen_neg(g, gen_div(g, x, y)));
  CHECK(gen_add(g, nx, gen_neg(g, y)) == gen_neg(g, gen_add(g, x, y)));
  CHECK(gen_sin(g, nx) == gen_neg(g, gen_sin(g, x)));
  CHECK(gen_cos(g, nx) == gen_cos(g, x));
  /* a + (-b) stays ADD(a, NEG b) */
  gen_id d = gen_sub(g, x, y);
  CHECK(is_node(g, d, GEN_ADD, x, gen_neg(g, y)));
  CHECK(gen_sub(g, x, gen_neg(g, y)) == gen_add(g, x, y));
  check_graph(g, "fold");
  gen_graph_free(g);
}

/* ---- derivatives against finite differences ------------------------------ */

#define POOLCAP 4096

static int test_diff_seed(uint64_t seed, int nsteps)
{
  gen_graph *g = gen_graph_new(0), *gn = gen_graph_new(1);
  gen_id *pool = malloc(POOLCAP * sizeof *pool), *pooln = malloc(POOLCAP * sizeof *pooln);
  double *bound = malloc(POOLCAP * sizeof *bound);
  int n = tge_build(g, seed, TGE_NFAM, nsteps, pool, bound);
  tge_build(gn, seed, TGE_NFAM, nsteps, pooln, bound);
  uint64_t s = seed ^ 0x5eed;
  int bad = 0;
  for (int fam = 0; fam < TGE_NFAM && !bad; fam++)
    for (uint32_t idx = 0; idx < TGE_NIDX && !bad; idx++) {
      gen_diff_ctx *dc = gen_diff_begin(g, fam, idx);
      gen_diff_ctx *dn = gen_diff_begin(gn, fam, idx);
      for (int t = 0; t < 12 && !bad; t++) {
        int k = n - 1 - (int)(tge_next(&s) % 40);
        gen_id e = pool[k], de = gen_diff(dc, e), den = gen_diff(dn, pooln[k]);
        gen_id dde = gen_diff(dc, de); /* second derivative, same context */
        double vals[TGE_NFAM * TGE_NIDX];
        rand_point(&s, vals);
        double *v = &vals[fam * TGE_NIDX + (int)idx], v0 = *v, hh = 1e-4;
        double f[5], df[5];
        for (int j = -2; j <= 2; j++) {
          *v = v0 + j * hh;
          f[j + 2] = eval1(g, e, vals);
          df[j + 2] = eval1(g, de, vals);
        }
        *v = v0;
        /* fourth-order central differences */
        double fd = (8 * (f[3] - f[1]) - (f[4] - f[0])) / (12 * hh);
        double fdd = (8 * (df[3] - df[1]) - (df[4] - df[0])) / (12 * hh);
        double d = df[2], dd = eval1(g, dde, vals), dn_ = eval1(gn, den, vals);
        double scale = 1 + fabs(f[2]) + bound[k];
        if (!close(d, fd, 1e-6, 1e-8 * scale) || !close(d, dn_, 1e-12, 1e-13 * scale) ||
            !close(dd, fdd, 1e-6, 1e-8 * (1 + fabs(d) + fabs(fd)))) {
          fprintf(stderr,
                  "diff: seed %llu node %u d/d(%d,%u): f=%.17g d=%.17g fd=%.17g naive=%.17g "
                  "dd=%.17g fdd=%.17g\n",
                  (unsigned long long)seed, (unsigned)e, fam, (unsigned)idx, f[2], d, fd, dn_,
                  dd, fdd);
          bad = 1;
        }
      }
      gen_diff_end(dc);
      gen_diff_end(dn);
    }
  check_graph(g, "diff canonical");
  check_graph(gn, "diff naive");
  free(pool);
  free(pooln);
  free(bound);
  gen_graph_free(g);
  gen_graph_free(gn);
  return bad;
}

static void test_diff(void)
{
  /* closed forms */
  gen_graph *g = gen_graph_new(0);
  gen_id x = gen_sym(g, 0, 0), y = gen_sym(g, 0, 1);
  gen_diff_ctx *c = gen_diff_begin(g, 0, 0);
  CHECK(gen_is_const(g, gen_diff(c, x), 1.0));
  CHECK(gen_is_const(g, gen_diff(c, y), 0.0));
  CHECK(gen_is_const(g, gen_diff(c, gen_mul(g, gen_sin(g, y), y)), 0.0));
  CHECK(gen_diff(c, gen_sin(g, x)) == gen_cos(g, x));
  CHECK(gen_diff(c, gen_cos(g, x)) == gen_neg(g, gen_sin(g, x)));
  CHECK(gen_diff(c, gen_mul(g, x, y)) == y);
  gen_id sx = gen_sqrt(g, x);
  CHECK(gen_diff(c, sx) == gen_div(g, gen_const(g, 1.0), gen_mul(g, gen_const(g, 2.0), sx)));
  gen_diff_end(c);
  check_graph(g, "diff closed forms");
  gen_graph_free(g);

  int bad = 0;
  for (uint64_t seed = 1; seed <= 40 && !bad; seed++) bad = test_diff_seed(seed, 300);
  if (bad) failures++;
}

/* ---- naive and canonical graphs agree -------------------------------------- */

static void test_naive(void)
{
  int bad = 0;
  for (uint64_t seed = 100; seed < 140 && !bad; seed++) {
    gen_graph *g = gen_graph_new(0), *gn = gen_graph_new(1);
    gen_id *pool = malloc(POOLCAP * sizeof *pool), *pooln = malloc(POOLCAP * sizeof *pooln);
    double *bound = malloc(POOLCAP * sizeof *bound), *a = malloc(POOLCAP * sizeof *a),
           *b = malloc(POOLCAP * sizeof *b);
    int n = tge_build(g, seed, TGE_NFAM, 2000, pool, bound);
    int nn = tge_build(gn, seed, TGE_NFAM, 2000, pooln, bound);
    CHECK(n == nn);
    CHECK(gen_graph_size(g) < gen_graph_size(gn));
    uint64_t s = seed;
    for (int t = 0; t < 4 && !bad; t++) {
      double vals[TGE_NFAM * TGE_NIDX];
      rand_point(&s, vals);
      CHECK(gen_eval(g, pool, n, tge_symval, vals, a) == 0);
      CHECK(gen_eval(gn, pooln, n, tge_symval, vals, b) == 0);
      for (int k = 0; k < n && !bad; k++)
        if (!close(a[k], b[k], 1e-12, 1e-12 * (1 + bound[k]))) {
          fprintf(stderr, "naive: seed %llu entry %d: canonical %.17g naive %.17g\n",
                  (unsigned long long)seed, k, a[k], b[k]);
          bad = 1;
        }
    }
    /* copying the naive graph into the canonical one replays the same
     * canonical constructions: every entry maps to its canonical id (a few
     * dead nodes may appear: naive a - a keeps its -a, which the canonical
     * gen_sub never builds) */
    gen_copy_ctx *cc = gen_copy_begin(g, gn);
    for (int k = 0; k < n && !bad; k++)
      if (gen_copy_expr(cc, pooln[k]) != pool[k]) {
        fprintf(stderr, "naive: seed %llu entry %d: copy gives another node\n",
                (unsigned long long)seed, k);
        bad = 1;
      }
    gen_copy_end(cc);
    check_graph(g, "naive: canonical");
    check_graph(gn, "naive: naive");
    free(pool);
    free(pooln);
    free(bound);
    free(a);
    free(b);
    gen_graph_free(g);
    gen_graph_free(gn);
  }
  if (bad) failures++;
}

/* ---- substitution and copy ------------------------------------------------ */

typedef struct subst_map {
  gen_id repl[TGE_NFAM * TGE_NIDX]; /* GEN_NONE: keep */
} subst_map;

static gen_id subst_fn(void *user, int family, uint32_t index)
{
  return ((subst_map *)user)->repl[family * TGE_NIDX + (int)index];
}

static gen_id keep_fn(void *user, int family, uint32_t index)
{
  (void)user;
  (void)family;
  (void)index;
  return GEN_NONE;
}

static void test_subst_mode(int naive)
{
  gen_graph *g = gen_graph_new(naive);
  gen_id pool[700];
  double bound[700];
  int n = tge_build(g, 7 + (uint64_t)naive, 2, 600, pool, bound);
  /* family 0 symbols become expressions of family 2 symbols; (1, 1) stays */
  subst_map m;
  for (int k = 0; k < TGE_NFAM * TGE_NIDX; k++) m.repl[k] = GEN_NONE;
  gen_id u = gen_sym(g, 2, 0), w = gen_sym(g, 2, 1);
  m.repl[0] = gen_sin(g, u);
  m.repl[1] = gen_add(g, gen_mul(g, u, w), gen_const(g, 0.25));
  m.repl[2] = w;
  m.repl[1 * TGE_NIDX + 0] = gen_const(g, -0.5);
  m.repl[1 * TGE_NIDX + 2] = gen_cos(g, w);
  gen_subst_ctx *sc = gen_subst_begin(g, subst_fn, &m);
  gen_subst_ctx *keep = gen_subst_begin(g, keep_fn, NULL);
  uint64_t s = 99;
  int bad = 0;
  for (int t = 0; t < 50 && !bad; t++) {
    int k = n - 1 - (int)(tge_next(&s) % 200);
    gen_id e = pool[k], se = gen_subst(sc, e);
    CHECK(gen_subst(keep, e) == e);
    double vals[TGE_NFAM * TGE_NIDX], sub[TGE_NFAM * TGE_NIDX];
    rand_point(&s, vals);
    memcpy(sub, vals, sizeof sub);
    for (int q = 0; q < TGE_NFAM * TGE_NIDX; q++)
      if (m.repl[q] != GEN_NONE) sub[q] = eval1(g, m.repl[q], vals);
    double want = eval1(g, e, sub), got = eval1(g, se, vals);
    if (!close(want, got, 1e-12, 1e-12 * (1 + bound[k]))) {
      fprintf(stderr, "subst (naive=%d): entry %d: want %.17g got %.17g\n", naive, k, want, got);
      bad = 1;
    }
  }
  gen_subst_end(sc);
  gen_subst_end(keep);
  check_graph(g, "subst");
  if (bad) failures++;
  gen_graph_free(g);
}

static void test_subst(void)
{
  test_subst_mode(0);
  test_subst_mode(1);
  /* a substituted symbol folds: x*y with x := 0 is 0; sin(x) with x := 0 is 0 */
  gen_graph *g = gen_graph_new(0);
  gen_id x = gen_sym(g, 0, 0), y = gen_sym(g, 0, 1);
  subst_map m;
  for (int k = 0; k < TGE_NFAM * TGE_NIDX; k++) m.repl[k] = GEN_NONE;
  m.repl[0] = gen_const(g, 0.0);
  gen_subst_ctx *sc = gen_subst_begin(g, subst_fn, &m);
  CHECK(gen_is_const(g, gen_subst(sc, gen_mul(g, x, y)), 0.0));
  CHECK(gen_is_const(g, gen_subst(sc, gen_sin(g, x)), 0.0));
  CHECK(gen_subst(sc, gen_add(g, x, y)) == y);
  gen_subst_end(sc);
  gen_graph_free(g);
}

static void test_copy(void)
{
  gen_graph *g = gen_graph_new(0), *h = gen_graph_new(0), *hn = gen_graph_new(1);
  gen_id pool[1100], cp[1100], cpn[1100];
  double bound[1100], a[1100], b[1100], c[1100];
  int n = tge_build(g, 4242, TGE_NFAM, 1000, pool, bound);
  /* into a fresh canonical graph, one root at a time, in reverse order */
  for (int k = n - 1; k >= 0; k--) cp[k] = gen_copy(h, g, pool[k]);
  /* into a naive graph with one context */
  gen_copy_ctx *cc = gen_copy_begin(hn, g);
  for (int k = 0; k < n; k++) cpn[k] = gen_copy_expr(cc, pool[k]);
  gen_copy_end(cc);
  /* same sharing: the copy has no more nodes than the reachable original */
  CHECK(gen_graph_size(h) <= gen_graph_size(g));
  CHECK(gen_graph_size(hn) <= gen_graph_size(g));
  /* into itself: identity */
  uint32_t size = gen_graph_size(g);
  for (int k = 0; k < n; k++) CHECK(gen_copy(g, g, pool[k]) == pool[k]);
  CHECK(gen_graph_size(g) == size);
  uint64_t s = 5;
  for (int t = 0; t < 3; t++) {
    double vals[TGE_NFAM * TGE_NIDX];
    rand_point(&s, vals);
    gen_eval(g, pool, n, tge_symval, vals, a);
    gen_eval(h, cp, n, tge_symval, vals, b);
    gen_eval(hn, cpn, n, tge_symval, vals, c);
    for (int k = 0; k < n; k++) {
      /* the same operations in the same order: bitwise equal */
      if (!(a[k] == b[k] && a[k] == c[k])) {
        fprintf(stderr, "copy: entry %d: %.17g %.17g %.17g\n", k, a[k], b[k], c[k]);
        failures++;
        break;
      }
    }
  }
  check_graph(h, "copy canonical");
  check_graph(hn, "copy naive");
  gen_graph_free(g);
  gen_graph_free(h);
  gen_graph_free(hn);
}

/* ---- the checker ------------------------------------------------------------ */

static gen_node node(gen_op op, gen_id a, gen_id b)
{
  gen_node x;
  memset(&x, 0, sizeof x);
  x.op = (uint8_t)op;
  x.a = a;
  x.b = b;
  return x;
}

/* Builds a small good graph; returns ids of interest. */
typedef struct small {
  gen_graph *g;
  gen_id x, y, c2, s, xy, sum, neg;
} small;

static small small_graph(int naive)
{
  small m;
  m.g = gen_graph_new(naive);
  m.x = gen_sym(m.g, 0, 0);
  m.y = gen_sym(m.g, 0, 1);
  m.c2 = gen_const(m.g, 2.0);
  m.s = gen_sin(m.g, m.x);
  m.xy = gen_mul(m.g, m.x, m.y);
  m.sum = gen_add(m.g, m.c2, m.xy);
  m.neg = gen_neg(m.g, m.s);
  return m;
}

static void expect_reject(small *m, gen_id id, gen_node x, const char *what)
{
  char err[256] = "";
  gen_graph_poke(m->g, id, &x);
  if (gen_graph_check(m->g, err, sizeof err) == 0) {
    fprintf(stderr, "check: corruption not detected: %s\n", what);
    failures++;
  } else if (err[0] == '\0') {
    fprintf(stderr, "check: no message for: %s\n", what);
    failures++;
  }
  gen_graph_free(m->g);
}

static void test_check(void)
{
  for (int naive = 0; naive <= 1; naive++) {
    gen_graph *g = gen_graph_new(naive);
    gen_id pool[2100];
    double bound[2100];
    tge_build(g, 77, TGE_NFAM, 2000, pool, bound);
    check_graph(g, naive ? "check: random naive" : "check: random canonical");
    gen_graph_free(g);
    small m = small_graph(naive);
    check_graph(m.g, "check: small");
    gen_graph_free(m.g);
  }
  small m;
  gen_node x;
  /* every graph */
  for (int naive = 0; naive <= 1; naive++) {
    m = small_graph(naive);
    expect_reject(&m, m.s, node(GEN_SIN, m.sum, GEN_NONE), "operand after its user");
    m = small_graph(naive);
    expect_reject(&m, m.s, node(GEN_SIN, m.x, m.y), "unary op with two operands");
    m = small_graph(naive);
    expect_reject(&m, m.xy, node(GEN_MUL, m.x, GEN_NONE), "binary op with one operand");
    m = small_graph(naive);
    expect_reject(&m, m.s, node(GEN_NOPS, m.x, GEN_NONE), "unknown op");
    m = small_graph(naive);
    x = node(GEN_CONST, GEN_NONE, GEN_NONE);
    x.value = NAN;
    expect_reject(&m, m.c2, x, "NaN constant");
    m = small_graph(naive);
    x.value = INFINITY;
    expect_reject(&m, m.c2, x, "infinite constant");
    m = small_graph(naive);
    x = node(GEN_ADD, m.c2, m.xy);
    x.index = 3;
    expect_reject(&m, m.sum, x, "index on a non-symbol");
  }
  /* canonical graphs only */
  m = small_graph(0);
  expect_reject(&m, m.neg, node(GEN_SIN, m.x, GEN_NONE), "duplicate node");
  m = small_graph(0);
  expect_reject(&m, m.sum, node(GEN_ADD, m.xy, m.c2), "constant not first");
  m = small_graph(0);
  expect_reject(&m, m.xy, node(GEN_MUL, m.y, m.x), "operands not ordered by id");
  m = small_graph(0);
  expect_reject(&m, m.s, node(GEN_SIN, m.c2, GEN_NONE), "unfolded sin(constant)");
  m = small_graph(0);
  expect_reject(&m, m.xy, node(GEN_MUL, m.c2, m.c2), "unfolded constant product");
  m = small_graph(0);
  expect_reject(&m, m.neg, node(GEN_NEG, m.c2, GEN_NONE), "negated constant");
  m = small_graph(0);
  expect_reject(&m, m.sum, node(GEN_ADD, m.xy, m.xy), "x + x");
  m = small_graph(0);
  expect_reject(&m, m.neg, node(GEN_MUL, m.x, m.x), "node not at its hash slot");
  m = small_graph(0);
  x = node(GEN_CONST, GEN_NONE, GEN_NONE);
  x.value = -0.0;
  expect_reject(&m, m.c2, x, "-0.0 constant");
  /* the same corruptions pass in a naive graph where they are legal */
  m = small_graph(1);
  gen_node dup = node(GEN_SIN, m.x, GEN_NONE);
  gen_graph_poke(m.g, m.neg, &dup);
  check_graph(m.g, "check: naive duplicates are legal");
  gen_graph_free(m.g);
}

/* ---- dump and counts ------------------------------------------------------- */

static void test_dump_count(void)
{
  gen_graph *g = gen_graph_new(0);
  gen_id x = gen_sym(g, 1, 4);
  gen_id c2 = gen_const(g, 2.0); /* sequenced: the ids are checked */
  gen_id e = gen_mul(g, c2, gen_sin(g, x));
  e = gen_add(g, e, gen_neg(g, gen_cos(g, x)));
  gen_id unused = gen_sqrt(g, x);
  (void)unused;
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  gen_graph_dump(g, &e, 1, f);
  fclose(f);
  const char *want = "; graph: 8 nodes\n"
                     "%0 = sym 1[4]\n"
                     "%1 = const 2\n"
                     "%2 = sin %0\n"
                     "%3 = mul %1, %2\n"
                     "%4 = cos %0\n"
                     "%5 = neg %4\n"
                     "%6 = add %3, %5\n"
                     "; roots: %6\n";
  if (strcmp(buf, want) != 0) {
    fprintf(stderr, "dump: got\n%s", buf);
    failures++;
  }
  free(buf);
  gen_opcount oc;
  gen_count(g, &e, 1, &oc);
  CHECK(oc.by_op[GEN_SYM] == 1 && oc.by_op[GEN_CONST] == 1 && oc.by_op[GEN_SIN] == 1);
  CHECK(oc.by_op[GEN_COS] == 1 && oc.by_op[GEN_MUL] == 1 && oc.by_op[GEN_ADD] == 1);
  CHECK(oc.by_op[GEN_NEG] == 1 && oc.by_op[GEN_SQRT] == 0 && oc.by_op[GEN_DIV] == 0);
  CHECK(oc.total == 5);
  gen_id roots[2] = {e, gen_mul(g, e, e)};
  gen_count(g, roots, 2, &oc);
  CHECK(oc.total == 6 && oc.by_op[GEN_MUL] == 2);
  gen_graph_free(g);
}

/* ---- very deep graphs: no recursion anywhere ----------------------------- */

static void test_deep(void)
{
  const int depth = 120000; /* far deeper than any recursive walk could go */
  gen_graph *g = gen_graph_new(0);
  gen_id x = gen_sym(g, 0, 0), c = gen_const(g, 0.5);
  gen_id e = x;
  for (int k = 0; k < depth; k++) /* e <- 0.5 sin(e) + x: a chain */
    e = gen_add(g, gen_mul(g, c, gen_sin(g, e)), x);
  double vals[TGE_NFAM * TGE_NIDX] = {0.3};
  double v = eval1(g, e, vals), want = 0.3;
  for (int k = 0; k < depth; k++) want = 0.5 * sin(want) + 0.3;
  CHECK(v == want);
  gen_diff_ctx *dc = gen_diff_begin(g, 0, 0);
  gen_id de = gen_diff(dc, e);
  gen_diff_end(dc);
  /* the fixed point e = 0.5 sin e + x has de/dx = 1 / (1 - 0.5 cos e) */
  double dv = eval1(g, de, vals);
  CHECK(close(dv, 1.0 / (1.0 - 0.5 * cos(want)), 1e-12, 0));
  gen_graph *h = gen_graph_new(1);
  gen_id ce = gen_copy(h, g, e);
  CHECK(eval1(h, ce, vals) == v);
  subst_map m;
  for (int k = 0; k < TGE_NFAM * TGE_NIDX; k++) m.repl[k] = GEN_NONE;
  m.repl[0] = gen_const(g, 0.3);
  gen_subst_ctx *sc = gen_subst_begin(g, subst_fn, &m);
  gen_id se = gen_subst(sc, e);
  gen_subst_end(sc);
  CHECK(gen_is_const(g, se, want));
  gen_opcount oc;
  gen_count(g, &e, 1, &oc);
  CHECK(oc.by_op[GEN_SIN] == (uint32_t)depth);
  FILE *f = fopen("/dev/null", "w");
  const char *fam[] = {"q"};
  gen_emit_out out = {.array = "r", .roots = &de, .n = 1, .skip_zero = 0};
  CHECK(f && gen_emit_function(f, g, "void deep(const double *q, double *r)", fam, 1, &out, 1) == 0);
  if (f) fclose(f);
  check_graph(g, "deep");
  gen_graph_free(g);
  gen_graph_free(h);
}

int main(int argc, char **argv)
{
  static const struct {
    const char *name;
    void (*fn)(void);
  } cases[] = {
    {"hashcons", test_hashcons}, {"fold", test_fold},   {"diff", test_diff},
    {"naive", test_naive},       {"subst", test_subst}, {"copy", test_copy},
    {"check", test_check},       {"dump", test_dump_count}, {"deep", test_deep},
  };
  int ncases = (int)(sizeof cases / sizeof cases[0]), ran = 0;
  for (int k = 0; k < ncases; k++)
    if (argc < 2 || strcmp(argv[1], cases[k].name) == 0) {
      cases[k].fn();
      ran++;
    }
  if (!ran) {
    fprintf(stderr, "usage: %s [case]\n", argv[0]);
    return 2;
  }
  if (failures) fprintf(stderr, "%d failure(s)\n", failures);
  return failures ? 1 : 0;
}
