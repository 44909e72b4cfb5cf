/* cmd_generate.c — `gait generate MODEL.yaml -o DIR [--bake] [--dump-after PASS]
 * [--check]`: the generator's pipeline (generator/gen_driver.h), the same one
 * the build runs as `gaitgen`. */
#include "gait_cli.h"
#include "gen_driver.h"

static int run(int argc, char **argv) { return gen_driver_main(argc, argv, "gait generate"); }

const gait_command gait_cmd_generate = {
  "generate", "derive a model's equations of motion and emit C (-o DIR: DIR/<name>.{h,c})",
  run};
