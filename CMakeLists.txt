cmake_minimum_required(VERSION 3.25)
project(gait VERSION 0.1.0 LANGUAGES C)

# Build settings shared by every target -------------------------------------
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GAIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GAIT_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(GAIT_BENCH_PEERS "Build the MuJoCo/Simbody/SUNDIALS comparison when present" ON)
# -march=native: the vector width and instructions of the building machine
# (AVX2 where present: bench/bench_sim about 8 % faster on the development
# machine).  The arithmetic stays the same: no floating-point contraction
# (-ffp-contract=off) and, on x86, no FMA or AVX-512 instructions (GCC 12's
# vectoriser fuses multiply-add pairs into AVX-512 / FMA "fmaddsub" even with
# contraction off), so runs are bit-identical with and without it (checked on
# the three walkers' 20 s runs).  Turn it off for binaries that must run on
# other processors (a cluster of mixed machines under MPI).
option(GAIT_NATIVE "Compile for the building machine's processor (-march=native)" ON)

add_compile_options(-Wall -Wextra -Werror -ffp-contract=off)
include(CheckCCompilerFlag)
if(GAIT_NATIVE)
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|i.86)$")
    set(GAIT_NATIVE_FLAGS -march=native -mno-fma -mno-fma4 -mno-avx512f)
  else()
    set(GAIT_NATIVE_FLAGS -march=native)
  endif()
  string(REPLACE ";" " " _gait_native "${GAIT_NATIVE_FLAGS}")
  set(CMAKE_REQUIRED_FLAGS "${_gait_native}")
  check_c_compiler_flag("" GAIT_HAVE_NATIVE_FLAGS)
  unset(CMAKE_REQUIRED_FLAGS)
  if(GAIT_HAVE_NATIVE_FLAGS)
    add_compile_options(${GAIT_NATIVE_FLAGS})
  endif()
endif()
# Code alignment: functions start on 64-byte and loop heads on 32-byte
# boundaries, so that a change in one function does not shift every other hot
# loop against the processor's fetch blocks.  Without it the wall time of
# unchanged code moved by up to 5 % with the link layout (bench/bench_sim;
# docs/model-notes.md, "Sixteenth stop").  Results are unaffected.
check_c_compiler_flag("-falign-functions=64" GAIT_HAVE_ALIGN_FUNCTIONS)
check_c_compiler_flag("-falign-loops=32" GAIT_HAVE_ALIGN_LOOPS)
if(GAIT_HAVE_ALIGN_FUNCTIONS AND GAIT_HAVE_ALIGN_LOOPS)
  add_compile_options(-falign-functions=64 -falign-loops=32)
endif()
add_compile_definitions(_POSIX_C_SOURCE=200809L)
if(GAIT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies ----------------------------------------------------------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(KLU_LIBRARY klu REQUIRED)
find_library(AMD_LIBRARY amd REQUIRED)
find_library(COLAMD_LIBRARY colamd REQUIRED)
find_library(BTF_LIBRARY btf REQUIRED)
find_library(SSCONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(gait_klu INTERFACE)
target_include_directories(gait_klu INTERFACE ${KLU_INCLUDE_DIR})
target_link_libraries(gait_klu INTERFACE ${KLU_LIBRARY} ${AMD_LIBRARY}
  ${COLAMD_LIBRARY} ${BTF_LIBRARY} ${SSCONFIG_LIBRARY})
find_library(M_LIBRARY m REQUIRED)
find_package(Threads REQUIRED)

enable_testing()

# The pipeline: generator -> generated -> runtime -> optimise ---------------
add_subdirectory(generator)
add_subdirectory(generated)
add_subdirectory(runtime)
add_subdirectory(optimise)
add_subdirectory(tests)
add_subdirectory(bench)
