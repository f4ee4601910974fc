#!/usr/bin/env bash
# The whole test suite: install what is missing; check the tree's rules (formatting, citations: seconds);
# build (Release) and run every test; then the quick tests built with AddressSanitizer +
# UndefinedBehaviorSanitizer (the slow ones are physics runs of the code the quick ones already cover:
# docs/architecture.md, "Tests"); then the libFuzzer harnesses (tests/fuzz, clang): every seed file of
# each, and BEAMRIDE_FUZZ_SECONDS (10) of fuzzing each.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc)

echo "== The tree's rules"
scripts/check-tree.sh

echo "== Release build and tests"
scripts/build.sh build -DBEAMRIDE_BUILD_TESTS=ON
(cd build && ctest --output-on-failure -j"$jobs")

echo "== ASan + UBSan build and tests"
scripts/build.sh build-asan -DBEAMRIDE_BUILD_TESTS=ON -DBEAMRIDE_BUILD_BENCHMARKS=OFF -DBEAMRIDE_SANITIZE=ON
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd build-asan && ctest --output-on-failure -j"$jobs" -L "^quick$" -LE "^mpi$")

echo "== libFuzzer harnesses (clang, ASan + UBSan)"
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang \
  -DBEAMRIDE_BUILD_TESTS=OFF -DBEAMRIDE_WITH_MPI=OFF -DBEAMRIDE_BUILD_FUZZERS=ON >/dev/null
cmake --build build-fuzz -j"$jobs" --target fuzzers
(cd build-fuzz && ctest --output-on-failure -j"$jobs" -L fuzz)
