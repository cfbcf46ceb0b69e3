#!/usr/bin/env bash
# Valgrind memcheck over a small render: no invalid read or write, no use of uninitialised
# values, no definite or indirect leak. Runs furnace-memcheck (furnace without OpenImageIO, see
# image_stub.c) on the Cornell box with the BVH and with Embree, two threads.
# usage: memcheck.sh FURNACE_MEMCHECK SCENES_DIR WORK_DIR
set -u
furnace=$1 scenes=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "${BASH_SOURCE[0]}")/../cli/lib.sh"
supp=$(dirname "${BASH_SOURCE[0]}")/furnace.supp

memcheck() { # memcheck NAME EXIT_CODE ARGS...: furnace's exit code must be EXIT_CODE, valgrind's errors 0
    local name=$1 want=$2
    shift 2
    valgrind --tool=memcheck --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite,indirect \
        --track-origins=yes --suppressions="$supp" --log-file="$work/$name.log" "$furnace" "$@" >/dev/null 2>&1
    local code=$?
    if [[ $code -ne $want ]] || ! grep -q 'ERROR SUMMARY: 0 errors' "$work/$name.log"; then
        fail "valgrind $name: exit $code (log below)"
        grep -v '^==[0-9]*== *$' "$work/$name.log" | head -n 60
    else
        pass
    fi
}
memcheck render-bvh 0 render "$scenes/cornell-box.json" --size 16x12 --spp 2 --threads 2 --quiet \
    -o "$work/bvh.exr" --png "$work/bvh.png"
memcheck render-embree 0 render "$scenes/cornell-box-spheres.json" --size 12x8 --spp 1 --threads 2 --accel embree \
    --quiet -o "$work/embree.exr"
# an input error: the failure paths free what they took too
memcheck bad-mesh 1 render "$scenes/../tests/data/bad-mesh-nan.json" -o "$work/bad.exr"
check "the renders wrote their outputs" test -s "$work/bvh.exr" -a -s "$work/bvh.png" -a -s "$work/embree.exr"
finish
