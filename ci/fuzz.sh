#!/usr/bin/env bash
# ci/fuzz.sh [SECONDS] [BUILD_DIR]: builds the libFuzzer targets with clang (ASan+UBSan) and fuzzes
# each for SECONDS (default 25) from the seed corpus: our scenes, meshes and test data, EXR seeds,
# and Debian's assimp-testmodels (its invalid/ folder and the small OBJ/PLY files). Exits non-zero
# when a target finds a crash, hang, leak or sanitizer report; the input is left in
# BUILD_DIR/artifacts/. The corpus grows in BUILD_DIR/corpus/ and is reused by later runs.
# FUZZ_TARGETS="fuzz_scene fuzz_exr" picks targets. Longer runs: docs/fuzzing.md.
# FUZZ_SEED=S, for CI: libFuzzer's seed S, a fresh corpus of the seeds only, and a fixed number of
# inputs per target (below), SECONDS bounding each target as well. Repeatable only in part: the
# corpus grows with coverage inside Assimp and OpenEXR, which varies (docs/fuzzing.md).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-25}
dir=${2:-$root/build/fuzz}
targets=${FUZZ_TARGETS:-fuzz_scene fuzz_mesh_obj fuzz_mesh_ply fuzz_exr}
models=/usr/share/assimp/models

cmake -S "$root" -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DFURNACE_FUZZ=ON -DFURNACE_WERROR=ON \
      -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ >/dev/null
# shellcheck disable=SC2086
cmake --build "$dir" -j "$(nproc)" --target $targets >/dev/null

# Seeds: files up to 64 KiB (larger ones slow every mutation and add little).
seed() { # seed TARGET FILES...
    local t=$1
    shift
    mkdir -p "$dir/corpus/$t"
    for f in "$@"; do
        if [[ -f $f && $(stat -c %s "$f") -le 65536 ]]; then
            cp "$f" "$dir/corpus/$t/seed-$(basename "$(dirname "$f")")-$(basename "$f")"
        fi
    done
}
shopt -s nullglob
if [[ -n ${FUZZ_SEED:-} ]]; then
    rm -rf "$dir/corpus" "$dir/artifacts"
fi
seed fuzz_scene "$root"/scenes/*.json "$root"/tests/data/*.json "$root"/tests/fuzz/regressions/fuzz_scene/*
seed fuzz_mesh_obj "$root"/scenes/meshes/*.obj "$root"/tests/data/meshes/*.obj "$models"/OBJ/*.obj \
     "$models"/invalid/*.obj "$root"/tests/fuzz/regressions/fuzz_mesh_obj/*
seed fuzz_mesh_ply "$root"/tests/data/meshes/*.ply "$models"/PLY/*.ply "$models"/invalid/*.ply \
     "$root"/tests/fuzz/regressions/fuzz_mesh_ply/*
seed fuzz_exr "$root"/tests/fuzz/seeds/exr/* "$root"/tests/fuzz/regressions/fuzz_exr/*

# Inputs per target in a reproducible run: about 20 s each on the 2-core CI machine.
declare -A ci_runs=([fuzz_scene]=5000 [fuzz_mesh_obj]=250 [fuzz_mesh_ply]=8000 [fuzz_exr]=1000)
mkdir -p "$dir/artifacts" "$dir/tmp"
# Full stacks at malloc, so that tests/fuzz/lsan.supp can match leaks inside Assimp's importers.
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1:fast_unwind_on_malloc=0
export LSAN_OPTIONS=suppressions=$root/tests/fuzz/lsan.supp
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
failed=()
for t in $targets; do
    dict=()
    if [[ -f $root/tests/fuzz/$t.dict ]]; then
        dict=(-dict="$root/tests/fuzz/$t.dict")
    fi
    bound=(-max_total_time="$seconds")
    if [[ -n ${FUZZ_SEED:-} ]]; then
        bound+=(-seed="$FUZZ_SEED" -runs="${ci_runs[$t]}")
        echo "== fuzz $t: seed $FUZZ_SEED, ${ci_runs[$t]} inputs, at most ${seconds} s"
    else
        echo "== fuzz $t for ${seconds} s"
    fi
    # -timeout: an input taking longer is a hang; -rss_limit_mb: more memory is a finding too.
    if ! TMPDIR="$dir/tmp" "$dir/fuzz/$t" "$dir/corpus/$t" "${dict[@]}" "${bound[@]}" \
            -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
            -artifact_prefix="$dir/artifacts/$t-" >"$dir/$t.log" 2>&1; then
        failed+=("$t")
        tail -n 60 "$dir/$t.log"
    fi
    grep -E '^stat::number_of_executed_units|^#[0-9]+.*DONE' "$dir/$t.log" | tail -n 2 || true
done
if [[ ${#failed[@]} -gt 0 ]]; then
    echo "ci/fuzz.sh: findings in ${failed[*]} (inputs in $dir/artifacts/)"
    exit 1
fi
echo "ci/fuzz.sh: no findings"
