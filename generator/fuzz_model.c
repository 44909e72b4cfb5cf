/* fuzz_model.c — libFuzzer target for the model-file reader.
 *
 * Any byte string must either load or fail with exactly one message of the
 * form "FILE:LINE: FIELD: what" (no newline), never crash, leak or hang.
 * Built with -DGAIT_FUZZ=ON and clang (generator/CMakeLists.txt); run as in
 * scripts/test.sh with the shipped model files as the seed corpus.
 */
#include "gm_model.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static gm_model m;
  char err[512];
  memset(err, 0x55, sizeof err);
  int rc = gm_model_load_mem("fuzz.yaml", (const char *)data, size, &m, err, sizeof err);
  if (rc != 0) {
    int line;
    char colon;
    if (!memchr(err, 0, sizeof err) || strchr(err, '\n') ||
        sscanf(err, "fuzz.yaml:%d%c", &line, &colon) != 2 || colon != ':' || line < 0 ||
        !strstr(err, ": ") || strlen(err) < 12)
      abort(); /* malformed message */
  } else {
    /* a loaded model satisfies the invariants the consumers rely on */
    if (m.nbody < 1 || m.nbody > GM_MAX_BODIES || m.bodies[0].parent != -1) abort();
    for (int i = 1; i < m.nbody; i++)
      if (m.bodies[i].parent < 0 || m.bodies[i].parent >= i || !(m.bodies[i].mass > 0)) abort();
    for (int i = 0; i < m.ncontact; i++)
      if (m.contacts[i].body < 0 || m.contacts[i].body >= m.nbody) abort();
    for (int i = 0; i < m.nmuscle; i++)
      for (int j = 0; j < m.muscles[i].njoint; j++)
        if (m.muscles[i].joint_body[j] < 0 || m.muscles[i].joint_body[j] >= m.nbody) abort();
    for (int i = 0; i < m.ntraj; i++)
      if (m.traj[i].nharm < 1 || m.traj[i].nharm > GM_MAX_FOURIER) abort();
    /* the optimiser's value spans lie inside the text, each on the scalar
       that the reader read (its first byte is where the value's text starts) */
    static gm_spans sp;
    if (gm_model_spans((const char *)data, size, &m, &sp, err, sizeof err) != 0) abort();
    for (int i = 0; i < m.ntraj; i++) {
      const gm_span one[3] = {sp.c0[i], sp.kp[i], sp.kd[i]};
      for (int k = 0; k < 3; k++)
        if (one[k].start >= 0 && (one[k].end < one[k].start || (size_t)one[k].end > size))
          abort();
      for (int k = 0; k < sp.na[i] && k < GM_MAX_FOURIER; k++)
        if (sp.a[i][k].start >= 0 && (sp.a[i][k].end < sp.a[i][k].start ||
                                      (size_t)sp.a[i][k].end > size))
          abort();
      /* a plain number at c0's span reads as the value loaded */
      const gm_span c = sp.c0[i];
      char num[48];
      if (c.start >= 0 && c.end - c.start > 0 && c.end - c.start < (long)sizeof num) {
        memcpy(num, data + c.start, (size_t)(c.end - c.start));
        num[c.end - c.start] = 0;
        char *end;
        const double v = strtod(num, &end);
        if (*end == 0 && end != num && v != m.traj[i].c0 && !(v != v)) abort();
      }
    }
  }
  return 0;
}
