/* test_gen_cli.c — the generator's command lines: gaitgen, `gait generate`
 * and `gait inspect` (through test_gen_clidrv, which runs the same command
 * objects as the gait tool).
 *   - a bad model: exit 2 and the reader's FILE:LINE message, for both;
 *   - --help: exit 0, every option explained; unknown options and passes: 2;
 *   - two generations of the same model are byte-identical, gaitgen and
 *     `gait generate` agree, --check passes, --dump-after works per pass;
 *   - -o makes missing parents and refuses a regular file; a failing write
 *     (a file size limit) names the file, exits 1 and leaves nothing;
 *   - inspect: the wrong number of values gives exit 2 and the coordinate
 *     names; its kinetic energy at a state equals the emitted energy().
 * usage: test_gen_cli SOURCE_DIR GAITGEN CLIDRV TMPDIR */
#include <dirent.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include "gen_driver.h"
#include "gu_util.h"
#include "test_gen_common.h"

static const char *tmp;

/* Run a shell command with stdout and stderr captured; returns the exit code
 * and leaves the output in tmp/out and tmp/err. */
static int sh(char **out, char **err, const char *fmt, ...)
{
  char cmd[4096], full[8192];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(cmd, sizeof cmd, fmt, ap);
  va_end(ap);
  snprintf(full, sizeof full, "%s >'%s/out' 2>'%s/err'", cmd, tmp, tmp);
  int st = system(full);
  char path[1024];
  snprintf(path, sizeof path, "%s/out", tmp);
  if (out) {
    free(*out);
    *out = gu_read_file(path, NULL);
  }
  snprintf(path, sizeof path, "%s/err", tmp);
  if (err) {
    free(*err);
    *err = gu_read_file(path, NULL);
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int same_file(const char *a, const char *b)
{
  size_t na, nb;
  char *x = gu_read_file(a, &na), *y = gu_read_file(b, &nb);
  int same = x && y && na == nb && memcmp(x, y, na) == 0;
  free(x);
  free(y);
  return same;
}

static void expect(int cond, const char *what, const char *err)
{
  if (!cond)
    tg_fail("%s%s%s", what, err ? "; stderr: " : "", err ? err : "");
}

int main(int argc, char **argv)
{
  if (argc < 5) {
    fprintf(stderr, "usage: test_gen_cli SOURCE_DIR GAITGEN CLIDRV TMPDIR\n");
    return 2;
  }
  const char *src = argv[1], *gaitgen = argv[2], *drv = argv[3];
  tmp = argv[4];
  mkdir(tmp, 0777);
  char *out = NULL, *err = NULL, path[1024], a[2200], b[2200];
  int rc;

  /* A model with a bad value on line 7. */
  snprintf(path, sizeof path, "%s/bad_model.yaml", tmp);
  FILE *f = fopen(path, "w");
  if (!f)
    return 2;
  fputs("name: bad\nsimulation: {t_end: 1, rtol: 1e-6, atol: 1e-8, out_rate: 100, gravity: 9.81}\n"
        "bodies:\n  - name: rod\n    mass: 1.0\n    izz: 0.1\n    length: -2.0\n"
        "    com: [0, -1]\n    joint: {name: pin, type: pin, pos: [0, 0]}\n", f);
  fclose(f);
  rc = sh(&out, &err, "'%s' '%s' -o '%s'", gaitgen, path, tmp);
  expect(rc == 2, "gaitgen on a bad model: exit 2", err);
  expect(err && strstr(err, "bad_model.yaml:") && strstr(err, "length"),
         "gaitgen on a bad model: the reader's FILE:LINE: FIELD message", err);
  printf("gaitgen bad model -> exit %d: %s", rc, err ? err : "\n");
  rc = sh(&out, &err, "'%s' generate '%s' -o '%s'", drv, path, tmp);
  expect(rc == 2 && err && strstr(err, "bad_model.yaml:"), "gait generate on a bad model", err);
  rc = sh(&out, &err, "'%s' '%s/no/such/model.yaml' -o '%s'", gaitgen, tmp, tmp);
  expect(rc == 2 && err && strstr(err, "model.yaml"), "gaitgen on a missing file: exit 2", err);
  rc = sh(&out, &err, "'%s' inspect '%s'", drv, path);
  expect(rc == 2 && err && strstr(err, "bad_model.yaml:"), "gait inspect on a bad model", err);

  /* usage */
  rc = sh(&out, &err, "'%s' --help", gaitgen);
  expect(rc == 0 && out && strstr(out, "--bake") && strstr(out, "--dump-after") &&
             strstr(out, "--check") && strstr(out, "--name") && strstr(out, "-o, --output") &&
             strstr(out, "differentiate"),
         "gaitgen --help lists every option and pass", err);
  rc = sh(&out, &err, "'%s' generate --help", drv);
  expect(rc == 0 && out && strstr(out, "gait generate"), "gait generate --help", err);
  rc = sh(&out, &err, "'%s' inspect --help", drv);
  expect(rc == 0 && out && strstr(out, "--q") && strstr(out, "--qd"), "gait inspect --help", err);
  rc = sh(&out, &err, "'%s' inspect %s/models/normal.yaml --qd 0 --qd=1", drv, src);
  expect(rc == 2 && err && strstr(err, "--qd given twice"), "gait inspect --qd twice", err);
  rc = sh(&out, &err, "'%s' %s/models/normal.yaml -o '%s' --frobnicate", gaitgen, src, tmp);
  expect(rc == 2, "unknown option: exit 2", err);
  rc = sh(&out, &err, "'%s' %s/models/normal.yaml --dump-after nosuch", gaitgen, src);
  expect(rc == 2 && err && strstr(err, "differentiate"), "unknown pass: exit 2, passes listed", err);
  rc = sh(&out, &err, "'%s' %s/models/normal.yaml", gaitgen, src);
  expect(rc == 2, "no -o: exit 2", err);
  /* an option without its value, a dump given twice or after a pass that does
     not run: refused with the reason (they were read as an empty value, the
     last dump, and a graph of a pass that did not run) */
  rc = sh(&out, &err, "'%s' %s/models/normal.yaml -o '%s' --name", gaitgen, src, tmp);
  expect(rc == 2 && err && strstr(err, "--name needs a value"), "--name without a value", err);
  rc = sh(&out, &err, "'%s' %s/models/normal.yaml --dump-after derive --dump-after factor",
          gaitgen, src);
  expect(rc == 2 && err && strstr(err, "--dump-after given twice"), "--dump-after twice", err);
  rc = sh(&out, &err, "'%s' %s/models/normal.yaml --dump-after bake", gaitgen, src);
  expect(rc == 2 && err && strstr(err, "runs only with --bake"), "--dump-after bake, unbaked",
         err);
  rc = sh(&out, &err, "'%s' %s/models/normal.yaml --bake --dump-after hoist", gaitgen, src);
  expect(rc == 2 && err && strstr(err, "runs only without --bake"), "--dump-after hoist, baked",
         err);

  /* determinism: twice, and gaitgen vs gait generate; --check passes */
  char d1[1024], d2[1024];
  snprintf(d1, sizeof d1, "%s/gen1", tmp);
  snprintf(d2, sizeof d2, "%s/gen2", tmp);
  mkdir(d1, 0777);
  mkdir(d2, 0777);
  static const char *const models[] = {"models/normal.yaml", "models/sach.yaml"};
  static const char *const names[] = {"normal", "sach"};
  for (int k = 0; k < 2; k++) {
    rc = sh(&out, &err, "'%s' '%s/%s' -o '%s' --check", gaitgen, src, models[k], d1);
    expect(rc == 0, "gaitgen --check", err);
    rc = sh(&out, &err, "'%s' generate '%s/%s' -o '%s' --check", drv, src, models[k], d2);
    expect(rc == 0, "gait generate --check", err);
    for (int e = 0; e < 2; e++) {
      snprintf(a, sizeof a, "%s/%s.%s", d1, names[k], e ? "h" : "c");
      snprintf(b, sizeof b, "%s/%s.%s", d2, names[k], e ? "h" : "c");
      if (!same_file(a, b))
        tg_fail("%s and %s differ: generation is not deterministic", a, b);
    }
  }
  rc = sh(&out, &err, "'%s' '%s/models/normal.yaml' -o '%s' --bake", gaitgen, src, d1);
  snprintf(a, sizeof a, "%s/normal_baked.c", d1);
  struct stat sb;
  expect(rc == 0 && stat(a, &sb) == 0, "--bake writes <name>_baked.c", err);

  /* -o with missing parents is made; -o onto a regular file is refused */
  snprintf(a, sizeof a, "%s/new/nested", tmp);
  rc = sh(&out, &err, "'%s' generate '%s/models/normal.yaml' -o '%s'", drv, src, a);
  snprintf(b, sizeof b, "%s/new/nested/normal.c", tmp);
  expect(rc == 0 && stat(b, &sb) == 0, "gait generate -o a new nested directory", err);
  rc = sh(&out, &err, "'%s' generate '%s/models/normal.yaml' -o '%s'", drv, src, b);
  expect(rc == 2 && err && strstr(err, "Not a directory"), "gait generate -o onto a file: exit 2",
         err);

  /* a write that fails (a file size limit, as a full disk would): the file is
     named, exit 1, and nothing is left in the directory */
  snprintf(a, sizeof a, "%s/fsize", tmp);
  rc = sh(&out, &err, "(ulimit -f 8; trap '' XFSZ; exec '%s' generate '%s/models/normal.yaml' "
          "-o '%s')", drv, src, a);
  expect(rc == 1 && err && strstr(err, "fsize/normal.c: write error: File too large"),
         "gait generate on a failing write: exit 1 naming the file", err);
  {
    DIR *dir = opendir(a);
    int left = 0;
    for (struct dirent *de; dir && (de = readdir(dir));)
      left += strcmp(de->d_name, ".") && strcmp(de->d_name, "..");
    if (dir)
      closedir(dir);
    expect(dir && left == 0, "a failed write leaves no file behind", NULL);
  }

  /* names that cannot name generated code: refused, with the reason */
  {
    static const char *const bad[][2] = {
      {"int", "a C keyword"}, {"math", "standard C or system header"},
      {"features", "standard C or system header"}, {"gen", "generator's own"},
      {"gen_x", "generator's own"}, {"_x", "starting with a letter"},
      {"aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa", "longer than the 40"}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
      rc = sh(&out, &err, "'%s' generate '%s/models/normal.yaml' -o '%s' --name %s", drv, src,
              d1, bad[k][0]);
      if (!(rc == 2 && err && strstr(err, bad[k][1])))
        tg_fail("--name %s: exit %d, stderr %s", bad[k][0], rc, err ? err : "(none)");
    }
  }
  /* what the emitted C is made of compiles with the project's warnings: a
     model named desc (its header guard was gen_desc.h's) in a file whose
     name needs escaping in a C string and a comment */
  {
    char mpath[1200], gdir[1100];
    snprintf(a, sizeof a, "%s/models/normal.yaml", src);
    char *text = gu_read_file(a, NULL);
    char *nm = text ? strstr(text, "\nname: normal") : NULL;
    expect(nm != NULL, "models/normal.yaml has no 'name: normal' line", NULL);
    snprintf(mpath, sizeof mpath, "%s/we\"i\\rd?\?)*.yaml", tmp);
    FILE *f = nm ? fopen(mpath, "w") : NULL;
    if (f) {
      fprintf(f, "%.*s\nname: desc  %s", (int)(nm - text), text, nm + 13);
      fclose(f);
    }
    free(text);
    snprintf(gdir, sizeof gdir, "%s/desc_gen", tmp);
    FILE *q = fopen(mpath, "r");
    expect(q != NULL, "cannot write the oddly named model file", NULL);
    if (q)
      fclose(q);
    /* single-quoted for the shell: the name has no single quote */
    rc = sh(&out, &err, "'%s' generate '%s' -o '%s'", drv, mpath, gdir);
    expect(rc == 0, "gait generate of a model named desc, file name with \" \\ ?\?)", err);
    rc = sh(&out, &err,
            "cc -std=c11 -Wall -Wextra -Werror -fsyntax-only -I '%s' -I '%s/generator' '%s/desc.c'",
            gdir, src, gdir);
    expect(rc == 0, "the emitted desc.c does not compile with -Wall -Wextra -Werror", err);
  }
  /* a model with nothing that moves */
  {
    char spath[1200];
    snprintf(spath, sizeof spath, "%s/statue.yaml", tmp);
    FILE *f = fopen(spath, "w");
    if (f) {
      fputs("name: statue\nsimulation: {t_end: 1.0, rtol: 1.0e-6, atol: 1.0e-8, out_rate: 100, "
            "gravity: 9.81}\nbodies:\n  - name: base\n    mass: 1.0\n    izz: 0.1\n"
            "    length: 1.0\n    com: [0.0, 0.5]\n    joint: {name: ground, type: fixed, pos: "
            "[0.0, 0.0], angle: 0.0}\n", f);
      fclose(f);
    }
    rc = sh(&out, &err, "'%s' generate '%s' -o '%s'", drv, spath, d1);
    expect(rc == 2 && err && strstr(err, "statue.yaml:4: bodies: the model has no coordinates"),
           "a model that cannot move", err);
    /* the model's own name unusable: the message names its file and line */
    if ((f = fopen(spath, "w"))) {
      fputs("# a comment\nname: stdio\nsimulation: {t_end: 1.0, rtol: 1.0e-6, atol: 1.0e-8, "
            "out_rate: 100, gravity: 9.81}\nbodies:\n  - name: rod\n    mass: 1.0\n"
            "    izz: 0.1\n    length: 1.0\n    com: [0.0, -0.5]\n    joint: {name: pin, type: "
            "pin, pos: [0.0, 0.0]}\n", f);
      fclose(f);
    }
    rc = sh(&out, &err, "'%s' generate '%s' -o '%s'", drv, spath, d1);
    expect(rc == 2 && err && strstr(err, "statue.yaml:2: name: 'stdio' cannot name"),
           "a model named stdio", err);
  }

  /* --dump-after, every pass (bake with --bake, the pass that runs only then) */
  const char *const *passes = gen_driver_passes;
  for (int k = 0; passes[k]; k++) {
    rc = sh(&out, &err, "'%s' '%s/tests/models/double_pendulum.yaml' --dump-after %s%s", gaitgen,
            src, passes[k], strcmp(passes[k], "bake") ? "" : " --bake");
    int ok = rc == 0 && out &&
             (k == 0 ? strstr(out, "q[0] shoulder") != NULL : strstr(out, "; graph:") != NULL);
    if (!ok)
      tg_fail("--dump-after %s: exit %d, output %.80s", passes[k], rc, out ? out : "(none)");
  }

  /* inspect */
  rc = sh(&out, &err, "'%s' inspect '%s/models/normal.yaml' --q 1,2,3", drv, src);
  expect(rc == 2 && err && strstr(err, "has 3 values") && strstr(err, "r_hip") &&
             strstr(err, "l_ankle"),
         "inspect with 3 of 9 values: exit 2 and the coordinate names", err);
  rc = sh(&out, &err, "'%s' inspect '%s/models/normal.yaml' --qd 1,x,0,0,0,0,0,0,0", drv, src);
  expect(rc == 2 && err && strstr(err, "not a number"), "inspect with a non-number", err);
  static tg_model t;
  if (tg_load(&t, src, "normal") == 0) {
    double q[9] = {0.1, 1.0, 0.2, 0.3, -0.4, 0.1, -0.2, -0.1, 0.05};
    double qd[9] = {1.0, -0.2, 0.3, 1.5, -2.0, 0.5, -1.0, 0.7, 2.0};
    rc = sh(&out, &err,
            "'%s' inspect '%s/models/normal.yaml' --q %.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
            "%.17g,%.17g --qd=%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g",
            drv, src, q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8], qd[0], qd[1], qd[2],
            qd[3], qd[4], qd[5], qd[6], qd[7], qd[8]);
    const char *k = out ? strstr(out, "energy: kinetic ") : NULL;
    double E[2], ke = NAN, pe = NAN;
    t.d->energy(q, qd, t.p, E);
    if (k)
      sscanf(k, "energy: kinetic %lf J, potential %lf J", &ke, &pe);
    expect(rc == 0 && tg_close(ke, E[0], 1e-8, 0) && tg_close(pe, E[1], 1e-8, 0),
           "inspect energies equal the emitted energy()", err);
    expect(out && strstr(out, "r_heel") && strstr(out, "whole body") && strstr(out, "mass matrix"),
           "inspect prints contacts, COM and M", err);
    printf("inspect: kinetic %.9g J (emitted %.9g), potential %.9g J (emitted %.9g)\n", ke, E[0],
           pe, E[1]);
  } else {
    tg_fail("cannot load normal");
  }
  free(out);
  free(err);
  if (tg_failures) {
    fprintf(stderr, "%d failure(s)\n", tg_failures);
    return 1;
  }
  printf("command lines: ok\n");
  return 0;
}
