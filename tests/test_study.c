/* test_study.c — the study's library against closed forms, and checks of the
 * files `gait study --quick` writes.
 *   test_study energy|cycle|table|mot|report|plot DIR   unit cases (DIR: scratch)
 *   test_study outputs DIR                               every study output in DIR
 *   test_study usage GAIT_STUDY_DRIVER MODELS DIR        bad usage exits 2, before any
 *       work: bad options, --out onto a file, a bad model file anywhere in
 *       --models, two models of one name
 *   test_study resume GAIT_STUDY_DRIVER MODELS DATA DIR  a study killed (SIGKILL)
 *       after its search's first poll and resumed writes the files of an
 *       uninterrupted study, byte for byte; a checkpoint of another model is
 *       refused */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define M_PI 3.14159265358979323846

#include "cycle_avg.h"
#include "gu_util.h"
#include "mech_energy.h"
#include "mot_write.h"
#include "plot_gait.h"
#include "report_html.h"
#include "study_table.h"
#include "test_check.h"

static double rel(double a, double b)
{
  return fabs(a - b) / fmax(fabs(b), 1e-300);
}

/* ---- energy: closed forms ------------------------------------------------- */
static int t_energy(void)
{
  const double g = 9.81, m = 3.0, I = 0.2;
  enum { NS = 401 };
  static double com[NS * 2], vcom[NS * 2], om[NS], t[NS];
  /* 1. free fall from rest through height h: E_p + E_k is constant, so COM
     work (Eq. 2.5) is 0 and the within-segment sum (2.10) too, while Eq. 2.9
     counts |dPE| = |dKE| = m g h each. */
  const double h0 = 2.0, T = sqrt(2 * h0 / g);
  for (int k = 0; k < NS; k++) {
    t[k] = T * k / (NS - 1);
    com[2 * k] = 0.3;
    com[2 * k + 1] = h0 - 0.5 * g * t[k] * t[k];
    vcom[2 * k] = 0;
    vcom[2 * k + 1] = -g * t[k];
    om[k] = 0;
  }
  me_segments s = {NS, 1, com, vcom, om, &m, &I, g};
  CHECK(me_com_work(&s) < 1e-9 * m * g * h0, "free fall COM work %g", me_com_work(&s));
  CHECK(me_seg_within(&s) < 1e-9 * m * g * h0, "free fall Eq 2.10 %g", me_seg_within(&s));
  CHECK(rel(me_seg_no_transfer(&s), 2 * m * g * h0) < 1e-9, "free fall Eq 2.9 %g vs %g",
        me_seg_no_transfer(&s), 2 * m * g * h0);
  /* 2. lift at constant velocity through dh: COM work = m g dh exactly */
  for (int k = 0; k < NS; k++) {
    com[2 * k + 1] = 0.5 + 0.25 * k / (NS - 1);
    vcom[2 * k + 1] = 0.4;
  }
  CHECK(rel(me_com_work(&s), m * g * 0.25) < 1e-12, "lift COM work %g vs %g", me_com_work(&s),
        m * g * 0.25);
  /* 3. a physical pendulum (COM at distance L from the pivot) over one half
     swing -th0 .. th0: angle samples th_k = -th0 cos(pi k/N), angular speed from
     energy conservation, so KE + RE + PE is constant at every sample.
     Eq. 2.10 (and 2.11, one segment) ~ 0; Eq. 2.9 = 4 m g L (1 - cos th0):
     PE falls and rises by m g L (1 - cos th0), KE + RE rise and fall by the
     same total, split between KE and RE in the fixed ratio m L^2 : I. */
  const double L = 0.4, th0 = 0.6;
  for (int k = 0; k < NS; k++) {
    const double th = -th0 * cos(M_PI * k / (NS - 1));
    const double w = sqrt(fmax(0.0, 2 * m * g * L * (cos(th) - cos(th0)) / (I + m * L * L)));
    com[2 * k] = L * sin(th);
    com[2 * k + 1] = -L * cos(th);
    vcom[2 * k] = L * w * cos(th);
    vcom[2 * k + 1] = L * w * sin(th);
    om[k] = w;
  }
  const double drop = m * g * L * (1 - cos(th0));
  CHECK(me_seg_within(&s) < 1e-9 * drop, "pendulum Eq 2.10 %g", me_seg_within(&s));
  CHECK(me_seg_between(&s) < 1e-9 * drop, "pendulum Eq 2.11 %g", me_seg_between(&s));
  CHECK(rel(me_seg_no_transfer(&s), 4 * drop) < 1e-9, "pendulum Eq 2.9 %g vs %g",
        me_seg_no_transfer(&s), 4 * drop);
  /* 4. two segments exchanging energy (one gains what the other loses):
     Eq. 2.10 counts both, Eq. 2.11 neither. */
  {
    static double c2[NS * 4], v2[NS * 4], o2[NS * 2];
    const double ms[2] = {1.0, 1.0}, is[2] = {0.0, 0.0};
    for (int k = 0; k < NS; k++) {
      const double y = 0.1 * k / (NS - 1);
      c2[4 * k + 1] = y;        /* segment 0 rises */
      c2[4 * k + 3] = 1.0 - y;  /* segment 1 falls as much */
      v2[4 * k] = v2[4 * k + 1] = v2[4 * k + 2] = v2[4 * k + 3] = 0;
      c2[4 * k] = c2[4 * k + 2] = 0;
      o2[2 * k] = o2[2 * k + 1] = 0;
    }
    me_segments s2 = {NS, 2, c2, v2, o2, ms, is, g};
    CHECK(rel(me_seg_within(&s2), 2 * g * 0.1) < 1e-9, "exchange Eq 2.10 %g", me_seg_within(&s2));
    CHECK(me_seg_between(&s2) < 1e-12, "exchange Eq 2.11 %g", me_seg_between(&s2));
  }
  /* 5. constant joint power: M = 30 N m, thd = -2 rad/s on one joint, 5 N m,
     1 rad/s on another, over 1.5 s: W = |(-60) + 5| * 1.5 */
  {
    static double M[NS * 2], thd[NS * 2];
    for (int k = 0; k < NS; k++) {
      t[k] = 1.5 * k / (NS - 1);
      M[2 * k] = 30, thd[2 * k] = -2;
      M[2 * k + 1] = 5, thd[2 * k + 1] = 1;
    }
    CHECK(rel(me_joint_power_work(NS, 2, t, M, thd), 55 * 1.5) < 1e-12, "joint power %g",
          me_joint_power_work(NS, 2, t, M, thd));
  }
  return 0;
}

/* ---- cycle averaging ------------------------------------------------------ */
static int t_cycle(void)
{
  enum { N = 2001 };
  static double t[N], y[N], ofs[N];
  const double P = 1.0;
  /* 5 strides of y = sin(2 pi t) + stride offset (+a, -a, +a, -a, ...) */
  for (int k = 0; k < N; k++) {
    t[k] = 5.0 * k / (N - 1);
    ofs[k] = 0.0;
  }
  double b[CYCLE_MAXSTRIDE];
  int nb = cycle_bounds_pattern(N, t, ofs, P, 0.0, 0.0, b, CYCLE_MAXSTRIDE);
  /* crossings at 1, 2, 3, 4, 5 (t = 0 is the start, not a crossing) */
  CHECK(nb == 5, "pattern bounds %d", nb);
  for (int i = 0; i < nb; i++)
    CHECK(fabs(b[i] - (i + 1)) < 1e-9, "bound %d at %g", i, b[i]);
  /* a constant clock offset of 0.25 s moves every expected contact 0.25 s earlier */
  for (int k = 0; k < N; k++)
    ofs[k] = 0.25;
  nb = cycle_bounds_pattern(N, t, ofs, P, 0.0, 0.0, b, CYCLE_MAXSTRIDE);
  CHECK(nb == 5 && fabs(b[0] - 0.75) < 1e-9, "offset bounds %d %g", nb, b[0]);
  /* left leg, half a period later in phase */
  nb = cycle_bounds_pattern(N, t, NULL, P, -0.5, 0.0, b, CYCLE_MAXSTRIDE);
  CHECK(nb == 5 && fabs(b[0] - 0.5) < 1e-9, "left bounds %d %g", nb, b[0]);
  /* skip */
  nb = cycle_bounds_pattern(N, t, NULL, P, 0.0, 2.5, b, CYCLE_MAXSTRIDE);
  CHECK(nb == 3 && fabs(b[0] - 3.0) < 1e-9, "skipped bounds %d %g", nb, b[0]); /* 3, 4, 5 */
  /* averaging: strides [0,1],[1,2],[2,3],[3,4] with offsets +a, -a, +a, -a */
  const double a = 0.3;
  for (int k = 0; k < N; k++) {
    const int s = (int)floor(t[k] - 1e-12);
    y[k] = sin(2 * M_PI * t[k]) + ((s % 2) ? -a : a);
  }
  const double bd[5] = {0.0, 1.0, 2.0, 3.0, 4.0};
  cycle_stat st;
  const int ns = cycle_average(N, t, y, 5, bd, &st);
  CHECK(ns == 4, "strides %d", ns);
  /* interior points (the stride ends touch the neighbour's offset) */
  double emax = 0, smax = 0;
  const double sd_exact = a * sqrt(4.0 / 3.0); /* values +a,-a,+a,-a: var = 4a^2/3 */
  for (int j = 1; j < CYCLE_NPT - 1; j++) {
    emax = fmax(emax, fabs(st.mean[j] - sin(2 * M_PI * j / 100.0)));
    smax = fmax(smax, fabs(st.sd[j] - sd_exact));
  }
  /* linear interpolation of a sine sampled at 400 Hz: error <= (2 pi)^2 h^2 / 8 */
  CHECK(emax < 4e-5, "mean error %g", emax);
  CHECK(smax < 1e-9, "sd error %g", smax);
  CHECK(st.pct[0] == 0 && st.pct[100] == 100, "pct axis");
  /* events: strikes before the skip are dropped */
  const double hs[4] = {0.4, 1.4, 2.4, 3.4};
  nb = cycle_bounds_events(4, hs, 1.0, b, CYCLE_MAXSTRIDE);
  CHECK(nb == 3 && b[0] == 1.4, "event bounds %d", nb);
  /* a stride beyond the data is not averaged */
  const double bd2[3] = {3.0, 4.0, 6.0};
  CHECK(cycle_average(N, t, y, 3, bd2, &st) == 1, "uncovered stride averaged");

  /* contact timing against the pattern clock: a foot loaded (500 N) from 88 %
     of each cycle to 55 % of the next, sampled at 400 Hz; the 10 N crossings are
     interpolated across a 0 -> 500 N jump, so within one sample (0.25 %) */
  static double fy[N];
  for (int k = 0; k < N; k++) {
    const double u = t[k] - floor(t[k]);
    fy[k] = u >= 0.88 || u < 0.55 ? 500.0 : 0.0;
    ofs[k] = 0.0;
  }
  double hc, to;
  int nc = cycle_contact_timing(N, t, ofs, fy, 10.0, P, 0.0, 0.0, &hc, &to);
  /* contacts from 0.88, 1.88, 2.88, 3.88 (the one loaded at t = 0 has no start
     and the one from 4.88 no end) */
  CHECK(nc == 4 && fabs(hc - 88.0) < 0.25 && fabs(to - 55.0) < 0.25,
        "contact timing %d: heel contact %g %%, toe-off %g %%", nc, hc, to);
  /* the legs' clock 0.05 s ahead: every phase 5 % later, the contact at 93 % */
  for (int k = 0; k < N; k++)
    ofs[k] = 0.05;
  nc = cycle_contact_timing(N, t, ofs, fy, 10.0, P, 0.0, 0.0, &hc, &to);
  CHECK(nc == 4 && fabs(hc - 93.0) < 0.25 && fabs(to - 60.0) < 0.25,
        "offset contact timing %d: %g %%, %g %%", nc, hc, to);
  /* 0.1 s ahead until 2.5 s, then 0.15 s: contacts at 98, 98, 3, 3 %, averaged
     on the circle to 0.5 % (their plain mean is 50.5), toe-offs at 65, 70, 70,
     70 % */
  for (int k = 0; k < N; k++)
    ofs[k] = t[k] < 2.5 ? 0.1 : 0.15;
  nc = cycle_contact_timing(N, t, ofs, fy, 10.0, P, 0.0, 0.0, &hc, &to);
  CHECK(nc == 4 && fabs(hc - 0.5) < 0.25 && fabs(to - 68.75) < 0.25,
        "wrapped contact timing %d: %g %%, %g %%", nc, hc, to);
  /* a 0.05 s touch at 70 % of each cycle is not a stance; t_skip drops the
     contacts that begin before it; the left leg's phase is half a cycle on */
  for (int k = 0; k < N; k++) {
    const double u = t[k] - floor(t[k]);
    if (u >= 0.70 && u < 0.75)
      fy[k] = 300.0;
    ofs[k] = 0.0;
  }
  nc = cycle_contact_timing(N, t, ofs, fy, 10.0, P, -0.5, 1.5, &hc, &to);
  CHECK(nc == 3 && fabs(hc - 38.0) < 0.25 && fabs(to - 5.0) < 0.25,
        "skip, touch, left leg %d: %g %%, %g %%", nc, hc, to);
  nc = cycle_contact_timing(N, t, ofs, fy, 1e9, P, 0.0, 0.0, &hc, &to);
  CHECK(nc == 0 && isnan(hc) && isnan(to), "no contact: %d %g %g", nc, hc, to);
  return 0;
}

/* ---- tables --------------------------------------------------------------- */
static char *slurp(const char *path)
{
  size_t n;
  return gu_read_file(path, &n);
}

typedef struct csvinfo {
  int rows, cols, bad_rows, nonfinite;
} csvinfo;
static int csv_check(const char *path, int first_num, csvinfo *ci);

static int t_table(const char *dir)
{
  mkdir(dir, 0777);
  study_table *t = calloc(1, sizeof *t);
  stab_init(t, "test table", 3);
  const char *h[3] = {"name", "a", "b"};
  stab_row(t, h);
  const char *r1[3] = {"first", "1.00", "22.5"};
  stab_row(t, r1);
  stab_note(t, "a note");
  char base[1024], err[256], path[1100];
  snprintf(base, sizeof base, "%s/t", dir);
  CHECK(stab_write(t, base, err, sizeof err) == 0, "write: %s", err);
  snprintf(path, sizeof path, "%s.csv", base);
  char *csv = slurp(path);
  CHECK(csv && !strcmp(csv, "name,a,b\nfirst,1.00,22.5\n"), "csv content: %s", csv ? csv : "");
  snprintf(path, sizeof path, "%s.txt", base);
  char *txt = slurp(path);
  CHECK(txt && strstr(txt, "first  1.00  22.5") && strstr(txt, "a note"), "txt: %s",
        txt ? txt : "");
  free(csv);
  free(txt);

  /* a cell with a comma and one with quotes: quoted in the CSV (RFC 4180),
     the text unchanged in both files */
  stab_init(t, "quoted", 3);
  stab_row(t, h);
  const char *r2[3] = {"fatigue, this window", "say \"x\"", "3"};
  stab_row(t, r2);
  CHECK(stab_write(t, base, err, sizeof err) == 0, "write: %s", err);
  snprintf(path, sizeof path, "%s.csv", base);
  csv = slurp(path);
  CHECK(csv && !strcmp(csv, "name,a,b\n\"fatigue, this window\",\"say \"\"x\"\"\",3\n"),
        "csv content: %s", csv ? csv : "");
  csvinfo ci;
  CHECK(csv_check(path, 2, &ci) == 0 && ci.rows == 1 && ci.cols == 3 && !ci.bad_rows,
        "csv fields: rows %d cols %d bad %d", ci.rows, ci.cols, ci.bad_rows);
  snprintf(path, sizeof path, "%s.txt", base);
  txt = slurp(path);
  CHECK(txt && strstr(txt, "fatigue, this window") && strstr(txt, "say \"x\""), "txt: %s",
        txt ? txt : "");
  free(csv);
  free(txt);

  /* headings over spans of columns: in the text a row of dash rules with the
     heading centred (a heading longer than its columns widens them); in the
     CSV each header cell names its heading */
  stab_init(t, "grouped", 5);
  const char *g0[5] = {"q", "ours", "thesis", "x", "y"};
  stab_row(t, g0);
  const char *g1[5] = {"speed", "1.34", "1.54", "7", "8"};
  stab_row(t, g1);
  stab_group(t, 1, "Normal");
  stab_group(t, 2, "Normal");
  stab_group(t, 3, "A much longer heading");
  stab_group(t, 4, "yy"); /* 1 column, 2 characters: widened, no room for a rule */
  CHECK(stab_write(t, base, err, sizeof err) == 0, "write: %s", err);
  snprintf(path, sizeof path, "%s.csv", base);
  csv = slurp(path);
  CHECK(csv && !strcmp(csv, "q,Normal (ours),Normal (thesis),A much longer heading (x),yy (y)\n"
                            "speed,1.34,1.54,7,8\n"),
        "grouped csv: %s", csv ? csv : "");
  snprintf(path, sizeof path, "%s.txt", base);
  txt = slurp(path);
  /* widths: q/speed 5, ours 4, thesis 6 (span 4 + 2 + 6 = 12 >= "Normal" + 2),
     x widened to the 21-character heading, y to its 2-character one */
  const char *want = "grouped\n\n"
                     "       -- Normal --  A much longer heading  yy\n"
                     "q      ours  thesis                      x   y\n"
                     "----------------------------------------------\n"
                     "speed  1.34    1.54                      7   8\n";
  CHECK(txt && !strcmp(txt, want), "grouped txt:\n%s\nwant:\n%s", txt ? txt : "", want);
  free(csv);
  free(txt);
  free(t);
  return 0;
}

/* ---- .mot ----------------------------------------------------------------- */
static int t_mot(const char *dir)
{
  mkdir(dir, 0777);
  enum { N = 5 };
  double t[N], x[N], y[N], p[N], q[2][3][N];
  for (int k = 0; k < N; k++) {
    t[k] = 0.01 * k;
    x[k] = 0.1 * k;
    y[k] = 0.9;
    p[k] = M_PI / 180.0 * k; /* k degrees */
    for (int s = 0; s < 2; s++)
      for (int j = 0; j < 3; j++)
        q[s][j][k] = (j == 1 ? -0.5 : 0.25) + s;
  }
  mot_data d = {"unit", N, t, {x, y, p}, {{q[0][0], q[0][1], q[0][2]}, {q[1][0], q[1][1], q[1][2]}}};
  char path[1100], err[256];
  snprintf(path, sizeof path, "%s/unit.mot", dir);
  CHECK(mot_write(path, &d, err, sizeof err) == 0, "mot: %s", err);
  FILE *f = fopen(path, "r");
  char line[1024];
  int nrows = -1, ncols = -1, indeg = 0, endh = 0, rows = 0;
  while (f && fgets(line, sizeof line, f)) {
    if (!endh) {
      sscanf(line, "nRows=%d", &nrows);
      sscanf(line, "nColumns=%d", &ncols);
      indeg |= !strcmp(line, "inDegrees=yes\n");
      endh = !strcmp(line, "endheader\n");
      continue;
    }
    if (!strncmp(line, "time\t", 5)) {
      CHECK(strstr(line, "pelvis_tilt\tpelvis_tx\tpelvis_ty\thip_flexion_r\tknee_angle_r\t"
                         "ankle_angle_r\thip_flexion_l") != NULL,
            "labels %s", line);
      continue;
    }
    double v[16];
    int nv = 0;
    for (char *s = strtok(line, "\t\n"); s && nv < 16; s = strtok(NULL, "\t\n"))
      v[nv++] = strtod(s, NULL);
    CHECK(nv == ncols, "row %d has %d values", rows, nv);
    CHECK(fabs(v[1] - rows) < 1e-6, "pelvis_tilt in degrees %g", v[1]);
    CHECK(fabs(v[5] - (-0.5 * 180 / M_PI)) < 1e-4, "knee_angle_r %g (flexion negative)", v[5]);
    rows++;
  }
  if (f)
    fclose(f);
  CHECK(nrows == N && ncols == MOT_NCOL && indeg && endh && rows == N, "header %d %d %d %d %d",
        nrows, ncols, indeg, endh, rows);
  return 0;
}

/* ---- report pieces ------------------------------------------------------- */
static int t_report(const char *dir)
{
  mkdir(dir, 0777);
  char path[1100];
  snprintf(path, sizeof path, "%s/b64.txt", dir);
  FILE *f = fopen(path, "w");
  report_base64(f, (const unsigned char *)"Man", 3);
  fputc(' ', f);
  report_base64(f, (const unsigned char *)"Ma", 2);
  fputc(' ', f);
  report_base64(f, (const unsigned char *)"M", 1);
  fputc(' ', f);
  report_escape(f, "<a&\">");
  fclose(f);
  char *s = slurp(path);
  CHECK(s && !strcmp(s, "TWFu TWE= TQ== &lt;a&amp;&quot;&gt;"), "base64/escape: %s", s ? s : "");
  free(s);
  /* a table or figure that is a FIFO (no writer): "not available", at once
     (reading it back blocked the study for ever); the alarm ends a hang */
  char fifo[1200];
  snprintf(fifo, sizeof fifo, "%s/table.csv", dir);
  remove(fifo);
  CHECK(mkfifo(fifo, 0600) == 0, "mkfifo %s: %s", fifo, strerror(errno));
  f = fopen(path, "w");
  alarm(20);
  CHECK(f && report_csv_table(f, fifo, "a FIFO") == -1 && report_png(f, fifo, "a FIFO") == -1,
        "a FIFO read back as a table or figure");
  alarm(0);
  if (f)
    fclose(f);
  s = slurp(path);
  CHECK(s && strstr(s, "table not available: a FIFO") && strstr(s, "figure not available"),
        "FIFO: %s", s ? s : "");
  free(s);
  remove(fifo);
  return 0;
}

/* ---- PNG checks ----------------------------------------------------------- */
static long png_check(const char *path, int *w, int *h)
{
  FILE *f = fopen(path, "rb");
  if (!f)
    return -1;
  unsigned char b[24], e[12];
  const size_t n = fread(b, 1, 24, f);
  fseek(f, 0, SEEK_END);
  const long size = ftell(f);
  /* the last chunk: IEND (a file cut short has none) */
  const int tail = size >= 36 && fseek(f, size - 12, SEEK_SET) == 0 && fread(e, 1, 12, f) == 12;
  fclose(f);
  static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
  if (n != 24 || memcmp(b, "\x89PNG\r\n\x1a\n", 8) || memcmp(b + 12, "IHDR", 4) || !tail ||
      memcmp(e, iend, 12))
    return -1;
  *w = b[16] << 24 | b[17] << 16 | b[18] << 8 | b[19];
  *h = b[20] << 24 | b[21] << 16 | b[22] << 8 | b[23];
  return size;
}

static int t_plot(const char *dir)
{
  mkdir(dir, 0777);
  static double x[101], y[101], lo[101], hi[101];
  for (int i = 0; i < 101; i++) {
    x[i] = i;
    y[i] = sin(i / 15.0);
    lo[i] = y[i] - 0.1;
    hi[i] = y[i] + 0.1;
  }
  plot_figure *fig = calloc(1, sizeof *fig);
  fig->title = "unit figure";
  fig->nrow = 1;
  fig->ncol = 2;
  fig->npanel = 2;
  fig->width = 900;
  fig->height = 400;
  for (int p = 0; p < 2; p++) {
    fig->p[p].title = "panel";
    fig->p[p].xlabel = "% gait cycle";
    fig->p[p].ylabel = "angle, deg";
    fig->p[p].ncurve = 2;
    fig->p[p].legend = p == 1;
    fig->p[p].c[0] = (plot_curve){101, x, y, lo, hi, 0, PLOT_SOLID, "ours"};
    fig->p[p].c[1] = (plot_curve){101, x, lo, NULL, NULL, 0, PLOT_REFERENCE, "reference"};
  }
  char path[1100], err[256];
  snprintf(path, sizeof path, "%s/unit.png", dir);
  remove(path);
  CHECK(plot_figure_png(fig, path, err, sizeof err) == 0, "plot: %s", err);
  {
    /* a figure that cannot be written: a message naming it (PLplot itself
       would exit the process when it cannot open its file) */
    char bad[1200], e2[256] = "";
    snprintf(bad, sizeof bad, "%s/no-such-dir/unit.png", dir);
    CHECK(plot_figure_png(fig, bad, e2, sizeof e2) != 0 && strstr(e2, "no-such-dir/unit.png") &&
              strstr(e2, "cannot write: No such file or directory"),
          "plot into a missing directory: '%s'", e2);
  }
  int w = 0, h = 0;
  const long size = png_check(path, &w, &h);
  CHECK(size > 5000 && w == 900 && h == 400, "png %ld bytes %dx%d", size, w, h);
  /* no temporary left behind */
  char tmp[1200];
  snprintf(tmp, sizeof tmp, "%s.tmp.%ld.png", path, (long)getpid());
  FILE *tf = fopen(tmp, "rb");
  CHECK(!tf, "temporary file left: %s", tmp);
  if (tf)
    fclose(tf);
  /* through a symbolic link: the file it names is the figure, the link stays */
  char target[1100], link[1100];
  snprintf(target, sizeof target, "%s/target.png", dir);
  snprintf(link, sizeof link, "%s/link.png", dir);
  remove(link);
  FILE *tg = fopen(target, "w");
  if (tg) {
    fputs("not a png\n", tg);
    fclose(tg);
  }
  CHECK(symlink("target.png", link) == 0, "symlink %s: %s", link, strerror(errno));
  CHECK(plot_figure_png(fig, link, err, sizeof err) == 0, "plot through a link: %s", err);
  struct stat st;
  CHECK(lstat(link, &st) == 0 && S_ISLNK(st.st_mode), "%s is no longer a link", link);
  CHECK(png_check(target, &w, &h) > 5000, "%s: no PNG through the link", target);
  /* onto a directory: an error naming it, no crash */
  err[0] = 0;
  CHECK(plot_figure_png(fig, dir, err, sizeof err) != 0 && strstr(err, dir),
        "plot onto a directory: '%s'", err);
  free(fig);
  return 0;
}

/* ---- outputs of `gait study --quick` -------------------------------------- */

/* Parse a CSV: header + rows with the header's column count; numeric cells
 * (from column first_num on) must be finite numbers or "N/A". */
/* RFC 4180 fields: quoted ones may hold commas and doubled quotes (the study's
 * cells are single-line text). */
static int csv_check(const char *path, int first_num, csvinfo *ci)
{
  memset(ci, 0, sizeof *ci);
  char *s = slurp(path);
  if (!s)
    return -1;
  char *save = NULL;
  int line = 0;
  for (char *l = strtok_r(s, "\n", &save); l; l = strtok_r(NULL, "\n", &save), line++) {
    int nc = 0;
    char *c = l;
    for (;;) {
      char field[512];
      size_t n = 0;
      if (*c == '"') { /* quoted: to the closing quote, "" is one quote */
        for (c++; *c && !(c[0] == '"' && c[1] != '"'); c++) {
          if (c[0] == '"')
            c++;
          if (n + 1 < sizeof field)
            field[n++] = *c;
        }
        if (*c == '"')
          c++;
        else
          ci->bad_rows++; /* never closed */
        if (*c && *c != ',')
          ci->bad_rows++; /* text after the closing quote */
      } else {
        for (; *c && *c != ','; c++)
          if (n + 1 < sizeof field)
            field[n++] = *c;
      }
      field[n] = '\0';
      if (line > 0 && nc >= first_num && strcmp(field, "N/A")) {
        char *end;
        const double v = strtod(field, &end);
        if (end == field || *end || !isfinite(v))
          ci->nonfinite++;
      }
      nc++;
      if (*c != ',')
        break;
      c++;
    }
    if (line == 0)
      ci->cols = nc;
    else {
      ci->rows++;
      if (nc != ci->cols)
        ci->bad_rows++;
    }
  }
  free(s);
  return 0;
}

static int t_outputs(const char *dir)
{
  static const char *const walkers[3] = {"normal", "flexible_ankle", "sach"};
  static const char *const figs[] = {
    "fig7_3_normal_kinematics.png",     "fig7_4_normal_grf.png",
    "fig7_5_normal_torques.png",        "fig7_6_normal_muscles.png",
    "fig7_7_prosthetic_kinematics.png", "fig7_8_prosthetic_grf.png",
    "fig7_9_prosthetic_torques.png",    "fig7_10_prosthetic_muscles.png",
    "fig7_2_normal_snapshots.png",      "fig7_2_flexible_ankle_snapshots.png",
    "fig7_2_sach_snapshots.png"};
  char path[1100];
  for (size_t i = 0; i < sizeof figs / sizeof figs[0]; i++) {
    snprintf(path, sizeof path, "%s/%s", dir, figs[i]);
    int w = 0, h = 0;
    const long size = png_check(path, &w, &h);
    CHECK(size > 20000 && w >= 800 && h >= 300, "%s: %ld bytes, %dx%d", figs[i], size, w, h);
  }
  csvinfo ci;
  snprintf(path, sizeof path, "%s/table7_1.csv", dir);
  CHECK(csv_check(path, 1, &ci) == 0 && ci.rows == 10 && ci.cols == 7 && !ci.bad_rows &&
            !ci.nonfinite,
        "table7_1.csv: rows %d cols %d bad %d nonfinite %d", ci.rows, ci.cols, ci.bad_rows,
        ci.nonfinite);
  /* the normal model's total is 100 by construction; its muscles sum to it */
  {
    char *s = slurp(path);
    double sum = 0, total = 0;
    char *save = NULL;
    int line = 0;
    for (char *l = s ? strtok_r(s, "\n", &save) : NULL; l; l = strtok_r(NULL, "\n", &save), line++) {
      if (!line)
        continue;
      char *c1 = strchr(l, ',');
      const double v = strtod(c1 + 1, NULL);
      if (!strncmp(l, "Total", 5))
        total = v;
      else
        sum += v;
    }
    CHECK(fabs(total - 100.0) < 0.01 && fabs(sum - 100.0) < 0.1, "Table 7.1 total %g, sum %g",
          total, sum);
    free(s);
  }
  snprintf(path, sizeof path, "%s/table7_2.csv", dir);
  /* fatigue, distance, fatigue / distance, stance fraction, mean speed, right heel
     contact and toe-off (N/A,
     e.g. the thesis's unstated SACH stance fraction, is not counted) */
  CHECK(csv_check(path, 1, &ci) == 0 && ci.rows == 7 && ci.cols == 7 && !ci.bad_rows &&
            !ci.nonfinite,
        "table7_2.csv: rows %d cols %d bad %d nonfinite %d", ci.rows, ci.cols, ci.bad_rows,
        ci.nonfinite);
  /* the right foot's contact timing (force crossings against the pattern
     clock) and the stance fraction (the walking verdict's heel strikes and
     toe-offs, both feet) are measured apart: toe-off - heel contact, modulo
     the cycle, is the stance fraction to within the threshold's and the other
     foot's difference */
  {
    char *s = slurp(path);
    double stance[3] = {NAN, NAN, NAN}, hc[3] = {NAN, NAN, NAN}, to[3] = {NAN, NAN, NAN};
    char *save = NULL;
    for (char *l = s ? strtok_r(s, "\n", &save) : NULL; l; l = strtok_r(NULL, "\n", &save)) {
      double *row = !strncmp(l, "Stance fraction", 15)     ? stance
                    : !strncmp(l, "Right heel contact", 18) ? hc
                    : !strncmp(l, "Right toe-off", 13)      ? to
                                                            : NULL;
      const char *c = strchr(l, ',');
      for (int k = 0; row && c && k < 3; k++) { /* ours: columns 1, 3, 5 */
        row[k] = strtod(c + 1, NULL);
        c = strchr(c + 1, ',');
        c = c ? strchr(c + 1, ',') : NULL;
      }
    }
    for (int k = 0; k < 3; k++) {
      const double d = (to[k] - hc[k]) / 100.0, st = d - floor(d);
      CHECK(fabs(st - stance[k]) < 0.03, "walker %d: contact %.1f %% to %.1f %% is stance %.3f, "
            "the verdict's %.3f", k, hc[k], to[k], st, stance[k]);
    }
    free(s);
  }
  snprintf(path, sizeof path, "%s/table_energy.csv", dir);
  /* window, strides, distance and 7 measures */
  CHECK(csv_check(path, 2, &ci) == 0 && ci.rows == 10 && ci.cols == 6 && !ci.bad_rows,
        "table_energy.csv: rows %d cols %d bad %d", ci.rows, ci.cols, ci.bad_rows);
  /* non-numeric: the ranking text of the 10 rows and the 3 walkers' windows
     ("t0-t1") only */
  CHECK(ci.nonfinite == 13, "table_energy.csv: %d non-numeric cells (13 expected)",
        ci.nonfinite);
  {
    /* the window is whole strides inside the run: at least one stride per
       walker, t0 >= the skipped transient, t1 <= the run's end */
    char *s = slurp(path);
    const char *l = s ? strstr(s, "\nwindow (whole strides") : NULL;
    const char *ls = s ? strstr(s, "\nstrides in window,-,") : NULL;
    double w0[3] = {NAN, NAN, NAN}, w1[3] = {NAN, NAN, NAN};
    int ns[3] = {0, 0, 0};
    const int got = l && ls ? sscanf(strchr(l + 1, ',') + 3, "%lf-%lf,%lf-%lf,%lf-%lf", &w0[0],
                                     &w1[0], &w0[1], &w1[1], &w0[2], &w1[2]) +
                              sscanf(ls + 21, "%d,%d,%d", &ns[0], &ns[1], &ns[2])
                            : 0;
    CHECK(got == 9, "table_energy.csv: window or strides row unreadable (%d fields)", got);
    for (int k = 0; k < 3 && got == 9; k++)
      CHECK(ns[k] >= 1 && w0[k] >= 0.7 - 1e-9 && w1[k] <= 4.0 + 1e-9 && w1[k] > w0[k] + 0.5 * ns[k],
            "table_energy.csv: walker %d window %.2f-%.2f s, %d strides", k, w0[k], w1[k], ns[k]);
    free(s);
  }
  static const char *const txts[3] = {"table7_1.txt", "table7_2.txt", "table_energy.txt"};
  for (int i = 0; i < 3; i++) {
    snprintf(path, sizeof path, "%s/%s", dir, txts[i]);
    char *s = slurp(path);
    CHECK(s && strlen(s) > 200 && strstr(s, "initial gait"), "%s: missing or no gait label",
          txts[i]);
    CHECK(s && !strstr(s, "ours optimised"), "%s: an unoptimised run labelled optimised",
          txts[i]);
    free(s);
  }
  {
    /* the initial gaits walk, and the quick study's 4 s runs are judged by
       the limits for a run of that length (rt_verdict_limits_for), as the
       optimiser judges its runs: not by the 10 s walk's 16 heel strikes */
    snprintf(path, sizeof path, "%s/table7_2.txt", dir);
    char *s = slurp(path);
    static const char *const lab[3] = {"Normal: ", "Flexible ankle: ", "Solid ankle (SACH): "};
    for (int i = 0; i < 3; i++) {
      const char *q = s ? strstr(s, lab[i]) : NULL;
      const char *e = q ? strchr(q, '\n') : NULL;
      const char *w = q ? strstr(q, "walking verdict: walks;") : NULL;
      CHECK(q && e && w && w < e, "table7_2.txt: %sdoes not say the walker walks", lab[i]);
    }
    free(s);
  }
  for (int i = 0; i < 3; i++) {
    snprintf(path, sizeof path, "%s/%s_timeseries.csv", dir, walkers[i]);
    CHECK(csv_check(path, 0, &ci) == 0 && ci.rows >= 100 && !ci.bad_rows && !ci.nonfinite,
          "%s: rows %d bad %d nonfinite %d", path, ci.rows, ci.bad_rows, ci.nonfinite);
    snprintf(path, sizeof path, "%s/%s_cycle.csv", dir, walkers[i]);
    CHECK(csv_check(path, 0, &ci) == 0 && ci.rows == CYCLE_NPT && !ci.bad_rows && !ci.nonfinite,
          "%s: rows %d bad %d nonfinite %d", path, ci.rows, ci.bad_rows, ci.nonfinite);
    snprintf(path, sizeof path, "%s/%s.mot", dir, walkers[i]);
    char *s = slurp(path);
    int nrows = -1, ncols = -1;
    const char *p = s ? strstr(s, "nRows=") : NULL;
    if (p)
      sscanf(p, "nRows=%d\nnColumns=%d", &nrows, &ncols);
    CHECK(s && strstr(s, "inDegrees=yes\nendheader\ntime\tpelvis_tilt") && ncols == MOT_NCOL &&
              nrows >= 100,
          "%s: header nRows %d nColumns %d", path, nrows, ncols);
    if (s) {
      /* count data rows */
      int lines = 0;
      for (const char *q = strstr(s, "endheader\n"); q && *q; q++)
        lines += *q == '\n';
      CHECK(lines - 2 == nrows, "%s: %d data rows, header says %d", path, lines - 2, nrows);
    }
    free(s);
  }
  snprintf(path, sizeof path, "%s/report.html", dir);
  char *r = slurp(path);
  CHECK(r != NULL, "no report.html");
  if (r) {
    int nimg = 0;
    for (const char *q = r; (q = strstr(q, "src=\"data:image/png;base64,")); q++)
      nimg++;
    CHECK(nimg == 11, "report: %d embedded PNGs", nimg);
    CHECK(!strstr(r, "src=\"http") && !strstr(r, "href=\"http") && !strstr(r, "<link"),
          "report refers to an external resource");
    CHECK(strstr(r, "<svg id=\"anim\"") && strstr(r, "data-anim-ready"), "no animation");
    CHECK(strstr(r, "optimisation not run"), "report does not say the optimisation is missing");
    CHECK(strstr(r, "Table 7.1") && strstr(r, "Table 7.2") && strstr(r, "Eq. 2.16"),
          "report lacks a table");
    /* the report says what the tables' notes say (ratios, ordering, why ours
       differs): every note line of each .txt, HTML-escaped, is a paragraph */
    static const char *const txts[3] = {"table7_1.txt", "table7_2.txt", "table_energy.txt"};
    for (int k = 0; k < 3; k++) {
      snprintf(path, sizeof path, "%s/%s", dir, txts[k]);
      char *t = slurp(path);
      /* the notes follow the blank line after the table's last row */
      const char *notes = t ? strstr(t, "\n\n") : NULL;
      notes = notes ? strstr(notes + 2, "\n\n") : NULL;
      int nlines = 0, found = 0;
      for (const char *l = notes ? notes + 2 : ""; *l;) {
        const char *e = strchr(l, '\n');
        const size_t n = e ? (size_t)(e - l) : strlen(l);
        char want[4200];
        size_t m = 0;
        memcpy(want + m, "<p>", 3), m += 3;
        for (size_t i = 0; i < n && m + 8 < sizeof want - 5; i++) {
          const char *esc = l[i] == '<' ? "&lt;" : l[i] == '>' ? "&gt;" : l[i] == '&' ? "&amp;"
                            : l[i] == '"' ? "&quot;" : NULL;
          if (esc)
            m += (size_t)sprintf(want + m, "%s", esc);
          else
            want[m++] = l[i];
        }
        memcpy(want + m, "</p>", 5);
        nlines++;
        found += strstr(r, want) != NULL;
        if (!strstr(r, want))
          fprintf(stderr, "%s: note not in the report: %.*s\n", txts[k], (int)n, l);
        l += n + (e != NULL);
      }
      CHECK(nlines >= 2 && found == nlines, "%s: %d of %d note lines in the report", txts[k],
            found, nlines);
      free(t);
    }
    CHECK(strstr(r, "Ordering: ours") && (strstr(r, "Why we think ours differs") ||
                                           strstr(r, "Our ratios agree with the thesis")),
          "report lacks the ordering and why ours differs (or that it agrees)");
    free(r);
  }
  return 0;
}

static int t_usage(const char *drv, const char *models, const char *dir)
{
  /* the scratch directory (the refusals below come before the study makes
     any directory) */
  CHECK(gu_mkdir(dir) == 0, "cannot make %s", dir);
  char cmd[8192];
  /* each with the models and data it needs, so that the refusal is the one
     named (the message), not a missing --data */
  static const struct {
    const char *args, *want;
  } bad[] = {{"--bogus", "unknown option '--bogus'"},
             {"--quiet", "unknown option '--quiet'"}, /* a switch study does not have */
             {"--data --quick", "--data needs a value"}, /* an option is not a value */
             {"--cycle sideways", "--cycle"},
             {"--time -1", "--time"},
             {"--quick --time 0.5", "--skip 0.7 (the --quick default) must be less than the run"},
             {"--models nosuchmodel --models-dir /nonexistent", "nosuchmodel"},
             {"--restarts -1", "--restarts"},
             {"--restarts 1 --no-optimise", "--restarts 1 restarts"},
             {"--quick --restarts 2", "--restarts 2 restarts"},
             {"--quick --screen", "--screen screens"},
             {"--quick --optimise --screen-delta 0.01", "--screen-delta sets"},
             {"--no-optimise --time 20000" /* 2e6 samples */, "samples"},
             {"--quick --opt-evals 500", "--opt-evals sets the walkers' searches"},
             {"--no-optimise --opt-threads 2", "--opt-threads sets the walkers' searches"},
             {"--optimise --no-optimise", "--optimise and --no-optimise: give one"}};
  char errf[1100];
  snprintf(errf, sizeof errf, "%s/usage.err", dir);
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    snprintf(cmd, sizeof cmd, "%s --models-dir %s --data %s/../data %s --out %s >/dev/null 2>%s",
             drv, models, models, bad[i].args, dir, errf);
    const int st = system(cmd);
    char *e = slurp(errf);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 2 && e && strstr(e, bad[i].want),
          "'%s' exit %d (2 expected), message '%s' ('%s' expected)", bad[i].args,
          WIFEXITED(st) ? WEXITSTATUS(st) : -1, e ? e : "(none)", bad[i].want);
    free(e);
  }
  /* a model name with an underscore: its own file when there is one (it
     was looked up with - for _ only); the shipped names still work */
  {
    char mdir[1100], mf[1200], src[1200], outw[1100];
    snprintf(mdir, sizeof mdir, "%s/underscored", dir);
    mkdir(mdir, 0777);
    snprintf(mf, sizeof mf, "%s/my_walker.yaml", mdir);
    snprintf(src, sizeof src, "%s/normal.yaml", models);
    char *t = slurp(src);
    char *nm = t ? strstr(t, "\nname: normal\n") : NULL;
    FILE *h = fopen(mf, "w");
    CHECK(nm && h, "cannot write %s", mf);
    if (nm && h) {
      fwrite(t, 1, (size_t)(nm - t), h);
      fputs("\nname: my_walker\n", h);
      fputs(nm + strlen("\nname: normal\n"), h);
    }
    if (h)
      fclose(h);
    free(t);
    snprintf(outw, sizeof outw, "%s/underscored_out", dir);
    snprintf(cmd, sizeof cmd,
             "%s --quick --no-optimise --time 1 --skip 0.2 --models my_walker --models-dir %s "
             "--data %s/../data --out %s >%s/underscored.log 2>&1", drv, mdir, models, outw,
             dir);
    const int st = system(cmd);
    /* 1 s holds no complete stride: the outputs that average over strides
       (the cycle file, the figures) are missing, each for that reason, and
       the run exits 1 */
    snprintf(mf, sizeof mf, "%s/underscored.log", dir);
    char *lg = slurp(mf);
    int other = 0; /* FAILED lines for another reason */
    for (const char *q = lg ? strstr(lg, "FAILED") : NULL; q; q = strstr(q + 6, "FAILED")) {
      const char *eol = strchr(q, '\n'), *why = strstr(q, "no complete stride");
      other += !why || (eol && why > eol);
    }
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 1 && lg &&
              strstr(lg, "FAILED  my_walker_cycle.csv: no complete stride") && !other,
          "--models my_walker: exit %d, log:\n%s", WIFEXITED(st) ? WEXITSTATUS(st) : -1,
          lg ? lg : "(none)");
    free(lg);
    snprintf(mf, sizeof mf, "%s/my_walker.mot", outw);
    CHECK(access(mf, F_OK) == 0, "--models my_walker: no %s", mf);
  }
  /* run from a directory with no ./models or ./data and neither option: the
     source tree's, said on stderr, and the study runs (not exit 2) */
  {
    char here[1100];
    snprintf(here, sizeof here, "%s/no_models_here", dir);
    mkdir(here, 0777);
    snprintf(cmd, sizeof cmd,
             "cd %s && %s --quick --models normal --time 3 --skip 0.5 --out o >o.log 2>o.err",
             here, drv);
    const int st = system(cmd);
    char ef[1200];
    snprintf(ef, sizeof ef, "%s/o.err", here);
    char *e = slurp(ef);
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0 && e &&
              strstr(e, "no ./models here: the built-in models in /") &&
              strstr(e, "no ./data here: the built-in data in /"),
          "study from %s: exit %d, stderr '%s'", here, WIFEXITED(st) ? WEXITSTATUS(st) : -1,
          e ? e : "(none)");
    free(e);
  }
  /* --out onto a regular file, and through one: exit 2 before any work */
  char file[1100];
  snprintf(file, sizeof file, "%s/plain_file", dir);
  FILE *g = fopen(file, "w");
  CHECK(g != NULL, "cannot write %s", file);
  if (g)
    fclose(g);
  for (int k = 0; k < 2; k++) {
    snprintf(cmd, sizeof cmd,
             "%s --quick --models normal --models-dir %s --data %s/../data --out %s%s "
             ">/dev/null 2>&1", drv, models, models, file, k ? "/sub" : "");
    const int rc = system(cmd);
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 2, "--out %s a file: exit %d (2 expected)",
          k ? "through" : "onto", WIFEXITED(rc) ? WEXITSTATUS(rc) : -1);
  }
  /* a bad model file after a good one, and a copy of the normal model (its
     name too) beside it: refused before the first walker is simulated (no
     walker line on stdout, no output directory), the message naming the
     file, line and field, or both files and the name */
  char bad_model[1100], copy[1100], out2[1100], log[1100], src[1100];
  snprintf(bad_model, sizeof bad_model, "%s/bad.yaml", dir);
  snprintf(copy, sizeof copy, "%s/copy_of_normal.yaml", dir);
  snprintf(src, sizeof src, "%s/normal.yaml", models);
  snprintf(log, sizeof log, "%s/models.log", dir);
  g = fopen(bad_model, "w");
  if (g) {
    fputs("name: bad\nsimulation:\n  t_end: -3\n", g);
    fclose(g);
  }
  char *text = slurp(src);
  g = fopen(copy, "w");
  CHECK(text && g, "cannot copy %s to %s", src, copy);
  if (g) {
    if (text)
      fputs(text, g);
    fclose(g);
  }
  free(text);
  static const char *const second[2] = {"bad", "copy"};
  for (int k = 0; k < 2; k++) {
    snprintf(out2, sizeof out2, "%s/never_made_%d", dir, k);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", out2); /* of an earlier run of this test */
    CHECK(system(cmd) == 0, "%s failed", cmd);
    snprintf(cmd, sizeof cmd,
             "%s --quick --models normal,%s --models-dir %s --data %s/../data --out %s >%s 2>&1",
             drv, k ? copy : bad_model, models, models, out2, log);
    const int rc = system(cmd);
    char *o = slurp(log);
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 2, "--models normal,%s: exit %d (2 expected)",
          second[k], WIFEXITED(rc) ? WEXITSTATUS(rc) : -1);
    CHECK(o && !strstr(o, "normal: initial gait") && access(out2, F_OK) != 0,
          "--models normal,%s: work was done before the refusal:\n%s", second[k], o ? o : "");
    if (k == 0)
      CHECK(o && strstr(o, bad_model) && strstr(o, ":3:") && strstr(o, "t_end"),
            "a bad model file: the message does not name its file, line and field:\n%s",
            o ? o : "");
    else
      CHECK(o && strstr(o, copy) && strstr(o, src) && strstr(o, "name 'normal'"),
            "two models named normal: the message does not name both files:\n%s", o ? o : "");
    free(o);
  }
  /* --data without Winter's files, or with a column missing: refused before
     any work (the figures would be drawn without the reference curves) */
  {
    char ddir[1100], dfile[1300], mfile[1300], srcd[1300];
    snprintf(ddir, sizeof ddir, "%s/data_without_moments", dir);
    mkdir(ddir, 0777);
    snprintf(dfile, sizeof dfile, "%s/winter2009_appendixA_joint_angles_grf.csv", ddir);
    snprintf(mfile, sizeof mfile, "%s/winter2009_appendixA_joint_moments_every3rd.csv", ddir);
    snprintf(srcd, sizeof srcd, "%s/../data/winter2009_appendixA_joint_angles_grf.csv", models);
    char *a = slurp(srcd);
    CHECK(a != NULL, "cannot read %s", srcd);
    unlink(mfile);
    char want[1500] = "";
    for (int k = 0; k < 3 && a; k++) {
      /* k = 0: the angles file whole, the moments file missing;
         k = 1: the angles file with its knee column renamed;
         k = 2: its header whole again, frame 60's hip angle (mid-stance) not a number */
      if (k == 1) {
        char *h = strstr(a, "knee_deg");
        CHECK(h != NULL, "%s has no knee_deg column", srcd);
        if (h)
          memcpy(h, "knee_DEG", 8);
      }
      if (k == 2) {
        free(a);
        a = slurp(srcd);
        char *row = a ? strstr(a, "\n60,") : NULL;
        CHECK(row != NULL, "%s has no frame 60", srcd);
        if (!row)
          break;
        int line = 2; /* the row's own line number */
        for (const char *c = a; c < row; c++)
          line += *c == '\n';
        char *cell = row + 1;
        for (int comma = 0; comma < 5; comma++) /* frame,time_s,event,t_from_HCR_s,pct_stride */
          cell = strchr(cell, ',') + 1;
        const size_t old = strcspn(cell, ",");
        char *edited = malloc(strlen(a) + 16);
        sprintf(edited, "%.*sbanana%s", (int)(cell - a), a, cell + old);
        free(a);
        a = edited;
        snprintf(want, sizeof want, "%s:%d: column 'hip_deg': 'banana'", dfile, line);
      }
      g = fopen(dfile, "w");
      if (g) {
        fputs(a, g);
        fclose(g);
      }
      snprintf(out2, sizeof out2, "%s/never_made_data_%d", dir, k);
      snprintf(cmd, sizeof cmd, "rm -rf '%s'", out2);
      CHECK(system(cmd) == 0, "%s failed", cmd);
      snprintf(cmd, sizeof cmd, "%s --quick --models normal --models-dir %s --data %s --out %s "
               ">%s 2>&1", drv, models, ddir, out2, log);
      const int rc = system(cmd);
      char *o = slurp(log);
      CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 2, "--data case %d: exit %d (2 expected)", k,
            WIFEXITED(rc) ? WEXITSTATUS(rc) : -1);
      CHECK(o && !strstr(o, "normal: initial gait") && access(out2, F_OK) != 0,
            "--data case %d: work was done before the refusal:\n%s", k, o ? o : "");
      CHECK(o && strstr(o, k ? dfile : mfile) &&
                strstr(o, k == 2 ? want : k ? "no column 'knee_deg'" : "cannot read"),
            "--data case %d: the message does not name the file and what is wrong:\n%s", k,
            o ? o : "");
      free(o);
    }
    free(a);
  }
  snprintf(cmd, sizeof cmd, "%s --help >/dev/null 2>&1", drv);
  const int st = system(cmd);
  CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0, "--help exit");
  return 0;
}

/* The driver with the resume test's study: the normal walker, quick runs,
 * three polls of the search (1 + 3 x 66 evaluations; the budget of 210 has no
 * room for a fourth), the third with its first accepted move, so the study
 * uses the optimised gait; into out; extra (NULL, or NULL-terminated)
 * appended. */
static void resume_argv(const char *drv, const char *models, const char *data, const char *out,
                        const char *model, int resume, const char *const *extra,
                        const char **v)
{
  int k = 0;
  v[k++] = drv;
  const char *a[] = {"--quick", "--optimise", "--opt-evals", "210", "--opt-threads", "2",
                     "--models", model, "--models-dir", models, "--data", data, "--out", out};
  for (size_t i = 0; i < sizeof a / sizeof a[0]; i++)
    v[k++] = a[i];
  if (resume)
    v[k++] = "--resume";
  for (int i = 0; extra && extra[i]; i++)
    v[k++] = extra[i];
  v[k] = NULL;
}

/* Start the driver v with stdout to out and stderr to err (NULL: /dev/null);
 * its pid, or -1. */
static pid_t spawn_to(const char *const *v, const char *out, const char *err)
{
  pid_t pid = fork();
  if (pid == 0) {
    if (!freopen(out ? out : "/dev/null", "w", stdout) ||
        !freopen(err ? err : "/dev/null", "w", stderr))
      _exit(126);
    /* as a foreground run gets Ctrl-C (a harness started with & hands its
       children SIGINT ignored, which the study respects) */
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    execv(v[0], (char *const *)v);
    _exit(127);
  }
  return pid;
}

static pid_t spawn(const char *const *v, const char *err) { return spawn_to(v, NULL, err); }

/* Run v to its end (stdout to out, stderr to err; NULL: /dev/null); its exit
 * status, or -1. */
static int run_to(const char *const *v, const char *out, const char *err)
{
  const pid_t pid = spawn_to(v, out, err);
  int st = 0;
  if (pid < 0 || waitpid(pid, &st, 0) != pid)
    return -1;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int run_quiet(const char *const *v, const char *err) { return run_to(v, NULL, err); }

/* The resume test's outputs in cut are those of ref, byte for byte. */
static void same_study(const char *ref, const char *cut, const char *what)
{
  static const char *const files[] = {"table7_1.csv", "table7_2.csv", "table_energy.csv",
                                      "normal_cycle.csv", "normal_timeseries.csv", "normal.mot",
                                      "fig_opt_history_normal.png", "report.html",
                                      "checkpoints/normal.ckpt"};
  for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
    char a[1200], b[1200];
    snprintf(a, sizeof a, "%s/%s", ref, files[i]);
    snprintf(b, sizeof b, "%s/%s", cut, files[i]);
    size_t na = 0, nb = 0;
    char *fa = gu_read_file(a, &na), *fb = gu_read_file(b, &nb);
    CHECK(fa && fb && na == nb && !memcmp(fa, fb, na), "%s: %s differs from uninterrupted",
          files[i], what);
    free(fa);
    free(fb);
  }
}

/* Start v, send sig once checkpoint ck holds a completed poll, wait; the exit
 * status (-1: not exited), *sent whether the signal went. */
static int signal_at_poll(const char *const *v, const char *ck, const char *err, int sig,
                          int *sent)
{
  pid_t pid = spawn(v, err);
  *sent = 0;
  int st = 0;
  for (int k = 0; k < 600000 && !*sent && pid > 0; k++) {
    char *s = slurp(ck);
    if (s && strstr(s, "\npoll 1\n")) {
      kill(pid, sig);
      *sent = 1;
    }
    free(s);
    if (!*sent && waitpid(pid, &st, WNOHANG) == pid)
      pid = -1;
    struct timespec ts = {0, 500000};
    nanosleep(&ts, NULL);
  }
  if (pid > 0)
    waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int t_resume(const char *drv, const char *models, const char *data, const char *dir)
{
  mkdir(dir, 0777);
  char ref[1024], cut[1024], ck[1100];
  snprintf(ref, sizeof ref, "%s/uninterrupted", dir);
  snprintf(cut, sizeof cut, "%s/killed", dir);
  snprintf(ck, sizeof ck, "%s/checkpoints/normal.ckpt", cut);
  const char *v[24];
  resume_argv(drv, models, data, ref, "normal", 0, NULL, v);
  CHECK(run_quiet(v, NULL) == 0, "uninterrupted study failed");
  {
    /* the search moved, so the files below hold an optimised gait and its
       objective history (not the initial gait's) */
    char t72[1200];
    snprintf(t72, sizeof t72, "%s/table7_2.txt", ref);
    char *t = slurp(t72);
    CHECK(t && strstr(t, "Normal: optimised gait"), "%s: the normal walker's search did not "
          "move within the resume test's budget", t72);
    free(t);
  }
  /* the killed one: SIGKILL once its checkpoint holds a completed poll */
  char path[1200];
  snprintf(path, sizeof path, "%s/report.html", cut);
  unlink(ck);
  unlink(path); /* of an earlier run of this test */
  resume_argv(drv, models, data, cut, "normal", 0, NULL, v);
  int killed = 0;
  signal_at_poll(v, ck, NULL, SIGKILL, &killed);
  CHECK(killed, "the study finished before it could be killed (no interruption tested)");
  CHECK(access(path, F_OK) != 0, "the killed study got as far as its report");
  /* resumed: the same files as the uninterrupted study, the objective
     history figure too (the first session's evaluations come from the
     checkpoint) */
  resume_argv(drv, models, data, cut, "normal", 1, NULL, v);
  CHECK(run_quiet(v, NULL) == 0, "resumed study failed");
  same_study(ref, cut, "resumed after SIGKILL");
  /* SIGINT: the search stops after its current poll, the study exits 130
     naming --resume and the checkpoints, writes no report; --resume then
     writes the uninterrupted study's files */
  {
    char intr[1100], ick[1200], ierr[1200], irep[1200];
    snprintf(intr, sizeof intr, "%s/interrupted", dir);
    snprintf(ick, sizeof ick, "%s/checkpoints/normal.ckpt", intr);
    snprintf(ierr, sizeof ierr, "%s/interrupted.err", dir);
    snprintf(irep, sizeof irep, "%s/report.html", intr);
    unlink(ick);
    unlink(irep);
    resume_argv(drv, models, data, intr, "normal", 0, NULL, v);
    int sent = 0;
    const int rc = signal_at_poll(v, ick, ierr, SIGINT, &sent);
    CHECK(sent, "the study finished before it could be interrupted");
    CHECK(rc == 128 + SIGINT, "interrupted study: exit %d (%d expected)", rc, 128 + SIGINT);
    char *e = slurp(ierr);
    CHECK(e && strstr(e, "interrupted after poll") && strstr(e, "--resume") &&
              strstr(e, "checkpoints"),
          "interrupted study: no message naming --resume and the checkpoints (%s)",
          e ? e : "(none)");
    const char *now = e ? strstr(e, "interrupted: stopping after the current poll") : NULL;
    CHECK(now && now < strstr(e, "interrupted after poll"),
          "interrupted study: no message at the signal (%s)", e ? e : "(none)");
    free(e);
    CHECK(access(irep, F_OK) != 0, "the interrupted study wrote its report");
    resume_argv(drv, models, data, intr, "normal", 1, NULL, v);
    CHECK(run_quiet(v, NULL) == 0, "study resumed after SIGINT failed");
    same_study(ref, intr, "resumed after SIGINT");
  }
  /* a resume of another model file's checkpoint (the same walker name, a
     comment line added: other bytes, another objective) is refused, naming
     the checkpoint */
  char mdir[1100], mfile[1200], src[1200];
  snprintf(mdir, sizeof mdir, "%s/models", dir);
  mkdir(mdir, 0777);
  snprintf(src, sizeof src, "%s/normal.yaml", models);
  snprintf(mfile, sizeof mfile, "%s/normal.yaml", mdir);
  size_t n = 0;
  char *text = gu_read_file(src, &n);
  FILE *f = fopen(mfile, "w");
  CHECK(text && f, "cannot copy %s", src);
  if (text && f) {
    fputs(text, f);
    fputs("\n# edited by test_study resume\n", f);
  }
  if (f)
    fclose(f);
  free(text);
  resume_argv(drv, mdir, data, cut, "normal", 1, NULL, v);
  snprintf(path, sizeof path, "%s/refused.err", dir);
  const int rc = run_quiet(v, path);
  CHECK(rc == 2, "resume with another model: exit %d (2 expected)", rc);
  char *err = slurp(path);
  CHECK(err && strstr(err, "normal.ckpt") && strstr(err, "different search"),
        "refusal does not name the checkpoint: %s", err ? err : "");
  free(err);
  /* a directory another process writes into (it holds the lock, as a running
     study or search does): refused before anything is written */
  {
    const int lk = gu_dir_lock(cut);
    CHECK(lk >= 0, "cannot lock %s", cut);
    resume_argv(drv, models, data, cut, "normal", 1, NULL, v);
    snprintf(path, sizeof path, "%s/locked.err", dir);
    const int rl = run_quiet(v, path);
    char *le = slurp(path);
    CHECK(rl == 2 && le && strstr(le, "another study or search is writing into this directory"),
          "a locked --out: exit %d, %s", rl, le ? le : "");
    free(le);
    if (lk >= 0)
      close(lk);
  }
  /* the same study with screened polling (at every step): it runs, screens,
     and the report says how many candidates it screened */
  {
    char scr[1100];
    snprintf(scr, sizeof scr, "%s/screened", dir);
    static const char *const screened[] = {"--screen", "--screen-delta", "0.25", NULL};
    resume_argv(drv, models, data, scr, "normal", 0, screened, v);
    CHECK(run_quiet(v, NULL) == 0, "screened study failed");
    snprintf(path, sizeof path, "%s/report.html", scr);
    char *rep = slurp(path);
    const char *q = rep ? strstr(rep, "evaluations, ") : NULL;
    const long ns = q ? strtol(q + 13, NULL, 10) : -1;
    CHECK(q && ns > 0 && strstr(q, " screened, "), "screened study: the report says %.60s",
          q ? q : "(no search message)");
    free(rep);
  }
  /* the three walkers with --restarts and a budget that stops every search
     in its first cycle: Table 7.2's restart note says so, and does not claim
     that the searches ended by a cycle without a move */
  {
    char rs[1100];
    snprintf(rs, sizeof rs, "%s/restarts", dir);
    static const char *const restarts[] = {"--restarts", "1", NULL};
    resume_argv(drv, models, data, rs, "normal,flexible-ankle,sach", 0, restarts, v);
    CHECK(run_quiet(v, NULL) == 0, "study with --restarts failed");
    snprintf(path, sizeof path, "%s/table7_2.txt", rs);
    char *t = slurp(path);
    CHECK(t && strstr(t, "Restarts (--restarts)") &&
              strstr(t, "normal 0 of 1 (stopped by its evaluation budget)") &&
              strstr(t, "A search stopped by its budget did not finish its cycles.") &&
              !strstr(t, "Every search ended by a cycle without a move"),
          "%s: the restart note is missing or claims finished cycles", path);
    free(t);
    /* the last walker's checkpoint cut short: a resume refuses it before any
       walker runs (it was found after the other two had run): nothing on
       stdout, exit 2, the file and field named */
    char ck[1200], cut[1200], outp[1200];
    snprintf(ck, sizeof ck, "%s/checkpoints/sach.ckpt", rs);
    char *c = slurp(ck);
    FILE *f = c ? fopen(ck, "w") : NULL;
    CHECK(f != NULL, "cannot cut %s", ck);
    if (f) {
      fwrite(c, 1, strlen(c) / 2, f);
      fclose(f);
    }
    free(c);
    resume_argv(drv, models, data, rs, "normal,flexible-ankle,sach", 1, restarts, v);
    snprintf(cut, sizeof cut, "%s/cutlast.err", dir);
    snprintf(outp, sizeof outp, "%s/cutlast.out", dir);
    const int rcut = run_to(v, outp, cut);
    char *e = slurp(cut), *o = slurp(outp);
    CHECK(rcut == 2 && e && strstr(e, "sach.ckpt:") && strstr(e, "damaged or truncated") && o &&
              !o[0],
          "a cut last checkpoint: exit %d, stderr '%s', stdout '%.80s'", rcut, e ? e : "",
          o ? o : "");
    free(e);
    free(o);
  }
  return 0;
}

int main(int argc, char **argv)
{
  if (argc < 3) {
    fprintf(stderr, "usage: test_study CASE DIR\n");
    return 2;
  }
  const char *c = argv[1], *dir = argv[2];
  if (!strcmp(c, "energy"))
    t_energy();
  else if (!strcmp(c, "cycle"))
    t_cycle();
  else if (!strcmp(c, "table"))
    t_table(dir);
  else if (!strcmp(c, "mot"))
    t_mot(dir);
  else if (!strcmp(c, "report"))
    t_report(dir);
  else if (!strcmp(c, "plot"))
    t_plot(dir);
  else if (!strcmp(c, "outputs"))
    t_outputs(dir);
  else if (!strcmp(c, "usage") && argc > 4)
    t_usage(argv[2], argv[3], argv[4]);
  else if (!strcmp(c, "resume") && argc > 5)
    t_resume(argv[2], argv[3], argv[4], argv[5]);
  else {
    fprintf(stderr, "test_study: unknown case %s\n", c);
    return 2;
  }
  printf("%s: %s\n", c, failures ? "FAILED" : "ok");
  return failures ? 1 : 0;
}
