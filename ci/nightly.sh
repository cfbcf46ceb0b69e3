#!/usr/bin/env bash
# The nightly job: install what is missing (Blender and POV-Ray too, for the race), build (release),
# then into reports/nightly-<UTC time>/:
#   mutants/        the full mutation run (ci/mutants.sh: every mutant against ctest; tests/mutants/)
#   false-alarms/   the CI suite 20 times with independent seeds on the clean tree (ci/false-alarms.sh)
#   bench-sweep.json  bvh and embree from 1k to 4M triangles on four scenes (furnace bench)
#   results.json, index.html, images, plots: harness/suites/nightly.json with the three above
#                   attached (furnace suite --attach), so the report shows the mutation matrix, the
#                   false alarms and the cost-against-size plots, and the history keeps their numbers;
# and harness/suites/race.json (furnace against Cycles and POV-Ray at equal time) into
# reports/race-<UTC time>/, and the equal-time table at 64, 256 and 1024 spp (ci/equal-time.sh,
# furnace's samplers against Cycles, one thread each side by side) into the nightly run's
# equal-time/. Both suites are recorded in reports/history.sqlite (FURNACE_HISTORY overrides it).
# Exit code 1 when a case failed, a mutant survived or the sweep's validation failed; every step
# runs regardless. Schedule it with cron, for example
#   30 2 * * *  cd /path/to/furnace && bash ci/nightly.sh >> reports/nightly.log 2>&1
# or as a scheduled CI job running the same command. NIGHTLY_SKIP="mutants false-alarms sweep race
# equal-time" leaves steps out.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash ci/install-deps.sh
# The race's other renderers (Debian packages); the main job and ci/test.sh do without them.
if ! command -v blender >/dev/null || ! command -v povray >/dev/null; then
    sudo=
    [[ $(id -u) -eq 0 ]] || sudo=sudo
    $sudo apt-get install -y blender povray
fi
bash ci/build.sh build/release -DCMAKE_BUILD_TYPE=Release
mkdir -p reports
stamp=$(date -u +%Y%m%dT%H%M%SZ)
run=reports/nightly-$stamp
mkdir -p "$run"
skip=" ${NIGHTLY_SKIP:-} "
status=0
attach=()

if [[ $skip != *" mutants "* ]]; then
    echo "== mutation testing (ci/mutants.sh)"
    bash ci/mutants.sh --build build/mutants --out "$run/mutants" || status=1
    [[ -s $run/mutants/mutants.json ]] && attach+=(--attach "mutants=$run/mutants/mutants.json")
fi

if [[ $skip != *" false-alarms "* ]]; then
    echo "== false alarms: the CI suite with 20 seeds (ci/false-alarms.sh)"
    bash ci/false-alarms.sh --runs 20 --out "$run/false-alarms" --furnace build/release/furnace || status=1
    [[ -s $run/false-alarms/false-alarms.json ]] && attach+=(--attach "false-alarms=$run/false-alarms/false-alarms.json")
fi

if [[ $skip != *" sweep "* ]]; then
    echo "== cost against size: bvh and embree, 1k to 4M triangles (furnace bench)"
    ./build/release/furnace bench --scenes sphere,soup,stadium,teapot --accels bvh,embree \
        --triangles 1k,4k,16k,64k,256k,1M,4M --rays 100000 --json "$run/bench-sweep.json" >"$run/bench-sweep.txt" ||
        status=1
    [[ -s $run/bench-sweep.json ]] && attach+=(--attach "bench-sweep=$run/bench-sweep.json")
fi

echo "== the nightly suite (harness/suites/nightly.json)"
./build/release/furnace suite harness/suites/nightly.json --out "$run" \
    --history "${FURNACE_HISTORY:-reports/history.sqlite}" "${attach[@]}" || status=1

if [[ $skip != *" race "* ]]; then
    echo "== the race (harness/suites/race.json)"
    ./build/release/furnace suite harness/suites/race.json --out "reports/race-$stamp" \
        --history "${FURNACE_HISTORY:-reports/history.sqlite}" || status=1
fi

if [[ $skip != *" equal-time "* ]]; then
    echo "== equal time against Cycles at 64, 256 and 1024 spp (ci/equal-time.sh)"
    bash ci/equal-time.sh --out "$run/equal-time" --furnace build/release/furnace || status=1
fi
exit $status
