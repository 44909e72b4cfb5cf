/* gu_progress.c — the progress line of long work (gu_progress.h). */
#include "gu_progress.h"

#include <math.h>
#include <string.h>

#include "gu_util.h"

void gu_fmt_duration(double sec, char *buf, size_t len)
{
  if (!isfinite(sec) || sec < 0)
    snprintf(buf, len, "?");
  else if (sec < 90)
    snprintf(buf, len, "%.0fs", sec);
  else if (sec < 5400)
    snprintf(buf, len, "%.0fm%02.0fs", floor(sec / 60), floor(fmod(sec, 60)));
  else
    snprintf(buf, len, "%.0fh%02.0fm", floor(sec / 3600), fmod(floor(sec / 60), 60));
}

void gu_progress_start_on(gu_progress *p, FILE *f, const char *label, const char *unit)
{
  memset(p, 0, sizeof *p);
  p->f = f;
  snprintf(p->label, sizeof p->label, "%s", label ? label : "");
  snprintf(p->unit, sizeof p->unit, "%s", unit ? unit : "");
  p->t0 = gu_now();
  p->next = p->t0 + 0.5;   /* work done within half a second shows nothing */
  p->interval = 0.1;
}

void gu_progress_start(gu_progress *p, const char *label, const char *unit)
{
  gu_progress_start_on(p, gu_stderr_is_tty() ? stderr : NULL, label, unit);
}

int gu_progress_due(const gu_progress *p) { return p->f && gu_now() >= p->next; }

void gu_progress_update(gu_progress *p, double done, double total, const char *extra)
{
  if (!p->f)
    return;
  const double now = gu_now();
  if (now < p->next)
    return;
  p->next = now + p->interval;
  const double el = now - p->t0;
  const double rate = el > 0 ? done / el : 0;
  char left[32];
  if (done >= total)
    snprintf(left, sizeof left, "0s");
  else if (done > 0 && el > 0)
    gu_fmt_duration((total - done) / rate, left, sizeof left);
  else
    snprintf(left, sizeof left, "?");
  /* whole numbers print without decimals, simulated seconds with two */
  const int whole = done == floor(done) && total == floor(total);
  char line[256];
  int w = snprintf(line, sizeof line, "%s: %.*f/%.*f %s  %.*f/s  ~%s left%s%s", p->label,
                   whole ? 0 : 2, done, whole ? 0 : 2, total, p->unit, rate < 100 ? 1 : 0, rate,
                   left, extra ? "  " : "", extra ? extra : "");
  if (w < 0)
    return;
  if (w >= (int)sizeof line)
    w = (int)sizeof line - 1;
  /* pad over the rest of a longer previous line */
  fprintf(p->f, "\r%s%*s", line, p->width > w ? p->width - w : 0, "");
  fflush(p->f);
  p->width = w;
}

void gu_progress_end(gu_progress *p)
{
  if (!p->f)
    return;
  if (p->width > 0) {
    fprintf(p->f, "\r%*s\r", p->width, "");
    fflush(p->f);
  }
  p->width = 0;
  p->f = NULL;
}

void gu_progress_count(void *p, int done, int total)
{
  gu_progress_update(p, done, total, NULL);
}
