# The application layer (docs/architecture.md): cli/ (one file per command), run/ (runner, executors,
# recorder), files/ (study, vehicle and map files, schemas, validator), kinds/<kind>/ (one folder per
# study kind), cfd/ (the flow-solver case), builders/ (data-map builders). Sources are collected by
# folder so that a new kind or command needs no edit here. python/ (the Python module) is its own target,
# added by the top-level CMakeLists.txt.
file(GLOB_RECURSE studies_sources CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER studies_sources EXCLUDE REGEX "^${CMAKE_CURRENT_SOURCE_DIR}/(cli|python)/")
file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)

# The JSON Schemas are embedded in the binary so that validation needs no installed files.
# Each schema lives beside its code (files/, kinds/<kind>/, cfd/) and is found by its file name.
file(GLOB_RECURSE schema_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.schema.json)
set(embedded_schemas ${CMAKE_BINARY_DIR}/generated/embedded_schemas.cpp)
string(REPLACE ";" "|" schema_file_list "${schema_files}")
add_custom_command(OUTPUT ${embedded_schemas}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded_schemas} "-DFILES=${schema_file_list}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  DEPENDS ${schema_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedFiles.cmake
  COMMENT "Embedding study schemas"
  VERBATIM)

add_library(beamride_studies STATIC ${studies_sources} ${embedded_schemas})
# In the unity build (BEAMRIDE_UNITY_BUILD) each study kind's file stays its own unit: every kind names
# its parameters Params and its helpers alike in an anonymous namespace.
set(kind_sources ${studies_sources})
list(FILTER kind_sources INCLUDE REGEX "/kinds/")
set_source_files_properties(${kind_sources} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(beamride_studies PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(beamride_studies PUBLIC beamride_core beamride_amr beamride_optimizers beamride_db
  nlohmann_json::nlohmann_json fmt::fmt OpenSSL::Crypto Threads::Threads)
target_compile_definitions(beamride_studies PUBLIC BEAMRIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(BEAMRIDE_WITH_MPI)
  target_link_libraries(beamride_studies PUBLIC MPI::MPI_CXX)
  target_compile_definitions(beamride_studies PUBLIC BEAMRIDE_WITH_MPI=1)
endif()

add_executable(beamride ${cli_sources})
# MPI's library first: Ipopt's sequential MUMPS (libdmumps_seq) exports do-nothing MPI_Comm_rank, MPI_Init
# and MPI_Finalize, and a library searched before libmpi would answer p4est's and libsc's MPI_Comm_rank
# with rank 0 on every rank (a forest partitioned over mpirun's ranks: docs/cfd.md, "Adaptive
# refinement"). MUMPS itself never calls them (no relocation names them), so the stubs are not missed.
# The library is named ahead of the objects (and kept there: not as needed), where the loader searches it
# first.
find_package(MPI REQUIRED COMPONENTS C)
target_link_options(beamride PRIVATE "LINKER:--push-state,--no-as-needed" ${MPI_C_LIBRARIES} "LINKER:--pop-state")
target_link_libraries(beamride PRIVATE beamride_studies beamride_reports CLI11::CLI11)
set_target_properties(beamride PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# One compilation unit per 7 command files: every file includes CLI11 (2.1, header-only), whose
# classes with inline virtual functions are compiled again in each unit (8.7 s at -O3, 3.8 s at -O0);
# in two units the command line builds in 45 % of the CPU time of thirteen.
set_target_properties(beamride PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
