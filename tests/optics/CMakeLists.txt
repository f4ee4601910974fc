beamride_add_test(test_optics
  SOURCES test_ray_tracer.cpp test_ray_impulse.cpp
  LIBS beamride_core
  LABELS unit)
# Drives build/beamride: the optics command, an optics study and its report, the ray-impulse builder.
beamride_add_test(test_optics_cli
  SOURCES test_optics_cli.cpp
  LIBS beamride_test_support beamride_studies beamride_db SQLite::SQLite3
  LABELS integration)
add_dependencies(test_optics_cli beamride)
