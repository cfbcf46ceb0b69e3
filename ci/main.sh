#!/usr/bin/env bash
# The main job: install what is missing, build, render the Cornell box to reports/cornell-box.exr
# (float, with variance) and reports/cornell-box.png, then run the CI suite (harness/suites/ci.json)
# into reports/ci-<UTC time>/ with its HTML report, recorded in reports/history.sqlite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash ci/install-deps.sh
bash ci/build.sh build/release -DCMAKE_BUILD_TYPE=Release
mkdir -p reports
./build/release/furnace render scenes/cornell-box.json --spp "${FURNACE_SPP:-256}" \
    -o reports/cornell-box.exr --png reports/cornell-box.png
./build/release/furnace suite harness/suites/ci.json --out "reports/ci-$(date -u +%Y%m%dT%H%M%SZ)" \
    --history reports/history.sqlite
