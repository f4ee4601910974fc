# The finite-volume flow solver (docs/cfd.md): one file per scheme.
set(cfd_sources
  grid.cpp
  block_grids.cpp
  boundary.cpp
  body_of_revolution.cpp
  immersed.cpp
  cut_cell.cpp
  solver.cpp
  sweep.cpp
  solver_viscous.cpp
  solver_steady.cpp
  energy_deposition.cpp
  blast.cpp
  vtk.cpp
  flux/ausmdv.cpp
  flux/hllc.cpp
  flux/hanel.cpp
  flux/select.cpp
  reconstruct/first_order.cpp
  reconstruct/muscl_primitive.cpp
  reconstruct/muscl_characteristic.cpp
  reconstruct/select.cpp
  viscous/gradient.cpp
  viscous/viscous.cpp
  turbulence/spalart_allmaras.cpp
  turbulence/wall_distance.cpp
  implicit/lusgs.cpp)
target_sources(beamride_core PRIVATE ${cfd_sources})

# The row loops must vectorize: sqrt must not set errno (GCC otherwise keeps a scalar call per face to
# report a negative argument), and the conditional arms of the fluxes (sub/supersonic splittings) must be
# if-convertible without AVX-512 masks, which -ftrapping-math forbids. Non-physical states are caught by
# the solver's own checks, not by errno or floating-point traps.
set_source_files_properties(${cfd_sources} TARGET_DIRECTORY beamride_core
  PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
add_subdirectory(amr)
