/* The first step of the integrators that shade one hit at a time (raycast, shadowmap, direct,
 * whitted): the closest hit of a ray, with what shading it needs. */
#ifndef FN_SURFACE_HIT_H
#define FN_SURFACE_HIT_H

#include "fn_accel.h"
#include "fn_integrator.h"
#include "fn_scene.h"

typedef struct fn_surface_hit {
    fn_hit hit;
    fn_surface_point sp;
    fn_shading sh;
    const fn_material *mat;
    fn_vec3 wo;       /* towards the ray's origin, unit length */
    fn_rgb emitted;   /* the material's emission towards wo */
} fn_surface_hit;

/* Traces the ray (counting it) and fills s at its closest hit; false when it misses. */
bool fn_trace_to_surface(const fn_scene *scene, const fn_accel *accel, const fn_ray *ray,
                         fn_path_counters *counters, fn_surface_hit *s);

#endif
