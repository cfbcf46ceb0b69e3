#!/usr/bin/env bash
# ci/determinism.sh RELEASE_BUILD DEBUG_BUILD: the same scene, settings and seed must give the same
# image at 1 and 2 threads, and in a release (-O3) and a debug (-O0, here with ASan+UBSan) build.
# Compared: every EXR pixel value bit for bit (idiff with zero tolerance; the EXR header differs in
# render time by design) and the PNG files byte for byte. Exits 1 on any difference.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
release=$1 debug=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/furnace-determinism.XXXXXX")
trap 'rm -rf "$work"' EXIT
failures=0 passed=0

same() { # same WHAT A B
    if idiff -a -fail 0 -failpercent 0 -warn 0 "$2.exr" "$3.exr" >/dev/null 2>&1 && cmp -s "$2.png" "$3.png"; then
        passed=$((passed + 1))
    else
        echo "DIFFERENT: $1"
        idiff -a -fail 0 -failpercent 0 -warn 0 "$2.exr" "$3.exr" | grep -E 'Mean error|Max error' || true
        failures=$((failures + 1))
    fi
}

# Scenes that cover every material and both primitive kinds, each with two accelerators of ours
# and Embree (same library in both builds).
for scene in cornell-box cornell-box-spheres cornell-box-glossy; do
    for accel in bvh kdtree embree; do
        for build in release debug; do
            dir=$release
            [[ $build == debug ]] && dir=$debug
            for threads in 1 2; do
                out=$work/$scene-$accel-$build-$threads
                "$dir/furnace" render "$root/scenes/$scene.json" --size 40x30 --spp 8 --seed 5 --accel "$accel" \
                    --threads "$threads" --quiet -o "$out.exr" --png "$out.png"
            done
            same "$scene $accel $build: 1 vs 2 threads" "$work/$scene-$accel-$build-1" "$work/$scene-$accel-$build-2"
        done
        same "$scene $accel: release vs debug" "$work/$scene-$accel-release-1" "$work/$scene-$accel-debug-1"
    done
done
echo "determinism: $passed passed, $failures failed"
[[ $failures -eq 0 ]]
