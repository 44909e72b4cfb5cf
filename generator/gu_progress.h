/* gu_progress.h — the progress line of long work.
 *
 * One line on stderr, rewritten in place ("\r"), at most ten times a second
 * and first after half a second (quick work shows nothing):
 *
 *   muscles (ipopt): 812/1001 samples  80.7/s  ~2s left
 *
 * with the rate and the time left measured from the start.  It is shown only
 * when the stream is a terminal (gu_progress_start), so logs and pipes stay
 * quiet; gu_progress_end clears it.  Tests drive it on a file with
 * gu_progress_start_on. */
#ifndef GU_PROGRESS_H
#define GU_PROGRESS_H

#include <stdio.h>

typedef struct gu_progress {
  FILE *f;            /* NULL: off */
  char label[48];
  char unit[32];
  double t0, next;    /* start, earliest next redraw (gu_now; tests set next = 0) */
  int width;          /* characters of the last line drawn, to clear it */
  double interval;    /* seconds between redraws (0.1; tests set 0: every update) */
} gu_progress;

/* On stderr when it is a terminal, off otherwise. */
void gu_progress_start(gu_progress *p, const char *label, const char *unit);
/* On the given stream (NULL: off), whatever it is. */
void gu_progress_start_on(gu_progress *p, FILE *f, const char *label, const char *unit);
/* done of total units so far; extra (may be NULL) is appended to the line. */
void gu_progress_update(gu_progress *p, double done, double total, const char *extra);
/* The same as a callback taking the line as void * (rt_musc's per-leg hook). */
void gu_progress_count(void *p, int done, int total);
/* 1 when an update now would redraw (on, and the throttle allows): for a
 * caller whose extra text costs something to format. */
int gu_progress_due(const gu_progress *p);
/* Clear the line (nothing when off). */
void gu_progress_end(gu_progress *p);

/* A duration for people: "7s", "12m05s", "3h20m"; "?" when not finite or < 0. */
void gu_fmt_duration(double sec, char *buf, size_t len);

#endif
