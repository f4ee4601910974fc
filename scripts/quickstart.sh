#!/usr/bin/env bash
# The main job: install what is missing, build, run the quick-start study into results.db and
# write report.html.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build -DBEAMRIDE_BUILD_TESTS=OFF
build/beamride run studies/examples/quickstart.json --db results.db
build/beamride report --db results.db -o report.html
