# Study files, expansion and run keys; the generated optimizer schema against the parsing; hostile
# input at the parsers; the CLI end to end (build/beamride; reports in tests/reports); MPI runs.
beamride_add_test(test_study SOURCES test_study.cpp test_optimizer_schema.cpp test_kind_contract.cpp
  LIBS beamride_studies beamride_reports LABELS unit)
beamride_add_test(test_input_limits SOURCES test_input_limits.cpp LIBS beamride_studies LABELS unit)
beamride_add_test(test_cli SOURCES test_cli.cpp test_did_you_mean.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 LABELS integration
  SLOW Cli.EveryShippedStudyValidates Cli.CommandsRunAtOnceInOneDirectoryReadTheirOwnOutput)
beamride_add_test(test_hostile_cli SOURCES test_hostile_cli.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 LABELS integration)
# Outputs written whole or not at all (studies/files/output_file), unit-level on /dev/full; and
# through build/beamride with the write-failure seams: full disks, outputs over inputs, read-only
# media, merge's evaluation cache.
beamride_add_test(test_output_file SOURCES test_output_file.cpp
  LIBS beamride_studies beamride_test_support LABELS unit)
beamride_add_test(test_output_reliability_cli SOURCES test_output_reliability_cli.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 LABELS integration
  SLOW OutputReliabilityCli.AeroOutputsAreWholeOrAbsent OutputReliabilityCli.MergeOnAFullDiskLeavesNoDatabase)
add_dependencies(test_output_reliability_cli beamride)
# Shards, merge, claims and a killed 30,000-run study, through build/beamride.
beamride_add_test(test_scale SOURCES test_scale.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 LABELS integration
  SLOW Scale.AKilledStudyOf30000RunsResumesToEveryRunExactlyOnce Shards.TheShardsOfAStudyMergeIntoWhatOneProcessWrites)
# Bounds on every case (run counts, memory, steps, physical ranges), through build/beamride.
beamride_add_test(test_bounds_cli SOURCES test_bounds_cli.cpp
  LIBS beamride_test_support SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS integration)
# test_cli, test_hostile_cli, test_bounds_cli and test_scale drive build/beamride.
add_dependencies(test_cli beamride)
add_dependencies(test_bounds_cli beamride)
add_dependencies(test_hostile_cli beamride)
add_dependencies(test_scale beamride)
if(BEAMRIDE_WITH_MPI)
  # Label mpi: OpenMPI's runtime is not clean under LeakSanitizer, so the sanitizer job skips it.
  beamride_add_test(test_mpi SOURCES test_mpi.cpp
    LIBS beamride_test_support beamride_db SQLite::SQLite3 LABELS mpi
  SLOW Mpi.*)
  add_dependencies(test_mpi beamride)
endif()
# pulse_design through build/beamride: the evaluation cache, kill and resume, failed designs,
# parallel evaluations (tiny pulses of about 0.1 s).
beamride_add_test(test_pulse_design SOURCES test_pulse_design.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(test_pulse_design beamride)
# One study name one definition, shards' status and --fresh, and the messages of read-only commands,
# merge and the validator, through build/beamride.
beamride_add_test(test_identity_cli SOURCES test_identity_cli.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(test_identity_cli beamride)
# The convergence kind through build/beamride: tiny pulse and aero studies (~2 s), the command, the
# report, bad studies.
beamride_add_test(test_convergence_cli SOURCES test_convergence_cli.cpp
  LIBS beamride_test_support beamride_db SQLite::SQLite3 nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(test_convergence_cli beamride)
