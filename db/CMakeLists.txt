# SQLite results store: schema, migrations, single writer, read-only queries.
add_library(beamride_db STATIC
  database.cpp
  schema.cpp
  writer.cpp
  writer_claims.cpp
  bulk_insert.cpp
  merge.cpp
  query.cpp
  quantities.cpp
  tables.cpp
  grid_convergence.cpp
  cache.cpp
  fault_vfs.cpp
  ${BEAMRIDE_PROVENANCE_CPP})
add_dependencies(beamride_db beamride_provenance_gen)
target_include_directories(beamride_db PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(beamride_db PUBLIC SQLite::SQLite3 Threads::Threads nlohmann_json::nlohmann_json)
