/* report_html.h — one self-contained HTML report: tables, PNG figures
 * embedded as base64 data URIs and an animated stick figure (inline SVG and a
 * small script over embedded per-frame segment endpoints).  No external
 * resources.  When the script has drawn the first animation frame it sets
 * data-anim-ready="1" on the <svg id="anim"> element and fills
 * <span id="anim-status">, which a headless browser's --dump-dom shows.
 */
#ifndef REPORT_HTML_H
#define REPORT_HTML_H

#include <stddef.h>
#include <stdio.h>

/* Base64 (RFC 4648) of n bytes into f. */
void report_base64(FILE *f, const unsigned char *p, size_t n);

/* HTML-escape s into f. */
void report_escape(FILE *f, const char *s);

/* <img> with the PNG file embedded; returns 0, -1 if the file is unreadable
 * (then a note is written in its place). */
int report_png(FILE *f, const char *png_path, const char *alt);

/* A table from a CSV file (first row the header), escaped.  Returns 0/-1. */
int report_csv_table(FILE *f, const char *csv_path, const char *caption);
/* A figure or table this run did not write: said in its place (an older file
 * of its name in the directory is not shown as this run's). */
void report_missing(FILE *f, const char *caption);

/* The animation of one walker: nframe frames of nseg segments (x0 y0 x1 y1, m),
 * side[s] colours (1 right, -1 left, 0 trunk), dt s per frame. */
void report_animation(FILE *f, const char *title, int nframe, int nseg, const double *seg,
                      const int *side, double dt);

#endif
