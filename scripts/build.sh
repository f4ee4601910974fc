#!/usr/bin/env bash
# Configures and builds beamride. Usage: scripts/build.sh [BUILD_DIR] [extra CMake arguments…]
# Release by default; BUILD_DIR defaults to build/.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build}
shift || true
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$dir" -j"$(nproc)"
