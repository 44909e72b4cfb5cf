# generator/: the lowest layer.  Files are grouped into libraries by prefix so
# that each part can grow without editing this file:
#   gu_*.c  gait_util   small shared helpers (hashing, atomic output files)
#   gm_*.c  gait_model  the model-file reader (libyaml) and validation
#   gen_*.c gait_gen    the symbolic engine, mechanics derivation and C emitter
file(GLOB GU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gu_*.c)
file(GLOB GM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gm_*.c)
file(GLOB GEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gen_*.c)

add_library(gait_util STATIC ${GU_SOURCES})
target_include_directories(gait_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gait_util PUBLIC ${M_LIBRARY})

if(GM_SOURCES)
  add_library(gait_model STATIC ${GM_SOURCES})
  target_link_libraries(gait_model PUBLIC gait_util PkgConfig::YAML)
endif()

if(GEN_SOURCES)
  add_library(gait_gen STATIC ${GEN_SOURCES})
  target_link_libraries(gait_gen PUBLIC gait_model gait_util)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/gaitgen_main.c)
  # Stand-alone generator used by the build to (re)generate generated/*.{c,h}.
  add_executable(gaitgen gaitgen_main.c)
  target_link_libraries(gaitgen PRIVATE gait_gen)
endif()

if(GAIT_FUZZ AND GM_SOURCES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_model.c)
  add_executable(fuzz_model fuzz_model.c ${GM_SOURCES} ${GU_SOURCES})
  target_include_directories(fuzz_model PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(fuzz_model PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_model PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_model PRIVATE PkgConfig::YAML ${M_LIBRARY})
endif()
