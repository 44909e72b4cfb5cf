# bench/peers.cmake — `gait bench`: our equations of motion against MuJoCo,
# Simbody and SUNDIALS (CVODE, IDA) on the same walker (docs/benchmarks.md).
#
# Library gait_bench (bench/peer_*.c, bench/bench_pendulum*.c) is always
# built; each peer is compiled in only when found (GAIT_HAVE_MUJOCO,
# GAIT_HAVE_SUNDIALS, GAIT_HAVE_SIMBODY), and `gait bench` reports the missing
# ones (exit 77, which the CTest test treats as SKIP).  Simbody is C++: it is
# built in bench/peers/ as a SHARED library with a C interface, so the C
# `gait` executable links it with the C linker and CXX is enabled only there.
if(NOT TARGET gait_rt OR NOT TARGET gait_model OR NOT TARGET gait)
  return()
endif()

set(GAIT_PEERS_FOUND "")
set(GAIT_PEERS_MISSING "")

# MuJoCo (C API)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
# SUNDIALS 6 (CVODE, IDA, serial vectors, dense matrix and solver)
find_path(SUNDIALS_INCLUDE_DIR cvode/cvode.h)
foreach(lib cvode ida nvecserial sunmatrixdense sunlinsoldense)
  string(TOUPPER ${lib} LIBU)
  find_library(SUNDIALS_${LIBU}_LIBRARY sundials_${lib})
endforeach()
# PLplot (work-precision plot), cairo driver at run time
find_path(PLPLOT_INCLUDE_DIR plplot.h PATH_SUFFIXES plplot)
find_library(PLPLOT_LIBRARY plplot)

file(GLOB GAIT_BENCH_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_LIST_DIR}/peer_*.c ${CMAKE_CURRENT_LIST_DIR}/bench_pendulum*.c)
add_library(gait_bench STATIC ${GAIT_BENCH_SOURCES})
target_include_directories(gait_bench PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(gait_bench PUBLIC gait_rt gait_model gait_util ${M_LIBRARY})
if(TARGET gait_generated)
  target_link_libraries(gait_bench PUBLIC gait_generated)
  target_compile_definitions(gait_bench PRIVATE GAIT_HAVE_GENERATED=1)
endif()
option(GAIT_BENCH_USE_OPT "gait bench: the pendulum optimum also by opt_search" ON)
if(GAIT_BENCH_USE_OPT AND TARGET gait_opt AND EXISTS ${PROJECT_SOURCE_DIR}/optimise/opt_search.h)
  target_link_libraries(gait_bench PUBLIC gait_opt)
  target_compile_definitions(gait_bench PRIVATE GAIT_HAVE_OPT=1)
endif()
target_compile_definitions(gait_bench PRIVATE
  GAIT_BENCH_MODELS_DIR="${PROJECT_SOURCE_DIR}/models"
  GAIT_BENCH_TEST_MODELS_DIR="${PROJECT_SOURCE_DIR}/tests/models")

if(GAIT_BENCH_PEERS AND MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  target_include_directories(gait_bench PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(gait_bench PUBLIC ${MUJOCO_LIBRARY})
  target_compile_definitions(gait_bench PRIVATE GAIT_HAVE_MUJOCO=1)
  list(APPEND GAIT_PEERS_FOUND MuJoCo)
else()
  list(APPEND GAIT_PEERS_MISSING MuJoCo)
endif()

if(GAIT_BENCH_PEERS AND SUNDIALS_INCLUDE_DIR AND SUNDIALS_CVODE_LIBRARY
   AND SUNDIALS_IDA_LIBRARY AND SUNDIALS_NVECSERIAL_LIBRARY
   AND SUNDIALS_SUNMATRIXDENSE_LIBRARY AND SUNDIALS_SUNLINSOLDENSE_LIBRARY)
  target_include_directories(gait_bench PRIVATE ${SUNDIALS_INCLUDE_DIR})
  target_link_libraries(gait_bench PUBLIC ${SUNDIALS_CVODE_LIBRARY} ${SUNDIALS_IDA_LIBRARY}
    ${SUNDIALS_SUNLINSOLDENSE_LIBRARY} ${SUNDIALS_SUNMATRIXDENSE_LIBRARY}
    ${SUNDIALS_NVECSERIAL_LIBRARY})
  target_compile_definitions(gait_bench PRIVATE GAIT_HAVE_SUNDIALS=1)
  list(APPEND GAIT_PEERS_FOUND SUNDIALS)
else()
  list(APPEND GAIT_PEERS_MISSING SUNDIALS)
endif()

if(PLPLOT_INCLUDE_DIR AND PLPLOT_LIBRARY)
  target_include_directories(gait_bench PRIVATE ${PLPLOT_INCLUDE_DIR})
  target_link_libraries(gait_bench PUBLIC ${PLPLOT_LIBRARY})
  target_compile_definitions(gait_bench PRIVATE GAIT_HAVE_PLPLOT=1)
endif()

# Simbody: C++ in its own directory (enable_language needs directory scope).
if(GAIT_BENCH_PEERS)
  include(CheckLanguage)
  check_language(CXX)
  if(CMAKE_CXX_COMPILER)
    add_subdirectory(${CMAKE_CURRENT_LIST_DIR}/peers ${CMAKE_CURRENT_BINARY_DIR}/peers)
  endif()
endif()
if(TARGET gait_peer_simbody)
  target_link_libraries(gait_bench PUBLIC gait_peer_simbody)
  target_compile_definitions(gait_bench PRIVATE GAIT_HAVE_SIMBODY=1)
  list(APPEND GAIT_PEERS_FOUND Simbody)
else()
  list(APPEND GAIT_PEERS_MISSING Simbody)
endif()

# `gait bench` (runtime/cli/cmd_bench.c) calls into gait_bench.
target_link_libraries(gait PRIVATE gait_bench)
target_compile_definitions(gait PRIVATE GAIT_HAVE_BENCH=1)
message(STATUS "gait bench peers found: ${GAIT_PEERS_FOUND}; missing: ${GAIT_PEERS_MISSING}")

# Stand-alone programs bench/bench_peer_*.c (each with a main), linked with the
# `gait bench` command object.
file(GLOB GAIT_PEER_PROGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/bench_peer_*.c)
foreach(src ${GAIT_PEER_PROGS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${PROJECT_SOURCE_DIR}/runtime/cli/cmd_bench.c)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/runtime/cli)
  target_compile_definitions(${name} PRIVATE GAIT_HAVE_BENCH=1)
  target_link_libraries(${name} PRIVATE gait_bench)
endforeach()
