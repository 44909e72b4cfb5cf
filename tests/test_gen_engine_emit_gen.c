/* test_gen_engine_emit_gen.c — build-time half of the emitter test.
 *
 *   test_gen_engine_emit_gen emit FILE     write engine_emitted.c (whole or nothing)
 *   test_gen_engine_emit_gen compare FILE  the emission now equals FILE byte for byte
 *   test_gen_engine_emit_gen determinism   two graphs built alike emit the same text,
 *                                          one graph emitted twice too; bad family
 *                                          arrays are refused before anything is written
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gen_emit.h"
#include "gen_expr.h"
#include "gu_util.h"

/* defined in test_gen_engine_rand.c */
#define TGE_EMIT_NA 60
#define TGE_EMIT_NB 24
#define TGE_EMIT_NC 10
#define TGE_EMIT_NZ 3
#define TGE_EMIT_NN 16
void tge_emit_build(gen_graph *g, gen_id *A, gen_id *B, gen_id *C, gen_id *Z);
void tge_emit_build_naive(gen_graph *gn, gen_id *N);

typedef struct emit_set {
  gen_graph *g, *gn;
  gen_id A[TGE_EMIT_NA], B[TGE_EMIT_NB], C[TGE_EMIT_NC], Z[TGE_EMIT_NZ], N[TGE_EMIT_NN];
} emit_set;

static void build(emit_set *s)
{
  s->g = gen_graph_new(0);
  tge_emit_build(s->g, s->A, s->B, s->C, s->Z);
  s->gn = gen_graph_new(1);
  tge_emit_build_naive(s->gn, s->N);
}

static void release(emit_set *s)
{
  gen_graph_free(s->g);
  gen_graph_free(s->gn);
}

static int write_all(FILE *f, const emit_set *s)
{
  static const char *const fam1[] = {"q", "qd", "p"};
  static const char *const fam2[] = {"q", "qd", NULL};
  static const char *const fam3[] = {"q"};
  gen_emit_out o1[2] = {{.array = "A", .roots = s->A, .n = TGE_EMIT_NA, .skip_zero = 0},
                        {.array = "B", .roots = s->B, .n = TGE_EMIT_NB, .skip_zero = 1}};
  gen_emit_out o2 = {.array = "C", .roots = s->C, .n = TGE_EMIT_NC, .skip_zero = 0};
  gen_emit_out o3 = {.array = "Z", .roots = s->Z, .n = TGE_EMIT_NZ, .skip_zero = 1};
  gen_emit_out o4 = {.array = "N", .roots = s->N, .n = TGE_EMIT_NN, .skip_zero = 0};
  fprintf(f, "/* emitted by test_gen_engine_emit_gen; do not edit */\n#include <math.h>\n\n"
             "#include \"gen_math.h\"\n\n");
  if (gen_emit_function(f, s->g,
                        "void engine_f1(const double *q, const double *qd, const double *p, "
                        "double *A, double *B)",
                        fam1, 3, o1, 2) != 0)
    return -1;
  fputc('\n', f);
  if (gen_emit_function(f, s->g, "void engine_f2(const double *q, const double *qd, double *C)",
                        fam2, 3, &o2, 1) != 0)
    return -1;
  fputc('\n', f);
  if (gen_emit_function(f, s->g, "void engine_f3(const double *q, double *Z)", fam3, 1, &o3, 1) != 0)
    return -1;
  fputc('\n', f);
  return gen_emit_function(f, s->gn,
                           "void engine_f4(const double *q, const double *qd, const double *p, "
                           "double *N)",
                           fam1, 3, &o4, 1);
}

static char *emit_text(const emit_set *s, size_t *len)
{
  char *buf = NULL;
  FILE *f = open_memstream(&buf, len);
  if (!f) return NULL;
  int rc = write_all(f, s);
  fclose(f);
  if (rc != 0) {
    free(buf);
    return NULL;
  }
  return buf;
}

static int determinism(void)
{
  emit_set s1, s2;
  build(&s1);
  build(&s2);
  size_t l1, l2, l3;
  char *t1 = emit_text(&s1, &l1), *t2 = emit_text(&s2, &l2), *t3 = emit_text(&s1, &l3);
  int bad = 0;
  if (!t1 || !t2 || !t3 || l1 != l2 || l1 != l3 || memcmp(t1, t2, l1) != 0 ||
      memcmp(t1, t3, l1) != 0) {
    fprintf(stderr, "determinism: emitted texts differ\n");
    bad = 1;
  }
  /* family 2 not allowed: refused, nothing written */
  static const char *const fam[] = {"q", "qd", NULL};
  gen_emit_out o = {.array = "A", .roots = s1.A, .n = TGE_EMIT_NA, .skip_zero = 0};
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  int rc = gen_emit_function(f, s1.g, "void bad(void)", fam, 3, &o, 1);
  fclose(f);
  if (rc != -1 || len != 0) {
    fprintf(stderr, "determinism: disallowed family not refused cleanly (rc %d, %zu bytes)\n", rc,
            len);
    bad = 1;
  }
  free(buf);
  /* too few family names is the same error */
  buf = NULL;
  f = open_memstream(&buf, &len);
  rc = gen_emit_function(f, s1.g, "void bad(void)", fam, 1, &o, 1);
  fclose(f);
  if (rc != -1 || len != 0) {
    fprintf(stderr, "determinism: short family table not refused\n");
    bad = 1;
  }
  free(buf);
  free(t1);
  free(t2);
  free(t3);
  release(&s1);
  release(&s2);
  return bad;
}

int main(int argc, char **argv)
{
  if (argc == 2 && strcmp(argv[1], "determinism") == 0) return determinism();
  if (argc != 3 || (strcmp(argv[1], "emit") != 0 && strcmp(argv[1], "compare") != 0)) {
    fprintf(stderr, "usage: %s emit|compare FILE | determinism\n", argv[0]);
    return 2;
  }
  emit_set s;
  build(&s);
  int rc = 1;
  if (strcmp(argv[1], "emit") == 0) {
    gu_out o;
    if (gu_out_open(&o, argv[2]) != 0) {
      perror(argv[2]);
    } else if (write_all(o.f, &s) != 0) {
      gu_out_abort(&o);
    } else if (gu_out_commit(&o) != 0) {
      perror(argv[2]);
    } else {
      rc = 0;
    }
  } else {
    size_t len = 0, flen = 0;
    char *text = emit_text(&s, &len);
    char *file = gu_read_file(argv[2], &flen);
    if (!text || !file) fprintf(stderr, "compare: cannot emit or read %s\n", argv[2]);
    else if (len != flen || memcmp(text, file, len) != 0)
      fprintf(stderr, "compare: emission differs from %s\n", argv[2]);
    else rc = 0;
    free(text);
    free(file);
  }
  release(&s);
  return rc;
}
