beamride_add_test(test_dynamics SOURCES test_dynamics.cpp LIBS beamride_core LABELS dynamics unit)
