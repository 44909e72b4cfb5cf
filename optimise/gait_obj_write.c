/* gait_obj_write.c — the optimised model file: the input file's text with the
 * values the runs used substituted at the scalars the YAML parser locates
 * (gm_model_spans), read back and checked (gait_obj.h). */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gait_obj.h"
#include "gu_util.h"

/* Shortest %g form that reads back to the same double. */
static void fmt_exact(char *buf, size_t len, double v)
{
  for (int prec = 6; prec <= 17; prec++) {
    snprintf(buf, len, "%.*g", prec, v);
    if (strtod(buf, NULL) == v)
      return;
  }
}

typedef struct sbuf {
  char *p;
  size_t n, cap;
  int oom;
} sbuf;

static void sb_add(sbuf *b, const char *s, size_t len)
{
  if (b->oom)
    return;
  if (b->n + len + 1 > b->cap) {
    size_t cap = b->cap ? 2 * b->cap : 4096;
    while (cap < b->n + len + 1)
      cap *= 2;
    char *q = realloc(b->p, cap);
    if (!q) {
      b->oom = 1;
      return;
    }
    b->p = q;
    b->cap = cap;
  }
  memcpy(b->p + b->n, s, len);
  b->n += len;
  b->p[b->n] = 0;
}

static void sb_str(sbuf *b, const char *s) { sb_add(b, s, strlen(s)); }

static void emit_list(sbuf *b, const double *v, int n)
{
  char num[40];
  sb_str(b, "[");
  for (int i = 0; i < n; i++) {
    fmt_exact(num, sizeof num, v[i]);
    if (i)
      sb_str(b, ", ");
    sb_str(b, num);
  }
  sb_str(b, "]");
}

/* What a substituted line says of its value, in the order a line holding
 * several shows them (the highest). */
enum { MARK_NONE, MARK_START, MARK_BALANCE_ON, MARK_OPTIMISED };
static const char *const MARK[4] = {"", "   # from the start file", "   # --balance-on",
                                    "   # optimised"};

/* One substitution: the bytes [start, end) of the input become text. */
typedef struct edit {
  long start, end;
  char text[GM_MAX_FOURIER * 28 + 4];
  int mark; /* MARK_* */
} edit;

typedef struct edits {
  edit e[GM_MAX_TRAJ * (2 * GM_MAX_FOURIER + 3) + 3 * GM_MAX_BODIES + 8];
  int n;
  char missing[96]; /* a value to write that the file does not hold */
} edits;

static void add_edit(edits *E, gm_span sp, const char *text, int mark, const char *what)
{
  if (sp.start < 0) {
    if (!E->missing[0])
      snprintf(E->missing, sizeof E->missing, "%s", what);
    return;
  }
  if (E->n >= (int)(sizeof E->e / sizeof E->e[0]))
    return;
  edit *e = &E->e[E->n++];
  e->start = sp.start;
  e->end = sp.end;
  snprintf(e->text, sizeof e->text, "%s", text);
  e->mark = mark;
}

static void add_num(edits *E, gm_span sp, double v, int mark, const char *what)
{
  char num[40];
  fmt_exact(num, sizeof num, v);
  add_edit(E, sp, num, mark, what);
}

static int cmp_edit(const void *a, const void *b)
{
  const edit *x = a, *y = b;
  return x->start < y->start ? -1 : x->start > y->start;
}

/* A coefficient list: element by element where the file's list is as long as
 * the trajectory's, else the whole list as [..]. */
static void add_list(edits *E, const gm_span *items, int nfile, gm_span whole, const double *v,
                     const double *was, int n, const int *searched, int other, const char *what)
{
  int m[GM_MAX_FOURIER], mark = MARK_NONE;
  for (int i = 0; i < n; i++) {
    m[i] = searched[i] ? MARK_OPTIMISED
           : (other || memcmp(&v[i], &was[i], sizeof *v)) ? MARK_START : MARK_NONE;
    mark = m[i] > mark ? m[i] : mark;
  }
  if (mark == MARK_NONE)
    return;
  if (nfile == n) {
    for (int i = 0; i < n; i++)
      if (m[i] != MARK_NONE)
        add_num(E, items[i], v[i], m[i], what);
    return;
  }
  sbuf l = {0};
  emit_list(&l, v, n);
  add_edit(E, whole, l.p ? l.p : "[]", mark, what);
  free(l.p);
}

/* The output's lines that hold a substituted value get the mark in place of
 * their own comment (a '#' after a blank, outside quotes). */
static void mark_lines(sbuf *out, const char *t, size_t n, const long *at, const int *mk, int ne)
{
  size_t ls = 0;
  int k = 0;
  while (ls < n) {
    const char *nl = memchr(t + ls, '\n', n - ls);
    const size_t le = nl ? (size_t)(nl - t) : n;
    int mark = MARK_NONE;
    for (; k < ne && (size_t)at[k] <= le; k++)
      mark = mk[k] > mark ? mk[k] : mark;
    const int cr = le > ls && t[le - 1] == '\r'; /* a CRLF line keeps its CR last */
    size_t cut = cr ? le - 1 : le;
    if (mark) {
      char q = 0;
      for (size_t i = ls; i < cut; i++) {
        const char c = t[i];
        if (q) {
          if (c == q)
            q = 0;
        } else if (c == '"' || c == '\'') {
          q = c;
        } else if (c == '#' && (i == ls || t[i - 1] == ' ' || t[i - 1] == '\t')) {
          cut = i;
          break;
        }
      }
      while (cut > ls && (t[cut - 1] == ' ' || t[cut - 1] == '\t'))
        cut--;
    }
    sb_add(out, t + ls, (mark ? cut : le) - ls);
    if (mark) {
      sb_str(out, MARK[mark]);
      if (cr)
        sb_str(out, "\r");
    }
    if (nl)
      sb_str(out, "\n");
    ls = le + 1;
  }
}

static int searched_kind(const gobj_problem *P, gobj_kind k, int traj, int harm)
{
  for (int i = 0; i < P->n; i++)
    if (P->var[i].kind == k && (traj < 0 || P->var[i].traj == traj) &&
        (harm < 0 || P->var[i].harm == harm))
      return 1;
  return 0;
}

/* Compare one written value with what the written file reads back; the
 * value's name (a format) is built only for the message. */
static int same_back(const gobj_problem *P, char *err, size_t errlen, double got, double want,
                     const char *fmt, ...) __attribute__((format(printf, 6, 7)));
static int same_back(const gobj_problem *P, char *err, size_t errlen, double got, double want,
                     const char *fmt, ...)
{
  if (!memcmp(&got, &want, sizeof got))
    return 1;
  char what[96];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(what, sizeof what, fmt, ap);
  va_end(ap);
  snprintf(err, errlen,
           "%s: the model file's layout was not understood: %s reads back as %.17g, not %.17g",
           P->model.path, what, got, want);
  return 0;
}

/* The text of the optimised model file for the point x, read back and checked. */
static int model_text(const gobj_problem *P, const double *x, const char *path,
                      const char *header, sbuf *b, char *err, size_t errlen)
{
  gm_model *mo = malloc(sizeof *mo), *back = malloc(sizeof *back), *was = malloc(sizeof *was);
  gm_spans *sp = malloc(sizeof *sp);
  edits *E = calloc(1, sizeof *E);
  size_t len = 0;
  char *src = gu_read_file(P->model.path, &len);
  sbuf body = {0};
  int rc = -1;
  char e2[512];
  if (!mo || !back || !was || !sp || !E) {
    snprintf(err, errlen, "out of memory");
    goto out;
  }
  if (!src) {
    snprintf(err, errlen, "%s: %s", P->model.path, strerror(errno));
    goto out;
  }
  if (memchr(src, 0, len)) { /* UTF-16 (the reader decodes it; the writer edits bytes) */
    snprintf(err, errlen, "%s: not UTF-8 text (UTF-16?): save it as UTF-8 to optimise it",
             P->model.path);
    goto out;
  }
  /* the file as it is now (the values its text holds) and where they stand */
  if (gm_model_load_mem(P->model.path, src, len, was, e2, sizeof e2) ||
      gm_model_spans(src, len, was, sp, e2, sizeof e2)) {
    snprintf(err, errlen, "%s: cannot be read again: %.400s", P->model.path, e2);
    goto out;
  }
  gobj_apply(P, x, mo);
  /* every value the runs used that the text does not hold (the searched ones,
     and those taken from --start FILE) */
  char what[96];
  for (int t = 0; t < mo->ntraj; t++) {
    const gm_trajectory *T = &mo->traj[t], *W = &was->traj[t];
    snprintf(what, sizeof what, "trajectories.joints.%s.c0", T->joint);
    const int s0 = searched_kind(P, GOBJ_V_C0, t, -1);
    if (s0 || memcmp(&T->c0, &W->c0, sizeof T->c0))
      add_num(E, sp->c0[t], T->c0, s0 ? MARK_OPTIMISED : MARK_START, what);
    int sa[GM_MAX_FOURIER], sbv[GM_MAX_FOURIER];
    for (int i = 0; i < T->nharm; i++) {
      sa[i] = searched_kind(P, GOBJ_V_A, t, i);
      sbv[i] = searched_kind(P, GOBJ_V_B, t, i);
    }
    const int other = T->nharm != W->nharm;
    snprintf(what, sizeof what, "trajectories.joints.%s.a", T->joint);
    add_list(E, sp->a[t], sp->na[t], sp->a_list[t], T->a, W->a, T->nharm, sa, other, what);
    snprintf(what, sizeof what, "trajectories.joints.%s.b", T->joint);
    add_list(E, sp->b[t], sp->nb[t], sp->b_list[t], T->b, W->b, T->nharm, sbv, other, what);
    const double g[2] = {mo->ctrl.kp[t], mo->ctrl.kd[t]}, gw[2] = {was->ctrl.kp[t],
                                                                   was->ctrl.kd[t]};
    for (int k = 0; k < 2; k++) {
      const int sg = searched_kind(P, k ? GOBJ_V_KD : GOBJ_V_KP, t, -1);
      snprintf(what, sizeof what, "controller.joints.%s.%s", T->joint, k ? "kd" : "kp");
      if (sg || memcmp(&g[k], &gw[k], sizeof g[k]))
        add_num(E, k ? sp->kd[t] : sp->kp[t], g[k], sg ? MARK_OPTIMISED : MARK_START, what);
    }
  }
  for (int b = 0; b < mo->nbody; b++) {
    const gm_body *B = &mo->bodies[b], *W = &was->bodies[b];
    if (B->side <= 0 || B->joint != GM_JOINT_PASSIVE)
      continue; /* the legs section's text holds the right leg's copy */
    const double v[3] = {B->spring_k, B->spring_c, B->spring_rest};
    const double w[3] = {W->spring_k, W->spring_c, W->spring_rest};
    static const gobj_kind K[3] = {GOBJ_V_SPRING_K, GOBJ_V_SPRING_C, GOBJ_V_SPRING_REST};
    static const char *const N[3] = {"k", "c", "rest"};
    for (int k = 0; k < 3; k++) {
      const int ss = b == P->ankle_body[0] && searched_kind(P, K[k], -1, -1);
      snprintf(what, sizeof what, "legs: the %s joint's %s", B->joint_name + 2, N[k]);
      if (ss || memcmp(&v[k], &w[k], sizeof v[k]))
        add_num(E, sp->spring[b][k], v[k], ss ? MARK_OPTIMISED : MARK_START, what);
    }
  }
  {
    static const char *const BN[4] = {"kp_pitch", "ki_pitch", "kp_vel", "ki_vel"};
    static const gobj_kind BK[4] = {GOBJ_V_KP_PITCH, GOBJ_V_KI_PITCH, GOBJ_V_KP_VEL,
                                    GOBJ_V_KI_VEL};
    const double v[4] = {mo->ctrl.kp_pitch, mo->ctrl.ki_pitch, mo->ctrl.kp_vel, mo->ctrl.ki_vel};
    const double w[4] = {was->ctrl.kp_pitch, was->ctrl.ki_pitch, was->ctrl.kp_vel,
                         was->ctrl.ki_vel};
    for (int k = 0; k < 4; k++) {
      const int sb2 = searched_kind(P, BK[k], -1, -1);
      snprintf(what, sizeof what, "controller.balance.%s", BN[k]);
      if (sb2 || memcmp(&v[k], &w[k], sizeof v[k]))
        add_num(E, sp->balance[k], v[k], sb2 ? MARK_OPTIMISED : MARK_START, what);
    }
    if (mo->ctrl.enabled != was->ctrl.enabled)
      add_edit(E, sp->balance[4], mo->ctrl.enabled ? "true" : "false", MARK_BALANCE_ON,
               "controller.balance.enabled");
  }
  if (E->missing[0]) {
    snprintf(err, errlen, "%s: %s is not in the file: the optimised model cannot be written",
             P->model.path, E->missing);
    goto out;
  }
  qsort(E->e, (size_t)E->n, sizeof E->e[0], cmp_edit);
  /* the substituted text, then the marks */
  long at[sizeof E->e / sizeof E->e[0]];
  int mk[sizeof E->e / sizeof E->e[0]];
  {
    long pos = 0;
    for (int k = 0; k < E->n; k++) {
      if (E->e[k].start < pos || E->e[k].end < E->e[k].start || (size_t)E->e[k].end > len) {
        snprintf(err, errlen, "%s: two values to write are one text (a YAML alias, *name, "
                 "shares them?): write each out in full to optimise this file", P->model.path);
        goto out;
      }
      sb_add(&body, src + pos, (size_t)(E->e[k].start - pos));
      sb_str(&body, E->e[k].text);
      at[k] = (long)body.n - 1;
      mk[k] = E->e[k].mark;
      pos = E->e[k].end;
    }
    sb_add(&body, src + pos, len - (size_t)pos);
  }
  if (body.oom || !body.p) {
    snprintf(err, errlen, "out of memory");
    goto out;
  }
  {
    /* the file's own line ends (CRLF when its first line has one) */
    const char *nl1 = memchr(src, '\n', len);
    const char *eol = nl1 && nl1 > src && nl1[-1] == '\r' ? "\r\n" : "\n";
    const char *h = header;
    while (h && *h) {
      const char *e = strpbrk(h, "\r\n"); /* YAML's line breaks: each line a comment */
      size_t l = e ? (size_t)(e - h) : strlen(h);
      sb_str(b, "# ");
      sb_add(b, h, l);
      sb_str(b, eol);
      h = e ? e + 1 : h + l;
    }
    sb_str(b, "#");
    sb_str(b, eol);
  }
  mark_lines(b, body.p, body.n, at, mk, E->n);
  if (b->oom || !b->p) {
    snprintf(err, errlen, "out of memory");
    goto out;
  }
  /* read it back: every value the runs used must come back bit for bit */
  if (gm_model_load_mem(path, b->p, b->n, back, e2, sizeof e2)) {
    snprintf(err, errlen, "the written model does not load: %.400s", e2);
    goto out;
  }
  int same = 1;
  for (int t = 0; t < mo->ntraj && same; t++) {
    const gm_trajectory *T = &mo->traj[t], *K = &back->traj[t];
    same = same_back(P, err, errlen, K->c0, T->c0, "%s.c0", T->joint) &&
           same_back(P, err, errlen, back->ctrl.kp[t], mo->ctrl.kp[t], "%s.kp", T->joint) &&
           same_back(P, err, errlen, back->ctrl.kd[t], mo->ctrl.kd[t], "%s.kd", T->joint);
    for (int i = 0; i < T->nharm && same; i++)
      same = same_back(P, err, errlen, i < K->nharm ? K->a[i] : NAN, T->a[i], "%s.a%d",
                       T->joint, i + 1) &&
             same_back(P, err, errlen, i < K->nharm ? K->b[i] : NAN, T->b[i], "%s.b%d",
                       T->joint, i + 1);
  }
  for (int bb = 0; bb < mo->nbody && same; bb++) {
    const gm_body *B = &mo->bodies[bb], *K = &back->bodies[bb];
    same = same_back(P, err, errlen, K->spring_k, B->spring_k, "%s.k", B->joint_name) &&
           same_back(P, err, errlen, K->spring_c, B->spring_c, "%s.c", B->joint_name) &&
           same_back(P, err, errlen, K->spring_rest, B->spring_rest, "%s.rest", B->joint_name);
  }
  if (!same ||
      !same_back(P, err, errlen, back->ctrl.kp_pitch, mo->ctrl.kp_pitch, "kp_pitch") ||
      !same_back(P, err, errlen, back->ctrl.ki_pitch, mo->ctrl.ki_pitch, "ki_pitch") ||
      !same_back(P, err, errlen, back->ctrl.kp_vel, mo->ctrl.kp_vel, "kp_vel") ||
      !same_back(P, err, errlen, back->ctrl.ki_vel, mo->ctrl.ki_vel, "ki_vel"))
    goto out;
  if (back->ctrl.enabled != mo->ctrl.enabled) {
    snprintf(err, errlen, "%s: controller.balance.enabled could not be written",
             P->model.path);
    goto out;
  }
  rc = 0;
out:
  free(body.p);
  free(src);
  free(mo);
  free(back);
  free(was);
  free(sp);
  free(E);
  return rc;
}

int gobj_write_model(const gobj_problem *P, const double *x, const char *path,
                     const char *header, char *err, size_t errlen)
{
  sbuf b = {0};
  int rc = -1;
  if (model_text(P, x, path, header, &b, err, errlen))
    goto out;
  gu_out o;
  if (gu_out_open(&o, path)) {
    snprintf(err, errlen, "%s: %s", path, strerror(errno));
    goto out;
  }
  fwrite(b.p, 1, b.n, o.f);
  if (gu_out_commit(&o)) {
    snprintf(err, errlen, "%s: %s", path, strerror(errno));
    goto out;
  }
  rc = 0;
out:
  free(b.p);
  return rc;
}

int gobj_check_writable(const gobj_problem *P, char *err, size_t errlen)
{
  /* every searched value moved a little (by one ulp toward 0, inside its
     range; a 0 to 2^-20, a normal number the reader takes): each must be found
     in the text, written and read back */
  double x[GOBJ_MAXVAR];
  for (int i = 0; i < P->n; i++)
    x[i] = P->x0[i] != 0.0 ? nextafter(P->x0[i], 0.0) : 0x1p-20;
  sbuf b = {0};
  const int rc = model_text(P, x, P->model.path, "check", &b, err, errlen);
  free(b.p);
  return rc;
}
