/* test_fit_ik.c — inverse kinematics of Winter's raw markers on our leg
 * (rt_fit_ik_solve / rt_fit_ik_table, `gait fit --joint-def ik`).
 * argv[1]: data/raw/WinterTableA1_BMClab.txt; argv[2] (optional): the model
 * files' directory, whose trajectories must be this refit (6 decimals).
 *
 * Asserts: the scale (our |knee + ankle| over Winter's longest hip-ankle
 * marker distance in frames 28..97), the IK chain reproducing the scaled
 * hip-ankle distance exactly in every frame, the knee bending forward, the
 * foot angle being the heel-toe marker line's, the fitted 5-harmonic series
 * reproducing the IK angles (RMS bounds as measured: the raw markers make the
 * near-straight stance knee noisy), bad input.  Prints the kinematic walk of
 * the fitted pattern (trunk upright, lowest contact point on the floor) with
 * the events; its numbers are not Winter's (docs/model-notes.md, "Fourth
 * attempt") and only what holds is asserted. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gm_model.h"
#include "gu_util.h"
#include "rt_fit.h"
#include "test_check.h"

#define PI 3.14159265358979323846

/* heel and toe heights of one leg for model angles (thigh abs, knee, ankle) */
static void foot_pts(const rt_fit_leg *l, double th, double kn, double an, double y[2])
{
  const double sh = th + kn, ft = sh + an;
  const double ax = -l->knee[1] * sin(th) - l->ankle[1] * sin(sh);
  const double ay = l->knee[1] * cos(th) + l->ankle[1] * cos(sh);
  (void)ax;
  y[0] = ay + l->heel[0] * sin(ft) + l->heel[1] * cos(ft);
  y[1] = ay + l->toe[0] * sin(ft) + l->toe[1] * cos(ft);
}


/* Kinematic walk of a pattern (thesis angles): right leg at phase p, left at
 * p + 0.5, lowest of the four points on the floor; a point is down within
 * 2 mm.  out: [0] right foot down (fraction), [1] both feet down, [2] right
 * foot flat (heel and toe within 3 mm), [3] phase of the right heel's last
 * touchdown, [4] phase of the right foot's last lift-off. */
static void kinwalk(const rt_fit_leg *leg, const rt_traj tr[3], double period, double out[5])
{
  const int N = 400;
  int ron = 0, ds = 0, rflat = 0, prev_on = -1;
  double hs = -1.0, to = -1.0;
  for (int i = 0; i <= N; i++) {
    double y[2][2];
    for (int f = 0; f < 2; f++) {
      const double t = fmod((double)i / N + 0.5 * f, 1.0) * period;
      double a[3][3];
      for (int j = 0; j < 3; j++)
        rt_traj_eval(&tr[j], t, a[j]);
      foot_pts(leg, -a[0][0], -a[1][0], a[2][0], y[f]);
    }
    const double lo = fmin(fmin(y[0][0], y[0][1]), fmin(y[1][0], y[1][1]));
    const int r = fmin(y[0][0], y[0][1]) - lo < 0.002;
    const int l = fmin(y[1][0], y[1][1]) - lo < 0.002;
    if (i < N) {
      ron += r;
      ds += r && l;
      rflat += (y[0][0] - lo < 0.003 && y[0][1] - lo < 0.003);
    }
    if (prev_on >= 0 && r && !prev_on && y[0][0] - lo < 0.002)
      hs = (double)i / N;
    if (prev_on > 0 && !r)
      to = (double)i / N;
    prev_on = r;
  }
  out[0] = (double)ron / N;
  out[1] = (double)ds / N;
  out[2] = (double)rflat / N;
  out[3] = hs;
  out[4] = to;
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    printf("usage: test_fit_ik WinterTableA1_BMClab.txt\n");
    return 2;
  }
  rt_fit_markers mk;
  char err[1024];
  int st = rt_fit_read_markers(argv[1], &mk, err, sizeof err);
  CHECK(st == RT_FIT_OK, "read markers: %s", err);
  if (st != RT_FIT_OK)
    return 1;
  CHECK(mk.n == 106 && mk.frame[27] == 28 && fabs(mk.x[RT_FIT_MK_HIP][27] - 101.53) < 1e-12 &&
          fabs(mk.y[RT_FIT_MK_TOE][27] - 13.68) < 1e-12,
        "marker table: %d rows", mk.n);
  const rt_fit_stride s = rt_fit_stride_default();
  const rt_fit_leg leg = rt_fit_leg_default();
  rt_fit_ik ik;
  st = rt_fit_ik_solve(&mk, &s, &leg, RT_FIT_IK_DISTANCE, &ik, err, sizeof err);
  CHECK(st == RT_FIT_OK, "ik: %s", err);
  if (st != RT_FIT_OK)
    return 1;
  /* scale: |knee + ankle| = 0.816 m over the longest hip-ankle distance */
  double dmax = 0.0;
  for (int i = 27; i <= 96; i++)
    dmax = fmax(dmax, hypot(mk.x[RT_FIT_MK_ANKLE][i] - mk.x[RT_FIT_MK_HIP][i],
                            mk.y[RT_FIT_MK_ANKLE][i] - mk.y[RT_FIT_MK_HIP][i]));
  CHECK(ik.n == 70 && fabs(ik.scale - 0.816 / dmax) < 1e-15 && ik.nclamped == 0 &&
          ik.frame_longest == 45,
        "scale %.6f (want %.6f), n %d, clamped %d, longest at %d", ik.scale, 0.816 / dmax, ik.n,
        ik.nclamped, ik.frame_longest);
  double derr = 0.0, kmax = -1.0, ferr = 0.0;
  for (int i = 0; i < ik.n; i++) {
    const int r = 27 + i;
    derr = fmax(derr, fabs(ik.d_ik[i] - ik.d_target[i]));
    const double dt = ik.scale * hypot(mk.x[RT_FIT_MK_ANKLE][r] - mk.x[RT_FIT_MK_HIP][r],
                                       mk.y[RT_FIT_MK_ANKLE][r] - mk.y[RT_FIT_MK_HIP][r]);
    derr = fmax(derr, fabs(ik.d_target[i] - dt));
    kmax = fmax(kmax, ik.knee[i]);
    const double fl = atan2(mk.y[RT_FIT_MK_TOE][r] - mk.y[RT_FIT_MK_HEEL][r],
                            mk.x[RT_FIT_MK_TOE][r] - mk.x[RT_FIT_MK_HEEL][r]);
    ferr = fmax(ferr, fabs(ik.foot[i] - fl)); /* our heel-toe line is horizontal */
    ferr = fmax(ferr, fabs(ik.thigh[i] + ik.knee[i] + ik.ankle[i] - ik.foot[i]));
  }
  CHECK(derr < 1e-12, "IK hip-ankle distance vs scaled markers: %.2e m", derr);
  CHECK(kmax <= 1e-6, "knee bends forward (model knee <= 0): max %.2e", kmax);
  CHECK(ferr < 1e-12, "foot angle = heel-toe marker line: %.2e", ferr);
  CHECK(fabs(ik.t[69] - 0.987) < 1e-12 && ik.t[0] == 0.0, "stride times");

  rt_traj tr[3];
  double rms[3];
  int ns = 0;
  st = rt_fit_ik_table(&mk, &s, &leg, RT_FIT_IK_DISTANCE, 5, tr, rms, &ns, NULL, err, sizeof err);
  CHECK(st == RT_FIT_OK && ns == 70, "ik table: %s", err);
  printf("IK fit RMS (rad): hip %.5f knee %.5f ankle %.5f\n", rms[0], rms[1], rms[2]);
  /* Measured 0.0252, 0.0544, 0.0415 rad: a 5-harmonic series through the
   * frame-to-frame scatter of the near-straight stance knee. */
  CHECK(rms[0] < 0.03 && rms[1] < 0.06 && rms[2] < 0.05, "IK fit RMS %.4f %.4f %.4f", rms[0],
        rms[1], rms[2]);
  {
    /* half the stride's frames: refused, not fitted (the series would be free
       over the other half) */
    rt_fit_stride half = s;
    half.frame_last = s.frame_first + 34;
    rt_traj th[3];
    double rh[3];
    st = rt_fit_ik_table(&mk, &half, &leg, RT_FIT_IK_DISTANCE, 5, th, rh, &ns, NULL, err,
                         sizeof err);
    CHECK(st == RT_FIT_EINPUT && strstr(err, "free where no sample lies"), "half stride: %d %s",
          st, err);
  }
  /* the RMS is the series against the IK angles (thesis signs) */
  {
    double se[3] = {0, 0, 0};
    for (int i = 0; i < ik.n; i++) {
      const double y[3] = {-ik.thigh[i], -ik.knee[i], ik.ankle[i]};
      for (int j = 0; j < 3; j++) {
        double th[3];
        rt_traj_eval(&tr[j], ik.t[i], th);
        se[j] += (th[0] - y[j]) * (th[0] - y[j]);
      }
    }
    for (int j = 0; j < 3; j++)
      CHECK(fabs(sqrt(se[j] / ik.n) - rms[j]) < 1e-12, "rms %d", j);
  }

  double kw[5];
  kinwalk(&leg, tr, s.period, kw);
  printf("kinematic walk of the distance-IK pattern: right foot down %.3f, double support %.3f, "
         "flat %.3f, heel touchdown %.3f, lift-off %.3f\n", kw[0], kw[1], kw[2], kw[3], kw[4]);
  /* what holds: the right foot is down for 0.5-0.7 of the stride */
  CHECK(kw[0] > 0.5 && kw[0] < 0.7, "right foot down %.3f", kw[0]);

  /* direction mode: knee = the marker lines' angle, our hip->ankle line along
   * the markers' hip->ankle line, foot as before */
  {
    rt_fit_ik id;
    st = rt_fit_ik_solve(&mk, &s, &leg, RT_FIT_IK_DIRECTION, &id, err, sizeof err);
    CHECK(st == RT_FIT_OK && id.n == 70, "direction ik: %s", err);
    double ek = 0.0, ed = 0.0, ef = 0.0;
    for (int i = 0; i < id.n && st == RT_FIT_OK; i++) {
      const int r = 27 + i;
      const double *X = NULL;
      (void)X;
      const double t1 = atan2(mk.x[RT_FIT_MK_KNEE][r] - mk.x[RT_FIT_MK_HIP][r],
                              -(mk.y[RT_FIT_MK_KNEE][r] - mk.y[RT_FIT_MK_HIP][r]));
      const double t2 = atan2(mk.x[RT_FIT_MK_ANKLE][r] - mk.x[RT_FIT_MK_KNEE][r],
                              -(mk.y[RT_FIT_MK_ANKLE][r] - mk.y[RT_FIT_MK_KNEE][r]));
      ek = fmax(ek, fabs(id.knee[i] - (t2 - t1)));
      const double line = atan2(mk.x[RT_FIT_MK_ANKLE][r] - mk.x[RT_FIT_MK_HIP][r],
                                -(mk.y[RT_FIT_MK_ANKLE][r] - mk.y[RT_FIT_MK_HIP][r]));
      const double sh = id.thigh[i] + id.knee[i];
      const double cx = 0.44 * sin(id.thigh[i]) + 0.376 * sin(sh);
      const double cy = -0.44 * cos(id.thigh[i]) - 0.376 * cos(sh);
      ed = fmax(ed, fabs(atan2(cx, -cy) - line));
      ef = fmax(ef, fabs(id.foot[i] - ik.foot[i]));
    }
    CHECK(ek < 1e-12 && ed < 1e-12 && ef < 1e-15, "direction ik: knee %.1e, line %.1e, foot %.1e",
          ek, ed, ef);
    rt_traj td[3];
    double rd[3];
    st = rt_fit_ik_table(&mk, &s, &leg, RT_FIT_IK_DIRECTION, 5, td, rd, &ns, NULL, err, sizeof err);
    printf("direction IK fit RMS (rad): hip %.5f knee %.5f ankle %.5f\n", rd[0], rd[1], rd[2]);
    /* measured 0.0081, 0.0194, 0.0312 */
    CHECK(st == RT_FIT_OK && rd[0] < 0.01 && rd[1] < 0.025 && rd[2] < 0.035,
          "direction fit RMS %.4f %.4f %.4f", rd[0], rd[1], rd[2]);

    /* contact-consistent refit of the direction pattern (gait fit --joint-def ik
     * --ik direction --consistent, the shipped pattern) */
    double *yv = malloc(sizeof(double) * 3 * (size_t)id.n);
    for (int i = 0; i < id.n; i++) {
      yv[i] = -id.thigh[i];
      yv[id.n + i] = -id.knee[i];
      yv[2 * id.n + i] = id.ankle[i];
    }
    const double *yr[3] = {yv, yv + id.n, yv + 2 * id.n};
    const rt_fit_events ev = rt_fit_events_default();
    rt_traj tc[3];
    double stc[2];
    st = rt_fit_consistent(&leg, &ev, id.n, id.t, yr, td, tc, stc);
    CHECK(st == RT_FIT_OK, "consistent refit status %d", st);
    kinwalk(&leg, tc, s.period, kw);
    printf("consistent refit: angle RMS %.4f rad, largest contact residual %.4f m; kinematic "
           "walk: right foot down %.3f (heel touchdown %.3f, lift-off %.3f), double support "
           "%.3f, flat %.3f\n",
           stc[0], stc[1], kw[0], kw[3], kw[4], kw[1], kw[2]);
    /* Winter: stance 0.61, double support 2 x 0.109, heel contact at 0; the
     * measured values are 0.605, 0.21, 0.995 (flat 0.27) */
    CHECK(stc[0] < 0.05 && stc[1] < 0.006, "refit residuals %.4f rad, %.4f m", stc[0], stc[1]);
    CHECK(kw[0] > 0.58 && kw[0] < 0.64, "stance fraction %.3f (Winter 0.61)", kw[0]);
    CHECK(kw[1] > 0.17 && kw[1] < 0.25, "double support %.3f (Winter 0.22)", kw[1]);
    CHECK(kw[2] > 0.22, "flat foot %.3f", kw[2]);
    CHECK(kw[3] > 0.98 || kw[3] < 0.02, "heel contact at %.3f (Winter 0)", kw[3]);
    CHECK(fabs(kw[4] - 0.609) < 0.02, "toe-off at %.3f (Winter 0.609)", kw[4]);
    /* the shipped model files hold exactly this pattern (written with 6
     * decimals by gait fit --out) */
    if (argc > 2) {
      const char *const mf[3] = {"normal.yaml", "sach.yaml", "flexible-ankle.yaml"};
      for (int f = 0; f < 3; f++) {
        static gm_model md;
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", argv[2], mf[f]);
        int lst = gm_model_load(path, &md, err, sizeof err);
        CHECK(lst == 0, "%s: %s", path, err);
        if (lst != 0)
          continue;
        const char *const jn[3] = {"hip", "knee", "ankle"};
        for (int j = 0; j < 3; j++) {
          int k = gm_model_traj(&md, jn[j]);
          if (k < 0) {
            CHECK(j == 2 && f > 0, "%s: no %s trajectory", path, jn[j]);
            continue;
          }
          const gm_trajectory *g = &md.traj[k];
          double dmx = fabs(g->c0 - tc[j].c0);
          CHECK(g->nharm == 5, "%s: %s harmonics", path, jn[j]);
          for (int h = 0; h < 5 && h < g->nharm; h++)
            dmx = fmax(dmx, fmax(fabs(g->a[h] - tc[j].a[h]), fabs(g->b[h] - tc[j].b[h])));
          CHECK(dmx <= 5.1e-7 && g->offset == 0.0, "%s: %s coefficients differ from the refit by %.2e",
                path, jn[j], dmx);
        }
      }
    }
    free(yv);
    rt_fit_ik_free(&id);
  }

  /* bad input */
  rt_fit_markers bad;
  CHECK(rt_fit_read_markers("/nonexistent/markers.txt", &bad, err, sizeof err) == RT_FIT_EINPUT,
        "missing file");
  {
    /* the marker table with two rows swapped, and with a time going back:
       refused with the line (they were fitted, the knee's residual doubled) */
    size_t len = 0;
    char *t = gu_read_file(argv[1], &len);
    CHECK(t != NULL, "%s: cannot read", argv[1]);
    for (int k = 0; k < 2 && t; k++) {
      char *copy = malloc(len + 1), path[] = "/tmp/gait-fit-ik-XXXXXX";
      memcpy(copy, t, len + 1);
      /* the 40th and 41st data lines (after comments) */
      char *lines[200];
      int nl = 0;
      for (char *p = copy; *p && nl < 200; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : p + strlen(p))
        if (*p != '#' && *p != '\n')
          lines[nl++] = p;
      const int fd = mkstemp(path);
      FILE *g = fd >= 0 ? fdopen(fd, "w") : NULL;
      CHECK(g && nl > 42, "%s: %d data lines, cannot make the bad copies", argv[1], nl);
      if (g && nl > 42) {
        char *a = lines[40], *b = lines[41], *c = lines[42];
        if (k == 0) { /* swap rows 40 and 41 */
          fwrite(copy, 1, (size_t)(a - copy), g);
          fwrite(b, 1, (size_t)(c - b), g);
          fwrite(a, 1, (size_t)(b - a), g);
          fputs(c, g);
        } else { /* row 41 a copy of row 40 */
          fwrite(copy, 1, (size_t)(b - copy), g);
          fwrite(a, 1, (size_t)(b - a), g);
          fputs(c, g);
        }
        fclose(g);
        rt_fit_markers bm;
        CHECK(rt_fit_read_markers(path, &bm, err, sizeof err) == RT_FIT_EINPUT &&
                  strstr(err, "does not increase"),
              "marker rows %s accepted: %s", k ? "repeated" : "swapped", err);
      } else if (g) {
        fclose(g);
      }
      unlink(path);
      free(copy);
    }
    free(t);
  }
  rt_fit_stride s2 = s;
  s2.frame_last = 500;
  rt_fit_ik ik2;
  CHECK(rt_fit_ik_solve(&mk, &s2, &leg, RT_FIT_IK_DISTANCE, &ik2, err, sizeof err) == RT_FIT_EINPUT &&
          strstr(err, "500"),
        "frame out of range: %s", err);
  rt_fit_leg l0 = leg;
  l0.toe[0] = l0.heel[0];
  l0.toe[1] = l0.heel[1];
  CHECK(rt_fit_ik_solve(&mk, &s, &l0, RT_FIT_IK_DISTANCE, &ik2, err, sizeof err) == RT_FIT_EARG, "degenerate foot");
  rt_fit_ik_free(&ik);
  rt_fit_markers_free(&mk);
  printf("%s\n", failures ? "FAILED" : "ok");
  return failures ? 1 : 0;
}
