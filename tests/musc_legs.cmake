# tests/musc_legs.cmake — rt_musc: a model file's legs as muscle problems.
if(TARGET gait_rt)
  add_executable(test_musc_legs ${CMAKE_CURRENT_SOURCE_DIR}/test_musc_legs.c)
  target_link_libraries(test_musc_legs PRIVATE gait_rt)
  add_test(NAME musc_legs COMMAND test_musc_legs ${PROJECT_SOURCE_DIR})
  set_tests_properties(musc_legs PROPERTIES LABELS muscle)
endif()

# The normal walker's muscle activity is timed as in the thesis (7.2.5).
if(TARGET gait_rt)
  add_executable(test_musc_timing ${CMAKE_CURRENT_SOURCE_DIR}/test_musc_timing.c)
  target_link_libraries(test_musc_timing PRIVATE gait_rt)
  add_test(NAME musc_timing COMMAND test_musc_timing ${PROJECT_SOURCE_DIR})
  set_tests_properties(musc_timing PROPERTIES LABELS "muscle;sim")
endif()
