beamride_add_test(test_optics
  SOURCES test_geometry.cpp test_ray_tracer.cpp test_ray_impulse.cpp
  LIBS beamride_core
  LABELS optics)
