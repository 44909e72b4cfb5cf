/* test_gait_opt_drv.c — `gait optimise` and `gait tune-gains` linked on their
 * own (gait_main.c lists the commands of the full tool): argv[1] names the
 * command, the rest are its options. */
#include <stdio.h>
#include <string.h>

#include "gait_cli.h"

extern const gait_command gait_cmd_optimise;
extern const gait_command gait_cmd_tune_gains;

int main(int argc, char **argv)
{
  const gait_command *const cmds[] = {&gait_cmd_optimise, &gait_cmd_tune_gains};
  if (argc < 2) {
    fprintf(stderr, "usage: test_gait_opt_drv optimise|tune-gains [options]\n");
    return GAIT_EXIT_USAGE;
  }
  for (int i = 0; i < 2; i++)
    if (!strcmp(argv[1], cmds[i]->name))
      return cmds[i]->run(argc - 1, argv + 1);
  fprintf(stderr, "test_gait_opt_drv: unknown command '%s'\n", argv[1]);
  return GAIT_EXIT_USAGE;
}
