beamride_add_test(test_db SOURCES test_db.cpp LIBS beamride_db LABELS unit)
beamride_add_test(test_migration SOURCES test_migration.cpp LIBS beamride_db LABELS unit)
beamride_add_test(test_claims SOURCES test_claims.cpp LIBS beamride_db LABELS unit)
beamride_add_test(test_grid_convergence SOURCES test_grid_convergence.cpp LIBS beamride_db LABELS unit)
