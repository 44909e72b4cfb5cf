/* test_csv_fields.c — a CSV file parsed as RFC 4180 has the same number of
 * fields in every record as in its header, and at least MIN_ROWS records
 * after it.  Quoted fields may hold commas, doubled quotes and line breaks.
 * usage: test_csv_fields FILE.csv [MIN_ROWS]; exit 0 when it holds, 1 with
 * the first offending record's line named otherwise. */
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv)
{
  if (argc < 2 || argc > 3) {
    fprintf(stderr, "usage: test_csv_fields FILE.csv [MIN_ROWS]\n");
    return 2;
  }
  const long min_rows = argc == 3 ? strtol(argv[2], NULL, 10) : 1;
  FILE *f = fopen(argv[1], "rb");
  if (!f) {
    perror(argv[1]);
    return 1;
  }
  long line = 1, rec_line = 1, records = 0, header = -1, fields = 1;
  int quoted = 0, at_start = 1, after_quote = 0, c, bad = 0, any = 0;
  while ((c = fgetc(f)) != EOF) {
    any = 1;
    if (quoted) {
      if (c == '"') {
        const int d = fgetc(f);
        if (d == '"')
          continue; /* a doubled quote inside the field */
        quoted = 0;
        after_quote = 1;
        if (d == EOF)
          break;
        c = d;
      } else {
        if (c == '\n')
          line++;
        continue;
      }
    }
    if (c == '"') {
      if (!at_start) {
        fprintf(stderr, "%s:%ld: a quote inside an unquoted field\n", argv[1], line);
        bad = 1;
        break;
      }
      quoted = 1;
      at_start = 0;
    } else if (c == ',') {
      fields++;
      at_start = 1;
      after_quote = 0;
    } else if (c == '\n') {
      if (header < 0)
        header = fields;
      else if (fields != header) {
        fprintf(stderr, "%s:%ld: %ld fields, the header has %ld\n", argv[1], rec_line, fields,
                header);
        bad = 1;
        break;
      } else
        records++;
      fields = 1;
      at_start = 1;
      after_quote = 0;
      rec_line = ++line;
    } else if (c != '\r') {
      if (after_quote) {
        fprintf(stderr, "%s:%ld: text after a closing quote\n", argv[1], line);
        bad = 1;
        break;
      }
      at_start = 0;
    }
  }
  fclose(f);
  if (bad)
    return 1;
  if (quoted) {
    fprintf(stderr, "%s:%ld: a quoted field never closed\n", argv[1], rec_line);
    return 1;
  }
  if (!any || header < 0) {
    fprintf(stderr, "%s: no header line\n", argv[1]);
    return 1;
  }
  if (!at_start || fields != 1) {
    fprintf(stderr, "%s:%ld: the last record has no line end\n", argv[1], rec_line);
    return 1;
  }
  if (records < min_rows) {
    fprintf(stderr, "%s: %ld records after the header, at least %ld expected\n", argv[1],
            records, min_rows);
    return 1;
  }
  printf("%s: %ld records of %ld fields\n", argv[1], records, header);
  return 0;
}
