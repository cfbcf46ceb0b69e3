#!/usr/bin/env bash
# The geometry scenes (curves, patches, processed meshes, ...) render, and their bad inputs end with
# exit code 1 and a message naming the file and field.
# usage: test_cli_geometry.sh FURNACE SCENES_DIR DATA_DIR WORK_DIR
set -u
furnace=$1 scenes=$2 data=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

for scene in curves teapot; do
    log=$("$furnace" render "$scenes/$scene.json" --spp 1 --size 32x24 -o "$work/$scene.exr" 2>&1)
    code=$?
    check "$scene renders (exit $code): $log" test $code -eq 0
    rm -f "$work/$scene.exr"
done

expect() { expect_exit "$work" "$@"; }
out=(-o "$work/out.exr" --quiet)
expect 1 "bad-curve-knots.json: shapes\[0\]\.knots: the count must be points \+ degree \+ 1 = 7" \
    render "$data/bad-curve-knots.json" "${out[@]}"
expect 1 "bad-curve-kind.json: shapes\[0\]: unknown curve kind 'hermite'" render "$data/bad-curve-kind.json" "${out[@]}"
expect 1 "bad-curve-weight.json: shapes\[0\]: nurbs curve: weight 1 \(0\) must be positive" \
    render "$data/bad-curve-weight.json" "${out[@]}"
expect 1 "bad-patches-missing.json: shapes\[0\]\.file: cannot open patch file '.*does-not-exist.bpt'" \
    render "$data/bad-patches-missing.json" "${out[@]}"
expect 1 "bad-patches-rate.json: shapes\[0\]\.tessellation: 0 is outside \[1, 1024\]" \
    render "$data/bad-patches-rate.json" "${out[@]}"
expect 1 "bad-transform-scale.json: shapes\[0\]\.transform\.scale: scale factors must be positive" \
    render "$data/bad-transform-scale.json" "${out[@]}"

finish
