/* test_util.c — gu_mkdir and gu_out (generator/gu_util.h) against the file
 * system itself (stat after each call).  gu_mkdir: a new nested path is made
 * with every parent, an existing directory is accepted, and a path through or
 * onto a regular file is refused with ENOTDIR and creates nothing.  gu_out: a
 * file is replaced whole and no temporary is left; through a symbolic link
 * the file it names is replaced and the link stays; a FIFO (as /dev/stdout
 * or a device would be) is written in place and stays a FIFO; a directory
 * is refused.  gu_out_check: what gu_out can write, and why not. */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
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

static int write_out(const char *path, const char *text)
{
  gu_out o;
  if (gu_out_open(&o, path))
    return -1;
  fputs(text, o.f);
  return gu_out_commit(&o);
}

static int has(const char *path, const char *text)
{
  char *s = gu_read_file(path, NULL);
  const int ok = s && !strcmp(s, text);
  free(s);
  return ok;
}

static int entries(const char *dir)
{
  char cmd[600];
  snprintf(cmd, sizeof cmd, "ls -A %s | wc -l", dir);
  FILE *p = popen(cmd, "r");
  int n = -1;
  if (p) {
    if (fscanf(p, "%d", &n) != 1)
      n = -1;
    pclose(p);
  }
  return n;
}

static void check_out(const char *root)
{
  char d[512], f[600], l[600], q[600], got[600];
  snprintf(d, sizeof d, "%s/out", root);
  CHECK(gu_mkdir(d) == 0, "%s: %s", d, strerror(errno));
  /* a new file, then replaced whole; only the file is left */
  snprintf(f, sizeof f, "%s/file.txt", d);
  CHECK(write_out(f, "one\n") == 0 && has(f, "one\n"), "new file");
  CHECK(write_out(f, "two\n") == 0 && has(f, "two\n"), "replaced file");
  CHECK(entries(d) == 1, "%d entries in %s (a temporary left?)", entries(d), d);
  /* through a symbolic link: the file it names, the link kept */
  snprintf(l, sizeof l, "%s/link.txt", d);
  CHECK(symlink("file.txt", l) == 0, "symlink: %s", strerror(errno));
  CHECK(write_out(l, "three\n") == 0 && has(f, "three\n"), "through a link: %s", f);
  struct stat st;
  CHECK(lstat(l, &st) == 0 && S_ISLNK(st.st_mode), "%s is no longer a link", l);
  CHECK(entries(d) == 2, "%d entries in %s", entries(d), d);
  /* a FIFO, read by a child: written in place, still a FIFO afterwards */
  snprintf(q, sizeof q, "%s/fifo", d);
  snprintf(got, sizeof got, "%s/from_fifo.txt", root);
  CHECK(mkfifo(q, 0600) == 0, "mkfifo: %s", strerror(errno));
  const pid_t pid = fork();
  if (pid == 0) {
    FILE *in = fopen(q, "r"), *out = fopen(got, "w");
    int c;
    while (in && out && (c = fgetc(in)) != EOF)
      fputc(c, out);
    _exit(in && out && fclose(out) == 0 ? 0 : 1);
  }
  CHECK(pid > 0 && write_out(q, "four\n") == 0, "write into a FIFO: %s", strerror(errno));
  const int still = stat(q, &st) == 0 && S_ISFIFO(st.st_mode);
  CHECK(still, "%s is no longer a FIFO", q);
  int status = 1;
  if (pid > 0) {
    if (!still) /* replaced: its reader would wait for ever */
      kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  CHECK(status == 0 && has(got, "four\n"), "the FIFO's reader got something else");
  /* a directory */
  gu_out o;
  errno = 0;
  CHECK(gu_out_open(&o, d) == -1 && errno == EISDIR, "onto a directory: errno %d", errno);
  /* gu_out_check */
  char p[700];
  CHECK(gu_out_check(f) == 0, "check of a file: %s", strerror(errno));
  snprintf(p, sizeof p, "%s/new.txt", d);
  CHECK(gu_out_check(p) == 0, "check of a new file: %s", strerror(errno));
  errno = 0;
  CHECK(gu_out_check(d) == -1 && errno == EISDIR, "check of a directory: errno %d", errno);
  errno = 0;
  CHECK(gu_out_check(q) == -1 && errno == EINVAL, "check of a FIFO: errno %d", errno);
  snprintf(p, sizeof p, "%s/missing/new.txt", d);
  errno = 0;
  CHECK(gu_out_check(p) == -1 && errno == ENOENT, "check in a missing directory: errno %d",
        errno);
  snprintf(p, sizeof p, "%s/x", f);
  errno = 0;
  CHECK(gu_out_check(p) == -1 && errno == ENOTDIR, "check under a file: errno %d", errno);
}

int main(void)
{
  /* option and CSV numbers: decimal, finite, the whole text */
  {
    static const char *const good[] = {"1", "-2.5", "+3e-4", "1E6", " 7", ".5"};
    static const double val[] = {1, -2.5, 3e-4, 1e6, 7, 0.5};
    static const char *const bad[] = {"", "0x10", "0x1p3", "inf", "-inf", "nan", "1e999",
                                      "1,5", "2 ", "1.5x", "e", " "};
    for (size_t i = 0; i < sizeof good / sizeof good[0]; i++) {
      double v = 0;
      CHECK(gu_parse_double(good[i], &v) == 0 && v == val[i], "'%s' read as %g", good[i], v);
    }
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
      double v = 0;
      CHECK(gu_parse_double(bad[i], &v) != 0, "'%s' accepted (%g)", bad[i], v);
    }
  }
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
  check_out(root);
  /* an interrupt while an output is being written (gu_cleanup_arm): the
     temporary files of gu_out and of a plot are removed, the finished file
     stays, the note is said, and the process ends by the signal */
  {
    char done[600], plot[600], note[600];
    snprintf(done, sizeof done, "%s/done.txt", root);
    snprintf(plot, sizeof plot, "%s/fig.png.tmp.1.png", root);
    snprintf(note, sizeof note, "%s/note.txt", root);
    fflush(stdout);
    const pid_t pid = fork();
    if (pid == 0) {
      if (!freopen(note, "w", stderr))
        _exit(3);
      gu_cleanup_arm("interrupted: cleaned up\n");
      gu_out a, b;
      if (write_out(done, "whole\n") || gu_out_open(&a, done) || gu_out_open(&b, f))
        _exit(4);
      fputs("half", a.f);
      FILE *q = fopen(plot, "w"); /* as PLplot's file, registered by the plot */
      if (!q)
        _exit(5);
      fclose(q);
      gu_tmp_register(plot);
      raise(SIGTERM);
      _exit(6); /* not reached */
    }
    int st = 0;
    CHECK(pid > 0 && waitpid(pid, &st, 0) == pid, "fork/wait");
    CHECK(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM, "the child did not end by SIGTERM (%d)",
          st);
    CHECK(has(done, "whole\n"), "the finished file was changed");
    CHECK(has(note, "interrupted: cleaned up\n"), "no note");
    CHECK(!exists(plot), "the plot's temporary file is left");
    CHECK(entries(root) >= 0, "cannot list %s", root);
    char cmd2[700];
    snprintf(cmd2, sizeof cmd2, "ls %s | grep -q '\\.tmp\\.'", root);
    CHECK(system(cmd2) != 0, "a temporary file is left in %s", root);
  }
  /* a run killed outright left temporaries: gu_clean_stale_tmp removes those of
     a process that no longer exists (here and one directory down), nothing
     else: not a live process's (ours, pid 1's), not a name that only looks
     like one, not a directory */
  {
    const pid_t dead = fork();
    if (dead == 0)
      _exit(0);
    CHECK(dead > 0 && waitpid(dead, NULL, 0) == dead, "fork/wait");
    char sd[600], nm[900];
    snprintf(sd, sizeof sd, "%s/stale", root);
    CHECK(gu_mkdir(sd) == 0, "%s: %s", sd, strerror(errno));
    snprintf(nm, sizeof nm, "%s/sub", sd);
    CHECK(gu_mkdir(nm) == 0, "%s: %s", nm, strerror(errno));
    const long me = (long)getpid(), gone = (long)dead;
    char gone_[5][200], keep[7][200];
    snprintf(gone_[0], 200, "table.csv.tmp.%ld", gone);
    snprintf(gone_[1], 200, "fig.png.tmp.%ld.png", gone);       /* a plot's, before */
    snprintf(gone_[2], 200, "fig.png.plot.tmp.%ld", gone);      /* a plot's */
    snprintf(gone_[3], 200, "sub/search.ckpt.tmp.%ld", gone);   /* one level down */
    snprintf(gone_[4], 200, "report.html.tmp.%ld", gone);
    snprintf(keep[0], 200, "mine.csv.tmp.%ld", me);
    snprintf(keep[1], 200, "init.csv.tmp.1");
    snprintf(keep[2], 200, "x.csv.tmp.%lda", gone);
    snprintf(keep[3], 200, "x.csv.tmp.%ld.txt", gone);
    snprintf(keep[4], 200, "results.csv");
    snprintf(keep[5], 200, ".tmp.%ld", gone);                  /* no file name before it */
    snprintf(keep[6], 200, "notes.odt.tmp.%ld", gone); /* not an extension of ours */
    for (int k = 0; k < 12; k++) {
      snprintf(nm, sizeof nm, "%s/%.199s", sd, k < 5 ? gone_[k] : keep[k - 5]);
      FILE *h = fopen(nm, "w");
      CHECK(h != NULL, "cannot write %s", nm);
      if (h)
        fclose(h);
    }
    snprintf(nm, sizeof nm, "%s/dir.tmp.%ld", sd, gone);
    CHECK(gu_mkdir(nm) == 0, "%s: %s", nm, strerror(errno));
    const int n = gu_clean_stale_tmp(sd);
    CHECK(n == 5, "%d stale temporaries removed, 5 expected", n);
    for (int k = 0; k < 12; k++) {
      snprintf(nm, sizeof nm, "%s/%.199s", sd, k < 5 ? gone_[k] : keep[k - 5]);
      CHECK(exists(nm) == (k >= 5), "%s %s", nm, k < 5 ? "left" : "removed");
    }
    snprintf(nm, sizeof nm, "%s/dir.tmp.%ld", sd, gone);
    CHECK(is_dir(nm), "the directory %s removed", nm);
  }
  /* gu_out_finish / gu_out_install: nothing replaced until installed, and an
     abort after finishing leaves the old file and no temporary */
  {
    char a[600], b[600];
    snprintf(a, sizeof a, "%s/pair.h", root);
    snprintf(b, sizeof b, "%s/pair.c", root);
    CHECK(write_out(a, "old h\n") == 0 && write_out(b, "old c\n") == 0, "old pair");
    gu_out oa, ob;
    CHECK(gu_out_open(&oa, a) == 0 && gu_out_open(&ob, b) == 0, "open the pair");
    fputs("new h\n", oa.f);
    fputs("new c\n", ob.f);
    CHECK(gu_out_finish(&oa) == 0 && gu_out_finish(&ob) == 0, "finish: %s", strerror(errno));
    CHECK(has(a, "old h\n") && has(b, "old c\n"), "a finished file replaced before install");
    CHECK(gu_out_install(&ob) == 0 && has(b, "new c\n"), "install");
    gu_out_abort(&oa);
    CHECK(has(a, "old h\n") && !exists(oa.tmp), "abort after finish: %s", oa.tmp);
  }
  char cmd[600];
  snprintf(cmd, sizeof cmd, "rm -rf %s", root);
  if (system(cmd) != 0)
    fprintf(stderr, "could not remove %s\n", root);
  if (!failures)
    printf("test_util: all checks passed\n");
  return failures != 0;
}
