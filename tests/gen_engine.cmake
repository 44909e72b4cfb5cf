# Tests of the generator's symbolic engine and C emitter (gen_expr.h, gen_emit.h).
if(TARGET gait_gen)
  set(GEN_ENGINE_RAND ${CMAKE_CURRENT_SOURCE_DIR}/test_gen_engine_rand.c)

  add_executable(test_gen_engine test_gen_engine.c ${GEN_ENGINE_RAND})
  target_link_libraries(test_gen_engine PRIVATE gait_gen)
  foreach(case hashcons fold diff naive subst copy check dump deep)
    add_test(NAME gen_engine_${case} COMMAND test_gen_engine ${case})
  endforeach()

  # The emitter test is split: a generator program writes engine_emitted.c at
  # build time, and a test program compiles it and compares it with gen_eval.
  add_executable(test_gen_engine_emit_gen test_gen_engine_emit_gen.c ${GEN_ENGINE_RAND})
  target_link_libraries(test_gen_engine_emit_gen PRIVATE gait_gen)
  set(GEN_ENGINE_EMITTED ${CMAKE_CURRENT_BINARY_DIR}/engine_emitted.c)
  add_custom_command(OUTPUT ${GEN_ENGINE_EMITTED}
    COMMAND test_gen_engine_emit_gen emit ${GEN_ENGINE_EMITTED}
    DEPENDS test_gen_engine_emit_gen
    COMMENT "Emitting the engine test functions")
  add_executable(test_gen_engine_emit test_gen_engine_emit.c ${GEN_ENGINE_RAND}
    ${GEN_ENGINE_EMITTED})
  target_link_libraries(test_gen_engine_emit PRIVATE gait_gen)
  add_test(NAME gen_engine_emit COMMAND test_gen_engine_emit)
  add_test(NAME gen_engine_emit_determinism COMMAND test_gen_engine_emit_gen determinism)
  add_test(NAME gen_engine_emit_reproducible
    COMMAND test_gen_engine_emit_gen compare ${GEN_ENGINE_EMITTED})
endif()
