/* mot_write.h — OpenSim motion files (.mot, "Storage" format) of a walker's
 * kinematics.
 *
 * Header: the name line, version=1, nRows, nColumns, inDegrees=yes,
 * endheader; then a tab-separated row of column labels and one row per
 * sample.  Columns (OpenSim gait10dof18musc / gait2392 coordinate names):
 *   time            s
 *   pelvis_tilt     deg  = our root (trunk) pitch: both CCW-positive seen
 *                          from the right (rotation about OpenSim's +z)
 *   pelvis_tx       m    = x of our root origin (the hip joint centre)
 *   pelvis_ty       m    = y of our root origin (floor at 0)
 *   hip_flexion_r   deg  = our hip coordinate (+ = flexion, same sign)
 *   knee_angle_r    deg  = our knee coordinate (+ = extension, so flexion is
 *                          negative, as OpenSim's knee_angle)
 *   ankle_angle_r   deg  = our ankle coordinate (+ = dorsiflexion, as OpenSim)
 *   ..._l           the same for the left leg
 * A welded (SACH) ankle is written at its weld angle; the trunk is rigid, so
 * there is no lumbar column.  Written whole or not at all (gu_out).
 */
#ifndef MOT_WRITE_H
#define MOT_WRITE_H

#include <stddef.h>

typedef struct mot_data {
  const char *name;     /* first header line (e.g. "normal initial gait") */
  int n;                /* rows */
  const double *t;      /* [n] s */
  const double *root[3];        /* [n] x m, y m, pitch rad */
  const double *q[2][3];        /* [n] rad, model coordinates [side r,l][hip knee ankle] */
} mot_data;

/* Column labels, in file order (MOT_NCOL, then NULL). */
#define MOT_NCOL 10
extern const char *const mot_columns[MOT_NCOL + 1];

/* Write path. Returns 0 or -1 with a message in err. */
int mot_write(const char *path, const mot_data *d, char *err, size_t errlen);

#endif
