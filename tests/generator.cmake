# tests/generator.cmake — the generator (derivation, emitter, driver) and the
# code it emits for the built-in models (generated/CMakeLists.txt).
if(TARGET gait_generated AND TARGET gait_gen)
  set(_gen_tests outputs fd naive physics pendulum sach)
  foreach(t ${_gen_tests})
    add_executable(test_gen_${t} ${CMAKE_CURRENT_LIST_DIR}/test_gen_${t}.c)
    target_link_libraries(test_gen_${t} PRIVATE gait_generated gait_gen gait_model ${M_LIBRARY})
  endforeach()

  # M SPD, fwd vs dense solver, residual/genforce/contact/energy consistency
  add_test(NAME gen_outputs COMMAND test_gen_outputs ${PROJECT_SOURCE_DIR})
  # every emitted Jacobian vs central differences of the emitted functions
  add_test(NAME gen_fd COMMAND test_gen_fd ${PROJECT_SOURCE_DIR})
  # emitted code vs the interpreter on the unsimplified (naive) graph, per
  # model (and its baked variant) to keep each test short under the sanitizers
  foreach(name ${GAIT_GEN_NAMES})
    if(name MATCHES "_baked$")
      continue()
    endif()
    set(_baked "")
    if("${name}_baked" IN_LIST GAIT_GEN_NAMES)
      set(_baked ${name}_baked)
    endif()
    add_test(NAME gen_naive_${name} COMMAND test_gen_naive ${PROJECT_SOURCE_DIR} ${name} ${_baked})
  endforeach()
  # energy and momentum conservation of the free, flailing walker (RK4)
  add_test(NAME gen_physics COMMAND test_gen_physics ${PROJECT_SOURCE_DIR})
  # pendulum, driven pendulum (thesis 3.1.2), double pendulum vs closed forms
  add_test(NAME gen_pendulum COMMAND test_gen_pendulum ${PROJECT_SOURCE_DIR})
  set_tests_properties(gen_pendulum PROPERTIES SKIP_RETURN_CODE 77)
  # SACH weld torque vs a free-coordinate twin and Newton-Euler on the foot
  add_test(NAME gen_sach COMMAND test_gen_sach ${PROJECT_SOURCE_DIR})

  # gaitgen, `gait generate`, `gait inspect`: bad models, usage, determinism
  add_executable(test_gen_clidrv ${CMAKE_CURRENT_LIST_DIR}/test_gen_clidrv.c
    ${PROJECT_SOURCE_DIR}/runtime/cli/cmd_generate.c ${PROJECT_SOURCE_DIR}/runtime/cli/cmd_inspect.c)
  target_include_directories(test_gen_clidrv PRIVATE ${PROJECT_SOURCE_DIR}/runtime/cli)
  target_link_libraries(test_gen_clidrv PRIVATE gait_gen gait_model ${M_LIBRARY})
  add_executable(test_gen_cli ${CMAKE_CURRENT_LIST_DIR}/test_gen_cli.c)
  target_link_libraries(test_gen_cli PRIVATE gait_generated gait_gen gait_model ${M_LIBRARY})
  add_test(NAME gen_cli COMMAND test_gen_cli ${PROJECT_SOURCE_DIR} $<TARGET_FILE:gaitgen>
    $<TARGET_FILE:test_gen_clidrv> ${CMAKE_CURRENT_BINARY_DIR}/gen_cli_tmp)

  # the checked-in generated/ equals a fresh generation
  set(_pairs "")
  foreach(name ${GAIT_GEN_CHECKED_IN})
    foreach(ext c h)
      list(APPEND _pairs ${GAIT_GEN_DIR}/${name}.${ext} ${PROJECT_SOURCE_DIR}/generated/${name}.${ext})
    endforeach()
  endforeach()
  add_executable(test_gen_checkedin ${CMAKE_CURRENT_LIST_DIR}/test_gen_checkedin.c)
  target_link_libraries(test_gen_checkedin PRIVATE gait_util)
  add_test(NAME gen_checked_in COMMAND test_gen_checkedin ${CMAKE_BINARY_DIR} ${_pairs})
endif()

# the progress line of long work (gu_progress): text, rate, time left, throttle
if(TARGET gait_util)
  add_executable(test_progress ${CMAKE_CURRENT_LIST_DIR}/test_progress.c)
  target_link_libraries(test_progress PRIVATE gait_util ${M_LIBRARY})
  add_test(NAME progress COMMAND test_progress)
  # JSON output (gu_json_*): escapes, non-finite numbers, against tests/test_json.h
  add_executable(test_json ${CMAKE_CURRENT_LIST_DIR}/test_json.c)
  target_link_libraries(test_json PRIVATE gait_util ${M_LIBRARY})
  add_test(NAME json COMMAND test_json)
  # gu_mkdir (mkdir -p, refusing files) against stat
  add_executable(test_util ${CMAKE_CURRENT_LIST_DIR}/test_util.c)
  target_link_libraries(test_util PRIVATE gait_util)
  add_test(NAME util COMMAND test_util)
endif()
