# bench/: benchmark programs (not tests).  One <area>.cmake file per benchmark.
file(GLOB BENCH_AREAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT BENCH_AREAS)
foreach(area ${BENCH_AREAS})
  include(${area})
endforeach()
