/* study_table.c — CSV + aligned text tables (see study_table.h). */
#include "study_table.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "gu_util.h"

void stab_init(study_table *t, const char *title, int ncol)
{
  memset(t, 0, sizeof *t);
  snprintf(t->title, sizeof t->title, "%s", title);
  t->ncol = ncol < STAB_MAXCOL ? ncol : STAB_MAXCOL;
}

int stab_row(study_table *t, const char *const *cells)
{
  if (t->nrow >= STAB_MAXROW)
    return -1;
  const int r = t->nrow++;
  for (int c = 0; c < t->ncol; c++)
    snprintf(t->cell[r][c], STAB_CELL, "%s", cells && cells[c] ? cells[c] : "");
  return r;
}

void stab_set(study_table *t, int row, int col, const char *fmt, ...)
{
  if (row < 0 || row >= t->nrow || col < 0 || col >= t->ncol)
    return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(t->cell[row][col], STAB_CELL, fmt, ap);
  va_end(ap);
}

void stab_group(study_table *t, int col, const char *name)
{
  if (col >= 0 && col < t->ncol)
    snprintf(t->group[col], STAB_CELL, "%s", name ? name : "");
}

void stab_note(study_table *t, const char *line)
{
  const size_t n = strlen(t->notes);
  snprintf(t->notes + n, sizeof t->notes - n, "%s\n", line);
}

/* The end (exclusive) of the run of adjacent columns from a with a's heading. */
static int group_end(const study_table *t, int a)
{
  int b = a + 1;
  while (b < t->ncol && !strcmp(t->group[b], t->group[a]))
    b++;
  return b;
}

/* Text width of columns a..b-1 with the two-blank gaps between them. */
static int span_width(const int *wid, int a, int b)
{
  int span = 2 * (b - a - 1);
  for (int c = a; c < b; c++)
    span += wid[c];
  return span;
}

int stab_write(const study_table *t, const char *base, char *err, size_t errlen)
{
  char path[1100];
  gu_out o;
  snprintf(path, sizeof path, "%s.csv", base);
  if (gu_out_open(&o, path))
    goto fail;
  for (int r = 0; r < t->nrow; r++)
    for (int c = 0; c < t->ncol; c++) {
      char full[2 * STAB_CELL + 4];
      if (r == 0 && t->group[c][0])
        snprintf(full, sizeof full, "%s (%s)", t->group[c], t->cell[r][c]);
      else
        snprintf(full, sizeof full, "%s", t->cell[r][c]);
      /* RFC 4180 (the text is the .txt table's, unchanged) */
      gu_csv_field(o.f, full, c + 1 < t->ncol ? ',' : '\n');
    }
  if (gu_out_commit(&o))
    goto fail;
  snprintf(path, sizeof path, "%s.txt", base);
  if (gu_out_open(&o, path))
    goto fail;
  int wid[STAB_MAXCOL] = {0};
  for (int r = 0; r < t->nrow; r++)
    for (int c = 0; c < t->ncol; c++) {
      const int l = (int)strlen(t->cell[r][c]);
      if (l > wid[c])
        wid[c] = l;
    }
  /* a heading spanning columns a..b-1 needs their widths plus the gaps
     between them; a longer heading widens the span's last column */
  int grouped = 0;
  for (int a = 0, b; a < t->ncol; a = b) {
    b = group_end(t, a);
    if (!t->group[a][0])
      continue;
    grouped = 1;
    const int span = span_width(wid, a, b), l = (int)strlen(t->group[a]);
    if (l > span)
      wid[b - 1] += l - span;
  }
  int total = 0;
  for (int c = 0; c < t->ncol; c++)
    total += wid[c] + 2;
  fprintf(o.f, "%s\n\n", t->title);
  if (grouped) {
    /* the headings over their spans */
    char line[STAB_MAXCOL * (2 * STAB_CELL + 4) + 2];
    size_t n = 0;
    for (int a = 0, b; a < t->ncol; a = b) {
      b = group_end(t, a);
      const int span = span_width(wid, a, b);
      /* a heading is centred in a rule of dashes as wide as its span, so
         which columns it covers is unambiguous: "--- Normal ---" */
      char cellbuf[2 * STAB_CELL + 4];
      const int l = (int)strlen(t->group[a]);
      if (!l || span - l - 2 <= 0) { /* no heading, or no room for a rule: the name */
        snprintf(cellbuf, sizeof cellbuf, "%-*s", span, t->group[a]);
      } else {
        const int pad = span - l - 2;
        int k = 0;
        for (int i = 0; i < pad / 2; i++)
          cellbuf[k++] = '-';
        k += snprintf(cellbuf + k, sizeof cellbuf - (size_t)k, " %s ", t->group[a]);
        for (int i = 0; i < pad - pad / 2 && k + 1 < (int)sizeof cellbuf; i++)
          cellbuf[k++] = '-';
        cellbuf[k] = 0;
      }
      const int w = snprintf(line + n, sizeof line - n, "%s%s", cellbuf,
                             b < t->ncol ? "  " : "");
      if (w > 0)
        n += (size_t)w < sizeof line - n ? (size_t)w : sizeof line - n - 1;
    }
    while (n > 0 && line[n - 1] == ' ') /* no trailing blanks */
      n--;
    line[n] = 0;
    fprintf(o.f, "%s\n", line);
  }
  for (int r = 0; r < t->nrow; r++) {
    for (int c = 0; c < t->ncol; c++) {
      if (c == 0)
        fprintf(o.f, "%-*s", wid[c] + 2, t->cell[r][c]);
      else
        fprintf(o.f, "%*s%s", wid[c], t->cell[r][c], c + 1 < t->ncol ? "  " : "");
    }
    fputc('\n', o.f);
    if (r == 0) {
      for (int i = 0; i < total - 2; i++)
        fputc('-', o.f);
      fputc('\n', o.f);
    }
  }
  if (t->notes[0])
    fprintf(o.f, "\n%s", t->notes);
  if (gu_out_commit(&o))
    goto fail;
  return 0;
fail:
  snprintf(err, errlen, "%s: %s", path, strerror(errno));
  return -1;
}
