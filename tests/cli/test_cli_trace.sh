#!/usr/bin/env bash
# furnace trace: known answers on tests/data/good-small.json, the same answers from every
# accelerator that `furnace trace --help` lists (embree-exact: the same primitives, t within 1e-5
# relative, u and v within 1e-5; embree, Embree's closed interval, the same but for the two rays
# whose only candidate hit lies exactly at an end of the open interval), and bad input: exit code 1 with the file and line named, exit
# code 2 for usage errors, and no output file left behind.
# usage: test_cli_trace.sh FURNACE DATA_DIR WORK_DIR
set -u
furnace=$1 data=$2 work=$3
rm -rf "$work" && mkdir -p "$work/out"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
scene=$data/good-small.json

# good-small.json, in scene order: triangle 0 (-1,-1,0) (1,-1,0) (0,1,0); the mesh's two good
# triangles at z = 1 (its two degenerate ones are dropped): 1 (0,0,1) (1,0,1) (0,1,1) and
# 2 (1,0,1) (1,1,1) (0,1,1). No ray below hits an edge shared by two triangles (that would be a tie).
cat >"$work/rays.txt" <<'EOF'
# ox oy oz dx dy dz tmin tmax
0 0 -3 0 0 1 0 inf
0.25 0.25 5 0 0 -1 0 inf
0.75 0.75 5 0 0 -1 0 inf

0.1 0.1 5 0 0 -1 0 inf
   # the open interval: the hit at t = 4 is outside (0, 4), then outside (4, inf)
0.1 0.1 5 0 0 -1 0 4
0.1 0.1 5 0 0 -1 4 inf
5 5 -3 0 0 1 0 inf
0 0 -3 0 0 -1 0 inf
0 0 -3 0.05 0.1 1 0 inf
0.25 0.25 5 0 0 -2 0 inf
0.1 0.1 5 0 0 -1 -10 inf
0.1 0.1 -1 0 0 1 -inf inf
0.1 0.1 -1 0 0 1 -inf 0
EOF
# t prim u v, worked out by hand (u, v are the barycentrics of v1 and v2, floats printed with %.9g)
cat >"$work/expected.txt" <<'EOF'
3 0 0.25 0.5
4 1 0.25 0.25
4 2 0.5 0.25
4 1 0.100000001 0.100000001
miss
5 0 0.275000006 0.550000012
miss
miss
3 0 0.25 0.649999976
2 1 0.25 0.25
4 1 0.100000001 0.100000001
1 0 0.275000006 0.550000012
miss
EOF
sed -e 's/^miss$/miss/' -e '/^miss$/!s/.*/hit/' "$work/expected.txt" >"$work/expected-any.txt"

# The accelerators the command knows, from its help: "--accel NAME ... : brute, bvh, ...".
names=$("$furnace" trace --help | sed -n 's/.*--accel NAME.*: //p' | tr -d ',')
if ! grep -qw brute <<<"$names"; then
    fail "furnace trace --help lists no accelerators: '$names'"
    names="brute bvh"
fi

# trace ACCEL OUT [ARGS...]: runs furnace trace, checks exit 0 and that OUT exists.
trace() {
    local accel=$1 out=$2
    shift 2
    local err
    err=$("$furnace" trace "$scene" --accel "$accel" --rays "$work/rays.txt" -o "$out" --quiet "$@" 2>&1)
    if [[ $? -ne 0 || ! -s $out ]]; then
        fail "furnace trace --accel $accel $*: $err"
        return 1
    fi
}

# Embree's float arithmetic: the same primitives and misses, t within 1e-5 relative (+1e-6), u, v within 1e-5.
close_enough() {
    paste -d ' ' "$1" "$2" | awk '
        function abs(x) { return x < 0 ? -x : x }
        NF == 2 { if ($1 != $2) { bad = 1; print "  line " NR ": " $0 }; next }
        NF == 8 {
            if ($2 != $6 || abs($1 - $5) > 1e-5 * abs($1) + 1e-6 || abs($3 - $7) > 1e-5 || abs($4 - $8) > 1e-5) {
                bad = 1; print "  line " NR ": " $0
            }
            next
        }
        { bad = 1; print "  line " NR ": hit against miss: " $0 }
        END { exit bad }'
}

# Lines 5 and 6 (the hit at t = 4 with tmax = 4, and with tmin = 4): Embree's default interval
# is closed, so there it may count. drop_ends FILE: FILE without them.
drop_ends() { sed -e '5,6d' "$1"; }

for accel in $names; do
    out=$work/hits-$accel.txt
    trace "$accel" "$out" || continue
    if [[ $accel == embree-exact ]]; then
        if ! close_enough "$work/expected.txt" "$out"; then
            fail "$accel: closest hits differ from brute force beyond the tolerance"
            continue
        fi
    elif [[ $accel == embree ]]; then
        if ! close_enough <(drop_ends "$work/expected.txt") <(drop_ends "$out"); then
            fail "$accel: closest hits differ from brute force beyond the tolerance"
            continue
        fi
    elif ! cmp -s "$work/expected.txt" "$out"; then
        fail "$accel: closest hits differ from the known answers"
        diff "$work/expected.txt" "$out" | sed 's/^/  /'
        continue
    fi
    trace "$accel" "$out.any" --any-hit || continue
    if [[ $accel == embree ]]; then
        if ! cmp -s <(drop_ends "$work/expected-any.txt") <(drop_ends "$out.any"); then
            fail "$accel --any-hit: differs from the known answers"
            continue
        fi
    elif ! cmp -s "$work/expected-any.txt" "$out.any"; then
        fail "$accel --any-hit: differs from the known answers"
        diff "$work/expected-any.txt" "$out.any" | sed 's/^/  /'
        continue
    fi
    pass
done
rm -f "$work"/hits-*

# The summary line names the counts and the output.
msg=$("$furnace" trace "$scene" --accel brute --rays "$work/rays.txt" -o "$work/out/h.txt" 2>/dev/null)
if [[ $? -ne 0 ]] || ! grep -q "13 rays, 9 hits, brute: .*wrote $work/out/h.txt" <<<"$msg"; then
    fail "summary line: '$msg'"
else
    pass
fi
rm -f "$work/out/h.txt"

# expect CODE REGEX ARGS...: expect_exit in the output directory.
expect() { expect_exit "$work/out" "$@"; }

# A malformed line anywhere stops the run: the good lines before it leave no partial output.
printf '0 0 -3 0 0 1 0 inf\n# fine\n0 0 -3 0 0 1 0\n' >"$work/short.txt"
printf '0 0 -3 0 0 1 0 inf\n0 0 -3 0 x 1 0 inf\n' >"$work/word.txt"
printf '\n0 0 -3 0 0 1 0 inf 7\n' >"$work/long.txt"
printf '0 nan -3 0 0 1 0 inf\n' >"$work/nan.txt"
printf '0 0 -3 0 0 inf 0 inf\n' >"$work/infdir.txt"
printf '0 0 -3 0 0 1 0 1e39\n' >"$work/overflow.txt"
o=(-o "$work/out/hits.txt" --quiet)
expect 1 "short.txt:3: expected 8 values \(ox oy oz dx dy dz tmin tmax\), found 7" \
    trace "$scene" --accel bvh --rays "$work/short.txt" "${o[@]}"
expect 1 "word.txt:2: value 5 'x' is not a number" trace "$scene" --rays "$work/word.txt" "${o[@]}"
expect 1 "long.txt:2: more than 8 values" trace "$scene" --rays "$work/long.txt" "${o[@]}"
expect 1 "nan.txt:1: value 2 'nan' is not a number" trace "$scene" --rays "$work/nan.txt" "${o[@]}"
expect 1 "infdir.txt:1: value 6 'inf': the origin and direction must be finite" \
    trace "$scene" --rays "$work/infdir.txt" "${o[@]}"
expect 1 "overflow.txt:1: value 8 '1e39' is out of the float range" trace "$scene" --rays "$work/overflow.txt" "${o[@]}"
expect 1 "cannot open rays '.*no-such-rays.txt': No such file" trace "$scene" --rays "$work/no-such-rays.txt" "${o[@]}"
expect 1 "unknown accelerator 'kd'" trace "$scene" --accel kd --rays "$work/rays.txt" "${o[@]}"
expect 1 "accelerator 'bvh' has no parameter 'lambda'" \
    trace "$scene" --accel bvh --accel-param lambda=3 --rays "$work/rays.txt" "${o[@]}"
expect 1 "does-not-exist.json: cannot open scene" trace "$data/does-not-exist.json" --rays "$work/rays.txt" "${o[@]}"
expect 1 "cannot write '$work/out/no-such-dir/hits.txt'" \
    trace "$scene" --rays "$work/rays.txt" -o "$work/out/no-such-dir/hits.txt" --quiet
# Implicit surfaces and spheres against closed forms (tests/data/closed-forms.json), rays straight
# down from z = 5 at offset d from each shape's axis: the torus (R 1, r 0.4) at
# t = 5 - sqrt(r^2 - (|d| - R)^2); the CSG sphere minus the bite of radius 0.5 centred 1 above it
# on the bite's lower surface, z = 1 - sqrt(0.25 - d^2), for d < 0.5, else on the sphere,
# z = sqrt(1 - d^2) (outside the bite for the offsets below); the SDF sphere and the sphere primitive
# at z = sqrt(1 - d^2); misses outside. Sphere tracing stops within 1e-5 of the bounds' diagonal
# (3.5e-5 here), which along a ray meeting the surface at cos 0.31 (d = 0.95) is 1.1e-4: t within 2e-4.
closed=$data/closed-forms.json
awk -v rays="$work/closed-rays.txt" -v answers="$work/closed-expected.txt" '
     function shot(x, y, prim, z) {
       printf "%s %s 5 0 0 -1 0 inf\n", x, y >rays
       if (z == "miss") print "miss" >answers; else printf "%d %.6f\n", prim, 5 - z >answers
     }
     BEGIN {
       n = split("0.1 0.65 0.8 1.0 1.35 1.45 2.0", t, " ")
       for (i = 1; i <= n; i++) { q = (t[i] - 1)^2; shot(t[i], 0, 1, q < 0.16 ? sqrt(0.16 - q) : "miss") }
       n = split("0 0.2 0.4 0.7 0.9 1.1", c, " ")
       for (i = 1; i <= n; i++) { d = c[i]; shot(5 + d, 0, 2, d < 0.5 ? 1 - sqrt(0.25 - d * d) : d < 1 ? sqrt(1 - d * d) : "miss") }
       n = split("0 0.3 0.6 0.95 1.05", s, " ")
       for (i = 1; i <= n; i++) { d = s[i]; shot(-5 + d, 0, 3, d < 1 ? sqrt(1 - d * d) : "miss") }
       for (i = 1; i <= n; i++) { d = s[i]; shot(d, 5, 0, d < 1 ? sqrt(1 - d * d) : "miss") }
     }'
"$furnace" trace "$closed" --rays "$work/closed-rays.txt" -o "$work/closed-hits.txt" --quiet
check "closed forms: furnace trace writes an answer per ray" \
    test "$(wc -l <"$work/closed-hits.txt")" -eq "$(wc -l <"$work/closed-expected.txt")"
wrong=$(paste -d' ' "$work/closed-expected.txt" "$work/closed-hits.txt" | awk '
    $1 == "miss" { if ($2 != "miss") print NR ": expected a miss, got " $0; next }
    { d = $2 - $3; if ($4 != $1 || d > 2e-4 || d < -2e-4) print NR ": expected prim " $1 " t " $2 ", got t " $3 " prim " $4 }')
check "closed forms: torus, CSG difference, SDF and sphere hits where the algebra puts them${wrong:+: $wrong}" test -z "$wrong"

# Rays through the shared edge and the shared vertices of the mesh's two triangles at z = 1, from
# oblique directions (a fixed LCG): inclusive edges hit at least one of the two, so the rays through
# the edge hit (those through its ends, the square's corners, may pass just outside), and every
# accelerator must find what brute force finds, at the same t (the primitive of a tie may differ).
# A float prefilter that refused triangles on rounded signs alone would lose some.
awk -v rays="$work/edge-rays.txt" 'BEGIN {
    x = 12345
    for (i = 0; i < 2000; i++) {
        x = (x * 1103515245 + 12345) % 2147483648; s = x / 2147483648
        x = (x * 1103515245 + 12345) % 2147483648; a = x / 2147483648 * 6.2831853
        x = (x * 1103515245 + 12345) % 2147483648; r = 0.05 + 2 * x / 2147483648
        if (i % 4 == 0) s = 0; else if (i % 4 == 1) s = 1      # the shared vertices
        px = 1 - s; py = s                                      # on the edge (1,0,1)-(0,1,1)
        dx = r * cos(a); dy = r * sin(a)                         # from z = 5, reaching z = 1 at t = 1
        printf "%.9g %.9g 5 %.9g %.9g -4 0 inf\n", px - dx, py - dy, dx, dy >rays
    }
}'
"$furnace" trace "$scene" --accel brute --rays "$work/edge-rays.txt" -o "$work/edge-brute.txt" --quiet
check "shared edges: brute force hits the 1000 rays through the edge's inside" \
    test "$(awk '(NR - 1) % 4 > 1 && $1 != "miss"' "$work/edge-brute.txt" | wc -l)" -eq 1000
for accel in $names; do
    [[ $accel == brute || $accel == embree ]] && continue
    "$furnace" trace "$scene" --accel "$accel" --rays "$work/edge-rays.txt" -o "$work/edge-$accel.txt" --quiet
    # Exact against brute force, but embree-exact: Embree's own float arithmetic, t within 1e-5
    # relative, and it decides the square's corners its way, so the edge's inside only.
    rel=0 abs=0 corners=1
    [[ $accel == embree-exact ]] && rel=1e-5 abs=1e-6 corners=0
    differ=$(paste -d' ' "$work/edge-brute.txt" "$work/edge-$accel.txt" | awk -v rel=$rel -v abs=$abs -v corners=$corners '
        function mag(x) { return x < 0 ? -x : x }
        !corners && (NR - 1) % 4 < 2 { next }
        NF == 2 { n += $1 != $2; next }
        NF != 8 || mag($1 - $5) > rel * mag($1) + abs { n++ } END { print n + 0 }')
    check "shared edges: $accel finds brute force's hit on every ray ($differ of 2000 differ)" test "$differ" -eq 0
done

# Usage errors.
expect 2 "--rays is required" trace "$scene" "${o[@]}"
expect 2 "-o/--output is required" trace "$scene" --rays "$work/rays.txt"
expect 2 "expected exactly one scene file" trace --rays "$work/rays.txt" "${o[@]}"
expect 2 "unknown option" trace "$scene" --rays "$work/rays.txt" --bogus "${o[@]}"
expect 2 "invalid value 'leaf_size' for --accel-param" \
    trace "$scene" --accel-param leaf_size --rays "$work/rays.txt" "${o[@]}"

finish
