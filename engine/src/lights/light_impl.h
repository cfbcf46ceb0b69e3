/* Lights inside a light set: one table of functions per kind of light (one kind per file here).
 * A light carries all it needs (its description, or its primitive and material), so no light
 * needs the scene. */
#ifndef FN_LIGHT_IMPL_H
#define FN_LIGHT_IMPL_H

#include "fn_geometry.h"
#include "fn_light.h"
#include "fn_material.h"

typedef struct fn_light fn_light;

/* A parallelogram tiled by two emissive triangles: corner + u1 edge1 + u2 edge2. */
typedef struct fn_light_quad {
    fn_vec3 corner, edge1, edge2, normal;
    float area;
} fn_light_quad;

typedef struct fn_light_ops {
    const char *name;
    /* Emitted power in W per channel, for choosing lights in proportion to it. */
    fn_rgb (*power)(const fn_light *light);
    /* A sample for a receiver at ref; pdf excludes the choice of the light. False if none. */
    bool (*sample)(const fn_light *light, fn_vec3 ref, float u1, float u2, fn_light_sample *ls);
    /* Solid-angle pdf of sample producing the direction wi that reaches the light at point p with
     * unit normal n; excludes the choice of the light. NULL for delta lights. */
    float (*pdf)(const fn_light *light, fn_vec3 ref, fn_vec3 p, fn_vec3 n, fn_vec3 wi);
} fn_light_ops;

struct fn_light {
    const fn_light_ops *ops;
    fn_light_desc desc;
    /* area lights: the emissive primitive (the first of a quad's two), its shape (one of the
     * three) and its material */
    uint32_t prim;
    const fn_triangle *triangle;
    const fn_sphere *sphere;
    fn_light_quad quad;
    const fn_material *material;
    float scene_radius; /* environment: radius of the scene's bounding sphere, for its power */
};

extern const fn_light_ops fn_light_point_ops;
extern const fn_light_ops fn_light_spot_ops;
extern const fn_light_ops fn_light_environment_ops;
extern const fn_light_ops fn_light_area_triangle_ops;
extern const fn_light_ops fn_light_area_sphere_ops;
extern const fn_light_ops fn_light_area_parallelogram_ops;

/* Whether triangles t and u share an edge that is the diagonal of a parallelogram they tile exactly
 * (the fourth corner equal in floating point), facing the same way; if so, that parallelogram. */
bool fn_light_quad_from_triangles(const fn_triangle *t, const fn_triangle *u, fn_light_quad *quad);

fn_rgb fn_light_point_intensity(const fn_light_desc *light, fn_vec3 w);
fn_rgb fn_light_spot_intensity(const fn_light_desc *light, fn_vec3 w);

/* Shared by the area lights once ls->p, p_error and n are set: the direction and distance from ref
 * and the emitted radiance towards it. False when ref is the light point itself. */
bool fn_light_area_towards(const fn_light *light, fn_vec3 ref, fn_light_sample *ls);

/* The solid-angle pdf at ref of a point p (unit normal n, seen along wi) drawn uniformly by area
 * over an emitter of the given area: d^2 / (|cos theta'| area), 0 at grazing incidence. */
float fn_light_area_pdf(fn_vec3 ref, fn_vec3 p, fn_vec3 n, fn_vec3 wi, float area);

/* Shared by point and spot lights: the sample towards a point light of the given intensity. */
bool fn_light_sample_delta(const fn_light_desc *desc, fn_rgb (*intensity)(const fn_light_desc *, fn_vec3),
                           fn_vec3 ref, fn_light_sample *ls);

#endif
