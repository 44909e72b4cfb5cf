/* peer_plot.h — the work-precision figure (log-log PNG): PLplot with its
 * cairo driver when built with PLplot, else a gnuplot script run through
 * gnuplot when it is on the PATH. */
#ifndef PEER_PLOT_H
#define PEER_PLOT_H

#include <stddef.h>

#define PEER_PLOT_MAXP 16

typedef struct peer_plot_series {
  char name[40];
  int n;
  double x[PEER_PLOT_MAXP], y[PEER_PLOT_MAXP];
} peer_plot_series;

/* Returns 0, or -1 with a message in err (no plotter available, ...). */
int peer_plot_loglog(const char *png, const char *title, const char *xlabel,
                     const char *ylabel, const peer_plot_series *s, int ns, char *err,
                     size_t errlen);

#endif
