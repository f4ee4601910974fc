# The git commit is baked into the binary at build time (re-read on every build,
# so a new commit is picked up without reconfiguring).
set(BEAMRIDE_PROVENANCE_CPP ${CMAKE_BINARY_DIR}/generated/provenance.cpp)
add_custom_target(beamride_provenance_gen
  COMMAND ${CMAKE_COMMAND}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${BEAMRIDE_PROVENANCE_CPP}
          -DVERSION=${PROJECT_VERSION}
          -P ${PROJECT_SOURCE_DIR}/cmake/WriteProvenance.cmake
  BYPRODUCTS ${BEAMRIDE_PROVENANCE_CPP}
  COMMENT "Reading git commit")
