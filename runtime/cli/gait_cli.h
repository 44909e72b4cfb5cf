/* gait_cli.h — the `gait` tool's subcommands.
 *
 * Each subcommand lives in its own file cmd_<name>.c and defines one
 * gait_command; gait_main.c lists them.  Conventions every command follows:
 *   - `gait <cmd> --help` prints usage and every option, exit 0;
 *   - bad usage or bad input: one clear message on stderr naming the file,
 *     line and field where there is one, exit 2;
 *   - a run that worked but whose result is a failure the user asked to know
 *     about (a walker that fell, a failed check): exit 1;
 *   - output files are written whole or not at all (gu_out_* in gu_util.h);
 *   - progress lines only when stderr is a terminal (gu_stderr_is_tty()).
 */
#ifndef GAIT_CLI_H
#define GAIT_CLI_H

typedef struct gait_command {
  const char *name;
  const char *summary;             /* one line for `gait --help` */
  int (*run)(int argc, char **argv); /* argv[0] is the command name */
} gait_command;

/* The search back end shared by `gait optimise` and `gait tune-gains`
 * (opt_backend.c; the type is in optimise/gait_opt_cli.h). */
struct gopt_backend;
const struct gopt_backend *gait_opt_backend(void);

#define GAIT_EXIT_OK 0
#define GAIT_EXIT_FAIL 1
#define GAIT_EXIT_USAGE 2

#endif
