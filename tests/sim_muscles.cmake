# tests/sim_muscles.cmake — `gait simulate` with the muscle force distribution
# (sim_cli_muscles), and what `gait simulate --out` writes (sim_out_files:
# samples.csv's named columns, events.csv against summary.json and the forces,
# samples.csv as gait muscles' torque file).
if(TARGET gait AND TARGET gait_util)
  foreach(t sim_cli_muscles sim_out_files)
    add_executable(test_${t} ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.c)
    target_link_libraries(test_${t} PRIVATE gait_util)
    add_test(NAME ${t} COMMAND test_${t} $<TARGET_FILE:gait> ${PROJECT_SOURCE_DIR})
  endforeach()
  set_tests_properties(sim_cli_muscles PROPERTIES LABELS "muscle;sim")
  set_tests_properties(sim_out_files PROPERTIES LABELS "muscle;sim")
  # a file size limit and Ctrl-C: reported, no temporary left (tests/cli_signals.sh)
  add_test(NAME cli_signals COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_signals.sh
           $<TARGET_FILE:gait> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_signals)
  set_tests_properties(cli_signals PROPERTIES LABELS sim TIMEOUT 120)
endif()
