/* gm_model.c — reads and validates one model file (YAML, libyaml document API).
 *
 * Flow: libyaml builds the node tree; parse_model() walks it against the
 * schema (docs/model-format.md), stages the bodies (expanding the `legs`
 * section into r_ and l_ copies), resolves parents, sorts parents before
 * children, then reads contacts, muscles, contact law, trajectories and
 * controller, resolving names against the finished body list.
 *
 * Every problem stops the load with one message "FILE:LINE: FIELD: what"
 * (the first one found); nothing here aborts or exits.
 */
#include "gm_model.h"
#include "gu_util.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h> /* strcasecmp: names that differ only in case */
#include <sys/stat.h>
#include <yaml.h>

#define GM_PI 3.14159265358979323846
#define PATHN 192 /* field paths in messages, e.g. "legs.bodies[2].joint.pos" */

/* ---- reader state ------------------------------------------------------- */

typedef struct stage {  /* a body before parents are resolved and sorted */
  gm_body b;
  char parent[GM_NAME_MAX];
  int parent_line;
  int name_line, joint_line, pos_line; /* pos_line: the joint's pos */
  char path[PATHN];
  int pidx, done;
} stage;

typedef struct rd {
  yaml_document_t doc;
  const char *buf;                       /* the file's text (explicit tags are read off it) */
  size_t len;
  size_t *line_off;                      /* byte offset of each line's start */
  size_t nline;
  const char *file;
  char *err;
  size_t errlen;
  int failed;
  gm_model *m;
  int nleg;                              /* bodies in the `legs` section */
  char legbody[GM_MAX_BODIES][GM_NAME_MAX];
  int nlegjoint;
  char legjoint[GM_MAX_BODIES][GM_NAME_MAX];
  int nst;
  stage st[GM_MAX_BODIES];
} rd;

#if defined(__GNUC__)
#define PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define PRINTF(a, b)
#endif

static int fail(rd *r, int line, const char *field, const char *fmt, ...) PRINTF(4, 5);
static int fail(rd *r, int line, const char *field, const char *fmt, ...) {
  if (r->failed) return -1;
  r->failed = 1;
  if (!r->err || r->errlen == 0) return -1;
  int n = snprintf(r->err, r->errlen, "%s:%d: %s: ", r->file, line, field);
  if (n >= 0 && (size_t)n < r->errlen) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->err + n, r->errlen - (size_t)n, fmt, ap);
    va_end(ap);
  }
  return -1;
}

static void pathf(char *out, const char *fmt, ...) PRINTF(2, 3);
static void pathf(char *out, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(out, PATHN, fmt, ap);
  va_end(ap);
}

/* ---- node helpers ------------------------------------------------------- */

static yaml_node_t *node(rd *r, int id) { return yaml_document_get_node(&r->doc, id); }
static int line_of(const yaml_node_t *n) { return (int)n->start_mark.line + 1; }
static int is_map(const yaml_node_t *n) { return n && n->type == YAML_MAPPING_NODE; }
static int is_seq(const yaml_node_t *n) { return n && n->type == YAML_SEQUENCE_NODE; }
static int is_scalar(const yaml_node_t *n) { return n && n->type == YAML_SCALAR_NODE; }
static const char *sval(const yaml_node_t *n) { return (const char *)n->data.scalar.value; }
static int seq_len(const yaml_node_t *n) {
  return (int)(n->data.sequence.items.top - n->data.sequence.items.start);
}
static yaml_node_t *seq_at(rd *r, const yaml_node_t *n, int i) {
  return node(r, n->data.sequence.items.start[i]);
}
static int map_len(const yaml_node_t *n) {
  return (int)(n->data.mapping.pairs.top - n->data.mapping.pairs.start);
}
static int is_null(const yaml_node_t *n) {
  if (!is_scalar(n) || n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE) return 0;
  const char *s = sval(n);
  return s[0] == 0 || strcmp(s, "~") == 0 || strcmp(s, "null") == 0;
}

static const char *kind(const yaml_node_t *n) {
  if (is_map(n)) return "mapping";
  if (is_seq(n)) return "list";
  if (is_null(n)) return "empty value";
  return "scalar";
}

/* A scalar made printable and short for a message. */
static const char *clip(const yaml_node_t *n, char out[48]) {
  size_t len = n->data.scalar.length, j = 0;
  const unsigned char *s = n->data.scalar.value;
  for (size_t i = 0; i < len && j < 40; i++)
    out[j++] = (s[i] >= 0x20 && s[i] < 0x7f) ? (char)s[i] : '?';
  if (len > 40) { out[j++] = '.'; out[j++] = '.'; out[j++] = '.'; }
  out[j] = 0;
  return out;
}

/* Edit distance with adjacent transpositions (optimal string alignment), for
 * "did you mean"; short strings only. */
static int edit_distance(const char *a, const char *b) {
  size_t la = strlen(a), lb = strlen(b);
  if (la > 40 || lb > 40) return 99;
  int d[41][41];
  for (size_t i = 0; i <= la; i++) d[i][0] = (int)i;
  for (size_t j = 0; j <= lb; j++) d[0][j] = (int)j;
  for (size_t i = 1; i <= la; i++)
    for (size_t j = 1; j <= lb; j++) {
      int best = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
      if (d[i - 1][j] + 1 < best) best = d[i - 1][j] + 1;
      if (d[i][j - 1] + 1 < best) best = d[i][j - 1] + 1;
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] && d[i - 2][j - 2] + 1 < best)
        best = d[i - 2][j - 2] + 1;
      d[i][j] = best;
    }
  return d[la][lb];
}

/* " (did you mean 'x'?)" for the closest candidate, or "". */
static void suggest(const char *got, const char *const *cand, int n, char out[96]) {
  int best = 99, bi = -1;
  for (int i = 0; i < n; i++) {
    int d = edit_distance(got, cand[i]);
    if (d < best) { best = d; bi = i; }
  }
  size_t lg = strlen(got);
  int limit = lg <= 3 ? 1 : lg <= 6 ? 2 : 3;
  out[0] = 0;
  if (bi >= 0 && best <= limit) snprintf(out, 96, " (did you mean '%s'?)", cand[bi]);
}

/* Value of `key` in a mapping, or NULL. */
static yaml_node_t *get(rd *r, const yaml_node_t *map, const char *key) {
  for (yaml_node_pair_t *p = map->data.mapping.pairs.start; p < map->data.mapping.pairs.top; p++) {
    yaml_node_t *k = node(r, p->key);
    if (is_scalar(k) && strlen(sval(k)) == k->data.scalar.length && strcmp(sval(k), key) == 0)
      return node(r, p->value);
  }
  return NULL;
}

/* Every key of `map` must be a plain name, appear once, and be in `keys`.
 * A key that is in `other` (known elsewhere) gets "not used by `what`". */
static int check_keys(rd *r, const yaml_node_t *map, const char *path, const char *const *keys,
                      int nkeys, const char *const *other, int nother, const char *what) {
  for (yaml_node_pair_t *p = map->data.mapping.pairs.start; p < map->data.mapping.pairs.top; p++) {
    yaml_node_t *k = node(r, p->key);
    char f[PATHN], c[48], sug[96];
    if (!is_scalar(k)) return fail(r, line_of(k), path, "a key must be a name, not a %s", kind(k));
    pathf(f, "%s%s%s", path, path[0] ? "." : "", clip(k, c));
    int known = 0;
    if (strlen(sval(k)) == k->data.scalar.length)
      for (int i = 0; i < nkeys && !known; i++) known = strcmp(sval(k), keys[i]) == 0;
    if (!known) {
      for (int i = 0; i < nother; i++)
        if (strcmp(sval(k), other[i]) == 0) return fail(r, line_of(k), f, "not used by %s", what);
      suggest(c, keys, nkeys, sug);
      return fail(r, line_of(k), f, "unknown key%s", sug);
    }
    for (yaml_node_pair_t *q = map->data.mapping.pairs.start; q < p; q++) {
      yaml_node_t *kq = node(r, q->key);
      if (is_scalar(kq) && strcmp(sval(kq), sval(k)) == 0)
        return fail(r, line_of(k), f, "duplicate key (first on line %d)", line_of(kq));
    }
  }
  return 0;
}

static yaml_node_t *need(rd *r, const yaml_node_t *map, const char *path, const char *key) {
  yaml_node_t *v = get(r, map, key);
  char f[PATHN];
  pathf(f, "%s%s%s", path, path[0] ? "." : "", key);
  if (!v || is_null(v)) {
    fail(r, v ? line_of(v) : line_of(map), f, "missing required value");
    return NULL;
  }
  return v;
}

static yaml_node_t *need_map(rd *r, const yaml_node_t *map, const char *path, const char *key) {
  yaml_node_t *v = need(r, map, path, key);
  if (v && !is_map(v)) {
    char f[PATHN];
    pathf(f, "%s%s%s", path, path[0] ? "." : "", key);
    fail(r, line_of(v), f, "expected a mapping (key: value lines), got a %s", kind(v));
    return NULL;
  }
  return v;
}

static yaml_node_t *need_seq(rd *r, const yaml_node_t *map, const char *path, const char *key) {
  yaml_node_t *v = need(r, map, path, key);
  if (v && !is_seq(v)) {
    char f[PATHN];
    pathf(f, "%s%s%s", path, path[0] ? "." : "", key);
    fail(r, line_of(v), f, "expected a list, got a %s", kind(v));
    return NULL;
  }
  return v;
}

/* ---- values ------------------------------------------------------------- */

typedef struct gm_range { double lo, hi; char lo_open, hi_open; } gm_range;
#define R_ANY {-INFINITY, INFINITY, 0, 0}
#define R_POS {0.0, INFINITY, 1, 0}
#define R_NONNEG {0.0, INFINITY, 0, 0}
/* physical magnitudes no walker model can mean (a unit typo, not a model):
   refused here with the line, not met as a stepper failure later */
#define R_MASS {0.0, 1.0e4, 1, 0}    /* kg */
#define R_IZZ {0.0, 1.0e4, 1, 0}     /* kg m^2 */
#define R_LENGTH {0.0, 100.0, 1, 0}  /* m */
#define R_GRAVITY {0.0, 100.0, 1, 0} /* m/s^2 */
#define R_PERIOD {0.01, 1000.0, 0, 0} /* s, a trajectory's period */
#define R_POSITION {-100.0, 100.0, 0, 0} /* m, a point in a body's frame or the floor */
#define R_ARM {-100.0, 100.0, 0, 0}  /* cm, a muscle's moment arm */

/* v in the fewest digits that read back as v (9.88, not 9.8800000000000008;
 * 10000.000000000002 where 15 digits would say 10000). */
static const char *exact(char *b, size_t n, double v) {
  for (int p = 15; p <= 17; p++) {
    snprintf(b, n, "%.*g", p, v);
    if (strtod(b, NULL) == v) break;
  }
  return b;
}

static int check_range(rd *r, int line, const char *f, double v, gm_range g) {
  int ok = (g.lo_open ? v > g.lo : v >= g.lo) && (g.hi_open ? v < g.hi : v <= g.hi);
  if (ok) return 0;
  char vb[32];
  if (isinf(g.hi))
    return fail(r, line, f, "must be %s %g (got %s)", g.lo_open ? ">" : ">=", g.lo,
                exact(vb, sizeof vb, v));
  if (isinf(g.lo))
    return fail(r, line, f, "must be %s %g (got %s)", g.hi_open ? "<" : "<=", g.hi,
                exact(vb, sizeof vb, v));
  return fail(r, line, f, "must be in %c%g, %g%c (got %s)", g.lo_open ? '(' : '[', g.lo, g.hi,
              g.hi_open ? ')' : ']', exact(vb, sizeof vb, v));
}

/* 1 when the node's text starts with an explicit tag (`!!str 1`, `!x 1`, after
 * an anchor `&a`): libyaml gives `!!str 1` the tag of a plain scalar, so the
 * tag is read off the file's text at the node's start. */
static int has_tag(const rd *r, const yaml_node_t *n) {
  /* the mark counts characters, not bytes: its line's start, then `column`
     UTF-8 characters along it */
  if (!r->buf || !r->line_off || n->start_mark.line >= r->nline) return 0;
  size_t i = r->line_off[n->start_mark.line];
  for (size_t c = 0; c < n->start_mark.column && i < r->len; c++)
    do i++; while (i < r->len && ((unsigned char)r->buf[i] & 0xC0) == 0x80);
  if (i >= r->len) return 0;
  if (r->buf[i] == '&') { /* an anchor first: its name, then blanks */
    while (i < r->len && r->buf[i] != ' ' && r->buf[i] != '\t' && r->buf[i] != '\n') i++;
    while (i < r->len && (r->buf[i] == ' ' || r->buf[i] == '\t')) i++;
  }
  return i < r->len && r->buf[i] == '!';
}

static int as_num(rd *r, const yaml_node_t *n, const char *f, double *out) {
  char c[48];
  if (is_null(n)) return fail(r, line_of(n), f, "missing required value");
  if (!is_scalar(n)) return fail(r, line_of(n), f, "expected a number, got a %s", kind(n));
  if (n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
    return fail(r, line_of(n), f, "expected a number, got a quoted string");
  if (has_tag(r, n))
    return fail(r, line_of(n), f, "expected a number, got a tagged value ('!...'): write the "
                "number alone");
  const char *s = sval(n);
  size_t len = n->data.scalar.length;
  int ok = len > 0 && len < 64 && strlen(s) == len;
  for (size_t i = 0; ok && i < len; i++) ok = strchr("0123456789+-.eE", s[i]) != NULL;
  char *end = NULL;
  errno = 0;
  double v = ok ? strtod(s, &end) : 0.0;
  if (!ok || end != s + len) return fail(r, line_of(n), f, "'%s' is not a number", clip(n, c));
  if (!isfinite(v)) return fail(r, line_of(n), f, "'%s' is not a finite number", clip(n, c));
  if (errno == ERANGE && fabs(v) < DBL_MIN) /* it would be read as 0 or a denormal */
    return fail(r, line_of(n), f, "'%s' is below the smallest normal double (%g): 0 or a "
                "number above it", clip(n, c), DBL_MIN);
  *out = v;
  return 0;
}

static int as_bool(rd *r, const yaml_node_t *n, const char *f, int *out) {
  char c[48];
  if (is_null(n)) return 0; /* an optional flag written empty (~): its default, *out as it is */
  if (is_scalar(n) && has_tag(r, n))
    return fail(r, line_of(n), f, "expected true or false, got a tagged value ('!...')");
  if (is_scalar(n) && n->data.scalar.style == YAML_PLAIN_SCALAR_STYLE) {
    if (strcmp(sval(n), "true") == 0) { *out = 1; return 0; }
    if (strcmp(sval(n), "false") == 0) { *out = 0; return 0; }
  }
  if (!is_scalar(n)) return fail(r, line_of(n), f, "expected true or false, got a %s", kind(n));
  return fail(r, line_of(n), f, "expected true or false, got '%s'", clip(n, c));
}

/* A C identifier of at most `maxlen` characters. */
static int as_name(rd *r, const yaml_node_t *n, const char *f, size_t maxlen, char *out) {
  char c[48];
  if (is_null(n)) return fail(r, line_of(n), f, "missing required value");
  if (!is_scalar(n)) return fail(r, line_of(n), f, "expected a name, got a %s", kind(n));
  const char *s = sval(n);
  size_t len = n->data.scalar.length;
  int ok = len > 0 && strlen(s) == len && !(s[0] >= '0' && s[0] <= '9');
  for (size_t i = 0; ok && i < len; i++)
    ok = (s[i] >= 'a' && s[i] <= 'z') || (s[i] >= 'A' && s[i] <= 'Z') ||
         (s[i] >= '0' && s[i] <= '9') || s[i] == '_';
  if (!ok)
    return fail(r, line_of(n), f, "'%s' is not a name (letters, digits, _; not starting with a digit)",
                clip(n, c));
  if (len > maxlen) return fail(r, line_of(n), f, "'%s' is longer than %zu characters", clip(n, c), maxlen);
  memcpy(out, s, len + 1);
  return 0;
}

static int key_num(rd *r, const yaml_node_t *map, const char *path, const char *key, double *out,
                   gm_range g) {
  yaml_node_t *v = need(r, map, path, key);
  char f[PATHN];
  pathf(f, "%s.%s", path, key);
  if (!v || as_num(r, v, f, out)) return -1;
  return check_range(r, line_of(v), f, *out, g);
}

static int key_vec2(rd *r, const yaml_node_t *map, const char *path, const char *key, double out[2]) {
  yaml_node_t *v = need(r, map, path, key);
  char f[PATHN], fi[PATHN];
  pathf(f, "%s.%s", path, key);
  if (!v) return -1;
  if (!is_seq(v) || seq_len(v) != 2)
    return fail(r, line_of(v), f, "expected a list of two numbers [x, y] in metres");
  for (int i = 0; i < 2; i++) {
    pathf(fi, "%s[%d]", f, i);
    if (as_num(r, seq_at(r, v, i), fi, &out[i]) ||
        check_range(r, line_of(seq_at(r, v, i)), fi, out[i], (gm_range)R_POSITION))
      return -1;
  }
  return 0;
}

/* A point of a body (its COM, a contact point, a child's joint) lies within
 * GM_REACH x the body's length of the body's frame origin.  The ranges let a
 * slip of a decimal place through (a 0.44 m thigh's COM at 1.9 m); this
 * catches it.  Every shipped and test model keeps its points within 1 x. */
#define GM_REACH 2.0
static int check_reach(rd *r, int line, const char *field, const char *what, const double p[2],
                       const gm_body *b) {
  const double d = hypot(p[0], p[1]);
  if (d <= GM_REACH * b->length) return 0;
  return fail(r, line, field, "%s [%.6g, %.6g] lies %.4g m from the frame origin of body '%s', "
              "more than %g x its length (%.6g m): a point of a body lies on it (a slip of a "
              "decimal place, or centimetres for metres?)", what, p[0], p[1], d, b->name, GM_REACH,
              b->length);
}

/* ---- table-driven scalar sections --------------------------------------- */

typedef struct gm_field {
  const char *key;
  size_t off;       /* offsetof(gm_model, ...) of a double, or of an int flag */
  int is_bool;
  int required;     /* 0: optional, takes `def` when absent */
  double def;
  gm_range range;
} gm_field;

#define NF(a) ((int)(sizeof(a) / sizeof((a)[0])))

static const gm_field SIM_FIELDS[] = {
  {"t_end", offsetof(gm_model, sim.t_end), 0, 1, 0, R_POS},
  {"rtol", offsetof(gm_model, sim.rtol), 0, 1, 0, {0.0, 1.0, 1, 1}},
  {"atol", offsetof(gm_model, sim.atol), 0, 1, 0, R_POS},
  {"out_rate", offsetof(gm_model, sim.out_rate), 0, 1, 0, R_POS},
  {"gravity", offsetof(gm_model, sim.gravity), 0, 1, 0, R_GRAVITY},
  {"settle", offsetof(gm_model, sim.settle), 0, 0, 0.0, R_NONNEG},
};

static const gm_field LAW_FIELDS[] = {
  {"k", offsetof(gm_model, contact.k), 0, 1, 0, R_POS},
  {"e", offsetof(gm_model, contact.e), 0, 1, 0, R_POS},
  {"cmax", offsetof(gm_model, contact.cmax), 0, 1, 0, R_NONNEG},
  {"dmax", offsetof(gm_model, contact.dmax), 0, 1, 0, R_POS},
  {"mu", offsetof(gm_model, contact.mu), 0, 1, 0, R_NONNEG},
  {"v_slip", offsetof(gm_model, contact.v_slip), 0, 1, 0, R_POS},
  {"floor_y", offsetof(gm_model, contact.floor_y), 0, 1, 0, R_POSITION},
};

static const gm_field TRAJ_FIELDS[] = {
  {"period", offsetof(gm_model, sim.period), 0, 1, 0, R_PERIOD},
  {"left_phase", offsetof(gm_model, sim.left_phase), 0, 0, 0.5, {0.0, 1.0, 0, 1}},
};

/* controller.balance; the runtime adds its keys here (and in gm_controller). */
static const gm_field BAL_FIELDS[] = {
  {"enabled", offsetof(gm_model, ctrl.enabled), 1, 1, 0, R_ANY},
  {"v_des", offsetof(gm_model, ctrl.v_des), 0, 1, 0, R_ANY},
  {"kp_pitch", offsetof(gm_model, ctrl.kp_pitch), 0, 1, 0, R_ANY},
  {"ki_pitch", offsetof(gm_model, ctrl.ki_pitch), 0, 1, 0, R_ANY},
  {"kp_vel", offsetof(gm_model, ctrl.kp_vel), 0, 1, 0, R_ANY},
  {"ki_vel", offsetof(gm_model, ctrl.ki_vel), 0, 1, 0, R_ANY},
  {"theta1_nom", offsetof(gm_model, ctrl.theta1_nom), 0, 1, 0, {-GM_PI, GM_PI, 0, 0}},
  /* runtime keys, optional (docs/model-format.md, docs/model-notes.md) */
  {"pitch_sign", offsetof(gm_model, ctrl.pitch_sign), 0, 0, 1.0, R_ANY}, /* 1 or -1: below */
  {"tofs_tau", offsetof(gm_model, ctrl.tofs_tau), 0, 0, 0.05, R_POS},
  {"tofs_max", offsetof(gm_model, ctrl.tofs_max), 0, 0, 0.5, R_POS},
  {"hip_absolute", offsetof(gm_model, ctrl.hip_absolute), 1, 0, 0, R_ANY},
  {"trunk_servo", offsetof(gm_model, ctrl.trunk_servo), 1, 0, 0, R_ANY},
  {"kp_trunk", offsetof(gm_model, ctrl.kp_trunk), 0, 0, 0, R_NONNEG},
  {"kd_trunk", offsetof(gm_model, ctrl.kd_trunk), 0, 0, 0, R_NONNEG},
  {"pitch_des", offsetof(gm_model, ctrl.pitch_des), 0, 0, 0, {-0.5, 0.5, 0, 0}},
  {"c_v", offsetof(gm_model, ctrl.c_v), 0, 0, 0, R_ANY},
  {"c_d", offsetof(gm_model, ctrl.c_d), 0, 0, 0, R_ANY},
  {"d_nom", offsetof(gm_model, ctrl.d_nom), 0, 0, 0, R_ANY},
  {"k_lean", offsetof(gm_model, ctrl.k_lean), 0, 0, 0, R_ANY},
  {"lean_max", offsetof(gm_model, ctrl.lean_max), 0, 0, 0.3, R_POS},
  {"k_clock", offsetof(gm_model, ctrl.k_clock), 0, 0, 0, R_ANY},
  {"rate_max", offsetof(gm_model, ctrl.rate_max), 0, 0, 0.25, {0.0, 0.3, 1, 0}},
  {"blend", offsetof(gm_model, ctrl.blend), 0, 0, 0, {0.0, 0.25, 0, 0}},
  {"stance_end", offsetof(gm_model, ctrl.stance_end), 0, 0, 0.5, {0.5, 0.75, 0, 0}},
  {"swing_tau_max", offsetof(gm_model, ctrl.swing_tau_max), 0, 0, 0, R_NONNEG},
  {"gain_scale", offsetof(gm_model, ctrl.gain_scale), 0, 0, 1.0, R_POS},
  {"contact_switch", offsetof(gm_model, ctrl.contact_switch), 1, 0, 0, R_ANY},
  {"phase_hs", offsetof(gm_model, ctrl.phase_hs), 0, 0, 0, {0.0, 0.5, 0, 0}},
  {"resync_rate", offsetof(gm_model, ctrl.resync_rate), 0, 0, 0.2, {0.0, 0.3, 1, 0}},
  {"handover", offsetof(gm_model, ctrl.handover), 0, 0, 0, {0.0, 0.3, 0, 0}},
  {"min_swing", offsetof(gm_model, ctrl.min_swing), 0, 0, 0.25, {0.0, 0.5, 1, 0}},
  {"kp_stance_hip", offsetof(gm_model, ctrl.kp_stance[0]), 0, 0, 0, R_NONNEG},
  {"kp_stance_knee", offsetof(gm_model, ctrl.kp_stance[1]), 0, 0, 0, R_NONNEG},
  {"kp_stance_ankle", offsetof(gm_model, ctrl.kp_stance[2]), 0, 0, 0, R_NONNEG},
  {"kd_stance_hip", offsetof(gm_model, ctrl.kd_stance[0]), 0, 0, 0, R_NONNEG},
  {"kd_stance_knee", offsetof(gm_model, ctrl.kd_stance[1]), 0, 0, 0, R_NONNEG},
  {"kd_stance_ankle", offsetof(gm_model, ctrl.kd_stance[2]), 0, 0, 0, R_NONNEG},
};

static int read_fields(rd *r, const yaml_node_t *map, const char *path, const gm_field *fl, int nf,
                       const char *const *extra, int nextra) {
  const char *keys[40];
  int nk = 0;
  for (int i = 0; i < nf && nk < 40; i++) keys[nk++] = fl[i].key;
  for (int i = 0; i < nextra && nk < 40; i++) keys[nk++] = extra[i];
  if (check_keys(r, map, path, keys, nk, NULL, 0, NULL)) return -1;
  for (int i = 0; i < nf; i++) {
    char f[PATHN];
    pathf(f, "%s.%s", path, fl[i].key);
    yaml_node_t *v = get(r, map, fl[i].key);
    char *dst = (char *)r->m + fl[i].off;
    if ((!v || is_null(v)) && !fl[i].required) { /* absent or written empty (~): the default */
      if (fl[i].is_bool) *(int *)(void *)dst = (int)fl[i].def;
      else *(double *)(void *)dst = fl[i].def;
      continue;
    }
    if (!v || is_null(v)) return fail(r, v ? line_of(v) : line_of(map), f, "missing required value");
    if (fl[i].is_bool) {
      int b;
      if (as_bool(r, v, f, &b)) return -1;
      *(int *)(void *)dst = b;
    } else {
      double x;
      if (as_num(r, v, f, &x) || check_range(r, line_of(v), f, x, fl[i].range)) return -1;
      *(double *)(void *)dst = x;
    }
  }
  return 0;
}

/* ---- bodies and joints -------------------------------------------------- */

static const char *const JOINT_TYPES[] = {"root", "driven", "passive", "weld", "pin", "fixed"};
static const char *const JOINT_ALL_KEYS[] = {"name", "type", "pos", "k", "c", "rest",
                                             "angle", "reaction", "driven"};

static int is_leg_body(const rd *r, const char *name) {
  for (int i = 0; i < r->nleg; i++)
    if (strcmp(r->legbody[i], name) == 0) return 1;
  return 0;
}
static int is_leg_joint(const rd *r, const char *name) {
  for (int i = 0; i < r->nlegjoint; i++)
    if (strcmp(r->legjoint[i], name) == 0) return 1;
  return 0;
}

/* Name `s` as written inside the legs section (prefix != "") resolved to the
 * expanded name: a leg body/joint gets the side's prefix. */
static size_t name_limit(const char *prefix) { return GM_NAME_MAX - 1 - strlen(prefix); }

static void resolve(const char *prefix, int leg_name, const char *s, char out[GM_NAME_MAX]) {
  if (prefix[0] && leg_name) snprintf(out, GM_NAME_MAX, "%s%.*s", prefix, (int)name_limit(prefix), s);
  else snprintf(out, GM_NAME_MAX, "%s", s);
}

/* A name defined inside the legs section with a side prefix (r_foot): the
 * reader adds each leg's own, so it would become r_r_foot and l_r_foot. */
static int side_named(rd *r, const yaml_node_t *n, const char *f, const char *prefix, const char *nm) {
  if (!prefix[0] || !((nm[0] == 'r' || nm[0] == 'l') && nm[1] == '_')) return 0;
  return fail(r, line_of(n), f,
              "'%s' inside legs: the reader gives each leg its side prefix (r_, l_); write '%s'",
              nm, nm + 2);
}

/* Inside the legs section, name nm (not one of the leg's own names) that is
 * another leg's name written with its side prefix: r_thigh, l_hip.  The
 * leg's own bodies and joints are named without the prefix. */
static int other_leg_name(const rd *r, const char *prefix, const char *nm, int joint) {
  if (!prefix[0] || strlen(nm) < 3 || nm[1] != '_' || (nm[0] != 'r' && nm[0] != 'l')) return 0;
  return joint ? is_leg_joint(r, nm + 2) : is_leg_body(r, nm + 2);
}

static int parse_joint(rd *r, const yaml_node_t *jn, const char *path, const char *prefix, stage *s) {
  gm_body *b = &s->b;
  char f[PATHN], c[48], sug[96], nm[GM_NAME_MAX];
  if (!is_map(jn)) return fail(r, line_of(jn), path, "expected a mapping (name, type, pos ...), got a %s", kind(jn));
  yaml_node_t *tn = need(r, jn, path, "type");
  if (!tn) return -1;
  pathf(f, "%s.type", path);
  int t = -1;
  if (is_scalar(tn))
    for (int i = 0; i < NF(JOINT_TYPES); i++)
      if (strcmp(sval(tn), JOINT_TYPES[i]) == 0) t = i;
  if (t < 0) {
    if (!is_scalar(tn)) return fail(r, line_of(tn), f, "expected a joint type, got a %s", kind(tn));
    suggest(clip(tn, c), JOINT_TYPES, NF(JOINT_TYPES), sug);
    return fail(r, line_of(tn), f, "unknown joint type '%s' (root, driven, passive, weld, pin or fixed)%s",
                c, sug);
  }
  b->joint = (gm_joint_type)(t == 0 ? GM_JOINT_ROOT : t == 1 ? GM_JOINT_DRIVEN : t == 2 ? GM_JOINT_PASSIVE
                             : t == 3 ? GM_JOINT_WELD : t == 4 ? GM_JOINT_PIN : GM_JOINT_FIXED);
  static const char *const K_ROOT[] = {"name", "type"};
  static const char *const K_DRIVEN[] = {"name", "type", "pos"};
  static const char *const K_PASSIVE[] = {"name", "type", "pos", "k", "c", "rest"};
  static const char *const K_WELD[] = {"name", "type", "pos", "angle", "reaction"};
  static const char *const K_PIN[] = {"name", "type", "pos", "driven"};
  static const char *const K_FIXED[] = {"name", "type", "pos", "angle"};
  const char *const *keys[] = {K_ROOT, K_DRIVEN, K_PASSIVE, K_WELD, K_PIN, K_FIXED};
  const int nkeys[] = {NF(K_ROOT), NF(K_DRIVEN), NF(K_PASSIVE), NF(K_WELD), NF(K_PIN), NF(K_FIXED)};
  char what[48];
  snprintf(what, sizeof what, "a %s joint", JOINT_TYPES[t]);
  if (check_keys(r, jn, path, keys[t], nkeys[t], JOINT_ALL_KEYS, NF(JOINT_ALL_KEYS), what)) return -1;

  yaml_node_t *nn = need(r, jn, path, "name");
  pathf(f, "%s.name", path);
  if (!nn || as_name(r, nn, f, name_limit(prefix), nm) || side_named(r, nn, f, prefix, nm)) return -1;
  resolve(prefix, 1, nm, b->joint_name);
  s->joint_line = line_of(nn);

  if (b->joint != GM_JOINT_ROOT && key_vec2(r, jn, path, "pos", b->joint_pos)) return -1;
  const yaml_node_t *posn = get(r, jn, "pos");
  s->pos_line = posn ? line_of(posn) : s->joint_line;
  switch (b->joint) {
  case GM_JOINT_DRIVEN: b->actuated = 1; break;
  case GM_JOINT_PASSIVE:
    if (key_num(r, jn, path, "k", &b->spring_k, (gm_range)R_NONNEG) ||
        key_num(r, jn, path, "c", &b->spring_c, (gm_range)R_NONNEG) ||
        key_num(r, jn, path, "rest", &b->spring_rest, (gm_range){-GM_PI, GM_PI, 0, 0}))
      return -1;
    break;
  case GM_JOINT_WELD: {
    if (key_num(r, jn, path, "angle", &b->weld_angle, (gm_range){-GM_PI, GM_PI, 0, 0})) return -1;
    yaml_node_t *rv = get(r, jn, "reaction");
    pathf(f, "%s.reaction", path);
    if (rv && as_bool(r, rv, f, &b->weld_reaction)) return -1;
    break;
  }
  case GM_JOINT_FIXED:
    if (key_num(r, jn, path, "angle", &b->weld_angle, (gm_range){-GM_PI, GM_PI, 0, 0})) return -1;
    break;
  case GM_JOINT_PIN: {
    yaml_node_t *dv = get(r, jn, "driven");
    pathf(f, "%s.driven", path);
    if (dv && as_bool(r, dv, f, &b->actuated)) return -1;
    break;
  }
  case GM_JOINT_ROOT: break;
  }
  return 0;
}

static int is_root_type(gm_joint_type t) {
  return t == GM_JOINT_ROOT || t == GM_JOINT_PIN || t == GM_JOINT_FIXED;
}

static int parse_body(rd *r, const yaml_node_t *n, const char *path, const char *prefix, int side) {
  static const char *const KEYS[] = {"name", "parent", "mass", "izz", "length", "com", "joint"};
  char f[PATHN], nm[GM_NAME_MAX];
  if (r->nst >= GM_MAX_BODIES)
    return fail(r, line_of(n), path, "too many bodies: at most %d (GM_MAX_BODIES), counting both legs",
                GM_MAX_BODIES);
  stage *s = &r->st[r->nst];
  memset(s, 0, sizeof *s);
  gm_body *b = &s->b;
  if (!is_map(n)) return fail(r, line_of(n), path, "expected a mapping (name, mass, ...), got a %s", kind(n));
  if (check_keys(r, n, path, KEYS, NF(KEYS), NULL, 0, NULL)) return -1;
  yaml_node_t *nn = need(r, n, path, "name");
  pathf(f, "%s.name", path);
  if (!nn || as_name(r, nn, f, name_limit(prefix), nm) || side_named(r, nn, f, prefix, nm)) return -1;
  resolve(prefix, 1, nm, b->name);
  s->name_line = line_of(nn);
  b->line = line_of(n);
  b->side = side;
  pathf(s->path, "%s", path);
  if (key_num(r, n, path, "mass", &b->mass, (gm_range)R_MASS) ||
      key_num(r, n, path, "izz", &b->izz, (gm_range)R_IZZ) ||
      key_num(r, n, path, "length", &b->length, (gm_range)R_LENGTH) ||
      key_vec2(r, n, path, "com", b->com))
    return -1;
  pathf(f, "%s.com", path);
  if (check_reach(r, line_of(get(r, n, "com")), f, "the centre of mass", b->com, b)) return -1;
  yaml_node_t *jn = need(r, n, path, "joint");
  pathf(f, "%s.joint", path);
  if (!jn || parse_joint(r, jn, f, prefix, s)) return -1;
  yaml_node_t *pn = get(r, n, "parent");
  if (is_root_type(b->joint) && prefix[0]) {
    pathf(f, "%s.joint.type", path);
    return fail(r, line_of(jn), f, "a leg body cannot be the root (joint type %s)",
                gm_joint_type_name(b->joint));
  }
  pathf(f, "%s.parent", path);
  if (is_root_type(b->joint)) {
    if (pn) return fail(r, line_of(pn), f, "a body with a %s joint has no parent", gm_joint_type_name(b->joint));
    b->parent = -1;
    s->pidx = -1;
  } else {
    if (!pn || is_null(pn)) return fail(r, pn ? line_of(pn) : line_of(n), f, "missing required value");
    if (as_name(r, pn, f, GM_NAME_MAX - 1, nm)) return -1;
    if (other_leg_name(r, prefix, nm, 0))
      return fail(r, line_of(pn), f, "'%s' inside legs is a leg body with its side: write '%s' "
                  "(this leg's own)", nm, nm + 2);
    resolve(prefix, is_leg_body(r, nm), nm, s->parent);
    s->parent_line = line_of(pn);
  }
  r->nst++;
  return 0;
}

/* Names of the leg's bodies and joints, needed to resolve names in `legs`. */
static int prescan_legs(rd *r, const yaml_node_t *legs) {
  yaml_node_t *lb = get(r, legs, "bodies");
  if (!is_seq(lb)) return 0; /* reported when the section is parsed */
  for (int i = 0; i < seq_len(lb) && i < GM_MAX_BODIES; i++) {
    yaml_node_t *b = seq_at(r, lb, i);
    if (!is_map(b)) continue;
    yaml_node_t *nn = get(r, b, "name");
    if (is_scalar(nn) && nn->data.scalar.length < GM_NAME_MAX && strlen(sval(nn)) == nn->data.scalar.length)
      memcpy(r->legbody[r->nleg++], sval(nn), nn->data.scalar.length + 1);
    yaml_node_t *jn = get(r, b, "joint");
    yaml_node_t *jnn = is_map(jn) ? get(r, jn, "name") : NULL;
    if (is_scalar(jnn) && jnn->data.scalar.length < GM_NAME_MAX &&
        strlen(sval(jnn)) == jnn->data.scalar.length)
      memcpy(r->legjoint[r->nlegjoint++], sval(jnn), jnn->data.scalar.length + 1);
  }
  return 0;
}

static int parse_body_list(rd *r, const yaml_node_t *seq, const char *path, const char *prefix, int side) {
  char f[PATHN];
  for (int i = 0; i < seq_len(seq); i++) {
    pathf(f, "%s[%d]", path, i);
    if (parse_body(r, seq_at(r, seq, i), f, prefix, side)) return -1;
  }
  return 0;
}

static int find_stage(const rd *r, const char *name) {
  for (int i = 0; i < r->nst; i++)
    if (strcmp(r->st[i].b.name, name) == 0) return i;
  return -1;
}

/* Duplicate names, parents, one root, topological order into m->bodies. */
static int finish_bodies(rd *r, const yaml_node_t *bodies_node) {
  char f[PATHN], sug[96];
  for (int i = 0; i < r->nst; i++)
    for (int j = 0; j < i; j++) {
      if (strcmp(r->st[i].b.name, r->st[j].b.name) == 0) {
        pathf(f, "%s.name", r->st[i].path);
        return fail(r, r->st[i].name_line, f, "duplicate body name '%s' (first on line %d)",
                    r->st[i].b.name, r->st[j].name_line);
      }
      if (strcmp(r->st[i].b.joint_name, r->st[j].b.joint_name) == 0) {
        pathf(f, "%s.joint.name", r->st[i].path);
        return fail(r, r->st[i].joint_line, f, "duplicate joint name '%s' (first on line %d)",
                    r->st[i].b.joint_name, r->st[j].joint_line);
      }
      if (!strcasecmp(r->st[i].b.joint_name, r->st[j].b.joint_name)) {
        pathf(f, "%s.joint.name", r->st[i].path);
        return fail(r, r->st[i].joint_line, f, "joint name '%s' differs from '%s' (line %d) only "
                    "in case: the generated code names coordinates in upper case",
                    r->st[i].b.joint_name, r->st[j].b.joint_name, r->st[j].joint_line);
      }
    }
  /* a free root's coordinates are x, y and pitch: no joint may take those names */
  for (int i = 0; i < r->nst; i++) {
    static const char *const coord[3] = {"x", "y", "pitch"};
    for (int c = 0; c < 3; c++)
      if (!is_root_type(r->st[i].b.joint) && !strcasecmp(r->st[i].b.joint_name, coord[c])) {
        pathf(f, "%s.joint.name", r->st[i].path);
        return fail(r, r->st[i].joint_line, f, "joint name '%s' is taken by the free root's "
                    "coordinates x, y, pitch", r->st[i].b.joint_name);
      }
  }
  int root = -1;
  for (int i = 0; i < r->nst; i++) {
    stage *s = &r->st[i];
    if (is_root_type(s->b.joint)) {
      if (root >= 0) {
        pathf(f, "%s.joint.type", s->path);
        return fail(r, s->joint_line, f, "a second root ('%s' is the root already); exactly one body has "
                    "joint type root, pin or fixed", r->st[root].b.name);
      }
      root = i;
      continue;
    }
    s->pidx = find_stage(r, s->parent);
    if (s->pidx < 0) {
      const char *cand[GM_MAX_BODIES];
      for (int k = 0; k < r->nst; k++) cand[k] = r->st[k].b.name;
      suggest(s->parent, cand, r->nst, sug);
      pathf(f, "%s.parent", s->path);
      return fail(r, s->parent_line, f, "unknown parent '%s'%s", s->parent, sug);
    }
    pathf(f, "%s.joint.pos", s->path);
    if (check_reach(r, s->pos_line, f, "the joint", s->b.joint_pos, &r->st[s->pidx].b)) return -1;
  }
  if (root < 0)
    return fail(r, line_of(bodies_node), "bodies",
                "no root: exactly one body needs joint type root, pin or fixed");
  gm_model *m = r->m;
  int newidx[GM_MAX_BODIES];
  m->nbody = 0;
  newidx[root] = m->nbody;
  m->bodies[m->nbody++] = r->st[root].b;
  r->st[root].done = 1;
  for (int progress = 1; progress;) {
    progress = 0;
    for (int i = 0; i < r->nst; i++) {
      stage *s = &r->st[i];
      if (s->done || !r->st[s->pidx].done) continue;
      s->done = 1;
      newidx[i] = m->nbody;
      m->bodies[m->nbody] = s->b;
      m->bodies[m->nbody].parent = newidx[s->pidx];
      m->nbody++;
      progress = 1;
      break;
    }
  }
  for (int i = 0; i < r->nst; i++) {
    if (r->st[i].done) continue;
    int k = i; /* walk up into the cycle, then name its first-listed member */
    for (int step = 0; step < r->nst; step++) k = r->st[k].pidx;
    for (int j = r->st[k].pidx, first = k; j != first; j = r->st[j].pidx)
      if (j < k) k = j;
    pathf(f, "%s.parent", r->st[k].path);
    return fail(r, r->st[k].parent_line, f, "cyclic parent: body '%s' is its own ancestor",
                r->st[k].b.name);
  }
  return 0;
}

/* ---- contacts and muscles ----------------------------------------------- */

static void body_cands(const gm_model *m, const char **cand) {
  for (int k = 0; k < m->nbody; k++) cand[k] = m->bodies[k].name;
}

static int parse_contact(rd *r, const yaml_node_t *n, const char *path, const char *prefix) {
  static const char *const KEYS[] = {"name", "body", "pos"};
  gm_model *m = r->m;
  char f[PATHN], nm[GM_NAME_MAX], bn[GM_NAME_MAX], sug[96];
  if (m->ncontact >= GM_MAX_CONTACTS)
    return fail(r, line_of(n), path, "too many contact points: at most %d (GM_MAX_CONTACTS), counting both legs",
                GM_MAX_CONTACTS);
  gm_contact *c = &m->contacts[m->ncontact];
  if (!is_map(n)) return fail(r, line_of(n), path, "expected a mapping (name, body, pos), got a %s", kind(n));
  if (check_keys(r, n, path, KEYS, NF(KEYS), NULL, 0, NULL)) return -1;
  yaml_node_t *nn = need(r, n, path, "name");
  pathf(f, "%s.name", path);
  if (!nn || as_name(r, nn, f, name_limit(prefix), nm) || side_named(r, nn, f, prefix, nm)) return -1;
  resolve(prefix, 1, nm, c->name);
  for (int i = 0; i < m->ncontact; i++) {
    if (strcmp(m->contacts[i].name, c->name) == 0)
      return fail(r, line_of(nn), f, "duplicate contact name '%s' (first on line %d)", c->name,
                  m->contacts[i].line);
    if (!strcasecmp(m->contacts[i].name, c->name))
      return fail(r, line_of(nn), f, "contact name '%s' differs from '%s' (line %d) only in "
                  "case: the generated code names contacts in upper case", c->name,
                  m->contacts[i].name, m->contacts[i].line);
  }
  yaml_node_t *bnode = need(r, n, path, "body");
  pathf(f, "%s.body", path);
  if (!bnode || as_name(r, bnode, f, GM_NAME_MAX - 1, nm)) return -1;
  if (other_leg_name(r, prefix, nm, 0))
    return fail(r, line_of(bnode), f, "'%s' inside legs is a leg body with its side: write '%s' "
                "(this leg's own)", nm, nm + 2);
  resolve(prefix, is_leg_body(r, nm), nm, bn);
  c->body = gm_model_body(m, bn);
  if (c->body < 0) {
    const char *cand[GM_MAX_BODIES];
    body_cands(m, cand);
    suggest(bn, cand, m->nbody, sug);
    return fail(r, line_of(bnode), f, "unknown body '%s'%s", bn, sug);
  }
  if (key_vec2(r, n, path, "pos", c->pos)) return -1;
  pathf(f, "%s.pos", path);
  if (check_reach(r, line_of(get(r, n, "pos")), f, "the contact point", c->pos,
                  &m->bodies[c->body]))
    return -1;
  c->line = line_of(n);
  m->ncontact++;
  return 0;
}

static int parse_muscle(rd *r, const yaml_node_t *n, const char *path, const char *prefix, int side) {
  static const char *const KEYS[] = {"name", "pcsa_cm2", "fmax", "arms_cm"};
  gm_model *m = r->m;
  char f[PATHN], fj[PATHN], nm[GM_NAME_MAX], jn[GM_NAME_MAX], sug[96], c[48];
  if (m->nmuscle >= GM_MAX_MUSCLES)
    return fail(r, line_of(n), path, "too many muscles: at most %d (GM_MAX_MUSCLES), counting both legs",
                GM_MAX_MUSCLES);
  gm_muscle *mu = &m->muscles[m->nmuscle];
  if (!is_map(n)) return fail(r, line_of(n), path, "expected a mapping (name, pcsa_cm2, arms_cm), got a %s", kind(n));
  if (check_keys(r, n, path, KEYS, NF(KEYS), NULL, 0, NULL)) return -1;
  yaml_node_t *nn = need(r, n, path, "name");
  pathf(f, "%s.name", path);
  if (!nn || as_name(r, nn, f, name_limit(prefix), nm) || side_named(r, nn, f, prefix, nm)) return -1;
  resolve(prefix, 1, nm, mu->name);
  for (int i = 0; i < m->nmuscle; i++)
    if (strcmp(m->muscles[i].name, mu->name) == 0)
      return fail(r, line_of(nn), f, "duplicate muscle name '%s' (first on line %d)", mu->name,
                  m->muscles[i].line);
  mu->line = line_of(n);
  mu->side = side;
  double pcsa_cm2;
  if (key_num(r, n, path, "pcsa_cm2", &pcsa_cm2, (gm_range)R_POS)) return -1;
  mu->pcsa = pcsa_cm2 * 1e-4; /* cm^2 -> m^2 */
  const yaml_node_t *fm = get(r, n, "fmax"); /* optional: absent or empty (~), none given */
  if (fm && !is_null(fm) && key_num(r, n, path, "fmax", &mu->fmax, (gm_range)R_POS)) return -1;
  yaml_node_t *arms = need_map(r, n, path, "arms_cm");
  pathf(f, "%s.arms_cm", path);
  if (!arms) return -1;
  if (map_len(arms) == 0) return fail(r, line_of(arms), f, "a muscle must cross at least one joint");
  if (map_len(arms) > GM_MAX_JOINTS)
    return fail(r, line_of(arms), f, "crosses more than %d joints (GM_MAX_JOINTS)", GM_MAX_JOINTS);
  for (yaml_node_pair_t *p = arms->data.mapping.pairs.start; p < arms->data.mapping.pairs.top; p++) {
    yaml_node_t *k = node(r, p->key);
    if (!is_scalar(k)) return fail(r, line_of(k), f, "a key must be a joint name, not a %s", kind(k));
    pathf(fj, "%s.%s", f, clip(k, c));
    if (as_name(r, k, fj, GM_NAME_MAX - 1, nm)) return -1;
    if (other_leg_name(r, prefix, nm, 1))
      return fail(r, line_of(k), fj, "'%s' inside legs is a leg joint with its side: write '%s' "
                  "(this leg's own)", nm, nm + 2);
    resolve(prefix, is_leg_joint(r, nm), nm, jn);
    int b = gm_model_joint(m, jn);
    if (b < 0) {
      const char *cand[2 * GM_MAX_BODIES];
      int nc = 0;
      for (int i = 0; i < m->nbody; i++)
        if (!prefix[0] || m->bodies[i].side == 0) cand[nc++] = m->bodies[i].joint_name;
      for (int i = 0; prefix[0] && i < r->nlegjoint; i++) cand[nc++] = r->legjoint[i];
      suggest(nm, cand, nc, sug);
      return fail(r, line_of(k), fj, "unknown joint '%s'%s", nm, sug);
    }
    gm_joint_type t = m->bodies[b].joint;
    if (t != GM_JOINT_DRIVEN && t != GM_JOINT_PASSIVE && t != GM_JOINT_PIN)
      return fail(r, line_of(k), fj, "joint '%s' is a %s joint: a muscle crosses only driven, "
                  "passive or pin joints", jn, gm_joint_type_name(t));
    for (int i = 0; i < mu->njoint; i++)
      if (mu->joint_body[i] == b) return fail(r, line_of(k), fj, "joint '%s' is listed twice", jn);
    double cm;
    if (as_num(r, node(r, p->value), fj, &cm) ||
        check_range(r, line_of(node(r, p->value)), fj, cm, (gm_range)R_ARM))
      return -1;
    mu->joint_body[mu->njoint] = b;
    mu->arm[mu->njoint] = cm * 0.01; /* cm -> m */
    mu->njoint++;
  }
  int moves = 0; /* a muscle all of whose moment arms are 0 moves nothing */
  for (int i = 0; i < mu->njoint; i++)
    moves |= mu->arm[i] != 0.0;
  if (!moves)
    return fail(r, line_of(arms), f, "every moment arm is 0: the muscle crosses no joint");
  m->nmuscle++;
  return 0;
}

typedef int (*item_fn)(rd *, const yaml_node_t *, const char *, const char *, int);

static int contact_item(rd *r, const yaml_node_t *n, const char *path, const char *prefix, int side) {
  (void)side;
  return parse_contact(r, n, path, prefix);
}

/* A list section, once outside `legs` (no prefix) or twice inside (r_, l_). */
static int parse_list(rd *r, const yaml_node_t *parent, const char *ppath, const char *key, int legs,
                      item_fn fn) {
  yaml_node_t *v = get(r, parent, key);
  char path[PATHN], f[PATHN];
  pathf(path, "%s%s%s", ppath, ppath[0] ? "." : "", key);
  if (!v || is_null(v)) return 0;
  if (!is_seq(v)) return fail(r, line_of(v), path, "expected a list, got a %s", kind(v));
  for (int side = legs ? 1 : 0; side >= (legs ? -1 : 0); side -= 2) {
    const char *prefix = !legs ? "" : side > 0 ? "r_" : "l_";
    for (int i = 0; i < seq_len(v); i++) {
      pathf(f, "%s[%d]", path, i);
      if (fn(r, seq_at(r, v, i), f, prefix, side)) return -1;
    }
    if (!legs) break;
  }
  return 0;
}

/* ---- trajectories and controller ---------------------------------------- */

static int parse_coeffs(rd *r, const yaml_node_t *tn, const char *path, const char *key, double *out,
                        int *n) {
  yaml_node_t *v = need_seq(r, tn, path, key);
  char f[PATHN], fi[PATHN];
  pathf(f, "%s.%s", path, key);
  if (!v) return -1;
  if (seq_len(v) < 1 || seq_len(v) > GM_MAX_FOURIER)
    return fail(r, line_of(v), f, "expected 1 to %d coefficients (GM_MAX_FOURIER), got %d", GM_MAX_FOURIER,
                seq_len(v));
  for (int i = 0; i < seq_len(v); i++) {
    pathf(fi, "%s[%d]", f, i);
    if (as_num(r, seq_at(r, v, i), fi, &out[i]) ||
        check_range(r, line_of(seq_at(r, v, i)), fi, out[i], (gm_range){-GM_PI, GM_PI, 0, 0}))
      return -1; /* radians: a value in degrees is caught here */
  }
  *n = seq_len(v);
  return 0;
}

static int parse_traj(rd *r, const yaml_node_t *kn, const yaml_node_t *tn, const char *path) {
  static const char *const KEYS[] = {"sign", "offset", "c0", "a", "b"};
  gm_model *m = r->m;
  char f[PATHN], sug[96];
  if (m->ntraj >= GM_MAX_TRAJ)
    return fail(r, line_of(kn), path, "too many trajectories: at most %d (GM_MAX_TRAJ)", GM_MAX_TRAJ);
  gm_trajectory *t = &m->traj[m->ntraj];
  if (as_name(r, kn, path, GM_NAME_MAX - 1, t->joint)) return -1;
  t->line = line_of(kn);
  if (is_leg_joint(r, t->joint)) {
    char jn[GM_NAME_MAX];
    resolve("r_", 1, t->joint, jn);
    t->body[0] = gm_model_joint(m, jn);
    resolve("l_", 1, t->joint, jn);
    t->body[1] = gm_model_joint(m, jn);
    t->nbody = 2;
  } else {
    t->body[0] = gm_model_joint(m, t->joint);
    t->nbody = 1;
    if (t->body[0] >= 0 && m->bodies[t->body[0]].side != 0)
      return fail(r, line_of(kn), path,
                  "'%s' is one leg's copy of a legs joint: its trajectory is given once, for "
                  "both legs, as '%s'",
                  t->joint, t->joint + 2);
  }
  if (t->body[0] < 0 || (t->nbody == 2 && t->body[1] < 0)) {
    const char *cand[2 * GM_MAX_BODIES];
    int nc = 0;
    for (int i = 0; i < m->nbody; i++)
      if (m->bodies[i].side == 0) cand[nc++] = m->bodies[i].joint_name;
    for (int i = 0; i < r->nlegjoint; i++) cand[nc++] = r->legjoint[i];
    suggest(t->joint, cand, nc, sug);
    return fail(r, line_of(kn), path, "unknown joint '%s'%s", t->joint, sug);
  }
  for (int k = 0; k < t->nbody; k++) {
    const gm_body *b = &m->bodies[t->body[k]];
    if (!b->actuated)
      return fail(r, line_of(kn), path, "joint '%s' is a %s%s joint; only driven joints follow a trajectory",
                  b->joint_name, b->joint == GM_JOINT_PIN ? "non-driven " : "", gm_joint_type_name(b->joint));
    for (int i = 0; i < m->ntraj; i++)
      for (int q = 0; q < m->traj[i].nbody; q++)
        if (m->traj[i].body[q] == t->body[k])
          return fail(r, line_of(kn), path, "joint '%s' already has a trajectory (line %d)", b->joint_name,
                      m->traj[i].line);
  }
  if (!is_map(tn)) return fail(r, line_of(tn), path, "expected a mapping (sign, offset, c0, a, b), got a %s", kind(tn));
  if (check_keys(r, tn, path, KEYS, NF(KEYS), NULL, 0, NULL)) return -1;
  if (key_num(r, tn, path, "sign", &t->sign, (gm_range)R_ANY)) return -1;
  if (t->sign != 1.0 && t->sign != -1.0) {
    pathf(f, "%s.sign", path);
    return fail(r, line_of(get(r, tn, "sign")), f, "must be 1 or -1 (got %g)", t->sign);
  }
  int na = 0, nb = 0;
  if (key_num(r, tn, path, "offset", &t->offset, (gm_range){-GM_PI, GM_PI, 0, 0}) ||
      key_num(r, tn, path, "c0", &t->c0, (gm_range){-GM_PI, GM_PI, 0, 0}) ||
      parse_coeffs(r, tn, path, "a", t->a, &na) ||
      parse_coeffs(r, tn, path, "b", t->b, &nb))
    return -1;
  if (na != nb) {
    pathf(f, "%s.b", path);
    return fail(r, line_of(get(r, tn, "b")), f, "has %d coefficients but a has %d; give both for every harmonic",
                nb, na);
  }
  t->nharm = na;
  m->ntraj++;
  return 0;
}

static int parse_trajectories(rd *r, const yaml_node_t *sec) {
  static const char *const EXTRA[] = {"joints"};
  char path[PATHN];
  if (!is_map(sec)) return fail(r, line_of(sec), "trajectories", "expected a mapping, got a %s", kind(sec));
  if (read_fields(r, sec, "trajectories", TRAJ_FIELDS, NF(TRAJ_FIELDS), EXTRA, 1)) return -1;
  yaml_node_t *j = need_map(r, sec, "trajectories", "joints");
  if (!j) return -1;
  if (map_len(j) == 0) return fail(r, line_of(j), "trajectories.joints", "no trajectories listed");
  for (yaml_node_pair_t *p = j->data.mapping.pairs.start; p < j->data.mapping.pairs.top; p++) {
    yaml_node_t *k = node(r, p->key);
    char c[48];
    if (!is_scalar(k)) return fail(r, line_of(k), "trajectories.joints", "a key must be a joint name, not a %s", kind(k));
    pathf(path, "trajectories.joints.%s", clip(k, c));
    if (parse_traj(r, k, node(r, p->value), path)) return -1;
  }
  return 0;
}

static int parse_controller(rd *r, const yaml_node_t *sec) {
  static const char *const KEYS[] = {"joints", "balance"};
  static const char *const GKEYS[] = {"kp", "kd"};
  gm_model *m = r->m;
  char path[PATHN], c[48], sug[96];
  if (!is_map(sec)) return fail(r, line_of(sec), "controller", "expected a mapping, got a %s", kind(sec));
  if (check_keys(r, sec, "controller", KEYS, NF(KEYS), NULL, 0, NULL)) return -1;
  yaml_node_t *j = need_map(r, sec, "controller", "joints");
  if (!j) return -1;
  int have[GM_MAX_TRAJ] = {0};
  for (yaml_node_pair_t *p = j->data.mapping.pairs.start; p < j->data.mapping.pairs.top; p++) {
    yaml_node_t *k = node(r, p->key), *v = node(r, p->value);
    if (!is_scalar(k)) return fail(r, line_of(k), "controller.joints", "a key must be a joint name, not a %s", kind(k));
    pathf(path, "controller.joints.%s", clip(k, c));
    int t = strlen(sval(k)) == k->data.scalar.length ? gm_model_traj(m, sval(k)) : -1;
    if (t < 0) {
      const char *cand[GM_MAX_TRAJ];
      for (int i = 0; i < m->ntraj; i++) cand[i] = m->traj[i].joint;
      suggest(c, cand, m->ntraj, sug);
      return fail(r, line_of(k), path, "no trajectory for joint '%s' (gains go with trajectories.joints)%s", c, sug);
    }
    if (have[t]) return fail(r, line_of(k), path, "duplicate key");
    have[t] = 1;
    if (!is_map(v)) return fail(r, line_of(v), path, "expected a mapping {kp, kd}, got a %s", kind(v));
    if (check_keys(r, v, path, GKEYS, 2, NULL, 0, NULL) ||
        key_num(r, v, path, "kp", &m->ctrl.kp[t], (gm_range)R_NONNEG) ||
        key_num(r, v, path, "kd", &m->ctrl.kd[t], (gm_range)R_NONNEG))
      return -1;
  }
  for (int t = 0; t < m->ntraj; t++)
    if (!have[t]) {
      pathf(path, "controller.joints.%s", m->traj[t].joint);
      return fail(r, line_of(j), path, "missing required value (gains for the trajectory on line %d)",
                  m->traj[t].line);
    }
  yaml_node_t *bal = get(r, sec, "balance");
  if (!bal || is_null(bal)) return 0;
  if (!is_map(bal)) return fail(r, line_of(bal), "controller.balance", "expected a mapping, got a %s", kind(bal));
  if (read_fields(r, bal, "controller.balance", BAL_FIELDS, NF(BAL_FIELDS), NULL, 0)) return -1;
  /* a sign: the runtime would read anything else as 1 */
  if (m->ctrl.pitch_sign != 1.0 && m->ctrl.pitch_sign != -1.0)
    return fail(r, line_of(get(r, bal, "pitch_sign")), "controller.balance.pitch_sign",
                "must be 1 or -1 (got %g)", m->ctrl.pitch_sign);
  return 0;
}

/* ---- the whole file ----------------------------------------------------- */

static int parse_model(rd *r) {
  static const char *const TOP[] = {"name", "simulation", "bodies", "legs", "contacts", "muscles",
                                    "contact_law", "trajectories", "controller"};
  static const char *const LEGKEYS[] = {"bodies", "contacts", "muscles"};
  gm_model *m = r->m;
  yaml_node_t *root = yaml_document_get_root_node(&r->doc);
  if (!root) return fail(r, 1, "(file)", "empty: expected a mapping with name, simulation and bodies");
  if (!is_map(root)) return fail(r, line_of(root), "(file)", "expected a mapping at the top level, got a %s", kind(root));
  if (check_keys(r, root, "", TOP, NF(TOP), NULL, 0, NULL)) return -1;

  yaml_node_t *nn = need(r, root, "", "name");
  if (!nn || as_name(r, nn, "name", GM_NAME_MAX - 1, m->name)) return -1;
  m->name_line = line_of(nn);

  yaml_node_t *sim = need_map(r, root, "", "simulation");
  if (!sim || read_fields(r, sim, "simulation", SIM_FIELDS, NF(SIM_FIELDS), NULL, 0)) return -1;
  if (!GM_SETTLE_OK(m->sim.settle)) { /* its two samples */
    yaml_node_t *v = get(r, sim, "settle");
    return fail(r, v ? line_of(v) : line_of(sim), "simulation.settle",
                "0 (no settling) or at least %g s (the settling run samples at %g Hz; got %.15g)",
                1.0 / GM_SETTLE_RATE, (double)GM_SETTLE_RATE, m->sim.settle);
  }
  /* the samples a run keeps (t_end at out_rate; the settling run at
     GM_SETTLE_RATE) */
  for (int k = 0; k < 2; k++) {
    const double t = k ? m->sim.settle : m->sim.t_end;
    const double rate = k ? GM_SETTLE_RATE : m->sim.out_rate;
    if (t * rate > GM_MAX_SAMPLES) {
      const char *key = k ? "settle" : "t_end";
      yaml_node_t *v = get(r, sim, key);
      char f[64];
      snprintf(f, sizeof f, "simulation.%s", key);
      return fail(r, v ? line_of(v) : line_of(sim), f,
                  "%g s at %s %g Hz is %.3g samples, more than the %g a run keeps", t,
                  k ? "the settling run's" : "out_rate", rate, t * rate, (double)GM_MAX_SAMPLES);
    }
  }

  {
    /* the recorded run's last sample at t_end (rt_sim_grid_check), at least
       two samples (rt_sim_samples_check) */
    const double ns = m->sim.t_end * m->sim.out_rate;
    yaml_node_t *v = get(r, sim, "out_rate");
    if (ns < 1)
      return fail(r, v ? line_of(v) : line_of(sim), "simulation.out_rate",
                  "%g Hz over t_end %g s is fewer than the 2 samples a run needs", m->sim.out_rate,
                  m->sim.t_end);
    if (!gm_samples_whole(m->sim.t_end, m->sim.out_rate))
      return fail(r, v ? line_of(v) : line_of(sim), "simulation.out_rate",
                  "%g Hz over t_end %g s is %.6g sample intervals: it must divide t_end, so that "
                  "the last sample is at its end", m->sim.out_rate, m->sim.t_end, ns);
  }
  yaml_node_t *legs = get(r, root, "legs");
  if (legs && !is_map(legs)) return fail(r, line_of(legs), "legs", "expected a mapping, got a %s", kind(legs));
  if (legs) {
    if (check_keys(r, legs, "legs", LEGKEYS, NF(LEGKEYS), NULL, 0, NULL)) return -1;
    prescan_legs(r, legs);
  }

  yaml_node_t *bodies = need_seq(r, root, "", "bodies");
  if (!bodies || parse_body_list(r, bodies, "bodies", "", 0)) return -1;
  if (legs) {
    yaml_node_t *lb = need_seq(r, legs, "legs", "bodies");
    if (!lb || parse_body_list(r, lb, "legs.bodies", "r_", 1) ||
        parse_body_list(r, lb, "legs.bodies", "l_", -1))
      return -1;
  }
  if (finish_bodies(r, bodies)) return -1;

  if (parse_list(r, root, "", "contacts", 0, contact_item) ||
      (legs && parse_list(r, legs, "legs", "contacts", 1, contact_item)) ||
      parse_list(r, root, "", "muscles", 0, parse_muscle) ||
      (legs && parse_list(r, legs, "legs", "muscles", 1, parse_muscle)))
    return -1;

  yaml_node_t *law = get(r, root, "contact_law");
  if (law && !is_map(law)) return fail(r, line_of(law), "contact_law", "expected a mapping, got a %s", kind(law));
  if (law && read_fields(r, law, "contact_law", LAW_FIELDS, NF(LAW_FIELDS), NULL, 0)) return -1;
  if (!law && m->ncontact > 0)
    return fail(r, m->contacts[0].line, "contact_law",
                "missing required value (the model has contact points, e.g. '%s')", m->contacts[0].name);

  yaml_node_t *traj = get(r, root, "trajectories");
  if (traj && parse_trajectories(r, traj)) return -1;
  for (int i = 0; i < m->nbody; i++) {
    if (!m->bodies[i].actuated) continue;
    int covered = 0;
    for (int t = 0; t < m->ntraj && !covered; t++)
      for (int q = 0; q < m->traj[t].nbody; q++) covered |= m->traj[t].body[q] == i;
    if (!covered)
      return fail(r, m->bodies[i].line, traj ? "trajectories.joints" : "trajectories",
                  "missing required value (driven joint '%s' needs a trajectory)", m->bodies[i].joint_name);
  }
  yaml_node_t *ctrl = get(r, root, "controller");
  if (ctrl) return parse_controller(r, ctrl);
  if (m->ntraj > 0)
    return fail(r, m->traj[0].line, "controller",
                "missing required value (joint gains for the trajectories, e.g. '%s')", m->traj[0].joint);
  return 0;
}

static void yaml_problem(rd *r, const yaml_parser_t *p, const char *buf, size_t len) {
  const char *prob = p->problem ? p->problem : "syntax error";
  int line = 1;
  if (p->error == YAML_MEMORY_ERROR) {
    fail(r, 0, "yaml", "out of memory");
    return;
  }
  if (p->error == YAML_READER_ERROR) {
    for (size_t i = 0; i < p->problem_offset && i < len; i++) line += buf[i] == '\n';
    fail(r, line, "yaml", "%s", prob);
    return;
  }
  line = (int)p->problem_mark.line + 1;
  if (p->context)
    fail(r, line, "yaml", "%s %s (line %d)", prob, p->context, (int)p->context_mark.line + 1);
  else
    fail(r, line, "yaml", "%s", prob);
}

int gm_model_load_mem(const char *path, const char *buf, size_t len, gm_model *m, char *err,
                      size_t errlen) {
  if (err && errlen) err[0] = 0;
  if (!m) return -1;
  memset(m, 0, sizeof *m);
  if (!path) path = "(memory)";
  if (!buf) { buf = ""; len = 0; }
  rd *r = calloc(1, sizeof *r);
  if (!r) {
    if (err && errlen) snprintf(err, errlen, "%s:0: (file): out of memory", path);
    return -1;
  }
  r->file = path;
  r->err = err;
  r->errlen = errlen;
  r->m = m;
  r->buf = buf;
  r->len = len;
  r->nline = 1;
  for (size_t i = 0; i < len; i++)
    r->nline += buf[i] == '\n';
  r->line_off = malloc(sizeof *r->line_off * r->nline);
  if (r->line_off) {
    size_t l = 0;
    r->line_off[l++] = 0;
    for (size_t i = 0; i < len; i++)
      if (buf[i] == '\n') r->line_off[l++] = i + 1;
  }
  {
    /* libyaml's time grows with the square of the flow nesting ([[[...]]]: 17 s
       for 100 000 levels): refused at its line before the parse.  A model is
       a few levels deep. */
    int depth = 0, line = 1, quote = 0;
    for (size_t i = 0; i < len; i++) {
      const char ch = buf[i];
      if (ch == '\n') {
        line++;
        if (quote == '\'') quote = 0; /* (a quoted scalar over lines: the parser says so) */
        continue;
      }
      if (quote) {
        if (ch == '\\' && quote == '"' && i + 1 < len) i++;
        else if (ch == quote) quote = 0;
        continue;
      }
      if (ch == '#' && (i == 0 || buf[i - 1] == ' ' || buf[i - 1] == '\t' || buf[i - 1] == '\n')) {
        while (i + 1 < len && buf[i + 1] != '\n') i++; /* a comment */
      } else if (ch == '"' || ch == '\'') {
        quote = ch;
      } else if (ch == '[' || ch == '{') {
        if (++depth > GM_MAX_NESTING) {
          fail(r, line, "yaml", "[ and { nested more than %d deep", GM_MAX_NESTING);
          free(r->line_off);
          free(r);
          return -1;
        }
      } else if ((ch == ']' || ch == '}') && depth > 0) {
        depth--;
      }
    }
  }
  yaml_parser_t p;
  int rc = -1;
  if (!yaml_parser_initialize(&p)) {
    fail(r, 0, "yaml", "out of memory");
    free(r->line_off);
    free(r);
    return -1;
  }
  yaml_parser_set_input_string(&p, (const unsigned char *)buf, len);
  if (!yaml_parser_load(&p, &r->doc)) {
    yaml_problem(r, &p, buf, len);
  } else {
    yaml_document_t second;
    if (!yaml_parser_load(&p, &second)) {
      yaml_problem(r, &p, buf, len);
    } else {
      yaml_node_t *n2 = yaml_document_get_root_node(&second);
      if (n2) fail(r, line_of(n2), "(file)", "a second YAML document ('---'); a model file holds one");
      yaml_document_delete(&second);
    }
    if (!r->failed) rc = parse_model(r);
    if (r->failed) rc = -1;
    yaml_document_delete(&r->doc);
  }
  yaml_parser_delete(&p);
  free(r->line_off);
  free(r);
  if (rc != 0) {
    memset(m, 0, sizeof *m);
    return -1;
  }
  snprintf(m->path, sizeof m->path, "%.511s", path);
  m->file_hash = gu_fnv1a(GU_FNV_INIT, buf, len);
  return 0;
}

int gm_samples_whole(double t_end, double out_rate) {
  const double ns = t_end * out_rate;
  return fabs(ns - nearbyint(ns)) <= 1e-9 * fmax(1.0, ns);
}

/* ---- value spans (gm_model_spans) --------------------------------------- */

static gm_span span_of(const yaml_node_t *n) {
  gm_span sp = {-1, -1};
  if (is_scalar(n)) {
    sp.start = (long)n->start_mark.index;
    sp.end = (long)n->end_mark.index;
  }
  return sp;
}

static void list_spans(rd *r, const yaml_node_t *n, gm_span *items, int *count, gm_span *whole) {
  *count = 0;
  if (!is_seq(n)) return;
  for (int i = 0; i < seq_len(n) && i < GM_MAX_FOURIER; i++) items[i] = span_of(seq_at(r, n, i));
  *count = seq_len(n) < GM_MAX_FOURIER ? seq_len(n) : GM_MAX_FOURIER;
  whole->start = (long)n->start_mark.index;
  whole->end = (long)n->end_mark.index;
  /* a block list's node ends at the next key's token: the list's own text
     ends with its last item */
  if (n->data.sequence.style != YAML_FLOW_SEQUENCE_STYLE && *count > 0 && items[*count - 1].end >= 0)
    whole->end = items[*count - 1].end;
}

static void spans_clear(gm_spans *o) {
  gm_span none = {-1, -1};
  for (int t = 0; t < GM_MAX_TRAJ; t++) {
    o->c0[t] = o->a_list[t] = o->b_list[t] = o->kp[t] = o->kd[t] = none;
    o->na[t] = o->nb[t] = 0;
    for (int i = 0; i < GM_MAX_FOURIER; i++) o->a[t][i] = o->b[t][i] = none;
  }
  for (int b = 0; b < GM_MAX_BODIES; b++)
    for (int k = 0; k < 3; k++) o->spring[b][k] = none;
  for (int k = 0; k < 5; k++) o->balance[k] = none;
}

/* libyaml's marks count characters; the spans are byte offsets into the UTF-8
 * text (a comment's em dash is three bytes and one character). */
static void to_bytes(const long *at, size_t nc, size_t len, gm_span *q, size_t n) {
  for (size_t k = 0; k < n; k++) {
    if (q[k].start < 0) continue;
    q[k].start = (size_t)q[k].start <= nc ? at[q[k].start] : (long)len;
    q[k].end = (size_t)q[k].end <= nc ? at[q[k].end] : (long)len;
  }
}

static int spans_to_bytes(const char *buf, size_t len, gm_spans *o) {
  long *at = malloc((len + 1) * sizeof *at); /* character index -> byte offset */
  if (!at) return -1;
  size_t nc = 0;
  for (size_t i = gu_bom_len(buf, len); i < len; i++) /* libyaml drops a BOM uncounted */
    if (((unsigned char)buf[i] & 0xC0) != 0x80) at[nc++] = (long)i;
  at[nc] = (long)len;
  to_bytes(at, nc, len, o->c0, GM_MAX_TRAJ);
  to_bytes(at, nc, len, &o->a[0][0], (size_t)GM_MAX_TRAJ * GM_MAX_FOURIER);
  to_bytes(at, nc, len, &o->b[0][0], (size_t)GM_MAX_TRAJ * GM_MAX_FOURIER);
  to_bytes(at, nc, len, o->a_list, GM_MAX_TRAJ);
  to_bytes(at, nc, len, o->b_list, GM_MAX_TRAJ);
  to_bytes(at, nc, len, o->kp, GM_MAX_TRAJ);
  to_bytes(at, nc, len, o->kd, GM_MAX_TRAJ);
  to_bytes(at, nc, len, &o->spring[0][0], (size_t)GM_MAX_BODIES * 3);
  to_bytes(at, nc, len, o->balance, 5);
  free(at);
  return 0;
}

int gm_model_spans(const char *buf, size_t len, const gm_model *m, gm_spans *out, char *err,
                   size_t errlen) {
  if (err && errlen) err[0] = 0;
  spans_clear(out);
  rd *r = calloc(1, sizeof *r);
  if (!r) {
    if (err && errlen) snprintf(err, errlen, "out of memory");
    return -1;
  }
  r->file = m->path;
  yaml_parser_t p;
  if (!yaml_parser_initialize(&p)) {
    free(r);
    if (err && errlen) snprintf(err, errlen, "out of memory");
    return -1;
  }
  yaml_parser_set_input_string(&p, (const unsigned char *)buf, len);
  int rc = -1;
  if (yaml_parser_load(&p, &r->doc)) {
    const yaml_node_t *root = yaml_document_get_root_node(&r->doc);
    if (is_map(root)) {
      rc = 0;
      const yaml_node_t *tr = get(r, root, "trajectories");
      const yaml_node_t *tj = is_map(tr) ? get(r, tr, "joints") : NULL;
      for (const yaml_node_pair_t *q = is_map(tj) ? tj->data.mapping.pairs.start : NULL;
           q && q < tj->data.mapping.pairs.top; q++) {
        const yaml_node_t *k = node(r, q->key), *v = node(r, q->value);
        const int t = is_scalar(k) ? gm_model_traj(m, sval(k)) : -1;
        if (t < 0 || !is_map(v)) continue;
        out->c0[t] = span_of(get(r, v, "c0"));
        list_spans(r, get(r, v, "a"), out->a[t], &out->na[t], &out->a_list[t]);
        list_spans(r, get(r, v, "b"), out->b[t], &out->nb[t], &out->b_list[t]);
      }
      const yaml_node_t *ct = get(r, root, "controller");
      const yaml_node_t *cj = is_map(ct) ? get(r, ct, "joints") : NULL;
      for (const yaml_node_pair_t *q = is_map(cj) ? cj->data.mapping.pairs.start : NULL;
           q && q < cj->data.mapping.pairs.top; q++) {
        const yaml_node_t *k = node(r, q->key), *v = node(r, q->value);
        const int t = is_scalar(k) ? gm_model_traj(m, sval(k)) : -1;
        if (t < 0 || !is_map(v)) continue;
        out->kp[t] = span_of(get(r, v, "kp"));
        out->kd[t] = span_of(get(r, v, "kd"));
      }
      const yaml_node_t *bal = is_map(ct) ? get(r, ct, "balance") : NULL;
      static const char *const BK[5] = {"kp_pitch", "ki_pitch", "kp_vel", "ki_vel", "enabled"};
      for (int k = 0; k < 5 && is_map(bal); k++) out->balance[k] = span_of(get(r, bal, BK[k]));
      const yaml_node_t *legs = get(r, root, "legs");
      const yaml_node_t *lb = is_map(legs) ? get(r, legs, "bodies") : NULL;
      for (int i = 0; is_seq(lb) && i < seq_len(lb); i++) {
        const yaml_node_t *bn = seq_at(r, lb, i);
        const yaml_node_t *nm = is_map(bn) ? get(r, bn, "name") : NULL;
        const yaml_node_t *jn = is_map(bn) ? get(r, bn, "joint") : NULL;
        if (!is_scalar(nm) || !is_map(jn)) continue;
        char full[GM_NAME_MAX + 2];
        snprintf(full, sizeof full, "r_%s", sval(nm));
        const int b = gm_model_body(m, full);
        if (b < 0) continue;
        out->spring[b][0] = span_of(get(r, jn, "k"));
        out->spring[b][1] = span_of(get(r, jn, "c"));
        out->spring[b][2] = span_of(get(r, jn, "rest"));
      }
    }
    yaml_document_delete(&r->doc);
  }
  yaml_parser_delete(&p);
  free(r);
  if (rc && err && errlen) snprintf(err, errlen, "%s: not a model file's YAML", m->path);
  if (rc == 0 && spans_to_bytes(buf, len, out)) {
    if (err && errlen) snprintf(err, errlen, "out of memory");
    rc = -1;
  }
  return rc;
}

int gm_model_load(const char *path, gm_model *m, char *err, size_t errlen) {
  size_t len = 0;
  struct stat st;
  if (stat(path, &st) == 0 && (!S_ISREG(st.st_mode) || st.st_size > GM_MAX_FILE)) {
    /* a device (/dev/zero) would be read without end, a FIFO would block */
    if (err && errlen)
      snprintf(err, errlen, "%s:0: (file): %s", path,
               !S_ISREG(st.st_mode) ? "not a regular file (a model is read from a file)"
                                    : "larger than the 4 MB a model file may be");
    if (m) memset(m, 0, sizeof *m);
    return -1;
  }
  char *buf = gu_read_file(path, &len);
  if (!buf) {
    if (err && errlen) snprintf(err, errlen, "%s:0: (file): cannot read: %s", path, strerror(errno));
    if (m) memset(m, 0, sizeof *m);
    return -1;
  }
  int rc = gm_model_load_mem(path, buf, len, m, err, errlen);
  free(buf);
  return rc;
}
