/* test_gen_clidrv.c — a stand-in for the `gait` tool with just the
 * generator's subcommands (gait_cmd_generate, gait_cmd_inspect), so the tests
 * run them exactly as `gait generate ...` / `gait inspect ...` would.
 * usage: test_gen_clidrv generate|inspect ARGS... */
#include <stdio.h>
#include <string.h>

#include "gait_cli.h"

extern const gait_command gait_cmd_generate;
extern const gait_command gait_cmd_inspect;

int main(int argc, char **argv)
{
  const gait_command *const cmds[] = {&gait_cmd_generate, &gait_cmd_inspect};
  if (argc < 2)
    return GAIT_EXIT_USAGE;
  for (int i = 0; i < 2; i++)
    if (!strcmp(argv[1], cmds[i]->name))
      return cmds[i]->run(argc - 1, argv + 1);
  fprintf(stderr, "unknown command %s\n", argv[1]);
  return GAIT_EXIT_USAGE;
}
