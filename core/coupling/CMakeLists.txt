target_sources(beamride_core PRIVATE
  aero.cpp
  coupled_body.cpp
  pulse.cpp
  pulse_grid.cpp
  source_kernel.cpp
  wall_profile.cpp
  steady_cache.cpp)
