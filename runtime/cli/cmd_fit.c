/* cmd_fit.c — `gait fit`: fit the Fourier joint trajectories (thesis Eq. A.1)
 * to Winter's (2009) Appendix A stride and compare with thesis Table A.2. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gait_cli.h"
#include "gu_util.h"
#include "gm_model.h"
#include "rt_fit.h"

#define FIT_PI 3.14159265358979323846

#define DATA_FILE "winter2009_appendixA_joint_angles_grf.csv"
#define MARKER_FILE "raw/WinterTableA1_BMClab.txt"
#define FLAG_TOL 5e-4 /* rad: differences from Table A.2 above this are flagged */

/* The directory of the default data files: $GAIT_DATA_DIR, else ./data, else
 * (run from outside the source tree) the tree's own data, said on stderr. */
static const char *data_dir(void)
{
  const char *dir = getenv("GAIT_DATA_DIR");
  if (dir && *dir)
    return dir;
#ifdef GAIT_SOURCE_DIR
  int bi = 0;
  dir = gu_default_dir("data", GAIT_SOURCE_DIR "/data", &bi);
  if (bi)
    fprintf(stderr, "gait fit: no ./data here: the built-in data in %s\n", dir);
  return dir;
#else
  return "data";
#endif
}

static const char *const joint_name[3] = {"hip", "knee", "ankle"};
/* thesis angle -> model coordinate (docs/trajectories.md) */
static const double model_sign[3] = {-1.0, -1.0, 1.0};

static void usage(FILE *f)
{
  fprintf(f,
          "usage: gait fit [--data FILE] [--joint-def thesis|winter|thigh-absolute|ik]\n"
          "                [--ik distance|direction] [--consistent] [--markers FILE]\n"
          "                [--model FILE.yaml]\n"
          "                [--harmonics N] [--frames FIRST:LAST] [--period T]\n"
          "                [--time column|rate|grid] [--rate HZ] [--out FILE.csv|FILE.yaml]\n"
          "\n"
          "Least-squares fit of the Fourier series of thesis Eq. A.1,\n"
          "  theta(t) = C0 + sum_k Ak sin(2 pi k t/T) + Bk cos(2 pi k t/T),\n"
          "to the hip, knee and ankle angles of Winter's (2009, Appendix A) stride, with\n"
          "t = 0 at right heel contact.  Prints the coefficients (rad) beside the printed\n"
          "thesis Table A.2 and the difference, flagging differences > %.0e rad with '*',\n"
          "and the residual RMS of each joint.  Two printed coefficients disagree with\n"
          "the data (hip A2, knee C0); see docs/trajectories.md.\n"
          "\n"
          "options:\n"
          "  --data FILE        Winter table CSV (columns frame, time_s, hip_deg, knee_deg,\n"
          "                     ankle_deg; thigh_seg_deg for thigh-absolute).  Default:\n"
          "                     $GAIT_DATA_DIR/" DATA_FILE ",\n"
          "                     GAIT_DATA_DIR defaulting to ./data (or the source\n"
          "                     tree's data when there is no ./data)\n"
          "  --joint-def D      which angles are fitted (default thesis):\n"
          "                       thesis          Table A.2: hip negated (hip + = extension),\n"
          "                                       knee + = flexion, ankle + = dorsiflexion\n"
          "                       winter          Winter's signs (hip + = flexion)\n"
          "                       thigh-absolute  hip := -(thigh_seg_deg - 90): the thigh's\n"
          "                                       absolute angle from vertical, i.e. the hip\n"
          "                                       angle for an upright trunk (thesis sign);\n"
          "                                       knee, ankle as thesis\n"
          "                       ik              inverse kinematics of Winter's raw markers\n"
          "                                       on OUR leg (--markers, --model): markers\n"
          "                                       scaled by our hip-ankle length / Winter's\n"
          "                                       longest hip-ankle distance; thigh and knee\n"
          "                                       from a two-link IK, the foot from the\n"
          "                                       heel-toe marker line; thesis signs\n"
          "                                       (docs/trajectories.md)\n"
          "  --ik MODE          ik thigh and knee (default distance):\n"
          "                       distance   two-link IK on the scaled hip-ankle marker\n"
          "                                  distance (the chain hits the scaled points)\n"
          "                       direction  knee = angle of Winter's thigh and shank\n"
          "                                  marker lines, thigh so that our hip-ankle\n"
          "                                  line points along Winter's\n"
          "  --consistent       ik: refit so that the kinematic walk (trunk upright, lowest\n"
          "                     foot point on the floor) has Winter's events: double\n"
          "                     support 0-0.109, flat foot 0.08-0.35, 1.5 cm swing\n"
          "                     clearance (rt_fit_consistent)\n"
          "  --markers FILE     Winter's raw marker table (ik).  Default:\n"
          "                     $GAIT_DATA_DIR/" MARKER_FILE "\n"
          "  --model FILE       model file whose right leg gives the IK geometry (knee,\n"
          "                     ankle joint positions; heel, toe contacts).  Default: the\n"
          "                     shipped models' leg (rt_fit_leg_default)\n"
          "  --harmonics N      harmonics per joint, 1..%d (default 5; model files hold\n"
          "                     at most 8, so --out *.yaml takes at most 8)\n"
          "  --frames A:B       frames of the stride, inclusive (default 28:97: heel\n"
          "                     contact to the next heel contact, 70 samples)\n"
          "  --period T         stride period in s (default 0.987)\n"
          "  --time MODE        sample times (default column):\n"
          "                       column  time_s - time_s(first frame)\n"
          "                       rate    (frame - first) / rate\n"
          "                       grid    (frame - first) * T / round(T * rate)\n"
          "  --rate HZ          frame rate for --time rate and grid (default 69.9)\n"
          "  --out FILE         also write the coefficients: *.csv (coefficient,hip,knee,\n"
          "                     ankle) or *.yaml / *.yml (the trajectories: section of a\n"
          "                     model file: period, left_phase, joints with the model-\n"
          "                     coordinate signs); written whole or not at all\n"
          "  --help             this text\n"
          "\n"
          "exit status: 0 fitted; 2 bad usage or bad input (the message names the file,\n"
          "line and column).\n",
          FLAG_TOL, RT_TRAJ_MAX_HARMONICS);
}

static double coef(const rt_traj *tr, int c)
{
  if (c == 0)
    return tr->c0;
  return (c % 2) ? tr->a[(c - 1) / 2] : tr->b[(c - 1) / 2];
}

static void coef_name(int c, char *buf, size_t n)
{
  if (c == 0)
    snprintf(buf, n, "C0");
  else
    snprintf(buf, n, "%c%d", (c % 2) ? 'A' : 'B', (c + 1) / 2);
}

static const char *ext_of(const char *path)
{
  const char *slash = strrchr(path, '/');
  const char *dot = strrchr(path, '.');
  return (dot && (!slash || dot > slash)) ? dot + 1 : "";
}

static int write_out(const char *path, int yaml, const rt_traj tr[3], const double rms[3],
                     const char *data, const rt_fit_stride *s, const char *def_name, int nh,
                     int nsamples)
{
  /* Winter's hip angle is + in flexion, the thesis's in extension: the model
     coordinate (hip + = flexion in the model convention) is +theta then */
  const int winter = !strcmp(def_name, "winter");
  const double sign[3] = {winter ? 1.0 : model_sign[0], model_sign[1], model_sign[2]};
  if (yaml) {
    /* what the model reader will take (docs/model-format.md): checked before
       writing, not found when the file is loaded */
    if (!(s->period >= 0.01 && s->period <= 1000.0)) {
      fprintf(stderr, "gait fit: --out %s: the period %g s is outside a model file's "
              "[0.01, 1000] s; not written\n", path, s->period);
      return GAIT_EXIT_FAIL;
    }
    for (int j = 0; j < 3; j++)
      for (int c = 0; c < 2 * nh + 1; c++) {
        const double v = coef(&tr[j], c);
        char txt[64]; /* as written (%.6f): 3.1415926 is written 3.141593, beyond pi */
        snprintf(txt, sizeof txt, "%.6f", v);
        if (!(fabs(strtod(txt, NULL)) <= FIT_PI)) { /* the reader's range */
          char nm[16];
          coef_name(c, nm, sizeof nm);
          fprintf(stderr, "gait fit: --out %s: the fitted %s %s = %g rad is outside a model "
                  "file's [-pi, pi] (are the data's angles in degrees, and whole?); not "
                  "written\n", path, joint_name[j], nm, v);
          return GAIT_EXIT_FAIL;
        }
      }
  }
  gu_out o;
  if (gu_out_open(&o, path) != 0) {
    fprintf(stderr, "gait fit: %s: cannot write: %s\n", path, strerror(errno));
    return GAIT_EXIT_USAGE;
  }
  FILE *f = o.f;
  const int ncoef = 2 * nh + 1;
  if (yaml) {
    /* The trajectories: section of a model file (models/normal.yaml). */
    fprintf(f,
            "# gait fit: thesis Eq. A.1 fitted to %s\n"
            "# frames %d..%d (%d samples), joint-def %s, %d harmonics; theta in the %s\n"
            "# convention (hip + %s, knee + flexion, ankle + dorsiflexion), rad;\n"
            "# model coordinate q = sign * theta + offset (docs/trajectories.md).\n"
            "# residual RMS (rad): hip %.5f, knee %.5f, ankle %.5f\n"
            "trajectories:\n"
            "  period: %.6g      # s\n"
            "  left_phase: 0.5    # thesis Eq. 3.6\n"
            "  joints:\n",
            data, s->frame_first, s->frame_last, nsamples, def_name, nh,
            winter ? "Winter" : "thesis", winter ? "flexion" : "extension", rms[0], rms[1], rms[2],
            s->period);
    for (int j = 0; j < 3; j++) {
      fprintf(f, "    %s:\n      sign: %.0f\n      offset: 0.0\n      c0: %.6f\n",
              joint_name[j], sign[j], tr[j].c0);
      fprintf(f, "      a: [");
      for (int k = 0; k < nh; k++)
        fprintf(f, "%s%.6f", k ? ", " : "", tr[j].a[k]);
      fprintf(f, "]\n      b: [");
      for (int k = 0; k < nh; k++)
        fprintf(f, "%s%.6f", k ? ", " : "", tr[j].b[k]);
      fprintf(f, "]\n");
    }
  } else {
    fprintf(f, "coefficient,hip,knee,ankle\n");
    for (int c = 0; c < ncoef; c++) {
      char nm[16];
      coef_name(c, nm, sizeof nm);
      fprintf(f, "%s,%.9g,%.9g,%.9g\n", nm, coef(&tr[0], c), coef(&tr[1], c), coef(&tr[2], c));
    }
  }
  if (gu_out_commit(&o) != 0) { /* a full disk, a size limit: a failure, not bad usage */
    fprintf(stderr, "gait fit: %s: write failed: %s\n", path, strerror(errno));
    return GAIT_EXIT_FAIL;
  }
  return GAIT_EXIT_OK;
}

static int parse_frames(const char *s, int *a, int *b)
{
  char *end;
  errno = 0;
  long x = strtol(s, &end, 10);
  if (end == s || *end != ':' || errno)
    return -1;
  const char *s2 = end + 1;
  long y = strtol(s2, &end, 10);
  if (end == s2 || *end != '\0' || errno || x < 0 || y <= x || y > 1000000)
    return -1;
  *a = (int)x;
  *b = (int)y;
  return 0;
}


/* The right leg of a model file as IK geometry. */
static int leg_from_model(const char *path, rt_fit_leg *leg)
{
  static gm_model md;
  char err[1024];
  if (gm_model_load(path, &md, err, sizeof err) != 0) {
    fprintf(stderr, "gait fit: %s\n", err);
    return -1;
  }
  int shank = -1, foot = -1, heel = -1, toe = -1;
  for (int b = 0; b < md.nbody; b++) {
    if (!strcmp(md.bodies[b].name, "r_shank"))
      shank = b;
    if (!strcmp(md.bodies[b].name, "r_foot"))
      foot = b;
  }
  for (int c = 0; c < md.ncontact; c++) {
    if (!strcmp(md.contacts[c].name, "r_heel"))
      heel = c;
    if (!strcmp(md.contacts[c].name, "r_toe"))
      toe = c;
  }
  if (shank < 0 || foot < 0 || heel < 0 || toe < 0) {
    fprintf(stderr, "gait fit: %s: needs bodies r_shank, r_foot and contacts r_heel, r_toe\n",
            path);
    return -1;
  }
  for (int k = 0; k < 2; k++) {
    leg->knee[k] = md.bodies[shank].joint_pos[k];
    leg->ankle[k] = md.bodies[foot].joint_pos[k];
    leg->heel[k] = md.contacts[heel].pos[k];
    leg->toe[k] = md.contacts[toe].pos[k];
  }
  return 0;
}

static int run_ik(const char *markers, const char *model, rt_fit_ikmode mode, int consistent,
                  const char *out, int yaml, const rt_fit_stride *s, int nh)
{
  char defpath[1024];
  if (!markers) {
    snprintf(defpath, sizeof defpath, "%s/%s", data_dir(), MARKER_FILE);
    markers = defpath;
  }
  rt_fit_leg leg = rt_fit_leg_default();
  if (model && leg_from_model(model, &leg) != 0)
    return GAIT_EXIT_USAGE;
  rt_fit_markers mk;
  char err[1024];
  if (rt_fit_read_markers(markers, &mk, err, sizeof err) != RT_FIT_OK) {
    fprintf(stderr, "gait fit: %s\n", err);
    return GAIT_EXIT_USAGE;
  }
  rt_traj tr[3];
  double rms[3];
  int nsamples = 0;
  rt_fit_ik ik;
  int st = rt_fit_ik_table(&mk, s, &leg, mode, nh, tr, rms, &nsamples, &ik, err, sizeof err);
  rt_fit_markers_free(&mk);
  if (st != RT_FIT_OK) {
    fprintf(stderr, "gait fit: %s\n", err);
    return GAIT_EXIT_USAGE;
  }
  const double R = 180.0 / FIT_PI;
  double derr = 0.0;
  for (int i = 0; i < ik.n; i++)
    derr = fmax(derr, fabs(ik.d_ik[i] - ik.d_target[i]));
  printf("gait fit: thesis Eq. A.1, %d harmonics, joint-def ik (%s)\n", nh,
         mode == RT_FIT_IK_DIRECTION ? "direction" : "distance");
  printf("markers: %s, frames %d..%d (%d samples), period %.6g s\n", markers, s->frame_first,
         s->frame_last, nsamples, s->period);
  printf("leg: %s; thigh %.4f m, shank %.4f m, heel (%.4f, %.4f), toe (%.4f, %.4f)\n",
         model ? model : "rt_fit_leg_default", hypot(leg.knee[0], leg.knee[1]),
         hypot(leg.ankle[0], leg.ankle[1]), leg.heel[0], leg.heel[1], leg.toe[0], leg.toe[1]);
  printf("scale %.6f m/cm: Winter's longest hip-ankle marker distance %.2f cm (frame %d);\n"
         "IK hip-ankle distance error max %.2e m, %d frame(s) clamped\n",
         ik.scale, ik.winter_len_cm, ik.frame_longest, derr, ik.nclamped);
  printf("\n  frame  t_s    thigh   knee  ankle   foot (deg, model coordinates)\n");
  for (int i = 0; i < ik.n; i += 3)
    printf("  %5d %5.3f %6.1f %6.1f %6.1f %6.1f\n", s->frame_first + i, ik.t[i], ik.thigh[i] * R,
           ik.knee[i] * R, ik.ankle[i] * R, ik.foot[i] * R);
  if (consistent) {
    /* refit against the IK angles with the kinematic-walk contact residuals */
    double *yv = malloc(sizeof(double) * (size_t)ik.n * 3);
    if (!yv) {
      rt_fit_ik_free(&ik);
      fprintf(stderr, "gait fit: out of memory\n");
      return GAIT_EXIT_USAGE;
    }
    for (int i = 0; i < ik.n; i++) {
      yv[i] = -ik.thigh[i];
      yv[ik.n + i] = -ik.knee[i];
      yv[2 * ik.n + i] = ik.ankle[i];
    }
    const double *yr[3] = {yv, yv + ik.n, yv + 2 * ik.n};
    rt_fit_events ev = rt_fit_events_default();
    rt_traj t2[3];
    double stats[2];
    st = rt_fit_consistent(&leg, &ev, ik.n, ik.t, yr, tr, t2, stats);
    if (st == RT_FIT_OK) {
      for (int j = 0; j < 3; j++) {
        double se = 0.0;
        for (int i = 0; i < ik.n; i++) {
          double th[3];
          rt_traj_eval(&t2[j], ik.t[i], th);
          se += (th[0] - yr[j][i]) * (th[0] - yr[j][i]);
        }
        rms[j] = sqrt(se / ik.n);
        tr[j] = t2[j];
      }
      printf("\nconsistent refit (events: double support 0-%.3f, flat %.3f-%.3f, swing "
             "clearance %.3f m, w %.0f/m): largest contact residual %.2e m\n",
             ev.tol, ev.flat, ev.heel_off, ev.clearance, ev.w_contact, stats[1]);
    }
    free(yv);
    if (st != RT_FIT_OK) {
      rt_fit_ik_free(&ik);
      fprintf(stderr, "gait fit: consistent refit failed (status %d)\n", st);
      return GAIT_EXIT_USAGE;
    }
  }
  rt_fit_ik_free(&ik);
  printf("\ncoefficients (rad, thesis convention: hip + extension, knee + flexion, ankle +\n"
         "dorsiflexion)\n%-5s %9s %9s %9s\n", "coef", "hip", "knee", "ankle");
  for (int c = 0; c < 2 * nh + 1; c++) {
    char nm[16];
    coef_name(c, nm, sizeof nm);
    printf("%-5s %9.4f %9.4f %9.4f\n", nm, coef(&tr[0], c), coef(&tr[1], c), coef(&tr[2], c));
  }
  printf("\nresidual RMS: hip %.5f rad (%.3f deg), knee %.5f rad (%.3f deg), "
         "ankle %.5f rad (%.3f deg)\n",
         rms[0], rms[0] * R, rms[1], rms[1] * R, rms[2], rms[2] * R);
  if (out) {
    int rc = write_out(out, yaml, tr, rms, markers, s,
                       consistent ? (mode == RT_FIT_IK_DIRECTION ? "ik --ik direction --consistent" : "ik --consistent")
                                  : (mode == RT_FIT_IK_DIRECTION ? "ik --ik direction" : "ik"),
                       nh, nsamples);
    if (rc != GAIT_EXIT_OK)
      return rc;
    printf("wrote %s\n", out);
  }
  return GAIT_EXIT_OK;
}

static int run(int argc, char **argv)
{
  const char *data = NULL, *out = NULL, *def_name = "thesis";
  const char *markers = NULL, *model = NULL;
  int use_ik = 0;
  const char *ik_only = NULL; /* an option of --joint-def ik's, given */
  int rate_given = 0;          /* --rate, which --time column does not use */
  int data_given = 0;          /* --data, which --joint-def ik does not use */
  rt_fit_ikmode ikmode = RT_FIT_IK_DISTANCE;
  int consistent = 0;
  rt_fit_jointdef def = RT_FIT_THESIS;
  long nh = 5;
  rt_fit_stride s = rt_fit_stride_default();
  char defpath[1024];

  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      usage(stdout);
      return GAIT_EXIT_OK;
    }
    if (!strcmp(a, "--consistent")) {
      consistent = 1;
      ik_only = a;
      continue;
    }
    const char *v = i + 1 < argc && !gu_is_option(argv[i + 1]) ? argv[i + 1] : NULL;
    int takes = !strcmp(a, "--data") || !strcmp(a, "--joint-def") || !strcmp(a, "--harmonics") ||
                !strcmp(a, "--out") || !strcmp(a, "--frames") || !strcmp(a, "--period") ||
                !strcmp(a, "--time") || !strcmp(a, "--rate") ||
                !strcmp(a, "--markers") || !strcmp(a, "--model") || !strcmp(a, "--ik");
    if (!takes) {
      fprintf(stderr, "gait fit: unknown option '%s' (see 'gait fit --help')\n", a);
      return GAIT_EXIT_USAGE;
    }
    if (!v) {
      fprintf(stderr, "gait fit: %s needs a value (see 'gait fit --help')\n", a);
      return GAIT_EXIT_USAGE;
    }
    i++;
    if (!strcmp(a, "--markers") || !strcmp(a, "--model") || !strcmp(a, "--ik"))
      ik_only = a;
    if (!strcmp(a, "--data")) {
      data = v;
      data_given = 1;
    } else if (!strcmp(a, "--markers")) {
      markers = v;
    } else if (!strcmp(a, "--model")) {
      model = v;
    } else if (!strcmp(a, "--ik")) {
      if (!strcmp(v, "distance"))
        ikmode = RT_FIT_IK_DISTANCE;
      else if (!strcmp(v, "direction"))
        ikmode = RT_FIT_IK_DIRECTION;
      else {
        fprintf(stderr, "gait fit: --ik: '%s' is not distance or direction\n", v);
        return GAIT_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--out")) {
      out = v;
    } else if (!strcmp(a, "--joint-def")) {
      if (!strcmp(v, "thesis"))
        def = RT_FIT_THESIS;
      else if (!strcmp(v, "winter"))
        def = RT_FIT_WINTER;
      else if (!strcmp(v, "thigh-absolute"))
        def = RT_FIT_THIGH_ABS;
      else if (!strcmp(v, "ik"))
        use_ik = 1;
      else {
        fprintf(stderr,
                "gait fit: --joint-def: '%s' is not thesis, winter, thigh-absolute or ik\n", v);
        return GAIT_EXIT_USAGE;
      }
      def_name = v;
    } else if (!strcmp(a, "--harmonics")) {
      if (gu_parse_int(v, 1, RT_TRAJ_MAX_HARMONICS, &nh) != 0) {
        fprintf(stderr, "gait fit: --harmonics: '%s' is not an integer in 1..%d\n", v,
                RT_TRAJ_MAX_HARMONICS);
        return GAIT_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--frames")) {
      if (parse_frames(v, &s.frame_first, &s.frame_last) != 0) {
        fprintf(stderr, "gait fit: --frames: '%s' is not FIRST:LAST with FIRST < LAST\n", v);
        return GAIT_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--period") || !strcmp(a, "--rate")) {
      double x;
      if (gu_parse_double(v, &x) != 0 || !(x > 0.0)) {
        fprintf(stderr, "gait fit: %s: '%s' is not a positive number\n", a, v);
        return GAIT_EXIT_USAGE;
      }
      if (!strcmp(a, "--period"))
        s.period = x;
      else {
        s.rate_hz = x;
        rate_given = 1;
      }
    } else { /* --time */
      if (!strcmp(v, "column"))
        s.timebase = RT_FIT_TIME_COLUMN;
      else if (!strcmp(v, "rate"))
        s.timebase = RT_FIT_TIME_RATE;
      else if (!strcmp(v, "grid"))
        s.timebase = RT_FIT_TIME_PERIOD;
      else {
        fprintf(stderr, "gait fit: --time: '%s' is not column, rate or grid\n", v);
        return GAIT_EXIT_USAGE;
      }
    }
  }
  if (rate_given && s.timebase == RT_FIT_TIME_COLUMN) {
    fprintf(stderr, "gait fit: --rate sets the frame rate of --time rate and grid; the times "
                    "here are the data's own time column (--time column, the default)\n");
    return GAIT_EXIT_USAGE;
  }
  if (data_given && use_ik) {
    fprintf(stderr, "gait fit: --data is the angle table of the other joint definitions; "
                    "--joint-def ik reads Winter's markers (--markers FILE)\n");
    return GAIT_EXIT_USAGE;
  }
  if (ik_only && !use_ik) {
    fprintf(stderr, "gait fit: %s applies to --joint-def ik only (this fit is --joint-def %s)\n",
            ik_only, def_name);
    return GAIT_EXIT_USAGE;
  }
  s.frames_per_stride = (int)lround(s.period * s.rate_hz);
  if (s.frames_per_stride < 1)
    s.frames_per_stride = 1;
  int yaml = 0;
  if (out) {
    const char *in[3] = {data, markers, model};
    static const char *const in_opt[3] = {"--data", "--markers", "--model"};
    for (int k = 0; k < 3; k++)
      if (in[k] && gu_same_path(out, in[k])) {
        fprintf(stderr, "gait fit: --out %s is the same file as the %s it reads\n", out,
                in_opt[k]);
        return GAIT_EXIT_USAGE;
      }
    const char *e = ext_of(out);
    if (!strcmp(e, "yaml") || !strcmp(e, "yml"))
      yaml = 1;
    else if (strcmp(e, "csv") != 0) {
      fprintf(stderr, "gait fit: --out: '%s' must end in .csv, .yaml or .yml\n", out);
      return GAIT_EXIT_USAGE;
    }
  }
  if (yaml && nh > GM_MAX_FOURIER) {
    fprintf(stderr, "gait fit: --out %s: a model file holds at most %d harmonics per joint "
                    "(--harmonics %ld; a .csv takes any number)\n", out, GM_MAX_FOURIER, nh);
    return GAIT_EXIT_USAGE;
  }
  if (use_ik)
    return run_ik(markers, model, ikmode, consistent, out, yaml, &s, (int)nh);
  if (!data) {
    snprintf(defpath, sizeof defpath, "%s/%s", data_dir(), DATA_FILE);
    data = defpath;
  }

  rt_fit_data d;
  char err[1024];
  if (rt_fit_read_csv(data, &d, err, sizeof err) != RT_FIT_OK) {
    fprintf(stderr, "gait fit: %s\n", err);
    if (data == defpath)
      fprintf(stderr, "gait fit: (default data file; give --data FILE or set GAIT_DATA_DIR)\n");
    return GAIT_EXIT_USAGE;
  }
  rt_traj tr[3];
  double rms[3];
  int nsamples = 0;
  int st = rt_fit_table(&d, &s, def, (int)nh, tr, rms, &nsamples, err, sizeof err);
  rt_fit_data_free(&d);
  if (st != RT_FIT_OK) {
    fprintf(stderr, "gait fit: %s\n", err);
    return GAIT_EXIT_USAGE;
  }

  printf("gait fit: thesis Eq. A.1, %ld harmonics, joint-def %s\n", nh, def_name);
  printf("data: %s, frames %d..%d (%d samples), period %.6g s, times from %s\n", data,
         s.frame_first, s.frame_last, nsamples, s.period,
         s.timebase == RT_FIT_TIME_COLUMN ? "the time_s column"
         : s.timebase == RT_FIT_TIME_RATE ? "frame / rate"
                                          : "an even grid over the period");
  printf("angles in rad; Table A.2 = thesis as printed; diff = fit - Table A.2, "
         "'*' = |diff| > %.0e\n",
         FLAG_TOL);
  if (def != RT_FIT_THESIS)
    printf("note: Table A.2 is the thesis joint definition; with --joint-def %s the\n"
           "      comparison columns are for reference only.\n",
           def_name);
  printf("\n%-5s %9s %9s %9s | %9s %9s %9s | %10s %10s %10s\n", "coef", "hip", "knee", "ankle",
         "A.2 hip", "A.2 knee", "A.2 ankle", "d hip", "d knee", "d ankle");
  int nflag = 0;
  for (int c = 0; c < 2 * nh + 1; c++) {
    char nm[16];
    coef_name(c, nm, sizeof nm);
    printf("%-5s %9.4f %9.4f %9.4f |", nm, coef(&tr[0], c), coef(&tr[1], c), coef(&tr[2], c));
    if (c < 11) {
      for (int j = 0; j < 3; j++)
        printf(" %9.4f", rt_fit_table_a2[j][c]);
      printf(" |");
      for (int j = 0; j < 3; j++) {
        double df = coef(&tr[j], c) - rt_fit_table_a2[j][c];
        int flag = fabs(df) > FLAG_TOL;
        if (fabs(df) < 5e-5)
          df = 0.0; /* print +0.0000, not -0.0000 */
        nflag += flag;
        printf(" %+9.4f%c", df, flag ? '*' : ' ');
      }
    } else {
      printf(" %9s %9s %9s | %10s %10s %10s", "-", "-", "-", "", "", "");
    }
    printf("\n");
  }
  printf("\nresidual RMS: hip %.5f rad (%.3f deg), knee %.5f rad (%.3f deg), "
         "ankle %.5f rad (%.3f deg)\n",
         rms[0], rms[0] * 180.0 / FIT_PI, rms[1], rms[1] * 180.0 / FIT_PI, rms[2],
         rms[2] * 180.0 / FIT_PI);
  printf("%d coefficient(s) differ from Table A.2 by more than %.0e rad%s\n", nflag, FLAG_TOL,
         (def == RT_FIT_THESIS && nh >= 5 && nflag)
             ? " (hip A2 and knee C0 are known misprints: docs/trajectories.md)"
             : "");
  if (out) {
    int rc = write_out(out, yaml, tr, rms, data, &s, def_name, (int)nh, nsamples);
    if (rc != GAIT_EXIT_OK)
      return rc;
    printf("wrote %s\n", out);
  }
  return GAIT_EXIT_OK;
}

const gait_command gait_cmd_fit = {
  "fit",
  "fit Fourier joint trajectories to Winter's stride (thesis Table A.2)",
  run,
};
