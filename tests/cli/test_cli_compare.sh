#!/usr/bin/env bash
# furnace compare and furnace export from the outside: exit codes, messages, outputs, refusals.
set -u
furnace=$1 scenes=$2 refs=$3 work=$4
source "$(dirname "$0")/lib.sh"
rm -rf "$work"
mkdir -p "$work/out" "$work/in"

"$furnace" render "$scenes/cornell-box.json" --size 32x32 --spp 4 --seed 1 -o "$work/in/a.exr" --quiet
"$furnace" render "$scenes/cornell-box.json" --size 32x32 --spp 4 --seed 1 -o "$work/in/b.exr" --quiet \
    --max-depth 1
"$furnace" render "$scenes/cornell-box.json" --size 16x16 --spp 4 --seed 1 -o "$work/in/small.exr" --quiet

# The pixel level's critical value for a render whose variance comes from K = 4 replicas (3 degrees
# of freedom) is Student's t_3 quantile, not the normal's: its two-sided tail, from t_3's closed-form
# CDF, 1 - F(t) = (atan(1 / x) - x / (1 + x^2)) / pi with x = t / sqrt(3), must be the Sidak
# per-channel alpha 1 - 0.99^(1 / 3072) of the 32 x 32 x 3 channels.
"$furnace" render "$scenes/cornell-box.json" --size 32x32 --spp 16 --sampler sobol --replicas 4 --seed 2 \
    -o "$work/in/replicas.exr" --quiet
out=$("$furnace" compare "$work/in/replicas.exr" "$work/in/a.exr" --ref-dof 0)
threshold=$(sed -nE 's/^pixels .* z threshold ([0-9.]+),.*/\1/p' <<<"$out")
check "compare: replicas' 3 degrees of freedom are read from the header" grep -q "(test 3, reference 0;" <<<"$out"
check "compare: the pixel threshold for 3 degrees of freedom ($threshold) is Student's t_3 quantile" \
    awk -v t="$threshold" 'BEGIN { x = t / sqrt(3); tail = 2 * (atan2(1, x) - x / (1 + x * x)) / 3.14159265358979
                                   alpha = 1 - exp(log(0.99) / 3072); r = tail / alpha; exit !(r > 0.99 && r < 1.01) }'

# an image against itself agrees, with every output written
check "compare: an image agrees with itself" "$furnace" compare "$work/in/a.exr" "$work/in/a.exr" \
    --json "$work/out/r.json" --diff "$work/out/d.png" --zmap "$work/out/z.png" --quiet
check "compare: JSON written" grep -q '"verdict": "pass"' "$work/out/r.json"
check "compare: diff and z-map written" test -s "$work/out/d.png" -a -s "$work/out/z.png"
check "compare: FLIP of an image against itself is 0" grep -A2 '"hdr"' "$work/out/r.json" | grep -q '"mean": 0.0'
rm -f "$work/out"/*
# FLIP: the text line, the JSON fields, both error maps; a different image has FLIP > 0
out=$("$furnace" compare "$work/in/b.exr" "$work/in/a.exr" --json "$work/out/f.json" --flip "$work/out/f.png" \
    --flip-ldr "$work/out/fl.png" --ppd 30)
check "compare: FLIP line printed" grep -q '^FLIP at 30.00 ppd: HDR 0\.[0-9]* (exposures .* in [0-9]* steps), LDR 0\.' <<<"$out"
check "compare: FLIP error maps written" test -s "$work/out/f.png" -a -s "$work/out/fl.png"
check "compare: FLIP maps are 32x32 PNGs" bash -c "oiiotool --info '$work/out/f.png' | grep -q '32 x  *32'"
hdr_mean=$(jq '.flip.hdr.mean' "$work/out/f.json")
check "compare: FLIP of the render without indirect light in the JSON is above 0 ($hdr_mean)" \
    awk -v m="$hdr_mean" 'BEGIN { exit !(m > 0.01 && m < 1) }'
check "compare: FLIP's exposures and ppd in the JSON" test "$(jq '.flip.ppd, (.flip.hdr.exposures >= 2)' "$work/out/f.json" | tr '\n' ' ')" = "30 true "
rm -f "$work/out"/*
expect_exit "$work/out" 2 "invalid value '0' for --ppd" compare "$work/in/a.exr" "$work/in/a.exr" --ppd 0
# a render without indirect light disagrees: exit 1, FAIL printed
out=$("$furnace" compare "$work/in/b.exr" "$work/in/a.exr")
check "compare: a render without indirect light fails (exit 1)" test $? -eq 1
check "compare: says FAIL" grep -q '^FAIL$' <<<"$out"
expect_exit "$work/out" 1 "16x16 but the reference is 32x32" compare "$work/in/small.exr" "$work/in/a.exr"
expect_exit "$work/out" 1 "cannot read image '$work/in/none.exr'" compare "$work/in/none.exr" "$work/in/a.exr"
expect_exit "$work/out" 2 "expected a test EXR and a reference EXR" compare "$work/in/a.exr"
expect_exit "$work/out" 2 "invalid value 'x' for --alpha" compare "$work/in/a.exr" "$work/in/a.exr" --alpha x
expect_exit "$work/out" 2 "--alpha must be in" compare "$work/in/a.exr" "$work/in/a.exr" --alpha 1.5
# a 64x64 reference averaged 2x2 matches a 32x32 render of the same scene (4 spp: the test variance
# from the reference, 64 samples per test pixel / 4 spp = 16)
"$furnace" render "$scenes/cornell-box.json" --size 64x64 --spp 16 --seed 2 -o "$work/in/big.exr" --quiet
check "compare --downsample-ref: 32x32 against 64x64" "$furnace" compare "$work/in/a.exr" "$work/in/big.exr" \
    --downsample-ref 2 --ref-variance-scale 16 --quiet
expect_exit "$work/out" 1 "not a multiple of 3" compare "$work/in/a.exr" "$work/in/big.exr" --downsample-ref 3

# export: both targets write a file; refusals name what cannot be expressed and leave nothing
check "export --to blender" "$furnace" export --to blender "$scenes/cornell-box.json" -o "$work/out/s.py"
check "export: the script has the scene and the builder" grep -q "def add_area_light" "$work/out/s.py"
check "export: the area light is marked" grep -q '"area_light":true' "$work/out/s.py"
check "export --to povray" "$furnace" export --to povray "$scenes/checker-point-light.json" -o "$work/out/s.pov"
check "export: POV-Ray checker" grep -q "pigment { checker" "$work/out/s.pov"
rm -f "$work/out"/*
expect_exit "$work/out" 1 "materials.light: an emissive surface \(area light\) cannot be expressed in POV-Ray" \
    export --to povray "$scenes/cornell-box.json" -o "$work/out/x.pov"
# clay_as MATERIAL NAME: the checker scene with its clay ball of another material, as $work/in/NAME.json
clay_as() {
    sed "s/\"type\": \"diffuse\", \"albedo\": \[0.7, 0.6, 0.5\]/$1/" "$scenes/checker-point-light.json" > "$work/in/$2.json"
}
clay_as '"type": "phong", "albedo": [0.5, 0.5, 0.5], "specular": [0.2, 0.2, 0.2]' phong
expect_exit "$work/out" 1 "materials.clay: Blinn-Phong \(phong\) has no Cycles equivalent" \
    export --to blender "$work/in/phong.json" -o "$work/out/x.py"
expect_exit "$work/out" 1 "materials.clay: a 'phong' material cannot be expressed in POV-Ray" \
    export --to povray "$work/in/phong.json" -o "$work/out/x.pov"
clay_as '"type": "rough-dielectric", "microfacet_fresnel": true' glass
expect_exit "$work/out" 1 "materials.clay.microfacet_fresnel: Cycles 3.4's Glass BSDF takes the Fresnel term at the shading normal" \
    export --to blender "$work/in/glass.json" -o "$work/out/x.py"
clay_as '"type": "conductor", "height_correlated": true' metal
expect_exit "$work/out" 1 "materials.clay.height_correlated: Cycles 3.4's GGX masking is uncorrelated" \
    export --to blender "$work/in/metal.json" -o "$work/out/x.py"
expect_exit "$work/out" 2 "no exporter named 'maya'" export --to maya "$scenes/cornell-box.json" -o "$work/out/x"
expect_exit "$work/out" 2 "need --to NAME" export "$scenes/cornell-box.json"
expect_exit "$work/out" 1 "no-such.json" export --to blender "$work/in/no-such.json" -o "$work/out/x.py"

# refs --check: up to date and stale
# Each scene's export is made again and compared with the committed script, so a changed exporter
# (the export_* mutants) marks its references stale.
check "refs --check: the committed references are up to date" "$furnace" refs --check --root "$refs" \
    "$scenes/cornell-box.json" "$scenes/checker-point-light.json" "$scenes/whitted-spheres.json" \
    "$scenes/cornell-box-glossy.json" "$scenes/cornell-box-spheres.json"
for edit in 'whitted-spheres s/fade_power 2/fade_power 3/' 'cornell-box-glossy s/"threads": 2,/"threads": 3,/'; do
    name=${edit%% *}
    script=$(ls "$refs/$name"/scene.p*)
    mkdir -p "$work/refs/$name"
    cp "$refs/$name/provenance.json" "$work/refs/$name/"
    # a script edited by hand: its hash is not the provenance's, and its data not the exporter's
    sed "${edit#* }" "$script" > "$work/refs/$name/$(basename "$script")"
    out=$("$furnace" refs --check --root "$work/refs" "$scenes/$name.json")
    check "refs --check: an edited $name script is stale (exit 1)" test $? -eq 1
    check "refs --check: names the edited $name script" grep -q "STALE: .*$name/scene.p.* is not the script the provenance names" <<<"$out"
    check "refs --check: says where the $name export differs" grep -q "STALE: exporting the scene now gives another script: .*$name/scene.p.*:[0-9]*, column" <<<"$out"
done
mkdir -p "$work/refs/cornell-box"
cp "$refs/cornell-box/provenance.json" "$work/refs/cornell-box/"
sed 's/"fov": 39.3077/"fov": 39.3/' "$scenes/cornell-box.json" > "$work/in/cornell-box.json"
out=$("$furnace" refs --check --root "$work/refs" "$work/in/cornell-box.json")
check "refs --check: an edited scene is stale (exit 1)" test $? -eq 1
check "refs --check: says STALE" grep -q "STALE" <<<"$out"
finish
