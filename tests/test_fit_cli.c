/* test_fit_cli.c — `gait fit` (runtime/cli/cmd_fit.c), driven through its
 * gait_command entry point: exit codes, messages naming file:line:column,
 * whole-or-nothing output files, and that the written coefficients are the
 * library's fit of the same data.  argv[1]: a Winter table CSV; without it,
 * the copy in test_fit_winter_data.c. */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gait_cli.h"
#include "rt_fit.h"
#include "test_check.h"

extern const gait_command gait_cmd_fit;
extern const char test_fit_winter_csv[]; /* test_fit_winter_data.c */

static char errbuf[4096];
static char outbuf[16384];

static void slurp(const char *path, char *buf, size_t n)
{
  buf[0] = '\0';
  FILE *f = fopen(path, "r");
  if (!f)
    return;
  size_t k = fread(buf, 1, n - 1, f);
  buf[k] = '\0';
  fclose(f);
}

/* Run `gait fit ARGS...` with stdout and stderr captured into outbuf/errbuf. */
static int run(int argc, const char **argv)
{
  char *av[32];
  av[0] = "fit";
  for (int i = 0; i < argc; i++)
    av[i + 1] = (char *)argv[i];
  av[argc + 1] = NULL;
  fflush(stdout);
  fflush(stderr);
  char on[64], en[64];
  snprintf(on, sizeof on, "fit_cli_out.%ld", (long)getpid());
  snprintf(en, sizeof en, "fit_cli_err.%ld", (long)getpid());
  int so = dup(1), se = dup(2);
  int fo = open(on, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  int fe = open(en, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  dup2(fo, 1);
  dup2(fe, 2);
  int rc = gait_cmd_fit.run(argc + 1, av);
  fflush(stdout);
  fflush(stderr);
  dup2(so, 1);
  dup2(se, 2);
  close(so);
  close(se);
  close(fo);
  close(fe);
  slurp(on, outbuf, sizeof outbuf);
  slurp(en, errbuf, sizeof errbuf);
  remove(on);
  remove(en);
  return rc;
}

static int write_file(const char *path, const char *text)
{
  FILE *f = fopen(path, "w");
  if (!f)
    return -1;
  fputs(text, f);
  return fclose(f);
}

/* Parse "      a: [x, y, ...]" in the block of joint NAME ("    NAME:"). */
static int yaml_list(const char *text, const char *name, const char *key, double *v, int max)
{
  char pat[64];
  snprintf(pat, sizeof pat, "\n    %s:\n", name);
  const char *p = strstr(text, pat);
  if (!p)
    return -1;
  snprintf(pat, sizeof pat, "      %s: [", key);
  p = strstr(p, pat);
  if (!p)
    return -1;
  p += strlen(pat);
  int n = 0;
  while (n < max) {
    char *end;
    v[n++] = strtod(p, &end);
    if (end == p)
      return -1;
    p = end;
    if (*p == ']')
      return n;
    if (*p != ',')
      return -1;
    p++;
  }
  return -1;
}

static int has_tmp_files(const char *dir)
{
  char cmd[512];
  snprintf(cmd, sizeof cmd, "ls %s 2>/dev/null | grep -c '\\.tmp\\.' >/dev/null", dir);
  return system(cmd) == 0;
}

int main(int argc, char **argv)
{
  const long pid = (long)getpid();
  char embedded[128];
  snprintf(embedded, sizeof embedded, "fit_cli_winter.%ld.csv", pid);
  const char *data = argc > 1 ? argv[1] : embedded;
  if (argc <= 1 && write_file(embedded, test_fit_winter_csv) != 0) {
    printf("FAIL cannot write %s\n", embedded);
    return 1;
  }
  int rc;

  rc = run(1, (const char *[]){"--help"});
  CHECK(rc == 0 && strstr(outbuf, "--joint-def") && strstr(outbuf, "thigh-absolute") &&
            strstr(outbuf, "--harmonics") && strstr(outbuf, "--out") &&
            strstr(outbuf, "--data"),
        "--help: rc %d", rc);

  /* The table, with the two misprints flagged and nothing else. */
  rc = run(2, (const char *[]){"--data", data});
  CHECK(rc == 0, "fit rc %d: %s", rc, errbuf);
  CHECK(strstr(outbuf, "70 samples") != NULL, "sample count not shown");
  int stars = 0;
  for (const char *p = outbuf; (p = strchr(p, '*')); p++)
    stars += (p > outbuf && p[-1] >= '0' && p[-1] <= '9'); /* "-0.0250*" */
  CHECK(stars == 2 && strstr(outbuf, "2 coefficient(s) differ"), "%d flags:\n%s", stars, outbuf);
  CHECK(strstr(outbuf, "A2 ") && strstr(outbuf, "residual RMS"), "table layout:\n%s", outbuf);
  printf("%s", outbuf);

  /* YAML and CSV outputs match the library's fit. */
  rt_fit_data d;
  char err[1024];
  CHECK(rt_fit_read_csv(data, &d, err, sizeof err) == 0, "%s", err);
  rt_fit_stride s = rt_fit_stride_default();
  rt_traj tr[3];
  double rms[3];
  CHECK(rt_fit_table(&d, &s, RT_FIT_THESIS, 5, tr, rms, NULL, err, sizeof err) == 0, "%s", err);
  rt_fit_data_free(&d);
  char yp[128], cp[128];
  snprintf(yp, sizeof yp, "fit_cli.%ld.yaml", pid);
  snprintf(cp, sizeof cp, "fit_cli.%ld.csv", pid);
  rc = run(4, (const char *[]){"--data", data, "--out", yp});
  CHECK(rc == 0, "yaml rc %d: %s", rc, errbuf);
  char text[8192];
  slurp(yp, text, sizeof text);
  CHECK(strstr(text, "\ntrajectories:\n  period: 0.987 ") && strstr(text, "\n  joints:\n"),
        "yaml: no trajectories section:\n%s", text);
  const char *jn[3] = {"hip", "knee", "ankle"};
  const double sign[3] = {-1, -1, 1};
  for (int j = 0; j < 3; j++) {
    double a[8], b[8];
    int na = yaml_list(text, jn[j], "a", a, 8), nb = yaml_list(text, jn[j], "b", b, 8);
    CHECK(na == 5 && nb == 5, "yaml %s: %d/%d values", jn[j], na, nb);
    for (int k = 0; k < 5 && na == 5 && nb == 5; k++)
      CHECK(fabs(a[k] - tr[j].a[k]) < 1e-6 && fabs(b[k] - tr[j].b[k]) < 1e-6, "yaml %s k %d",
            jn[j], k + 1);
    char pat[64];
    snprintf(pat, sizeof pat, "\n    %s:\n      sign: %.0f\n", jn[j], sign[j]);
    CHECK(strstr(text, pat) != NULL, "yaml %s sign", jn[j]);
  }
  /* --joint-def winter (hip + = flexion): its file drives the same model
     coordinate q = sign * theta as the thesis definition's (its hip written
     with sign -1 drove the mirror image) */
  {
    char wp[128], wt[8192];
    snprintf(wp, sizeof wp, "fit_cli_winter.%ld.yaml", pid);
    rc = run(6, (const char *[]){"--data", data, "--joint-def", "winter", "--out", wp});
    CHECK(rc == 0, "winter yaml rc %d: %s", rc, errbuf);
    slurp(wp, wt, sizeof wt);
    for (int j = 0; j < 3; j++) {
      double at[8], aw[8], bt[8], bw[8], st = 0, sw = 0;
      char pat[64];
      snprintf(pat, sizeof pat, "\n    %s:\n      sign: ", jn[j]);
      const char *pt = strstr(text, pat), *pw = strstr(wt, pat);
      if (pt)
        st = strtod(pt + strlen(pat), NULL);
      if (pw)
        sw = strtod(pw + strlen(pat), NULL);
      const int n1 = yaml_list(text, jn[j], "a", at, 8), n2 = yaml_list(wt, jn[j], "a", aw, 8);
      const int n3 = yaml_list(text, jn[j], "b", bt, 8), n4 = yaml_list(wt, jn[j], "b", bw, 8);
      int same = n1 == 5 && n2 == 5 && n3 == 5 && n4 == 5 && st != 0 && sw != 0;
      for (int k = 0; k < 5 && same; k++)
        same = fabs(st * at[k] - sw * aw[k]) < 1e-9 && fabs(st * bt[k] - sw * bw[k]) < 1e-9;
      CHECK(same, "--joint-def winter: the %s's model coordinate differs from the thesis "
            "definition's (sign %g against %g)", jn[j], sw, st);
    }
    CHECK(strstr(wt, "hip + flexion") != NULL, "--joint-def winter: the header's convention");
    remove(wp);
  }
  rc = run(6, (const char *[]){"--data", data, "--out", cp, "--harmonics", "3"});
  CHECK(rc == 0, "csv rc %d: %s", rc, errbuf);
  slurp(cp, text, sizeof text);
  const char *head = "coefficient,hip,knee,ankle\nC0,";
  CHECK(!strncmp(text, head, strlen(head)) && strstr(text, "\nB3,") &&
            !strstr(text, "A4"),
        "csv:\n%s", text);
  remove(yp);
  remove(cp);

  /* Bad usage and bad input: exit 2, one message, no output file. */
  struct {
    int argc;
    const char *argv[8];
    const char *want;
  } bad[] = {
    {2, {"--data", "no-such-file.csv"}, "no-such-file.csv: cannot read"},
    {1, {"--bogus"}, "unknown option '--bogus'"},
    {1, {"--data"}, "--data needs a value"},
    {4, {"--data", data, "--joint-def", "femur"}, "--joint-def: 'femur'"},
    {4, {"--data", data, "--harmonics", "0"}, "--harmonics: '0'"},
    {4, {"--data", data, "--harmonics", "2x"}, "--harmonics: '2x'"},
    {4, {"--data", data, "--out", "coef.txt"}, "must end in .csv, .yaml or .yml"},
    {4, {"--data", data, "--frames", "97:28"}, "--frames: '97:28'"},
    {4, {"--data", data, "--frames", "28:200"},
     "frame 200 (stride end) not in the table (its frames run 1..106; --frames"},
    {4, {"--data", data, "--period", "-1"}, "--period: '-1'"},
    {4, {"--data", data, "--out", "no-such-dir/x.yaml"}, "no-such-dir/x.yaml: cannot write"},
    {6, {"--data", data, "--frames", "28:40", "--harmonics", "8"}, "a 8-harmonic fit needs 17"},
    /* frames that cover half the stride's period (33 frames at 69.9 Hz), or one
       and a half */
    {4, {"--data", data, "--frames", "28:60"}, "frames 28..60 cover 0.47"},
    {4, {"--data", data, "--frames", "1:106"}, "do not end a whole number of periods"},
    /* more harmonics than a model file holds, into a model file's section */
    {6, {"--data", data, "--harmonics", "9", "--out", "x.yaml"}, "at most 8 harmonics"},
    /* the inverse-kinematics options without --joint-def ik: refused, not ignored */
    {3, {"--data", data, "--consistent"}, "--consistent applies to --joint-def ik only"},
    {4, {"--data", data, "--ik", "direction"}, "--ik applies to --joint-def ik only"},
    {4, {"--data", data, "--markers", "m.txt"}, "--markers applies to --joint-def ik only"},
    /* the angle table with the inverse kinematics, which reads the markers */
    {4, {"--joint-def", "ik", "--data", data}, "--data is the angle table"},
    /* a frame rate the data's own time column makes unused */
    {4, {"--data", data, "--rate", "50"}, "--rate sets the frame rate of --time rate and grid"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    rc = run(bad[i].argc, bad[i].argv);
    CHECK(rc == 2 && strstr(errbuf, bad[i].want), "case %zu: rc %d, stderr '%s'", i, rc, errbuf);
  }
  CHECK(!has_tmp_files("."), "temporary output files left behind");
  {
    /* the output written over the input (a scratch copy of it): refused, the
       input kept */
    char self[128], before[65536], after[65536];
    snprintf(self, sizeof self, "fit_cli_self.%ld.csv", pid);
    slurp(data, before, sizeof before);
    FILE *g = fopen(self, "w");
    if (g) {
      fputs(before, g);
      fclose(g);
    }
    rc = run(4, (const char *[]){"--data", self, "--out", self});
    slurp(self, after, sizeof after);
    CHECK(rc == 2 && strstr(errbuf, "is the same file as the --data it reads") &&
              !strcmp(before, after),
          "--out onto --data: rc %d, '%s'", rc, errbuf);
    remove(self);
  }

  /* Bad data files: the message names file:line:column. */
  char bp[128];
  snprintf(bp, sizeof bp, "fit_cli_bad.%ld.csv", pid);
  struct {
    const char *text;
    const char *want;
  } files[] = {
    {"# x\nframe,time_s,hip_deg,knee_deg\n", ":2:1: missing column 'ankle_deg'"},
    {"frame,time_s,hip_deg,knee_deg,ankle_deg\n28,0,1,2,3\n29,0.014,1,x2,3\n",
     ":3:12: knee_deg: 'x2' is not a finite number"},
    {"frame,time_s,hip_deg,knee_deg,ankle_deg\n28,0,1,2,3\n29,0.014,1,0x2,3\n",
     ":3:12: knee_deg: '0x2' is not a finite number"}, /* decimal only */
    /* time going backwards (it used to fit, with other coefficients), a frame repeated */
    {"frame,time_s,hip_deg,knee_deg,ankle_deg\n28,0.5,1,2,3\n29,0.0,1,2,3\n",
     ":3:4: time_s: 0.0 does not increase"},
    {"frame,time_s,hip_deg,knee_deg,ankle_deg\n28,0,1,2,3\n28,0.014,1,2,3\n",
     ":3:1: frame: 28 does not increase"},
  };
  for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
    write_file(bp, files[i].text);
    char want[256];
    snprintf(want, sizeof want, "%s%s", bp, files[i].want);
    rc = run(2, (const char *[]){"--data", bp});
    CHECK(rc == 2 && strstr(errbuf, want), "file %zu: rc %d, stderr '%s'", i, rc, errbuf);
    printf("bad file %zu -> %s", i, errbuf);
  }
  remove(bp);

  /* An output file that already exists is left untouched by a failing run. */
  write_file(yp, "old\n");
  rc = run(6, (const char *[]){"--data", data, "--out", yp, "--frames", "28:200"});
  slurp(yp, text, sizeof text);
  CHECK(rc == 2 && !strcmp(text, "old\n"), "failed run touched the output file");
  remove(yp);

  /* A fit the model reader would refuse (one hip angle of 1e5 deg: hip C0
     -25 rad) is not written as a model section; an existing file stays. */
  {
    static char big[65536];
    slurp(data, big, sizeof big);
    char *row = strstr(big, "\n41,"); /* frame 41's row: its hip_deg is the 6th cell */
    char *c = row;
    for (int k = 0; c && k < 5; k++)
      c = strchr(c + 1, ',');
    char *e = c ? strchr(c + 1, ',') : NULL;
    CHECK(row && c && e, "no frame 41 row in %s", data);
    if (row && c && e) {
      static char mod[65536 + 16];
      snprintf(mod, sizeof mod, "%.*s,1e5%s", (int)(c - big), big, e);
      write_file(bp, mod);
      write_file(yp, "old\n");
      rc = run(4, (const char *[]){"--data", bp, "--out", yp});
      slurp(yp, text, sizeof text);
      CHECK(rc == 1 && strstr(errbuf, "outside a model file's [-pi, pi]") &&
                !strcmp(text, "old\n"),
            "an unloadable fit: rc %d, file '%.20s', stderr '%s'", rc, text, errbuf);
      remove(bp);
      remove(yp);
    }
  }

  /* Other joint definitions run and say the comparison is for reference. */
  rc = run(4, (const char *[]){"--data", data, "--joint-def", "thigh-absolute"});
  CHECK(rc == 0 && strstr(outbuf, "for reference only"), "thigh-absolute rc %d", rc);
  rc = run(4, (const char *[]){"--data", data, "--joint-def", "winter"});
  CHECK(rc == 0, "winter rc %d", rc);

  if (argc <= 1)
    remove(embedded);
  if (failures) {
    printf("%d check(s) failed\n", failures);
    return 1;
  }
  printf("all gait fit checks passed\n");
  return 0;
}
