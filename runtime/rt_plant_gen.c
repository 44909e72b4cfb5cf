/* rt_plant_gen.c — the plant on the generator's emitted code (gen_desc.h).
 * Until generated code is linked in, rt_plant_generated reports "none". */
#include "rt_plant.h"

int rt_plant_generated(rt_plant *p, const gm_model *m, char *err, size_t errlen)
{
  (void)p;
  (void)m;
  (void)err;
  (void)errlen;
  return 1;
}
