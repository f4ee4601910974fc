# Problem/Optimizer interfaces, the real-coded GA, NLopt and Ipopt adapters, registry.
# Depends on nothing else of the project.
add_library(beamride_optimizers STATIC)
target_include_directories(beamride_optimizers PUBLIC ${PROJECT_SOURCE_DIR})
target_sources(beamride_optimizers PRIVATE
  optimizer.cpp)
target_link_libraries(beamride_optimizers PUBLIC nlohmann_json::nlohmann_json NLopt::nlopt PkgConfig::IPOPT OpenMP::OpenMP_CXX)
