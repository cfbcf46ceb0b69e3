#!/usr/bin/env bash
# furnace bench end to end on small scenes: every registered accelerator agrees with brute force on
# every ray set, the JSON is written whole, and bad arguments are refused.
# usage: test_cli_bench.sh FURNACE WORK_DIR
set -u
furnace=$1 work=$2
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

out=$("$furnace" bench --triangles 600 --rays 2500 --builds 1 --passes 1 --quiet --json "$work/bench.json" 2>&1)
code=$?
echo "$out"
check "bench exits 0 (all valid)" test $code -eq 0
check "every row is valid" bash -c "! grep -q MISMATCH <<<\"\$1\"" _ "$out"
check "JSON written" test -s "$work/bench.json"
check "JSON has no invalid set" bash -c "! grep -q '\"valid\": false' '$work/bench.json'"
for scene in sphere soup stadium cornell; do
    check "JSON has $scene" grep -q "\"scene\": \"$scene\"" "$work/bench.json"
done
check "JSON has brute force as reference" grep -q '"reference": "brute"' "$work/bench.json"
check "no temporary files" test -z "$(ls -A "$work" | grep -v '^bench.json$')"

# The teapot from its patches (64 n^2 - 8 n triangles at rate n) and the Catmull-Clark prism
# (72 4^(k - 1) after k steps): every accelerator valid on them, and their counts at two sizes
# (the larger with one tree only, to keep the sanitizer build quick).
"$furnace" bench --scenes teapot,subdivided --triangles 600 --rays 1000 --builds 1 --passes 1 --quiet \
    --json "$work/geometry.json" >/dev/null 2>&1
code=$?
"$furnace" bench --scenes teapot,subdivided --triangles 2400 --accels bvh-median --rays 1000 --builds 1 --passes 1 \
    --quiet --json "$work/geometry-2400.json" >/dev/null 2>&1
code2=$?
check "geometry bench exits 0 (all valid)" test $code -eq 0 -a $code2 -eq 0
check "geometry JSON has no invalid set" bash -c "! grep -q '\"valid\": false' '$work/geometry.json'"
cat "$work/geometry-2400.json" >>"$work/geometry.json"
for count in "teapot 552" "teapot 2256" "subdivided 1152" "subdivided 4608"; do
    read -r scene tris <<<"$count"
    check "$scene has $tris triangles" \
        bash -c "grep -A1 '\"scene\": \"$scene\"' '$work/geometry.json' | grep -q '\"triangles\": $tris,'"
done
rm -f "$work/geometry.json" "$work/geometry-2400.json"

"$furnace" bench --accels octree --quiet >/dev/null 2>"$work/err"
check "unknown accelerator is an input error" test $? -eq 1
check "message names it" grep -q "unknown accelerator 'octree'" "$work/err"
"$furnace" bench --scenes moon --quiet >/dev/null 2>"$work/err"
check "unknown scene is an input error" test $? -eq 1
"$furnace" bench --rays lots >/dev/null 2>&1
check "bad number is a usage error" test $? -eq 2
rm -f "$work/err"

finish
