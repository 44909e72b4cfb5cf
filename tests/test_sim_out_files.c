/* test_sim_out_files.c — what `gait simulate --out DIR` writes (docs/outputs.md).
 *
 * samples.csv: the coordinate columns are named after the model file's
 * joints, in model order (the lists below are written from the model files,
 * not from the program), every column name ends in a unit, every row has
 * every column; a welded ankle (SACH) is no coordinate but has a reaction
 * column.  events.csv: in time order, the same events as summary.json's
 * lists, and each agrees with the recorded ground reaction force: a foot's
 * vertical force is above the 20 N contact threshold at the first sample
 * after its heel strike and at or below it at the first sample after its
 * toe-off, and the other way round a step's length (5 ms) before.  And
 * samples.csv is a torque file for `gait muscles`, which finds the forces and
 * fatigue rates `gait simulate` wrote (two code paths, one through the file).
 * --quiet prints the verdict line only. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "gu_util.h"
#include "test_json.h"

#include "test_check.h"

#define MAXCOL 160
#define MAXROW 2000

typedef struct table {
  int ncol, nrow;
  char name[MAXCOL][64];
  double *v; /* nrow x ncol */
} table;

/* A CSV of numbers under a header; returns the number of malformed rows, -1 when unreadable. */
static int table_read(const char *path, table *t)
{
  memset(t, 0, sizeof *t);
  char *text = gu_read_file(path, NULL);
  if (!text)
    return -1;
  char *save = NULL, *line = strtok_r(text, "\n", &save);
  while (line && line[0] == '#') /* gait muscles' comment lines */
    line = strtok_r(NULL, "\n", &save);
  if (!line) {
    free(text);
    return -1;
  }
  for (char *c = line, *e; c; c = e ? e + 1 : NULL) {
    e = strchr(c, ',');
    const size_t n = e ? (size_t)(e - c) : strlen(c);
    if (t->ncol < MAXCOL && n < 64) {
      memcpy(t->name[t->ncol], c, n);
      t->name[t->ncol][n] = 0;
    }
    t->ncol++;
  }
  t->v = malloc(sizeof(double) * MAXROW * MAXCOL);
  int bad = 0;
  while ((line = strtok_r(NULL, "\n", &save)) && t->nrow < MAXROW) {
    int k = 0;
    char *p = line;
    for (;;) {
      char *end;
      const double x = strtod(p, &end);
      if (end == p)
        break;
      if (k < MAXCOL)
        t->v[(size_t)t->nrow * MAXCOL + k] = x;
      k++;
      if (*end != ',')
        break;
      p = end + 1;
    }
    bad += k != t->ncol;
    t->nrow++;
  }
  free(text);
  return bad;
}

static int col(const table *t, const char *name)
{
  for (int i = 0; i < t->ncol && i < MAXCOL; i++)
    if (!strcmp(t->name[i], name))
      return i;
  return -1;
}

static double at(const table *t, int row, int c)
{
  return t->v[(size_t)row * MAXCOL + c];
}

static int ends_with(const char *s, const char *suffix)
{
  const size_t n = strlen(s), m = strlen(suffix);
  return n > m && !strcmp(s + n - m, suffix);
}

/* Event times of one list of summary.json ("right_heel_strikes": [a, b]). */
static int json_list(const char *s, const char *key, double *out, int max)
{
  char k[96];
  snprintf(k, sizeof k, "\"%s\": [", key);
  const char *p = strstr(s, k);
  if (!p)
    return -1;
  p += strlen(k);
  int n = 0;
  while (*p && *p != ']') {
    char *end;
    const double x = strtod(p, &end);
    if (end == p)
      return -1;
    if (n < max)
      out[n] = x;
    n++;
    p = end;
    while (*p == ',' || *p == ' ')
      p++;
  }
  return n;
}

static int run(const char *gait, const char *root, const char *model, double T, const char *dir)
{
  char cmd[2048];
  snprintf(cmd, sizeof cmd,
           "%s simulate --model %s/models/%s --time %g --quiet --out %s > %s.txt 2>&1",
           gait, root, model, T, dir, dir);
  const int rc = system(cmd);
  return rc == -1 ? -1 : WEXITSTATUS(rc);
}

static void check_walker(const char *gait, const char *root, const char *tmp, const char *model,
                         const char *const *coords, int ncoord, const char *weld)
{
  char dir[512];
  snprintf(dir, sizeof dir, "%s/%s", tmp, model);
  const double T = 3.0;
  const int rc = run(gait, root, model, T, dir);
  CHECK(rc == 0, "%s: simulate exit %d", model, rc);
  char path[700];
  /* --quiet: the verdict line and nothing else */
  snprintf(path, sizeof path, "%s.txt", dir);
  char *said = gu_read_file(path, NULL);
  CHECK(said && !strcmp(said, "verdict: WALKS\n"), "%s: --quiet printed '%s'", model,
        said ? said : "(nothing)");
  free(said);
  table t;
  snprintf(path, sizeof path, "%s/samples.csv", dir);
  const int bad = table_read(path, &t);
  CHECK(bad == 0, "%s: samples.csv: %d rows without every column", model, bad);
  if (bad < 0)
    return;
  CHECK(t.nrow == (int)(T * 100) + 1, "%s: %d samples in %g s at 100 Hz", model, t.nrow, T);
  CHECK(!strcmp(t.name[0], "t_s"), "%s: first column '%s'", model, t.name[0]);
  /* the coordinates, in model order, with units */
  int nq = 0;
  for (int i = 0; i < t.ncol; i++)
    if (!strncmp(t.name[i], "q_", 2))
      nq++;
  CHECK(nq == ncoord, "%s: %d coordinate columns, the model has %d", model, nq, ncoord);
  for (int i = 0; i < ncoord; i++) {
    const char *u = i < 2 ? "m" : "rad";
    char q[64], qd[64], tau[64];
    snprintf(q, sizeof q, "q_%s_%s", coords[i], u);
    snprintf(qd, sizeof qd, "qd_%s_%s_s", coords[i], u);
    snprintf(tau, sizeof tau, "tau_%s_%s", coords[i], i < 2 ? "N" : "Nm");
    CHECK(col(&t, q) == 1 + i, "%s: column %s at %d, not %d", model, q, col(&t, q), 1 + i);
    CHECK(col(&t, qd) == 1 + ncoord + i, "%s: column %s at %d", model, qd, col(&t, qd));
    CHECK(col(&t, tau) > 0, "%s: no column %s", model, tau);
  }
  char wc[64];
  snprintf(wc, sizeof wc, "weld_%s_Nm", weld ? weld : "r_ankle");
  CHECK((col(&t, wc) > 0) == (weld != NULL), "%s: column %s %s", model, wc,
        weld ? "missing" : "present");
  static const char *const units[] = {"_s", "_m", "_rad", "_m_s", "_rad_s", "_N", "_Nm", "_MPa"};
  for (int i = 0; i < t.ncol && i < MAXCOL; i++) {
    int ok = 0;
    for (size_t u = 0; u < sizeof units / sizeof *units; u++)
      ok |= ends_with(t.name[i], units[u]);
    CHECK(ok, "%s: column '%s' has no unit", model, t.name[i]);
  }
  /* the root carries no actuator: internal torques only */
  const int tx = col(&t, "tau_x_N");
  for (int k = 0; tx > 0 && k < t.nrow; k++)
    if (at(&t, k, tx) != 0.0) {
      CHECK(0, "%s: tau_x_N %g at row %d", model, at(&t, k, tx), k);
      break;
    }

  /* events.csv against summary.json and the recorded forces */
  snprintf(path, sizeof path, "%s/summary.json", dir);
  char *sum = gu_read_file(path, NULL);
  snprintf(path, sizeof path, "%s/events.csv", dir);
  char *ev = gu_read_file(path, NULL);
  CHECK(sum && ev, "%s: summary.json or events.csv missing", model);
  if (sum && ev) {
    CHECK(!strncmp(ev, "t_s,foot,event\n", 15), "%s: events.csv header", model);
    static const char *const foot[2] = {"right", "left"};
    static const char *const kind[2] = {"heel_strike", "toe_off"};
    static const char *const key[2][2] = {{"right_heel_strikes", "right_toe_offs"},
                                          {"left_heel_strikes", "left_toe_offs"}};
    const int fy[2] = {col(&t, "grf_r_y_N"), col(&t, "grf_l_y_N")};
    double js[2][2][64];
    int jn[2][2], seen[2][2] = {{0, 0}, {0, 0}}, rows = 0;
    for (int s = 0; s < 2; s++)
      for (int e = 0; e < 2; e++)
        jn[s][e] = json_list(sum, key[s][e], js[s][e], 64);
    double last = -1;
    char *save = NULL;
    for (char *line = strtok_r(ev + 15, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
      char fs[16] = "", ks[16] = "";
      double tt;
      if (sscanf(line, "%lf,%15[a-z],%15[a-z_]", &tt, fs, ks) != 3) {
        CHECK(0, "%s: events.csv row '%s'", model, line);
        continue;
      }
      rows++;
      const int s = !strcmp(fs, "left"), e = !strcmp(ks, "toe_off");
      CHECK(!strcmp(fs, foot[s]) && !strcmp(ks, kind[e]), "%s: event '%s'", model, line);
      CHECK(tt >= last, "%s: events out of order at %s", model, line);
      last = tt;
      const int i = seen[s][e]++;
      CHECK(i < jn[s][e] && i < 64 && fabs(js[s][e][i] - tt) <= 5.1e-5,
            "%s: event %s: summary.json's %s[%d] is %g", model, line, key[s][e], i,
            i < jn[s][e] && i < 64 ? js[s][e][i] : NAN);
      /* the force around it: the first sample after it, and one 5 ms before */
      int after = -1, before = -1;
      for (int k = 0; k < t.nrow; k++) {
        if (after < 0 && at(&t, k, 0) >= tt)
          after = k;
        if (at(&t, k, 0) < tt - 0.005)
          before = k;
      }
      if (after >= 0 && fy[s] > 0) {
        const double fa = at(&t, after, fy[s]);
        CHECK(e ? fa <= 20.0 : fa > 20.0, "%s: %s at %.4f: %g N at %.2f s", model, line, tt, fa,
              at(&t, after, 0));
      }
      if (before >= 0 && fy[s] > 0) {
        const double fb = at(&t, before, fy[s]);
        CHECK(e ? fb > 20.0 : fb <= 20.0, "%s: %s at %.4f: %g N at %.2f s", model, line, tt, fb,
              at(&t, before, 0));
      }
    }
    for (int s = 0; s < 2; s++)
      for (int e = 0; e < 2; e++)
        CHECK(seen[s][e] == jn[s][e], "%s: %d %s in events.csv, %d in summary.json", model,
              seen[s][e], key[s][e], jn[s][e]);
    /* 3 s of walking at about one stride per second: two or more of each */
    CHECK(rows >= 8, "%s: %d events in %g s", model, rows, T);
  }
  /* samples.csv is gait muscles' torque file as it stands: the same forces and
     fatigue rates from the file's torques (printed to 9 digits) */
  if (weld == NULL) {
    char cmd[2048];
    snprintf(cmd, sizeof cmd,
             "%s muscles --torques %s/samples.csv --model %s/models/%s --out %s/forces.csv > "
             "%s/muscles.txt 2>&1",
             gait, dir, root, model, dir, dir);
    const int mrc = system(cmd);
    CHECK(mrc != -1 && WEXITSTATUS(mrc) == 0, "%s: gait muscles on samples.csv: exit %d", model,
          WEXITSTATUS(mrc));
    table f;
    snprintf(path, sizeof path, "%s/forces.csv", dir);
    table_read(path, &f); /* its status columns are words: read up to them */
    CHECK(f.nrow == t.nrow, "%s: gait muscles wrote %d rows for %d samples", model, f.nrow,
          t.nrow);
    int ncmp = 0;
    double worst = 0;
    for (int i = 1; i < f.ncol && i < MAXCOL; i++) {
      char name[96];
      const int rate = !strncmp(f.name[i], "fatigue_rate_", 13);
      if (rate)
        snprintf(name, sizeof name, "fatigue_rate_%s_MPa",
                 strcmp(f.name[i] + 13, "left") ? "r" : "l");
      else
        snprintf(name, sizeof name, "F_%s_N", f.name[i]);
      const int c = col(&t, name);
      if (!strncmp(f.name[i], "status_", 7))
        continue;
      CHECK(c > 0, "%s: gait muscles' column %s has no %s in samples.csv", model, f.name[i],
            name);
      if (c <= 0)
        continue;
      ncmp++;
      double big = 0;
      for (int k = 0; k < t.nrow && k < f.nrow; k++)
        big = fmax(big, fabs(at(&t, k, c)));
      for (int k = 0; k < t.nrow && k < f.nrow; k++)
        worst = fmax(worst, fabs(at(&f, k, i) - at(&t, k, c)) / (big > 0 ? big : 1));
    }
    CHECK(ncmp >= 2 * 6 + 2, "%s: %d columns compared", model, ncmp);
    CHECK(worst <= 1e-6, "%s: gait muscles vs gait simulate: %g of a column's largest", model,
          worst);
    free(f.v);
  }
  free(sum);
  free(ev);
  free(t.v);
}

int main(int argc, char **argv)
{
  if (argc < 3)
    return 2;
  const char *gait = argv[1], *root = argv[2];
  char tmp[] = "/tmp/gait-sim-out-XXXXXX";
  if (!mkdtemp(tmp))
    return 2;
  /* from the model files: the free root, then the joints in file order */
  static const char *const normal[] = {"x",      "y",     "pitch",  "r_hip", "r_knee",
                                       "r_ankle", "l_hip", "l_knee", "l_ankle"};
  static const char *const sach[] = {"x", "y", "pitch", "r_hip", "r_knee", "l_hip", "l_knee"};
  check_walker(gait, root, tmp, "normal.yaml", normal, 9, NULL);
  check_walker(gait, root, tmp, "flexible-ankle.yaml", normal, 9, NULL);
  check_walker(gait, root, tmp, "sach.yaml", sach, 7, "r_ankle");
  /* --no-muscles: summary.json says so ("muscles": null, still valid JSON),
     and settle_t is the settling's full length when the walker did not fall */
  {
    char dir[600], c2[2048], path[700];
    snprintf(dir, sizeof dir, "%s/nomus", tmp);
    snprintf(c2, sizeof c2,
             "%s simulate --model %s/models/normal.yaml --time 1 --no-muscles --quiet --out %s "
             "> %s.txt 2>&1", gait, root, dir, dir);
    const int rc = system(c2);
    CHECK(rc != -1 && WIFEXITED(rc), "--no-muscles: simulate did not run");
    snprintf(path, sizeof path, "%s/summary.json", dir);
    char *sum = gu_read_file(path, NULL);
    CHECK(sum && tj_valid(sum), "--no-muscles: %s missing or not JSON", path);
    CHECK(sum && strstr(sum, "\n  \"muscles\": null,\n"), "--no-muscles: no \"muscles\": null");
    CHECK(sum && strstr(sum, "\"settled_s\": 10.000000") &&
              strstr(sum, "\"settle_t\": 10.000000") && strstr(sum, "\"settle_fell\": false"),
          "--no-muscles: settled_s / settle_t / settle_fell not 10, 10, false");
    free(sum);
  }
  char cmd[600];
  snprintf(cmd, sizeof cmd, "rm -rf %s", tmp);
  if (system(cmd) != 0)
    fprintf(stderr, "could not remove %s\n", tmp);
  printf("%s: %d failures\n", failures ? "FAIL" : "ok", failures);
  return failures ? 1 : 0;
}
