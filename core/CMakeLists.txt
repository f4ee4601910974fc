# The physics library. Knows nothing of JSON studies, SQLite or reports.
# Each subsystem folder adds its sources to this one target with target_sources().
add_library(beamride_core STATIC)
target_include_directories(beamride_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(beamride_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)

foreach(sub dynamics vehicle optics cfd coupling impulse flight)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
