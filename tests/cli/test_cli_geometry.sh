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
log=$("$furnace" mesh simplify "$work/tet3.ply" --target 64 -o "$work/tet-s.obj" 2>&1)
check "mesh simplify: $log" grep -Eq "tet-s.obj: [0-9]+ vertices, [0-9]+ edges, (63|64) faces .*closed manifold" <<<"$log"
log=$("$furnace" mesh smooth "$work/cube2.obj" --iterations 5 -o "$work/cube-smooth.obj" 2>&1)
check "mesh smooth keeps counts: $log" grep -q "cube-smooth.obj: 98 vertices, 192 edges, 96 faces" <<<"$log"
rm -f "$work"/*.obj "$work"/*.ply
expect 2 "expected an action" mesh "$meshes/cube.obj" -o "$work/x.obj"
expect 2 "unknown action 'refine'" mesh refine "$meshes/cube.obj" -o "$work/x.obj"
expect 2 "simplify needs --target or --max-error" mesh simplify "$meshes/cube.obj" -o "$work/x.obj"
expect 2 "must end in .obj or .ply" mesh smooth "$meshes/cube.obj" -o "$work/x.stl"
expect 2 "invalid value 'x' for --levels" mesh subdivide "$meshes/cube.obj" --levels x -o "$work/x.obj"
expect 1 "cube.obj: Loop subdivision needs a triangle mesh" mesh subdivide "$meshes/cube.obj" --scheme loop -o "$work/x.obj"
expect 1 "cannot open mesh '.*nothing.obj'" mesh smooth "$work/nothing.obj" -o "$work/x.obj"

finish
