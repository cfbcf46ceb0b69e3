/* The scene's insides, shared by the scene files in this folder. */
#ifndef FN_SCENE_IMPL_H
#define FN_SCENE_IMPL_H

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
    fn_texture **textures;
    uint32_t ntextures, cap_textures;

    fn_triangle *triangles;
    uint32_t *triangle_material;
    uint32_t ntriangles, cap_triangles;
    float (*triangle_uv)[6]; /* per triangle (u, v) at v0, v1, v2; NULL until a triangle has any */
    uint32_t cap_triangle_uv;

    fn_sphere *spheres;
    uint32_t *sphere_material;
    uint32_t nspheres, cap_spheres;

    fn_prims prims;

    /* emissive primitives and their total area */
    uint32_t nemitters;
    float emitter_area;

    /* declared lights, then one area light per emissive primitive (src/lights/) */
    fn_light_desc *declared_lights;
    uint32_t ndeclared_lights, cap_declared_lights;
    struct fn_light *lights;
    uint32_t nlights;
    uint32_t *light_of_prim; /* light index of each primitive, UINT32_MAX if it does not emit */
    double *light_cdf;       /* cumulative share of the total power */
    float *light_pmf;
    double light_power;
    uint32_t environment; /* light index of the environment, UINT32_MAX if none */
};

fn_status fn_scene_set_source(fn_scene *scene, const char *path, const char *hash);
/* Builds the light list and the power distribution (src/lights/light.c). */
fn_status fn_scene_build_lights(fn_scene *scene);

#endif
