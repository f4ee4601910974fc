# The finite-volume flow solver (DESIGN §4.4): one file per scheme.
target_sources(beamride_core PRIVATE
  grid.cpp
  boundary.cpp
  body_of_revolution.cpp
  immersed.cpp
  solver.cpp
  energy_deposition.cpp
  blast.cpp
  vtk.cpp
  sweep.cpp
  flux/ausmdv.cpp
  flux/hllc.cpp
  flux/hanel.cpp
  flux/select.cpp
  reconstruct/first_order.cpp
  reconstruct/muscl_primitive.cpp
  reconstruct/muscl_characteristic.cpp
  reconstruct/select.cpp)

# sqrt must not set errno, or GCC cannot vectorize the row loops (it keeps a scalar call per face to
# report a negative argument; negative states are caught by the solver's own checks).
get_property(cfd_sources TARGET beamride_core PROPERTY SOURCES)
list(FILTER cfd_sources INCLUDE REGEX "/cfd/|^[a-z_]+\\.cpp$|^(flux|reconstruct)/")
set_source_files_properties(${cfd_sources} TARGET_DIRECTORY beamride_core PROPERTIES COMPILE_OPTIONS -fno-math-errno)
