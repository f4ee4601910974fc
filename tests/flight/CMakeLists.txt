beamride_add_test(test_flight SOURCES test_flight.cpp LIBS beamride_core beamride_optimizers LABELS flight unit
  SLOW Flight.GeneticAlgorithmRidesTheBeamLongerThanTheFixedBeam)
beamride_add_test(test_flight_study SOURCES test_flight_study.cpp LIBS beamride_studies beamride_test_support LABELS flight integration
  SLOW FlightStudy.QuickstartFlightOnTheRayTracedMap)
if(TARGET beamride)
  add_dependencies(test_flight_study beamride)
endif()
