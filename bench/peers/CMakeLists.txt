# bench/peers/: the Simbody peer (C++), a shared library with a C interface
# (bench/peer_simbody.h), so nothing outside this directory needs CXX.
find_package(Simbody CONFIG QUIET)
if(NOT Simbody_FOUND)
  message(STATUS "gait bench: Simbody not found")
  return()
endif()
enable_language(CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_library(gait_peer_simbody SHARED ${CMAKE_CURRENT_SOURCE_DIR}/../peer_simbody.cc)
target_include_directories(gait_peer_simbody PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
# Simbody's headers trip -Wextra in places; our own code stays warning-clean
# under -Wall -Wextra, the headers are treated as system headers.
target_include_directories(gait_peer_simbody SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
target_link_libraries(gait_peer_simbody PRIVATE ${Simbody_LIBRARIES})
# Debian builds Simbody without NDEBUG, and some of its header classes change
# layout with NDEBUG: compile our side the same way or State access crashes.
target_compile_options(gait_peer_simbody PRIVATE -UNDEBUG)
# Export only the C interface: our copies of Simbody's inline functions must
# not interpose on the library's own (ELF symbol interposition).
set_target_properties(gait_peer_simbody PROPERTIES LINKER_LANGUAGE CXX
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
