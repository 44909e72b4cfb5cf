# tests/: one <area>.cmake file per part of the toolchain, each adding its own
# CTest tests, so the parts can grow independently.
file(GLOB TEST_AREAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT TEST_AREAS)
foreach(area ${TEST_AREAS})
  include(${area})
endforeach()
