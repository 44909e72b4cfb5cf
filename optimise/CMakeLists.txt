# optimise/: pattern search and parallel evaluation.  optimise/*.c -> gait_opt,
# except opt_mpi*.c, which become gait_opt_mpi when an MPI is installed.
file(GLOB OPT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
file(GLOB OPT_MPI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/opt_mpi*.c)
if(OPT_MPI_SOURCES)
  list(REMOVE_ITEM OPT_SOURCES ${OPT_MPI_SOURCES})
endif()
if(OPT_SOURCES)
  add_library(gait_opt STATIC ${OPT_SOURCES})
  target_include_directories(gait_opt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(gait_opt PUBLIC gait_util Threads::Threads ${M_LIBRARY})
  if(TARGET gait_rt)
    target_link_libraries(gait_opt PUBLIC gait_rt)
  endif()
endif()

# PLplot with its cairo PNG driver (pngcairo) draws the study's figures
# (plot_*.c): libplplot-dev and plplot-driver-cairo, scripts/install-deps.sh.
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
if(TARGET gait_opt)
  target_link_libraries(gait_opt PUBLIC PkgConfig::PLPLOT)
endif()

# MPI is optional: evaluation across machines (`mpirun -np N ...`) is built
# only when an MPI C library is found.  Users of gait_opt_mpi see GAIT_HAVE_MPI.
# Executables that use it must link MPI::MPI_C FIRST: the runtime pulls in
# sequential MUMPS (through Ipopt), which exports stub MPI_Init, MPI_Comm_rank,
# MPI_Finalize and MPI_Wtime that would otherwise shadow the real ones (every
# rank would be rank 0).  opt_mpi_search detects that and refuses to run.
find_package(MPI COMPONENTS C QUIET GLOBAL)
if(MPI_C_FOUND AND TARGET gait_opt AND OPT_MPI_SOURCES)
  add_library(gait_opt_mpi STATIC ${OPT_MPI_SOURCES})
  target_link_libraries(gait_opt_mpi PUBLIC gait_opt MPI::MPI_C)
  target_compile_definitions(gait_opt_mpi PUBLIC GAIT_HAVE_MPI=1)
  message(STATUS "optimise: MPI found (${MPIEXEC_EXECUTABLE}), building gait_opt_mpi")
else()
  message(STATUS "optimise: no MPI, building without gait_opt_mpi")
endif()

# The `gait` tool: runtime/cli/*.c, linked with every library that exists.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/runtime/cli/*.c)
add_executable(gait ${CLI_SOURCES})
target_include_directories(gait PRIVATE ${PROJECT_SOURCE_DIR}/runtime/cli)
# the built-in models and data, for a run outside the source tree
target_compile_definitions(gait PRIVATE GAIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET gait_opt_mpi)
  # libmpi first on the link line (see above).
  target_link_libraries(gait PRIVATE MPI::MPI_C)
endif()
foreach(lib gait_opt_mpi gait_opt gait_rt gait_gen gait_generated gait_model gait_util)
  if(TARGET ${lib})
    target_link_libraries(gait PRIVATE ${lib})
  endif()
endforeach()
set_target_properties(gait PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
