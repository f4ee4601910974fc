# libFuzzer harnesses (BEAMRIDE_BUILD_FUZZERS=ON, clang only; tests/fuzz/README.md). One executable
# per HARNESS line of harnesses.def, and two tests per harness, labelled fuzz:
#   fuzz_<name>_corpus  replays every file of corpus/<name>/ (each must parse or be refused cleanly)
#   fuzz_<name>_run     fuzzes for BEAMRIDE_FUZZ_SECONDS from that corpus (new inputs go to a
#                       temporary folder; a crash, leak or UB leaves its input in build/fuzz/)
set(BEAMRIDE_FUZZ_SECONDS 10 CACHE STRING "seconds of fuzzing per harness in the fuzz_*_run tests")
add_custom_target(fuzzers)

file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/harnesses.def harness_lines REGEX "^HARNESS\\([a-z0-9_]+,")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/harnesses.def)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
foreach(line IN LISTS harness_lines)
  string(REGEX REPLACE "^HARNESS\\(([a-z0-9_]+),.*" "\\1" name "${line}")
  set(target fuzz_${name})
  add_executable(${target} fuzz_harness.cpp)
  target_compile_definitions(${target} PRIVATE BEAMRIDE_FUZZ_HARNESS=${name})
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${target} PRIVATE beamride_studies)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(fuzzers ${target})
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  if(NOT IS_DIRECTORY ${corpus})
    message(FATAL_ERROR "fuzz harness ${name}: no seed corpus ${corpus}")
  endif()
  add_test(NAME ${target}_corpus
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:${target}> ${corpus} 0)
  add_test(NAME ${target}_run
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:${target}> ${corpus} ${BEAMRIDE_FUZZ_SECONDS})
  # From the source tree, as the CLI is run from a checkout: seeds name studies/vehicles/... files.
  set_tests_properties(${target}_corpus ${target}_run PROPERTIES LABELS fuzz TIMEOUT 300 WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # The run starts from what the replay checked.
  set_tests_properties(${target}_run PROPERTIES DEPENDS ${target}_corpus)
endforeach()
