/* test_muscle_cli.c — `gait muscles` end to end.
 *
 * usage: test_muscle_cli GAIT_BINARY MODEL.yaml DATA_DIR WORK_DIR
 *
 * Oracle: the forces the command writes for Winter's moments are compared with
 * a direct library solve on thesis Table 5.1's moment arms (thesis convention,
 * built here from the printed numbers, not read from the model file), so the
 * model file's arms and signs, the column mapping and the sign conversion are
 * all checked.  Also: model-sign and extensor-sign inputs give the same forces;
 * bad input gives exit 2 and a FILE:LINE message naming the column, and no
 * output file.  Skipped (77) while the command is not registered in `gait`.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ms.h"
#include "test_check.h"

static const double table51_cm[3][9] = {
  {-4.0, 9.0, 0.0, 0.0, -2.5, 10.0, 0.0, 0.0, 0.0},
  {-4.5, 4.5, -4.5, 4.5, 0.0, 0.0, 6.5, 0.0, 0.0},
  {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 6.0, -4.5, 6.0},
};
static const double pcsa_cm2[9] = {46.76, 108.0, 200.0, 32.16, 93.68,
                                   77.76, 100.0, 120.0, 205.48};

static int run(const char *cmd)
{
  int s = system(cmd);
  return s == -1 ? -1 : WEXITSTATUS(s);
}

static char *slurp(const char *path)
{
  FILE *f = fopen(path, "r");
  if (!f)
    return NULL;
  static char buf[1 << 20];
  size_t n = fread(buf, 1, sizeof buf - 1, f);
  buf[n] = '\0';
  fclose(f);
  return buf;
}

/* Read the output CSV: rows of 18 forces (right then left leg). */
static int read_out(const char *path, double (*F)[18], int max)
{
  FILE *f = fopen(path, "r");
  if (!f)
    return -1;
  char line[8192];
  int n = 0, header = 1;
  while (fgets(line, sizeof line, f) && n < max) {
    if (line[0] == '#')
      continue;
    if (header) {
      header = 0;
      continue;
    }
    char *s = line;
    strtod(s, &s); /* time */
    for (int i = 0; i < 18; i++) {
      s++;
      F[n][i] = strtod(s, &s);
    }
    n++;
  }
  fclose(f);
  return n;
}

int main(int argc, char **argv)
{
  if (argc != 5) {
    fprintf(stderr, "usage: test_muscle_cli GAIT MODEL DATA_DIR WORK_DIR\n");
    return 2;
  }
  const char *gait = argv[1], *model = argv[2], *data = argv[3], *work = argv[4];
  char cmd[8192], path[2048], mpath[2048], epath[2048], opath[2048], o2path[2048],
      errpath[2048];
  snprintf(cmd, sizeof cmd, "'%s' muscles --help >/dev/null 2>&1", gait);
  if (run(cmd) != 0) {
    fprintf(stderr, "`gait muscles` is not registered yet: skipped\n");
    return 77;
  }
  /* Winter's moments -> two torque files (both legs, left half a stride later). */
  snprintf(path, sizeof path, "%s/winter2009_appendixA_joint_moments_every3rd.csv", data);
  FILE *f = fopen(path, "r");
  if (!f) {
    fprintf(stderr, "%s not found: skipped\n", path);
    return 77;
  }
  double t[64], ext[64][3]; /* hip ext, knee ext, ankle plantarflexor */
  int nw = 0, header = 1;
  char line[4096];
  while (fgets(line, sizeof line, f) && nw < 64) {
    if (line[0] == '#')
      continue;
    if (header) {
      header = 0;
      continue;
    }
    double v[14];
    char *s = line;
    for (int k = 0; k < 14; k++) {
      v[k] = strtod(s, &s);
      if (*s == ',')
        s++;
    }
    t[nw] = v[1];
    ext[nw][0] = v[13];
    ext[nw][1] = v[12];
    ext[nw][2] = v[11];
    nw++;
  }
  fclose(f);
  int n = nw - 1, half = n / 2;
  snprintf(mpath, sizeof mpath, "%s/muscle_cli_model_sign.csv", work);
  snprintf(epath, sizeof epath, "%s/muscle_cli_extensor.csv", work);
  FILE *fm = fopen(mpath, "w"), *fe = fopen(epath, "w");
  if (!fm || !fe)
    return 2;
  fprintf(fm, "# model convention\ntime,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle,extra\n");
  fprintf(fe, "time, l_ankle, l_knee, l_hip, r_ankle, r_knee, r_hip\n"); /* other order */
  for (int k = 0; k < n; k++) {
    const double *a = ext[k], *b = ext[(k + half) % n];
    double tt = t[k] - t[0];
    fprintf(fm, "%.4f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,7\n", tt, -a[0], a[1], -a[2], -b[0],
            b[1], -b[2]);
    fprintf(fe, "%.4f, %.6g, %.6g, %.6g, %.6g, %.6g, %.6g\n", tt, b[2], b[1], b[0], a[2],
            a[1], a[0]);
  }
  fclose(fm);
  fclose(fe);
  snprintf(opath, sizeof opath, "%s/muscle_cli_out1.csv", work);
  snprintf(o2path, sizeof o2path, "%s/muscle_cli_out2.csv", work);
  snprintf(errpath, sizeof errpath, "%s/muscle_cli_err.txt", work);
  /* an earlier run's outputs removed: what is read below is this run's */
  remove(opath);
  remove(o2path);
  snprintf(cmd, sizeof cmd, "'%s' muscles --torques '%s' --model '%s' --out '%s' >/dev/null",
           gait, mpath, model, opath);
  CHECK(run(cmd) == 0, "model-sign run");
  snprintf(cmd, sizeof cmd,
           "'%s' muscles --torques '%s' --model '%s' --out '%s' --torque-sign extensor "
           "--muscle-solver ipopt >/dev/null",
           gait, epath, model, o2path);
  CHECK(run(cmd) == 0, "extensor-sign run");
  static double F1[64][18], F2[64][18];
  int n1 = read_out(opath, F1, 64), n2 = read_out(o2path, F2, 64);
  CHECK(n1 == n && n2 == n, "rows %d %d (want %d)", n1, n2, n);
  /* Library oracle on Table 5.1 (thesis convention: hip ext +, knee flex +,
   * ankle plantarflexion +). */
  double A[27], pc[9];
  for (int j = 0; j < 3; j++)
    for (int i = 0; i < 9; i++)
      A[j * 9 + i] = table51_cm[j][i] * 0.01;
  for (int i = 0; i < 9; i++)
    pc[i] = pcsa_cm2[i] * 1e-4;
  ms_def d = ms_default_def();
  d.njoint = 3;
  d.nmuscle = 9;
  d.arm = A;
  d.pcsa = pc;
  char err[256];
  ms_problem *pb = ms_new(&d, err, sizeof err);
  double dmax = 0.0, d12 = 0.0;
  for (int k = 0; k < n && k < n1 && k < n2; k++) {
    for (int leg = 0; leg < 2; leg++) {
      const double *a = ext[leg == 0 ? k : (k + half) % n];
      double tau[3] = {a[0], -a[1], a[2]}, F[9];
      ms_solve(pb, tau, F, NULL);
      for (int i = 0; i < 9; i++) {
        /* the torque files carry 6 significant digits */
        double tolF = 1e-5 * (F[i] + 10.0);
        double e1 = fabs(F1[k][leg * 9 + i] - F[i]);
        double e2 = fabs(F2[k][leg * 9 + i] - F1[k][leg * 9 + i]);
        dmax = fmax(dmax, e1);
        d12 = fmax(d12, e2);
        CHECK(e1 <= tolF, "row %d leg %d muscle %d: %.9g vs library %.9g", k, leg, i,
              F1[k][leg * 9 + i], F[i]);
        CHECK(e2 <= 1e-5 * (F[i] + 1.0), "row %d leg %d muscle %d: extensor/ipopt %.9g vs %.9g",
              k, leg, i, F2[k][leg * 9 + i], F1[k][leg * 9 + i]);
      }
    }
  }
  ms_free(pb);
  printf("gait muscles: %d rows; max |F - library on Table 5.1| %.3g N; model-sign/exact vs "
         "extensor-sign/ipopt %.3g N\n", n, dmax, d12);

  /* A degenerate sample met in a walk (hip flexion 112.08, knee extension
     52.6907, plantarflexion 0.0170507 N m, model convention; here thesis
     convention): the dual Newton alone stalls on it (a muscle at the edge of
     the active set); with the default fallback Ipopt solves it, and the
     answer is Ipopt's own. */
  {
    const double tau[3] = {-112.08, -52.6907, 0.0170507};
    double Fe[9], Fi[9];
    ms_info ie, ii;
    ms_def de = d;
    de.fallback = 0;
    ms_problem *pe = ms_new(&de, err, sizeof err);
    ms_def di = d;
    di.method = MS_IPOPT;
    ms_problem *pi = ms_new(&di, err, sizeof err);
    ms_problem *pf = ms_new(&d, err, sizeof err);
    CHECK(pe && pi && pf, "problems: %s", err);
    if (pe && pi && pf) {
      const int se = ms_solve(pe, tau, Fe, &ie);
      const int si = ms_solve(pi, tau, Fi, &ii);
      double Ff[9];
      ms_info inf;
      const int sf = ms_solve(pf, tau, Ff, &inf);
      printf("degenerate sample: exact alone %s; Ipopt %s; exact with fallback %s "
             "(fallback %d)\n", ms_status_name(se), ms_status_name(si), ms_status_name(sf),
             inf.fallback);
      CHECK(si == MS_OK, "Ipopt on the degenerate sample: %s", ms_status_name(si));
      CHECK(sf == MS_OK, "exact + fallback on the degenerate sample: %s", ms_status_name(sf));
      CHECK(se == MS_OK || inf.fallback == 1,
            "the fallback flag: exact alone %s, fallback %d", ms_status_name(se), inf.fallback);
      double rf = 0.0, ri = 0.0;
      for (int j = 0; j < 3; j++) {
        double a = -tau[j], b = -tau[j];
        for (int i = 0; i < 9; i++) {
          a += A[j * 9 + i] * Ff[i];
          b += A[j * 9 + i] * Fi[i];
        }
        rf = fmax(rf, fabs(a));
        ri = fmax(ri, fabs(b));
      }
      CHECK(rf < 1e-9 && ri < 1e-9, "residuals %g %g N m", rf, ri);
      for (int i = 0; i < 9; i++)
        CHECK(fabs(Ff[i] - Fi[i]) <= 1e-6 * (Fi[i] + 1.0), "muscle %d: %.9g vs Ipopt %.9g", i,
              Ff[i], Fi[i]);
    }
    ms_free(pe);
    ms_free(pi);
    ms_free(pf);
  }

  /* Bad input, exit 2 with FILE:LINE, no output; and torques whose fatigue overflows. */
  snprintf(path, sizeof path, "%s/muscle_cli_bad.csv", work);
  char bad_out[2048];
  snprintf(bad_out, sizeof bad_out, "%s/muscle_cli_bad_out.csv", work);
  snprintf(cmd, sizeof cmd, "'%s' muscles --torques '%s' --model '%s' --out '%s' 2>'%s'",
           gait, path, model, bad_out, errpath);
  /* a header longer than a line may be (it was reported as 'column time missing') */
  static char longhdr[300000];
  size_t lh = (size_t)snprintf(longhdr, sizeof longhdr,
                               "time,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle");
  for (int k = 0; k < 20000 && lh < sizeof longhdr - 32; k++)
    lh += (size_t)snprintf(longhdr + lh, sizeof longhdr - lh, ",extra%d", k);
  snprintf(longhdr + lh, sizeof longhdr - lh, "\n0,1,2,3,4,5,6\n");
  const struct {
    const char *text;
    int rc;
    const char *want; /* after "FILE" when it starts with ':' */
  } bad[] = {
    {"time,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle\n0,1,2,3,4,5,6\n0.01,1,x2,3,4,5,6\n", 2,
     ":3: column 'r_knee': 'x2' is not a number"},
    {"# comment\ntime,r_hip,r_knee,l_hip,l_knee,l_ankle\n0,1,2,4,5,6\n", 2,
     ":2: column 'r_ankle' missing"},
    /* a column twice (it was read from the last one, silently) */
    {"time,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle,r_knee\n0,1,2,3,4,5,6,7\n", 2,
     ":1: column 'r_knee' appears twice (columns 3 and 8)"},
    {longhdr, 2, ":1: line longer than"},
    /* one torque or the time under two of its names (one was read, silently) */
    {"time,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle,tau_r_hip_Nm\n0,1,2,3,4,5,6,7\n", 2,
     ":1: columns 2 ('r_hip') and 8 ('tau_r_hip_Nm') are both joint r_hip's torque"},
    {"time,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle,t\n0,1,2,3,4,5,6,0\n", 2,
     ":1: columns 1 ('time') and 8 ('t') are both the time"},
    /* one row: a trapezoid over one sample is no fatigue at all */
    {"time,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle\n0,10,5,-20,10,5,-20\n", 2,
     "one row"},
    /* torques no leg has (1e160 N m; the fatigue overflowed, inf written to
       --out): refused at their line */
    {"time,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle\n0,1e160,2,3,4,5,6\n0.01,1e160,2,3,4,5,6\n",
     2, ":2: column 'r_hip': 1e160 N m is beyond the 1e+06 N m a joint torque may be"},
    /* hex is not a number here either (the model reader refuses it) */
    {"time,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle\n0,0x10,2,3,4,5,6\n0.01,1,2,3,4,5,6\n", 2,
     ":2: column 'r_hip': '0x10' is not a number"},
  };
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
    remove(bad_out);
    f = fopen(path, "w");
    if (f) {
      fputs(bad[k].text, f);
      fclose(f);
    }
    CHECK(run(cmd) == bad[k].rc, "bad input %zu: exit not %d", k, bad[k].rc);
    char *msg = slurp(errpath);
    char want[2100];
    snprintf(want, sizeof want, "%s%s", bad[k].want[0] == ':' ? path : "", bad[k].want);
    CHECK(msg && strstr(msg, want), "bad input %zu: message: %s", k, msg ? msg : "(none)");
    if (bad[k].rc == 2) {
      f = fopen(bad_out, "r");
      CHECK(!f, "bad input %zu: output file written", k);
      if (f)
        fclose(f);
    }
  }
  /* the output written over the input: refused, the input kept */
  snprintf(cmd, sizeof cmd, "'%s' muscles --torques '%s' --model '%s' --out '%s' 2>'%s'", gait,
           path, model, path, errpath);
  CHECK(run(cmd) == 2, "--out onto --torques: exit not 2");
  {
    const char *msg = slurp(errpath);
    CHECK(msg && strstr(msg, "is the same file as the --torques it reads"), "--out onto "
          "--torques: %s", msg ? msg : "(none)");
  }
  /* an exponent beyond the solvers' reach (from 9 on they fail on Winter's
     ordinary torques): refused */
  snprintf(cmd, sizeof cmd, "'%s' muscles --torques '%s' --model '%s' --p 12 2>'%s'", gait, path,
           model, errpath);
  CHECK(run(cmd) == 2, "--p 12: exit not 2");
  {
    const char *msg = slurp(errpath);
    CHECK(msg && strstr(msg, "a number from 2 to 8"), "--p 12: %s", msg ? msg : "(none)");
  }
  /* p = 8, the top of the range, on two rows of an ordinary walk (a normal
     simulation's t = 0.30, 0.31 s): solved, with the Ipopt fallback where the
     dual Newton stalls (Ipopt's own gradient scaling had flattened the
     objective: both right-leg rows failed with status 3) */
  {
    char p8[2048];
    snprintf(p8, sizeof p8, "%s/muscle_cli_p8.csv", work);
    FILE *g = fopen(p8, "w");
    if (g) {
      fputs("time,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle\n"
            "0.3,90.8077201,48.2244438,-1.99047009,-138.758481,-38.5173837,49.2012592\n"
            "0.31,72.2903165,33.9695159,1.66710633,-132.086967,-38.8677631,47.0793245\n", g);
      fclose(g);
    }
    for (int solver = 0; solver < 2; solver++) {
      snprintf(cmd, sizeof cmd, "'%s' muscles --torques '%s' --model '%s' --p 8%s >'%s' 2>&1",
               gait, p8, model, solver ? " --muscle-solver ipopt" : "", errpath);
      const int rc = run(cmd);
      const char *msg = slurp(errpath);
      CHECK(rc == 0 && msg && strstr(msg, "right leg: 2 samples: 2 solved") &&
                strstr(msg, "left leg: 2 samples: 2 solved"),
            "--p 8 on walking torques (%s): exit %d, %s", solver ? "ipopt" : "exact", rc,
            msg ? msg : "(none)");
    }
  }
  /* a header behind a UTF-8 byte-order mark (a spreadsheet's CSV) is read as
     without one: the same forces as the same rows without it */
  {
    char bom[2048], plain[2048], obom[2048], oplain[2048];
    snprintf(bom, sizeof bom, "%s/muscle_cli_bom.csv", work);
    snprintf(plain, sizeof plain, "%s/muscle_cli_nobom.csv", work);
    snprintf(obom, sizeof obom, "%s/muscle_cli_bom_out.csv", work);
    snprintf(oplain, sizeof oplain, "%s/muscle_cli_nobom_out.csv", work);
    const char *rows = "time,r_hip,r_knee,r_ankle,l_hip,l_knee,l_ankle\n"
                       "0,20,-10,30,20,-10,30\n0.01,25,-12,35,25,-12,35\n";
    FILE *g = fopen(bom, "w"), *h = fopen(plain, "w");
    if (g) {
      fputs("\xEF\xBB\xBF", g);
      fputs(rows, g);
      fclose(g);
    }
    if (h) {
      fputs(rows, h);
      fclose(h);
    }
    remove(obom);
    remove(oplain);
    for (int k = 0; k < 2; k++) {
      snprintf(cmd, sizeof cmd, "'%s' muscles --torques '%s' --model '%s' --out '%s' 2>'%s'",
               gait, k ? plain : bom, model, k ? oplain : obom, errpath);
      CHECK(run(cmd) == 0, "%s: exit not 0 (%s)", k ? "without a BOM" : "with a BOM", errpath);
    }
    char *a = slurp(obom); /* slurp's buffer is its own: copied before the next */
    a = a ? strdup(a) : NULL;
    const char *b = slurp(oplain);
    const char *a1 = a ? strchr(a, '\n') : NULL, *b1 = b ? strchr(b, '\n') : NULL;
    CHECK(a1 && b1 && strlen(a1) > 100 && !strcmp(a1, b1),
          "a BOM changes the forces"); /* after the first line, which names the input */
    free(a);
  }
  return failures ? 1 : 0;
}
