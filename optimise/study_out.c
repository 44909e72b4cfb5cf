/* study_out.c — every output of the study from in-memory walker runs:
 * cycle averages, figures (PLplot), Tables 7.1 / 7.2, the Chapter 2 energy
 * table, .mot and CSV exports and report.html.  See docs/study.md. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "cycle_avg.h"
#include "gu_util.h"
#include "mech_energy.h"
#include "mot_write.h"
#include "ms.h"
#include "plot_gait.h"
#include "report_html.h"
#include "study.h"
#include "study_table.h"

#define WINTER_MASS 56.7 /* kg, data/winter2009_appendixA_stride_summary.csv */
#define G_ 9.81

/* ---- Thesis reference values (thesis 7.4, Tables 7.1 and 7.2) ------------ */
/* Published numbers, embedded as the reference beside ours.  Columns:
   normal, flexible ankle, solid ankle (SACH); NAN = N/A in the thesis. */
typedef struct thesis_row {
  const char *group, *label;
  double v[3];
} thesis_row;

static const thesis_row T71[] = {
  {"rectus_femoris", "Rectus femoris", {22.28, 47.52, 67.82}},
  {"biceps_femoris_long", "Biceps femoris long", {6.93, 15.35, 28.71}},
  {"vasti", "Vasti", {3.47, 9.41, 8.42}},
  {"biceps_femoris_short", "Biceps femoris", {7.43, 29.70, 39.60}},
  {"iliacus", "Iliacus", {24.26, 64.36, 89.60}},
  {"gluteus", "Gluteus", {4.46, 7.43, 6.44}},
  {"gastroc", "Gastroc", {7.92, NAN, NAN}},
  {"tibialis_anterior", "Tibialis anterior", {17.33, NAN, NAN}},
  {"soleus", "Soleus", {5.94, NAN, NAN}},
};
static const double T71_TOTAL[3] = {100.0, 173.76, 240.59};
static const double T72[3][3] = {
  {2.02, 3.51, 4.86},  /* total muscle fatigue */
  {15.4, 15.2, 9.74},  /* distance travelled, m */
  {0.13, 0.23, 0.50},  /* fatigue / distance, as printed (rounded) */
};
/* The thesis's fatigue / distance from its own fatigue and distance (Table
 * 7.2), unrounded: ratios taken of the printed 0.13 : 0.23 : 0.50 would carry
 * their rounding (1 : 1.77 : 3.85 against 1 : 1.76 : 3.80). */
static double thesis_phi(int k)
{
  return T72[0][k] / T72[1][k];
}
/* Stance fraction of the thesis's walkers (Section 7.3.2: "approximately 70 %"
   for the flexible ankle "rather than the 60 % expected in normal walking";
   the SACH walker's is not stated). */
static const double T72_STANCE[3] = {0.60, 0.70, NAN};
/* Section 7.3.2: "for the flexible ankle model, heel contact occurs about 75%
   into the gait cycle" (of the pattern's); not stated for the others */
static const double T72_HEEL[3] = {NAN, 75.0, NAN};

/* Which thesis column a walker is: 0 normal, 1 flexible ankle, 2 SACH, -1. */
static int thesis_col(const study_walker *w)
{
  if (strstr(w->name, "flex"))
    return 1;
  if (strstr(w->name, "sach") || strstr(w->name, "solid"))
    return 2;
  if (strstr(w->name, "normal"))
    return 0;
  return w->ankle_kind == 1 ? 1 : w->ankle_kind == 2 ? 2 : 0;
}

static const char *display_name(const study_walker *w)
{
  switch (thesis_col(w)) {
  case 1: return "Flexible ankle";
  case 2: return "Solid ankle (SACH)";
  default: return "Normal";
  }
}

static void fmt_num(char *buf, size_t n, double v, int prec)
{
  if (isfinite(v))
    snprintf(buf, n, "%.*f", prec, v);
  else
    snprintf(buf, n, "N/A");
}

/* ---- Winter's reference curves -------------------------------------------- */
typedef struct winter {
  int n;
  double pct[128], v[8][128]; /* v: per requested column */
  double frame[128];          /* the frame column, when the file has one (else NaN) */
} winter;

/* Read columns cols[] (names) of the CSV at path, for its rows with
 * 0 <= pct_stride <= 100: 0, or -1 with what is wrong in err (errlen > 0;
 * a cell of pct_stride or of cols[] in any row that is not a number of
 * magnitude <= 1e6: the file, line and column). */
static int winter_read(const char *path, const char *const *cols, int ncol, winter *w,
                       char *err, size_t errlen)
{
  memset(w, 0, sizeof *w);
  size_t len;
  char *buf = gu_read_file(path, &len);
  if (!buf) {
    snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno));
    return -1;
  }
  int idx[8], ipct = -1, iframe = -1, header = 1;
  for (int c = 0; c < ncol; c++)
    idx[c] = -1;
  int lineno = 0, bad = 0;
  for (char *line = buf, *next; line && *line && !bad; line = next) {
    lineno++;
    next = strchr(line, '\n');
    if (next)
      *next++ = '\0';
    line[strcspn(line, "\r")] = '\0';
    if (line[0] == '#' || line[0] == '\0')
      continue;
    char *cell[64];
    int nc = 0;
    for (char *c = line; nc < 64;) {
      cell[nc++] = c;
      char *e = strchr(c, ',');
      if (!e)
        break;
      *e = '\0';
      c = e + 1;
    }
    if (header) {
      for (int k = 0; k < nc; k++) {
        if (!strcmp(cell[k], "pct_stride"))
          ipct = k;
        if (!strcmp(cell[k], "frame"))
          iframe = k;
        for (int c = 0; c < ncol; c++)
          if (!strcmp(cell[k], cols[c]))
            idx[c] = k;
      }
      header = 0;
      if (ipct < 0)
        break;
      continue;
    }
    /* every cell read is a number: file, line and column otherwise */
    double pct = NAN;
    for (int c = -1; c < ncol && !bad; c++) {
      const int k = c < 0 ? ipct : idx[c];
      const char *name = c < 0 ? "pct_stride" : cols[c];
      if (k < 0)
        continue; /* a column missing from the header: said below */
      char *end = NULL;
      const double v = k < nc ? strtod(cell[k], &end) : NAN;
      if (k >= nc || end == cell[k] || *end || !isfinite(v) || fabs(v) > 1e6) {
        snprintf(err, errlen, "%s:%d: column '%s': '%s' is not a number in range", path,
                 lineno, name, k < nc ? cell[k] : "(missing)");
        bad = 1;
      } else if (c < 0)
        pct = v;
      else if (pct >= 0 && pct <= 100.0 + 1e-9 && w->n < 128)
        w->v[c][w->n] = v;
    }
    if (!bad && pct >= 0 && pct <= 100.0 + 1e-9 && w->n < 128) {
      char *end = NULL;
      const double fr = iframe >= 0 && iframe < nc ? strtod(cell[iframe], &end) : NAN;
      w->frame[w->n] = end && end != cell[iframe] && !*end ? fr : NAN;
      w->pct[w->n++] = pct;
    }
  }
  if (bad) {
    free(buf);
    return -1;
  }
  free(buf);
  if (ipct < 0) {
    snprintf(err, errlen, "%s: no column 'pct_stride' in its header", path);
    return -1;
  }
  for (int c = 0; c < ncol; c++)
    if (idx[c] < 0) {
      snprintf(err, errlen, "%s: no column '%s' in its header", path, cols[c]);
      return -1;
    }
  if (w->n == 0) {
    snprintf(err, errlen, "%s: no rows with pct_stride in [0, 100]", path);
    return -1;
  }
  /* pct_stride from the frames when the file has them: the moments file
     rounds it to whole percent (frame 31 is 4.35 %, written 4) */
  double f0 = NAN, f100 = NAN;
  for (int i = 0; i < w->n; i++) {
    if (w->pct[i] == 0.0)
      f0 = w->frame[i];
    if (w->pct[i] == 100.0)
      f100 = w->frame[i];
  }
  if (isfinite(f0) && isfinite(f100) && f100 > f0)
    for (int i = 0; i < w->n; i++)
      if (isfinite(w->frame[i]))
        w->pct[i] = 100.0 * (w->frame[i] - f0) / (f100 - f0);
  return 0;
}

/* The reference data the figures draw: Winter's joint angles and ground
 * reaction forces, and his joint moments. */
static const char *const WINTER_A = "winter2009_appendixA_joint_angles_grf.csv";
static const char *const WINTER_M = "winter2009_appendixA_joint_moments_every3rd.csv";
static const char *const winter_acol[5] = {"hip_deg", "knee_deg", "ankle_deg", "grf_x_N",
                                           "grf_y_N"};
static const char *const winter_mcol[3] = {"M_hip_extensor_Nm", "M_knee_extensor_Nm",
                                           "M_ankle_plantarflexor_Nm"};

int study_data_check(const char *data_dir, char *err, size_t errlen)
{
  winter *w = malloc(sizeof *w);
  char path[1100];
  if (!w) {
    snprintf(err, errlen, "out of memory");
    return -1;
  }
  snprintf(path, sizeof path, "%s/%s", data_dir ? data_dir : "data", WINTER_A);
  int rc = winter_read(path, winter_acol, 5, w, err, errlen);
  if (rc == 0) {
    snprintf(path, sizeof path, "%s/%s", data_dir ? data_dir : "data", WINTER_M);
    rc = winter_read(path, winter_mcol, 3, w, err, errlen);
  }
  free(w);
  return rc;
}

#define STUDY_MAXOUT 256 /* output files of one study (about 5 per walker and 15 more) */

/* ---- Cycle bounds of a walker --------------------------------------------- */
static int bounds_skip(const study_walker *w, const study_opts *o, int side, double skip,
                       double *b)
{
  if (o->cycle_def == CYCLE_EVENTS)
    return cycle_bounds_events(w->nhs[side], w->hs[side], skip, b, CYCLE_MAXSTRIDE);
  return cycle_bounds_pattern(w->n, w->t, w->t_ofs, w->period, side ? -w->left_phase : 0.0,
                              skip, b, CYCLE_MAXSTRIDE);
}

/* The transient actually left out: t_skip, or 0 when a walker that fell early
 * has no complete stride after t_skip (then its averages start at t = 0 and
 * every figure and table says so). */
static double skip_of(const study_walker *w, const study_opts *o)
{
  double b[CYCLE_MAXSTRIDE];
  return bounds_skip(w, o, 0, w->t_skip, b) >= 2 ? w->t_skip : 0.0;
}

static int bounds_of(const study_walker *w, const study_opts *o, int side, double *b)
{
  return bounds_skip(w, o, side, skip_of(w, o), b);
}

/* Mean/SD band arrays kept alive while a figure is drawn. */
typedef struct band {
  cycle_stat st;
  double lo[CYCLE_NPT], hi[CYCLE_NPT];
} band;

static void band_make(band *b, const study_walker *w, const double *y, const double *bd, int nb,
                      double scale)
{
  cycle_average(w->n, w->t, y, nb, bd, &b->st);
  for (int j = 0; j < CYCLE_NPT; j++) {
    b->st.mean[j] *= scale;
    b->st.sd[j] *= fabs(scale);
    b->lo[j] = b->st.mean[j] - b->st.sd[j];
    b->hi[j] = b->st.mean[j] + b->st.sd[j];
  }
}

static void add_band(plot_panel *p, const band *b, int color, const char *label)
{
  if (p->ncurve >= PLOT_MAXCURVE || b->st.nstride == 0)
    return;
  plot_curve *c = &p->c[p->ncurve++];
  c->n = CYCLE_NPT;
  c->x = b->st.pct;
  c->y = b->st.mean;
  c->lo = b->lo;
  c->hi = b->hi;
  c->color = color;
  c->style = PLOT_SOLID;
  c->label = label;
}

static void add_ref(plot_panel *p, int n, const double *x, const double *y, int markers,
                    const char *label)
{
  if (p->ncurve >= PLOT_MAXCURVE || n <= 0)
    return;
  plot_curve *c = &p->c[p->ncurve++];
  c->n = n;
  c->x = x;
  c->y = y;
  c->style = markers ? PLOT_MARKERS : PLOT_REFERENCE;
  c->label = label;
}

/* ---- Output context ------------------------------------------------------- */
typedef struct outctx {
  const char *dir;
  const study_opts *o;
  const char *data_dir;
  FILE *log;
  int nfail;
  char err[1024];
  char notes[3][sizeof ((study_table *)0)->notes]; /* Tables 7.1, 7.2, energy: for the report */
  char written[STUDY_MAXOUT][96]; /* the files this run wrote (the report shows only these) */
  int nwritten;
} outctx;

static void path_of(char *buf, size_t n, const outctx *c, const char *name)
{
  snprintf(buf, n, "%s/%s", c->dir, name);
}

/* One output's result ("a.csv" or "a.csv, a.txt").  A written file joins the
 * run's set; a failed one's namesake from an earlier run is removed, so that
 * no older file stands in the directory as this run's. */
static void logf_(outctx *c, const char *what, const char *file, int ok)
{
  if (!ok)
    c->nfail++;
  if (c->log)
    fprintf(c->log, "  %-7s %s%s%s\n", ok ? "wrote" : "FAILED", file, ok ? "" : ": ",
            ok ? "" : c->err);
  for (const char *f = file; *f;) {
    const char *e = strchr(f, ',');
    const size_t n = e ? (size_t)(e - f) : strlen(f);
    char name[96], path[1200];
    snprintf(name, sizeof name, "%.*s", (int)(n < sizeof name ? n : sizeof name - 1), f);
    if (ok && c->nwritten < STUDY_MAXOUT)
      snprintf(c->written[c->nwritten++], sizeof c->written[0], "%s", name);
    if (!ok) {
      path_of(path, sizeof path, c, name);
      gu_remove_regular(path);
    }
    f += n;
    while (*f == ',' || *f == ' ')
      f++;
  }
  (void)what;
}

/* An output that could not even be started for want of memory: FAILED, as
 * any other (never left out of the count). */
static void log_oom(outctx *c, const char *file)
{
  snprintf(c->err, sizeof c->err, "out of memory");
  logf_(c, "output", file, 0);
}

static int was_written(const outctx *c, const char *name)
{
  for (int i = 0; i < c->nwritten; i++)
    if (!strcmp(c->written[i], name))
      return 1;
  return 0;
}

/* The walkers shown in a figure set: normal (0) or prosthetic (1). */
static int pick(study_walker *const *w, int nw, int prosthetic, study_walker **out)
{
  int k = 0;
  for (int i = 0; i < nw; i++)
    if ((thesis_col(w[i]) != 0) == prosthetic)
      out[k++] = w[i];
  return k;
}

static void gait_subtitle(char *buf, size_t n, study_walker **ws, int k, const study_opts *o,
                          int nstride)
{
  char gl[128] = "";
  for (int i = 0; i < k; i++) {
    const size_t l = strlen(gl);
    snprintf(gl + l, sizeof gl - l, "%s%s: %s", i ? "; " : "", display_name(ws[i]), ws[i]->gait);
  }
  char sk[160] = "";
  for (int i = 0; i < k; i++)
    if (skip_of(ws[i], o) < ws[i]->t_skip) {
      const size_t l = strlen(sk);
      snprintf(sk + l, sizeof sk - l, "; %s fell at %.2f s: its strides from t = 0",
               display_name(ws[i]), ws[i]->t[ws[i]->n - 1]);
    }
  snprintf(buf, n, "%s | up to %d strides after %.1f s%s | t = 0 at %s right heel contact", gl,
           nstride, o->t_skip, sk,
           o->cycle_def == CYCLE_PATTERN ? "expected (pattern)" : "simulated");
}

/* Fig. 7.3 / 7.7 (kinematics), 7.4 / 7.8 (GRF), 7.5 / 7.9 (torques). */
static void fig_joint(outctx *c, study_walker **ws, int k, int kind, const char *file,
                      const char *title)
{
  static const char *const jt[3] = {"Hip", "Knee", "Ankle"};
  plot_figure *fig = calloc(1, sizeof *fig);
  band *b = calloc((size_t)k * 3, sizeof *b);
  winter wa, wm;
  char p1[1024], p2[1024], e1[1200] = "", e2[1200] = "";
  snprintf(p1, sizeof p1, "%s/%s", c->data_dir, WINTER_A);
  snprintf(p2, sizeof p2, "%s/%s", c->data_dir, WINTER_M);
  const int have_a = winter_read(p1, winter_acol, 5, &wa, e1, sizeof e1) == 0;
  const int have_m = winter_read(p2, winter_mcol, 3, &wm, e2, sizeof e2) == 0;
  /* gait study checks the data first (study_data_check); a library caller
     that did not is told what the figure is drawn without */
  if (c->log && (kind == 2 ? !have_m : !have_a))
    fprintf(c->log, "  note    %s drawn without Winter's data: %s\n", file,
            kind == 2 ? e2 : e1);
  if (!fig || !b) {
    free(fig);
    free(b);
    log_oom(c, file);
    return;
  }
  double bd[CYCLE_MAXSTRIDE];
  int nstr = 0;
  const int npan = kind == 1 ? 2 : 3;
  fig->nrow = 1;
  fig->ncol = npan;
  fig->npanel = npan;
  fig->width = 1500;
  fig->height = 560;
  fig->title = title;
  for (int j = 0; j < npan; j++) {
    plot_panel *p = &fig->p[j];
    p->fix_x = 1;
    p->xmin = 0;
    p->xmax = 100;
    p->xlabel = "% gait cycle";
    p->legend = j == npan - 1;
    if (kind == 0) {
      p->title = jt[j];
      p->ylabel = j == 0 ? "hip flexion, deg" : j == 1 ? "knee flexion, deg" : "ankle dorsiflexion, deg";
    } else if (kind == 1) {
      p->title = j ? "Vertical ground reaction (right foot)" : "Horizontal ground reaction (right foot)";
      p->ylabel = j ? "vertical force, body weights" : "forward force, body weights";
    } else {
      p->title = jt[j];
      p->ylabel = j == 0 ? "hip extensor torque, N m/kg" : j == 1 ? "knee extensor torque, N m/kg"
                                                              : "ankle plantarflexor torque, N m/kg";
    }
    for (int i = 0; i < k; i++) {
      const study_walker *w = ws[i];
      const int nb = bounds_of(w, c->o, 0, bd);
      const double *y;
      double scale;
      if (kind == 0) {
        y = w->ang[0][j];
        scale = 1.0;
      } else if (kind == 1) {
        y = w->grf[0][j];
        scale = 1.0 / w->body_weight;
      } else {
        y = w->trq[0][j];
        scale = 1.0 / w->mass;
      }
      band_make(&b[i * 3 + j], w, y, bd, nb, scale);
      if (b[i * 3 + j].st.nstride > nstr)
        nstr = b[i * 3 + j].st.nstride;
      add_band(p, &b[i * 3 + j], thesis_col(w), display_name(w));
    }
  }
  /* Winter's data, in the same units */
  double wgrf[2][128], wmom[3][128];
  for (int i = 0; have_a && i < wa.n; i++)
    for (int a = 0; a < 2; a++)
      wgrf[a][i] = wa.v[3 + a][i] / (WINTER_MASS * G_);
  for (int i = 0; have_m && i < wm.n; i++)
    for (int j = 0; j < 3; j++)
      wmom[j][i] = wm.v[j][i] / WINTER_MASS;
  for (int j = 0; j < npan; j++) {
    plot_panel *p = &fig->p[j];
    if (kind == 0 && have_a)
      add_ref(p, wa.n, wa.pct, wa.v[j], 0, "Winter (2009), normal gait");
    else if (kind == 1 && have_a)
      add_ref(p, wa.n, wa.pct, wgrf[j], 0, "Winter (2009), normal gait");
    else if (kind == 2 && have_m)
      add_ref(p, wm.n, wm.pct, wmom[j], 1, "Winter (2009), every 3rd frame");
  }
  char sub[512], path[1100];
  gait_subtitle(sub, sizeof sub, ws, k, c->o, nstr);
  fig->subtitle = sub;
  path_of(path, sizeof path, c, file);
  if (nstr == 0) {
    snprintf(c->err, sizeof c->err, "no complete stride after %.1f s", c->o->t_skip);
    logf_(c, title, file, 0);
  } else
    logf_(c, title, file, plot_figure_png(fig, path, c->err, sizeof c->err) == 0);
  free(fig);
  free(b);
}

/* Fig. 7.6 / 7.10: muscle forces of the right leg. */
static void fig_muscles(outctx *c, study_walker **ws, int k, const char *file, const char *title)
{
  plot_figure *fig = calloc(1, sizeof *fig);
  band *b = calloc((size_t)k * STUDY_MAXMUS, sizeof *b);
  if (!fig || !b) {
    free(fig);
    free(b);
    log_oom(c, file);
    return;
  }
  /* union of groups, in the first walker's order */
  char names[STUDY_MAXMUS][GM_NAME_MAX];
  int ng = 0;
  for (int i = 0; i < k; i++)
    for (int g = 0; g < ws[i]->nmus; g++) {
      int found = 0;
      for (int h = 0; h < ng; h++)
        found |= !strcmp(names[h], ws[i]->mus[g]);
      if (!found && ng < PLOT_MAXPANEL)
        snprintf(names[ng++], GM_NAME_MAX, "%s", ws[i]->mus[g]);
    }
  fig->npanel = ng;
  fig->ncol = 3;
  fig->nrow = (ng + 2) / 3;
  fig->width = 1500;
  fig->height = 340 * fig->nrow + 100;
  fig->title = title;
  double bd[CYCLE_MAXSTRIDE];
  int nstr = 0;
  char ptitle[PLOT_MAXPANEL][96];
  for (int g = 0; g < ng; g++) {
    plot_panel *p = &fig->p[g];
    int num = 0;
    for (size_t r = 0; r < sizeof T71 / sizeof T71[0]; r++)
      if (!strcmp(T71[r].group, names[g]))
        num = (int)r + 1;
    if (num)
      snprintf(ptitle[g], sizeof ptitle[g], "%d: %s", num, T71[num - 1].label);
    else
      snprintf(ptitle[g], sizeof ptitle[g], "%s", names[g]);
    p->title = ptitle[g];
    p->xlabel = "% gait cycle";
    p->ylabel = "force, N";
    p->fix_x = 1;
    p->xmax = 100;
    p->legend = g == fig->ncol - 1 || (ng < fig->ncol && g == ng - 1);
    for (int i = 0; i < k; i++) {
      const study_walker *w = ws[i];
      for (int m = 0; m < w->nmus; m++)
        if (!strcmp(w->mus[m], names[g])) {
          const int nb = bounds_of(w, c->o, 0, bd);
          band_make(&b[i * STUDY_MAXMUS + m], w, w->force[0][m], bd, nb, 1.0);
          if (b[i * STUDY_MAXMUS + m].st.nstride > nstr)
            nstr = b[i * STUDY_MAXMUS + m].st.nstride;
          add_band(p, &b[i * STUDY_MAXMUS + m], thesis_col(w), display_name(w));
        }
    }
  }
  char sub[512], path[1100];
  gait_subtitle(sub, sizeof sub, ws, k, c->o, nstr);
  fig->subtitle = sub;
  path_of(path, sizeof path, c, file);
  if (nstr == 0 || ng == 0) {
    snprintf(c->err, sizeof c->err, ng ? "no complete stride" : "no muscles");
    logf_(c, title, file, 0);
  } else
    logf_(c, title, file, plot_figure_png(fig, path, c->err, sizeof c->err) == 0);
  free(fig);
  free(b);
}

/* Frame index nearest to time t. */
static int frame_at(const study_walker *w, double t)
{
  int k = 0;
  while (k + 1 < w->n && w->t[k + 1] <= t + 1e-9)
    k++;
  return k;
}

/* Fig. 7.2: snapshots. */
static void fig_sticks(outctx *c, const study_walker *w, const char *file)
{
  const int nf = c->o->nsnap;
  double *seg = calloc((size_t)nf * w->nseg * 4, sizeof *seg);
  double *xref = calloc((size_t)nf, sizeof *xref), *tl = calloc((size_t)nf, sizeof *tl);
  if (!seg || !xref || !tl) {
    free(seg), free(xref), free(tl);
    log_oom(c, file);
    return;
  }
  double t0 = w->t_skip;
  if (t0 + (nf - 1) * c->o->snap_dt > w->t[w->n - 1])
    t0 = fmax(0.0, w->t[w->n - 1] - (nf - 1) * c->o->snap_dt);
  for (int f = 0; f < nf; f++) {
    const int k = frame_at(w, t0 + f * c->o->snap_dt);
    memcpy(seg + (size_t)f * w->nseg * 4, w->seg + (size_t)k * w->nseg * 4,
           sizeof(double) * w->nseg * 4);
    xref[f] = w->root[0][k];
    tl[f] = w->t[k];
  }
  char title[160], sub[200], path[1100];
  snprintf(title, sizeof title, "Fig. 7.2: walking motion, %s model (%s)", display_name(w),
           w->gait);
  snprintf(sub, sizeof sub, "%d snapshots at %.1f s intervals from t = %.1f s", nf,
           c->o->snap_dt, t0);
  path_of(path, sizeof path, c, file);
  logf_(c, title, file,
        plot_sticks_png(path, title, sub, nf, w->nseg, seg, w->seg_side, xref, tl, 0.75, 1800,
                        0, c->err, sizeof c->err) == 0);
  free(seg), free(xref), free(tl);
}

/* Fatigue-reduction history of an optimisation. */
static void fig_history(outctx *c, const study_walker *w, const char *file)
{
  const study_opt_out *op = w->opt;
  plot_figure *fig = calloc(1, sizeof *fig);
  double *x = calloc((size_t)op->nhist + 1, sizeof *x), *y = calloc((size_t)op->nhist + 1, sizeof *y),
         *bx = calloc(2 * (size_t)op->nhist + 2, sizeof *bx),
         *best = calloc(2 * (size_t)op->nhist + 2, sizeof *best);
  if (!fig || !x || !y || !bx || !best) {
    free(fig), free(x), free(y), free(bx), free(best);
    log_oom(c, file);
    return;
  }
  /* The values a pattern search compares are penalised by 10000 per second
     fallen and 100 per verdict check missed: drawn on one axis with them, the
     walking gaits' fatigue per metre is a flat line at 0.  So the points above
     twice the start's value are counted, not drawn. */
  const double cap = isfinite(op->obj0) && op->obj0 > 0 ? 2.0 * op->obj0 : INFINITY;
  double bsf = INFINITY;
  int n = 0, nb = 0, above = 0;
  for (int i = 0; i < op->nhist; i++) {
    const double f = op->hist_obj[i];
    if (isfinite(f) && f <= cap) {
      x[n] = (double)op->hist_eval[i];
      y[n++] = f;
    } else
      above++;
    if (isfinite(f) && f < bsf) { /* a step down at the evaluation that found it */
      if (nb > 0) {
        bx[nb] = (double)op->hist_eval[i];
        best[nb] = best[nb - 1];
        nb++;
      }
      bsf = f;
      bx[nb] = (double)op->hist_eval[i];
      best[nb++] = bsf;
    }
  }
  if (nb > 0) { /* the best so far runs on to the last evaluation */
    bx[nb] = (double)(op->nhist - 1);
    best[nb] = best[nb - 1];
    nb++;
  }
  char title[160], subtitle[200], ptitle[200];
  snprintf(title, sizeof title, "Fatigue reduction by pattern search: %s model", display_name(w));
  snprintf(subtitle, sizeof subtitle, "%d evaluations; f %.4g at the start, %.4g at the answer%s",
           op->nhist, op->obj0, op->obj1, op->converged ? " (converged)" : "");
  /* short enough for the panel (those not drawn are nearly all penalised falls
     and verdict failures: the report's caption says so) */
  snprintf(ptitle, sizeof ptitle, "objective per evaluation (%d of %d not drawn: above twice "
           "the start's f)", above, op->nhist);
  fig->title = title;
  fig->subtitle = subtitle;
  fig->nrow = fig->ncol = fig->npanel = 1;
  fig->width = 1100;
  fig->height = 650;
  plot_panel *p = &fig->p[0];
  p->title = ptitle;
  p->xlabel = "evaluation";
  p->ylabel = "f = fatigue / distance (+ penalties), MPa s / m";
  p->legend = 1;
  p->ncurve = 2;
  p->c[0] = (plot_curve){n, x, y, NULL, NULL, 0, PLOT_MARKERS, "evaluated point"};
  p->c[1] = (plot_curve){nb, bx, best, NULL, NULL, 1, PLOT_SOLID, "best so far"};
  char path[1100];
  path_of(path, sizeof path, c, file);
  logf_(c, title, file, plot_figure_png(fig, path, c->err, sizeof c->err) == 0);
  free(fig), free(x), free(y), free(bx), free(best);
}

/* ---- Tables ---------------------------------------------------------------- */
static const study_walker *normal_of(study_walker *const *w, int nw)
{
  for (int i = 0; i < nw; i++)
    if (thesis_col(w[i]) == 0)
      return w[i];
  return nw ? w[0] : NULL;
}

/* The header row of Tables 7.1 and 7.2: `first`, then per walker "ours
   <gait>" and "thesis optimised" under the walker's name. */
static void walker_header(study_table *t, const char *first, study_walker *const *w, int nw)
{
  const char *hdr[STAB_MAXCOL] = {first};
  char hb[STAB_MAXCOL][STAB_CELL];
  for (int i = 0; i < nw && 2 + 2 * i < STAB_MAXCOL; i++) {
    snprintf(hb[2 * i], STAB_CELL, "ours %s", w[i]->gait);
    snprintf(hb[2 * i + 1], STAB_CELL, "thesis optimised");
    hdr[1 + 2 * i] = hb[2 * i];
    hdr[2 + 2 * i] = hb[2 * i + 1];
    stab_group(t, 1 + 2 * i, display_name(w[i]));
    stab_group(t, 2 + 2 * i, display_name(w[i]));
  }
  stab_row(t, hdr);
}

static void table71(outctx *c, study_walker *const *w, int nw)
{
  study_table *t = calloc(1, sizeof *t);
  if (!t) {
    log_oom(c, "table7_1.csv, table7_1.txt");
    return;
  }
  const study_walker *ref = normal_of(w, nw);
  const double norm = ref && ref->fatigue_total > 0 ? 100.0 / ref->fatigue_total : NAN;
  stab_init(t, "Table 7.1: muscle fatigue distribution (normalised: normal model's total = 100)",
            1 + 2 * nw);
  walker_header(t, "muscle", w, nw);
  for (size_t r = 0; r <= sizeof T71 / sizeof T71[0]; r++) {
    const int total = r == sizeof T71 / sizeof T71[0];
    const int row = stab_row(t, NULL);
    stab_set(t, row, 0, "%s", total ? "Total muscle fatigue" : T71[r].label);
    for (int i = 0; i < nw; i++) {
      double v = NAN;
      if (total)
        v = w[i]->fatigue_total * norm;
      else
        for (int g = 0; g < w[i]->nmus; g++)
          if (!strcmp(w[i]->mus[g], T71[r].group))
            v = w[i]->fatigue_group[g] * norm;
      const int tc = thesis_col(w[i]);
      char a[32], b[32];
      fmt_num(a, sizeof a, v, 2);
      fmt_num(b, sizeof b, total ? T71_TOTAL[tc] : T71[r].v[tc], 2);
      stab_set(t, row, 1 + 2 * i, "%s", a);
      stab_set(t, row, 2 + 2 * i, "%s", b);
    }
  }
  /* groups of ours that the thesis does not list */
  for (int i = 0; i < nw; i++)
    for (int g = 0; g < w[i]->nmus; g++) {
      int known = 0;
      for (size_t r = 0; r < sizeof T71 / sizeof T71[0]; r++)
        known |= !strcmp(w[i]->mus[g], T71[r].group);
      if (!known) {
        char line[160];
        snprintf(line, sizeof line, "note: %s muscle %s is not in the thesis's table",
                 display_name(w[i]), w[i]->mus[g]);
        stab_note(t, line);
      }
    }
  char line[512];
  snprintf(line, sizeof line,
           "Ours: fatigue (Eq. 5.10, sum over both legs) split per muscle by its share "
           "sigma_i^3 / rate^2 of the instantaneous rate (shares sum to the total), "
           "normalised by the %s model's total (%.4g MPa s).",
           ref ? display_name(ref) : "first", ref ? ref->fatigue_total : NAN);
  stab_note(t, line);
  stab_note(t, "Thesis: published values of thesis Table 7.1 (optimised gaits), a reference, "
               "not computed here.");
  for (int i = 0; i < nw; i++)
    if (!w[i]->optimised) {
      stab_note(t, "Our columns labelled 'initial gait' are NOT optimised (the shipped "
                   "trajectories); the thesis's columns are optimised gaits.");
      break;
    }
  char base[1100];
  path_of(base, sizeof base, c, "table7_1");
  memcpy(c->notes[0], t->notes, sizeof c->notes[0]);
  const int ok = stab_write(t, base, c->err, sizeof c->err) == 0;
  logf_(c, "Table 7.1", "table7_1.csv, table7_1.txt", ok);
  free(t);
}

/* The right foot's contact timing against the pattern clock (thesis 7.1.1),
   over the steady window: a contact is the vertical force above 2 % of body
   weight. */
static void contact_timing(const study_walker *w, const study_opts *o, double *hc, double *to)
{
  cycle_contact_timing(w->n, w->t, w->t_ofs, w->grf[0][1], 0.02 * w->body_weight, w->period,
                       0.0, skip_of(w, o), hc, to);
}

/* Table 7.2's ratios and ordering beside the thesis's, and, when our
   ordering differs or a ratio differs markedly (by more than 25 %) from the
   thesis's, what in our walkers makes it differ (numbers from the runs
   themselves). */
static void ratio_notes(study_table *t, study_walker *const *w, int nw, const double *hc,
                        const double *to)
{
  const study_walker *wn = NULL, *wf = NULL, *ws = NULL;
  int iw[3] = {-1, -1, -1}; /* their indices in w (hc, to) */
  for (int i = 0; i < nw; i++) {
    const int col = thesis_col(w[i]);
    if (col == 0)
      wn = w[i];
    else if (col == 1)
      wf = w[i];
    else if (col == 2)
      ws = w[i];
    if (col >= 0 && col < 3)
      iw[col] = i;
  }
  if (!wn || !wf || !ws || !(wn->distance > 0) || !(wf->distance > 0) || !(ws->distance > 0))
    return;
  const double pn = wn->fatigue_total / wn->distance, pf = wf->fatigue_total / wf->distance,
               ps = ws->fatigue_total / ws->distance;
  char line[2048];
  snprintf(line, sizeof line,
           "Fatigue / distance relative to the normal walker: ours 1 : %.2f : %.2f (%.4f : %.4f : "
           "%.4f); thesis 1 : %.2f : %.2f (its fatigue over its distance; printed rounded as "
           "0.13 : 0.23 : 0.50).",
           pf / pn, ps / pn, pn, pf, ps, thesis_phi(1) / thesis_phi(0),
           thesis_phi(2) / thesis_phi(0));
  stab_note(t, line);
  {
    const double sn = 0.5 * (wn->stance_frac[0] + wn->stance_frac[1]),
                 sf = 0.5 * (wf->stance_frac[0] + wf->stance_frac[1]),
                 ss = 0.5 * (ws->stance_frac[0] + ws->stance_frac[1]);
    const int longer = sf > sn && ss > sn;
    snprintf(line, sizeof line,
             "Stance fraction (heel strike to toe-off over the stride, mean of both feet): ours "
             "normal %.3f, flexible %.3f, SACH %.3f; thesis about 0.60 normal and 0.70 flexible "
             "ankle (Section 7.3.2; SACH not stated). The prosthetic walkers stand longer than "
             "the normal one: %s.",
             sn, sf, ss, longer ? "reproduced" : "not reproduced");
    stab_note(t, line);
    snprintf(line, sizeof line,
             "Right heel contact / toe-off, %% of the pattern cycle (t = 0 at the expected heel "
             "contact): ours normal %.1f / %.1f, flexible %.1f / %.1f, SACH %.1f / %.1f; thesis "
             "(7.3.2): the flexible ankle's heel contact at about 75 %%, \"as the foot hits the "
             "ground before the knee is extended\".",
             hc[iw[0]], to[iw[0]], hc[iw[1]], to[iw[1]], hc[iw[2]], to[iw[2]]);
    stab_note(t, line);
  }
  const int same = pn < pf && pf < ps;
  const char *nm[3] = {"normal", "flexible", "SACH"};
  double v[3] = {pn, pf, ps};
  int o[3] = {0, 1, 2};
  for (int a = 0; a < 3; a++)
    for (int b = a + 1; b < 3; b++)
      if (v[o[b]] < v[o[a]]) {
        const int k = o[a];
        o[a] = o[b];
        o[b] = k;
      }
  snprintf(line, sizeof line, "Ordering: ours %s < %s < %s; thesis normal < flexible < SACH (%s).",
           nm[o[0]], nm[o[1]], nm[o[2]], same ? "reproduced" : "not reproduced");
  stab_note(t, line);
  if (wn->optimised && wf->optimised && ws->optimised) {
    stab_note(t, "Each optimised value is the local minimum its pattern search reached from the "
                 "Table A.2 start; searches along other paths reach other minima, some of "
                 "them with the flexible walker below the normal one, while the lowest "
                 "minimum found for each walker over those searches keeps normal < flexible < "
                 "SACH (docs/study.md, "
                 "\"How robust the ordering is\").");
    const study_opt_out *op[3] = {wn->opt, wf->opt, ws->opt};
    if (op[0] && op[1] && op[2] &&
        (op[0]->restarts_max > 0 || op[1]->restarts_max > 0 || op[2]->restarts_max > 0)) {
      char part[3][128];
      int moveless = 1, budget = 0;
      for (int k = 0; k < 3; k++) {
        snprintf(part[k], sizeof part[k], "%s %ld of %d%s", nm[k], op[k]->restarts,
                 op[k]->restarts_max,
                 op[k]->converged ? "" : " (stopped by its evaluation budget)");
        /* fewer restarts than allowed, converged: the last cycle moved nowhere */
        moveless &= op[k]->converged && op[k]->restarts < op[k]->restarts_max;
        budget |= !op[k]->converged;
      }
      snprintf(line, sizeof line,
               "Restarts (--restarts): after its descent each search polled again from delta "
               "0.25 at its answer, until a cycle moved nowhere; restarts used: %s, %s, %s. %s",
               part[0], part[1], part[2],
               moveless ? "Every search ended by a cycle without a move: no coordinate step of "
                          "any size in its ladder improves its answer."
               : budget ? "A search stopped by its budget did not finish its cycles."
                        : "A search that used all its restarts may still improve with more.");
      stab_note(t, line);
    }
  }
  const double rf = (pf / pn) / (thesis_phi(1) / thesis_phi(0)),
               rs = (ps / pn) / (thesis_phi(2) / thesis_phi(0));
  const int marked = fabs(rf - 1.0) > 0.25 || fabs(rs - 1.0) > 0.25;
  if (same && !marked) {
    snprintf(line, sizeof line,
             "Our ratios agree with the thesis's within 25 %% (flexible %.2f of its ratio, SACH "
             "%.2f). We did not tune the model toward the thesis's numbers.",
             rf, rs);
    stab_note(t, line);
    return;
  }
  /* the normal walker's ankle muscles: a prosthetic walker has none */
  double ankle = 0.0;
  for (int g = 0; g < wn->nmus; g++)
    if (!strcmp(wn->mus[g], "gastroc") || !strcmp(wn->mus[g], "soleus") ||
        !strcmp(wn->mus[g], "tibialis_anterior"))
      ankle += wn->fatigue_group[g];
  const double share = wn->fatigue_total > 0 ? ankle / wn->fatigue_total : 0.0;
  const double T = wn->n > 1 ? wn->t[wn->n - 1] - wn->t[0] : 0.0;
  /* the hip flexors (iliacus, rectus femoris): per metre, and their share (%) */
  double hf[3] = {0, 0, 0}, hs[3];
  const study_walker *ww[3] = {wn, wf, ws};
  for (int k = 0; k < 3; k++) {
    for (int g = 0; g < ww[k]->nmus; g++)
      if (!strcmp(ww[k]->mus[g], "iliacus") || !strcmp(ww[k]->mus[g], "rectus_femoris"))
        hf[k] += ww[k]->fatigue_group[g];
    hs[k] = ww[k]->fatigue_total > 0 ? 100.0 * hf[k] / ww[k]->fatigue_total : NAN;
    hf[k] /= ww[k]->distance;
  }
  char what[256];
  if (!same)
    snprintf(what, sizeof what, "the ordering");
  else
    snprintf(what, sizeof what, "the ratios, ours %.2f and %.2f of the thesis's", rf, rs);
  snprintf(line, sizeof line,
           "Why we think ours differs in %s: (1) the hip flexors (iliacus, rectus femoris) carry "
           "%.0f %%, %.0f %% and %.0f %% of it: %.3f, %.3f, %.3f per metre (normal, flexible, "
           "SACH); their work is the "
           "swing hip's torque, which in our controller is a swing-thigh servo in world angles, "
           "not the thesis's pattern-tracking joint PD; (2) a prosthetic walker has no ankle "
           "muscles: the spring (flexible ankle) or the weld (SACH) carries the ankle torque at "
           "no fatigue cost, while the normal walker's gastrocnemius, soleus and tibialis "
           "anterior carry %.0f %% of its fatigue (without them its fatigue per metre would be "
           "%.3f); (3) our controller balances through a trunk servo at the stance hip "
           "(Pratt's decomposition, docs/model-notes.md), where the thesis's time-offset "
           "controller made the prosthetic walkers' hip and knee muscles work harder (thesis "
           "7.3); the three walkers share its values, as the thesis's shared Tables 6.1 and "
           "6.2; (4) mean speeds differ (normal %.2f, flexible %.2f, SACH %.2f m/s; the "
           "thesis: 1.54, 1.52, 0.97 m/s over its 10 s). We did not tune the model toward the "
           "thesis's numbers.",
           what, hs[0], hs[1], hs[2], hf[0], hf[1], hf[2], 100.0 * share,
           (wn->fatigue_total - ankle) / wn->distance,
           T > 0 ? wn->distance / T : 0.0, T > 0 ? wf->distance / T : 0.0,
           T > 0 ? ws->distance / T : 0.0);
  stab_note(t, line);
}

static void table72(outctx *c, study_walker *const *w, int nw)
{
  study_table *t = calloc(1, sizeof *t);
  if (!t) {
    log_oom(c, "table7_2.csv, table7_2.txt");
    return;
  }
  stab_init(t, "Table 7.2: muscle fatigue per unit distance travelled", 1 + 2 * nw);
  walker_header(t, "quantity", w, nw);
  static const char *const q[7] = {"Total muscle fatigue (MPa s)", "Distance travelled (m)",
                                   "Fatigue / distance (MPa s/m)",
                                   "Stance fraction (mean of both feet)*",
                                   "Mean speed = distance / run time (m/s)*",
                                   "Right heel contact (% of the pattern cycle)*",
                                   "Right toe-off (% of the pattern cycle)"};
  double hc[STAB_MAXCOL], to[STAB_MAXCOL]; /* 1 + 2 nw columns fit, so nw < STAB_MAXCOL */
  for (int i = 0; i < nw && i < STAB_MAXCOL; i++)
    contact_timing(w[i], c->o, &hc[i], &to[i]);
  for (int r = 0; r < 7; r++) {
    const int row = stab_row(t, NULL);
    stab_set(t, row, 0, "%s", q[r]);
    for (int i = 0; i < nw; i++) {
      const double T = w[i]->n > 1 ? w[i]->t[w[i]->n - 1] - w[i]->t[0] : 0.0;
      double v = NAN, th = NAN;
      const int tc = thesis_col(w[i]);
      if (r < 3) {
        v = r == 0 ? w[i]->fatigue_total : r == 1 ? w[i]->distance
                                                  : w[i]->fatigue_total / w[i]->distance;
        if (r == 2 && !(w[i]->distance > 0))
          v = NAN;
        th = T72[r][tc];
      } else if (r == 3) {
        v = 0.5 * (w[i]->stance_frac[0] + w[i]->stance_frac[1]);
        th = T72_STANCE[tc];
      } else if (r == 4) {
        v = T > 0 ? w[i]->distance / T : NAN;
        th = T72[1][tc] / 10.0; /* the thesis's runs: about 10 s */
      } else {
        v = r == 5 ? hc[i] : to[i];
        th = r == 5 ? T72_HEEL[tc] : NAN;
      }
      char a[32], b[32];
      /* fatigue / distance to 4 decimals: the optimised normal walker's 0.0745
         has 2 significant figures at 3 */
      fmt_num(a, sizeof a, v, r >= 5 ? 1 : r == 1 || r == 4 ? 2 : r == 2 ? 4 : 3);
      /* the thesis's own digits for its distances (15.4, 9.74 m) */
      fmt_num(b, sizeof b, th, r >= 5 ? 0 : 2);
      if (r == 1 && isfinite(th))
        snprintf(b, sizeof b, "%g", th);
      stab_set(t, row, 1 + 2 * i, "%s", a);
      stab_set(t, row, 2 + 2 * i, "%s", b);
    }
  }
  char line[1024];
  snprintf(line, sizeof line,
           "Ours: whole run (%.1f s simulated), both legs, stress in MPa, p = 3 (fatigue rate "
           "Eq. 5.6, integral Eq. 5.10); distance = trunk COM travel (Eq. 7.1's d_CM).",
           nw ? w[0]->t[w[0]->n - 1] : 0.0);
  stab_note(t, line);
  stab_note(t, "Thesis: fatigue, distance and fatigue / distance are thesis Table 7.2's "
               "published values (optimised gaits, about 10 s); the rows marked * are not in "
               "that table: its speed is our derivation (its distance over 10 s), its stance "
               "fractions are Section 7.3.2's words (about 60 % in normal walking, 70 % for the "
               "flexible ankle; not a result of its normal model), its heel contact the same "
               "section's 75 % for the flexible ankle.");
  ratio_notes(t, w, nw, hc, to);
  for (int i = 0; i < nw; i++) {
    snprintf(line, sizeof line, "%s: %s, simulation %s%s%s; walking verdict: %s; muscles: %s",
             display_name(w[i]), w[i]->gait, w[i]->sim_status, w[i]->sim_message[0] ? " - " : "",
             w[i]->sim_message, w[i]->walks ? "walks" : "does not walk", w[i]->muscle_msg);
    stab_note(t, line);
  }
  char base[1100];
  path_of(base, sizeof base, c, "table7_2");
  memcpy(c->notes[1], t->notes, sizeof c->notes[1]);
  logf_(c, "Table 7.2", "table7_2.csv, table7_2.txt", stab_write(t, base, c->err, sizeof c->err) == 0);
  free(t);
}

/* Chapter 2 measures of one walker over the steady window, per metre. */
enum { EN_COM, EN_NOTR, EN_WITHIN, EN_BETWEEN, EN_JP, EN_JP_ACTIVE, EN_FAT, EN_N };
typedef struct energy_row {
  double skip;        /* s, the transient left out */
  double t0, t1;      /* s, the window: whole strides (the figures' cycles) */
  int nstride;        /* strides in the window; 0: none complete, t0 = skip to the end */
  double dist;        /* m, whole-body COM over the window */
  double v[EN_N];     /* J/m: COM (2.5), no transfer (2.9), within (2.10), between (2.11),
                         joint power (2.16), the same without passive coordinates; fatigue
                         per m (MPa s / m) */
} energy_row;

static const char *const ENERGY_NAME[EN_N] = {
  "COM work (Eq. 2.5)", "Segmental: no transfer (Eq. 2.9)",
  "Segmental: within-segment transfer (Eq. 2.10)",
  "Segmental: whole-body transfer (Eq. 2.11)",
  "Joint-power work (Eq. 2.16)",
  "Joint-power work (Eq. 2.16), driven joints only",
  "Muscle fatigue (Eq. 5.10), this window"};
static const char *const ENERGY_UNIT[EN_N] = {"J/m", "J/m", "J/m", "J/m", "J/m", "J/m",
                                               "MPa s/m"};

static void energy_of(const study_walker *w, energy_row *e)
{
  int k0 = 0, k1 = w->n - 1;
  while (k0 < w->n - 1 && w->t[k0] < e->t0 - 1e-9)
    k0++;
  while (k1 > k0 && w->t[k1] > e->t1 + 1e-9)
    k1--;
  const int ns = k1 - k0 + 1;
  me_segments s = {ns, w->nbody, w->bcom + (size_t)k0 * w->nbody * 2,
                   w->bvcom + (size_t)k0 * w->nbody * 2, w->bomega + (size_t)k0 * w->nbody,
                   w->bmass, w->bizz, G_};
  double M = 0, x0 = 0, x1 = 0;
  for (int b = 0; b < w->nbody; b++) {
    M += w->bmass[b];
    x0 += w->bmass[b] * s.com[b * 2];
    x1 += w->bmass[b] * s.com[((size_t)(ns - 1) * w->nbody + b) * 2];
  }
  e->dist = (x1 - x0) / M;
  const double d = e->dist > 0 ? e->dist : NAN;
  e->v[EN_COM] = me_com_work(&s) / d;
  e->v[EN_NOTR] = me_seg_no_transfer(&s) / d;
  e->v[EN_WITHIN] = me_seg_within(&s) / d;
  e->v[EN_BETWEEN] = me_seg_between(&s) / d;
  const double *tau = w->jtau + (size_t)k0 * w->nj, *qd = w->jqd + (size_t)k0 * w->nj;
  e->v[EN_JP] = me_joint_power_work(ns, w->nj, w->t + k0, tau, qd) / d;
  /* the same sum with the passive coordinates' power left out (a prosthetic
     ankle's spring-damper stores and returns energy no muscle supplies) */
  int npass = 0;
  for (int j = 0; j < w->nj; j++)
    npass += w->jpassive[j];
  double *act = npass ? malloc(sizeof(double) * (size_t)ns * (size_t)w->nj) : NULL;
  if (act) {
    for (int k = 0; k < ns; k++)
      for (int j = 0; j < w->nj; j++)
        act[(size_t)k * w->nj + j] = w->jpassive[j] ? 0.0 : tau[(size_t)k * w->nj + j];
    e->v[EN_JP_ACTIVE] = me_joint_power_work(ns, w->nj, w->t + k0, act, qd) / d;
    free(act);
  } else {
    e->v[EN_JP_ACTIVE] = npass ? NAN : e->v[EN_JP];
  }
  /* each leg's trapezoid over its solved samples: an unsolved one (rate NaN)
     is bridged from the solved sample before it to the one after, as the
     fatigue totals of Tables 7.1 and 7.2 do (ms_fatigue_add) */
  const double fat = ms_trapz(ns, w->t + k0, w->frate[0] + k0) +
                     ms_trapz(ns, w->t + k0, w->frate[1] + k0);
  e->v[EN_FAT] = fat / d;
}

static void table_energy(outctx *c, study_walker *const *w, int nw)
{
  study_table *t = calloc(1, sizeof *t);
  energy_row *e = calloc((size_t)nw + 1, sizeof *e);
  if (!t || !e) {
    free(t), free(e);
    log_oom(c, "table_energy.csv, table_energy.txt");
    return;
  }
  for (int i = 0; i < nw; i++) {
    /* whole strides of the right leg, the cycles the figures average over:
       the energy sums assume a cyclic interval */
    double b[CYCLE_MAXSTRIDE];
    const int nb = bounds_of(w[i], c->o, 0, b);
    e[i].skip = skip_of(w[i], c->o);
    e[i].nstride = nb >= 2 ? nb - 1 : 0;
    e[i].t0 = nb >= 2 ? b[0] : e[i].skip;
    e[i].t1 = nb >= 2 ? b[nb - 1] : w[i]->t[w[i]->n - 1];
    energy_of(w[i], &e[i]);
  }
  stab_init(t, "Chapter 2 measures: mechanical energy estimates and fatigue per metre walked",
            3 + nw);
  const char *hdr[STAB_MAXCOL] = {"measure", "unit"};
  char hb[STAB_MAXCOL][STAB_CELL];
  for (int i = 0; i < nw; i++) {
    snprintf(hb[i], STAB_CELL, "%s (%s)", display_name(w[i]), w[i]->gait);
    hdr[2 + i] = hb[i];
  }
  hdr[2 + nw] = "ranks prosthetic walkers costlier";
  stab_row(t, hdr);
  const study_walker *ref = normal_of(w, nw);
  int iref = -1;
  for (int i = 0; i < nw; i++)
    if (w[i] == ref && thesis_col(w[i]) == 0)
      iref = i;
  /* the window's rows: its times, strides and distance per walker */
  static const char *const info[3][2] = {
    {"window (whole strides of the right leg)", "s"}, {"strides in window", "-"},
    {"distance in window", "m"}};
  for (int k = 0; k < 3; k++) {
    const int row = stab_row(t, NULL);
    stab_set(t, row, 0, "%s", info[k][0]);
    stab_set(t, row, 1, "%s", info[k][1]);
    for (int i = 0; i < nw; i++) {
      if (k == 0)
        stab_set(t, row, 2 + i, "%.2f-%.2f", e[i].t0, e[i].t1);
      else if (k == 1)
        stab_set(t, row, 2 + i, "%d", e[i].nstride);
      else
        stab_set(t, row, 2 + i, "%.3f", e[i].dist);
    }
    stab_set(t, row, 2 + nw, "-");
  }
  for (int m = 0; m < EN_N; m++) {
    const int row = stab_row(t, NULL);
    stab_set(t, row, 0, "%s", ENERGY_NAME[m]);
    stab_set(t, row, 1, "%s", ENERGY_UNIT[m]);
    int nprost = 0, ncostlier = 0;
    for (int i = 0; i < nw; i++) {
      char a[32];
      fmt_num(a, sizeof a, e[i].v[m], m == EN_FAT ? 4 : 2);
      stab_set(t, row, 2 + i, "%s", a);
      if (iref >= 0 && i != iref) {
        nprost++;
        ncostlier += e[i].v[m] > e[iref].v[m];
      }
    }
    if (iref < 0 || nprost == 0)
      stab_set(t, row, 2 + nw, "n/a (needs the normal and a prosthetic walker)");
    else
      stab_set(t, row, 2 + nw, "%s (%d of %d)",
               ncostlier == nprost ? "yes" : ncostlier ? "partly" : "no", ncostlier, nprost);
  }
  char line[512];
  snprintf(line, sizeof line,
           "Window: the right leg's whole strides after t = %.1f s (steady state), the cycles "
           "the figures average over; every estimate divided by the whole-body COM travel in "
           "the window (so the fatigue row differs from Table 7.2's, which is the whole run "
           "over the trunk COM's travel).",
           c->o->t_skip);
  stab_note(t, line);
  for (int i = 0; i < nw; i++)
    if (e[i].skip < w[i]->t_skip) {
      snprintf(line, sizeof line,
               "%s fell at %.2f s, before a complete stride after %.1f s: its window starts at "
               "t = 0 (transient included).",
               display_name(w[i]), w[i]->t[w[i]->n - 1], w[i]->t_skip);
      stab_note(t, line);
    }
  for (int i = 0; i < nw; i++)
    if (e[i].nstride == 0) {
      snprintf(line, sizeof line,
               "%s has no complete stride in its run: its window is t = %.2f s to the end, "
               "not a whole number of strides.",
               display_name(w[i]), e[i].t0);
      stab_note(t, line);
    }
  stab_note(t, "Sums of absolute changes between 100 Hz samples (positive and negative work "
               "weighted alike); Eq. 2.16 uses the net torque of every joint coordinate "
               "(controller and passive spring-damper), trapezoid rule; its driven-joints row "
               "leaves out the passive coordinates (the flexible prosthetic ankle's "
               "spring-damper, whose energy no muscle supplies).");
  stab_note(t, "Thesis reference (Table 7.2, optimised): fatigue / distance ranks normal 0.13 < "
               "flexible 0.23 < SACH 0.50, i.e. both prosthetic walkers costlier.");
  char base[1100];
  path_of(base, sizeof base, c, "table_energy");
  memcpy(c->notes[2], t->notes, sizeof c->notes[2]);
  logf_(c, "energy table", "table_energy.csv, table_energy.txt",
        stab_write(t, base, c->err, sizeof c->err) == 0);
  free(t);
  free(e);
}

/* ---- Exports -------------------------------------------------------------- */
static void export_walker(outctx *c, const study_walker *w)
{
  char file[160], path[1100];
  mot_data md = {0};
  char mname[160];
  snprintf(mname, sizeof mname, "%s %s", w->name, w->gait);
  md.name = mname;
  md.n = w->n;
  md.t = w->t;
  for (int i = 0; i < 3; i++)
    md.root[i] = w->root[i];
  for (int s = 0; s < 2; s++)
    for (int j = 0; j < 3; j++)
      md.q[s][j] = w->qmodel[s][j];
  snprintf(file, sizeof file, "%s.mot", w->name);
  path_of(path, sizeof path, c, file);
  logf_(c, "mot", file, mot_write(path, &md, c->err, sizeof c->err) == 0);

  static const char *const jn[3] = {"hip_flexion", "knee_flexion", "ankle_dorsiflexion"};
  static const char *const tn[3] = {"hip_extensor", "knee_extensor", "ankle_plantarflexor"};
  snprintf(file, sizeof file, "%s_timeseries.csv", w->name);
  path_of(path, sizeof path, c, file);
  gu_out o;
  if (gu_out_open(&o, path)) {
    snprintf(c->err, sizeof c->err, "%s", strerror(errno));
    logf_(c, "csv", file, 0);
    goto cycle; /* the cycle file is tried whatever became of this one */
  }
  fprintf(o.f, "time_s,t_ofs_s,pelvis_tx_m,pelvis_ty_m,pelvis_tilt_deg");
  for (int s = 0; s < 2; s++)
    for (int j = 0; j < 3; j++)
      fprintf(o.f, ",%s_%s_deg", jn[j], s ? "l" : "r");
  for (int s = 0; s < 2; s++)
    for (int j = 0; j < 3; j++)
      fprintf(o.f, ",%s_%s_Nm", tn[j], s ? "l" : "r");
  fprintf(o.f, ",grf_r_x_N,grf_r_y_N,grf_l_x_N,grf_l_y_N");
  for (int s = 0; s < 2; s++)
    for (int m = 0; m < w->nmus; m++)
      fprintf(o.f, ",%s_%s_N", s ? "l" : "r", w->mus[m]);
  fprintf(o.f, ",fatigue_rate_r_MPa,fatigue_rate_l_MPa\n");
  for (int k = 0; k < w->n; k++) {
    fprintf(o.f, "%.4f,%.6g,%.6g,%.6g,%.6g", w->t[k], w->t_ofs[k], w->root[0][k], w->root[1][k],
            w->root[2][k] * 57.29577951308232);
    for (int s = 0; s < 2; s++)
      for (int j = 0; j < 3; j++)
        fprintf(o.f, ",%.6g", w->ang[s][j][k]);
    for (int s = 0; s < 2; s++)
      for (int j = 0; j < 3; j++)
        fprintf(o.f, ",%.6g", w->trq[s][j][k]);
    fprintf(o.f, ",%.6g,%.6g,%.6g,%.6g", w->grf[0][0][k], w->grf[0][1][k], w->grf[1][0][k],
            w->grf[1][1][k]);
    for (int s = 0; s < 2; s++)
      for (int m = 0; m < w->nmus; m++)
        fprintf(o.f, ",%.6g", w->force[s][m][k]);
    fprintf(o.f, ",%.6g,%.6g\n", w->frate[0][k], w->frate[1][k]);
  }
  if (gu_out_commit(&o)) {
    snprintf(c->err, sizeof c->err, "%s", strerror(errno));
    logf_(c, "csv", file, 0);
  } else {
    logf_(c, "csv", file, 1);
  }

cycle:
  /* cycle averages of the right leg */
  snprintf(file, sizeof file, "%s_cycle.csv", w->name);
  path_of(path, sizeof path, c, file);
  double bd[CYCLE_MAXSTRIDE];
  const int nb = bounds_of(w, c->o, 0, bd);
  const int nch = 3 + 3 + 2 + w->nmus;
  cycle_stat *st = calloc((size_t)nch, sizeof *st);
  if (!st) {
    snprintf(c->err, sizeof c->err, "out of memory");
    logf_(c, "cycle csv", file, 0);
    return;
  }
  char hdr[STUDY_MAXMUS + 8][64];
  int ch = 0;
  for (int j = 0; j < 3; j++) {
    cycle_average(w->n, w->t, w->ang[0][j], nb, bd, &st[ch]);
    snprintf(hdr[ch++], 64, "%s_r_deg", jn[j]);
  }
  for (int j = 0; j < 3; j++) {
    cycle_average(w->n, w->t, w->trq[0][j], nb, bd, &st[ch]);
    snprintf(hdr[ch++], 64, "%s_r_Nm", tn[j]);
  }
  for (int a = 0; a < 2; a++) {
    cycle_average(w->n, w->t, w->grf[0][a], nb, bd, &st[ch]);
    snprintf(hdr[ch++], 64, "grf_r_%s_N", a ? "y" : "x");
  }
  for (int m = 0; m < w->nmus; m++) {
    cycle_average(w->n, w->t, w->force[0][m], nb, bd, &st[ch]);
    snprintf(hdr[ch++], 64, "r_%s_N", w->mus[m]);
  }
  if (st[0].nstride == 0 || gu_out_open(&o, path)) {
    snprintf(c->err, sizeof c->err, "%s", st[0].nstride ? strerror(errno) : "no complete stride");
    logf_(c, "cycle csv", file, 0);
    free(st);
    return;
  }
  /* nstride: the fewest strides any column averages (a muscle whose samples
     were not all solved drops the strides that hold them) */
  int nstr = st[0].nstride;
  for (int i = 1; i < ch; i++)
    if (st[i].nstride < nstr)
      nstr = st[i].nstride;
  fprintf(o.f, "pct_cycle");
  for (int i = 0; i < ch; i++)
    fprintf(o.f, ",%s_mean,%s_sd", hdr[i], hdr[i]);
  fprintf(o.f, ",nstride\n");
  for (int j = 0; j < CYCLE_NPT; j++) {
    fprintf(o.f, "%.0f", st[0].pct[j]);
    for (int i = 0; i < ch; i++)
      fprintf(o.f, ",%.6g,%.6g", st[i].mean[j], st[i].sd[j]);
    fprintf(o.f, ",%d\n", nstr);
  }
  logf_(c, "cycle csv", file, gu_out_commit(&o) == 0);
  free(st);
}

/* ---- Report --------------------------------------------------------------- */
static void report(outctx *c, study_walker *const *w, int nw, const char *const *figs,
                   const char *const *figcap, int nfig)
{
  char path[1100];
  path_of(path, sizeof path, c, "report.html");
  gu_out o;
  if (gu_out_open(&o, path)) {
    snprintf(c->err, sizeof c->err, "%s", strerror(errno));
    logf_(c, "report", "report.html", 0);
    return;
  }
  FILE *f = o.f;
  fputs("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
        "<title>gait study</title>\n<style>\nbody{font-family:sans-serif;max-width:1500px;"
        "margin:1em auto;padding:0 1em}\ntable{border-collapse:collapse;margin:1em 0}\n"
        "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}\n"
        "td:first-child,th:first-child{text-align:left}\ncaption{font-weight:bold;text-align:left}\n"
        "img{max-width:100%;border:1px solid #ddd}\n.warn{background:#fff3cd;padding:.5em}\n"
        ".missing{color:#a00}\n.notes p{margin:.3em 0;max-width:70em}\n</style></head><body>\n"
        "<h1>Determinants of increased energy cost in prosthetic gait: study</h1>\n",
        f);
  fputs("<div class=\"warn\"><p><b>Gait labels.</b> ", f);
  for (int i = 0; i < nw; i++) {
    fprintf(f, "%s: <b>%s</b>", display_name(w[i]), w[i]->gait);
    if (w[i]->opt && !w[i]->opt->ran) {
      fputs(" (", f);
      report_escape(f, w[i]->opt->message);
      fputs(")", f);
    }
    fputs(i + 1 < nw ? "; " : ".", f);
  }
  fputs(" The thesis's values beside ours are its published, optimised results.</p></div>\n", f);
  fputs("<h2>Runs</h2>\n<ul>\n", f);
  for (int i = 0; i < nw; i++) {
    fprintf(f, "<li>%s (%s): simulated %.2f s, %s", display_name(w[i]), w[i]->name,
            w[i]->t[w[i]->n - 1], w[i]->sim_status);
    if (w[i]->sim_message[0]) {
      fputs(" &mdash; ", f);
      report_escape(f, w[i]->sim_message);
    }
    fprintf(f, "; walking verdict: %s; distance %.2f m; muscles: ",
            w[i]->walks ? "walks" : "does not walk", w[i]->distance);
    report_escape(f, w[i]->muscle_msg);
    fputs("</li>\n", f);
  }
  fputs("</ul>\n<h2>Tables</h2>\n", f);
  static const char *const tabs[3][2] = {
    {"table7_1.csv", "Table 7.1: muscle fatigue distribution (normal model's total = 100)"},
    {"table7_2.csv", "Table 7.2: muscle fatigue per unit distance travelled"},
    {"table_energy.csv", "Chapter 2: mechanical energy estimates and fatigue per metre"}};
  for (int i = 0; i < 3; i++) {
    path_of(path, sizeof path, c, tabs[i][0]);
    if (was_written(c, tabs[i][0]))
      report_csv_table(f, path, tabs[i][1]);
    else
      report_missing(f, tabs[i][1]);
    /* the table's notes (what ours is, the thesis's values, ratios, ordering
       and why ours differs), one paragraph per line, as in its .txt file */
    fprintf(f, "<div class=\"notes\" id=\"notes%d\">\n", i + 1);
    for (const char *l = c->notes[i]; *l;) {
      const char *e = strchr(l, '\n');
      const size_t n = e ? (size_t)(e - l) : strlen(l);
      char buf[sizeof c->notes[0]];
      memcpy(buf, l, n);
      buf[n] = 0;
      fputs("<p>", f);
      report_escape(f, buf);
      fputs("</p>\n", f);
      l += n + (e != NULL);
    }
    fputs("</div>\n", f);
  }
  fputs("<h2>Figures</h2>\n", f);
  for (int i = 0; i < nfig; i++) {
    path_of(path, sizeof path, c, figs[i]);
    if (was_written(c, figs[i]))
      report_png(f, path, figcap[i]);
    else /* not drawn by this run: an older file of its name is not shown */
      report_missing(f, figcap[i]);
  }
  fputs("<h2>Animation</h2>\n", f);
  if (nw > 0) {
    const study_walker *a = w[0];
    const int stride = 2; /* every 2nd sample: 50 frames/s at 100 Hz output */
    int nf = (a->n + stride - 1) / stride;
    double *seg = malloc(sizeof(double) * (size_t)nf * a->nseg * 4);
    if (seg) {
      for (int k = 0; k < nf; k++)
        memcpy(seg + (size_t)k * a->nseg * 4, a->seg + (size_t)(k * stride) * a->nseg * 4,
               sizeof(double) * a->nseg * 4);
      const double dt = a->n > 1 ? (a->t[a->n - 1] - a->t[0]) / (a->n - 1) * stride : 0.02;
      char title[160];
      snprintf(title, sizeof title, "%s model, %s (right leg red, left leg blue)",
               display_name(a), a->gait);
      report_animation(f, title, nf, a->nseg, seg, a->seg_side, dt);
      free(seg);
    }
  }
  fputs("<p>Winter DA (2009) <i>Biomechanics and Motor Control of Human Movement</i>, 4th ed., "
        "Wiley, Appendix A: the normal-gait reference data.</p>\n</body></html>\n",
        f);
  logf_(c, "report", "report.html", gu_out_commit(&o) == 0);
}

int study_write_all(const char *dir, study_walker *const *w, int nw, const study_opts *o,
                    const char *data_dir, FILE *log)
{
  outctx c;
  memset(&c, 0, sizeof c);
  c.dir = dir, c.o = o, c.data_dir = data_dir ? data_dir : "data", c.log = log;
  if (gu_mkdir(dir)) {
    if (log)
      fprintf(log, "%s: %s\n", dir, strerror(errno));
    return 1;
  }
  const char *figs[32], *cap[32];
  char fb[32][96], cb[32][300];
  int nfig = 0;
#define FIG_(file, caption)                                                               \
  do {                                                                                    \
    snprintf(fb[nfig], sizeof fb[nfig], "%s", file);                                      \
    snprintf(cb[nfig], sizeof cb[nfig], "%s", caption);                                   \
    figs[nfig] = fb[nfig];                                                                \
    cap[nfig] = cb[nfig];                                                                 \
    nfig++;                                                                               \
  } while (0)
  /* the thesis's order: Fig. 7.2, then 7.3-7.10 */
  for (int i = 0; i < nw; i++) {
    char file[96], cp[160];
    snprintf(file, sizeof file, "fig7_2_%s_snapshots.png", w[i]->name);
    fig_sticks(&c, w[i], file);
    snprintf(cp, sizeof cp, "Fig. 7.2: walking motion, %s model (%s)", display_name(w[i]),
             w[i]->gait);
    FIG_(file, cp);
  }
  study_walker *set[8];
  for (int pr = 0; pr < 2; pr++) {
    const int k = pick(w, nw, pr, set);
    if (!k)
      continue;
    char file[96], title[160];
    static const char *const num[2][4] = {{"7_3", "7_4", "7_5", "7_6"}, {"7_7", "7_8", "7_9", "7_10"}};
    const char *who = pr ? "Prosthetic ankle models" : "Normal model";
    const char *tag = pr ? "prosthetic" : "normal";
    static const char *const what[4] = {"joint kinematics", "ground reaction forces",
                                        "joint torques", "muscle forces (right leg)"};
    static const char *const fn[4] = {"kinematics", "grf", "torques", "muscles"};
    for (int kind = 0; kind < 4; kind++) {
      snprintf(file, sizeof file, "fig%s_%s_%s.png", num[pr][kind], tag, fn[kind]);
      snprintf(title, sizeof title, "Fig. %c.%s: %s %s", num[pr][kind][0], num[pr][kind] + 2, who,
               what[kind]);
      if (kind < 3)
        fig_joint(&c, set, k, kind, file, title);
      else
        fig_muscles(&c, set, k, file, title);
      FIG_(file, title);
    }
  }
  for (int i = 0; i < nw; i++) {
    if (w[i]->opt && w[i]->opt->ran && w[i]->opt->nhist > 0) {
      char file[96], cp[300];
      snprintf(file, sizeof file, "fig_opt_history_%s.png", w[i]->name);
      fig_history(&c, w[i], file);
      snprintf(cp, sizeof cp, "Fatigue reduction by pattern search, %s model (the evaluations "
               "above twice the start's f, not drawn, are nearly all penalised falls and "
               "verdict failures)", display_name(w[i]));
      FIG_(file, cp);
    } else if (log) {
      fprintf(log, "  skipped fig_opt_history_%s.png: %s\n", w[i]->name,
              w[i]->opt ? w[i]->opt->message : "optimisation not run");
    }
  }
#undef FIG_
  table71(&c, w, nw);
  table72(&c, w, nw);
  table_energy(&c, w, nw);
  for (int i = 0; i < nw; i++)
    export_walker(&c, w[i]);
  report(&c, w, nw, figs, cap, nfig);
  return c.nfail;
}
