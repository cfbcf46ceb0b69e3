#!/usr/bin/env bash
# Other renderers as subjects (hn_renderer.h, docs/suites.md "renderer"), without Blender or POV-Ray:
# furnace itself run through the {"command": [...]} adapter passes the same gates as the in-process
# furnace case and races it; a command that does not exist is an error naming it, and a skip (with
# its reason in results.json and the report) when the case asks; a command that writes no EXR fails
# clearly; a missing Blender names its Debian package, for suites and for furnace refs.
# usage: test_cli_renderers.sh FURNACE SCENES_DIR WORK_DIR
set -u
furnace=$(realpath "$1") scenes=$(realpath "$2") work=$3
rm -rf "$work" && mkdir -p "$work"
work=$(realpath "$work")
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
scene=$scenes/cornell-box.json

# The reference: furnace at 512 spp from seed 77 (the cases use other seeds).
"$furnace" render "$scene" -o "$work/ref.exr" --size 32x32 --spp 512 --seed 77 --quiet --no-checkpoint
check "the reference renders" test -s "$work/ref.exr"

# suite NAME CASES...: a suite file of these cases over small defaults.
suite() {
    local name=$1
    shift
    local cases
    cases=$(IFS=,; echo "$*")
    cat >"$work/$name.json" <<EOF
{"format": 1, "name": "$name",
 "defaults": {"scene": "$scene", "size": [32, 32], "spp": 16, "seed": 3,
              "reference": {"exr": "$work/ref.exr", "spp": 512},
              "thresholds": {"slope": [-0.6, -0.4], "relmse_max": 0.2}},
 "cases": [$cases]}
EOF
}
cmd='"renderer": {"command": ["'$furnace'", "render", "{scene}", "-o", "{out}", "--spp", "{spp}", "--seed", "{seed}",
      "--threads", "{threads}", "--size", "{width}x{height}", "--quiet", "--no-checkpoint"]}'
run() { "$furnace" suite "$work/$1.json" --out "$work/$1" --no-history --threads 2 >"$work/$1.out" 2>"$work/$1.err"; }

suite same '{"integrators": "path", "accels": "bvh"}' "{$cmd}"
"$furnace" suite "$work/same.json" --out "$work/same" --history "$work/history.sqlite" --threads 2 \
    >"$work/same.out" 2>"$work/same.err"
code=$?
check "furnace in process and as a command both pass (exit $code): $(grep -E 'FAIL|error' "$work/same.err")" test $code -eq 0
res=$work/same/results.json
check "results name each case's renderer" test "$(jq -r '[.cases[].renderer] | join(",")' "$res")" = furnace,command
check "results give the command as run" grep -q "$furnace render $scene -o" <(jq -r '.cases[1].renderer_info.command' "$res")
check "the command case is measured like furnace's: z-test, slope, FLIP" \
    test "$(jq '.cases[1].final | (.z_accepted > 0.99 and .flip_hdr > 0)' "$res")" = true
check "the command case has its images" test -s "$work/same/cases/001/render.exr" -a -s "$work/same/cases/001/zmap.png"
# The ratio's arithmetic is test_harness's (hn_race on made-up cases). Here the two runs take a few
# milliseconds each, so the ratio is the machine's load more than the renderers: it must exist and be
# positive, or be null when the two cases' times do not overlap (the command's start-up is in its).
ratio=$(jq '.race[0].efficiency_ratio' "$res")
check "the race pairs the two cases" test "$(jq -r '.race[0] | "\(.furnace) \(.other)"' "$res")" = \
    "cornell-box/path/bvh cornell-box/command"
check "the race gives a positive ratio, or null for disjoint times (efficiency ratio $ratio)" \
    awk -v r="$ratio" 'BEGIN { exit !(r == "null" || r > 0) }'
check "the furnace case carries its race ratio" test "$(jq '.cases[0].race.efficiency_ratio' "$res")" = "$ratio"
check "the report has the race plot" test -s "$work/same/plots/race-0.svg"
if command -v sqlite3 >/dev/null && [[ $ratio != null ]]; then
    check "the history keeps the race ratio" test -n "$(sqlite3 "$work/history.sqlite" \
        "select race_efficiency_ratio from case_results where name = 'cornell-box/path/bvh' and race_efficiency_ratio > 0")"
fi
check "the report names the renderers" grep -q '<td class="l">command</td>' "$work/same/index.html"

# A command that does not exist: an error naming it; skipped with the reason when the case says so.
suite missing '{"renderer": {"command": ["no-such-renderer-17", "{out}"]}}'
run missing
check "a missing command fails the run (exit 1)" test $? -eq 1
check "the message names the command" grep -q "furnace suite: case 'cornell-box/command': command 'no-such-renderer-17' cannot be run" "$work/missing.err"
suite skip '{"renderer": {"command": ["no-such-renderer-17", "{out}"]}, "skip_missing_renderer": true}' \
    '{"integrators": "path", "accels": "bvh", "spp": 4, "thresholds": {"slope": null, "relmse_max": null}}'
run skip
check "a missing renderer with skip_missing_renderer is skipped, not failed (exit $?)" test $? -eq 0
check "results give the reason" grep -q "no-such-renderer-17" <(jq -r '.cases[0].skipped' "$work/skip/results.json")
check "the report says skipped and why" grep -q 'not run: command .no-such-renderer-17' "$work/skip/index.html"

# A command that exits 0 but writes no image.
suite noexr '{"renderer": {"command": ["true", "{out}"]}}'
run noexr
check "a command that writes no EXR fails (exit 1)" test $? -eq 1
check "the message says it wrote no EXR" grep -q "exited with 0 but wrote no EXR" "$work/noexr.err"

suite badholder '{"renderer": {"command": ["true", "{colour}"]}}'
run badholder
check "an unknown placeholder is an error naming it" grep -q "unknown placeholder '{colour}'" "$work/badholder.err"
suite badname '{"renderer": "mitsuba"}'
run badname
check "an unknown renderer names the field" grep -q 'cases\[0\]\.renderer: expected "furnace", "cycles", "povray"' "$work/badname.err"

# Blender not on PATH: the message names the package, for the suite and for furnace refs.
mkdir -p "$work/bin"
ln -s "$(command -v gnuplot)" "$work/bin/gnuplot"
suite cycles '{"renderer": "cycles", "spp": 2}'
PATH=$work/bin "$furnace" suite "$work/cycles.json" --out "$work/cycles" --no-history >/dev/null 2>"$work/cycles.err"
check "missing Blender fails the case (exit $?)" test $? -eq 1
check "the message names the package" grep -q "install the Debian package 'blender'" "$work/cycles.err"
PATH=$work/bin "$furnace" refs --runs 2 --spp 1 --size 8x8 --root "$work/refs" "$scene" >/dev/null 2>"$work/refs.err"
check "furnace refs without Blender exits 1" test $? -eq 1
check "furnace refs names the package: $(cat "$work/refs.err")" grep -q "install the Debian package 'blender'" "$work/refs.err"
finish
