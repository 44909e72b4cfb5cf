/* bench_peer_run.c — `gait bench` as a stand-alone program (the same command
 * object, runtime/cli/cmd_bench.c), for the CTest test and for running the
 * benchmark without the rest of the tool:  bench_peer_run [--quick] [--out DIR]. */
#include "gait_cli.h"

extern const gait_command gait_cmd_bench;

int main(int argc, char **argv)
{
  return gait_cmd_bench.run(argc, argv);
}
