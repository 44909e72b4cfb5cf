# Walking-simulation benchmark: 10 s of the normal walker at rtol 1e-6.
if(TARGET gait_rt AND TARGET gait_model)
  add_executable(bench_sim ${CMAKE_CURRENT_SOURCE_DIR}/bench_sim.c)
  target_link_libraries(bench_sim PRIVATE gait_rt gait_model)
  target_compile_definitions(bench_sim PRIVATE GAIT_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
endif()

# Analysis tool for the walking controller (kinematic walk, per-step table).
if(TARGET gait_rt AND TARGET gait_model)
  add_executable(bench_sim_probe ${CMAKE_CURRENT_SOURCE_DIR}/bench_sim_probe.c)
  target_link_libraries(bench_sim_probe PRIVATE gait_rt gait_model)
endif()
