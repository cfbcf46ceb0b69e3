/* The scene's insides, shared by the scene files in this folder. */
#ifndef FN_SCENE_IMPL_H
#define FN_SCENE_IMPL_H

#include "fn_implicit.h"
#include "fn_scene.h"

struct fn_scene {
    fn_context *ctx;
    char *path;
    char hash[65];
    fn_camera camera;
    bool has_camera;
    bool committed;
    fn_scene_settings settings;

    fn_material **materials;
    uint32_t nmaterials, cap_materials;

    fn_triangle *triangles;
    uint32_t *triangle_material;
    uint32_t ntriangles, cap_triangles;

    fn_sphere *spheres;
    uint32_t *sphere_material;
    uint32_t nspheres, cap_spheres;

    fn_implicit **implicits; /* owned; the surfaces view them */
    fn_surface *surfaces;
    uint32_t *surface_material;
    uint32_t nsurfaces, cap_surfaces;

    fn_prims prims;

    /* emissive primitives and the cumulative distribution of their areas */
    uint32_t *emitters;
    double *emitter_cdf;
    uint32_t nemitters;
    float emitter_area;
};

fn_status fn_scene_set_source(fn_scene *scene, const char *path, const char *hash);

#endif
