# Muscle force distribution benchmark (not a test): microseconds per sample for
# the exact dual-Newton solver, Ipopt warm-started per sample and Ipopt batched.
if(TARGET gait_rt)
  add_executable(bench_muscle ${CMAKE_CURRENT_LIST_DIR}/bench_muscle.c)
  target_link_libraries(bench_muscle PRIVATE gait_rt)
  target_compile_definitions(bench_muscle PRIVATE GAIT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endif()
