/* peer_model.h — peer_chain from a model file, and the MJCF writer. */
#ifndef PEER_MODEL_H
#define PEER_MODEL_H

#include <stddef.h>

#include "gm_model.h"
#include "peer_chain.h"

/* Fill c from model m (free planar root, no welds with reaction).  The
 * lumping is the numeric plant's (rt_plant_numeric).  Returns 0, or -1 with a
 * message in err. */
int peer_chain_from_model(const gm_model *m, peer_chain *c, char *err, size_t errlen);

/* MuJoCo options written into the MJCF. */
typedef struct peer_mjcf_opts {
  double timestep;          /* s */
  const char *integrator;   /* "Euler" or "RK4" */
  const char *source;       /* model file named in the header comment */
} peer_mjcf_opts;

/* Write the MJCF text of c into buf (size len, NUL-terminated).  Returns the
 * length written, or -1 when buf is too small. */
int peer_mjcf_write(const peer_chain *c, const peer_mjcf_opts *o, char *buf, size_t len);

#endif
