/* Whitted ray tracing (Whitted 1980, "An improved illumination model for shaded display"): at a
 * mirror or smooth glass surface the ray splits into its perfect reflection and refraction, each
 * traced recursively and weighted by the material's own lobe weights (the dielectric's exact Fresnel
 * reflectance F and transmittance (1 - F) / eta^2, total internal reflection included; a mirror's
 * tint); every other surface ends the recursion with raycast's direct light from point and spot
 * lights through shadow rays, plus its emission. Emitters and the environment are seen directly
 * and through any chain of specular bounces. No random numbers: the image is exact per ray.
 *
 * Lobes are enumerated, not sampled: a specular material's sample() picks its lobe by uc against
 * the lobe probability, so uc = 0 and uc just below 1 give both lobes (the same one twice when there
 * is only one, as for a mirror or under total internal reflection), and weight * pdf is the lobe's
 * expected contribution. Rough materials (conductor, rough dielectric) are not specular and are
 * shaded like diffuse ones.
 *
 * Depth: max_depth counts bounces as in path: the camera ray's hit is at depth 0, and a surface at
 * depth max_depth shows only its emission. Branches whose throughput falls below MIN_THROUGHPUT are
 * dropped (Hall and Greenberg 1983's adaptive depth control), so glass cannot branch 2^depth times. */
#include "delta_lights.h"
#include "integrator_algo.h"

#define MIN_THROUGHPUT 1e-4f
#define UC_LAST_LOBE 0x1.fffffep-1f /* the largest float below 1 */

static fn_rgb trace(const fn_integrator *integ, const fn_scene *scene, const fn_accel *accel, const fn_ray *ray,
                    uint32_t depth, float throughput, fn_path_counters *counters)
{
    fn_hit hit;
    counters->rays++;
    if (!fn_accel_closest_hit(accel, ray, &hit)) {
        return fn_scene_environment(scene, ray->dir);
    }
    fn_surface_point sp = fn_prims_surface_point(fn_scene_prims(scene), ray, &hit);
    fn_shading sh = fn_scene_shading(scene, &hit, &sp);
    const fn_material *mat = fn_scene_prim_material(scene, hit.prim);
    fn_vec3 wo = fn_neg(fn_normalize(ray->dir));
    fn_rgb radiance = fn_material_emitted(mat, sp.n, wo);
    if (depth >= integ->max_depth) {
        return radiance;
    }
    if (!fn_material_is_specular(mat)) {
        fn_rgb direct =
            fn_delta_lights_direct(scene, accel, &sp, &sh, mat, wo, fn_shadow_ray_visibility, NULL, counters);
        return fn_rgb_add(radiance, direct);
    }
    fn_bsdf_sample lobes[2];
    int nlobes = 0;
    if (fn_material_sample(mat, &sh, wo, 0.0f, 0.5f, 0.5f, &lobes[0])) {
        nlobes = 1;
    }
    if (fn_material_sample(mat, &sh, wo, UC_LAST_LOBE, 0.5f, 0.5f, &lobes[nlobes])) {
        bool same = nlobes == 1 && fn_dot(lobes[0].wi, lobes[1].wi) > 1.0f - 1e-6f;
        nlobes += !same;
    }
    for (int k = 0; k < nlobes; ++k) {
        fn_rgb weight = fn_rgb_scale(lobes[k].weight, lobes[k].pdf);
        float child = throughput * fn_rgb_max(weight);
        if (!(child >= MIN_THROUGHPUT)) {
            continue;
        }
        fn_ray next = {fn_offset_origin(&sp, lobes[k].wi), lobes[k].wi, 0.0f, INFINITY};
        fn_rgb li = trace(integ, scene, accel, &next, depth + 1, child, counters);
        radiance = fn_rgb_add(radiance, fn_rgb_mul(weight, li));
    }
    return radiance;
}

static fn_rgb whitted_radiance(const fn_integrator *integ, const fn_scene *scene, const fn_accel *accel,
                               const fn_ray *ray, fn_rng *rng, fn_path_counters *counters)
{
    (void)rng;
    return trace(integ, scene, accel, ray, 0, 1.0f, counters);
}

const fn_integrator_algo fn_integrator_whitted = {
    "whitted", "recursive mirror reflection and Fresnel refraction, raycast's light elsewhere",
    whitted_radiance, {{0}}, NULL, NULL};
