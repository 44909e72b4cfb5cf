/* gen_cfile.c — emit generated/<name>.{h,c} from a derived model. */
#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "gen_cfile.h"
#include "gen_desc.h"
#include "gen_emit.h"
#include "gu_util.h"

/* Input arrays, in signature order. */
enum { IN_Q = 1, IN_QD = 2, IN_QDD = 4, IN_P = 8, IN_TAU = 16, IN_F = 32 };
static const char *const in_names[GEN_NFAMILY] = {"q", "qd", "qdd", "p", "tau", "f"};

/* How an output array is laid out from the roots of a gen_output. */
enum { LAY_DENSE = 0, LAY_CSC };

typedef struct fn_out {
  const char *array;
  gen_output kind;
  int layout;
} fn_out;

typedef struct fn_spec {
  const char *suffix;  /* function name after "<name>_" */
  unsigned in;         /* IN_* mask */
  int nout;
  fn_out out[10];
  const char *doc;     /* one-line comment for the header */
} fn_spec;

static const fn_spec fns[] = {
  {"params", IN_P, 1, {{"pd", GEN_OUT_PARAMS, LAY_DENSE}},
   "pd [np - np_model] derived parameters from p [np_model]; pd = p + np_model"},
  {"mass", IN_Q | IN_P, 1, {{"M", GEN_OUT_M, LAY_DENSE}},
   "M [nq*nq] mass matrix, row-major, both triangles"},
  {"bias", IN_Q | IN_QD | IN_P, 1, {{"bias", GEN_OUT_BIAS, LAY_DENSE}},
   "bias [nq] velocity-product and gravity terms"},
  {"genforce", IN_Q | IN_P | IN_TAU | IN_F, 1, {{"Q", GEN_OUT_Q, LAY_DENSE}},
   "Q [nq] = tau + Jc^T f"},
  {"contact_pos", IN_Q | IN_P, 1, {{"pos", GEN_OUT_CPOS, LAY_DENSE}},
   "pos [2 nc] contact-point positions (x, y per point)"},
  {"contact_vel", IN_Q | IN_QD | IN_P, 1, {{"vel", GEN_OUT_CVEL, LAY_DENSE}},
   "vel [2 nc] contact-point velocities"},
  {"contact_jac", IN_Q | IN_P, 1, {{"J", GEN_OUT_CJAC, LAY_DENSE}},
   "J [2 nc * nq] d pos / d q, row-major"},
  {"contact_dvel", IN_Q | IN_QD | IN_P, 1, {{"D", GEN_OUT_CDVEL, LAY_DENSE}},
   "D [2 nc * nq] d vel / d q, row-major"},
  {"contact_all", IN_Q | IN_QD | IN_P, 4,
   {{"pos", GEN_OUT_CPOS, LAY_DENSE}, {"vel", GEN_OUT_CVEL, LAY_DENSE},
    {"J", GEN_OUT_CJAC, LAY_DENSE}, {"D", GEN_OUT_CDVEL, LAY_DENSE}},
   "contact_pos, contact_vel, contact_jac and contact_dvel in one call"},
  {"bodies", IN_Q | IN_QD | IN_P, 2,
   {{"X", GEN_OUT_BODYX, LAY_DENSE}, {"V", GEN_OUT_BODYV, LAY_DENSE}},
   "X [3 nbody] COM x, y, angle; V [3 nbody] COM vx, vy, angular velocity"},
  {"com", IN_Q | IN_QD | IN_P, 1, {{"c", GEN_OUT_COM, LAY_DENSE}},
   "c [4] whole-body COM x, y, vx, vy"},
  {"frames", IN_Q | IN_P, 1, {{"F", GEN_OUT_FRAMES, LAY_DENSE}},
   "F [3 nframe] frame origin x, y and angle of every model body"},
  {"energy", IN_Q | IN_QD | IN_P, 1, {{"E", GEN_OUT_ENERGY, LAY_DENSE}},
   "E [2] kinetic, potential energy"},
  {"momentum", IN_Q | IN_QD | IN_P, 1, {{"h", GEN_OUT_MOMENTUM, LAY_DENSE}},
   "h [3] linear momentum x, y; angular momentum about the COM"},
  {"weld", IN_Q | IN_QD | IN_QDD | IN_P | IN_F, 1, {{"tw", GEN_OUT_WELD, LAY_DENSE}},
   "tw [nweld] torque each reaction weld exerts on its child body (CCW +)"},
  {"residual", IN_Q | IN_QD | IN_QDD | IN_P | IN_TAU | IN_F, 1,
   {{"R", GEN_OUT_R, LAY_DENSE}}, "R [nq] = M qdd + bias - tau - Jc^T f"},
  {"residual_jac", IN_Q | IN_QD | IN_QDD | IN_P | IN_TAU | IN_F, 3,
   {{"R", GEN_OUT_R, LAY_DENSE}, {"dRdq", GEN_OUT_DRDQ, LAY_CSC},
    {"dRdqd", GEN_OUT_DRDQD, LAY_CSC}},
   "R [nq]; dRdq [dRdq_nnz], dRdqd [dRdqd_nnz] in CSC order"},
  {"newton", IN_Q | IN_QD | IN_QDD | IN_P | IN_TAU | IN_F, 4,
   {{"R", GEN_OUT_R, LAY_DENSE}, {"dRdq", GEN_OUT_DRDQ, LAY_CSC},
    {"dRdqd", GEN_OUT_DRDQD, LAY_CSC}, {"M", GEN_OUT_M, LAY_DENSE}},
   "residual_jac plus M [nq*nq] (= dR/dqdd)"},
  {"fwd", IN_Q | IN_QD | IN_P | IN_TAU | IN_F, 1, {{"qdd", GEN_OUT_FWD, LAY_DENSE}},
   "qdd [nq] = M^-1 (tau + Jc^T f - bias)"},
  {"plant", IN_Q | IN_QD | IN_P, 10,
   {{"M", GEN_OUT_M, LAY_DENSE}, {"bias", GEN_OUT_BIAS, LAY_DENSE},
    {"pos", GEN_OUT_CPOS, LAY_DENSE}, {"vel", GEN_OUT_CVEL, LAY_DENSE},
    {"J", GEN_OUT_CJAC, LAY_DENSE}, {"D", GEN_OUT_CDVEL, LAY_DENSE},
    {"X", GEN_OUT_BODYX, LAY_DENSE}, {"V", GEN_OUT_BODYV, LAY_DENSE},
    {"c", GEN_OUT_COM, LAY_DENSE}, {"E", GEN_OUT_ENERGY, LAY_DENSE}},
   "mass, bias, contact_all, bodies, com and energy in one call"},
  {"plant_step", IN_Q | IN_QD | IN_P, 8,
   {{"M", GEN_OUT_M, LAY_DENSE}, {"bias", GEN_OUT_BIAS, LAY_DENSE},
    {"pos", GEN_OUT_CPOS, LAY_DENSE}, {"vel", GEN_OUT_CVEL, LAY_DENSE},
    {"J", GEN_OUT_CJAC, LAY_DENSE}, {"X", GEN_OUT_BODYX, LAY_DENSE},
    {"V", GEN_OUT_BODYV, LAY_DENSE}, {"c", GEN_OUT_COM, LAY_DENSE}},
   "plant without D and E: what a residual evaluation needs"},
};
#define NFNS ((int)(sizeof fns / sizeof fns[0]))

const char *gen_cfile_name_why(const char *s)
{
  static const char *const keywords[] = {
    "auto", "break", "case", "char", "const", "continue", "default", "do", "double", "else",
    "enum", "extern", "float", "for", "goto", "if", "inline", "int", "long", "register",
    "restrict", "return", "short", "signed", "sizeof", "static", "struct", "switch",
    "typedef", "union", "unsigned", "void", "volatile", "while", "main"};
  static const char *const headers[] = {
    "assert", "complex", "ctype", "errno", "fenv", "float", "inttypes", "iso646", "limits",
    "locale", "math", "setjmp", "signal", "stdalign", "stdarg", "stdatomic", "stdbool",
    "stddef", "stdint", "stdio", "stdlib", "stdnoreturn", "string", "tgmath", "threads",
    "time", "uchar", "wchar", "wctype",
    /* glibc's and POSIX's, which the standard ones include (features.h) or a
       user's file may */
    "features", "alloca", "endian", "byteswap", "unistd", "fcntl", "pthread", "sched",
    "strings", "dirent", "dlfcn", "getopt", "libgen", "malloc", "memory", "poll", "pwd",
    "grp", "regex", "semaphore", "spawn", "syslog", "termios", "utime", "glob", "fnmatch",
    "iconv", "langinfo", "monetary", "netdb", "search", "wordexp", "error", "execinfo",
    "values", "link", "elf", "sysexits", "ucontext", "mqueue", "nl_types", "aio", "cpio",
    "tar", "utmp", "utmpx", "ulimit", "stdc"};
  const size_t n = strlen(s);
  if (n == 0)
    return "an empty name";
  if (n > GM_NAME_MAX - 8)
    return "longer than the 40 characters the generated code's identifiers take";
  if (!(isalpha((unsigned char)s[0])))
    return "not a C identifier starting with a letter";
  for (size_t i = 0; i < n; i++)
    if (!(isalnum((unsigned char)s[i]) || s[i] == '_'))
      return "not a C identifier (letters, digits and _ only)";
  for (size_t i = 0; i < sizeof keywords / sizeof *keywords; i++)
    if (!strcmp(s, keywords[i]))
      return "a C keyword (or main)";
  for (size_t i = 0; i < sizeof headers / sizeof *headers; i++)
    if (!strcmp(s, headers[i]))
      return "the name of a standard C or system header, which DIR/<name>.h would hide";
  if (!strcmp(s, "gen") || !strncmp(s, "gen_", 4))
    return "the generator's own prefix (gen_desc.h, gen_math.h, the gen_desc type)";
  return NULL;
}

int gen_cfile_name_ok(const char *s) { return gen_cfile_name_why(s) == NULL; }

/* s for a C comment ("*" "/" would end it) and a C string literal (quotes,
 * backslashes, control characters and trigraph question marks escaped). */
static void c_comment_text(char *out, size_t n, const char *s)
{
  size_t k = 0;
  for (; *s && k + 3 < n; s++) {
    if (s[0] == '*' && s[1] == '/') {
      out[k++] = '*';
      out[k++] = ' ';
      continue;
    }
    out[k++] = (unsigned char)*s < 0x20 || *s == 0x7f ? '?' : *s;
  }
  out[k] = 0;
}

static void c_string_text(char *out, size_t n, const char *s)
{
  size_t k = 0;
  for (; *s && k + 5 < n; s++) {
    const unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\' || c == '?') {
      out[k++] = '\\';
      out[k++] = (char)c;
    } else if (c < 0x20 || c == 0x7f)
      k += (size_t)snprintf(out + k, n - k, "\\%03o", c);
    else
      out[k++] = (char)c;
  }
  out[k] = 0;
}

/* A square sparsity pattern in CSC order from a dense row-major root array. */
typedef struct pattern {
  int n, nnz;
  int *colptr, *rowind;
  gen_id *vals; /* [nnz] roots in CSC order */
} pattern;

static void pattern_build(pattern *p, const gen_graph *g, const gen_id *dense, int n)
{
  p->n = n;
  p->colptr = calloc((size_t)n + 1, sizeof(int));
  p->rowind = calloc((size_t)n * n + 1, sizeof(int));
  p->vals = calloc((size_t)n * n + 1, sizeof(gen_id));
  if (!p->colptr || !p->rowind || !p->vals) {
    fprintf(stderr, "gen_cfile: out of memory\n");
    abort();
  }
  int k = 0;
  for (int j = 0; j < n; j++) {
    p->colptr[j] = k;
    for (int i = 0; i < n; i++) {
      gen_id id = dense[i * n + j];
      if (gen_is_const(g, id, 0.0))
        continue;
      p->rowind[k] = i;
      p->vals[k] = id;
      k++;
    }
  }
  p->colptr[n] = k;
  p->nnz = k;
}

static void pattern_free(pattern *p)
{
  free(p->colptr);
  free(p->rowind);
  free(p->vals);
}

/* "void <name>_<suffix>(const double *restrict q, ..., double *restrict M)",
 * wrapped before 90 columns with continuation lines indented under the '('. */
static void signature(char *buf, size_t len, const char *name, const fn_spec *fs)
{
  const char *args[GEN_NFAMILY + 10];
  char outs[10][48];
  static const char *const in_decl[GEN_NFAMILY] = {
    "const double *restrict q", "const double *restrict qd", "const double *restrict qdd",
    "const double *restrict p", "const double *restrict tau", "const double *restrict f"};
  int na = 0;
  for (int f = 0; f < GEN_NFAMILY; f++)
    if (fs->in & (1u << f))
      args[na++] = in_decl[f];
  for (int o = 0; o < fs->nout; o++) {
    snprintf(outs[o], sizeof outs[o], "double *restrict %s", fs->out[o].array);
    args[na++] = outs[o];
  }
  size_t k = (size_t)snprintf(buf, len, "void %s_%s(", name, fs->suffix);
  size_t indent = k, col = k;
  for (int i = 0; i < na; i++) {
    size_t w = strlen(args[i]) + 1; /* the argument and its "," or ")" */
    if (i > 0) {
      if (col + 1 + w > 90) {
        k += (size_t)snprintf(buf + k, len - k, ",\n%*s", (int)indent, "");
        col = indent;
      } else {
        k += (size_t)snprintf(buf + k, len - k, ", ");
        col += 2;
      }
    }
    k += (size_t)snprintf(buf + k, len - k, "%s", args[i]);
    col += strlen(args[i]);
  }
  snprintf(buf + k, len - k, ")");
}

static int fn_present(const gen_mech *s, const fn_spec *fs)
{
  if (!strcmp(fs->suffix, "weld"))
    return s->L.nweld > 0;
  return 1;
}

static void upper_ident(char *dst, size_t len, const char *src)
{
  size_t i = 0;
  for (; src[i] && i + 1 < len; i++) {
    unsigned char ch = (unsigned char)src[i];
    dst[i] = isalnum(ch) ? (char)toupper(ch) : '_';
  }
  dst[i] = '\0';
}

static void put_strings(FILE *c, const char *var, const char *const *names, int n,
                        size_t stride, const char *base)
{
  fprintf(c, "static const char *const %s[%d] = {", var, n > 0 ? n : 1);
  for (int i = 0; i < n; i++) {
    const char *s = names ? names[i] : base + (size_t)i * stride;
    fprintf(c, "%s\"%s\"", i ? ", " : "", s);
  }
  if (n == 0)
    fputs("\"\"", c);
  fputs("};\n", c);
}

static void put_ints(FILE *c, const char *var, const int *v, int n)
{
  fprintf(c, "static const int %s[%d] = {", var, n > 0 ? n : 1);
  for (int i = 0; i < n; i++)
    fprintf(c, "%s%d", i == 0 ? "" : (i % 16 == 0 ? ",\n  " : ", "), v[i]);
  if (n == 0)
    fputs("0", c);
  fputs("};\n", c);
}

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, errlen, fmt, ap);
  va_end(ap);
  return -1;
}

int gen_cfile_emit(const gen_mech *s, const gen_cfile_opts *o, FILE *h, FILE *c, char *err,
                   size_t errlen)
{
  const gen_layout *L = &s->L;
  const gm_model *m = s->m;
  const gen_graph *g = s->g;
  const int n = s->n, nc = s->nc;
  const char *name = o->name;
  if (!gen_cfile_name_ok(name))
    return fail(err, errlen, "'%s' is not a usable C name for the generated code", name);
  for (int k = 0; k < GEN_NOUT; k++)
    if (s->len[k] == 0 && k != GEN_OUT_WELD && k != GEN_OUT_PARAMS && !(nc == 0 && (k == GEN_OUT_CPOS ||
        k == GEN_OUT_CVEL || k == GEN_OUT_CJAC || k == GEN_OUT_CDVEL)))
      return fail(err, errlen, "output %s was not built (pass missing)", gen_output_names[k]);
  uint64_t shash = gen_layout_hash(m, L);
  char up[GM_NAME_MAX + 8];
  upper_ident(up, sizeof up, name);

  pattern pm, pq, pqd;
  pattern_build(&pm, g, s->out[GEN_OUT_M], n);
  pattern_build(&pq, g, s->out[GEN_OUT_DRDQ], n);
  pattern_build(&pqd, g, s->out[GEN_OUT_DRDQD], n);

  /* Stamp, shared by both files. */
  char file_c[600], file_s[1200], mname_c[GM_NAME_MAX + 8];
  c_comment_text(file_c, sizeof file_c, o->model_file);
  c_string_text(file_s, sizeof file_s, o->model_file);
  c_comment_text(mname_c, sizeof mname_c, m->name);
  char stamp[1024];
  snprintf(stamp, sizeof stamp,
           " * Generated by %s from %s (file hash %016" PRIx64 ");\n"
           " * structure hash %016" PRIx64 "; parameters %s.\n"
           " * DO NOT EDIT: regenerate with `gait generate <model> -o generated%s`\n"
           " * (the build does it; `cmake --build <dir> --target update-generated`\n"
           " * refreshes the checked-in copies).\n",
           GEN_VERSION, file_c, m->file_hash, shash,
           s->baked ? "baked in (p is ignored)" : "symbolic (passed in p)",
           s->baked ? " --bake" : "");

  /* ---- header ---- */
  fprintf(h, "/* %s.h — equations of motion of model \"%s\" (gen_desc.h explains them).\n",
          name, mname_c);
  fputs(stamp, h);
  /* the guard in a namespace of its own: GEN_<NAME>_H would be gen_desc.h's
     for a model named desc */
  fprintf(h, " */\n#ifndef GEN_MODEL_%s_H\n#define GEN_MODEL_%s_H\n\n#include \"gen_desc.h\"\n\n",
          up, up);
  const int np = L->np + s->np_derived;
  fprintf(h, "#define %s_NQ %d\n#define %s_NP %d\n#define %s_NP_MODEL %d\n", up, n, up,
          np, up, L->np);
  fprintf(h, "#define %s_NCONTACT %d\n", up, nc);
  fprintf(h, "#define %s_NBODY %d\n#define %s_NFRAME %d\n#define %s_NWELD %d\n", up,
          L->nbody, up, m->nbody, up, L->nweld);
  fprintf(h, "#define %s_DRDQ_NNZ %d\n#define %s_DRDQD_NNZ %d\n#define %s_M_NNZ %d\n\n", up,
          pq.nnz, up, pqd.nnz, up, pm.nnz);
  fputs("/* Coordinate indices (q, qd, qdd, tau). */\n", h);
  for (int i = 0; i < n; i++) {
    char id[GM_NAME_MAX + 8];
    upper_ident(id, sizeof id, L->q_names[i]);
    fprintf(h, "#define %s_Q_%s %d\n", up, id, i);
  }
  fputs("/* Contact indices (pos, vel and f hold 2 entries per contact). */\n", h);
  for (int k = 0; k < nc; k++) {
    char id[GM_NAME_MAX + 8];
    upper_ident(id, sizeof id, m->contacts[k].name);
    fprintf(h, "#define %s_C_%s %d\n", up, id, k);
  }
  fputs("\n", h);
  char sig[1024];
  for (int k = 0; k < NFNS; k++) {
    if (!fn_present(s, &fns[k]))
      continue;
    signature(sig, sizeof sig, name, &fns[k]);
    fprintf(h, "/* %s */\n%s;\n", fns[k].doc, sig);
  }
  fprintf(h, "\nextern const gen_desc %s_desc;\n\n#endif\n", name);

  /* ---- source ---- */
  fprintf(c, "/* %s.c — equations of motion of model \"%s\" (see %s.h).\n", name, m->name,
          name);
  fputs(stamp, c);
  fprintf(c, " */\n#include <math.h>\n\n#include \"gen_math.h\"\n#include \"%s.h\"\n\n", name);

  const char *fam[GEN_NFAMILY];
  for (int k = 0; k < NFNS; k++) {
    const fn_spec *fs = &fns[k];
    if (!fn_present(s, fs))
      continue;
    for (int f = 0; f < GEN_NFAMILY; f++)
      fam[f] = (fs->in & (1u << f)) ? in_names[f] : NULL;
    /* Baked code has no parameter left; p stays in the signature (the
       emitter marks it unused) so baked and symbolic descriptors agree. */
    gen_emit_out outs[10];
    for (int j = 0; j < fs->nout; j++) {
      const fn_out *fo = &fs->out[j];
      outs[j].array = fo->array;
      outs[j].skip_zero = 0;
      if (fo->layout == LAY_CSC) {
        const pattern *pp = fo->kind == GEN_OUT_DRDQ ? &pq : &pqd;
        outs[j].roots = pp->vals;
        outs[j].n = pp->nnz;
      } else {
        outs[j].roots = s->out[fo->kind];
        outs[j].n = s->len[fo->kind];
      }
    }
    signature(sig, sizeof sig, name, fs);
    fprintf(c, "/* %s */\n", fs->doc);
    if (gen_emit_function(c, g, sig, fam, GEN_NFAMILY, outs, fs->nout) != 0) {
      pattern_free(&pm);
      pattern_free(&pq);
      pattern_free(&pqd);
      return fail(err, errlen, "emitting %s_%s failed (see above)", name, fs->suffix);
    }
    fputs("\n", c);
  }

  /* Name tables and patterns. */
  {
    const char *qn[GEN_MAXQ], *cn[GM_MAX_CONTACTS], *bn[GM_MAX_BODIES],
        *wn[GM_MAX_BODIES];
    int cb[GM_MAX_CONTACTS], wf[GM_MAX_BODIES];
    for (int i = 0; i < n; i++)
      qn[i] = L->q_names[i];
    for (int k = 0; k < nc; k++) {
      cn[k] = m->contacts[k].name;
      cb[k] = L->frame_body[m->contacts[k].body];
    }
    for (int d = 0; d < L->nbody; d++)
      bn[d] = m->bodies[L->body_frame[d]].name;
    for (int w = 0; w < L->nweld; w++) {
      wn[w] = m->bodies[L->weld_frame[w]].joint_name;
      wf[w] = L->weld_frame[w];
    }
    put_strings(c, "q_names", qn, n, 0, NULL);
    put_ints(c, "q_body", L->q_frame, n);
    fprintf(c, "static const char *const p_names[%d] = {", np);
    for (int i = 0; i < np; i++) {
      if (i < L->np)
        fprintf(c, "%s\"%s\"", i ? ",\n  " : "\n  ", L->p_names[i]);
      else
        fprintf(c, "%s\"derived.%d\"", i % 8 == 0 ? ",\n  " : ", ", i - L->np);
    }
    fputs("};\n", c);
    put_strings(c, "contact_names", cn, nc, 0, NULL);
    put_ints(c, "contact_body", cb, nc);
    put_strings(c, "body_names", bn, L->nbody, 0, NULL);
    put_ints(c, "body_frame", L->body_frame, L->nbody);
    put_ints(c, "frame_body", L->frame_body, m->nbody);
    put_strings(c, "weld_names", wn, L->nweld, 0, NULL);
    put_ints(c, "weld_frame", wf, L->nweld);
    put_ints(c, "M_colptr", pm.colptr, n + 1);
    put_ints(c, "M_rowind", pm.rowind, pm.nnz);
    put_ints(c, "dRdq_colptr", pq.colptr, n + 1);
    put_ints(c, "dRdq_rowind", pq.rowind, pq.nnz);
    put_ints(c, "dRdqd_colptr", pqd.colptr, n + 1);
    put_ints(c, "dRdqd_rowind", pqd.rowind, pqd.nnz);
  }

  fprintf(c, "\nconst gen_desc %s_desc = {\n", name);
  fprintf(c, "  .name = \"%s\",\n  .model_file = \"%s\",\n  .generator_version = \"%s\",\n",
          name, file_s, GEN_VERSION);
  fprintf(c, "  .file_hash = UINT64_C(0x%016" PRIx64 "),\n", m->file_hash);
  fprintf(c, "  .structure_hash = UINT64_C(0x%016" PRIx64 "),\n", shash);
  fprintf(c, "  .abi = %d,\n  .baked = %d,\n", GEN_DESC_ABI, s->baked);
  fprintf(c, "  .nq = %d,\n  .nroot = %d,\n  .np = %d,\n  .np_model = %d,\n", n, L->nroot,
          np, L->np);
  fprintf(c, "  .ncontact = %d,\n", nc);
  fprintf(c, "  .nbody = %d,\n  .nframe = %d,\n  .nweld = %d,\n", L->nbody, m->nbody,
          L->nweld);
  fputs("  .q_names = q_names,\n  .q_body = q_body,\n  .p_names = p_names,\n"
        "  .contact_names = contact_names,\n  .contact_body = contact_body,\n"
        "  .body_names = body_names,\n  .body_frame = body_frame,\n"
        "  .frame_body = frame_body,\n  .weld_names = weld_names,\n"
        "  .weld_frame = weld_frame,\n", c);
  fprintf(c, "  .M_nnz = %d,\n  .M_colptr = M_colptr,\n  .M_rowind = M_rowind,\n", pm.nnz);
  fprintf(c, "  .dRdq_nnz = %d,\n  .dRdq_colptr = dRdq_colptr,\n  .dRdq_rowind = dRdq_rowind,\n",
          pq.nnz);
  fprintf(c, "  .dRdqd_nnz = %d,\n  .dRdqd_colptr = dRdqd_colptr,\n"
             "  .dRdqd_rowind = dRdqd_rowind,\n", pqd.nnz);
  for (int k = 0; k < NFNS; k++) {
    if (fn_present(s, &fns[k]))
      fprintf(c, "  .%s = %s_%s,\n", fns[k].suffix, name, fns[k].suffix);
    else
      fprintf(c, "  .%s = 0,\n", fns[k].suffix);
  }
  fputs("};\n", c);
  pattern_free(&pm);
  pattern_free(&pq);
  pattern_free(&pqd);
  if (ferror(h) || ferror(c))
    return fail(err, errlen, "write error");
  return 0;
}

int gen_cfile_write(const gen_mech *s, const gen_cfile_opts *o, char *err, size_t errlen)
{
  char hp[1024], cp[1024];
  if (snprintf(hp, sizeof hp, "%s/%s.h", o->dir, o->name) >= (int)sizeof hp ||
      snprintf(cp, sizeof cp, "%s/%s.c", o->dir, o->name) >= (int)sizeof cp)
    return fail(err, errlen, "%s: output path too long", o->dir);
  if (gu_mkdir(o->dir)) {
    fail(err, errlen, "%s: cannot create the output directory: %s", o->dir, strerror(errno));
    return -2; /* the -o given is not one (bad usage) */
  }
  gu_out oh, oc;
  if (gu_out_open(&oh, hp) != 0)
    return fail(err, errlen, "%s: cannot write: %s", hp, strerror(errno));
  if (gu_out_open(&oc, cp) != 0) {
    int e = errno;
    gu_out_abort(&oh);
    return fail(err, errlen, "%s: cannot write: %s", cp, strerror(e));
  }
  if (gen_cfile_emit(s, o, oh.f, oc.f, err, errlen) != 0) {
    const int e = errno;
    if (ferror(oh.f) || ferror(oc.f)) /* a full disk, a file size limit */
      fail(err, errlen, "%s: write error: %s", ferror(oh.f) ? hp : cp,
           e ? strerror(e) : "unknown");
    gu_out_abort(&oh);
    gu_out_abort(&oc);
    return -1;
  }
  /* both written and flushed before either replaces its namesake: a write
     error leaves the old pair, never a new header beside an old source */
  if (gu_out_finish(&oh) != 0) {
    int e = errno;
    gu_out_abort(&oc);
    return fail(err, errlen, "%s: %s", hp, strerror(e));
  }
  if (gu_out_finish(&oc) != 0) {
    int e = errno;
    gu_out_abort(&oh);
    return fail(err, errlen, "%s: %s", cp, strerror(e));
  }
  if (gu_out_install(&oc) != 0) {
    int e = errno;
    gu_out_abort(&oh);
    return fail(err, errlen, "%s: %s", cp, strerror(e));
  }
  if (gu_out_install(&oh) != 0)
    return fail(err, errlen, "%s: %s", hp, strerror(errno));
  return 0;
}
