# `gait optimise` / `gait tune-gains` on the walker (optimise/gait_obj*,
# gait_opt_cli*, runtime/cli/cmd_optimise.c, cmd_tune_gains.c).  The commands
# are linked into a small driver (gait_main.c lists the full tool's commands);
# tests/test_gait_opt.c runs it with short simulations and few variables.
if(TARGET gait_opt AND EXISTS ${PROJECT_SOURCE_DIR}/runtime/cli/cmd_optimise.c)
  add_executable(test_gait_opt_drv ${CMAKE_CURRENT_LIST_DIR}/test_gait_opt_drv.c
                 ${PROJECT_SOURCE_DIR}/runtime/cli/cmd_optimise.c
                 ${PROJECT_SOURCE_DIR}/runtime/cli/cmd_tune_gains.c
                 ${PROJECT_SOURCE_DIR}/runtime/cli/opt_backend.c)
  target_include_directories(test_gait_opt_drv PRIVATE ${PROJECT_SOURCE_DIR}/runtime/cli)
  if(TARGET gait_opt_mpi)
    # libmpi first on the link line (optimise/CMakeLists.txt: MUMPS's stub MPI)
    target_link_libraries(test_gait_opt_drv PRIVATE MPI::MPI_C gait_opt_mpi)
  else()
    target_link_libraries(test_gait_opt_drv PRIVATE gait_opt)
  endif()
endif()

if(TARGET test_gait_opt_drv)
  add_executable(test_gait_opt ${CMAKE_CURRENT_LIST_DIR}/test_gait_opt.c)
  target_link_libraries(test_gait_opt PRIVATE gait_opt)
  set(_gopt_scratch ${CMAKE_CURRENT_BINARY_DIR}/gait_opt.d)
  foreach(case penalty threads resume badinput reader layout tune restarts interrupt start)
    add_test(NAME gait_opt_${case}
             COMMAND test_gait_opt ${case} $<TARGET_FILE:test_gait_opt_drv>
                     ${PROJECT_SOURCE_DIR}/models ${_gopt_scratch}/${case})
    set_tests_properties(gait_opt_${case} PROPERTIES LABELS "optimise;gait_opt" TIMEOUT 300)
  endforeach()
  if(TARGET gait_opt_mpi AND MPIEXEC_EXECUTABLE)
    set(_gopt_mpi_flags)
    execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE _gopt_mpi_version
                    ERROR_QUIET)
    if(_gopt_mpi_version MATCHES "Open MPI|OpenRTE")
      set(_gopt_mpi_flags --allow-run-as-root --oversubscribe)
    endif()
    add_test(NAME gait_opt_mpi
             COMMAND test_gait_opt mpi $<TARGET_FILE:test_gait_opt_drv>
                     ${PROJECT_SOURCE_DIR}/models ${_gopt_scratch}/mpi
                     ${MPIEXEC_EXECUTABLE} ${_gopt_mpi_flags} ${MPIEXEC_NUMPROC_FLAG} 2)
    # OpenMPI's own allocations at MPI_Init/Finalize: lsan-mpi.supp, with the
    # same settings as tests/optimise.cmake (slow unwinding so the suppressions
    # see OpenMPI's frames; components kept loaded so their frames have names).
    set_tests_properties(gait_opt_mpi PROPERTIES LABELS "optimise;gait_opt" TIMEOUT 300
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_LIST_DIR}/lsan-mpi.supp:print_suppressions=0:fast_unwind_on_malloc=0;OMPI_MCA_mca_base_component_disable_dlclose=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMPI_MCA_rmaps_base_oversubscribe=1")
  endif()
endif()
