/* test_gen_checkedin.c — the checked-in generated/ files equal a fresh
 * generation byte for byte.
 * usage: test_gen_checkedin BUILD_DIR FRESH CHECKED_IN [FRESH CHECKED_IN ...] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gu_util.h"

int main(int argc, char **argv)
{
  if (argc < 4 || argc % 2 != 0) {
    fprintf(stderr, "usage: test_gen_checkedin BUILD_DIR FRESH CHECKED_IN ...\n");
    return 2;
  }
  int bad = 0;
  for (int i = 2; i + 1 < argc; i += 2) {
    size_t na, nb;
    char *a = gu_read_file(argv[i], &na), *b = gu_read_file(argv[i + 1], &nb);
    if (!a || !b) {
      fprintf(stderr, "FAIL: cannot read %s\n", !a ? argv[i] : argv[i + 1]);
      bad = 1;
    } else if (na != nb || memcmp(a, b, na) != 0) {
      size_t k = 0, line = 1;
      while (k < na && k < nb && a[k] == b[k])
        line += a[k++] == '\n';
      fprintf(stderr, "FAIL: %s differs from the fresh generation %s (first difference at "
              "line %zu)\n", argv[i + 1], argv[i], line);
      bad = 1;
    } else {
      printf("%s: equals the fresh generation\n", argv[i + 1]);
    }
    free(a);
    free(b);
  }
  if (bad)
    fprintf(stderr, "The checked-in generated code is stale.  Update it with:\n"
            "    cmake --build %s --target update-generated\n"
            "and commit generated/.\n", argv[1]);
  return bad;
}
