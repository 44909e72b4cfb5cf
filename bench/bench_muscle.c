/* bench_muscle — muscle force distribution speed: microseconds per sample.
 *
 * 1000 samples = a 10 s run at 100 Hz: Winter's (2009) stride moments,
 * interpolated linearly, over repeated strides of 0.987 s, on the thesis's
 * Table 5.1 moment arms and the PCSA of data/muscle_strength_9groups.csv.
 * Methods: exact (dual Newton, warm-started from the previous sample),
 * Ipopt per sample warm-started, Ipopt cold per sample, Ipopt batched (one NLP
 * of 9000 variables).  Median of repeats; max force difference between methods.
 *
 * usage: bench_muscle [DATA_DIR] [repeats]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gu_util.h"
#include "ms.h"

enum { NJ = 3, NM = 9, NS = 1000 };
static const double table51_cm[NJ][NM] = {
  {-4.0, 9.0, 0.0, 0.0, -2.5, 10.0, 0.0, 0.0, 0.0},
  {-4.5, 4.5, -4.5, 4.5, 0.0, 0.0, 6.5, 0.0, 0.0},
  {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 6.0, -4.5, 6.0},
};
static const double pcsa_cm2[NM] = {46.76, 108.0, 200.0, 32.16, 93.68,
                                    77.76, 100.0, 120.0, 205.48};

static int cmp(const void *a, const void *b)
{
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

/* Winter's moments (thesis convention), 24 rows of one stride. */
static int read_winter(const char *dir, double *t, double (*tau)[NJ])
{
  char path[1024], line[2048];
  snprintf(path, sizeof path, "%s/winter2009_appendixA_joint_moments_every3rd.csv", dir);
  FILE *f = fopen(path, "r");
  if (!f)
    return 0;
  int n = 0, header = 1;
  while (fgets(line, sizeof line, f) && n < 64) {
    if (line[0] == '#')
      continue;
    if (header) {
      header = 0;
      continue;
    }
    /* frame,time_s,pct,ankle,knee,hip,grfx,grfy,Ma,Mk,Mh,Mpf,Mkext,Mhext */
    double v[14];
    char *s = line;
    int k = 0;
    for (; k < 14; k++) {
      v[k] = strtod(s, &s);
      if (*s == ',')
        s++;
    }
    t[n] = v[1];
    tau[n][0] = v[13];
    tau[n][1] = -v[12];
    tau[n][2] = v[11];
    n++;
  }
  fclose(f);
  return n;
}

int main(int argc, char **argv)
{
  const char *dir = argc > 1 ? argv[1] : GAIT_DATA_DIR;
  int reps = argc > 2 ? atoi(argv[2]) : 5;
  if (reps < 1)
    reps = 1;
  double wt[64], wtau[64][NJ];
  int nw = read_winter(dir, wt, wtau);
  if (nw < 10) {
    fprintf(stderr, "bench_muscle: cannot read Winter's moments under %s\n", dir);
    return 2;
  }
  double A[NJ * NM], pcsa[NM];
  for (int j = 0; j < NJ; j++)
    for (int i = 0; i < NM; i++)
      A[j * NM + i] = table51_cm[j][i] * 0.01;
  for (int i = 0; i < NM; i++)
    pcsa[i] = pcsa_cm2[i] * 1e-4;
  /* 10 s at 100 Hz over repeated strides */
  static double tau[NS * NJ], Fe[NS * NM], Fw[NS * NM], Fc[NS * NM], Fb[NS * NM];
  const double T = 0.987, T0 = wt[nw - 1] - wt[0];
  for (int k = 0; k < NS; k++) {
    double ph = fmod(0.01 * k, T) / T, tt = wt[0] + ph * T0;
    int r = 0;
    while (r < nw - 2 && wt[r + 1] < tt)
      r++;
    double s = (tt - wt[r]) / (wt[r + 1] - wt[r]);
    for (int j = 0; j < NJ; j++)
      tau[k * NJ + j] = (1 - s) * wtau[r][j] + s * wtau[r + 1][j];
  }
  ms_def d = ms_default_def();
  d.njoint = NJ;
  d.nmuscle = NM;
  d.arm = A;
  d.pcsa = pcsa;
  char err[256];
  ms_problem *pe = ms_new(&d, err, sizeof err);
  d.method = MS_IPOPT;
  ms_problem *pw = ms_new(&d, err, sizeof err);
  d.warm_start = 0;
  ms_problem *pc = ms_new(&d, err, sizeof err);
  if (!pe || !pw || !pc) {
    fprintf(stderr, "bench_muscle: %s\n", err);
    return 1;
  }
  double te[64], tw[64], tc[64], tb[64];
  long bad = 0, it_e = 0, it_w = 0, it_c = 0, it_b = 0;
  int ereps = reps * 20 > 64 ? 64 : reps * 20; /* the exact solver is cheap: more repeats */
  for (int r = 0; r < ereps; r++) {
    ms_reset(pe);
    it_e = 0;
    double t0 = gu_now();
    for (int k = 0; k < NS; k++) {
      ms_info in;
      bad += ms_solve(pe, tau + k * NJ, Fe + k * NM, &in) != MS_OK;
      it_e += in.iters;
    }
    te[r] = (gu_now() - t0) / NS * 1e6;
  }
  for (int r = 0; r < reps; r++) {
    ms_reset(pw);
    it_w = it_c = 0;
    double t0 = gu_now();
    for (int k = 0; k < NS; k++) {
      ms_info in;
      bad += ms_solve(pw, tau + k * NJ, Fw + k * NM, &in) != MS_OK;
      it_w += in.iters;
    }
    tw[r] = (gu_now() - t0) / NS * 1e6;
    t0 = gu_now();
    for (int k = 0; k < NS; k++) {
      ms_info in;
      bad += ms_solve(pc, tau + k * NJ, Fc + k * NM, &in) != MS_OK;
      it_c += in.iters;
    }
    tc[r] = (gu_now() - t0) / NS * 1e6;
    t0 = gu_now();
    ms_info bi;
    bad += ms_solve_batch(pw, NS, tau, Fb, NULL, &bi) != MS_OK;
    it_b = bi.iters;
    tb[r] = (gu_now() - t0) / NS * 1e6;
  }
  /* largest differences; a failed solve's NaN forces make the column NaN
     (fmax alone would pass over them) */
  double dw = 0, dc = 0, db = 0, fmx = 0;
  for (int k = 0; k < NS * NM; k++) {
    const double ew = fabs(Fw[k] - Fe[k]), ec = fabs(Fc[k] - Fe[k]), eb = fabs(Fb[k] - Fe[k]);
    dw = isnan(ew) || isnan(dw) ? NAN : fmax(dw, ew);
    dc = isnan(ec) || isnan(dc) ? NAN : fmax(dc, ec);
    db = isnan(eb) || isnan(db) ? NAN : fmax(db, eb);
    fmx = fmax(fmx, Fe[k]);
  }
  qsort(te, ereps, sizeof(double), cmp);
  qsort(tw, reps, sizeof(double), cmp);
  qsort(tc, reps, sizeof(double), cmp);
  qsort(tb, reps, sizeof(double), cmp);
  printf("muscle force distribution, %d samples (10 s at 100 Hz, Winter's moments), "
         "3 joints x 9 muscles, p = 3; median of %d repeats (exact: %d)\n",
         NS, reps, ereps);
  printf("  %-26s %10s %12s %22s\n", "method", "us/sample", "iter/sample",
         "max |F - F_exact| (N)");
  printf("  %-26s %10.3f %12.2f %22s\n", "exact (dual Newton, warm)", te[ereps / 2],
         (double)it_e / NS, "-");
  printf("  %-26s %10.1f %12.2f %22.3g\n", "ipopt per sample, warm", tw[reps / 2],
         (double)it_w / NS, dw);
  printf("  %-26s %10.1f %12.2f %22.3g\n", "ipopt per sample, cold", tc[reps / 2],
         (double)it_c / NS, dc);
  printf("  %-26s %10.1f %12.2f %22.3g\n", "ipopt batched (one NLP)", tb[reps / 2],
         (double)it_b, db);
  printf("  largest force %.1f N; failed solves %ld\n", fmx, bad);
  ms_free(pe);
  ms_free(pw);
  ms_free(pc);
  return bad ? 1 : 0;
}
