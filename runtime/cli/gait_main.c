/* gait — predictive gait simulation toolchain: one tool, many subcommands. */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "gu_util.h"

#include "gait_cli.h"

extern const gait_command gait_cmd_generate;
extern const gait_command gait_cmd_inspect;
extern const gait_command gait_cmd_simulate;
extern const gait_command gait_cmd_muscles;
extern const gait_command gait_cmd_fit;
extern const gait_command gait_cmd_optimise;
extern const gait_command gait_cmd_tune_gains;
extern const gait_command gait_cmd_study;
extern const gait_command gait_cmd_bench;

/* Subcommands, in the order `gait --help` lists them. */
static const gait_command *const commands[] = {
  &gait_cmd_generate,
  &gait_cmd_inspect,
  &gait_cmd_simulate,
  &gait_cmd_muscles,
  &gait_cmd_fit,
  &gait_cmd_optimise,
  &gait_cmd_tune_gains,
  &gait_cmd_study,
  &gait_cmd_bench,
  NULL
};

static void usage(FILE *f)
{
  fprintf(f,
          "usage: gait <command> [options]\n"
          "       gait <command> --help\n\n"
          "Predictive gait simulation: model file -> equations of motion -> walking\n"
          "simulation -> muscle fatigue -> gait optimisation.\n\n"
          "commands:\n");
  for (int i = 0; commands[i]; i++)
    fprintf(f, "  %-12s %s\n", commands[i]->name, commands[i]->summary);
  fprintf(f, "\n  --version    print the version and exit\n");
}

int main(int argc, char **argv)
{
  if (argc < 2) {
    usage(stderr);
    return GAIT_EXIT_USAGE;
  }
  if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h") || !strcmp(argv[1], "help")) {
    usage(stdout);
    return GAIT_EXIT_OK;
  }
  if (!strcmp(argv[1], "--version")) {
    printf("gait 0.1.0\n");
    return GAIT_EXIT_OK;
  }
  for (int i = 0; commands[i]; i++)
    if (!strcmp(argv[1], commands[i]->name)) {
      /* a file size limit (ulimit -f) is a write error (EFBIG) that the
         writer reports and cleans up after, not a kill that leaves its
         temporary file */
      signal(SIGXFSZ, SIG_IGN);
      /* Ctrl-C / SIGTERM: the temporary files being written are removed and
         the process ends by the signal (a command with more to say, such as
         optimise or study, arms its own note) */
      static char note[160];
      snprintf(note, sizeof note,
               "\ngait %s: interrupted: no output file was left half-written\n",
               commands[i]->name);
      gu_cleanup_arm(note);
      return commands[i]->run(argc - 1, argv + 1);
    }
  fprintf(stderr, "gait: unknown command '%s' (see 'gait --help')\n", argv[1]);
  return GAIT_EXIT_USAGE;
}
