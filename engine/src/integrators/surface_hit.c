/* The closest hit of a ray with its shading frame, material and emission (surface_hit.h). */
#include "surface_hit.h"

bool fn_trace_to_surface(const fn_scene *scene, const fn_accel *accel, const fn_ray *ray,
                         fn_path_counters *counters, fn_surface_hit *s)
{
    counters->rays++;
    if (!fn_accel_closest_hit(accel, ray, &s->hit)) {
        return false;
    }
    s->sp = fn_prims_surface_point(fn_scene_prims(scene), ray, &s->hit);
    s->sh = fn_scene_shading(scene, &s->hit, &s->sp);
    s->mat = fn_scene_prim_material(scene, s->hit.prim);
    s->wo = fn_neg(fn_normalize(ray->dir));
    s->emitted = fn_material_emitted(s->mat, s->sp.n, s->wo);
    return true;
}
