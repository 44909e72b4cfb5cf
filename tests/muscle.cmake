# Muscle force distribution, fatigue and cost (runtime/ms_*.c).
# Data (PCSA, Winter's moments) is read from GAIT_MUSCLE_DATA_DIR; the tests
# that need it report "skipped" (exit 77) when it is absent.
if(TARGET gait_rt)
  if(EXISTS ${PROJECT_SOURCE_DIR}/data/winter2009_appendixA_joint_moments_every3rd.csv)
    set(_ms_data ${PROJECT_SOURCE_DIR}/data)
  else()
    get_filename_component(_ms_data ${PROJECT_SOURCE_DIR}/../shared/data ABSOLUTE)
  endif()
  set(GAIT_MUSCLE_DATA_DIR ${_ms_data} CACHE PATH
      "Directory with muscle_strength_9groups.csv and Winter's joint moments")

  add_executable(test_muscle ${CMAKE_CURRENT_LIST_DIR}/test_muscle.c)
  target_link_libraries(test_muscle PRIVATE gait_rt)

  add_test(NAME muscle_cases COMMAND test_muscle cases)
  add_test(NAME muscle_fatigue COMMAND test_muscle fatigue)
  # 500 torque vectors at p = 3 plus 100 each at p = 2, 2.5, 4 and on the
  # prosthetic leg: ~15 s in a release build.  Labelled no-sanitize: under
  # ASan each Ipopt solve costs ~0.1 s (MUMPS setup and Ipopt's timing calls),
  # so it takes minutes there; muscle_agree_60 covers the same code under ASan.
  add_test(NAME muscle_agree_500 COMMAND test_muscle agree ${GAIT_MUSCLE_DATA_DIR} 500)
  add_test(NAME muscle_agree_60 COMMAND test_muscle agree ${GAIT_MUSCLE_DATA_DIR} 60)
  add_test(NAME muscle_batch COMMAND test_muscle batch ${GAIT_MUSCLE_DATA_DIR} 100)
  # The full comparison: 10 000 torque vectors at p = 3 (plus 2 000 each at
  # p = 2, 2.5, 4 and on the prosthetic leg), one Ipopt solve each.
  add_test(NAME muscle_agree_10000 COMMAND test_muscle agree ${GAIT_MUSCLE_DATA_DIR} 10000)
  set_tests_properties(muscle_cases muscle_fatigue muscle_agree_500 muscle_agree_60
                       muscle_batch muscle_agree_10000 PROPERTIES
                       SKIP_RETURN_CODE 77 LABELS muscle)
  set_tests_properties(muscle_agree_500 PROPERTIES LABELS "muscle;no-sanitize")
  set_tests_properties(muscle_agree_10000 PROPERTIES LABELS "muscle;slow;no-sanitize"
                       TIMEOUT 3600)
endif()

# `gait muscles` end to end (skipped while the command is not registered).
if(TARGET gait_rt AND TARGET gait AND EXISTS ${PROJECT_SOURCE_DIR}/models/normal.yaml)
  add_executable(test_muscle_cli ${CMAKE_CURRENT_LIST_DIR}/test_muscle_cli.c)
  target_link_libraries(test_muscle_cli PRIVATE gait_rt)
  add_test(NAME muscle_cli COMMAND test_muscle_cli $<TARGET_FILE:gait>
           ${PROJECT_SOURCE_DIR}/models/normal.yaml ${GAIT_MUSCLE_DATA_DIR}
           ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(muscle_cli PROPERTIES SKIP_RETURN_CODE 77 LABELS muscle)
endif()

# The Ipopt muscle solver from four threads at once (MUMPS is not thread-safe:
# ms_ipopt.c serialises it); results equal to one thread's bit for bit.
if(TARGET gait_rt)
  find_package(Threads REQUIRED)
  add_executable(test_muscle_threads ${CMAKE_CURRENT_LIST_DIR}/test_muscle_threads.c)
  target_link_libraries(test_muscle_threads PRIVATE gait_rt Threads::Threads)
  # under the sanitizers an Ipopt solve costs ~0.1 s: 15 samples a thread there
  if(GAIT_SANITIZE)
    add_test(NAME muscle_threads COMMAND test_muscle_threads 15)
  else()
    add_test(NAME muscle_threads COMMAND test_muscle_threads 50)
  endif()
  set_tests_properties(muscle_threads PROPERTIES LABELS muscle TIMEOUT 120)
endif()
