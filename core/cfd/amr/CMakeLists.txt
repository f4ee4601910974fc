# Adaptive refinement on p4est (docs/cfd.md, "Adaptive refinement"): its own library, so that only what
# uses a forest links p4est, libsc and MPI.
find_library(P4EST_LIBRARY p4est REQUIRED)
find_library(SC_LIBRARY sc REQUIRED)
find_package(MPI REQUIRED COMPONENTS C)
set(amr_sources amr_solver.cpp amr_vtk.cpp forest2.cpp forest3.cpp ../../coupling/pulse_forest.cpp
  ../../coupling/flow_plane.cpp)
add_library(beamride_amr STATIC ${amr_sources})
# forest2.cpp and forest3.cpp compile the same forest for p4est and p8est, whose headers cannot meet in
# one unit: never combined in the unity build.
set_target_properties(beamride_amr PROPERTIES UNITY_BUILD OFF)
target_link_libraries(beamride_amr PUBLIC beamride_core PRIVATE ${P4EST_LIBRARY} ${SC_LIBRARY} MPI::MPI_C)
set_source_files_properties(${amr_sources} PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
target_compile_definitions(beamride_amr PRIVATE OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
