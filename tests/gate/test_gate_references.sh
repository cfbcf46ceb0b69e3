#!/usr/bin/env bash
# Gates against references from other renderers (docs/references.md): our render of each reference
# scene must pass furnace compare's z-test against the committed reference. A stale reference (its
# provenance names another scene hash) fails the gate. That the gate fails on plausible bugs is shown
# by the mutants (tests/mutants: albedo_low, no_light_cosine, emission_high, swapped_fresnel, ...; run
# by ci/mutants.sh, margins in tests/mutants/mutants.json).
#
#   test_gate_references.sh FURNACE SCENES_DIR REFERENCES_DIR WORK_DIR MODE
#
# MODE "full" (release build): 128 x 128 at 64 spp against the 256 x 256 reference box-averaged 2 x 2
# (a box-filtered pixel of twice the size is the mean of the four it covers). MODE "quick" (sanitizer
# build, about 10 x slower): 64 x 64 at 32 spp against the reference averaged 4 x 4.
#
# Statistics (fn_compare.h): family-wise alpha 0.01 per level, Sidak-corrected; pixels pass when
# 99.75 % of pixel-channels accept, 16 x 16 blocks and the whole image likewise. The test's variance
# is max(its own, S x the reference's), S = reference samples per test pixel / test spp, so that a
# pixel whose 64 samples missed a rare bright path is not judged by its too-small variance.
# Fixed seed 1. Margins of the clean runs, measured (full mode; z thresholds 5.195 pixels,
# 4.045 blocks, 2.934 image; 99.75 % must accept):
#   cornell-box          pixels 99.990 % accept, blocks max z 2.79, image max z 1.98, relMSE 0.0133
#   cornell-box-spheres  pixels 99.998 %,        blocks max z 2.21, image max z 1.18, relMSE 0.241
#   cornell-box-glossy   pixels 100.000 %,       blocks max z 3.48, image max z 1.87, relMSE 0.110
#   rough-metal-spheres  pixels 99.998 %,        blocks all accept,  image max z 1.13, relMSE 0.0123
#     (its masking height-correlated in place of Cycles 3.4's G1 G1: 79 % of blocks, image z 17.4)
# quick mode (64 x 64, 32 spp; thresholds 4.931, 3.707, 2.934): cornell-box 99.878 %, 2.57, 0.39;
# spheres 99.951 %, 2.11, 0.63.
set -u
furnace=$1 scenes=$2 refs=$3 work=$4 mode=${5:-full}
source "$(dirname "$0")/../cli/lib.sh"
rm -rf "$work"
mkdir -p "$work"

if [[ $mode == full ]]; then
    size=128 spp=64 down=2
else
    size=64 spp=32 down=4
fi

# scene | reference image
table="cornell-box cycles-mean.exr
cornell-box-spheres cycles-mean.exr
cornell-box-glossy cycles-mean.exr
rough-metal-spheres cycles-mean.exr"

json_number() { # json_number FILE KEY: the first number of that name (the provenance files' top level)
    sed -n "s/^ *\"$2\": \([0-9.eE+-]*\),\{0,1\}$/\1/p" "$1" | head -1
}

while read -r name ref; do
    scene=$scenes/$name.json
    refexr=$refs/$name/$ref
    prov=$refs/$name/provenance.json
    if [[ ! -f $refexr || ! -f $prov ]]; then
        fail "$name: no reference in $refs/$name"
        continue
    fi
    ref_spp=$(json_number "$prov" spp_total)
    if [[ -z $ref_spp ]]; then
        fail "$name: no spp_total in $prov"
        continue
    fi
    scale=$(awk -v r="$ref_spp" -v d="$down" -v s="$spp" 'BEGIN { printf "%.6g", r * d * d / s }')
    common=(--downsample-ref "$down" --ref-variance-scale "$scale" --scene "$scene")
    out=$work/$name-clean.exr
    if ! "$furnace" render "$scene" --size ${size}x$size --spp $spp --seed 1 --threads 2 -o "$out" --quiet; then
        fail "$name: render failed"
        continue
    fi
    if "$furnace" compare "$out" "$refexr" "${common[@]}" --json "$work/$name-clean.json" \
        --zmap "$work/$name-clean-z.png" > "$work/$name-clean.txt"; then
        pass
    else
        fail "$name: clean render does not match its reference"
        cat "$work/$name-clean.txt"
    fi
    echo "MARGINS $name (${size}x$size, $spp spp, reference $ref_spp spp, S = $scale):"
    grep -E "^(pixels|[0-9]+x[0-9]+ blocks|whole image|MSE)" "$work/$name-clean.txt" | sed 's/^/  /'
done <<< "$table"

# POV-Ray (deterministic): direct light only (--max-depth 1, which is Whitted's model for diffuse
# surfaces) at the scene's 128 x 96. The reference was rendered at 8 x the size without
# anti-aliasing and box-averaged; its variance channels hold the spread of the 64 pixel centres / 64,
# the uncertainty of that quadrature (edges), and --rel-tol 2e-3 covers its half-float EXR (5e-4).
# Margins of the clean run (seed 1, 64 spp): pixels max z 3.39 (threshold 5.141), blocks max z 3.06
# (3.977), image max z 0.08 (2.934); seeds 2 and 3 gave block max z 3.10 and 3.08.
pov_spp=64
[[ $mode == full ]] || pov_spp=16
name=checker-point-light
scene=$scenes/$name.json
pov_common=(--rel-tol 2e-3 --scene "$scene")
out=$work/$name-clean.exr
"$furnace" render "$scene" --max-depth 1 --spp $pov_spp --seed 1 --threads 2 -o "$out" --quiet
if "$furnace" compare "$out" "$refs/$name/povray-mean.exr" "${pov_common[@]}" > "$work/$name-clean.txt"; then
    pass
else
    fail "$name: clean render does not match POV-Ray"
    cat "$work/$name-clean.txt"
fi
echo "MARGINS $name (128x96, $pov_spp spp, max depth 1, against POV-Ray):"
grep -E "^(pixels|[0-9]+x[0-9]+ blocks|whole image|MSE)" "$work/$name-clean.txt" | sed 's/^/  /'

# Whitted's spheres on a checkerboard against POV-Ray, with the whitted integrator at the scene's
# 256 x 256 (supersampled reference, as above). Shadow rays pass through glass as POV-Ray's do
# (whitted's transparent_shadows, the default). Margins of the clean run (seed 1, 64 spp): pixels
# 100 % accept, blocks all accept, image max z 2.49 (2.934); at 16 spp 99.997 % and image z 0.94.
# Glass that blocks shadow rays (transparent_shadows=0, which POV-Ray does not do) is rejected
# (pixels 91.9 %).
name=whitted-spheres
scene=$scenes/$name.json
wh_spp=64
[[ $mode == full ]] || wh_spp=16
wh_common=(--rel-tol 2e-3 --scene "$scene")
"$furnace" render "$scene" --spp $wh_spp --seed 1 --threads 2 -o "$work/$name-clean.exr" --quiet
if "$furnace" compare "$work/$name-clean.exr" "$refs/$name/povray-mean.exr" "${wh_common[@]}" \
    > "$work/$name-clean.txt"; then
    pass
else
    fail "$name: clean render does not match POV-Ray"
    cat "$work/$name-clean.txt"
fi
echo "MARGINS $name (256x256, $wh_spp spp, whitted, against POV-Ray):"
grep -E "^(pixels|[0-9]+x[0-9]+ blocks|whole image|MSE)" "$work/$name-clean.txt" | sed 's/^/  /'
if [[ $mode == full ]]; then
    "$furnace" render "$scene" --spp $wh_spp --seed 1 --threads 2 -o "$work/$name-opaque.exr" --quiet \
        --set transparent_shadows=0
    if "$furnace" compare "$work/$name-opaque.exr" "$refs/$name/povray-mean.exr" "${wh_common[@]}" \
        > "$work/$name-opaque.txt"; then
        fail "$name: glass blocking shadow rays passed the gate"
    else
        pass
        echo "opaque glass shadows rejected:"
        grep -E "FAIL$" "$work/$name-opaque.txt" | sed 's/^/  /'
    fi
fi

# A stale reference must not be used silently: the same check with a scene file that differs.
cp "$scenes/cornell-box.json" "$work/cornell-box.json"
echo " " >> "$work/cornell-box.json"
if "$furnace" compare "$work/cornell-box-clean.exr" "$refs/cornell-box/cycles-mean.exr" --downsample-ref $down \
    --scene "$work/cornell-box.json" > "$work/stale.txt" 2>&1; then
    fail "a stale reference was used silently"
else
    check "stale reference reported" grep -q "stale reference" "$work/stale.txt"
fi
"$furnace" refs --check --root "$refs" "$scenes/cornell-box.json" > /dev/null
check "refs --check: cornell-box is up to date" test $? -eq 0
finish
