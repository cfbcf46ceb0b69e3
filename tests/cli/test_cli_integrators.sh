#!/usr/bin/env bash
# furnace render with the non-path-tracing integrators: each renders the scenes made for them,
# shadowmap takes its settings through --set, and bad settings fail with exit 1 and no output.
# usage: test_cli_integrators.sh FURNACE SCENES_DIR WORK_DIR
set -u
furnace=$1 scenes=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

# each on the scene made for it, or the other one
for pair in raycast:shadowmap-test shadowmap:shadowmap-test shadowmap:whitted-spheres whitted:whitted-spheres \
    ao:whitted-spheres direct:shadowmap-test normal:whitted-spheres albedo:shadowmap-test; do
    integ=${pair%%:*} scene=${pair#*:}
    out="$work/$scene-$integ.exr"
    log=$("$furnace" render "$scenes/$scene.json" --integrator "$integ" --spp 1 --size 16x16 -o "$out" 2>&1)
    code=$?
    check "$integ renders $scene (exit $code): $log" test $code -eq 0
    check "$integ wrote $scene's EXR" test -s "$out"
done
check "render --help lists shadowmap" bash -c "'$furnace' render --help | grep -q '^  shadowmap '"
log=$("$furnace" render "$scenes/shadowmap-test.json" --integrator shadowmap --set resolution=64 --set bias=0.05 \
    --set pcf=2 --spp 1 --size 16x16 -o "$work/set.exr" 2>&1)
check "shadowmap takes resolution, bias and pcf: $log" test -s "$work/set.exr"
rm -f "$work"/*

sm=(render "$scenes/shadowmap-test.json" --integrator shadowmap --spp 1 --size 8x8 -o "$work/bad.exr")
expect_exit "$work" 1 "bias = -1 is outside" "${sm[@]}" --set bias=-1
expect_exit "$work" 1 "must be whole numbers" "${sm[@]}" --set resolution=100.5
expect_exit "$work" 1 "has no parameter 'radius' \(it has: resolution, bias, pcf\)" "${sm[@]}" --set radius=2
expect_exit "$work" 1 "has no parameter" render "$scenes/shadowmap-test.json" --integrator raycast --set pcf=1 \
    --spp 1 --size 8x8 -o "$work/bad.exr"

finish
