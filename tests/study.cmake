# The study's outputs (optimise/study_*, cycle_*, mech_energy*, plot_*, mot_*,
# report_*; runtime/cli/cmd_study.c).  Unit tests against closed forms, then
# `gait study --quick` on the three shipped walkers and checks of every file
# it writes, and the report rendered in headless Chromium (skipped, exit 77,
# when chromium is not installed).
if(TARGET gait_opt AND EXISTS ${PROJECT_SOURCE_DIR}/runtime/cli/cmd_study.c)
  # fontconfig (under PLplot's cairo driver) keeps its caches at exit
  set(_study_env "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_LIST_DIR}/test_study_lsan.supp")
  add_executable(test_study ${CMAKE_CURRENT_LIST_DIR}/test_study.c)
  target_link_libraries(test_study PRIVATE gait_opt)
  foreach(case energy cycle table mot report plot)
    add_test(NAME study_${case} COMMAND test_study ${case} ${CMAKE_CURRENT_BINARY_DIR}/study_unit)
    set_tests_properties(study_${case} PROPERTIES LABELS study ENVIRONMENT "${_study_env}")
  endforeach()

  # the driver: cmd_study.c linked on its own (gait_main.c lists the commands)
  add_executable(test_study_drv ${CMAKE_CURRENT_LIST_DIR}/test_study_drv.c
                 ${PROJECT_SOURCE_DIR}/runtime/cli/cmd_study.c)
  target_include_directories(test_study_drv PRIVATE ${PROJECT_SOURCE_DIR}/runtime/cli)
  target_compile_definitions(test_study_drv PRIVATE GAIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_study_drv PRIVATE gait_opt)
  set(_study_out ${CMAKE_CURRENT_BINARY_DIR}/study_quick)
  add_test(NAME study_quick_run
           COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY
                   $<TARGET_FILE:test_study_drv> --quick --out ${_study_out}
                   --models-dir ${PROJECT_SOURCE_DIR}/models --data ${PROJECT_SOURCE_DIR}/data)
  set_tests_properties(study_quick_run PROPERTIES LABELS study FIXTURES_SETUP study_quick
                       TIMEOUT 120 ENVIRONMENT "${_study_env}")
  add_test(NAME study_quick_outputs COMMAND test_study outputs ${_study_out})
  set_tests_properties(study_quick_outputs PROPERTIES LABELS study
                       FIXTURES_REQUIRED study_quick)
  add_test(NAME study_usage COMMAND test_study usage $<TARGET_FILE:test_study_drv>
           ${PROJECT_SOURCE_DIR}/models ${CMAKE_CURRENT_BINARY_DIR}/study_usage)
  set_tests_properties(study_usage PROPERTIES LABELS study ENVIRONMENT "${_study_env}")
  # kill a study after its search's first poll, resume: the uninterrupted files
  add_test(NAME study_resume COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY
           $<TARGET_FILE:test_study> resume $<TARGET_FILE:test_study_drv>
           ${PROJECT_SOURCE_DIR}/models ${PROJECT_SOURCE_DIR}/data
           ${CMAKE_CURRENT_BINARY_DIR}/study_resume)
  set_tests_properties(study_resume PROPERTIES LABELS study TIMEOUT 300 ENVIRONMENT "${_study_env}")
  # a figure this run could not write: "not available" in the report, never
  # an earlier run's file of its name (tests/study_stale_figure.sh)
  add_test(NAME study_stale_figure
           COMMAND ${CMAKE_COMMAND} -E env --unset=DISPLAY
                   sh ${CMAKE_CURRENT_LIST_DIR}/study_stale_figure.sh
                   $<TARGET_FILE:test_study_drv> ${_study_out} ${PROJECT_SOURCE_DIR}/models
                   ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(study_stale_figure PROPERTIES LABELS study SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED study_quick TIMEOUT 120 ENVIRONMENT "${_study_env}")
  # The report in a real browser: the animation script must have drawn its
  # first frame (data-anim-ready="1" in the DOM Chromium dumps).
  add_test(NAME study_report_chromium
           COMMAND sh ${CMAKE_CURRENT_LIST_DIR}/study_chromium.sh ${_study_out}/report.html)
  set_tests_properties(study_report_chromium PROPERTIES LABELS study SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED study_quick TIMEOUT 90)
endif()
