/* cmd_bench.c — `gait bench`: our equations of motion and stepper against
 * MuJoCo, Simbody and SUNDIALS on the same walker, and the driven pendulum of
 * thesis 3.1.2 (bench/peer_bench.c, docs/benchmarks.md). */
#include <stdio.h>
#include <string.h>

#include "gait_cli.h"
#include "gu_util.h"

#ifdef GAIT_HAVE_BENCH
#include "peer_bench.h"
#endif

static void usage(FILE *f)
{
  fprintf(f,
          "usage: gait bench [--out DIR] [--quick] [--model FILE] [--no-sim] [--no-pendulum]\n"
          "\n"
          "Side-by-side benchmark on the same model (docs/benchmarks.md):\n"
          "  1. agreement: M(q) and qdd at 100 random states, ours vs MuJoCo vs Simbody,\n"
          "     <= 1e-9 relative, else no timings are printed;\n"
          "  2. dynamics evaluation: ns per call (median and min of 61 interleaved\n"
          "     rounds, wall and thread CPU time), ratios against the targets;\n"
          "  3. whole simulation with our contact and controller forces in every\n"
          "     engine: work-precision (error vs wall time) for our BDF, CVODE and IDA\n"
          "     (each with the simulation's analytic Jacobian, and with difference\n"
          "     quotients), MuJoCo (Euler, RK4), Simbody (RK-Merson, Runge-Kutta 3,\n"
          "     semi-explicit Euler; its CPodes BDF aborts in Debian's Simbody 3.7);\n"
          "  4. the driven pendulum of thesis 3.1.2 beside Table 3.1.\n"
          "\n"
          "options:\n"
          "  --out DIR      also write DIR/bench.csv (every figure), DIR/machine.txt,\n"
          "                 DIR/normal.xml (the MJCF) and DIR/work_precision.png\n"
          "  --quick        agreement, Jacobian and convergence checks on 0.2 s (a few\n"
          "                 seconds; the times it prints are of those short runs, no\n"
          "                 timing rounds, no work_precision.png); exit 77 when a peer\n"
          "                 engine is missing\n"
          "  --model FILE   walker model (default models/normal.yaml)\n"
          "  --no-sim       skip part 3;  --no-pendulum  skip part 4\n"
          "\n"
          "MuJoCo's warnings are reported here; none go to MUJOCO_LOG.TXT.\n"
          "\n"
          "exit: 0 all checks pass, 1 a check failed (engines disagree, no convergence,\n"
          "      a Jacobian off its differences, a MuJoCo message escaping the hook),\n"
          "      2 usage or input error, 77 a peer engine is missing (--quick)\n");
}

static int run(int argc, char **argv)
{
#ifdef GAIT_HAVE_BENCH
  peer_bench_opts o;
  memset(&o, 0, sizeof o);
#endif
  for (int i = 1; i < argc; i++) {
    const char *a = argv[i];
    if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
      usage(stdout);
      return GAIT_EXIT_OK;
    }
#ifdef GAIT_HAVE_BENCH
    if (!strcmp(a, "--quick")) {
      o.quick = 1;
    } else if (!strcmp(a, "--no-sim")) {
      o.no_sim = 1;
    } else if (!strcmp(a, "--no-pendulum")) {
      o.no_pendulum = 1;
    } else if (!strcmp(a, "--out") || !strcmp(a, "--model")) {
      if (i + 1 >= argc || gu_is_option(argv[i + 1])) {
        fprintf(stderr, "gait bench: %s needs a value\n", a);
        return GAIT_EXIT_USAGE;
      }
      if (!strcmp(a, "--out"))
        o.out_dir = argv[++i];
      else
        o.model = argv[++i];
    } else {
      fprintf(stderr, "gait bench: unknown option '%s' (see gait bench --help)\n", a);
      return GAIT_EXIT_USAGE;
    }
#endif
  }
#ifdef GAIT_HAVE_BENCH
  return peer_bench_run(&o);
#else
  fprintf(stderr, "gait bench: this gait was built without bench/ (bench/peers.cmake)\n");
  return 77;
#endif
}

const gait_command gait_cmd_bench = {"bench", "compare with MuJoCo, Simbody, SUNDIALS", run};
