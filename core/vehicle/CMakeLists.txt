target_sources(beamride_core PRIVATE
  scaling.cpp)
