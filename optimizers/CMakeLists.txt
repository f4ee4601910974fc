# Problem/Optimizer interfaces, the real-coded GA, NLopt, Ipopt and dlib adapters, registry, test functions.
# Depends on nothing else of the project.
add_library(beamride_optimizers STATIC)
target_include_directories(beamride_optimizers PUBLIC ${PROJECT_SOURCE_DIR})
target_sources(beamride_optimizers PRIVATE
  optimizer.cpp
  evaluator.cpp
  ga.cpp
  nlopt_adapter.cpp
  ipopt_adapter.cpp
  dlib_adapter.cpp
  option_table.cpp
  nearest_names.cpp
  registry.cpp
  test_functions.cpp)
target_link_libraries(beamride_optimizers PUBLIC nlohmann_json::nlohmann_json NLopt::nlopt PkgConfig::IPOPT PkgConfig::DLIB OpenMP::OpenMP_CXX)
