target_sources(beamride_core PRIVATE
  geometry.cpp
  scaling.cpp)
