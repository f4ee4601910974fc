# Flow-solver verification: exact Riemann solutions, Sedov, free stream on curvilinear blocks,
# immersed body, thread independence; plus the `beamride cfd` command end to end.
beamride_add_test(test_cfd
  SOURCES test_shock_tube.cpp test_solver.cpp test_sedov.cpp test_immersed.cpp test_walls.cpp test_axisymmetric.cpp test_cut_cell.cpp test_cfd_cli.cpp
    test_viscous_terms.cpp test_viscous_flows.cpp test_viscous_plate.cpp test_viscous_axisymmetric.cpp viscous_cases.cpp
  LIBS beamride_core nlohmann_json::nlohmann_json
  LABELS cfd
  SLOW FlatPlate.* Sphere.* Sedov.ShockRadiusAndEnergy Sedov.SymmetricUnderBoxSymmetries TaylorCouette.* Axisymmetric.AxisBlastFollowsSedov CutCell.SupersonicVortexConvergesAtSecondOrder CutCell.WeightedSupersonicVortexConvergesAtSecondOrder CutCell.SteadyMarchingPastACylinder)
add_dependencies(test_cfd beamride)
# The wall verification cases of `beamride cfd` (supersonic vortex, bow shock, wedge) against their
# exact or empirical references, through the case files' parser and runner.
beamride_add_test(test_cfd_cases
  SOURCES test_wall_cases.cpp
  LIBS beamride_studies
  LABELS cfd
  SLOW SupersonicVortex.StaircaseErrorFallsSlowerThanFirstOrder SupersonicVortex.CutCell* SupersonicVortex.Forest* BowShock.* Wedge.*)
