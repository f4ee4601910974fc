# Adaptive refinement on p4est (docs/cfd.md, "Adaptive refinement"): conservation with regridding,
# uniform flow across coarse-fine faces, a shock through a static coarse-fine interface, Sedov blasts
# against the uniform block and Sedov-Taylor; plus the sedov case's `refinement` object through the CLI.
beamride_add_test(test_amr
  SOURCES test_amr.cpp
  LIBS beamride_amr
  LABELS cfd amr
  SLOW AmrSedov.Octant3dFollowsSedovTaylor)
