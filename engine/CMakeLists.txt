# The renderer library (C17): geometry, accelerators, integrators, materials, lights, render, image I/O.
add_library(furnace_engine STATIC
  src/core/context.c
  src/core/rng.c
  src/core/sampling.c
  src/samplers/sampler.c
  src/samplers/independent.c
  src/samplers/sobol.c
  src/samplers/zsobol.c
  src/core/atomic_file.c
  src/core/limits.c
  src/core/machine.c
  src/core/hash.c
  src/core/clock.c
  src/core/huge_alloc.c
  src/core/json.c
  src/geometry/bbox.c
  src/geometry/intersect.c
  src/camera/pinhole.c
  src/materials/material.c
  src/materials/lambert.c
  src/materials/black.c
  src/materials/mirror.c
  src/materials/dielectric.c
  src/materials/phong.c
  src/materials/ggx.c
  src/materials/conductor.c
  src/materials/rough_dielectric.c
  src/textures/texture.c
  src/textures/checker.c
  src/textures/image.c
  src/scene/scene.c
  src/scene/scene_json.c
  src/scene/mesh_import.c
  src/scene/ply_check.c
  src/lights/light.c
  src/lights/light_set.c
  src/lights/point.c
  src/lights/spot.c
  src/lights/environment.c
  src/lights/area_parallelogram.c
  src/lights/area_triangle.c
  src/lights/area_sphere.c
  src/scene/scene_json_shapes.c
  src/curves/curve.c
  src/curves/bezier.c
  src/curves/bspline.c
  src/curves/nurbs.c
  src/curves/patch.c
  src/mesh/mesh.c
  src/mesh/mesh_io.c
  src/mesh/halfedge.c
  src/mesh/mesh_op.c
  src/mesh/loop.c
  src/mesh/catmull_clark.c
  src/mesh/qem.c
  src/mesh/taubin.c
  src/implicit/implicit.c
  src/implicit/torus.c
  src/implicit/heart.c
  src/implicit/sdf.c
  src/implicit/csg.c
  src/implicit/level_set.c
  src/implicit/mesh_solid.c
  src/accel/accel.c
  src/accel/brute.c
  src/accel/bvh_binary.c
  src/accel/bvh_median.c
  src/accel/bvh_sah_build.c
  src/accel/bvh_sah.c
  src/accel/bvh_wide.c
  src/accel/kdtree.c
  src/accel/grid.c
  src/accel/embree.c
  src/integrators/integrator.c
  src/integrators/shadow_rays.c
  src/integrators/surface_hit.c
  src/integrators/path.c
  src/integrators/delta_lights.c
  src/integrators/direct.c
  src/integrators/raycast.c
  src/integrators/shadowmap.c
  src/integrators/whitted.c
  src/integrators/ao.c
  src/integrators/normal.c
  src/integrators/albedo.c
  src/render/render.c
  src/render/sample_tree.c
  src/render/checkpoint.c
  src/procedural/procedural.c
  src/image/film.c
  src/image/image.c
  src/image/oiio_bridge.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/teapot_bpt.c
)
# The Utah teapot's patches, embedded for the benchmark scenes.
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/teapot_bpt.c
  COMMAND ${CMAKE_COMMAND} -DIN=${PROJECT_SOURCE_DIR}/scenes/teapot.bpt
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/teapot_bpt.c -DNAME=fn_teapot_bpt
          -P ${PROJECT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/scenes/teapot.bpt ${PROJECT_SOURCE_DIR}/cmake/embed.cmake)
target_include_directories(furnace_engine PUBLIC include PRIVATE src)
if(FURNACE_MUTANTS)
  target_sources(furnace_engine PRIVATE ${PROJECT_SOURCE_DIR}/tests/mutants/mutant_switch.c)
endif()
target_compile_definitions(furnace_engine PRIVATE FN_VERSION_STRING="${PROJECT_VERSION}")
find_package(embree 3 REQUIRED)
target_link_libraries(furnace_engine PRIVATE embree)
target_link_libraries(furnace_engine
  PUBLIC OpenMP::OpenMP_C m
  PRIVATE PkgConfig::JANSSON PkgConfig::ASSIMP PkgConfig::OIIO PkgConfig::LIBCRYPTO)

# The engine's own white-box unit tests (tests/unit) may see its private headers; nothing else may:
# the harness and the command line build against include/ alone.
add_library(furnace_engine_whitebox INTERFACE)
target_link_libraries(furnace_engine_whitebox INTERFACE furnace_engine)
target_include_directories(furnace_engine_whitebox INTERFACE src)
