beamride_add_test(test_optimizers
  SOURCES test_ga.cpp test_nlopt.cpp test_ipopt.cpp test_dlib.cpp test_registry.cpp test_nearest_names.cpp test_test_functions.cpp
  LIBS beamride_optimizers
  LABELS optimizers
  LIBRARY_OPTIMIZATION)  # test_nlopt: the registry against NLopt called directly, bitwise
# The study kind, its report and `beamride optimizers` through build/beamride.
beamride_add_test(test_optimizer_benchmark
  SOURCES test_optimizer_benchmark.cpp
  LIBS beamride_test_support beamride_db beamride_optimizers SQLite::SQLite3 nlohmann_json::nlohmann_json
  LABELS optimizers integration
  SLOW OptimizerBenchmark.TheIssuesExampleRunsAndRecordsEveryEvaluation)
add_dependencies(test_optimizer_benchmark beamride)
