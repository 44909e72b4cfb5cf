# Optimiser benchmark (not a test): evaluations per second with 1 and 2
# threads and, when MPI is built, with mpirun -np 2.
if(TARGET gait_opt)
  add_executable(bench_opt ${CMAKE_CURRENT_LIST_DIR}/bench_opt.c)
  target_link_libraries(bench_opt PRIVATE gait_opt)
  if(TARGET gait_opt_mpi AND MPIEXEC_EXECUTABLE)
    add_executable(bench_opt_mpi ${CMAKE_CURRENT_LIST_DIR}/bench_opt_mpi.c)
    # MPI first: see optimise/CMakeLists.txt (sequential MUMPS's stub MPI).
    target_link_libraries(bench_opt_mpi PRIVATE MPI::MPI_C gait_opt_mpi)
    set(bench_mpi_flags "")
    execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE mpi_version
                    ERROR_QUIET)
    if(mpi_version MATCHES "Open MPI|OpenRTE")
      set(bench_mpi_flags "--allow-run-as-root --oversubscribe")
    endif()
    target_compile_definitions(bench_opt PRIVATE
      BENCH_MPIEXEC="${MPIEXEC_EXECUTABLE}" BENCH_MPI_FLAGS="${bench_mpi_flags}"
      BENCH_OPT_MPI="$<TARGET_FILE:bench_opt_mpi>")
    add_dependencies(bench_opt bench_opt_mpi)
  endif()
endif()
