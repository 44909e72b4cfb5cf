# Generator benchmark (not a test): ns per call of the emitted M + bias,
# forward dynamics and residual + Jacobians (symbolic and baked), operation
# counts, generation time and compile time of the generated C.
if(TARGET gait_generated AND TARGET gait_gen)
  add_executable(bench_gen ${CMAKE_CURRENT_LIST_DIR}/bench_gen.c)
  target_link_libraries(bench_gen PRIVATE gait_generated gait_gen gait_model ${M_LIBRARY})
  target_compile_definitions(bench_gen PRIVATE
    GAIT_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
    GAIT_GEN_DIR="${GAIT_GEN_DIR}"
    GAIT_GEN_INCLUDE="${PROJECT_SOURCE_DIR}/generator")
endif()
