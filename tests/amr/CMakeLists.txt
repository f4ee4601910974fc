# Adaptive refinement on p4est (docs/cfd.md, "Adaptive refinement"): conservation with regridding,
# uniform flow across coarse-fine faces, a shock through a static coarse-fine interface, an advected
# pulse the forest follows, Sedov blasts against the uniform block and Sedov-Taylor; axisymmetric (x, r)
# forests: the uniform axisymmetric block at one level, rest, conservation, a blast on the axis; cut-cell
# walls (test_amr_cut.cpp): the uniform block with the same body at one level, rest, conservation and the
# wall impulse through regrids; AUSM-DV's shock fix at one level against the block with it, planar, on
# the axis and at a cut-cell cylinder (test_amr_shock_fix.cpp); the far-field level cap's geometry about a
# body, and a blast on the capped forest: conservation, its shock radius (test_amr_far_field.cpp).
beamride_add_test(test_amr
  SOURCES test_amr.cpp test_amr_cut.cpp test_amr_shock_fix.cpp test_amr_far_field.cpp
  LIBS beamride_amr
  LABELS cfd amr
  SLOW AmrSedov.Octant3dFollowsSedovTaylor AmrCutCell.OneLevelForestIsTheUniformBlockSphere3d
       AmrCutCell.SupersonicCylinderStandOff)
# The coupled pulse on the forest (core/coupling/pulse_forest.hpp): one level is the uniform pulse
# (axisymmetric, 3-D; its pictures too), three levels reach its dU and give its pictures after the
# deposit, the kernel's energy cell by cell, the frame shift, the wall loads by part.
beamride_add_test(test_amr_pulse
  SOURCES test_amr_pulse.cpp
  LIBS beamride_amr
  LABELS coupling amr
  SLOW AmrPulse.OneLevelForestIsTheUniformPulseAxisymmetric AmrPulse.OneLevelForestIsTheUniformPulse3d
       AmrPulse.ThreeLevelsReachTheUniformDeltaU AmrPulse.PicturesOnThreeLevelsAreTheUniformBlocksTiles3d)
# The sedov case's `refinement` object through `beamride cfd`.
beamride_add_test(test_amr_cli
  SOURCES test_amr_cli.cpp
  LIBS beamride_test_support nlohmann_json::nlohmann_json
  LABELS cfd amr)
add_dependencies(test_amr_cli beamride)
# The forest partitioned over MPI ranks: `mpirun -n 1, 2, 3 beamride cfd` against the plain run, 2-D, 3-D
# and axisymmetric; an error on one rank, bad input; and with an embedded body (test_amr_mpi_body). Label mpi (OpenMPI's runtime is not clean under
# LeakSanitizer: the sanitizer job skips it).
if(BEAMRIDE_WITH_MPI)
  beamride_add_test(test_amr_mpi
    SOURCES test_amr_mpi.cpp
    LIBS beamride_test_support nlohmann_json::nlohmann_json
    LABELS cfd amr mpi
    SLOW AmrMpi.*)
  add_dependencies(test_amr_mpi beamride)
  # The embedded body on several ranks: amr_body_worker under `mpirun -n 1, 2, 3` against its plain run
  # (the cut-cell cases bit for bit, the refusals on every rank).
  add_executable(amr_body_worker amr_body_worker.cpp)
  target_link_libraries(amr_body_worker PRIVATE beamride_amr)
  target_include_directories(amr_body_worker PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(amr_body_worker PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  beamride_add_test(test_amr_mpi_body
    SOURCES test_amr_mpi_body.cpp
    LIBS beamride_test_support
    LABELS cfd amr mpi
    SLOW AmrMpiBody.*)
  target_compile_definitions(test_amr_mpi_body PRIVATE AMR_BODY_WORKER="$<TARGET_FILE:amr_body_worker>")
  add_dependencies(test_amr_mpi_body amr_body_worker)
endif()
