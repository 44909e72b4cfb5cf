/* rt_fit.c — least-squares Fourier fit and Winter-table reader (see rt_fit.h). */
#include "rt_fit.h"

#include "gu_util.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RT_FIT_PI 3.14159265358979323846

const double rt_fit_table_a2[3][11] = {
  /* C0       A1       B1       A2       B2       A3       B3       A4       B4       A5       B5 */
  {-0.1256, 0.1175, -0.1851, 0.0035, 0.0679, -0.0356, 0.0153, 0.0017, 0.0027, 0.0045, 0.0114},
  {0.4177, -0.3847, -0.1410, 0.1891, -0.2619, 0.0729, 0.0056, 0.0134, -0.0174, 0.0079, -0.0039},
  {-0.0400, 0.1095, 0.0093, -0.1320, 0.0025, 0.0164, -0.0360, -0.0252, 0.0387, -0.0173, -0.0070},
};

/* ---- least squares ------------------------------------------------------ */

int rt_fit_fourier(int n, const double *t, const double *y, double period, int nh,
                   rt_traj *out, double *rms)
{
  if (nh < 0 || nh > RT_TRAJ_MAX_HARMONICS || !(period > 0.0) || !isfinite(period))
    return RT_FIT_EARG;
  const int m = 2 * nh + 1;
  if (n < m)
    return RT_FIT_EARG;
  /* Column-major design matrix A (n x m) and right-hand side r. */
  double *A = malloc(sizeof(double) * (size_t)n * (size_t)m);
  double *r = malloc(sizeof(double) * (size_t)n);
  if (!A || !r) {
    free(A);
    free(r);
    return RT_FIT_ENOMEM;
  }
  const double w = 2.0 * RT_FIT_PI / period;
  for (int i = 0; i < n; i++) {
    A[i] = 1.0;
    for (int k = 1; k <= nh; k++) {
      A[(size_t)(2 * k - 1) * n + i] = sin(k * w * t[i]);
      A[(size_t)(2 * k) * n + i] = cos(k * w * t[i]);
    }
    r[i] = y[i];
  }
  /* Householder QR in place; r becomes Q^T y. */
  double rmax = 0.0;
  int status = RT_FIT_OK;
  for (int j = 0; j < m; j++) {
    double *aj = A + (size_t)j * n;
    double nrm = 0.0;
    for (int i = j; i < n; i++)
      nrm = hypot(nrm, aj[i]);
    if (nrm == 0.0) {
      status = RT_FIT_ERANK;
      break;
    }
    const double alpha = aj[j] > 0.0 ? -nrm : nrm;
    /* v = a_j(j:) - alpha e_1, stored in aj[j:]; H = I - 2 v v^T / (v^T v). */
    aj[j] -= alpha;
    double vv = 0.0;
    for (int i = j; i < n; i++)
      vv += aj[i] * aj[i];
    for (int c = j + 1; c < m; c++) {
      double *ac = A + (size_t)c * n;
      double s = 0.0;
      for (int i = j; i < n; i++)
        s += aj[i] * ac[i];
      s = 2.0 * s / vv;
      for (int i = j; i < n; i++)
        ac[i] -= s * aj[i];
    }
    double s = 0.0;
    for (int i = j; i < n; i++)
      s += aj[i] * r[i];
    s = 2.0 * s / vv;
    for (int i = j; i < n; i++)
      r[i] -= s * aj[i];
    aj[j] = alpha; /* R(j,j); the rest of the column is no longer needed */
    if (fabs(alpha) > rmax)
      rmax = fabs(alpha);
  }
  double x[2 * RT_TRAJ_MAX_HARMONICS + 1];
  if (status == RT_FIT_OK) {
    for (int j = 0; j < m; j++)
      if (fabs(A[(size_t)j * n + j]) <= 1e-12 * rmax)
        status = RT_FIT_ERANK;
  }
  if (status == RT_FIT_OK) {
    for (int j = m - 1; j >= 0; j--) {
      double s = r[j];
      for (int c = j + 1; c < m; c++)
        s -= A[(size_t)c * n + j] * x[c];
      x[j] = s / A[(size_t)j * n + j];
    }
    rt_traj_init(out, nh, period, x[0], NULL, NULL);
    for (int k = 1; k <= nh; k++) {
      out->a[k - 1] = x[2 * k - 1];
      out->b[k - 1] = x[2 * k];
    }
    if (rms) {
      /* Residuals straight from the fitted series, not from Q^T y. */
      double ss = 0.0;
      for (int i = 0; i < n; i++) {
        double th[3];
        rt_traj_eval(out, t[i], th);
        ss += (y[i] - th[0]) * (y[i] - th[0]);
      }
      *rms = sqrt(ss / n);
    }
  }
  free(A);
  free(r);
  return status;
}

/* ---- CSV reader --------------------------------------------------------- */

enum { COL_FRAME, COL_TIME, COL_HIP, COL_KNEE, COL_ANKLE, COL_THIGH, COL_HAT, NCOL };
static const char *const col_name[NCOL] = {"frame",    "time_s",        "hip_deg",    "knee_deg",
                                           "ankle_deg", "thigh_seg_deg", "hat_seg_deg"};
static const int col_required[NCOL] = {1, 1, 1, 1, 1, 0, 0};

void rt_fit_data_free(rt_fit_data *d)
{
  free(d->frame);
  free(d->time_s);
  free(d->hip_deg);
  free(d->knee_deg);
  free(d->ankle_deg);
  free(d->thigh_seg_deg);
  free(d->hat_seg_deg);
  d->frame = d->time_s = d->hip_deg = d->knee_deg = d->ankle_deg = NULL;
  d->thigh_seg_deg = d->hat_seg_deg = NULL;
  d->n = 0;
}

static double **col_ptr(rt_fit_data *d, int c)
{
  switch (c) {
  case COL_FRAME: return &d->frame;
  case COL_TIME: return &d->time_s;
  case COL_HIP: return &d->hip_deg;
  case COL_KNEE: return &d->knee_deg;
  case COL_ANKLE: return &d->ankle_deg;
  case COL_THIGH: return &d->thigh_seg_deg;
  default: return &d->hat_seg_deg;
  }
}

/* Split one line (NUL-terminated, no newline) at commas in place; fields
 * trimmed of blanks and a trailing '\r'.  Returns the field count (<= max);
 * start[i] is each field's 1-based character column. */
static int split(char *line, char **f, int *start, int max)
{
  int n = 0;
  char *p = line;
  for (;;) {
    char *q = p;
    while (*q && *q != ',')
      q++;
    int last = (*q == '\0');
    *q = '\0';
    char *b = p, *e = q;
    while (*b == ' ' || *b == '\t')
      b++;
    while (e > b && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r'))
      e--;
    *e = '\0';
    if (n < max) {
      f[n] = b;
      start[n] = (int)(b - line) + 1;
    }
    n++;
    if (last)
      break;
    p = q + 1;
  }
  return n;
}

/* The line at *p, NUL-terminated in place; *p moves past it. */
static char *next_line(char **p)
{
  char *line = *p;
  char *nl = strchr(line, '\n');
  if (nl) {
    *nl = '\0';
    *p = nl + 1;
  } else {
    *p = line + strlen(line);
  }
  return line;
}

static const char *skip_blank(const char *s)
{
  while (*s == ' ' || *s == '\t' || *s == '\r')
    s++;
  return s;
}

#define MAXF 64

int rt_fit_read_csv(const char *path, rt_fit_data *d, char *err, size_t errlen)
{
  memset(d, 0, sizeof *d);
  snprintf(d->path, sizeof d->path, "%s", path);
  size_t len = 0;
  char *buf = gu_read_file(path, &len);
  (void)len;
  if (!buf) {
    snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno));
    return RT_FIT_EINPUT;
  }
  int status = RT_FIT_OK;
  int idx[NCOL];
  for (int c = 0; c < NCOL; c++)
    idx[c] = -1;
  int nfield = 0, cap = 0, lineno = 0;
  char *p = buf;
  p += gu_bom_len(p, strlen(p));
  while (*p && status == RT_FIT_OK) {
    char *line = next_line(&p);
    lineno++;
    const char *s = skip_blank(line);
    if (*s == '#' || *s == '\0')
      continue;
    char *f[MAXF];
    int start[MAXF];
    int nf = split(line, f, start, MAXF);
    if (nf > MAXF) {
      snprintf(err, errlen, "%s:%d:1: more than %d columns", path, lineno, MAXF);
      status = RT_FIT_EINPUT;
      break;
    }
    if (!d->header_line) {
      d->header_line = lineno;
      nfield = nf;
      for (int i = 0; i < nf; i++)
        for (int c = 0; c < NCOL; c++)
          if (!strcmp(f[i], col_name[c])) {
            if (idx[c] >= 0) {
              snprintf(err, errlen, "%s:%d:%d: column '%s' appears twice", path, lineno,
                       start[i], col_name[c]);
              status = RT_FIT_EINPUT;
            }
            idx[c] = i;
          }
      for (int c = 0; c < NCOL && status == RT_FIT_OK; c++)
        if (col_required[c] && idx[c] < 0) {
          snprintf(err, errlen, "%s:%d:1: missing column '%s' in the header", path, lineno,
                   col_name[c]);
          status = RT_FIT_EINPUT;
        }
      continue;
    }
    if (nf != nfield) {
      snprintf(err, errlen, "%s:%d:1: %d fields, the header has %d", path, lineno, nf, nfield);
      status = RT_FIT_EINPUT;
      break;
    }
    if (d->n == cap) {
      int ncap = cap ? 2 * cap : 128;
      for (int c = 0; c < NCOL; c++) {
        if (idx[c] < 0)
          continue;
        double **pp = col_ptr(d, c);
        double *nb = realloc(*pp, sizeof(double) * (size_t)ncap);
        if (!nb) {
          snprintf(err, errlen, "%s:%d:1: out of memory", path, lineno);
          status = RT_FIT_ENOMEM;
          break;
        }
        *pp = nb;
      }
      if (status != RT_FIT_OK)
        break;
      cap = ncap;
    }
    for (int c = 0; c < NCOL; c++) {
      if (idx[c] < 0)
        continue;
      const char *cell = f[idx[c]];
      double v;
      if (gu_parse_double(cell, &v)) { /* the whole cell, decimal, finite */
        snprintf(err, errlen, "%s:%d:%d: %s: '%s' is not a finite number", path, lineno,
                 start[idx[c]], col_name[c], cell);
        status = RT_FIT_EINPUT;
        break;
      }
      if (c == COL_FRAME && v != floor(v)) {
        snprintf(err, errlen, "%s:%d:%d: frame: '%s' is not an integer", path, lineno,
                 start[idx[c]], cell);
        status = RT_FIT_EINPUT;
        break;
      }
      /* frames and their times go forwards, row by row */
      if ((c == COL_FRAME || c == COL_TIME) && d->n > 0 && !(v > (*col_ptr(d, c))[d->n - 1])) {
        snprintf(err, errlen, "%s:%d:%d: %s: %s does not increase (the row before has %.17g)",
                 path, lineno, start[idx[c]], col_name[c], cell, (*col_ptr(d, c))[d->n - 1]);
        status = RT_FIT_EINPUT;
        break;
      }
      (*col_ptr(d, c))[d->n] = v;
    }
    if (status == RT_FIT_OK)
      d->n++;
  }
  if (status == RT_FIT_OK && !d->header_line) {
    snprintf(err, errlen, "%s:%d:1: no header line", path, lineno);
    status = RT_FIT_EINPUT;
  }
  if (status == RT_FIT_OK && d->n == 0) {
    snprintf(err, errlen, "%s:%d:1: no data rows", path, lineno);
    status = RT_FIT_EINPUT;
  }
  free(buf);
  if (status != RT_FIT_OK)
    rt_fit_data_free(d);
  return status;
}

/* ---- stride extraction and the three-joint fit --------------------------- */

rt_fit_stride rt_fit_stride_default(void)
{
  rt_fit_stride s;
  s.frame_first = 28;
  s.frame_last = 97;
  s.frames_per_stride = 69;
  s.period = 0.987;
  s.rate_hz = 69.9;
  s.timebase = RT_FIT_TIME_COLUMN;
  return s;
}

/* The samples' times t[0..n-1] (ascending) must cover the period, or whole
 * periods: each sample stands for one spacing, so they cover
 * (t[n-1] - t[0]) n / (n - 1).  A series fitted to part of a stride is free
 * where no sample lies; 1.5 periods fold two phases of the stride onto one.
 * Within 10 % of a whole number of periods is accepted (a sampled stride
 * ends a frame before, or on, the next heel strike).  0, or RT_FIT_EINPUT
 * with the message. */
static int span_check(const char *path, const rt_fit_stride *s, const double *t, int n, int nh,
                      char *err, size_t errlen)
{
  if (n < 2 || n < 2 * nh + 1)
    return RT_FIT_OK; /* too few samples: rt_fit_fourier says so */
  const double cover = (t[n - 1] - t[0]) * n / (n - 1), k = cover / s->period;
  const double whole = floor(k + 0.5);
  if (whole >= 1.0 && fabs(k - whole) <= 0.1)
    return RT_FIT_OK;
  snprintf(err, errlen, "%s: frames %d..%d cover %.4g s, %.3g of the period %.6g s: %s (give "
           "--frames for one stride, or its --period)", path, s->frame_first, s->frame_last,
           cover, k, s->period,
           k < 1.0 ? "a Fourier series fitted to part of a stride is free where no sample lies"
                   : "the samples do not end a whole number of periods after they start");
  return RT_FIT_EINPUT;
}

int rt_fit_table(const rt_fit_data *d, const rt_fit_stride *s, rt_fit_jointdef def,
                 int nh, rt_traj out[3], double rms[3], int *nsamples, char *err,
                 size_t errlen)
{
  if (def == RT_FIT_THIGH_ABS && !d->thigh_seg_deg) {
    snprintf(err, errlen, "%s:%d:1: missing column 'thigh_seg_deg' (needed by thigh-absolute)",
             d->path, d->header_line);
    return RT_FIT_EINPUT;
  }
  int i0 = -1, i1 = -1;
  for (int i = 0; i < d->n; i++) {
    if (i0 < 0 && d->frame[i] == s->frame_first)
      i0 = i;
    if (i1 < 0 && d->frame[i] == s->frame_last)
      i1 = i;
  }
  if (i0 < 0 || i1 < 0) {
    /* the stride's frames are an option's (gait fit --frames): the table's
       own range said with it */
    snprintf(err, errlen,
             "%s:%d:1: frame %d (stride %s) not in the table (its frames run %d..%d; "
             "--frames FIRST:LAST chooses the stride)",
             d->path, d->header_line, i0 < 0 ? s->frame_first : s->frame_last,
             i0 < 0 ? "start" : "end", d->n > 0 ? (int)d->frame[0] : 0,
             d->n > 0 ? (int)d->frame[d->n - 1] : 0);
    return RT_FIT_EINPUT;
  }
  double *t = malloc(sizeof(double) * (size_t)d->n * 4);
  if (!t) {
    snprintf(err, errlen, "%s: out of memory", d->path);
    return RT_FIT_ENOMEM;
  }
  double *y[3] = {t + d->n, t + 2 * (size_t)d->n, t + 3 * (size_t)d->n};
  const double deg = RT_FIT_PI / 180.0;
  int n = 0;
  for (int i = 0; i < d->n; i++) {
    const double fr = d->frame[i];
    if (fr < s->frame_first || fr > s->frame_last)
      continue;
    switch (s->timebase) {
    case RT_FIT_TIME_COLUMN: t[n] = d->time_s[i] - d->time_s[i0]; break;
    case RT_FIT_TIME_RATE: t[n] = (fr - s->frame_first) / s->rate_hz; break;
    default: t[n] = (fr - s->frame_first) * s->period / s->frames_per_stride; break;
    }
    double hip = d->hip_deg[i];
    if (def == RT_FIT_THESIS)
      hip = -hip;
    else if (def == RT_FIT_THIGH_ABS)
      hip = -(d->thigh_seg_deg[i] - 90.0);
    y[0][n] = hip * deg;
    y[1][n] = d->knee_deg[i] * deg;
    y[2][n] = d->ankle_deg[i] * deg;
    n++;
  }
  int st = span_check(d->path, s, t, n, nh, err, errlen);
  for (int j = 0; j < 3 && st == RT_FIT_OK; j++) {
    st = rt_fit_fourier(n, t, y[j], s->period, nh, &out[j], &rms[j]);
    if (st == RT_FIT_EARG)
      snprintf(err, errlen, "%s: %d samples in frames %d..%d, a %d-harmonic fit needs %d",
               d->path, n, s->frame_first, s->frame_last, nh, 2 * nh + 1);
    else if (st == RT_FIT_ERANK)
      snprintf(err, errlen, "%s: the %d samples do not determine %d harmonics (rank-deficient)",
               d->path, n, nh);
    else if (st != RT_FIT_OK)
      snprintf(err, errlen, "%s: fit failed (status %d)", d->path, st);
  }
  if (nsamples)
    *nsamples = n;
  free(t);
  return st;
}

/* ---- inverse kinematics from Winter's raw markers ------------------------- */

#define MK_NCOL (2 + 2 * RT_FIT_NMK)

void rt_fit_markers_free(rt_fit_markers *m)
{
  free(m->frame);
  free(m->time_s);
  for (int k = 0; k < RT_FIT_NMK; k++) {
    free(m->x[k]);
    free(m->y[k]);
    m->x[k] = m->y[k] = NULL;
  }
  m->frame = m->time_s = NULL;
  m->n = 0;
}

static double **mk_col(rt_fit_markers *m, int c)
{
  if (c == 0)
    return &m->frame;
  if (c == 1)
    return &m->time_s;
  c -= 2;
  return (c % 2) ? &m->y[c / 2] : &m->x[c / 2];
}

int rt_fit_read_markers(const char *path, rt_fit_markers *m, char *err, size_t errlen)
{
  memset(m, 0, sizeof *m);
  snprintf(m->path, sizeof m->path, "%s", path);
  size_t len = 0;
  char *buf = gu_read_file(path, &len);
  (void)len;
  if (!buf) {
    snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno));
    return RT_FIT_EINPUT;
  }
  int status = RT_FIT_OK, cap = 0, lineno = 0;
  char *p = buf;
  while (*p && status == RT_FIT_OK) {
    char *line = next_line(&p);
    lineno++;
    const char *s = skip_blank(line);
    if (*s < '0' || *s > '9')
      continue; /* header, units or blank line */
    if (m->n == cap) {
      int ncap = cap ? 2 * cap : 128;
      for (int c = 0; c < MK_NCOL && status == RT_FIT_OK; c++) {
        double **pp = mk_col(m, c);
        double *nb = realloc(*pp, sizeof(double) * (size_t)ncap);
        if (!nb) {
          snprintf(err, errlen, "%s:%d:1: out of memory", path, lineno);
          status = RT_FIT_ENOMEM;
        } else {
          *pp = nb;
        }
      }
      if (status != RT_FIT_OK)
        break;
      cap = ncap;
    }
    const char *q = s;
    for (int c = 0; c < MK_NCOL; c++) {
      char *end = NULL;
      errno = 0;
      double v = strtod(q, &end);
      if (end == q || errno == ERANGE || !isfinite(v) ||
          q + strspn(q, " \t") + strspn(q + strspn(q, " \t"), "0123456789+-.eE") != end ||
          /* decimal only: no hex */
          (*end && *end != ' ' && *end != '\t' && *end != '\r')) {
        snprintf(err, errlen, "%s:%d:%d: column %d: not a finite number", path, lineno,
                 (int)(q - line) + 1, c + 1);
        status = RT_FIT_EINPUT;
        break;
      }
      if (c == 0 && v != floor(v)) {
        snprintf(err, errlen, "%s:%d:1: frame is not an integer", path, lineno);
        status = RT_FIT_EINPUT;
        break;
      }
      /* frames and their times go forwards, row by row (as in the angle table) */
      if (c < 2 && m->n > 0 && !(v > (*mk_col(m, c))[m->n - 1])) {
        snprintf(err, errlen, "%s:%d:%d: %s %.10g does not increase (the row before has %.10g)",
                 path, lineno, (int)(q - line) + 1, c ? "time" : "frame", v,
                 (*mk_col(m, c))[m->n - 1]);
        status = RT_FIT_EINPUT;
        break;
      }
      (*mk_col(m, c))[m->n] = v;
      q = end;
      while (*q == ' ' || *q == '\t' || *q == '\r')
        q++;
    }
    if (status == RT_FIT_OK && *q) {
      snprintf(err, errlen, "%s:%d:%d: more than %d columns", path, lineno,
               (int)(q - line) + 1, MK_NCOL);
      status = RT_FIT_EINPUT;
    }
    if (status == RT_FIT_OK)
      m->n++;
  }
  if (status == RT_FIT_OK && m->n == 0) {
    snprintf(err, errlen, "%s:%d:1: no data rows", path, lineno);
    status = RT_FIT_EINPUT;
  }
  free(buf);
  if (status != RT_FIT_OK)
    rt_fit_markers_free(m);
  return status;
}

rt_fit_leg rt_fit_leg_default(void)
{
  rt_fit_leg l = {{0.0, -0.440}, {0.0, -0.376}, {-0.0629, -0.0733}, {0.1571, -0.0733}};
  return l;
}

void rt_fit_ik_free(rt_fit_ik *ik)
{
  free(ik->t); /* one block */
  memset(ik, 0, sizeof *ik);
}

/* Angle of the vector (dx, dy) measured from straight DOWN, counter-clockwise
 * positive (x forward, y up): a segment hanging along it has this absolute
 * angle in model coordinates. */
static double ang_down(double dx, double dy) { return atan2(dx, -dy); }

int rt_fit_ik_solve(const rt_fit_markers *m, const rt_fit_stride *s, const rt_fit_leg *leg,
                    rt_fit_ikmode mode, rt_fit_ik *ik, char *err, size_t errlen)
{
  memset(ik, 0, sizeof *ik);
  int i0 = -1, i1 = -1;
  for (int i = 0; i < m->n; i++) {
    if (i0 < 0 && m->frame[i] == s->frame_first)
      i0 = i;
    if (i1 < 0 && m->frame[i] == s->frame_last)
      i1 = i;
  }
  if (i0 < 0 || i1 < 0) {
    snprintf(err, errlen, "%s: frame %d (stride %s) not in the marker table", m->path,
             i0 < 0 ? s->frame_first : s->frame_last, i0 < 0 ? "start" : "end");
    return RT_FIT_EINPUT;
  }
  const double L1 = hypot(leg->knee[0], leg->knee[1]);
  const double L2 = hypot(leg->ankle[0], leg->ankle[1]);
  /* Segment axes: the thigh frame's angle is the hip->knee direction minus
   * the knee point's own direction in the thigh frame (0 for the model). */
  const double off1 = ang_down(leg->knee[0], leg->knee[1]);
  const double off2 = ang_down(leg->ankle[0], leg->ankle[1]);
  const double foot_line = atan2(leg->toe[1] - leg->heel[1], leg->toe[0] - leg->heel[0]);
  if (!(L1 > 0.0) || !(L2 > 0.0) || !isfinite(foot_line) ||
      (leg->toe[0] == leg->heel[0] && leg->toe[1] == leg->heel[1])) {
    snprintf(err, errlen, "%s: degenerate leg geometry", m->path);
    return RT_FIT_EARG;
  }
  /* Longest hip-ankle marker distance over the stride. */
  double dmax = 0.0;
  int n = 0;
  for (int i = 0; i < m->n; i++) {
    const double fr = m->frame[i];
    if (fr < s->frame_first || fr > s->frame_last)
      continue;
    n++;
    const double d = hypot(m->x[RT_FIT_MK_ANKLE][i] - m->x[RT_FIT_MK_HIP][i],
                           m->y[RT_FIT_MK_ANKLE][i] - m->y[RT_FIT_MK_HIP][i]);
    if (d > dmax) {
      dmax = d;
      ik->frame_longest = (int)fr;
    }
  }
  if (!(dmax > 0.0)) {
    snprintf(err, errlen, "%s: hip and ankle markers coincide in every frame", m->path);
    return RT_FIT_EINPUT;
  }
  const double lleg = hypot(leg->knee[0] + leg->ankle[0], leg->knee[1] + leg->ankle[1]);
  /* With a straight knee the chain's hip-ankle distance is |knee + ankle|;
   * for on-axis joints (the model) that is L1 + L2. */
  ik->winter_len_cm = dmax;
  ik->scale = lleg / dmax;
  double *blk = malloc(sizeof(double) * (size_t)n * 9);
  if (!blk) {
    snprintf(err, errlen, "%s: out of memory", m->path);
    return RT_FIT_ENOMEM;
  }
  ik->t = blk;
  ik->thigh = blk + n;
  ik->knee = blk + 2 * (size_t)n;
  ik->ankle = blk + 3 * (size_t)n;
  ik->foot = blk + 4 * (size_t)n;
  ik->d_target = blk + 5 * (size_t)n;
  ik->d_ik = blk + 6 * (size_t)n;
  ik->hip_x = blk + 7 * (size_t)n;
  ik->hip_y = blk + 8 * (size_t)n;
  const double sc = ik->scale;
  int k = 0;
  for (int i = 0; i < m->n; i++) {
    const double fr = m->frame[i];
    if (fr < s->frame_first || fr > s->frame_last)
      continue;
    switch (s->timebase) {
    case RT_FIT_TIME_COLUMN: ik->t[k] = m->time_s[i] - m->time_s[i0]; break;
    case RT_FIT_TIME_RATE: ik->t[k] = (fr - s->frame_first) / s->rate_hz; break;
    default: ik->t[k] = (fr - s->frame_first) * s->period / s->frames_per_stride; break;
    }
    const double hx = sc * m->x[RT_FIT_MK_HIP][i], hy = sc * m->y[RT_FIT_MK_HIP][i];
    const double ax = sc * m->x[RT_FIT_MK_ANKLE][i], ay = sc * m->y[RT_FIT_MK_ANKLE][i];
    double d = hypot(ax - hx, ay - hy);
    ik->d_target[k] = d;
    /* Law of cosines; the knee lies in front of the hip-ankle line (it bends
     * forward), i.e. the thigh is rotated forward (CCW) from the line. */
    double dd = d;
    if (dd > L1 + L2) {
      dd = L1 + L2;
      ik->nclamped++;
    }
    if (dd < fabs(L1 - L2))
      dd = fabs(L1 - L2);
    double ca = (L1 * L1 + dd * dd - L2 * L2) / (2.0 * L1 * dd);
    ca = ca > 1.0 ? 1.0 : ca < -1.0 ? -1.0 : ca;
    const double line = ang_down(ax - hx, ay - hy);
    double th_k = line + acos(ca); /* direction hip -> knee */
    double kx = hx + L1 * sin(th_k), ky = hy - L1 * cos(th_k);
    double th_a = ang_down(ax - kx, ay - ky); /* direction knee -> ankle */
    if (mode == RT_FIT_IK_DIRECTION) {
      /* knee from the marker lines; the chain's hip->ankle line along the
       * markers' */
      const double mk = ang_down(m->x[RT_FIT_MK_ANKLE][i] - m->x[RT_FIT_MK_KNEE][i],
                                 m->y[RT_FIT_MK_ANKLE][i] - m->y[RT_FIT_MK_KNEE][i]) -
                        ang_down(m->x[RT_FIT_MK_KNEE][i] - m->x[RT_FIT_MK_HIP][i],
                                 m->y[RT_FIT_MK_KNEE][i] - m->y[RT_FIT_MK_HIP][i]);
      /* hip->ankle of our chain in the thigh-axis frame: angle from the thigh */
      const double rel = atan2(L2 * sin(mk), L1 + L2 * cos(mk));
      th_k = line - rel;
      th_a = th_k + mk;
    }
    const double thigh = th_k - off1, shank = th_a - off2;
    const double foot =
      atan2(m->y[RT_FIT_MK_TOE][i] - m->y[RT_FIT_MK_HEEL][i],
            m->x[RT_FIT_MK_TOE][i] - m->x[RT_FIT_MK_HEEL][i]) - foot_line;
    ik->thigh[k] = thigh;
    ik->knee[k] = shank - thigh;
    ik->ankle[k] = foot - shank;
    ik->foot[k] = foot;
    /* The chain's own hip-ankle distance, from the angles. */
    const double c1x = L1 * sin(thigh + off1), c1y = -L1 * cos(thigh + off1);
    const double c2x = L2 * sin(shank + off2), c2y = -L2 * cos(shank + off2);
    ik->d_ik[k] = hypot(c1x + c2x, c1y + c2y);
    ik->hip_x[k] = hx;
    ik->hip_y[k] = hy;
    k++;
  }
  ik->n = k;
  return RT_FIT_OK;
}

int rt_fit_ik_table(const rt_fit_markers *m, const rt_fit_stride *s, const rt_fit_leg *leg,
                    rt_fit_ikmode mode, int nh, rt_traj out[3], double rms[3], int *nsamples, rt_fit_ik *ikout,
                    char *err, size_t errlen)
{
  rt_fit_ik ik;
  int st = rt_fit_ik_solve(m, s, leg, mode, &ik, err, errlen);
  if (st != RT_FIT_OK)
    return st;
  const int n = ik.n;
  double *y = malloc(sizeof(double) * (size_t)(n > 0 ? n : 1) * 3);
  if (!y) {
    rt_fit_ik_free(&ik);
    snprintf(err, errlen, "%s: out of memory", m->path);
    return RT_FIT_ENOMEM;
  }
  for (int i = 0; i < n; i++) {
    y[i] = -ik.thigh[i];        /* thesis hip + = extension */
    y[n + i] = -ik.knee[i];     /* thesis knee + = flexion */
    y[2 * n + i] = ik.ankle[i]; /* ankle + = dorsiflexion */
  }
  st = span_check(m->path, s, ik.t, n, nh, err, errlen);
  for (int j = 0; j < 3 && st == RT_FIT_OK; j++) {
    st = rt_fit_fourier(n, ik.t, y + (size_t)j * n, s->period, nh, &out[j], &rms[j]);
    if (st == RT_FIT_EARG)
      snprintf(err, errlen, "%s: %d samples in frames %d..%d, a %d-harmonic fit needs %d",
               m->path, n, s->frame_first, s->frame_last, nh, 2 * nh + 1);
    else if (st != RT_FIT_OK)
      snprintf(err, errlen, "%s: fit failed (status %d)", m->path, st);
  }
  free(y);
  if (nsamples)
    *nsamples = n;
  if (ikout && st == RT_FIT_OK)
    *ikout = ik;
  else
    rt_fit_ik_free(&ik);
  return st;
}

/* ---- contact-consistent refit -------------------------------------------- */

rt_fit_events rt_fit_events_default(void)
{
  rt_fit_events e;
  e.tol = 0.109;      /* Winter: TOR at frame 70 = 0.609, so TOL = 0.109 */
  e.flat = 0.08;
  e.heel_off = 0.35;
  e.clearance = 0.015;
  e.w_contact = 30.0; /* 10: 1.1 cm residuals, heel bounce at 0.055; 100: 3 deg angle RMS, toe clearance 1.3 mm */
  return e;
}

#define CF_NGRID 100
#define CF_MAXP (3 * (2 * RT_TRAJ_MAX_HARMONICS + 1))

static void rot(double a, const double p[2], double o[2])
{
  o[0] = p[0] * cos(a) - p[1] * sin(a);
  o[1] = p[0] * sin(a) + p[1] * cos(a);
}

/* heel and toe of one leg relative to the hip, thesis angles th[3] */
static void cf_foot(const rt_fit_leg *l, const double th[3], double heel[2], double toe[2])
{
  const double a1 = -th[0], a2 = a1 - th[1], a3 = a2 + th[2];
  double k[2], a[2], h[2], t[2];
  rot(a1, l->knee, k);
  rot(a2, l->ankle, a);
  rot(a3, l->heel, h);
  rot(a3, l->toe, t);
  heel[0] = k[0] + a[0] + h[0];
  heel[1] = k[1] + a[1] + h[1];
  toe[0] = k[0] + a[0] + t[0];
  toe[1] = k[1] + a[1] + t[1];
}

static void cf_unpack(const double *x, int nh, double period, rt_traj tr[3])
{
  const int m = 2 * nh + 1;
  for (int j = 0; j < 3; j++) {
    rt_traj_init(&tr[j], nh, period, x[j * m], NULL, NULL);
    for (int k = 0; k < nh; k++) {
      tr[j].a[k] = x[j * m + 1 + 2 * k];
      tr[j].b[k] = x[j * m + 2 + 2 * k];
    }
  }
}

static double hinge(double v) { return v < 0.0 ? v : 0.0; }

/* residual vector; returns its length (r may be NULL to count); cmax = the
 * largest contact residual (m) */
static int cf_resid(const double *x, int nh, double period, const rt_fit_leg *leg,
                    const rt_fit_events *ev, int n, const double *t, const double *const y[3],
                    double *r, double *cmax)
{
  rt_traj tr[3];
  cf_unpack(x, nh, period, tr);
  int k = 0;
  for (int j = 0; j < 3; j++)
    for (int i = 0; i < n; i++) {
      double th[3];
      rt_traj_eval(&tr[j], t[i], th);
      if (r)
        r[k] = th[0] - y[j][i];
      k++;
    }
  const double w = ev->w_contact;
  double dx0 = 0.0, dxp = 0.0, cm = 0.0;
  for (int g = 0; g < CF_NGRID; g++) {
    const double p = 0.5 * g / CF_NGRID;
    double ar[3], al[3], rh[2], rt[2], lh[2], lt[2];
    for (int j = 0; j < 3; j++) {
      double th[3];
      rt_traj_eval(&tr[j], p * period, th);
      ar[j] = th[0];
      rt_traj_eval(&tr[j], (p + 0.5) * period, th);
      al[j] = th[0];
    }
    cf_foot(leg, ar, rh, rt);
    cf_foot(leg, al, lh, lt);
    const double floor_y = p < ev->heel_off ? rh[1] : rt[1];
    double e[6];
    int ne = 0;
    /* double support: heel and opposite toe level and not sliding apart */
    if (p <= ev->tol) {
      e[ne++] = rh[1] - lt[1];
      const double dx = rh[0] - lt[0];
      if (g == 0)
        dx0 = dx;
      e[ne++] = g == 0 ? 0.0 : dx - dxp;
      dxp = dx;
      (void)dx0;
      e[ne++] = hinge(rt[1] - floor_y);
      e[ne++] = hinge(lh[1] - floor_y);
    } else {
      const double c = (p > ev->tol + 0.05 && p < 0.45) ? ev->clearance : 0.0;
      e[ne++] = hinge(fmin(lh[1], lt[1]) - floor_y - c);
      e[ne++] = p < ev->heel_off ? hinge(rt[1] - floor_y) : hinge(rh[1] - floor_y);
    }
    if (p >= ev->flat && p <= ev->heel_off)
      e[ne++] = rh[1] - rt[1];
    else if (p < ev->flat)
      e[ne++] = hinge(rt[1] - rh[1]);
    for (int q = 0; q < ne; q++) {
      cm = fmax(cm, fabs(e[q]));
      if (r)
        r[k] = w * e[q];
      k++;
    }
  }
  /* pad to a fixed length (the branch counts are fixed by the grid) */
  if (cmax)
    *cmax = cm;
  return k;
}

int rt_fit_consistent(const rt_fit_leg *leg, const rt_fit_events *ev, int n, const double *t,
                      const double *const yref[3], const rt_traj in[3], rt_traj out[3],
                      double stats[2])
{
  const int nh = in[0].nh;
  const double period = in[0].period;
  if (nh < 1 || in[1].nh != nh || in[2].nh != nh || n < 1)
    return RT_FIT_EARG;
  const int m = 2 * nh + 1, np = 3 * m;
  double x[CF_MAXP], xn[CF_MAXP];
  for (int j = 0; j < 3; j++) {
    x[j * m] = in[j].c0;
    for (int k = 0; k < nh; k++) {
      x[j * m + 1 + 2 * k] = in[j].a[k];
      x[j * m + 2 + 2 * k] = in[j].b[k];
    }
  }
  const int M = cf_resid(x, nh, period, leg, ev, n, t, yref, NULL, NULL);
  double *r = malloc(sizeof(double) * (size_t)M * (size_t)(np + 2));
  if (!r)
    return RT_FIT_ENOMEM;
  double *rn = r + M, *J = r + 2 * (size_t)M;
  double A[CF_MAXP * CF_MAXP], gv[CF_MAXP], d[CF_MAXP];
  double lam = 1e-3, cmax = 0.0;
  cf_resid(x, nh, period, leg, ev, n, t, yref, r, &cmax);
  double f = 0.0;
  for (int i = 0; i < M; i++)
    f += r[i] * r[i];
  for (int it = 0; it < 200; it++) {
    for (int c = 0; c < np; c++) {
      memcpy(xn, x, sizeof(double) * (size_t)np);
      const double h = 1e-7;
      xn[c] += h;
      cf_resid(xn, nh, period, leg, ev, n, t, yref, J + (size_t)c * M, NULL);
      for (int i = 0; i < M; i++)
        J[(size_t)c * M + i] = (J[(size_t)c * M + i] - r[i]) / h;
    }
    for (int a = 0; a < np; a++) {
      double s = 0.0;
      for (int i = 0; i < M; i++)
        s += J[(size_t)a * M + i] * r[i];
      gv[a] = s;
      for (int b = 0; b <= a; b++) {
        double q = 0.0;
        for (int i = 0; i < M; i++)
          q += J[(size_t)a * M + i] * J[(size_t)b * M + i];
        A[a * np + b] = A[b * np + a] = q;
      }
    }
    int improved = 0;
    for (int tries = 0; tries < 20 && !improved; tries++) {
      /* (A + lam diag A) d = -g, Cholesky */
      double L[CF_MAXP * CF_MAXP];
      int ok = 1;
      for (int a = 0; a < np && ok; a++)
        for (int b = 0; b <= a; b++) {
          double s = A[a * np + b] + (a == b ? lam * (A[a * np + a] + 1e-12) : 0.0);
          for (int c = 0; c < b; c++)
            s -= L[a * np + c] * L[b * np + c];
          if (a == b) {
            if (!(s > 0.0)) {
              ok = 0;
              break;
            }
            L[a * np + a] = sqrt(s);
          } else {
            L[a * np + b] = s / L[b * np + b];
          }
        }
      if (!ok) {
        lam *= 10.0;
        continue;
      }
      for (int a = 0; a < np; a++) {
        double s = -gv[a];
        for (int c = 0; c < a; c++)
          s -= L[a * np + c] * d[c];
        d[a] = s / L[a * np + a];
      }
      for (int a = np - 1; a >= 0; a--) {
        double s = d[a];
        for (int c = a + 1; c < np; c++)
          s -= L[c * np + a] * d[c];
        d[a] = s / L[a * np + a];
      }
      for (int a = 0; a < np; a++)
        xn[a] = x[a] + d[a];
      double cm2 = 0.0;
      cf_resid(xn, nh, period, leg, ev, n, t, yref, rn, &cm2);
      double fn = 0.0;
      for (int i = 0; i < M; i++)
        fn += rn[i] * rn[i];
      if (fn < f) {
        const double rel = (f - fn) / f;
        memcpy(x, xn, sizeof(double) * (size_t)np);
        memcpy(r, rn, sizeof(double) * (size_t)M);
        f = fn;
        cmax = cm2;
        lam = fmax(lam / 3.0, 1e-9);
        improved = rel > 1e-10 ? 1 : 2;
      } else {
        lam *= 4.0;
      }
    }
    if (improved != 1)
      break;
  }
  cf_unpack(x, nh, period, out);
  if (stats) {
    double sa = 0.0;
    for (int i = 0; i < 3 * n; i++)
      sa += r[i] * r[i];
    stats[0] = sqrt(sa / (3 * n));
    stats[1] = cmax;
  }
  free(r);
  return RT_FIT_OK;
}
