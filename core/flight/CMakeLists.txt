target_sources(beamride_core PRIVATE flight.cpp)
