# The furnace library (C17) and the furnace command.
add_library(furnace_engine STATIC
  src/core/context.c
  src/core/rng.c
  src/core/sampling.c
  src/core/atomic_file.c
  src/core/limits.c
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
  src/scene/scene.c
  src/scene/scene_json.c
  src/scene/mesh_import.c
  src/scene/file_hash.c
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
  src/integrators/path.c
  src/render/render.c
  src/procedural/procedural.c
  src/bench/accel_bench.c
  src/image/film.c
  src/image/oiio_bridge.cpp
)
target_include_directories(furnace_engine PUBLIC include PRIVATE src)
target_compile_definitions(furnace_engine PRIVATE FN_VERSION_STRING="${PROJECT_VERSION}")
find_package(embree 3 REQUIRED)
target_link_libraries(furnace_engine PRIVATE embree)
target_link_libraries(furnace_engine
  PUBLIC OpenMP::OpenMP_C m
  PRIVATE PkgConfig::JANSSON PkgConfig::ASSIMP PkgConfig::OIIO PkgConfig::LIBCRYPTO)

add_executable(furnace cli/main.c cli/cmd_render.c cli/cmd_bench.c cli/cmd_trace.c)
target_link_libraries(furnace PRIVATE furnace_engine)
target_include_directories(furnace PRIVATE cli)
set_target_properties(furnace PROPERTIES LINKER_LANGUAGE CXX RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
