/* Ray casting: one camera ray per sample; at the first hit, the emission seen there plus the light of
 * every point and spot light, f(wo, wi) I |cos| / d^2, with hard shadows from one shadow ray per
 * light. f is the material's own eval: Blinn-Phong for "phong", albedo / pi for "diffuse", nothing
 * for mirrors and glass (see whitted). Area lights and the environment light nothing here; both are
 * seen directly. Uses no random numbers, so every sample of a pixel differs only by its position. */
#include "delta_lights.h"
#include "integrator_algo.h"

static fn_rgb raycast_radiance(const fn_integrator *integ, const fn_scene *scene, const fn_accel *accel,
                               const fn_ray *ray, fn_rng *rng, fn_path_counters *counters)
{
    (void)rng;
    fn_hit hit;
    counters->rays++;
    if (!fn_accel_closest_hit(accel, ray, &hit)) {
        return fn_scene_environment(scene, ray->dir);
    }
    fn_surface_point sp = fn_prims_surface_point(fn_scene_prims(scene), ray, &hit);
    fn_shading sh = fn_scene_shading(scene, &hit, &sp);
    const fn_material *mat = fn_scene_prim_material(scene, hit.prim);
    fn_vec3 wo = fn_neg(fn_normalize(ray->dir));
    fn_rgb le = fn_material_emitted(mat, sp.n, wo);
    if (integ->max_depth == 0) {
        return le;
    }
    fn_rgb direct = fn_delta_lights_direct(scene, accel, &sp, &sh, mat, wo, fn_shadow_ray_visibility, NULL, counters);
    return fn_rgb_add(le, direct);
}

const fn_integrator_algo fn_integrator_raycast = {
    "raycast", "first hit lit by point and spot lights, hard shadows by shadow rays",
    raycast_radiance, {{0}}, NULL, NULL};
