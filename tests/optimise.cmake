# Optimiser tests: one executable per tests/test_opt_*.c (analytic objectives,
# no walker), plus the MPI test when gait_opt_mpi exists.
if(TARGET gait_opt)
  file(GLOB OPT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/test_opt_*.c)
  file(GLOB OPT_MPI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/test_opt_mpi*.c)
  if(OPT_MPI_TESTS)
    list(REMOVE_ITEM OPT_TESTS ${OPT_MPI_TESTS})
  endif()
  list(SORT OPT_TESTS)
  foreach(src ${OPT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE gait_opt)
    add_test(NAME ${name} COMMAND ${name})
    # Scratch files (checkpoints, logs) go to the test's own directory.
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${name}.d)
    set_tests_properties(${name} PROPERTIES LABELS "optimise" TIMEOUT 60
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${name}.d)
  endforeach()

  if(TARGET gait_opt_mpi AND MPIEXEC_EXECUTABLE)
    foreach(src ${OPT_MPI_TESTS})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} ${src})
      # MPI first: see optimise/CMakeLists.txt (sequential MUMPS's stub MPI).
      target_link_libraries(${name} PRIVATE MPI::MPI_C gait_opt_mpi)
      # OpenMPI refuses to run as root (CI runs as root) and more ranks than
      # cores without these flags; other MPIs do not know them.
      set(mpi_flags)
      execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE mpi_version
                      ERROR_QUIET)
      if(mpi_version MATCHES "Open MPI|OpenRTE")
        set(mpi_flags --allow-run-as-root --oversubscribe)
      endif()
      add_test(NAME ${name}
        COMMAND ${MPIEXEC_EXECUTABLE} ${mpi_flags} ${MPIEXEC_NUMPROC_FLAG} 2
                $<TARGET_FILE:${name}>)
      file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${name}.d)
      # OpenMPI's own allocations at MPI_Init/MPI_Finalize are reported as leaks
      # by LeakSanitizer; lsan-mpi.supp suppresses only OpenMPI's libraries.
      # The shared-memory transport's single-copy mechanism (CMA) needs ptrace
      # rights that containers often lack: use the plain copy path.
      set_tests_properties(${name} PROPERTIES LABELS "optimise;mpi" TIMEOUT 120
        WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${name}.d
        ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_LIST_DIR}/lsan-mpi.supp:print_suppressions=0:fast_unwind_on_malloc=0;OMPI_MCA_mca_base_component_disable_dlclose=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
    endforeach()
  endif()
endif()
