/* cmd_tune_gains.c — `gait tune-gains`: controller gain tuning by pattern search
 * (thesis 6.3.2); the driver is optimise/gait_opt_cli.c, the search back end
 * (threads, and MPI ranks under mpirun) is opt_backend.c. */
#include "gait_cli.h"
#include "gait_opt_cli.h"

static int run(int argc, char **argv)
{
  return gopt_cli_main(1, argc, argv, gait_opt_backend());
}

const gait_command gait_cmd_tune_gains = {
  "tune-gains", "controller gain tuning (thesis 6.3.2) by pattern search", run};
