/* test_util.c — gu_mkdir (generator/gu_util.h) against the file system
 * itself (stat after each call): a new nested path is made with every
 * parent, an existing directory is accepted, and a path through or onto a
 * regular file is refused with ENOTDIR and creates nothing. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "gu_util.h"
#include "test_check.h"

static int is_dir(const char *p)
{
  struct stat st;
  return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

static int exists(const char *p)
{
  struct stat st;
  return stat(p, &st) == 0;
}

int main(void)
{
  char root[] = "/tmp/gait-util-XXXXXX";
  if (!mkdtemp(root))
    return 2;
  char p[512], f[512];
  /* nested, with a doubled and a trailing slash */
  snprintf(p, sizeof p, "%s/a//b/c/", root);
  CHECK(gu_mkdir(p) == 0, "%s: %s", p, strerror(errno));
  snprintf(p, sizeof p, "%s/a/b/c", root);
  CHECK(is_dir(p), "%s not made", p);
  /* again: it exists, as a directory */
  CHECK(gu_mkdir(p) == 0, "existing %s refused: %s", p, strerror(errno));
  /* onto and through a regular file */
  snprintf(f, sizeof f, "%s/file", root);
  FILE *g = fopen(f, "w");
  CHECK(g != NULL, "cannot write %s", f);
  if (g)
    fclose(g);
  errno = 0;
  CHECK(gu_mkdir(f) == -1 && errno == ENOTDIR, "onto a file: errno %d", errno);
  snprintf(p, sizeof p, "%s/file/x/y", root);
  errno = 0;
  CHECK(gu_mkdir(p) == -1 && errno == ENOTDIR, "through a file: errno %d", errno);
  snprintf(p, sizeof p, "%s/file/x", root);
  CHECK(!exists(p), "%s made under a file", p);
  errno = 0;
  CHECK(gu_mkdir("") == -1 && errno == ENOENT, "empty path: errno %d", errno);
  char cmd[600];
  snprintf(cmd, sizeof cmd, "rm -rf %s", root);
  if (system(cmd) != 0)
    fprintf(stderr, "could not remove %s\n", root);
  if (!failures)
    printf("test_util: all checks passed\n");
  return failures != 0;
}
