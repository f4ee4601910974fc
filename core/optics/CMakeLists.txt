target_sources(beamride_core PRIVATE
  beam.cpp
  deposition.cpp
  intersect.cpp
  ray_tracer.cpp)
