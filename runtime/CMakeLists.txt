# runtime/: stepper, contact, controller, muscles, simulation.  Every runtime/*.c
# goes into gait_rt; runtime/cli/*.c is the `gait` command-line tool.
file(GLOB RT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
if(RT_SOURCES)
  add_library(gait_rt STATIC ${RT_SOURCES})
  target_include_directories(gait_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(gait_rt PUBLIC gait_util gait_klu PkgConfig::IPOPT
                        Threads::Threads ${M_LIBRARY})
  if(TARGET gait_model)
    target_link_libraries(gait_rt PUBLIC gait_model)
  endif()
  if(TARGET gait_generated)
    target_link_libraries(gait_rt PUBLIC gait_generated)
  endif()
endif()
