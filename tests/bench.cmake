# gait bench --quick: agreement of M(q) and qdd across our code, MuJoCo and
# Simbody; the analytic Jacobians handed to CVODE and IDA against central
# differences; each engine's trajectory converging toward the reference as
# its tolerance / step shrinks; MuJoCo's warnings routed through our hook,
# none written to MUJOCO_LOG.TXT (bench/peer_bench.c).  Checks agreement,
# never timings.  Exit 77 (SKIP) when a peer engine was not found at build
# time.  It runs in its own empty directory, so a MUJOCO_LOG.TXT appearing
# there is the bench's own.  About 1 s (4 s under ASan+UBSan).
# bench/ is configured after tests/, so test for its inputs, not its target
# (add_test resolves the target name at generation time).
if(TARGET gait_rt AND TARGET gait_model AND TARGET gait
   AND EXISTS ${PROJECT_SOURCE_DIR}/bench/bench_peer_run.c)
  set(GAIT_BENCH_QUICK_WD ${CMAKE_CURRENT_BINARY_DIR}/bench_quick.wd)
  file(MAKE_DIRECTORY ${GAIT_BENCH_QUICK_WD})
  add_test(NAME bench_quick COMMAND bench_peer_run --quick
    WORKING_DIRECTORY ${GAIT_BENCH_QUICK_WD})
  set_tests_properties(bench_quick PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
    LABELS bench)
  # A contact-switching controller sets its states at touchdown events the
  # peers cannot reproduce: refused (exit 2, the file and the key named)
  # before any peer is built.
  add_test(NAME bench_refuses_contact_switch COMMAND sh -c
    "sed 's/^    blend: 0.01 /    contact_switch: true\\n    blend: 0.01 /' \
'${PROJECT_SOURCE_DIR}/models/normal.yaml' > cs.yaml && grep -q 'contact_switch: true' cs.yaml \
&& { $<TARGET_FILE:bench_peer_run> --quick --model cs.yaml 2> err.txt; test $? -eq 2; } \
&& grep -q 'cs.yaml: controller contact_switch: true is not benchmarked' err.txt"
    WORKING_DIRECTORY ${GAIT_BENCH_QUICK_WD})
  set_tests_properties(bench_refuses_contact_switch PROPERTIES TIMEOUT 60 LABELS bench)
  # --out: bench.csv is RFC 4180, every record six fields (tests/bench_quick_csv.sh)
  add_executable(test_csv_fields ${CMAKE_CURRENT_LIST_DIR}/test_csv_fields.c)
  add_test(NAME bench_quick_csv COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/bench_quick_csv.sh
    $<TARGET_FILE:bench_peer_run> $<TARGET_FILE:test_csv_fields>
    WORKING_DIRECTORY ${GAIT_BENCH_QUICK_WD})
  set_tests_properties(bench_quick_csv PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
    LABELS bench)
endif()
