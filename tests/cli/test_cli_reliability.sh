#!/usr/bin/env bash
# furnace render under bad conditions: non-finite samples reported (pixel and count, also in the EXR
# header), renders too large for memory refused up front, a write that fails part-way (file size
# limit) leaves neither a partial output nor a temporary file, and the same image at 1 and 2 threads.
# usage: test_cli_reliability.sh FURNACE SCENES_DIR WORK_DIR
set -u
furnace=$1 scenes=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
scene=$scenes/cornell-box.json

# Non-finite samples from a real overflow: the Cornell box with an emitter of radiance 3e38 (the
# largest float is 3.4e38), seen from inside a glass ball around the camera. Leaving glass, a ray's
# radiance is multiplied by ior^2 = 2.25 (the radiance BSDF's 1 / eta^2), so the light and the
# surfaces it lights most come out infinite.
edited_scene "$scene" '(.materials[] | select(.type == "emission") | .radiance) = [3e38, 3e38, 3e38]
    | .materials.lens = {"type": "dielectric", "ior": 1.5}
    | .shapes += [{"type": "sphere", "name": "lens", "centre": .camera.eye, "radius": 10, "material": "lens"}]' \
    >"$work/overflow.json"
err=$("$furnace" render "$work/overflow.json" --spp 16 --size 32x32 --quiet -o "$work/nan.exr" 2>&1)
check "a render with non-finite samples still succeeds: $err" test -s "$work/nan.exr"
check "NaN samples reported with count, pixels and first pixel: $err" grep -Eq \
    'warning: [0-9]+ non-finite \(NaN or infinite\) samples in [0-9]+ pixels were left out, the first at pixel \([0-9]+, [0-9]+\)' <<<"$err"
if command -v oiiotool >/dev/null 2>&1; then
    n=$(sed -E 's/.*warning: ([0-9]+) non-finite.*/\1/' <<<"$err")
    check "EXR header counts the $n non-finite samples" bash -c "oiiotool --info -v '$work/nan.exr' | grep -q 'furnace:nonfinite_samples: \"$n\"'"
    check "EXR has no NaN pixel" bash -c "oiiotool --stats '$work/nan.exr' | grep -q 'Stats NanCount: 0 0 0 0 0 0'"
    # (the variance of a mean of such samples can exceed a float: those variance channels are infinite)
    check "EXR has no infinite mean" bash -c "oiiotool --stats '$work/nan.exr' | grep -q 'Stats InfCount: 0 0 0 '"
fi
err=$("$furnace" render "$scene" --spp 2 --size 16x16 --quiet -o "$work/clean.exr" 2>&1)
check "no warning without NaN: $err" test -z "$err"
rm -f "$work"/*.exr "$work/overflow.json"

# Memory: the largest size allowed, and a small limit.
expect_exit "$work" 1 '65536x65536 pixels and [0-9]+ primitives need an estimated 320\.0[0-9] GiB .*more than the limit of [0-9.]+ GiB \(physical memory\)' \
    render "$scene" --size 65536x65536 -o "$work/huge.exr"
expect_exit "$work" 1 '512x512 pixels .*more than the limit of 0\.00 GiB \(the memory limit given\)' \
    render "$scene" --size 512x512 --memory-limit 1 -o "$work/limited.exr"
expect_exit "$work" 2 "invalid value '0'" render "$scene" --memory-limit 0

# A write that fails part-way: a 64 KiB file size limit (SIGXFSZ ignored, so write() fails with
# EFBIG) and an EXR of about 1 MiB. The old output must survive whole, and no temporary file stay.
"$furnace" render "$scene" --spp 1 --size 8x8 --quiet -o "$work/out.exr"
cp "$work/out.exr" "$work/before.exr"
err=$(bash -c "trap '' XFSZ; ulimit -f 64; exec '$furnace' render '$scene' --spp 1 --size 512x512 --quiet -o '$work/out.exr'" 2>&1)
code=$?
check "write past the file size limit fails (exit $code): $err" test $code -eq 1
check "the failure names the output: $err" grep -q "cannot write '$work/out.exr'" <<<"$err"
check "the old output is intact" cmp -s "$work/out.exr" "$work/before.exr"
check "no temporary file left: $(ls -A "$work")" test "$(ls -A "$work" | sort | tr '\n' ' ')" = "before.exr out.exr "
rm -f "$work"/*.exr "$work/overflow.json"

# Determinism: identical pixels at 1 and 2 threads (the header differs only in render time).
"$furnace" render "$scene" --spp 4 --size 48x48 --threads 1 --quiet -o "$work/t1.exr" --png "$work/t1.png"
"$furnace" render "$scene" --spp 4 --size 48x48 --threads 2 --quiet -o "$work/t2.exr" --png "$work/t2.png"
check "PNG bytes identical at 1 and 2 threads" cmp -s "$work/t1.png" "$work/t2.png"
if command -v idiff >/dev/null 2>&1; then
    check "EXR pixels identical at 1 and 2 threads" bash -c "idiff -a -fail 0 -failpercent 0 -warn 0 '$work/t1.exr' '$work/t2.exr' | grep -q 'PASS'"
    "$furnace" render "$scene" --spp 4 --size 48x48 --seed 99 --quiet -o "$work/seed99.exr"
    check "idiff tells another seed apart" bash -c "! idiff -a -fail 0 -failpercent 0 -warn 0 '$work/t1.exr' '$work/seed99.exr' >/dev/null 2>&1"
fi

finish
