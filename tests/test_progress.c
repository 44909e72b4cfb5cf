/* test_progress.c — the progress line (generator/gu_progress.h): its text,
 * rate and time left against the test's own clock readings, the redraw
 * throttle, the first-draw delay, clearing, and the duration format. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "gu_progress.h"
#include "gu_util.h"
#include "test_check.h"

/* everything written to f so far, NUL-terminated (static buffer) */
static const char *contents(FILE *f)
{
  static char buf[4096];
  fflush(f);
  long n = ftell(f);
  rewind(f);
  size_t got = fread(buf, 1, n > 0 && n < (long)sizeof buf ? (size_t)n : sizeof buf - 1, f);
  buf[got] = 0;
  fseek(f, 0, SEEK_END);
  return buf;
}

static int count_char(const char *s, char c)
{
  int k = 0;
  for (; *s; s++)
    k += *s == c;
  return k;
}

static void sleep_s(double s)
{
  struct timespec ts = {(time_t)s, (long)((s - floor(s)) * 1e9)};
  nanosleep(&ts, NULL);
}

int main(void)
{
  /* durations */
  struct {
    double s;
    const char *want;
  } dur[] = {{0, "0s"},          {7, "7s"},          {89.4, "89s"},     {725, "12m05s"},
             {3599.9, "59m59s"}, {5400, "1h30m"},    {7384, "2h03m"},   {-1, "?"},
             {NAN, "?"},         {INFINITY, "?"}};
  for (size_t i = 0; i < sizeof dur / sizeof dur[0]; i++) {
    char b[32];
    gu_fmt_duration(dur[i].s, b, sizeof b);
    CHECK(!strcmp(b, dur[i].want), "duration %g: '%s', want '%s'", dur[i].s, b, dur[i].want);
  }

  /* off: nothing happens, nothing breaks */
  gu_progress off;
  gu_progress_start_on(&off, NULL, "x", "y");
  off.next = 0;
  CHECK(!gu_progress_due(&off), "an off line is due");
  gu_progress_update(&off, 1, 2, "extra");
  gu_progress_end(&off);

  FILE *f = tmpfile();
  if (!f) {
    perror("tmpfile");
    return 1;
  }

  /* quick work shows nothing: the first draw waits half a second (start
     sets it; the update then stands for one within it, whatever the
     machine's load made the time between the two calls) */
  gu_progress p;
  gu_progress_start_on(&p, f, "quick", "items");
  CHECK(p.next == p.t0 + 0.5 && p.interval == 0.1, "first draw at t0 + %g s, throttle %g s",
        p.next - p.t0, p.interval);
  p.next = p.t0 + 3600.0;
  gu_progress_update(&p, 1, 10, NULL);
  gu_progress_end(&p);
  CHECK(contents(f)[0] == 0, "a progress line within the first half second: '%s'", contents(f));

  /* the line: label, done/total unit, rate, time left; rate within what the
     test's clock allows (elapsed between the sleep and the two readings) */
  const double before = gu_now();
  gu_progress_start_on(&p, f, "muscles (ipopt)", "samples");
  p.next = 0;
  p.interval = 3600.0; /* the throttle below: longer than any stall of the test */
  sleep_s(0.2);
  gu_progress_update(&p, 5, 10, NULL);
  const double after = gu_now();
  const char *s = contents(f);
  CHECK(s[0] == '\r', "the line starts with a carriage return: '%s'", s);
  CHECK(strstr(s, "muscles (ipopt): 5/10 samples  ") != NULL, "label and count: '%s'", s);
  const char *r = strstr(s, "samples  ");
  double rate = -1, left = -1;
  if (r && sscanf(r, "samples  %lf/s  ~%lfs left", &rate, &left) == 2) {
    CHECK(rate <= 5 / 0.2 * (1 + 1e-6) && rate >= 5 / (after - before) * 0.99,
          "rate %g outside [%g, %g]", rate, 5 / (after - before), 5 / 0.2);
    /* time left = the 5 items to go at that rate, printed to whole seconds */
    CHECK(fabs(left - 5 / rate) <= 0.5 + 0.05, "time left %g s, want %g s", left, 5 / rate);
  } else {
    CHECK(0, "rate and time left not found in '%s'", s);
  }

  /* throttle: a second update within the interval draws nothing (and is
     not due); interval 0 draws each */
  int cr = count_char(contents(f), '\r');
  /* the next redraw: the interval after the update's own clock reading */
  CHECK(p.next >= before + 0.2 + 3600.0 && p.next <= after + 3600.0,
        "next redraw %g s after the update's window [%g, %g]", p.next - 3600.0, before + 0.2,
        after);
  CHECK(!gu_progress_due(&p), "due again within the interval");
  gu_progress_update(&p, 6, 10, NULL);
  CHECK(count_char(contents(f), '\r') == cr, "redrawn within the interval");
  p.interval = 0;
  p.next = 0;
  CHECK(gu_progress_due(&p), "not due with the throttle off");
  gu_progress_update(&p, 7, 10, "x = 1.00 m  v = 1.20 m/s and a long tail");
  const int wide = p.width;
  CHECK(strstr(contents(f), "  x = 1.00 m  v = 1.20 m/s and a long tail") != NULL,
        "extra text appended: '%s'", contents(f));
  /* a shorter line pads over the longer one */
  gu_progress_update(&p, 10, 10, NULL);
  s = contents(f);
  const char *last = strrchr(s, '\r');
  CHECK(last && (int)strlen(last + 1) == wide, "last line %zu characters, previous %d",
        last ? strlen(last + 1) : 0, wide);
  CHECK(last && strstr(last, "10/10 samples") && strstr(last, "~0s left"), "done: '%s'",
        last ? last : "");
  /* fractional counts (simulated seconds) print with two decimals */
  gu_progress_update(&p, 2.5, 10.0, NULL);
  CHECK(strstr(contents(f), ": 2.50/10.00 samples") != NULL, "fractional: '%s'", contents(f));

  /* end clears the line: carriage return, blanks over it, carriage return */
  const int w = p.width;
  const size_t n0 = strlen(contents(f));
  gu_progress_end(&p);
  s = contents(f) + n0;
  CHECK((int)strlen(s) == w + 2 && s[0] == '\r' && s[w + 1] == '\r' &&
            strspn(s + 1, " ") == (size_t)w,
        "clearing: %zu characters for a %d-character line", strlen(s), w);
  gu_progress_update(&p, 3, 10, NULL);
  CHECK(strlen(contents(f)) == n0 + (size_t)w + 2, "an update after end drew");
  fclose(f);
  if (!failures)
    printf("test_progress: ok\n");
  return failures != 0;
}
