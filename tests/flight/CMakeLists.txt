beamride_add_test(test_flight SOURCES test_flight.cpp LIBS beamride_core beamride_optimizers LABELS flight unit)
