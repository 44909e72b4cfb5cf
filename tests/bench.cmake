# gait bench --quick: agreement of M(q) and qdd across our code, MuJoCo and
# Simbody, and each engine's trajectory converging toward the reference as
# its tolerance / step shrinks (bench/peer_bench.c).  Checks agreement, never
# timings.  Exit 77 (SKIP) when a peer engine was not found at build time.
# bench/ is configured after tests/, so test for its inputs, not its target
# (add_test resolves the target name at generation time).
if(TARGET gait_rt AND TARGET gait_model AND TARGET gait
   AND EXISTS ${PROJECT_SOURCE_DIR}/bench/bench_peer_run.c)
  add_test(NAME bench_quick COMMAND bench_peer_run --quick)
  set_tests_properties(bench_quick PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
    LABELS bench)
endif()
