/* test_study_drv.c — runs `gait study` through its command struct, so the
 * study's tests do not depend on the subcommand being registered in gait. */
#include "gait_cli.h"

extern const gait_command gait_cmd_study;

int main(int argc, char **argv)
{
  argv[0] = "study";
  return gait_cmd_study.run(argc, argv);
}
