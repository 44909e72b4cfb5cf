# Contact law, Fourier trajectories (and their sine and cosine, gen_math.h)
# and the Table A.2 fit (runtime/rt_contact, rt_traj, rt_fit and `gait fit`).
if(TARGET gait_rt)
  # Winter's stride table.  The tests carry their own copy of the columns they
  # need (test_fit_winter_data.c) and, when this file exists, also run on it.
  set(GAIT_WINTER_CSV "${PROJECT_SOURCE_DIR}/data/winter2009_appendixA_joint_angles_grf.csv"
      CACHE FILEPATH "Winter (2009) Appendix A joint-angle table used by the fit tests")

  add_executable(test_contact ${CMAKE_CURRENT_SOURCE_DIR}/test_contact.c)
  target_link_libraries(test_contact PRIVATE gait_rt)
  add_test(NAME contact COMMAND test_contact)

  # the inline sine and cosine of the generated code and the trajectories
  add_executable(test_gen_math ${CMAKE_CURRENT_SOURCE_DIR}/test_gen_math.c)
  target_link_libraries(test_gen_math PRIVATE gait_rt)
  add_test(NAME gen_math COMMAND test_gen_math)

  add_executable(test_traj ${CMAKE_CURRENT_SOURCE_DIR}/test_traj.c)
  target_link_libraries(test_traj PRIVATE gait_rt)
  add_test(NAME traj COMMAND test_traj)

  add_executable(test_fit ${CMAKE_CURRENT_SOURCE_DIR}/test_fit.c
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_fit_winter_data.c)
  target_link_libraries(test_fit PRIVATE gait_rt)
  if(EXISTS "${GAIT_WINTER_CSV}")
    add_test(NAME fit COMMAND test_fit "${GAIT_WINTER_CSV}")
  else()
    add_test(NAME fit COMMAND test_fit)
  endif()

  # Inverse kinematics of Winter's raw markers on our leg (--joint-def ik).
  set(GAIT_WINTER_MARKERS "${PROJECT_SOURCE_DIR}/data/raw/WinterTableA1_BMClab.txt"
      CACHE FILEPATH "Winter (2009) Table A.1 raw marker coordinates used by the IK test")
  if(EXISTS "${GAIT_WINTER_MARKERS}")
    add_executable(test_fit_ik ${CMAKE_CURRENT_SOURCE_DIR}/test_fit_ik.c)
    target_link_libraries(test_fit_ik PRIVATE gait_rt)
    add_test(NAME fit_ik COMMAND test_fit_ik "${GAIT_WINTER_MARKERS}" "${PROJECT_SOURCE_DIR}/models")
  endif()

  # `gait fit` through its gait_command entry point (independent of the table
  # of commands in gait_main.c).
  add_executable(test_fit_cli ${CMAKE_CURRENT_SOURCE_DIR}/test_fit_cli.c
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_fit_winter_data.c
                 ${PROJECT_SOURCE_DIR}/runtime/cli/cmd_fit.c)
  target_include_directories(test_fit_cli PRIVATE ${PROJECT_SOURCE_DIR}/runtime/cli)
  target_link_libraries(test_fit_cli PRIVATE gait_rt)
  if(EXISTS "${GAIT_WINTER_CSV}")
    add_test(NAME fit_cli COMMAND test_fit_cli "${GAIT_WINTER_CSV}")
  else()
    add_test(NAME fit_cli COMMAND test_fit_cli)
  endif()
endif()
