# One test executable per component (tests/<component>/), each registered with ctest.
# beamride_add_test(NAME SOURCES ... LIBS ... [LABELS ...] [SLOW pattern ...] [LIBRARY_OPTIMIZATION])
# Every test is labelled `quick` or `slow` besides its LABELS, with a timeout of 300 s (quick) or
# 900 s (slow). SLOW lists the executable's slow tests as GoogleTest filter patterns (Suite.Name,
# Suite.*): those that take more than ~5 s in Release on 2 cores. scripts/test.sh runs every test in
# the Release pass and only the quick ones under the sanitizers (docs/architecture.md, "Tests").
function(beamride_add_test name)
  cmake_parse_arguments(T "LIBRARY_OPTIMIZATION" "" "SOURCES;LIBS;LABELS;SLOW" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  # The tests' own code at -O1 (the physics they call is in the libraries, at the build's level):
  # it halves the tests' compile time (test_datamap_cli 19 -> 11 s) and runs as fast. A test that
  # expects bitwise the result of a library computation from its own copy of the arithmetic (an
  # objective, say) says LIBRARY_OPTIMIZATION: with -march=native the FMA contractions differ by level.
  if(NOT T_LIBRARY_OPTIMIZATION)
    target_compile_options(${name} PRIVATE -O1)
  endif()
  target_compile_definitions(${name} PRIVATE
    BEAMRIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BEAMRIDE_BINARY="$<TARGET_FILE:beamride>")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  include(GoogleTest)
  # gtest_discover_tests splices PROPERTIES into a generated script that splits every list (a known
  # limit of CMake's GoogleTest module), so "LABELS quick;cfd" would become LABELS quick and a stray
  # property "cfd": each label goes in as its own LABELS pair, which set_tests_properties accumulates.
  set(quick_labels LABELS quick)
  set(slow_labels LABELS slow)
  foreach(label ${T_LABELS})
    list(APPEND quick_labels LABELS ${label})
    list(APPEND slow_labels LABELS ${label})
  endforeach()
  if(T_SLOW)
    list(JOIN T_SLOW ":" slow_filter)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${slow_filter}" TEST_LIST ${name}_quick
      PROPERTIES ${quick_labels} TIMEOUT 300)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${slow_filter}" TEST_LIST ${name}_slow
      PROPERTIES ${slow_labels} TIMEOUT 900)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${quick_labels} TIMEOUT 300)
  endif()
endfunction()

# beamride_add_bench(NAME SOURCES ... LIBS ...): Google Benchmark executables in build/bench.
function(beamride_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark benchmark::benchmark_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()

# tests/support/cli_helpers: running build/beamride and reading its databases, for the CLI tests.
# Compiled once (a source of each of ten test executables, it cost 13 s of CPU in each).
add_library(beamride_test_support STATIC support/cli_helpers.cpp)
target_compile_options(beamride_test_support PRIVATE -O1)
target_link_libraries(beamride_test_support PUBLIC beamride_db SQLite::SQLite3 nlohmann_json::nlohmann_json
  GTest::gtest)
target_include_directories(beamride_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(beamride_test_support PRIVATE BEAMRIDE_BINARY="$<TARGET_FILE:beamride>")

file(GLOB test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${test_dirs})
  get_filename_component(dir_name ${dir} NAME)
  if(dir_name STREQUAL "bench" AND NOT BEAMRIDE_BUILD_BENCHMARKS)
    continue()
  endif()
  if(dir_name STREQUAL "fuzz")  # the top level adds it with BEAMRIDE_BUILD_FUZZERS
    continue()
  endif()
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The layers of docs/architecture.md: what each folder's sources may include (cmake/CheckLayers.cmake),
# and a fixture tree that breaks them in three places, to show that the check sees it.
add_test(NAME layers.include_rules
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
add_test(NAME layers.check_sees_violations
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/support/layer_violations
          -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayers.cmake)
set_tests_properties(layers.check_sees_violations PROPERTIES PASS_REGULAR_EXPRESSION "3 include\\(s\\) break the layers")
set_tests_properties(layers.include_rules layers.check_sees_violations PROPERTIES LABELS "unit;quick" TIMEOUT 60)

# The tree's own rules (scripts/check-tree.sh, also the first stage of scripts/test.sh): formatted
# sources and no citation outside the repository; and a tree made at test time that breaks each rule.
add_test(NAME tree.rules COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-tree.sh)
add_test(NAME tree.check_sees_violations
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/support/check_tree_sees_violations.sh
          ${PROJECT_SOURCE_DIR}/scripts/check-tree.sh)
set_tests_properties(tree.rules tree.check_sees_violations PROPERTIES LABELS "unit;quick" TIMEOUT 60)

# The component labels reach the discovered GoogleTest cases (the sanitizer pass leaves out `mpi`, and
# `ctest -L cfd` selects a component): the listing of one component's label is not empty.
add_test(NAME labels.components_reach_discovered_tests
  COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${CMAKE_BINARY_DIR} -N -L "^cfd$")
set_tests_properties(labels.components_reach_discovered_tests PROPERTIES
  PASS_REGULAR_EXPRESSION "Total Tests: [1-9]" LABELS "unit;quick" TIMEOUT 60)

# The Python module's tests (tests/python, pytest; docs/python.md): with the module built. Each file is one
# quick test (python.cases 3-6 s, python.study 3 s, python.install 0.5 s, python.optuna_shroud 2-7 s: the
# Optuna example's 2 x 3 trials at 4 cells per radius; the upper figures with the machine shared).
if(BEAMRIDE_BUILD_PYTHON)
  set(python_test_env
    "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "BEAMRIDE_BINARY=$<TARGET_FILE:beamride>"
    "BEAMRIDE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "BEAMRIDE_BUILD_DIR=${CMAKE_BINARY_DIR}"
    "CMAKE_COMMAND=${CMAKE_COMMAND}")
  foreach(file cases study install optuna_shroud)
    add_test(NAME python.${file}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${file}.py
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.${file} PROPERTIES LABELS "quick;python" TIMEOUT 300
      ENVIRONMENT "${python_test_env}")
  endforeach()
endif()
