/* test_fit.c — least-squares Fourier fit (runtime/rt_fit.c) against thesis
 * Table A.2 and against synthetic series with known coefficients.
 *
 * Oracles: the coefficients printed in the thesis (Appendix A.3.1, Table A.2,
 * typed in below from the thesis text), Winter's (2009) measured stride (the
 * columns the fit uses, test_fit_winter_data.c), and exact recovery of known
 * coefficients.  With an argument, the same Table A.2 checks also run on that
 * CSV file (the full data file). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rt_fit.h"
#include "test_check.h"

#define PI 3.14159265358979323846

/* Thesis Table A.2 as printed: C0, A1, B1, ..., A5, B5 for hip, knee, ankle. */
static const double table_a2[3][11] = {
  {-0.1256, 0.1175, -0.1851, 0.0035, 0.0679, -0.0356, 0.0153, 0.0017, 0.0027, 0.0045, 0.0114},
  {0.4177, -0.3847, -0.1410, 0.1891, -0.2619, 0.0729, 0.0056, 0.0134, -0.0174, 0.0079, -0.0039},
  {-0.0400, 0.1095, 0.0093, -0.1320, 0.0025, 0.0164, -0.0360, -0.0252, 0.0387, -0.0173, -0.0070},
};
/* The two printed coefficients that disagree with the data (docs/trajectories.md). */
#define MISPRINT(j, c) (((j) == 0 && (c) == 3) || ((j) == 1 && (c) == 0))

static const char *const joint[3] = {"hip", "knee", "ankle"};
static const char *const cname[11] = {"C0", "A1", "B1", "A2", "B2", "A3",
                                      "B3", "A4", "B4", "A5", "B5"};

/* Winter (2009) Appendix A, frames 1-106: test_fit_winter_data.c. */
extern const char test_fit_winter_csv[];

static double coef(const rt_traj *tr, int c)
{
  if (c == 0)
    return tr->c0;
  return (c % 2) ? tr->a[(c - 1) / 2] : tr->b[(c - 1) / 2];
}

static void set_coef(rt_traj *tr, int c, double v)
{
  if (c == 0)
    tr->c0 = v;
  else if (c % 2)
    tr->a[(c - 1) / 2] = v;
  else
    tr->b[(c - 1) / 2] = v;
}

static int write_file(const char *path, const char *text)
{
  FILE *f = fopen(path, "w");
  if (!f)
    return -1;
  fputs(text, f);
  return fclose(f);
}

/* RMS of (data - series) over the stride samples, thesis joint definition. */
static double rms_of(const rt_fit_data *d, int j, const rt_traj *tr)
{
  double ss = 0.0, t0 = 0.0;
  int n = 0;
  for (int i = 0; i < d->n; i++)
    if (d->frame[i] == 28)
      t0 = d->time_s[i];
  for (int i = 0; i < d->n; i++) {
    if (d->frame[i] < 28 || d->frame[i] > 97)
      continue;
    const double y = (j == 0 ? -d->hip_deg[i] : j == 1 ? d->knee_deg[i] : d->ankle_deg[i]) *
                     PI / 180.0;
    double th[3];
    rt_traj_eval(tr, d->time_s[i] - t0, th);
    ss += (y - th[0]) * (y - th[0]);
    n++;
  }
  return sqrt(ss / n);
}

static void check_table_a2(const char *path)
{
  rt_fit_data d;
  char err[1024];
  if (rt_fit_read_csv(path, &d, err, sizeof err) != RT_FIT_OK) {
    CHECK(0, "reading %s: %s", path, err);
    return;
  }
  rt_fit_stride s = rt_fit_stride_default();
  CHECK(s.frame_first == 28 && s.frame_last == 97 && s.period == 0.987 &&
            s.timebase == RT_FIT_TIME_COLUMN,
        "stride defaults changed");
  rt_traj tr[3];
  double rms[3];
  int n = 0;
  if (rt_fit_table(&d, &s, RT_FIT_THESIS, 5, tr, rms, &n, err, sizeof err) != RT_FIT_OK) {
    CHECK(0, "fit: %s", err);
    rt_fit_data_free(&d);
    return;
  }
  printf("%s: %d samples (frames 28..97)\n", path, n);
  CHECK(n == 70, "%d samples, expected 70", n);
  double worst = 0.0;
  for (int j = 0; j < 3; j++)
    for (int c = 0; c < 11; c++) {
      const double v = coef(&tr[j], c), df = v - table_a2[j][c];
      CHECK(rt_fit_table_a2[j][c] == table_a2[j][c], "library copy of Table A.2 %s %s",
            joint[j], cname[c]);
      if (MISPRINT(j, c)) {
        printf("  %-5s %s: fit %+.4f, printed %+.4f (differs by %.4f: misprint)\n", joint[j],
               cname[c], v, table_a2[j][c], df);
        CHECK(fabs(df) > 0.01, "%s %s agrees with the printed value now", joint[j], cname[c]);
      } else {
        if (fabs(df) > worst)
          worst = fabs(df);
        CHECK(fabs(df) <= 5e-4, "%s %s: fit %.5f, Table A.2 %.4f", joint[j], cname[c], v,
              table_a2[j][c]);
      }
    }
  printf("  largest difference over the other 31 coefficients: %.2e rad "
         "(Table A.2 is printed to 1e-4)\n",
         worst);
  CHECK(worst <= 1e-4, "the fit no longer reproduces Table A.2 to 1e-4 (%.2e)", worst);
  /* Evidence for the two misprints: the printed table fits the data 6-7 times
   * worse than the least-squares fit, and only those two coefficients cause it. */
  for (int j = 0; j < 2; j++) {
    rt_traj printed, fixed;
    rt_traj_init(&printed, 5, 0.987, 0.0, NULL, NULL);
    for (int c = 0; c < 11; c++)
      set_coef(&printed, c, table_a2[j][c]);
    fixed = printed;
    for (int c = 0; c < 11; c++)
      if (MISPRINT(j, c))
        set_coef(&fixed, c, coef(&tr[j], c));
    const double rp = rms_of(&d, j, &printed), rf = rms_of(&d, j, &fixed);
    printf("  %s residual RMS: least squares %.5f rad, Table A.2 as printed %.5f rad, "
           "printed with the misprint replaced %.5f rad\n",
           joint[j], rms[j], rp, rf);
    CHECK(rp > 3 * rms[j] && rf < 1.01 * rms[j], "misprint evidence for %s", joint[j]);
  }
  printf("  Eq. A.1 residual RMS: hip %.5f rad (%.3f deg), knee %.5f rad (%.3f deg), "
         "ankle %.5f rad (%.3f deg)\n",
         rms[0], rms[0] * 180 / PI, rms[1], rms[1] * 180 / PI, rms[2], rms[2] * 180 / PI);
  for (int j = 0; j < 3; j++)
    CHECK(fabs(rms_of(&d, j, &tr[j]) - rms[j]) < 1e-12 && rms[j] < 0.011,
          "%s residual RMS %.6f", joint[j], rms[j]);

  /* Winter's hip angle is thigh minus HAT segment angle (column check), and
   * the thigh-absolute fit is, by linearity, the thesis hip fit minus a fit of
   * the HAT's lean (hat_seg - 90), up to the 0.1 deg rounding of the table. */
  if (d.thigh_seg_deg && d.hat_seg_deg) {
    double w = 0.0;
    for (int i = 0; i < d.n; i++) {
      const double r = fabs(d.hip_deg[i] - (d.thigh_seg_deg[i] - d.hat_seg_deg[i]));
      if (r > w)
        w = r;
    }
    CHECK(w <= 0.1 + 1e-9, "hip_deg != thigh_seg_deg - hat_seg_deg (%.2f deg)", w);
    rt_traj ta[3];
    double rta[3];
    CHECK(rt_fit_table(&d, &s, RT_FIT_THIGH_ABS, 5, ta, rta, &n, err, sizeof err) == 0,
          "thigh-absolute: %s", err);
    double tt[128], lean[128], lo = 1e9, hi = -1e9;
    int m = 0;
    for (int i = 0; i < d.n && m < 128; i++)
      if (d.frame[i] >= 28 && d.frame[i] <= 97) {
        tt[m] = d.time_s[i] - 0.386;
        lean[m++] = (d.hat_seg_deg[i] - 90.0) * PI / 180.0;
        lo = fmin(lo, d.hat_seg_deg[i] - 90.0);
        hi = fmax(hi, d.hat_seg_deg[i] - 90.0);
      }
    rt_traj hat;
    double rh;
    CHECK(rt_fit_fourier(m, tt, lean, 0.987, 5, &hat, &rh) == 0, "HAT lean fit");
    double wl = 0.0;
    for (int c = 0; c < 11; c++) {
      const double r = fabs(coef(&ta[0], c) - (coef(&tr[0], c) - coef(&hat, c)));
      if (r > wl)
        wl = r;
    }
    printf("  thigh-absolute hip: C0 %.4f A1 %.4f B1 %.4f, residual RMS %.5f rad; "
           "HAT lean %.1f..%.1f deg fitted with RMS %.5f rad; linearity check %.1e rad\n",
           ta[0].c0, ta[0].a[0], ta[0].b[0], rta[0], lo, hi, rh, wl);
    CHECK(wl < 2e-3, "thigh-absolute != thesis hip - HAT lean (%.2e)", wl);
    CHECK(rta[0] < 0.01, "thigh-absolute residual %.5f", rta[0]);
    CHECK(coef(&ta[1], 5) == coef(&tr[1], 5) && ta[2].c0 == tr[2].c0,
          "thigh-absolute changed the knee or ankle");
  }
  rt_fit_data_free(&d);
}

static void check_synthetic(void)
{
  const double T = 0.987;
  for (int nh = 1; nh <= 8; nh++) {
    rt_traj truth;
    rt_traj_init(&truth, nh, T, 0.1 * nh - 0.3, NULL, NULL);
    for (int k = 0; k < nh; k++) {
      truth.a[k] = 0.3 * cos(1.7 * k + nh) / (k + 1);
      truth.b[k] = -0.2 * sin(2.3 * k - nh) / (k + 1);
    }
    /* (a) even grid of 70 samples, both ends of the period (like the stride);
     * (b) an uneven set of times spread over two periods. */
    for (int grid = 0; grid < 2; grid++) {
      double t[70], y[70];
      for (int i = 0; i < 70; i++) {
        t[i] = grid == 0 ? i * T / 69.0 : 2.0 * T * (0.5 + 0.5 * sin(1.234 * i * i + 0.3));
        double th[3];
        rt_traj_eval(&truth, t[i], th);
        y[i] = th[0];
      }
      rt_traj fit;
      double rms = 1.0;
      const int st = rt_fit_fourier(70, t, y, T, nh, &fit, &rms);
      double w = 0.0;
      for (int c = 0; c < 2 * nh + 1; c++)
        if (fabs(coef(&fit, c) - coef(&truth, c)) > w)
          w = fabs(coef(&fit, c) - coef(&truth, c));
      if (nh == 5 || nh == 8)
        printf("synthetic, %d harmonics, %s times: largest coefficient error %.1e, "
               "residual RMS %.1e\n",
               nh, grid ? "uneven" : "grid", w, rms);
      CHECK(st == 0 && w < 1e-12 && rms < 1e-13, "synthetic nh %d grid %d: error %.2e", nh,
            grid, w);
    }
  }
  /* bad arguments */
  double t[5] = {0, 0.1, 0.2, 0.3, 0.4}, y[5] = {0};
  rt_traj fit;
  CHECK(rt_fit_fourier(5, t, y, 1.0, 3, &fit, NULL) == RT_FIT_EARG, "too few samples");
  CHECK(rt_fit_fourier(5, t, y, 0.0, 1, &fit, NULL) == RT_FIT_EARG, "period 0");
  double same[5] = {0.2, 0.2, 0.2, 0.2, 0.2};
  CHECK(rt_fit_fourier(5, same, y, 1.0, 2, &fit, NULL) == RT_FIT_ERANK, "rank-deficient");
  /* samples one period apart are the same point */
  double rep[6] = {0.1, 1.1, 2.1, 0.3, 1.3, 2.3}, y6[6] = {0};
  CHECK(rt_fit_fourier(6, rep, y6, 1.0, 2, &fit, NULL) == RT_FIT_ERANK, "aliased samples");
}

static void expect_error(const char *name, const char *text, const char *want)
{
  char path[128];
  snprintf(path, sizeof path, "test_fit_bad_%s.%ld.csv", name, (long)getpid());
  if (text && write_file(path, text) != 0) {
    CHECK(0, "cannot write %s", path);
    return;
  }
  rt_fit_data d;
  char err[1024] = "";
  const int st = rt_fit_read_csv(path, &d, err, sizeof err);
  char full[256];
  snprintf(full, sizeof full, "%s%s", path, want);
  CHECK(st == RT_FIT_EINPUT && strstr(err, full) != NULL, "%s: status %d, message '%s'", name,
        st, err);
  CHECK(d.n == 0 && d.frame == NULL, "%s: data left behind", name);
  printf("bad input %-12s -> %s\n", name, err);
  rt_fit_data_free(&d);
  if (text)
    remove(path);
}

static void check_reader_errors(void)
{
  expect_error("missing", NULL, ": cannot read");
  expect_error("column", "# c\nframe,time_s,hip_deg,ankle_deg\n1,0,1,2\n",
               ":2:1: missing column 'knee_deg'");
  expect_error("cell",
               "# c\n\nframe,time_s,hip_deg,knee_deg,ankle_deg\n1,0.0,1,2,3\n"
               "2,0.014,1.5,abc,3\n",
               ":5:13: knee_deg: 'abc'");
  expect_error("empty", "frame,time_s,hip_deg,knee_deg,ankle_deg\n1,0.0,,2,3\n",
               ":2:7: hip_deg: ''");
  expect_error("fields", "frame,time_s,hip_deg,knee_deg,ankle_deg\n1,0.0,1,2\n",
               ":2:1: 4 fields, the header has 5");
  expect_error("frame", "frame,time_s,hip_deg,knee_deg,ankle_deg\n1.5,0.0,1,2,3\n",
               ":2:1: frame: '1.5' is not an integer");
  expect_error("nodata", "# only a header\nframe,time_s,hip_deg,knee_deg,ankle_deg\n",
               ":2:1: no data rows");
  expect_error("inf", "frame,time_s,hip_deg,knee_deg,ankle_deg\n1,0.0,1,2,inf\n",
               ":2:11: ankle_deg: 'inf'");
  /* thigh-absolute without the thigh column; a stride that is not in the table */
  char path[128];
  snprintf(path, sizeof path, "test_fit_nothigh.%ld.csv", (long)getpid());
  write_file(path, "frame,time_s,hip_deg,knee_deg,ankle_deg\n28,0,1,2,3\n29,0.1,1,2,3\n");
  rt_fit_data d;
  char err[1024] = "";
  CHECK(rt_fit_read_csv(path, &d, err, sizeof err) == 0, "%s", err);
  rt_fit_stride s = rt_fit_stride_default();
  rt_traj tr[3];
  double rms[3];
  CHECK(rt_fit_table(&d, &s, RT_FIT_THIGH_ABS, 5, tr, rms, NULL, err, sizeof err) ==
                RT_FIT_EINPUT &&
            strstr(err, ":1:1: missing column 'thigh_seg_deg'"),
        "thigh column: %s", err);
  CHECK(rt_fit_table(&d, &s, RT_FIT_THESIS, 5, tr, rms, NULL, err, sizeof err) ==
                RT_FIT_EINPUT &&
            strstr(err, "frame 97 (stride end) not in the table"),
        "stride end: %s", err);
  printf("bad input %-12s -> %s\n", "stride", err);
  rt_fit_data_free(&d);
  remove(path);
}

int main(int argc, char **argv)
{
  char path[128];
  snprintf(path, sizeof path, "test_fit_winter.%ld.csv", (long)getpid());
  if (write_file(path, test_fit_winter_csv) != 0) {
    printf("FAIL cannot write %s\n", path);
    return 1;
  }
  check_table_a2(path);
  remove(path);
  if (argc > 1)
    check_table_a2(argv[1]);
  check_synthetic();
  check_reader_errors();
  if (failures) {
    printf("%d check(s) failed\n", failures);
    return 1;
  }
  printf("all fit checks passed\n");
  return 0;
}
