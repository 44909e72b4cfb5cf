/* study_table.h — a small table of text cells written as CSV and as aligned
 * text (the study's Tables 7.1, 7.2 and the Chapter 2 energy table). */
#ifndef STUDY_TABLE_H
#define STUDY_TABLE_H

#include <stddef.h>

#define STAB_MAXROW 48
#define STAB_MAXCOL 16
#define STAB_CELL 64

typedef struct study_table {
  char title[256];
  char notes[4096];               /* lines written under the text table */
  int ncol, nrow;                 /* nrow includes the header row */
  char cell[STAB_MAXROW][STAB_MAXCOL][STAB_CELL];
  char group[STAB_MAXCOL][STAB_CELL]; /* a heading over the column ("" none) */
} study_table;

void stab_init(study_table *t, const char *title, int ncol);
/* Append a row of ncol cells (NULL cells are empty); returns its index or -1. */
int stab_row(study_table *t, const char *const *cells);
/* printf into one cell. */
void stab_set(study_table *t, int row, int col, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
void stab_note(study_table *t, const char *line);
/* Put column col under the heading name: the text table prints a row of
 * headings over the header row, one per run of adjacent columns with the
 * same heading, and the header cells below it; the CSV header cell is
 * "name (cell)", so a CSV reader sees one self-contained name per column. */
void stab_group(study_table *t, int col, const char *name);
/* Write <base>.csv and <base>.txt (whole or not at all). Returns 0 or -1. */
int stab_write(const study_table *t, const char *base, char *err, size_t errlen);

#endif
