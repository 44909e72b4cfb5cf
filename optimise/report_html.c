/* report_html.c — self-contained HTML report pieces (see report_html.h). */
#include "report_html.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "gu_util.h"

void report_base64(FILE *f, const unsigned char *p, size_t n)
{
  static const char T[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const unsigned v = (unsigned)p[i] << 16 | (unsigned)p[i + 1] << 8 | p[i + 2];
    fputc(T[v >> 18 & 63], f);
    fputc(T[v >> 12 & 63], f);
    fputc(T[v >> 6 & 63], f);
    fputc(T[v & 63], f);
  }
  if (n - i == 1) {
    const unsigned v = (unsigned)p[i] << 16;
    fputc(T[v >> 18 & 63], f);
    fputc(T[v >> 12 & 63], f);
    fputs("==", f);
  } else if (n - i == 2) {
    const unsigned v = (unsigned)p[i] << 16 | (unsigned)p[i + 1] << 8;
    fputc(T[v >> 18 & 63], f);
    fputc(T[v >> 12 & 63], f);
    fputc(T[v >> 6 & 63], f);
    fputc('=', f);
  }
}

void report_escape(FILE *f, const char *s)
{
  for (; s && *s; s++) {
    switch (*s) {
    case '<': fputs("&lt;", f); break;
    case '>': fputs("&gt;", f); break;
    case '&': fputs("&amp;", f); break;
    case '"': fputs("&quot;", f); break;
    default: fputc(*s, f);
    }
  }
}

/* A file the study wrote, read back; NULL unless it is a regular file (a
 * FIFO or device there would block the report, or never end). */
static char *read_back(const char *path, size_t *n)
{
  struct stat st;
  if (stat(path, &st) != 0 || !S_ISREG(st.st_mode))
    return NULL;
  return gu_read_file(path, n);
}

int report_png(FILE *f, const char *png_path, const char *alt)
{
  size_t n = 0;
  char *buf = read_back(png_path, &n);
  if (!buf || n < 8 || memcmp(buf, "\x89PNG", 4)) {
    free(buf);
    fputs("<p class=\"missing\">figure not available: ", f);
    report_escape(f, alt);
    fputs("</p>\n", f);
    return -1;
  }
  fputs("<figure><img alt=\"", f);
  report_escape(f, alt);
  fputs("\" src=\"data:image/png;base64,", f);
  report_base64(f, (const unsigned char *)buf, n);
  fputs("\"><figcaption>", f);
  report_escape(f, alt);
  fputs("</figcaption></figure>\n", f);
  free(buf);
  return 0;
}

void report_missing(FILE *f, const char *caption)
{
  fputs("<p class=\"missing\">not available (this run did not write it): ", f);
  report_escape(f, caption);
  fputs("</p>\n", f);
}

int report_csv_table(FILE *f, const char *csv_path, const char *caption)
{
  size_t n = 0;
  char *buf = read_back(csv_path, &n);
  if (!buf) {
    fputs("<p class=\"missing\">table not available: ", f);
    report_escape(f, caption);
    fputs("</p>\n", f);
    return -1;
  }
  fputs("<table>\n<caption>", f);
  report_escape(f, caption);
  fputs("</caption>\n", f);
  int row = 0;
  char *save = NULL;
  for (char *line = strtok_r(buf, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
    if (line[0] == '#')
      continue;
    const char *tag = row == 0 ? "th" : "td";
    fputs("<tr>", f);
    char *c = line;
    for (;;) {
      char *e = strchr(c, ',');
      if (e)
        *e = '\0';
      fprintf(f, "<%s>", tag);
      report_escape(f, c);
      fprintf(f, "</%s>", tag);
      if (!e)
        break;
      c = e + 1;
    }
    fputs("</tr>\n", f);
    row++;
  }
  fputs("</table>\n", f);
  free(buf);
  return 0;
}

void report_animation(FILE *f, const char *title, int nframe, int nseg, const double *seg,
                      const int *side, double dt)
{
  double x0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (int i = 0; i < nframe * nseg; i++) {
    const double *s = seg + (size_t)i * 4;
    for (int e = 0; e < 2; e++)
      if (isfinite(s[2 * e]) && isfinite(s[2 * e + 1])) {
        x0 = fmin(x0, s[2 * e]);
        x1 = fmax(x1, s[2 * e]);
        y1 = fmax(y1, s[2 * e + 1]);
      }
  }
  if (!isfinite(x0)) {
    x0 = 0, x1 = 1, y1 = 1;
  }
  fputs("<h3>", f);
  report_escape(f, title);
  fputs("</h3>\n<p>Animation: <span id=\"anim-status\">script not run</span></p>\n", f);
  fputs("<svg id=\"anim\" data-anim-ready=\"0\" width=\"900\" height=\"420\" "
        "viewBox=\"0 0 900 420\" style=\"background:#fff;border:1px solid #ccc\"></svg>\n",
        f);
  fprintf(f, "<script>\n(function(){\nvar NSEG=%d, NF=%d, DT=%.4f;\nvar SIDE=[", nseg, nframe,
          dt);
  for (int s = 0; s < nseg; s++)
    fprintf(f, "%s%d", s ? "," : "", side[s]);
  fputs("];\nvar F=[", f);
  for (int i = 0; i < nframe * nseg * 4; i++) {
    const double v = seg[i];
    fprintf(f, "%s%.4f", i ? "," : "", isfinite(v) ? v : 0.0);
    if (i % 16 == 15)
      fputc('\n', f);
  }
  fprintf(f, "];\nvar X0=%.4f, X1=%.4f, Y1=%.4f;\n", x0, x1, y1);
  fputs(
      "var svg=document.getElementById('anim'), NS='http://www.w3.org/2000/svg';\n"
      "var W=900, H=420, S=(H-40)/Math.max(Y1+0.1,0.5);\n"
      "var ground=document.createElementNS(NS,'line');\n"
      "ground.setAttribute('x1',0);ground.setAttribute('x2',W);"
      "ground.setAttribute('y1',H-20);ground.setAttribute('y2',H-20);\n"
      "ground.setAttribute('stroke','#888');svg.appendChild(ground);\n"
      "var L=[];for(var s=0;s<NSEG;s++){var l=document.createElementNS(NS,'line');\n"
      " l.setAttribute('stroke',SIDE[s]>0?'#d62728':(SIDE[s]<0?'#1f77b4':'#000'));\n"
      " l.setAttribute('stroke-width',SIDE[s]==0?5:4);l.setAttribute('stroke-linecap','round');\n"
      " svg.appendChild(l);L.push(l);}\n"
      "var label=document.createElementNS(NS,'text');label.setAttribute('x',10);"
      "label.setAttribute('y',24);svg.appendChild(label);\n"
      "var k=0;\n"
      "function draw(){var o=k*NSEG*4, cx=0, n=0;\n"
      " for(var s=0;s<NSEG;s++){cx+=F[o+4*s]+F[o+4*s+2];n+=2;}cx/=n;\n"
      " for(var s=0;s<NSEG;s++){var b=o+4*s,l=L[s];\n"
      "  l.setAttribute('x1',W/2+(F[b]-cx)*S);l.setAttribute('y1',H-20-F[b+1]*S);\n"
      "  l.setAttribute('x2',W/2+(F[b+2]-cx)*S);l.setAttribute('y2',H-20-F[b+3]*S);}\n"
      " label.textContent='t = '+(k*DT).toFixed(2)+' s, x = '+cx.toFixed(2)+' m';\n"
      " if(k==0){svg.setAttribute('data-anim-ready','1');\n"
      "  document.getElementById('anim-status').textContent='running, '+NF+' frames';}\n"
      " k=(k+1)%NF;}\n"
      "draw();\nsetInterval(draw, DT*1000);\n})();\n</script>\n",
      f);
}
