# core/coupling: the coupled pulse (flow solver + rigid body) against exact references and its own
# symmetries; `beamride pulse` and the single_pulse study end to end.
beamride_add_test(test_coupling SOURCES test_aero.cpp test_coupled_body.cpp test_pulse.cpp test_pulse_viscous.cpp test_source_kernel.cpp LIBS beamride_core LABELS coupling
  SLOW Aero.AFlatDiscHasTheSameDragOnAxisymmetricAnd3DBlocks Aero.NormalForceOpposesTheLateralVelocityAndGrowsWithTheAngle Pulse.AxisymmetricAndThreeDConvergeTogether Pulse.OnAxisNoLateralLoadAndDeltaUIsImpulseOverMass Pulse.ScaledVehiclesAreDynamicallyEquivalent CoupledBody.MovingThroughStillAirEqualsAtRestInAStream)
find_package(EXPAT REQUIRED)
beamride_add_test(test_pulse_cli SOURCES test_pulse_cli.cpp test_pulse_fields.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 nlohmann_json::nlohmann_json EXPAT::EXPAT LABELS coupling integration)
add_dependencies(test_pulse_cli beamride)
beamride_add_test(test_datamap_cli SOURCES test_datamap_cli.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS coupling integration
  SLOW DatamapCli.MirroredNodesEqualTheNodesComputedExplicitly)
add_dependencies(test_datamap_cli beamride)
beamride_add_test(test_aero_cli SOURCES test_aero_cli.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS coupling integration
  SLOW AeroCli.StudyRunsOnePointPerRunAndFromStudyGivesTheCaseTables AeroCli.WritesCoefficientsTablesAndAVehicleTheFlightFlies AeroCli.FromStudyTakesThePointsOfTheCurrentDefinition)
add_dependencies(test_aero_cli beamride)
