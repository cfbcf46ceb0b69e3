#!/usr/bin/env bash
# ci/build.sh BUILD_DIR [CMAKE_ARGS...]: configures and builds furnace in BUILD_DIR.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
dir=$1
shift
cmake -S "$root" -B "$dir" "$@" >/dev/null
cmake --build "$dir" -j "$(nproc)"
