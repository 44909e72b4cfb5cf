# tests/sim_muscles.cmake — `gait simulate` with the muscle force distribution.
if(TARGET gait AND TARGET gait_util)
  add_executable(test_sim_cli_muscles ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_cli_muscles.c)
  target_link_libraries(test_sim_cli_muscles PRIVATE gait_util)
  add_test(NAME sim_cli_muscles COMMAND test_sim_cli_muscles $<TARGET_FILE:gait> ${PROJECT_SOURCE_DIR})
  set_tests_properties(sim_cli_muscles PROPERTIES LABELS "muscle;sim")
endif()
# `gait simulate --out`: samples.csv's named columns, events.csv against summary.json and the forces.
if(TARGET gait AND TARGET gait_util)
  add_executable(test_sim_out_files ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_out_files.c)
  target_link_libraries(test_sim_out_files PRIVATE gait_util)
  add_test(NAME sim_out_files COMMAND test_sim_out_files $<TARGET_FILE:gait> ${PROJECT_SOURCE_DIR})
  set_tests_properties(sim_out_files PROPERTIES LABELS "sim")
endif()
