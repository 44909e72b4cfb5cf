/* plot_gait.c — PLplot figures (see plot_gait.h). */
#include "plot_gait.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <plplot/plplot.h>

#include "gu_util.h"

/* Palette: index 0 is the white background, 1 black (axes, reference), then
 * the curve colours. */
static const int PAL[10][3] = {
  {255, 255, 255}, {0, 0, 0},     {31, 119, 180}, {214, 39, 40}, {44, 160, 44},
  {255, 127, 14},  {148, 103, 189}, {140, 86, 75}, {127, 127, 127}, {23, 190, 207}};
static const char *const PAL_CSS[8] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                       "#9467bd", "#8c564b", "#7f7f7f", "#17becf"};

const char *plot_color_name(int c)
{
  return PAL_CSS[((c % 8) + 8) % 8];
}

static int col_index(int c)
{
  return 2 + ((c % 8) + 8) % 8;
}

/* Keep PLplot's messages off the terminal while it draws. */
typedef struct quiet {
  int saved1, saved2;
} quiet;

static void quiet_begin(quiet *q)
{
  fflush(stdout);
  fflush(stderr);
  q->saved1 = dup(1);
  q->saved2 = dup(2);
  int nul = open("/dev/null", O_WRONLY);
  if (nul >= 0) {
    dup2(nul, 1);
    dup2(nul, 2);
    close(nul);
  }
}

static void quiet_end(quiet *q)
{
  fflush(stdout);
  fflush(stderr);
  if (q->saved1 >= 0) {
    dup2(q->saved1, 1);
    close(q->saved1);
  }
  if (q->saved2 >= 0) {
    dup2(q->saved2, 2);
    close(q->saved2);
  }
}

/* 0, or -1 with the reason in err (naming path, the file tmp is put in) */
static int begin(const char *tmp, int width, int height, const char *path, char *err,
                 size_t errlen)
{
  /* PLplot exits the process when it cannot open its file (plOpenFile ->
     plexit): the file is made here first, so an unwritable directory is a
     message naming it, not a silent exit */
  gu_tmp_register(tmp); /* removed by an interrupt (gu_cleanup_arm), made or not */
  const int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
  if (fd < 0) {
    gu_tmp_unregister(tmp);
    snprintf(err, errlen, "%s: cannot write: %s", path, strerror(errno));
    return -1;
  }
  close(fd);
  PLINT strm;
  plmkstrm(&strm);
  if (strm < 0) {
    unlink(tmp);
    gu_tmp_unregister(tmp);
    snprintf(err, errlen, "%s: PLplot could not open a stream", path);
    return -1;
  }
  plsdev("pngcairo");
  plsfnam(tmp);
  plspage(0, 0, width, height, 0, 0);
  plscmap0n(16);
  for (int i = 0; i < 10; i++)
    plscol0(i, PAL[i][0], PAL[i][1], PAL[i][2]);
  plinit();
  plfontld(1);
  return 0;
}

/* PLplot's file, checked whole and put in place (gu_png_install). */
static int finish(const char *tmp, const char *path, char *err, size_t errlen)
{
  plend1();
  const int rc = gu_png_install(tmp, path, err, errlen); /* removes tmp */
  gu_tmp_unregister(tmp);
  return rc;
}

static void tmp_name(char *tmp, size_t n, const char *path)
{
  /* not ending in .png: a run killed outright leaves nothing a *.png glob
     takes for a figure (gu_clean_stale_tmp removes it) */
  snprintf(tmp, n, "%s.plot.tmp.%ld", path, (long)getpid());
}

static void range(const plot_panel *p, double *x0, double *x1, double *y0, double *y1)
{
  *x0 = INFINITY, *x1 = -INFINITY, *y0 = INFINITY, *y1 = -INFINITY;
  for (int c = 0; c < p->ncurve; c++) {
    const plot_curve *cv = &p->c[c];
    for (int i = 0; i < cv->n; i++) {
      const double ys[3] = {cv->y[i], cv->lo ? cv->lo[i] : NAN, cv->hi ? cv->hi[i] : NAN};
      if (!isfinite(cv->x[i]))
        continue;
      for (int k = 0; k < 3; k++)
        if (isfinite(ys[k])) {
          *y0 = fmin(*y0, ys[k]);
          *y1 = fmax(*y1, ys[k]);
          *x0 = fmin(*x0, cv->x[i]);
          *x1 = fmax(*x1, cv->x[i]);
        }
    }
  }
  if (p->fix_x) {
    *x0 = p->xmin;
    *x1 = p->xmax;
  }
  if (!isfinite(*x0)) {
    *x0 = 0, *x1 = 1;
  }
  if (!isfinite(*y0)) {
    *y0 = -1, *y1 = 1;
  }
  if (*y1 - *y0 < 1e-9) {
    const double m = fmax(1.0, fabs(*y0)) * 0.05;
    *y0 -= m;
    *y1 += m;
  }
  const double pad = 0.06 * (*y1 - *y0);
  *y0 -= pad;
  *y1 += pad;
}

/* Draw a polyline skipping non-finite points. */
static void line_finite(int n, const double *x, const double *y)
{
  PLFLT bx[1024], by[1024];
  int k = 0;
  for (int i = 0; i <= n; i++) {
    const int ok = i < n && isfinite(x[i]) && isfinite(y[i]);
    if (ok) {
      bx[k] = x[i];
      by[k] = y[i];
      k++;
    }
    if ((!ok || k == 1024) && k > 0) {
      if (k > 1)
        plline(k, bx, by);
      if (k == 1024) {
        bx[0] = bx[k - 1];
        by[0] = by[k - 1];
        k = 1;
      } else
        k = 0;
    }
  }
}

/* A reference curve (Winter's data) as a dotted line: a dot at each of its
 * samples (70 per stride), black, which neither our solid curves nor the
 * dashed bands look like at any resolution (a PLplot dash pattern of dots
 * merged into a solid line in the PNGs). */
#define REF_DOT "\xe2\x80\xa2" /* U+2022 bullet */
static void dots(int n, const double *x, const double *y)
{
  for (int i = 0; i < n; i++)
    if (isfinite(x[i]) && isfinite(y[i])) {
      PLFLT xx = x[i], yy = y[i];
      plstring(1, &xx, &yy, REF_DOT);
    }
}

static void panel(const plot_panel *p)
{
  double x0, x1, y0, y1;
  range(p, &x0, &x1, &y0, &y1);
  plwind(x0, x1, y0, y1);
  plcol0(1);
  pllsty(1);
  plwidth(1.0);
  plbox("bcnstg", 0, 0, "bcnstvg", 0, 0);
  pllab(p->xlabel ? p->xlabel : "", p->ylabel ? p->ylabel : "", p->title ? p->title : "");
  for (int c = 0; c < p->ncurve; c++) {
    const plot_curve *cv = &p->c[c];
    if (cv->style == PLOT_REFERENCE) {
      plcol0(1);
      dots(cv->n, cv->x, cv->y);
      continue;
    }
    if (cv->style == PLOT_MARKERS) {
      plcol0(1);
      for (int i = 0; i < cv->n; i++)
        if (isfinite(cv->x[i]) && isfinite(cv->y[i])) {
          PLFLT xx = cv->x[i], yy = cv->y[i];
          plpoin(1, &xx, &yy, 4);
        }
      continue;
    }
    plcol0(col_index(cv->color));
    if (cv->lo && cv->hi) {
      plwidth(1.0);
      pllsty(2);
      line_finite(cv->n, cv->x, cv->lo);
      line_finite(cv->n, cv->x, cv->hi);
    }
    pllsty(1);
    plwidth(2.0);
    line_finite(cv->n, cv->x, cv->y);
  }
  plwidth(1.0);
  pllsty(1);
  if (!p->legend)
    return;
  int nl = 0;
  PLINT opt[PLOT_MAXCURVE + 1], tcol[PLOT_MAXCURVE + 1], lcol[PLOT_MAXCURVE + 1],
      lsty[PLOT_MAXCURVE + 1], scol[PLOT_MAXCURVE + 1], snum[PLOT_MAXCURVE + 1];
  PLFLT lw[PLOT_MAXCURVE + 1], ssc[PLOT_MAXCURVE + 1];
  const char *txt[PLOT_MAXCURVE + 1], *sym[PLOT_MAXCURVE + 1];
  int band_col = -1;    /* the colour of the first banded curve */
  double band_max = 0;  /* the widest band's half-width, in the axis's unit */
  for (int c = 0; c < p->ncurve; c++) {
    const plot_curve *cv = &p->c[c];
    if (cv->lo && cv->hi) {
      if (band_col < 0)
        band_col = col_index(cv->color);
      for (int i = 0; i < cv->n; i++)
        if (isfinite(cv->hi[i]) && isfinite(cv->lo[i]))
          band_max = fmax(band_max, 0.5 * (cv->hi[i] - cv->lo[i]));
    }
    if (!cv->label)
      continue;
    opt[nl] = cv->style == PLOT_SOLID ? PL_LEGEND_LINE : PL_LEGEND_SYMBOL;
    tcol[nl] = 1;
    lcol[nl] = cv->style == PLOT_SOLID ? col_index(cv->color) : 1;
    lsty[nl] = 1;
    lw[nl] = 2.0;
    scol[nl] = 1;
    ssc[nl] = 1.0;
    snum[nl] = cv->style == PLOT_REFERENCE ? 3 : 1; /* a row of dots */
    sym[nl] = cv->style == PLOT_REFERENCE ? REF_DOT
                                          : "\xe2\x97\x8b"; /* U+25CB, plpoin's symbol 4 */
    txt[nl] = cv->label;
    nl++;
  }
  char band_txt[64];
  if (band_col >= 0 && nl < PLOT_MAXCURVE + 1) {
    /* the bands are often thinner than the mean's line: their width said */
    snprintf(band_txt, sizeof band_txt, "\xc2\xb1" "1 SD (dashed) \xe2\x89\xa4 %.2g", band_max);
    opt[nl] = PL_LEGEND_LINE;
    tcol[nl] = 1;
    lcol[nl] = band_col;
    lsty[nl] = 2;
    lw[nl] = 1.0;
    scol[nl] = 1;
    ssc[nl] = 1.0;
    snum[nl] = 1;
    sym[nl] = "";
    txt[nl] = band_txt;
    nl++;
  }
  if (!nl)
    return;
  PLFLT lwid, lhei;
  pllegend(&lwid, &lhei, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_OUTSIDE | PL_POSITION_RIGHT, 0.03, 0.0, 0.08, 0, 1, 1,
           0, 0, nl, opt, 0.5, 0.6, 1.8, 0.0, tcol, txt, NULL, NULL, NULL, NULL, lcol, lsty, lw,
           scol, ssc, snum, sym);
}

int plot_figure_png(const plot_figure *fig, const char *path, char *err, size_t errlen)
{
  char tmp[1100];
  tmp_name(tmp, sizeof tmp, path);
  quiet q;
  quiet_begin(&q);
  if (begin(tmp, fig->width > 0 ? fig->width : 1400, fig->height > 0 ? fig->height : 900, path,
            err, errlen)) {
    quiet_end(&q);
    return -1;
  }
  pladv(0);
  /* layout in normalised device coordinates: a title band on top and a
     legend column on the right; gaps in pixels so that labels never overlap */
  const int W = fig->width > 0 ? fig->width : 1400, H = fig->height > 0 ? fig->height : 900;
  const double top = 1.0 - 95.0 / H, bottom = 0.0, left = 0.0, right = 0.78;
  const double cw = (right - left) / fig->ncol, rh = (top - bottom) / fig->nrow;
  const double gl = 115.0 / W, gr = 15.0 / W, gb = 100.0 / H, gt = 48.0 / H;
  plschr(0, 0.7);
  for (int i = 0; i < fig->npanel && i < fig->nrow * fig->ncol; i++) {
    const int r = i / fig->ncol, c = i % fig->ncol;
    plvpor(left + c * cw + gl, left + (c + 1) * cw - gr, top - (r + 1) * rh + gb,
           top - r * rh - gt);
    panel(&fig->p[i]);
  }
  plvpor(0.0, 1.0, 0.0, 1.0);
  plwind(0.0, 1.0, 0.0, 1.0);
  plcol0(1);
  plschr(0, 1.0);
  plptex(0.5, 1.0 - 35.0 / H, 1.0, 0.0, 0.5, fig->title ? fig->title : "");
  if (fig->subtitle) {
    plschr(0, 0.65);
    plptex(0.5, 1.0 - 65.0 / H, 1.0, 0.0, 0.5, fig->subtitle);
  }
  int rc = finish(tmp, path, err, errlen);
  quiet_end(&q);
  return rc;
}

int plot_sticks_png(const char *path, const char *title, const char *subtitle, int nframe,
                    int nseg, const double *seg, const int *side, const double *xref,
                    const double *tlabel, double spacing, int width, int height, char *err,
                    size_t errlen)
{
  char tmp[1100];
  tmp_name(tmp, sizeof tmp, path);
  double x0 = INFINITY, x1 = -INFINITY, y0 = 0.0, y1 = -INFINITY;
  for (int f = 0; f < nframe; f++)
    for (int s = 0; s < nseg; s++)
      for (int e = 0; e < 2; e++) {
        const double x = seg[(f * nseg + s) * 4 + 2 * e] - xref[f] + f * spacing;
        const double y = seg[(f * nseg + s) * 4 + 2 * e + 1];
        if (isfinite(x) && isfinite(y)) {
          x0 = fmin(x0, x);
          x1 = fmax(x1, x);
          y0 = fmin(y0, y);
          y1 = fmax(y1, y);
        }
      }
  if (!isfinite(x0) || !isfinite(y1)) {
    snprintf(err, errlen, "%s: no finite segment coordinates", path);
    return -1;
  }
  quiet q;
  quiet_begin(&q);
  if (width <= 0)
    width = 1800;
  if (height <= 0) {
    /* equal scales: the height that fits the data at the width's scale */
    const double sx = (x1 - x0 + 0.2) / (0.91 * width);
    height = (int)((y1 - y0 + 0.25) / sx + 120.0);
    if (height < 300)
      height = 300;
    if (height > 1400)
      height = 1400;
  }
  if (begin(tmp, width, height, path, err, errlen)) {
    quiet_end(&q);
    return -1;
  }
  pladv(0);
  plschr(0, 0.9);
  plvpor(0.07, 0.98, 45.0 / height, 1.0 - 75.0 / height);
  /* equal scales: widen the window to the viewport's aspect */
  const double pw = 0.91 * width, ph = height - 120.0;
  double wx0 = x0 - 0.1, wx1 = x1 + 0.1, wy0 = y0 - 0.05, wy1 = y1 + 0.2;
  const double sx = (wx1 - wx0) / pw, sy = (wy1 - wy0) / ph;
  if (sx > sy) {
    const double extra = sx * ph - (wy1 - wy0);
    wy1 += extra;
  } else {
    const double extra = sy * pw - (wx1 - wx0);
    wx0 -= extra / 2;
    wx1 += extra / 2;
  }
  plwind(wx0, wx1, wy0, wy1);
  plcol0(1);
  plbox("bc", 0, 0, "bcnstv", 0, 0);
  pllab("", "height, m", "");
  plcol0(8);
  PLFLT gx[2] = {wx0, wx1}, gy[2] = {0.0, 0.0};
  plline(2, gx, gy);
  for (int f = 0; f < nframe; f++) {
    for (int s = 0; s < nseg; s++) {
      const double *sg = seg + (size_t)(f * nseg + s) * 4;
      PLFLT lx[2] = {sg[0] - xref[f] + f * spacing, sg[2] - xref[f] + f * spacing};
      PLFLT ly[2] = {sg[1], sg[3]};
      if (!isfinite(lx[0]) || !isfinite(lx[1]) || !isfinite(ly[0]) || !isfinite(ly[1]))
        continue;
      plcol0(side[s] > 0 ? col_index(1) : side[s] < 0 ? col_index(0) : 1);
      plwidth(side[s] == 0 ? 3.0 : 2.0);
      plline(2, lx, ly);
    }
    if (tlabel) {
      char lab[32];
      snprintf(lab, sizeof lab, "%.1f s", tlabel[f]);
      plcol0(1);
      plschr(0, 0.8);
      plptex(f * spacing, y1 + 0.07, 1.0, 0.0, 0.5, lab);
      plschr(0, 0.9);
    }
  }
  plwidth(1.0);
  plvpor(0.0, 1.0, 0.0, 1.0);
  plwind(0.0, 1.0, 0.0, 1.0);
  plcol0(1);
  plschr(0, 1.3);
  plschr(0, 1.0);
  plptex(0.5, 1.0 - 30.0 / height, 1.0, 0.0, 0.5, title ? title : "");
  plschr(0, 0.7);
  if (subtitle)
    plptex(0.5, 1.0 - 60.0 / height, 1.0, 0.0, 0.5, subtitle);
  plptex(0.5, 12.0 / height, 1.0, 0.0, 0.5,
         "right leg red, left leg blue, trunk black; snapshots spread apart for legibility");
  int rc = finish(tmp, path, err, errlen);
  quiet_end(&q);
  return rc;
}
