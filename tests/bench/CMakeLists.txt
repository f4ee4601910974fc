# Google Benchmark executables, one per component: tests/bench/bench_<component>.cpp -> build/bench/.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  beamride_add_bench(${name} SOURCES ${src} LIBS beamride_studies beamride_reports)
endforeach()
