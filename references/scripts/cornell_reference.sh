#!/usr/bin/env bash
# Regenerate the Cycles reference of the Cornell box from scratch (see references/README.md):
#
#   bash references/scripts/cornell_reference.sh [FURNACE.exr]
#
# 1. installs blender, python3-openimageio and python3-numpy with apt-get if they are missing;
# 2. renders seeds 1..8 of scenes/cornell-box.json (256x256, 256 spp each, 2 threads) with
#    cycles_scene.py into references/cornell-box/runs/ (git-ignored: the runs are not committed);
# 3. combines them with compare_means.py into references/cornell-box/cycles-mean.exr and, given a
#    furnace EXR with variance channels, compares the two;
# 4. rewrites references/cornell-box/provenance.json with fresh hashes, times, date and versions
#    (update_provenance.py; fields it does not produce, such as the furnace tables, are kept).
# It costs about 2-3 minutes of 2 CPU cores: run it deliberately, not from a test suite.
set -euo pipefail
cd "$(dirname "$0")/../.."                      # the repository root

SCENE=scenes/cornell-box.json
OUT=references/cornell-box
RUNS=$OUT/runs
SEEDS=$(seq 1 8)
SPP=256
SIZE=256x256
THREADS=2
PY=/usr/bin/python3                             # Debian's python, which the apt modules serve
FUR=${1:-}
[ -z "$FUR" ] || [ -f "$FUR" ] || { echo "no such furnace EXR: $FUR" >&2; exit 2; }

missing=()
for p in blender python3-openimageio python3-numpy; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing ${missing[*]}"
  apt-get update -q
  apt-get install -y --no-install-recommends "${missing[@]}"
fi
echo "$(blender --version 2>/dev/null | head -1), OpenImageIO $($PY -c 'import OpenImageIO as o; print(o.VERSION_STRING)'), numpy $($PY -c 'import numpy; print(numpy.__version__)')"

mkdir -p "$RUNS"
rm -f "$RUNS"/cycles-seed*.exr "$RUNS"/cycles-seed*.log "$RUNS"/runs.tsv
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
runs=()
for s in $SEEDS; do
  exr=$RUNS/cycles-seed$s.exr
  cmd="blender -b --factory-startup -P references/scripts/cycles_scene.py -- $SCENE $exr --spp $SPP --seed $s --size $SIZE --threads $THREADS"
  t0=$(date +%s.%N)
  rc=0; $cmd > "$RUNS/cycles-seed$s.log" 2>&1 || rc=$?
  t1=$(date +%s.%N)
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$s" "$SPP" "$rc" "$t0" "$t1" "$cmd" >> "$RUNS/runs.tsv"
  if [ $rc -ne 0 ] || [ ! -f "$exr" ]; then
    tail -20 "$RUNS/cycles-seed$s.log" >&2
    echo "seed $s failed (exit code $rc); log: $RUNS/cycles-seed$s.log" >&2
    exit 1
  fi
  awk -v s="$s" -v f="$exr" -v a="$t0" -v b="$t1" 'BEGIN { printf "seed %s: %s, %.1f s wall\n", s, f, b - a }'
  runs+=("$exr")
done
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

mean_cmd="$PY references/scripts/compare_means.py $SCENE $OUT ${runs[*]}${FUR:+ --furnace $FUR} --json $RUNS/compare.json"
echo "$mean_cmd"
$mean_cmd
$PY references/scripts/update_provenance.py "$OUT/provenance.json" "$SCENE" "$RUNS/runs.tsv" \
    "$RUNS/compare.json" "$OUT/cycles-mean.exr" "$mean_cmd" "$THREADS" "$load_before" "$load_after" "$FUR"
echo "wrote $OUT/cycles-mean.exr and $OUT/provenance.json; the runs and their logs are in $RUNS/ (not committed)"
