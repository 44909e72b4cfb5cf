/* peer_plot.c — work-precision PNG (see peer_plot.h). */
#include "peer_plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "gu_util.h"

#ifdef GAIT_HAVE_PLPLOT
#include <plplot.h>

int peer_plot_loglog(const char *png, const char *title, const char *xlabel,
                     const char *ylabel, const peer_plot_series *s, int ns, char *err,
                     size_t errlen)
{
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (int i = 0; i < ns; i++)
    for (int k = 0; k < s[i].n; k++) {
      x0 = fmin(x0, log10(s[i].x[k]));
      x1 = fmax(x1, log10(s[i].x[k]));
      y0 = fmin(y0, log10(s[i].y[k]));
      y1 = fmax(y1, log10(s[i].y[k]));
    }
  if (!(x1 >= x0) || !(y1 >= y0)) {
    snprintf(err, errlen, "nothing to plot");
    return -1;
  }
  x0 = floor(x0), x1 = ceil(x1) + (x1 == ceil(x1));
  y0 = floor(y0), y1 = ceil(y1) + (y1 == ceil(y1));
  /* 12 distinguishable colours (palette entries 1..12), a marker per
     series, dashed lines for difference-quotient variants; the legend in
     a column right of the axes */
  static const unsigned char rgb[12][3] = {
    {214, 39, 40}, {31, 119, 180}, {44, 160, 44}, {255, 127, 14}, {148, 103, 189},
    {140, 86, 75}, {227, 119, 194}, {23, 190, 207}, {188, 189, 34}, {127, 127, 127},
    {0, 0, 128}, {128, 0, 0}};
  static const int marker[] = {4, 6, 7, 12, 13, 5, 2, 3, 11, 14, 16, 17};
  char tmp[1100]; /* written whole or not at all (gu_png_install) */
  snprintf(tmp, sizeof tmp, "%s.plot.tmp.%ld", png, (long)getpid());
  plsdev("pngcairo");
  plsfnam(tmp);
  plspage(0, 0, 1200, 750, 0, 0);
  plscolbg(255, 255, 255);
  plinit();
  for (int c = 0; c < 12; c++)
    plscol0(c + 1, rgb[c][0], rgb[c][1], rgb[c][2]);
  plscol0(15, 0, 0, 0);
  plcol0(15);
  pladv(0);
  plvpor(0.11, 0.65, 0.1, 0.9);
  plwind(x0, x1, y0, y1);
  plbox("bcnstl", 0, 0, "bcnstvl", 0, 0);
  pllab(xlabel, ylabel, title);
  for (int i = 0; i < ns; i++) {
    PLFLT xs[PEER_PLOT_MAXP], ys[PEER_PLOT_MAXP];
    for (int k = 0; k < s[i].n; k++) {
      xs[k] = log10(s[i].x[k]);
      ys[k] = log10(s[i].y[k]);
    }
    plcol0(1 + i % 12);
    plwidth(2.0);
    pllsty(strstr(s[i].name, "DQ") ? 3 : 1);
    if (s[i].n > 1)
      plline(s[i].n, xs, ys);
    pllsty(1);
    plpoin(s[i].n, xs, ys, marker[i % 12]);
  }
  /* legend */
  plvpor(0.66, 0.99, 0.1, 0.9);
  plwind(0, 1, 0, 1);
  plschr(0, 0.8);
  for (int i = 0; i < ns; i++) {
    PLFLT lx[2] = {0.02, 0.12}, ly[2];
    ly[0] = ly[1] = 0.97 - 0.055 * i;
    PLFLT mx = 0.07, my = ly[0];
    plcol0(1 + i % 12);
    plwidth(2.0);
    pllsty(strstr(s[i].name, "DQ") ? 3 : 1);
    plline(2, lx, ly);
    pllsty(1);
    plpoin(1, &mx, &my, marker[i % 12]);
    plcol0(15);
    plptex(0.15, ly[0], 1, 0, 0, s[i].name);
  }
  plend();
  return gu_png_install(tmp, png, err, errlen);
}

#else

int peer_plot_loglog(const char *png, const char *title, const char *xlabel,
                     const char *ylabel, const peer_plot_series *s, int ns, char *err,
                     size_t errlen)
{
  char dat[1100], gp[1100];
  snprintf(dat, sizeof dat, "%s.dat", png);
  snprintf(gp, sizeof gp, "%s.gp", png);
  FILE *f = fopen(dat, "w"), *g = fopen(gp, "w");
  if (!f || !g) {
    if (f)
      fclose(f);
    if (g)
      fclose(g);
    snprintf(err, errlen, "cannot write %s", dat);
    return -1;
  }
  for (int i = 0; i < ns; i++) {
    for (int k = 0; k < s[i].n; k++)
      fprintf(f, "%.6g %.6g\n", s[i].x[k], s[i].y[k]);
    fprintf(f, "\n\n");
  }
  fclose(f);
  fprintf(g, "set terminal png size 1000,700\nset output '%s'\nset logscale xy\n"
             "set title '%s'\nset xlabel '%s'\nset ylabel '%s'\nset key outside\nplot ",
          png, title, xlabel, ylabel);
  for (int i = 0; i < ns; i++)
    fprintf(g, "%s'%s' index %d with linespoints title '%s'", i ? ", " : "", dat, i, s[i].name);
  fprintf(g, "\n");
  fclose(g);
  char cmd[2400];
  snprintf(cmd, sizeof cmd, "gnuplot '%s' 2>/dev/null", gp);
  if (system(cmd) != 0) {
    snprintf(err, errlen, "no PLplot at build time and gnuplot failed or is missing "
                          "(data in %s)", dat);
    return -1;
  }
  return 0;
}
#endif
