# tests/generator.cmake — the generator (derivation, emitter, driver) and the
# code it emits for the built-in models (generated/CMakeLists.txt).
if(TARGET gait_generated AND TARGET gait_gen)
  set(_gen_tests outputs fd naive)
  foreach(t ${_gen_tests})
    add_executable(test_gen_${t} ${CMAKE_CURRENT_LIST_DIR}/test_gen_${t}.c)
    target_link_libraries(test_gen_${t} PRIVATE gait_generated gait_gen gait_model ${M_LIBRARY})
  endforeach()

  # M SPD, fwd vs dense solver, residual/genforce/contact/energy consistency
  add_test(NAME gen_outputs COMMAND test_gen_outputs ${PROJECT_SOURCE_DIR})
  # every emitted Jacobian vs central differences of the emitted functions
  add_test(NAME gen_fd COMMAND test_gen_fd ${PROJECT_SOURCE_DIR})
  # emitted code vs the interpreter on the unsimplified (naive) graph
  add_test(NAME gen_naive COMMAND test_gen_naive ${PROJECT_SOURCE_DIR})
endif()
