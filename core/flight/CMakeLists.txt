target_sources(beamride_core PRIVATE
  equivalence.cpp
  flight.cpp)
