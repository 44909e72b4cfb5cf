/* plot_gait.h — the study's figures as PNG files, drawn with PLplot's cairo
 * PNG driver (pngcairo).
 *
 * A figure is a grid of panels; a panel holds curves.  A curve may carry a
 * +-1 SD band (drawn as dashed lines of its colour, as the thesis's figures
 * do); a reference curve (Winter's data) is drawn dotted black.  Every file is
 * drawn under a temporary name and renamed into place only when complete;
 * PLplot's own messages are kept off stdout/stderr while it draws.
 *
 * Not thread-safe (PLplot keeps per-process stream state): call from one
 * thread.
 */
#ifndef PLOT_GAIT_H
#define PLOT_GAIT_H

#include <stddef.h>

#define PLOT_MAXCURVE 12
#define PLOT_MAXPANEL 12

typedef enum plot_style {
  PLOT_SOLID = 0,      /* mean, solid, with dashed +-SD lines when lo/hi given */
  PLOT_REFERENCE = 1,  /* published data: dotted, black */
  PLOT_MARKERS = 2     /* points with markers, no line (sparse reference data) */
} plot_style;

typedef struct plot_curve {
  int n;
  const double *x, *y;   /* [n] */
  const double *lo, *hi; /* [n] or NULL: band (mean - SD, mean + SD) */
  int color;             /* 0..7: palette index (plot_color_name) */
  plot_style style;
  const char *label;     /* legend text, NULL: not in the legend */
} plot_curve;

typedef struct plot_panel {
  const char *title, *xlabel, *ylabel; /* labels carry units */
  int ncurve;
  plot_curve c[PLOT_MAXCURVE];
  int legend;                          /* 1: draw the legend in this panel */
  int fix_x;                           /* 1: x range [xmin, xmax] as given */
  double xmin, xmax;
} plot_panel;

typedef struct plot_figure {
  const char *title;                   /* figure title (top line) */
  const char *subtitle;                /* second line, e.g. "initial gait, 5 strides" */
  int nrow, ncol;
  int npanel;
  plot_panel p[PLOT_MAXPANEL];
  int width, height;                   /* pixels */
} plot_figure;

/* Draw fig into path (PNG).  Returns 0, or -1 with a message in err. */
int plot_figure_png(const plot_figure *fig, const char *path, char *err, size_t errlen);

/* Stick-figure strip: nframe snapshots, each nseg segments (x0 y0 x1 y1, m)
 * with side[s] (1 right, -1 left, 0 trunk) colouring; snapshots are spread
 * horizontally by `spacing` m after subtracting each frame's xref. */
int plot_sticks_png(const char *path, const char *title, const char *subtitle, int nframe,
                    int nseg, const double *seg, const int *side, const double *xref,
                    const double *tlabel, double spacing, int width, int height, char *err,
                    size_t errlen);

const char *plot_color_name(int c); /* the palette, as CSS colours (report legend) */

#endif
