/* mot_write.c — OpenSim .mot writer (see mot_write.h). */
#include "mot_write.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "gu_util.h"

const char *const mot_columns[MOT_NCOL + 1] = {
  "time",         "pelvis_tilt",   "pelvis_tx",     "pelvis_ty",    "hip_flexion_r",
  "knee_angle_r", "ankle_angle_r", "hip_flexion_l", "knee_angle_l", "ankle_angle_l"};

int mot_write(const char *path, const mot_data *d, char *err, size_t errlen)
{
  gu_out o;
  if (gu_out_open(&o, path)) {
    snprintf(err, errlen, "%s: %s", path, strerror(errno));
    return -1;
  }
  const double R2D = 57.29577951308232;
  fprintf(o.f, "%s\nversion=1\nnRows=%d\nnColumns=%d\ninDegrees=yes\nendheader\n",
          d->name ? d->name : "gait", d->n, MOT_NCOL);
  for (int c = 0; c < MOT_NCOL; c++)
    fprintf(o.f, "%s%s", c ? "\t" : "", mot_columns[c]);
  fputc('\n', o.f);
  for (int k = 0; k < d->n; k++) {
    fprintf(o.f, "%.6f\t%.6f\t%.6f\t%.6f", d->t[k], d->root[2][k] * R2D, d->root[0][k],
            d->root[1][k]);
    for (int s = 0; s < 2; s++)
      for (int j = 0; j < 3; j++) {
        const double v = d->q[s][j] ? d->q[s][j][k] * R2D : 0.0;
        fprintf(o.f, "\t%.6f", isfinite(v) ? v : 0.0);
      }
    fputc('\n', o.f);
  }
  if (gu_out_commit(&o)) {
    snprintf(err, errlen, "%s: %s", path, strerror(errno));
    return -1;
  }
  return 0;
}
