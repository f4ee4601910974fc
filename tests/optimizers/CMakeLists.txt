beamride_add_test(test_optimizers
  SOURCES test_ga.cpp test_nlopt.cpp test_ipopt.cpp test_registry.cpp test_test_functions.cpp
  LIBS beamride_optimizers
  LABELS optimizers)
