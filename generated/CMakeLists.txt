# generated/: the emitted equations of motion (docs/generator.md).
#
# The build regenerates every built-in model with gaitgen into
# ${CMAKE_BINARY_DIR}/generated and compiles those fresh files into the library
# gait_generated, with a registry of their descriptors (gen_builtin_models[],
# gen_builtin_find, gen_builtin_find_name in generator/gen_desc.h).  The
# checked-in copies in this directory (shipped models only) must equal a fresh
# generation: the test gen_checked_in compares them byte for byte, and
#     cmake --build <build dir> --target update-generated
# copies the fresh files over them.
if(NOT TARGET gaitgen)
  return()
endif()

set(GAIT_GEN_DIR ${CMAKE_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${GAIT_GEN_DIR})

set(GAIT_GEN_NAMES "")        # every built-in model, symbolic first
set(GAIT_GEN_SOURCES "")
set(GAIT_GEN_CHECKED_IN "")   # names whose files are checked in here

# gait_gen_model(<name> <model file> [BAKE] [CHECKIN])
macro(gait_gen_model name file)
  cmake_parse_arguments(GGM "BAKE;CHECKIN" "" "" ${ARGN})
  set(_flags --name ${name})
  if(GGM_BAKE)
    list(APPEND _flags --bake)
  endif()
  add_custom_command(
    OUTPUT ${GAIT_GEN_DIR}/${name}.c ${GAIT_GEN_DIR}/${name}.h
    COMMAND gaitgen ${file} -o ${GAIT_GEN_DIR} ${_flags}
    DEPENDS ${file} gaitgen
    COMMENT "Generating equations of motion: ${name}"
    VERBATIM)
  list(APPEND GAIT_GEN_NAMES ${name})
  list(APPEND GAIT_GEN_SOURCES ${GAIT_GEN_DIR}/${name}.c)
  if(GGM_CHECKIN)
    list(APPEND GAIT_GEN_CHECKED_IN ${name})
  endif()
endmacro()

# Shipped models (checked in), then the test models that exist.
foreach(stem normal flexible-ankle sach)
  string(REPLACE "-" "_" name ${stem})
  if(EXISTS ${CMAKE_SOURCE_DIR}/models/${stem}.yaml)
    gait_gen_model(${name} ${CMAKE_SOURCE_DIR}/models/${stem}.yaml CHECKIN)
  endif()
endforeach()
# Re-run the configuration when test models appear or go.
file(GLOB _gait_test_models CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/models/*.yaml)
foreach(stem pendulum double_pendulum driven_pendulum)
  if(EXISTS ${CMAKE_SOURCE_DIR}/tests/models/${stem}.yaml)
    gait_gen_model(${stem} ${CMAKE_SOURCE_DIR}/tests/models/${stem}.yaml)
  endif()
endforeach()
# Baked variants (numbers folded in), for the benchmark.
if(EXISTS ${CMAKE_SOURCE_DIR}/models/normal.yaml)
  gait_gen_model(normal_baked ${CMAKE_SOURCE_DIR}/models/normal.yaml BAKE)
endif()

# The registry: a build-tree source listing every descriptor.
set(_inc "")
set(_list "")
foreach(name ${GAIT_GEN_NAMES})
  string(APPEND _inc "#include \"${name}.h\"\n")
  string(APPEND _list "  &${name}_desc,\n")
endforeach()
file(CONFIGURE OUTPUT ${GAIT_GEN_DIR}/gen_builtin.c CONTENT [=[
/* gen_builtin.c — written by generated/CMakeLists.txt: the built-in models. */
#include <string.h>

#include "gen_desc.h"
@_inc@
const gen_desc *const gen_builtin_models[] = {
@_list@  NULL
};

const gen_desc *gen_builtin_find(uint64_t structure_hash)
{
  for (int i = 0; gen_builtin_models[i]; i++)
    if (!gen_builtin_models[i]->baked && gen_builtin_models[i]->structure_hash == structure_hash)
      return gen_builtin_models[i];
  return NULL;
}

const gen_desc *gen_builtin_find_name(const char *name)
{
  for (int i = 0; gen_builtin_models[i]; i++)
    if (!strcmp(gen_builtin_models[i]->name, name))
      return gen_builtin_models[i];
  return NULL;
}
]=] @ONLY)

add_library(gait_generated STATIC ${GAIT_GEN_SOURCES} ${GAIT_GEN_DIR}/gen_builtin.c)
target_include_directories(gait_generated PUBLIC ${GAIT_GEN_DIR})
target_link_libraries(gait_generated PUBLIC gait_gen ${M_LIBRARY})

# Refresh the checked-in copies from the fresh generation.
set(_fresh "")
set(_copy "")
foreach(name ${GAIT_GEN_CHECKED_IN})
  foreach(ext c h)
    list(APPEND _fresh ${GAIT_GEN_DIR}/${name}.${ext})
    list(APPEND _copy COMMAND ${CMAKE_COMMAND} -E copy ${GAIT_GEN_DIR}/${name}.${ext}
         ${CMAKE_CURRENT_SOURCE_DIR}/${name}.${ext})
  endforeach()
endforeach()
string(JOIN " " _names ${GAIT_GEN_CHECKED_IN})
add_custom_target(update-generated ${_copy}
  DEPENDS ${_fresh}
  COMMENT "Copying freshly generated ${_names} into ${CMAKE_CURRENT_SOURCE_DIR}"
  VERBATIM)

# For tests/generator.cmake and bench/gen.cmake.
set(GAIT_GEN_DIR ${GAIT_GEN_DIR} PARENT_SCOPE)
set(GAIT_GEN_NAMES ${GAIT_GEN_NAMES} PARENT_SCOPE)
set(GAIT_GEN_CHECKED_IN ${GAIT_GEN_CHECKED_IN} PARENT_SCOPE)
