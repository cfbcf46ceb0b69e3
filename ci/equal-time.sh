#!/usr/bin/env bash
# ci/equal-time.sh [--scenes LIST] [--spp LIST] [--samplers LIST] [--seed N] [--out DIR] [--furnace BIN]:
# furnace against Blender Cycles at equal time, as docs/samplers.md reports it. For each scene (default
# the three boxes) and spp (default 64,256,1024), furnace renders once per sampler (default
# independent,sobol,zsobol), one after another on one thread, while Cycles renders the exported scene
# (furnace export --to blender: its default sampler, box filter, no clamping, denoising or adaptive
# sampling) on one thread beside them: side by side in one run, each on its own core of a 2-core
# machine. For every render: its CPU seconds (user + sys, so Blender's include its start), and its
# relMSE against the committed Cycles reference with the part the reference's own noise accounts for
# removed (furnace compare: rel_mse - rel_mse_ref_noise). Efficiency 1 / (relMSE x s); "vs Cycles" is
# a furnace render's efficiency over Cycles' at the same spp (above 1: less error at equal time).
# Writes DIR/equal-time.json (one object per render) and DIR/equal-time.md (the table). Needs blender
# (apt-get install blender) and jq.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
scenes=cornell-box,cornell-box-spheres,cornell-box-glossy spps=64,256,1024 samplers=independent,sobol,zsobol
seed=11 out=$root/build/equal-time furnace=$root/build/release/furnace
while [[ $# -gt 0 ]]; do
    case $1 in
    --scenes) scenes=$2; shift ;;
    --spp) spps=$2; shift ;;
    --samplers) samplers=$2; shift ;;
    --seed) seed=$2; shift ;;
    --out) out=$2; shift ;;
    --furnace) furnace=$2; shift ;;
    *) echo "usage: ci/equal-time.sh [--scenes LIST] [--spp LIST] [--samplers LIST] [--seed N] [--out DIR] [--furnace BIN]" >&2
       exit 2 ;;
    esac
    shift
done
for tool in blender jq /usr/bin/time; do
    command -v "$tool" >/dev/null || { echo "ci/equal-time.sh: needs $tool" >&2; exit 2; }
done
mkdir -p "$out"
rows=$out/rows.jsonl
: >"$rows"

# cpu_seconds LOG: user + sys from /usr/bin/time -f '%U %S' (its last line)
cpu_seconds() { tail -n 1 "$1" | awk '{printf "%.3f", $1 + $2}'; }

# row RENDERER SAMPLER SCENE SPP EXR TIMELOG: compare with the reference, append one JSON row
row() {
    local renderer=$1 sampler=$2 scene=$3 spp=$4 exr=$5 timelog=$6
    local ref=$root/references/$scene/cycles-mean.exr
    # compare exits 1 when its z-test rejects: that verdict is not what is measured here
    "$furnace" compare "$exr" "$ref" --quiet --json "$exr.compare.json" >/dev/null 2>&1 || true
    [[ -s $exr.compare.json ]] || { echo "ci/equal-time.sh: no comparison of $exr" >&2; exit 1; }
    jq -c --arg renderer "$renderer" --arg sampler "$sampler" --arg scene "$scene" --argjson spp "$spp" \
        --argjson seconds "$(cpu_seconds "$timelog")" \
        '{renderer: $renderer, sampler: $sampler, scene: $scene, spp: $spp, cpu_seconds: $seconds,
          rel_mse: .rel_mse, rel_mse_ref_noise: .rel_mse_ref_noise,
          rel_mse_excess: (.rel_mse - .rel_mse_ref_noise)}
         | .efficiency = (if .rel_mse_excess > 0 then 1 / (.rel_mse_excess * .cpu_seconds) else null end)' \
        "$exr.compare.json" >>"$rows"
}

IFS=, read -ra scene_list <<<"$scenes"
IFS=, read -ra spp_list <<<"$spps"
IFS=, read -ra sampler_list <<<"$samplers"
for scene in "${scene_list[@]}"; do
    json=$root/scenes/$scene.json
    "$furnace" export --to blender "$json" -o "$out/$scene.py" --threads 1
    for spp in "${spp_list[@]}"; do
        tag=$scene-$spp
        (cd "$out" && /usr/bin/time -f '%U %S' -o "$tag-cycles.time" \
            blender -b --factory-startup -P "$scene.py" -- "$out/$tag-cycles.exr" --spp "$spp" \
            --seed $((seed * 1000003 + spp)) --threads 1 >"$tag-cycles.log" 2>&1) &
        cycles=$!
        for sampler in "${sampler_list[@]}"; do
            /usr/bin/time -f '%U %S' -o "$out/$tag-$sampler.time" \
                "$furnace" render "$json" --spp "$spp" --seed "$seed" --threads 1 --sampler "$sampler" \
                --no-checkpoint --quiet -o "$out/$tag-$sampler.exr"
        done
        wait "$cycles" || { echo "ci/equal-time.sh: Blender failed (see $out/$tag-cycles.log)" >&2; exit 1; }
        for sampler in "${sampler_list[@]}"; do
            row furnace "$sampler" "$scene" "$spp" "$out/$tag-$sampler.exr" "$out/$tag-$sampler.time"
        done
        row cycles default "$scene" "$spp" "$out/$tag-cycles.exr" "$out/$tag-cycles.time"
        echo "equal-time: $scene at $spp spp done" >&2
    done
done

jq -s --arg version "$(blender --version 2>/dev/null | head -n 1)" \
    '{format: 1, cycles: $version, rows: .}' "$rows" >"$out/equal-time.json"
jq -r --argjson samplers "$(printf '%s\n' "${sampler_list[@]}" | jq -R . | jq -s .)" '
    def f(x): if x == null then "-" else (x * 1000 | round / 1000 | tostring) end;
    def secs: "\(.cpu_seconds | . * 10 | round / 10) s";
    def relmse: .rel_mse_excess | . * 100000 | round / 100000;
    def cell(r; c): "\(f(r.efficiency / c.efficiency)) (\(r | secs), \(r | relmse))";
    "| scene | spp | " + ($samplers | join(" | ")) + " | Cycles (CPU s, relMSE) |",
    "| --- | --- | " + ($samplers | map("---") | join(" | ")) + " | --- |",
    (.rows | group_by([.scene, .spp]) | sort_by(.[0].scene, .[0].spp)[] as $g
     | ($g | map(select(.renderer == "cycles"))[0]) as $c
     | "| \($g[0].scene) | \($g[0].spp) | "
       + ($samplers | map(. as $s | ($g | map(select(.renderer == "furnace" and .sampler == $s))[0]) as $r
                          | if $r then cell($r; $c) else "-" end) | join(" | "))
       + " | \($c | secs), \($c | relmse) |")
' "$out/equal-time.json" | tee "$out/equal-time.md"
