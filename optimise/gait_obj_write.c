/* gait_obj_write.c — the optimised model file: the input file's text with the
 * searched values substituted line by line, read back and checked (gait_obj.h). */
#include <errno.h>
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

static const char *skip_ws(const char *s)
{
  while (*s == ' ' || *s == '\t')
    s++;
  return s;
}

/* Does the line (after indentation, an optional "- ") start with key ":"? */
static int is_key(const char *s, const char *key)
{
  s = skip_ws(s);
  size_t k = strlen(key);
  return !strncmp(s, key, k) && s[k] == ':';
}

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

int gobj_write_model(const gobj_problem *P, const double *x, const char *path,
                     const char *header, char *err, size_t errlen)
{
  gm_model *mo = malloc(sizeof *mo), *back = malloc(sizeof *back);
  size_t len = 0;
  char *src = gu_read_file(P->model.path, &len);
  sbuf b = {0};
  int rc = -1;
  if (!mo || !back) {
    snprintf(err, errlen, "out of memory");
    goto out;
  }
  if (!src) {
    snprintf(err, errlen, "%s: %s", P->model.path, strerror(errno));
    goto out;
  }
  gobj_apply(P, x, mo);
  /* which values to substitute */
  int sub_traj[GM_MAX_TRAJ] = {0}, sub_spring = 0, sub_gain[GM_MAX_TRAJ] = {0}, sub_bal = 0;
  for (int i = 0; i < P->n; i++) {
    const gobj_var *v = &P->var[i];
    if (v->kind <= GOBJ_V_B)
      sub_traj[v->traj] = 1;
    else if (v->kind <= GOBJ_V_SPRING_REST)
      sub_spring = 1;
    else if (v->kind <= GOBJ_V_KD)
      sub_gain[v->traj] = 1;
    else
      sub_bal = 1;
  }
  /* header */
  {
    const char *h = header;
    while (h && *h) {
      const char *e = strpbrk(h, "\r\n"); /* YAML's line breaks: each line a comment */
      size_t l = e ? (size_t)(e - h) : strlen(h);
      sb_str(&b, "# ");
      sb_add(&b, h, l);
      sb_str(&b, "\n");
      h = e ? e + 1 : h + l;
    }
    sb_str(&b, "#\n");
  }
  char section[64] = "", sub[64] = "";
  int cur_traj = -1, in_ankle = 0;
  const char *line = src;
  char num[40];
  while (*line) {
    const char *eol = strchr(line, '\n');
    size_t l = eol ? (size_t)(eol - line) : strlen(line);
    char ln[1024];
    if (l >= sizeof ln) {
      snprintf(err, errlen, "%s: a line longer than %zu characters", P->model.path,
               sizeof ln - 1);
      goto out;
    }
    memcpy(ln, line, l);
    ln[l] = 0;
    line = eol ? eol + 1 : line + l;
    const char *s = skip_ws(ln);
    const int indent = (int)(s - ln);
    int replaced = 0;
    if (*s && *s != '#') {
      if (indent == 0) {
        sscanf(s, "%63[^:]", section);
        sub[0] = 0;
        cur_traj = -1;
        in_ankle = 0;
      } else if (indent == 2) {
        sscanf(s, "%63[^:]", sub);
        cur_traj = -1;
      }
      if (!strcmp(section, "trajectories") && !strcmp(sub, "joints") && indent == 4) {
        char jn[GM_NAME_MAX] = "";
        sscanf(s, "%47[^:]", jn);
        cur_traj = gm_model_traj(&P->model, jn);
      }
      const char *ind = ln;
      char pre[128];
      snprintf(pre, sizeof pre, "%.*s", indent < 100 ? indent : 100, ind);
      if (!strcmp(section, "trajectories") && cur_traj >= 0 && sub_traj[cur_traj] &&
          indent > 4) {
        const gm_trajectory *T = &mo->traj[cur_traj];
        if (is_key(s, "c0")) {
          fmt_exact(num, sizeof num, T->c0);
          sb_str(&b, pre);
          sb_str(&b, "c0: ");
          sb_str(&b, num);
          replaced = 1;
        } else if (is_key(s, "a") || is_key(s, "b")) {
          sb_str(&b, pre);
          sb_str(&b, s[0] == 'a' ? "a: " : "b: ");
          emit_list(&b, s[0] == 'a' ? T->a : T->b, T->nharm);
          replaced = 1;
        }
      }
      if (!strcmp(section, "legs") && sub_spring) {
        if (strstr(s, "name:"))
          in_ankle = strstr(s, "name: ankle") != NULL;
        const gm_body *B = &mo->bodies[P->ankle_body[0]];
        const char *keys[3] = {"k", "c", "rest"};
        const double vals[3] = {B->spring_k, B->spring_c, B->spring_rest};
        for (int k = 0; k < 3 && in_ankle && !replaced; k++)
          if (is_key(s, keys[k])) {
            fmt_exact(num, sizeof num, vals[k]);
            sb_str(&b, pre);
            sb_str(&b, keys[k]);
            sb_str(&b, ": ");
            sb_str(&b, num);
            replaced = 1;
          }
      }
      if (!strcmp(section, "controller") && !strcmp(sub, "joints") && indent == 4) {
        char jn[GM_NAME_MAX] = "";
        sscanf(s, "%47[^:]", jn);
        const int t = gm_model_traj(&P->model, jn);
        if (t >= 0 && sub_gain[t]) {
          char n2[40];
          fmt_exact(num, sizeof num, mo->ctrl.kp[t]);
          fmt_exact(n2, sizeof n2, mo->ctrl.kd[t]);
          sb_str(&b, pre);
          sb_str(&b, jn);
          sb_str(&b, ": {kp: ");
          sb_str(&b, num);
          sb_str(&b, ", kd: ");
          sb_str(&b, n2);
          sb_str(&b, "}");
          replaced = 1;
        }
      }
      if (!strcmp(section, "controller") && !strcmp(sub, "balance") && sub_bal && indent == 4) {
        const char *keys[5] = {"kp_pitch", "ki_pitch", "kp_vel", "ki_vel", "enabled"};
        const double vals[4] = {mo->ctrl.kp_pitch, mo->ctrl.ki_pitch, mo->ctrl.kp_vel,
                                mo->ctrl.ki_vel};
        const gobj_kind kinds[4] = {GOBJ_V_KP_PITCH, GOBJ_V_KI_PITCH, GOBJ_V_KP_VEL,
                                    GOBJ_V_KI_VEL};
        for (int k = 0; k < 5 && !replaced; k++) {
          int searched = k == 4;
          for (int i = 0; i < P->n && !searched; i++)
            searched = P->var[i].kind == kinds[k];
          if (searched && is_key(s, keys[k])) {
            sb_str(&b, pre);
            sb_str(&b, keys[k]);
            sb_str(&b, ": ");
            if (k == 4) {
              sb_str(&b, mo->ctrl.enabled ? "true" : "false");
            } else {
              fmt_exact(num, sizeof num, vals[k]);
              sb_str(&b, num);
            }
            replaced = 1;
          }
        }
      }
    }
    if (replaced)
      sb_str(&b, "   # optimised");
    else
      sb_add(&b, ln, l);
    sb_str(&b, "\n");
  }
  if (b.oom || !b.p) {
    snprintf(err, errlen, "out of memory");
    goto out;
  }
  /* read it back: every searched value must come back bit for bit */
  char e2[512];
  if (gm_model_load_mem(path, b.p, b.n, back, e2, sizeof e2)) {
    snprintf(err, errlen, "the written model does not load: %.400s", e2);
    goto out;
  }
  {
    gobj_problem *Q = malloc(sizeof *Q);
    if (!Q) {
      snprintf(err, errlen, "out of memory");
      goto out;
    }
    memcpy(Q, P, sizeof *Q);
    memcpy(&Q->model, back, sizeof *back);
    double xb[GOBJ_MAXVAR];
    /* values of the searched fields in the reloaded model */
    for (int i = 0; i < P->n; i++) {
      const gobj_var *v = &P->var[i];
      const gm_trajectory *T = v->traj >= 0 ? &back->traj[v->traj] : NULL;
      const gm_body *B = P->ankle_body[0] >= 0 ? &back->bodies[P->ankle_body[0]] : NULL;
      const gm_body *B2 = P->ankle_body[1] >= 0 ? &back->bodies[P->ankle_body[1]] : NULL;
      double val = 0;
      int ok2 = 1;
      switch (v->kind) {
      case GOBJ_V_C0: val = T->c0; break;
      case GOBJ_V_A: val = v->harm < T->nharm ? T->a[v->harm] : 0.0; break;
      case GOBJ_V_B: val = v->harm < T->nharm ? T->b[v->harm] : 0.0; break;
      case GOBJ_V_SPRING_K: val = B->spring_k; ok2 = !B2 || B2->spring_k == val; break;
      case GOBJ_V_SPRING_C: val = B->spring_c; ok2 = !B2 || B2->spring_c == val; break;
      case GOBJ_V_SPRING_REST: val = B->spring_rest; ok2 = !B2 || B2->spring_rest == val; break;
      case GOBJ_V_KP: val = back->ctrl.kp[v->traj]; break;
      case GOBJ_V_KD: val = back->ctrl.kd[v->traj]; break;
      case GOBJ_V_KP_PITCH: val = back->ctrl.kp_pitch; break;
      case GOBJ_V_KI_PITCH: val = back->ctrl.ki_pitch; break;
      case GOBJ_V_KP_VEL: val = back->ctrl.kp_vel; break;
      case GOBJ_V_KI_VEL: val = back->ctrl.ki_vel; break;
      }
      xb[i] = val;
      if (!ok2 || memcmp(&xb[i], &x[i], sizeof(double))) {
        free(Q);
        snprintf(err, errlen,
                 "%s: the model file's layout was not understood: %s reads back as %.17g, "
                 "not %.17g",
                 P->model.path, v->name, xb[i], x[i]);
        goto out;
      }
    }
    free(Q);
    if (back->ctrl.enabled != mo->ctrl.enabled) {
      snprintf(err, errlen, "%s: controller.balance.enabled could not be written",
               P->model.path);
      goto out;
    }
  }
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
  free(src);
  free(mo);
  free(back);
  return rc;
}
