# tests/model.cmake — the model-file reader: shipped models against the thesis
# and data/ numbers, and one check per class of bad input.
if(TARGET gait_model)
  if(NOT DEFINED GAIT_DATA_DIR)
    set(GAIT_DATA_DIR "${PROJECT_SOURCE_DIR}/data" CACHE PATH
        "Reference data (CSV files with cited sources) used as test oracles")
  endif()
  foreach(t shipped errors)
    add_executable(test_model_${t} ${CMAKE_CURRENT_SOURCE_DIR}/test_model_${t}.c)
    target_link_libraries(test_model_${t} PRIVATE gait_model ${M_LIBRARY})
  endforeach()
  add_test(NAME model_shipped COMMAND test_model_shipped ${PROJECT_SOURCE_DIR} ${GAIT_DATA_DIR})
  add_test(NAME model_errors COMMAND test_model_errors ${PROJECT_SOURCE_DIR})
  # 77: the reference data directory is missing (the oracle is unavailable).
  set_tests_properties(model_shipped PROPERTIES SKIP_RETURN_CODE 77)
endif()
