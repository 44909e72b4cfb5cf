# BDF stepper benchmark (not a test): dense LU vs KLU on stiff chains.
if(TARGET gait_rt)
  file(GLOB BDF_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/bench_bdf*.c)
  foreach(src ${BDF_BENCHES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE gait_rt)
  endforeach()
endif()
