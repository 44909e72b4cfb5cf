/* test_json.c — the JSON writer (gu_json_str, gu_json_num, gu_json_kstr,
 * gu_json_knum in generator/gu_util.h) against the tests' own strict reader
 * (tests/test_json.h, written from RFC 8259), and the reader itself against
 * documents that are and are not JSON.
 *
 *   - every byte 1..255 in a string round-trips: the written literal is
 *     valid JSON and decodes to the same bytes (paths with quotes,
 *     backslashes, tabs, newlines and UTF-8);
 *   - NaN and both infinities are written as null, finite numbers with the
 *     format given (read back with strtod to the same double at %.17g);
 *   - the reader refuses what the old writers produced for such values
 *     (bare nan / inf, an unescaped quote, a raw tab), so the checks that
 *     use it can fail. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gu_util.h"
#include "test_check.h"
#include "test_json.h"

/* What fn wrote, NUL-terminated (malloc'd). */
static char *written(void (*fn)(FILE *, const void *), const void *arg)
{
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  if (!f)
    return NULL;
  fn(f, arg);
  fclose(f);
  return buf;
}

static void w_str(FILE *f, const void *s)
{
  gu_json_str(f, (const char *)s);
}

static void w_obj(FILE *f, const void *s)
{
  fputc('{', f);
  gu_json_kstr(f, "path", (const char *)s, ", ");
  gu_json_knum(f, "nan", "%.6g", NAN, ", ");
  gu_json_knum(f, "inf", "%.6g", INFINITY, ", ");
  gu_json_knum(f, "minf", "%.6g", -INFINITY, ", ");
  gu_json_knum(f, "x", "%.17g", 0.1695806814, ", ");
  gu_json_kstr(f, "after", "ok", "}\n");
}

static void w_num(FILE *f, const void *x)
{
  gu_json_num(f, "%.17g", *(const double *)x);
}

int main(void)
{
  /* the reader: RFC 8259's examples and near misses */
  const char *good[] = {
      "{\"Image\": {\"Width\": 800, \"Height\": 600, \"Title\": \"View from 15th Floor\", "
      "\"Thumbnail\": {\"Url\": \"http://www.example.com/image/481989943\", \"Height\": 125, "
      "\"Width\": 100}, \"Animated\" : false, \"IDs\": [116, 943, 234, 38793]}}",
      "[{\"precision\": \"zip\", \"Latitude\": 37.7668, \"Longitude\": -122.3959, "
      "\"Zip\": \"94107\"}]",
      "\"Hello world!\"", "42", "true", " null ", "-0.5e-3", "{\"a\\\"b\": \"c\\\\d\\u0009\"}",
      "[]", "{}"};
  const char *bad[] = {"{\"a\": nan}",      "{\"a\": inf}",        "{\"a\": -inf}",
                       "{\"a\": \"x\"y\"}", "{\"a\": \"t\tb\"}",  "{\"a\": 1,}",
                       "[1, 2",             "{\"a\" 1}",          "01",
                       "1.",                "\"\\x\"",            "{\"a\": 1} {}",
                       "",                  "{\"a\": \"\\u00g0\"}", "-"};
  for (size_t i = 0; i < sizeof good / sizeof good[0]; i++)
    CHECK(tj_valid(good[i]), "reader refuses valid JSON: %s", good[i]);
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
    CHECK(!tj_valid(bad[i]), "reader accepts invalid JSON: %s", bad[i]);
  char got[512];
  CHECK(tj_string("{\"x\": [1, {\"path\": \"no\"}], \"path\": \"a\\\"b\\\\c\\td\"}", "path", got,
                  sizeof got) == 0 &&
            !strcmp(got, "a\"b\\c\td"),
        "reader's string member: '%s'", got);
  CHECK(tj_string("{\"x\": 1}", "path", got, sizeof got) == -1, "absent member found");

  /* every byte 1..255, alone and in one string */
  char all[256];
  for (int c = 1; c < 256; c++) {
    char one[2] = {(char)c, 0};
    char *w = written(w_str, one);
    char dec[8] = {0};
    const char *end = w ? tj_str(w, dec, sizeof dec) : NULL;
    CHECK(w && tj_valid(w) && end && *end == 0 && (unsigned char)dec[0] == c && dec[1] == 0,
          "byte %d written as %s", c, w ? w : "(nothing)");
    free(w);
    all[c - 1] = (char)c;
  }
  all[255] = 0;
  char *w = written(w_str, all);
  static char dec[1024];
  CHECK(w && tj_valid(w) && tj_str(w, dec, sizeof dec) && !strcmp(dec, all),
        "the 255-byte string does not round-trip");
  free(w);

  /* an object with a hostile path and non-finite numbers */
  const char *path = "/tmp/we\"ird\\dir\twith\nnewline/caf\xc3\xa9/normal.yaml";
  w = written(w_obj, path);
  CHECK(w && tj_valid(w), "object not valid JSON: %s", w ? w : "(nothing)");
  CHECK(w && tj_string(w, "path", got, sizeof got) == 0 && !strcmp(got, path), "path '%s'",
        got);
  CHECK(w && strstr(w, "\"nan\": null, \"inf\": null, \"minf\": null, "),
        "non-finite numbers not null: %s", w ? w : "");
  CHECK(w && tj_string(w, "after", got, sizeof got) == 0 && !strcmp(got, "ok"),
        "member after the path");
  free(w);

  /* finite numbers round-trip at %.17g, non-finite ones are null */
  const double xs[] = {0.0, -0.0, 1.0, -2.5e-300, 1.7976931348623157e308, 4.9e-324,
                       0.1695806814, NAN, INFINITY, -INFINITY};
  for (size_t i = 0; i < sizeof xs / sizeof xs[0]; i++) {
    char *s = written(w_num, &xs[i]);
    CHECK(s && tj_valid(s), "number %g written as %s", xs[i], s ? s : "");
    if (s && isfinite(xs[i]))
      CHECK(strtod(s, NULL) == xs[i] && signbit(strtod(s, NULL)) == signbit(xs[i]),
            "%s read back differs from %.17g", s, xs[i]);
    else if (s)
      CHECK(!strcmp(s, "null"), "non-finite %g written as %s", xs[i], s);
    free(s);
  }
  if (!failures)
    printf("test_json: all checks passed\n");
  return failures != 0;
}
