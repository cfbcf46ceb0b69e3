#!/usr/bin/env bash
# furnace render end to end: --help, --version, and the Cornell box to EXR and PNG with the
# expected header and channels.
# usage: test_cli_render.sh FURNACE SCENES_DIR WORK_DIR
set -u
furnace=$1 scenes=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

check "--help exits 0 and lists render" bash -c "'$furnace' --help | grep -q 'render SCENE.json'"
check "render --help exits 0" bash -c "'$furnace' render --help | grep -q -- '--accel NAME'"
check "--version" bash -c "'$furnace' --version | grep -Eq '^furnace [0-9]+\.[0-9]+\.[0-9]+$'"

log=$("$furnace" render "$scenes/cornell-box.json" --spp 4 --size 64x64 -o "$work/cb.exr" --png "$work/cb.png" 2>&1)
code=$?
check "cornell box renders (exit $code): $log" test $code -eq 0
check "EXR written" test -s "$work/cb.exr"
check "PNG written" test -s "$work/cb.png"
check "summary names the accelerator and speed" grep -Eq 'bvh, path: build .* samples/s' <<<"$log"
if command -v oiiotool >/dev/null 2>&1; then
    info=$(oiiotool --info -v "$work/cb.exr")
    check "EXR channels" grep -q 'R, G, B, variance.R, variance.G, variance.B' <<<"$info"
    check "EXR header has spp" grep -q 'furnace:spp: "4"' <<<"$info"
    check "EXR header has the scene hash" grep -Eq 'furnace:scene_sha256: "[0-9a-f]{64}"' <<<"$info"
    check "EXR header names the sampler" grep -q 'furnace:sampler: "independent"' <<<"$info"
    check "EXR header has the replicas" grep -q 'furnace:replicas: "1"' <<<"$info"
fi
check "no temporary files left" test -z "$(ls -A "$work" | grep -v -e '^cb.exr$' -e '^cb.png$')"

# The sampler from the command line, or from the scene's render.sampler (here a copy of the scene
# with "sampler": "zsobol", "replicas": 4): the header says which, and with how many replicas.
check "render --help lists the samplers" bash -c "'$furnace' render --help | grep -q 'zsobol  *Owen-scrambled'"
"$furnace" render "$scenes/cornell-box.json" --spp 8 --size 32x32 --sampler sobol --quiet -o "$work/sobol.exr"
edited_scene "$scenes/cornell-box.json" '.render.sampler = "zsobol" | .render.replicas = 4' >"$work/zs.json"
"$furnace" render "$work/zs.json" --spp 8 --size 32x32 --quiet -o "$work/zs.exr"
if command -v oiiotool >/dev/null 2>&1; then
    info=$(oiiotool --info -v "$work/sobol.exr")
    check "--sampler sobol: header" grep -q 'furnace:sampler: "sobol"' <<<"$info"
    check "--sampler sobol: 16 replicas by default" grep -q 'furnace:replicas: "16"' <<<"$info"
    info=$(oiiotool --info -v "$work/zs.exr")
    check "render.sampler zsobol: header" grep -q 'furnace:sampler: "zsobol"' <<<"$info"
    check "render.replicas 4: header" grep -q 'furnace:replicas: "4"' <<<"$info"
fi

# An image texture renders as the linear albedo its sRGB texels decode to: tests/data/grey-128.png
# (8-bit grey 128, sRGB 0.50196, linear 0.21586) on a plane that sees only a constant sky of
# radiance 1, direct light only, so each pixel's radiance is the albedo; the same plane with a plain
# albedo of 0.21586 is the reference, and furnace compare (both renders' variances) must accept it.
grey=$(realpath "$(dirname "${BASH_SOURCE[0]}")/../data/grey-128.png")
for kind in texture plain; do
    if [[ $kind == texture ]]; then albedo='{"type": "image", "file": "'$grey'"}'; else albedo='[0.21586, 0.21586, 0.21586]'; fi
    cat >"$work/$kind.json" <<EOF
{"format": 1, "camera": {"eye": [0, 3, 0], "target": [0, 0, 0], "up": [0, 0, 1], "fov": 40, "width": 16, "height": 16},
 "materials": {"m": {"type": "diffuse", "albedo": $albedo}},
 "lights": [{"type": "environment", "radiance": [1, 1, 1]}],
 "shapes": [{"type": "quad", "material": "m", "vertices": [[-10, 0, -10], [-10, 0, 10], [10, 0, 10], [10, 0, -10]]}]}
EOF
done
"$furnace" render "$work/texture.json" --spp 64 --max-depth 1 --no-checkpoint --quiet -o "$work/texture.exr"
"$furnace" render "$work/plain.json" --spp 256 --seed 2 --max-depth 1 --no-checkpoint --quiet -o "$work/plain.exr"
log=$("$furnace" compare "$work/texture.exr" "$work/plain.exr" --allow-stale 2>&1)
check "an sRGB image texture renders as its decoded linear albedo: $(grep -E 'pixels|whole' <<<"$log" | tr -s ' ')" \
    grep -q '^PASS' <<<"$log"

finish
