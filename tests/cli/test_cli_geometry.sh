#!/usr/bin/env bash
# The geometry scenes (curves, patches, processed meshes, ...) render, and their bad inputs end with
# exit code 1 and a message naming the file and field.
# usage: test_cli_geometry.sh FURNACE SCENES_DIR DATA_DIR WORK_DIR
set -u
furnace=$1 scenes=$2 data=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

for scene in curves teapot subdivision point-cloud implicit csg-mesh; do
    log=$("$furnace" render "$scenes/$scene.json" --spp 1 --size 32x24 -o "$work/$scene.exr" 2>&1)
    code=$?
    check "$scene renders (exit $code): $log" test $code -eq 0
    rm -f "$work/$scene.exr"
done

expect() { expect_exit "$work" "$@"; }
out=(-o "$work/out.exr" --quiet)
expect 1 "bad-curve-knots.json: shapes\[0\]\.knots: the count must be points \+ degree \+ 1 = 7" \
    render "$data/bad-curve-knots.json" "${out[@]}"
expect 1 "bad-curve-kind.json: shapes\[0\]: unknown curve kind 'hermite'" render "$data/bad-curve-kind.json" "${out[@]}"
expect 1 "bad-curve-weight.json: shapes\[0\]: nurbs curve: weight 1 \(0\) must be positive" \
    render "$data/bad-curve-weight.json" "${out[@]}"
expect 1 "bad-patches-missing.json: shapes\[0\]\.file: cannot open patch file '.*does-not-exist.bpt'" \
    render "$data/bad-patches-missing.json" "${out[@]}"
expect 1 "bad-patches-rate.json: shapes\[0\]\.tessellation: 0 is outside \[1, 1024\]" \
    render "$data/bad-patches-rate.json" "${out[@]}"
expect 1 "bad-transform-scale.json: shapes\[0\]\.transform\.scale: scale factors must be positive" \
    render "$data/bad-transform-scale.json" "${out[@]}"
expect 1 "bad-subdivide-scheme.json: shapes\[0\]\.scheme: expected \"loop\" or \"catmull-clark\"" \
    render "$data/bad-subdivide-scheme.json" "${out[@]}"
expect 1 "bad-subdivide-loop-quads.json: shapes\[0\]\.subdivide: Loop subdivision needs a triangle mesh: face 0 has 4 vertices" \
    render "$data/bad-subdivide-loop-quads.json" "${out[@]}"
expect 1 "bad-point-cloud-radius.json: shapes\[0\]\.radius: must be positive" \
    render "$data/bad-point-cloud-radius.json" "${out[@]}"
expect 1 "bad-point-cloud-nan.json: shapes\[0\]\.file: point set '.*nan.ply': vertex 1 of mesh 0 is not finite" \
    render "$data/bad-point-cloud-nan.json" "${out[@]}"
expect 1 "bad-implicit-emissive.json: shapes\[1\]: implicit surfaces cannot emit" \
    render "$data/bad-implicit-emissive.json" "${out[@]}"
expect 1 "bad-implicit-csg-type.json: shapes\[1\]\.b\.type: unknown solid type \(known: torus, heart, sdf, level-set, csg, mesh\): cone" \
    render "$data/bad-implicit-csg-type.json" "${out[@]}"
expect 1 "bad-csg-open-mesh.json: shapes\[1\]\.a: mesh solid: the mesh is not closed \(4 boundary" \
    render "$data/bad-csg-open-mesh.json" "${out[@]}"
expect 1 "bad-sdf-blend.json: shapes\[1\]\.sdf: smooth-union: blend radius 0 must be positive" \
    render "$data/bad-sdf-blend.json" "${out[@]}"

# furnace mesh: counts in the summary, files written whole, exit codes
meshes=$scenes/meshes
log=$("$furnace" mesh subdivide "$meshes/cube.obj" --levels 2 -o "$work/cube2.obj" 2>&1)
check "mesh subdivide (exit $?): $log" grep -q "cube2.obj: 98 vertices, 192 edges, 96 faces (192 triangles), closed manifold" <<<"$log"
log=$("$furnace" mesh subdivide "$meshes/tetrahedron.obj" --levels 3 -o "$work/tet3.ply" 2>&1)
check "mesh subdivide loop to PLY: $log" grep -q "tet3.ply: 130 vertices, 384 edges, 256 faces" <<<"$log"
check "PLY header" grep -q "element face 256" "$work/tet3.ply"
simplify_log=$("$furnace" mesh simplify "$work/tet3.ply" --target 64 -o "$work/tet-s.obj" 2>&1)
check "mesh simplify: $simplify_log" grep -Eq "tet-s.obj: [0-9]+ vertices, [0-9]+ edges, (63|64) faces .*closed manifold" <<<"$simplify_log"
log=$("$furnace" mesh smooth "$work/cube2.obj" --iterations 5 -o "$work/cube-smooth.obj" 2>&1)
check "mesh smooth keeps counts: $log" grep -q "cube-smooth.obj: 98 vertices, 192 edges, 96 faces" <<<"$log"

# ... and the geometry they write, from hand-worked values (each operation's unit test is in test_mesh;
# these see the same bugs through the command):
# the largest of a vertex's three |coordinates| over vertices, and the largest smallest one (a corner)
largest_abs='$1=="v"{for(i=2;i<=4;i++){a=($i<0?-$i:$i);if(a>m)m=a}}END{printf "%.6f",m}'
corner_abs='$1=="v"{a=($2<0?-$2:$2);b=($3<0?-$3:$3);c=($4<0?-$4:$4);k=a;if(b<k)k=b;if(c<k)k=c;if(k>m)m=k}END{printf "%.6f",m}'
# Catmull-Clark moves a cube's corner v to (F + 2R + (n - 3) v) / n with n = 3 faces: F, the mean of
# its faces' centres, is v / 3 and R, the mean of its edges' midpoints, 2 v / 3, so v goes to 5 v / 9.
"$furnace" mesh subdivide "$meshes/cube.obj" --levels 1 -o "$work/cube1.obj" >/dev/null 2>&1
check "Catmull-Clark moves the cube's corners to 5/9 ($(awk "$corner_abs" "$work/cube1.obj"))" \
    test "$(awk "$corner_abs" "$work/cube1.obj")" = 0.555556
# Taubin's lambda | mu smoothing does not shrink: 5 iterations keep the size within 5 % (repeated
# lambda steps alone, Laplacian smoothing, take 30 % off this mesh).
before=$(awk "$largest_abs" "$work/cube2.obj") after=$(awk "$largest_abs" "$work/cube-smooth.obj")
check "Taubin smoothing keeps the size ($before -> $after)" awk -v a="$before" -v b="$after" 'BEGIN { exit !(b > 0.95 * a && b < 1.05 * a) }'
# QEM's error is a sum of squared distances to unit-normal planes: the largest reported must be of the
# order of the largest squared distance a kept vertex moved (to the nearest original vertex).
# (the same subdivided tetrahedron as an OBJ, whose vertices awk can read)
"$furnace" mesh subdivide "$meshes/tetrahedron.obj" --levels 3 -o "$work/tet3.obj" >/dev/null 2>&1
quadric=$(sed -nE 's/.*largest quadric error ([0-9.eE+-]+).*/\1/p' <<<"$simplify_log")
moved=$(awk 'NR==FNR{if($1=="v"){n++;x[n]=$2;y[n]=$3;z[n]=$4};next} $1=="v"{b=1e30;for(i=1;i<=n;i++){d=($2-x[i])^2+($3-y[i])^2+($4-z[i])^2;if(d<b)b=d} if(b>m)m=b}END{printf "%.6g",m}' "$work/tet3.obj" "$work/tet-s.obj")
check "QEM's largest error ($quadric) is a squared distance, within 10x of the largest squared move ($moved)" \
    awk -v q="$quadric" -v d="$moved" 'BEGIN { exit !(q > 0.1 * d && q < 10 * d) }'
rm -f "$work"/*.obj "$work"/*.ply
expect 2 "expected an action" mesh "$meshes/cube.obj" -o "$work/x.obj"
expect 2 "unknown action 'refine'" mesh refine "$meshes/cube.obj" -o "$work/x.obj"
expect 2 "simplify needs --target or --max-error" mesh simplify "$meshes/cube.obj" -o "$work/x.obj"
expect 2 "must end in .obj or .ply" mesh smooth "$meshes/cube.obj" -o "$work/x.stl"
expect 2 "invalid value 'x' for --levels" mesh subdivide "$meshes/cube.obj" --levels x -o "$work/x.obj"
expect 1 "cube.obj: Loop subdivision needs a triangle mesh" mesh subdivide "$meshes/cube.obj" --scheme loop -o "$work/x.obj"
expect 1 "cannot open mesh '.*nothing.obj'" mesh smooth "$work/nothing.obj" -o "$work/x.obj"

finish
