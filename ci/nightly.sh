#!/usr/bin/env bash
# The nightly job: install what is missing, build (release), run harness/suites/nightly.json into
# reports/nightly-<UTC time>/ (results.json, index.html, images, plots) and record it in
# reports/history.sqlite. Exit code 1 when a case failed. Schedule it with cron, for example
#   30 2 * * *  cd /path/to/furnace && bash ci/nightly.sh >> reports/nightly.log 2>&1
# or as a scheduled CI job running the same command. FURNACE_HISTORY overrides the database.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash ci/install-deps.sh
bash ci/build.sh build/release -DCMAKE_BUILD_TYPE=Release
mkdir -p reports
run=reports/nightly-$(date -u +%Y%m%dT%H%M%SZ)
./build/release/furnace suite harness/suites/nightly.json --out "$run" \
    --history "${FURNACE_HISTORY:-reports/history.sqlite}"
