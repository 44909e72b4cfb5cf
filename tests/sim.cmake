# Walking simulation: numeric plant, physics checks, bad input, the walker.
if(TARGET gait_rt AND TARGET gait_model)
  add_executable(test_sim_physics ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_physics.c)
  target_link_libraries(test_sim_physics PRIVATE gait_rt gait_model)
  target_compile_definitions(test_sim_physics PRIVATE
    GAIT_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  add_test(NAME sim_physics COMMAND test_sim_physics)

  add_executable(test_sim_jac ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_jac.c)
  target_link_libraries(test_sim_jac PRIVATE gait_rt gait_model)
  target_compile_definitions(test_sim_jac PRIVATE
    GAIT_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  add_test(NAME sim_jac COMMAND test_sim_jac)

  add_executable(test_sim_ctrl ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_ctrl.c)
  target_link_libraries(test_sim_ctrl PRIVATE gait_rt gait_model)
  target_compile_definitions(test_sim_ctrl PRIVATE
    GAIT_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  add_test(NAME sim_ctrl COMMAND test_sim_ctrl)

  add_executable(test_verdict ${CMAKE_CURRENT_SOURCE_DIR}/test_verdict.c)
  target_link_libraries(test_verdict PRIVATE gait_rt gait_model)
  target_compile_definitions(test_verdict PRIVATE GAIT_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  add_test(NAME verdict COMMAND test_verdict)
  set_tests_properties(verdict PROPERTIES LABELS sim)

  add_executable(test_sim_walk ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_walk.c)
  target_link_libraries(test_sim_walk PRIVATE gait_rt gait_model)
  target_compile_definitions(test_sim_walk PRIVATE
    GAIT_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  add_test(NAME sim_walk COMMAND test_sim_walk)
  set_tests_properties(sim_walk PROPERTIES LABELS sim)
endif()
