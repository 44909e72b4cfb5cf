/* cmd_muscles.c — `gait muscles`: static optimisation of given joint torques.
 *
 * Reads a CSV of joint torques over time and a model file, distributes each
 * leg's torques over its muscles (minimum sum of stress^p, thesis Chapter 5),
 * and reports the fatigue (Eq. 5.6, 5.10) and, given a distance, Phi (5.11).
 * Like OpenSim's static optimisation, but with the thesis's cost. */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gait_cli.h"
#include "gm_model.h"
#include "gu_progress.h"
#include "gu_util.h"
#include "ms.h"

static void usage(FILE *f)
{
  fprintf(f,
          "usage: gait muscles --torques FILE.csv --model MODEL.yaml [--out FILE.csv]\n"
          "                    [--muscle-solver exact|ipopt] [--p P] [--fmax]\n"
          "                    [--torque-sign model|extensor] [--stress-unit N/cm2|MPa|Pa]\n"
          "                    [--distance M]\n"
          "\n"
          "Static optimisation: at every row of the torque file, each leg's muscle\n"
          "forces F minimise sum_i (F_i / PCSA_i)^p subject to (moment arms) F = torques\n"
          "and F >= 0 (thesis Eq. 5.6-5.8).  Prints per leg the solve statistics, the\n"
          "total fatigue (trapezoid integral of the fatigue rate, Eq. 5.10) and the\n"
          "per-muscle breakdown; with --distance also Phi = fatigue / distance (5.11).\n"
          "\n"
          "The torque file: comment lines start with '#'; a header row names the\n"
          "columns: 'time' (s, strictly increasing; 'time_s', 't' or 't_s' also\n"
          "accepted) and one column per joint the model's muscles cross, named as the\n"
          "model's joints (r_hip, r_knee, r_ankle, l_hip, ...) or as gait simulate's\n"
          "samples.csv names them (tau_r_hip_Nm, ...), in N m.  Other columns are\n"
          "ignored.\n"
          "\n"
          "options:\n"
          "  --torques FILE     joint torques (CSV), required\n"
          "  --model FILE       model file (muscles: PCSA, moment arms), required\n"
          "  --out FILE         write time, every muscle force (N), each leg's fatigue\n"
          "                     rate and solve status per row (CSV, written whole or not\n"
          "                     at all)\n"
          "  --muscle-solver S  exact (default: Newton on the dual, exact KKT answer)\n"
          "                     or ipopt (interior point; needed for --fmax)\n"
          "  --p P              cost exponent, 2 to 8 (default 3, Crowninshield's)\n"
          "  --fmax             bound forces by the model's maximum isometric forces\n"
          "                     (ipopt only); rows beyond them are infeasible\n"
          "  --torque-sign S    model (default): the model's convention, counter-\n"
          "                     clockwise positive seen from the walker's right: hip +\n"
          "                     = flexion, knee + = extension, ankle + = dorsiflexion.\n"
          "                     extensor: hip + = extension, knee + = extension, ankle +\n"
          "                     = plantarflexion (Winter's extensor-positive moments);\n"
          "                     converted by hip -> -hip, knee -> knee, ankle -> -ankle\n"
          "                     (joints recognised by 'hip', 'knee', 'ankle' in their names)\n"
          "  --stress-unit U    unit of stress in the fatigue numbers: MPa (default; gives\n"
          "                     the magnitudes of thesis Table 7.2), N/cm2 or Pa\n"
          "                     (docs/muscles.md)\n"
          "  --distance M       distance walked (m): also print Phi = fatigue / M\n"
          "\n"
          "exit status: 0 all rows solved; 1 some row infeasible or unsolved (listed\n"
          "with its time and torques; the output file marks it); 2 bad usage or input.\n");
}

#define MAX_TORQUE 1e6 /* N m: any torque file beyond it is not of joint torques */
#define MAX_LEGS 3
#define MAX_COLS 256
#define LINE_MAX_ 65536

typedef struct leg {
  int side;
  int n, m;
  int joint_body[MS_MAX_JOINTS];    /* model body index of each row's joint */
  char joint[MS_MAX_JOINTS][GM_NAME_MAX];
  double sign[MS_MAX_JOINTS];       /* file value -> model convention */
  int col[MS_MAX_JOINTS];           /* CSV column of each joint */
  int muscle[MS_MAX_MUSCLES];       /* model muscle index */
  double arm[MS_MAX_JOINTS * MS_MAX_MUSCLES];
  double pcsa[MS_MAX_MUSCLES], fmax[MS_MAX_MUSCLES];
  ms_problem *pb;
  ms_stats stats;
  ms_fatigue fat;
} leg;

/* realloc to count doubles (NULL when out of memory; p is then freed) */
static double *grow(double *p, long count)
{
  double *q = realloc(p, sizeof(double) * (size_t)count);
  if (!q)
    free(p);
  return q;
}

static const char *side_name(int side)
{
  return side > 0 ? "right" : side < 0 ? "left" : "other";
}

static char *trim(char *s)
{
  while (isspace((unsigned char)*s))
    s++;
  char *e = s + strlen(s);
  while (e > s && isspace((unsigned char)e[-1]))
    *--e = '\0';
  if (*s == '"' && e > s + 1 && e[-1] == '"') {
    e[-1] = '\0';
    s++;
  }
  return s;
}

static int split_csv(char *line, char **cell, int max)
{
  int k = 0;
  char *s = line;
  for (;;) {
    char *c = strchr(s, ',');
    if (c)
      *c = '\0';
    if (k < max)
      cell[k] = trim(s);
    k++;
    if (!c)
      break;
    s = c + 1;
  }
  return k;
}

/* Build the legs: group the model's muscles by side; rows = joints crossed. */
static int build_legs(const gm_model *md, leg *legs, int *nleg, int extensor,
                      const char *mpath)
{
  *nleg = 0;
  for (int k = 0; k < md->nmuscle; k++) {
    const gm_muscle *mu = &md->muscles[k];
    int L = -1;
    for (int l = 0; l < *nleg; l++)
      if (legs[l].side == mu->side)
        L = l;
    if (L < 0) {
      if (*nleg >= MAX_LEGS)
        return -1;
      L = (*nleg)++;
      memset(&legs[L], 0, sizeof legs[L]);
      legs[L].side = mu->side;
    }
    leg *g = &legs[L];
    if (g->m >= MS_MAX_MUSCLES) {
      fprintf(stderr, "%s:%d: muscle %s: more than %d muscles on one side\n", mpath,
              mu->line, mu->name, MS_MAX_MUSCLES);
      return -1;
    }
    g->muscle[g->m++] = k;
    for (int q = 0; q < mu->njoint; q++) {
      int jb = mu->joint_body[q], row = -1;
      for (int r = 0; r < g->n; r++)
        if (g->joint_body[r] == jb)
          row = r;
      if (row < 0) {
        if (g->n >= MS_MAX_JOINTS) {
          fprintf(stderr, "%s:%d: muscle %s: more than %d joints on one side\n", mpath,
                  mu->line, mu->name, MS_MAX_JOINTS);
          return -1;
        }
        row = g->n++;
        g->joint_body[row] = jb;
        snprintf(g->joint[row], GM_NAME_MAX, "%s", md->bodies[jb].joint_name);
        g->sign[row] = 1.0;
        if (extensor) {
          const char *nm = g->joint[row];
          if (strstr(nm, "hip") || strstr(nm, "ankle"))
            g->sign[row] = -1.0;
          else if (strstr(nm, "knee"))
            g->sign[row] = 1.0;
          else {
            fprintf(stderr,
                    "%s:%d: muscle %s: joint %s is not a hip, knee or ankle, so "
                    "--torque-sign extensor cannot convert it\n",
                    mpath, mu->line, mu->name, nm);
            return -1;
          }
        }
      }
    }
  }
  /* moment-arm matrices (second pass: rows are known now) */
  for (int l = 0; l < *nleg; l++) {
    leg *g = &legs[l];
    for (int i = 0; i < g->m; i++) {
      const gm_muscle *mu = &md->muscles[g->muscle[i]];
      g->pcsa[i] = mu->pcsa;
      g->fmax[i] = mu->fmax;
      for (int q = 0; q < mu->njoint; q++)
        for (int r = 0; r < g->n; r++)
          if (g->joint_body[r] == mu->joint_body[q])
            g->arm[r * g->m + i] += mu->arm[q];
    }
  }
  return 0;
}

static int cmd_muscles_run(int argc, char **argv)
{
  const char *tpath = NULL, *mpath = NULL, *opath = NULL;
  ms_method method = MS_EXACT;
  double p = 3.0, distance = NAN, unit = MS_STRESS_MPA;
  const char *unit_name = "MPa";
  int extensor = 0, use_fmax = 0;
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    const char *v = i + 1 < argc && !gu_is_option(argv[i + 1]) ? argv[i + 1] : NULL;
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      usage(stdout);
      return GAIT_EXIT_OK;
    } else if (!strcmp(a, "--fmax")) {
      use_fmax = 1;
      continue;
    }
    if (!strcmp(a, "--torques") || !strcmp(a, "--model") || !strcmp(a, "--out") ||
        !strcmp(a, "--muscle-solver") || !strcmp(a, "--p") || !strcmp(a, "--torque-sign") ||
        !strcmp(a, "--stress-unit") || !strcmp(a, "--distance")) {
      if (!v) {
        fprintf(stderr, "gait muscles: %s needs a value (see --help)\n", a);
        return GAIT_EXIT_USAGE;
      }
      i++;
    } else {
      fprintf(stderr, "gait muscles: unknown option '%s' (see --help)\n", a);
      return GAIT_EXIT_USAGE;
    }
    if (!strcmp(a, "--torques"))
      tpath = v;
    else if (!strcmp(a, "--model"))
      mpath = v;
    else if (!strcmp(a, "--out"))
      opath = v;
    else if (!strcmp(a, "--muscle-solver")) {
      if (!strcmp(v, "exact"))
        method = MS_EXACT;
      else if (!strcmp(v, "ipopt"))
        method = MS_IPOPT;
      else {
        fprintf(stderr, "gait muscles: --muscle-solver '%s': exact or ipopt\n", v);
        return GAIT_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--p")) {
      if (gu_parse_double(v, &p) || !(p >= 2.0) || p > 8.0) {
        fprintf(stderr, "gait muscles: --p '%s': a number from 2 to 8 (beyond 8 the solvers "
                        "fail on ordinary torques: docs/muscles.md)\n", v);
        return GAIT_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--torque-sign")) {
      if (!strcmp(v, "model"))
        extensor = 0;
      else if (!strcmp(v, "extensor"))
        extensor = 1;
      else {
        fprintf(stderr, "gait muscles: --torque-sign '%s': model or extensor\n", v);
        return GAIT_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--stress-unit")) {
      if (!strcmp(v, "N/cm2") || !strcmp(v, "N/cm^2")) {
        unit = MS_STRESS_NCM2;
        unit_name = "N/cm^2";
      } else if (!strcmp(v, "MPa")) {
        unit = MS_STRESS_MPA;
        unit_name = "MPa";
      } else if (!strcmp(v, "Pa")) {
        unit = MS_STRESS_PA;
        unit_name = "Pa";
      } else {
        fprintf(stderr, "gait muscles: --stress-unit '%s': N/cm2, MPa or Pa\n", v);
        return GAIT_EXIT_USAGE;
      }
    } else if (!strcmp(a, "--distance")) {
      if (gu_parse_double(v, &distance) || !(distance > 0.0)) {
        fprintf(stderr, "gait muscles: --distance '%s': a distance > 0 in m\n", v);
        return GAIT_EXIT_USAGE;
      }
    }
  }
  if (!tpath || !mpath) {
    fprintf(stderr, "gait muscles: --torques and --model are required (see --help)\n");
    return GAIT_EXIT_USAGE;
  }
  if (use_fmax && method != MS_IPOPT) {
    fprintf(stderr, "gait muscles: --fmax needs --muscle-solver ipopt\n");
    return GAIT_EXIT_USAGE;
  }

  static gm_model md; /* large; plain data */
  char err[1024];
  if (gm_model_load(mpath, &md, err, sizeof err) != 0) {
    fprintf(stderr, "%s\n", err);
    return GAIT_EXIT_USAGE;
  }
  if (md.nmuscle == 0) {
    fprintf(stderr, "%s: the model has no muscles\n", mpath);
    return GAIT_EXIT_USAGE;
  }
  static leg legs[MAX_LEGS];
  int nleg = 0, rc = GAIT_EXIT_USAGE;
  if (build_legs(&md, legs, &nleg, extensor, mpath) != 0)
    return GAIT_EXIT_USAGE;
  if (use_fmax)
    for (int l = 0; l < nleg; l++)
      for (int i = 0; i < legs[l].m; i++)
        if (!(legs[l].fmax[i] > 0.0)) {
          const gm_muscle *mu = &md.muscles[legs[l].muscle[i]];
          fprintf(stderr, "%s:%d: muscle %s: --fmax given but the muscle has no fmax\n",
                  mpath, mu->line, mu->name);
          return GAIT_EXIT_USAGE;
        }

  const int onto_torques = opath && gu_same_path(opath, tpath);
  if (onto_torques || (opath && gu_same_path(opath, mpath))) {
    fprintf(stderr, "gait muscles: --out %s is the same file as the %s it reads\n", opath,
            onto_torques ? "--torques" : "--model");
    return GAIT_EXIT_USAGE;
  }
  FILE *tf = fopen(tpath, "r");
  if (!tf) {
    fprintf(stderr, "%s: cannot open: %s\n", tpath, strerror(errno));
    return GAIT_EXIT_USAGE;
  }
  char *line = malloc(LINE_MAX_);
  char *hdr = malloc(LINE_MAX_);
  char *colname[MAX_COLS];
  gu_out out = {0};
  int have_out = 0;
  gu_progress pr; /* the rows' progress line, off until the rows */
  gu_progress_start_on(&pr, NULL, "", "");
  long lineno = 0, nrow = 0, cap = 0;
  int ncol = 0, tcol = -1;
  double tprev = -INFINITY;
  /* the rows, kept until the end: times and each leg's torques (rows x n);
     then per leg the forces (rows x m), fatigue rates and statuses */
  double *times = NULL, *taus[MAX_LEGS] = {NULL}, *forces[MAX_LEGS] = {NULL};
  double *rates[MAX_LEGS] = {NULL};
  ms_status *stat[MAX_LEGS] = {NULL};
  ms_info *infos = NULL;
  if (!line || !hdr)
    goto done;
  /* header */
  while (fgets(line, LINE_MAX_, tf)) {
    lineno++;
    const size_t hlen = strlen(line);
    if (hlen == LINE_MAX_ - 1 && line[hlen - 1] != '\n') {
      fprintf(stderr, "%s:%ld: line longer than %d characters\n", tpath, lineno, LINE_MAX_ - 2);
      goto done;
    }
    char *s = line;
    if (lineno == 1)
      s += gu_bom_len(s, hlen);
    s = trim(s);
    if (!*s || *s == '#')
      continue;
    strcpy(hdr, s);
    ncol = split_csv(hdr, colname, MAX_COLS);
    if (ncol > MAX_COLS) {
      fprintf(stderr, "%s:%ld: more than %d columns\n", tpath, lineno, MAX_COLS);
      goto done;
    }
    break;
  }
  if (ncol == 0) {
    fprintf(stderr, "%s:%ld: no header row (expected 'time,<joint>,...')\n", tpath,
            lineno);
    goto done;
  }
  for (int c = 0; c < ncol; c++)
    if (!strcmp(colname[c], "time") || !strcmp(colname[c], "time_s") ||
        !strcmp(colname[c], "t") || !strcmp(colname[c], "t_s")) {
      if (tcol >= 0) { /* two time columns: one would be read */
        fprintf(stderr, "%s:%ld: columns %d ('%s') and %d ('%s') are both the time\n", tpath,
                lineno, tcol + 1, colname[tcol], c + 1, colname[c]);
        goto done;
      }
      tcol = c;
    }
  if (tcol < 0) {
    fprintf(stderr, "%s:%ld: column 'time' missing from the header\n", tpath, lineno);
    goto done;
  }
  /* a column read twice over would be read from one of them only */
  for (int c = 0; c < ncol; c++)
    for (int d = c + 1; d < ncol; d++)
      if (!strcmp(colname[c], colname[d])) {
        fprintf(stderr, "%s:%ld: column '%s' appears twice (columns %d and %d)\n", tpath,
                lineno, colname[c], c + 1, d + 1);
        goto done;
      }
  for (int l = 0; l < nleg; l++)
    for (int r = 0; r < legs[l].n; r++) {
      legs[l].col[r] = -1;
      for (int c = 0; c < ncol; c++)
        if (!strcmp(colname[c], legs[l].joint[r]))
          legs[l].col[r] = c;
      /* or gait simulate's samples.csv name, tau_<joint>_Nm; both is one
         torque given twice, of which one would be read */
      char simname[96];
      snprintf(simname, sizeof simname, "tau_%s_Nm", legs[l].joint[r]);
      for (int c = 0; c < ncol; c++)
        if (!strcmp(colname[c], simname)) {
          if (legs[l].col[r] >= 0) {
            fprintf(stderr, "%s:%ld: columns %d ('%s') and %d ('%s') are both joint %s's "
                    "torque\n", tpath, lineno, legs[l].col[r] + 1, colname[legs[l].col[r]],
                    c + 1, colname[c], legs[l].joint[r]);
            goto done;
          }
          legs[l].col[r] = c;
        }
      if (legs[l].col[r] < 0) {
        const gm_muscle *mu = NULL;
        for (int i = 0; i < legs[l].m && !mu; i++)
          if (legs[l].arm[r * legs[l].m + i] != 0.0)
            mu = &md.muscles[legs[l].muscle[i]];
        fprintf(stderr, "%s:%ld: column '%s' missing from the header (muscle %s crosses "
                "that joint)\n", tpath, lineno, legs[l].joint[r], mu ? mu->name : "?");
        goto done;
      }
    }
  /* problems */
  for (int l = 0; l < nleg; l++) {
    leg *g = &legs[l];
    ms_def d = ms_default_def();
    d.njoint = g->n;
    d.nmuscle = g->m;
    d.arm = g->arm;
    d.pcsa = g->pcsa;
    d.p = p;
    d.method = method;
    d.fmax = use_fmax ? g->fmax : NULL;
    g->pb = ms_new(&d, err, sizeof err);
    if (!g->pb) {
      fprintf(stderr, "%s: %s leg: %s\n", mpath, side_name(g->side), err);
      goto done;
    }
    ms_stats_init(&g->stats, g->n);
    ms_fatigue_init(&g->fat, g->m, g->pcsa, p, unit);
  }
  if (opath) {
    if (gu_out_open(&out, opath) != 0) {
      fprintf(stderr, "gait muscles: %s: cannot write: %s\n", opath, strerror(errno));
      goto done;
    }
    have_out = 1;
    fprintf(out.f, "# gait muscles: torques %s, model %s, solver %s, p %g, stress %s\n",
            tpath, mpath, method == MS_IPOPT ? "ipopt" : "exact", p, unit_name);
    fprintf(out.f, "time");
    for (int l = 0; l < nleg; l++)
      for (int i = 0; i < legs[l].m; i++)
        fprintf(out.f, ",%s", md.muscles[legs[l].muscle[i]].name);
    for (int l = 0; l < nleg; l++)
      fprintf(out.f, ",fatigue_rate_%s", side_name(legs[l].side));
    for (int l = 0; l < nleg; l++)
      fprintf(out.f, ",status_%s", side_name(legs[l].side));
    fputc('\n', out.f);
  }
  /* rows; the progress line counts the file's kB (its rows are not known
     before the end) */
  const long pos = ftell(tf);
  long size = -1;
  if (pos >= 0 && fseek(tf, 0, SEEK_END) == 0) {
    size = ftell(tf);
    if (fseek(tf, pos, SEEK_SET) != 0) {
      fprintf(stderr, "%s: cannot seek: %s\n", tpath, strerror(errno));
      goto done;
    }
  }
  const double kb_total = floor((double)size / 1024);
  if (size >= 0) /* a pipe has no size and no progress line */
    gu_progress_start(&pr, "muscles", "kB");
  while (fgets(line, LINE_MAX_, tf)) {
    lineno++;
    size_t len = strlen(line);
    if (len == LINE_MAX_ - 1 && line[len - 1] != '\n') {
      gu_progress_end(&pr);
      fprintf(stderr, "%s:%ld: line longer than %d characters\n", tpath, lineno,
              LINE_MAX_ - 2);
      goto done;
    }
    char *s = trim(line);
    if (!*s || *s == '#')
      continue;
    char *cell[MAX_COLS];
    int nc = split_csv(s, cell, MAX_COLS);
    if (nc != ncol) {
      gu_progress_end(&pr);
      fprintf(stderr, "%s:%ld: %d cells, the header has %d\n", tpath, lineno, nc, ncol);
      goto done;
    }
    double t;
    if (gu_parse_double(cell[tcol], &t)) {
      gu_progress_end(&pr);
      fprintf(stderr, "%s:%ld: column '%s': '%s' is not a number\n", tpath, lineno,
              colname[tcol], cell[tcol]);
      goto done;
    }
    if (!(t > tprev)) {
      gu_progress_end(&pr);
      fprintf(stderr, "%s:%ld: column '%s': time %g does not increase (previous %g)\n",
              tpath, lineno, colname[tcol], t, tprev);
      goto done;
    }
    tprev = t;
    if (nrow == cap) {
      const long nc = cap ? 2 * cap : 1024;
      int ok = (times = grow(times, nc)) != NULL;
      for (int l = 0; l < nleg && ok; l++)
        ok = (taus[l] = grow(taus[l], nc * legs[l].n)) != NULL;
      if (!ok) {
        gu_progress_end(&pr);
        fprintf(stderr, "%s:%ld: out of memory for %ld rows\n", tpath, lineno, nc);
        goto done;
      }
      cap = nc;
    }
    times[nrow] = t;
    for (int l = 0; l < nleg; l++) {
      leg *g = &legs[l];
      double *tau = taus[l] + (size_t)nrow * g->n;
      for (int r = 0; r < g->n; r++) {
        const char *c = cell[g->col[r]];
        if (gu_parse_double(c, &tau[r])) {
          gu_progress_end(&pr);
          fprintf(stderr, "%s:%ld: column '%s': '%s' is not a number\n", tpath, lineno,
                  colname[g->col[r]], c);
          goto done;
        }
        if (fabs(tau[r]) > MAX_TORQUE) { /* a unit or a column mixed up, not a joint */
          gu_progress_end(&pr);
          fprintf(stderr, "%s:%ld: column '%s': %s N m is beyond the %g N m a joint torque "
                  "may be\n", tpath, lineno, colname[g->col[r]], c, MAX_TORQUE);
          goto done;
        }
        tau[r] *= g->sign[r];
      }
    }
    nrow++;
    gu_progress_update(&pr, floor((double)ftell(tf) / 1024), kb_total, NULL);
  }
  gu_progress_end(&pr);
  if (ferror(tf)) {
    fprintf(stderr, "%s: read error\n", tpath);
    goto done;
  }
  if (nrow == 0) {
    fprintf(stderr, "%s:%ld: no data rows\n", tpath, lineno);
    goto done;
  }
  if (nrow == 1) { /* the fatigue integral needs an interval */
    fprintf(stderr, "%s:%ld: one row: the fatigue (Eq. 5.10) integrates over time, so it needs "
                    "at least 2\n", tpath, lineno);
    goto done;
  }
  /* solve: each leg's rows in time order (ms_solve_run: the Ipopt method as
     batched NLPs, one Ipopt start-up per batch instead of one per row) */
  if (nrow > INT_MAX) {
    fprintf(stderr, "%s: more than %d rows\n", tpath, INT_MAX);
    goto done;
  }
  infos = malloc(sizeof(ms_info) * (size_t)nrow);
  if (!infos) {
    fprintf(stderr, "%s: out of memory for %ld rows\n", tpath, nrow);
    goto done;
  }
  if (method == MS_IPOPT)
    gu_progress_start(&pr, "muscles (ipopt)", "legs");
  for (int l = 0; l < nleg; l++) {
    leg *g = &legs[l];
    forces[l] = malloc(sizeof(double) * (size_t)nrow * g->m);
    rates[l] = malloc(sizeof(double) * (size_t)nrow);
    stat[l] = malloc(sizeof(ms_status) * (size_t)nrow);
    if (!forces[l] || !rates[l] || !stat[l] ||
        ms_solve_run(g->pb, (int)nrow, taus[l], forces[l], infos) < 0) {
      gu_progress_end(&pr);
      fprintf(stderr, "%s: out of memory for %ld rows\n", tpath, nrow);
      goto done;
    }
    for (long k = 0; k < nrow; k++) {
      const double *Fk = forces[l] + (size_t)k * g->m;
      ms_stats_add(&g->stats, times[k], taus[l] + (size_t)k * g->n, &infos[k]);
      stat[l][k] = infos[k].status;
      rates[l][k] = NAN;
      if (infos[k].status == MS_OK) {
        rates[l][k] = ms_fatigue_rate(g->m, Fk, g->pcsa, p, unit, NULL);
        ms_fatigue_add(&g->fat, times[k], Fk);
      }
    }
    if (method == MS_IPOPT)
      gu_progress_update(&pr, l + 1, nleg, NULL);
  }
  gu_progress_end(&pr);
  if (have_out)
    for (long k = 0; k < nrow; k++) {
      fprintf(out.f, "%.9g", times[k]);
      for (int l = 0; l < nleg; l++)
        for (int i = 0; i < legs[l].m; i++)
          fprintf(out.f, ",%.9g", forces[l][(size_t)k * legs[l].m + i]);
      for (int l = 0; l < nleg; l++)
        fprintf(out.f, ",%.9g", rates[l][k]);
      for (int l = 0; l < nleg; l++)
        fprintf(out.f, ",%s", ms_status_name(stat[l][k]));
      fputc('\n', out.f);
    }
  /* report */
  long nbad = 0;
  double total = 0.0;
  printf("gait muscles: %s, %ld rows, solver %s, p = %g, stress in %s\n", tpath, nrow,
         method == MS_IPOPT ? "ipopt" : "exact", p, unit_name);
  for (int l = 0; l < nleg; l++) {
    leg *g = &legs[l];
    char label[64];
    snprintf(label, sizeof label, "%s leg", side_name(g->side));
    ms_stats_print(&g->stats, ms_stats_nbad(&g->stats) ? stderr : stdout, label);
    nbad += ms_stats_nbad(&g->stats);
    total += g->fat.total;
    double psum = 0.0;
    for (int i = 0; i < g->m; i++)
      psum += g->fat.sigp_int[i];
    printf("%s leg: fatigue (Eq. 5.10) %.6g (%s s)\n", side_name(g->side), g->fat.total,
           unit_name);
    /* the name column as wide as the longest name (up to GM_NAME_MAX) */
    int nw = 6;
    for (int i = 0; i < g->m; i++) {
      const int w = (int)strlen(md.muscles[g->muscle[i]].name);
      nw = w > nw ? w : nw;
    }
    char us[32], up[32];
    snprintf(us, sizeof us, "share (%s s)", unit_name);
    snprintf(up, sizeof up, "int sigma^%g dt", p);
    printf("  %-*s %16s %8s %18s %8s\n", nw, "muscle", us, "%", up, "%");
    for (int i = 0; i < g->m; i++)
      printf("  %-*s %16.6g %8.2f %18.6g %8.2f\n", nw, md.muscles[g->muscle[i]].name,
             g->fat.share_int[i],
             g->fat.total > 0 ? 100.0 * g->fat.share_int[i] / g->fat.total : 0.0,
             g->fat.sigp_int[i], psum > 0 ? 100.0 * g->fat.sigp_int[i] / psum : 0.0);
  }
  printf("total fatigue, all legs: %.6g (%s s)%s\n", total, unit_name,
         nbad ? " -- over the solved rows only" : "");
  if (isfinite(distance))
    printf("Phi = fatigue / distance = %.6g / %.6g m = %.6g (%s s / m)\n", total, distance,
           ms_phi(total, distance), unit_name);
  if (!isfinite(total)) { /* stresses beyond what a double holds to the power p */
    fprintf(stderr, "%s: the fatigue is not finite: torques far beyond a leg's (N m expected)%s"
            "\n", tpath, have_out ? "; --out not written" : "");
    rc = GAIT_EXIT_FAIL;
    goto done; /* the output (with its non-finite rates) aborted */
  }
  if (have_out) {
    have_out = 0;
    if (gu_out_commit(&out) != 0) {
      /* the run worked, its file did not get written (a full disk, a size
         limit): a failure, not bad usage */
      fprintf(stderr, "gait muscles: %s: cannot write: %s\n", opath, strerror(errno));
      rc = GAIT_EXIT_FAIL;
      goto done;
    }
  }
  rc = nbad ? GAIT_EXIT_FAIL : GAIT_EXIT_OK;
done:
  gu_progress_end(&pr); /* cleared before any message below */
  if (have_out)
    gu_out_abort(&out);
  for (int l = 0; l < nleg; l++) {
    ms_free(legs[l].pb);
    free(taus[l]);
    free(forces[l]);
    free(rates[l]);
    free(stat[l]);
  }
  free(times);
  free(infos);
  free(line);
  free(hdr);
  fclose(tf);
  return rc;
}

const gait_command gait_cmd_muscles = {
  "muscles",
  "muscle forces and fatigue from joint torques (static optimisation)",
  cmd_muscles_run,
};
