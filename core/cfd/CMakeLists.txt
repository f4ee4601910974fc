# The finite-volume flow solver (DESIGN §4.4): one file per scheme.
target_sources(beamride_core PRIVATE
  grid.cpp
  boundary.cpp
  body_of_revolution.cpp
  immersed.cpp
  solver.cpp
  sweep.cpp
  flux/ausmdv.cpp
  flux/hllc.cpp
  flux/hanel.cpp
  flux/select.cpp
  reconstruct/first_order.cpp
  reconstruct/muscl_primitive.cpp
  reconstruct/muscl_characteristic.cpp
  reconstruct/select.cpp)
