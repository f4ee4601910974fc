# Adaptive refinement on p4est (docs/cfd.md, "Adaptive refinement"): conservation with regridding,
# uniform flow across coarse-fine faces, a shock through a static coarse-fine interface, an advected
# pulse the forest follows, Sedov blasts against the uniform block and Sedov-Taylor; axisymmetric (x, r)
# forests: the uniform axisymmetric block at one level, rest, conservation, a blast on the axis; cut-cell
# walls (test_amr_cut.cpp): the uniform block with the same body at one level, rest, conservation and the
# wall impulse through regrids.
beamride_add_test(test_amr
  SOURCES test_amr.cpp test_amr_cut.cpp
  LIBS beamride_amr
  LABELS cfd amr
  SLOW AmrSedov.Octant3dFollowsSedovTaylor AmrCutCell.OneLevelForestIsTheUniformBlockSphere3d
       AmrCutCell.SupersonicCylinderStandOff)
# The coupled pulse on the forest (core/coupling/pulse_forest.hpp): one level is the uniform pulse
# (axisymmetric, 3-D), three levels reach its dU, the kernel's energy cell by cell, the frame shift, the
# wall loads by part.
beamride_add_test(test_amr_pulse
  SOURCES test_amr_pulse.cpp
  LIBS beamride_amr
  LABELS coupling amr
  SLOW AmrPulse.OneLevelForestIsTheUniformPulseAxisymmetric AmrPulse.OneLevelForestIsTheUniformPulse3d
       AmrPulse.ThreeLevelsReachTheUniformDeltaU)
# The sedov case's `refinement` object through `beamride cfd`.
beamride_add_test(test_amr_cli
  SOURCES test_amr_cli.cpp
  LIBS beamride_test_support nlohmann_json::nlohmann_json
  LABELS cfd amr)
add_dependencies(test_amr_cli beamride)
# The forest partitioned over MPI ranks: `mpirun -n 1, 2, 3 beamride cfd` against the plain run, 2-D, 3-D
# and axisymmetric; an error on one rank, bad input. Label mpi (OpenMPI's runtime is not clean under
# LeakSanitizer: the sanitizer job skips it).
if(BEAMRIDE_WITH_MPI)
  beamride_add_test(test_amr_mpi
    SOURCES test_amr_mpi.cpp
    LIBS beamride_test_support nlohmann_json::nlohmann_json
    LABELS cfd amr mpi
    SLOW AmrMpi.*)
  add_dependencies(test_amr_mpi beamride)
endif()
