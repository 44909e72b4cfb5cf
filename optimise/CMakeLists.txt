# optimise/: pattern search and parallel evaluation.  optimise/*.c -> gait_opt.
file(GLOB OPT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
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

# The `gait` tool: runtime/cli/*.c, linked with every library that exists.
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/runtime/cli/*.c)
add_executable(gait ${CLI_SOURCES})
target_include_directories(gait PRIVATE ${PROJECT_SOURCE_DIR}/runtime/cli)
foreach(lib gait_opt gait_rt gait_gen gait_generated gait_model gait_util)
  if(TARGET ${lib})
    target_link_libraries(gait PRIVATE ${lib})
  endif()
endforeach()
set_target_properties(gait PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
