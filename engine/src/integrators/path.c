/* Path tracing of the rendering equation. At every vertex, direct light by next-event estimation
 * (a point chosen uniformly by area over all emitters, converted to solid angle by
 * cos theta cos theta' / r^2, and a shadow ray); indirect light by sampling the BSDF (cosine-weighted
 * hemisphere for Lambert); Russian roulette from the third bounce, dividing by the survival
 * probability so the estimator stays unbiased. Emitters hit by bounce rays are not counted again,
 * next-event estimation having accounted for them, except after a delta bounce (mirror, smooth
 * glass), which light sampling cannot follow. */
#include "fn_sampling.h"
#include "integrator_algo.h"

/* The shadow ray stops this fraction short of the light point (pbrt's ShadowEpsilon): both ends
 * are already offset by their error bounds, this keeps the light's own surface out of the test. */
#define SHADOW_EPSILON 1e-4f
#define RR_START_DEPTH 3

/* The deliberate errors that scale a colour (fn_fault): albedo 2 % low, emission 1 % high. */
static fn_rgb fault_scale(const fn_integrator *integ, fn_fault which, fn_rgb c)
{
    if (integ->fault != which) {
        return c;
    }
    return fn_rgb_scale(c, which == FN_FAULT_ALBEDO_LOW ? 0.98f : 1.01f);
}

static fn_rgb direct_light(const fn_integrator *integ, const fn_scene *scene, const fn_accel *accel,
                           const fn_surface_point *sp, const fn_material *mat, fn_vec3 wo, fn_rng *rng,
                           fn_path_counters *counters)
{
    const fn_rgb black = fn_rgb3(0.0f, 0.0f, 0.0f);
    float u0 = fn_rng_float(rng), u1 = fn_rng_float(rng), u2 = fn_rng_float(rng);
    fn_light_sample ls;
    if (!fn_scene_sample_emitter(scene, u0, u1, u2, &ls)) {
        return black;
    }
    fn_vec3 to_light = fn_sub(ls.p, sp->p);
    float dist2 = fn_dot(to_light, to_light);
    if (!(dist2 > 0.0f)) {
        return black;
    }
    fn_vec3 wi = fn_scale(to_light, 1.0f / sqrtf(dist2));
    fn_rgb le = fault_scale(integ, FN_FAULT_EMISSION_HIGH,
                            fn_material_emitted(fn_scene_prim_material(scene, ls.prim), ls.n, fn_neg(wi)));
    fn_shading sh = {sp->p, sp->n};
    fn_rgb f = fault_scale(integ, FN_FAULT_ALBEDO_LOW, fn_material_eval(mat, &sh, wo, wi));
    if (fn_rgb_is_black(le) || fn_rgb_is_black(f)) {
        return black;
    }
    float cos_surface = integ->fault == FN_FAULT_NO_SURFACE_COSINE ? 1.0f : fabsf(fn_dot(sp->n, wi));
    float cos_light = integ->fault == FN_FAULT_NO_LIGHT_COSINE ? 1.0f : fabsf(fn_dot(ls.n, wi));
    float g = cos_surface * cos_light / dist2;

    fn_surface_point light_sp = {ls.p, ls.n, ls.p_error};
    fn_vec3 from = fn_offset_origin(sp, wi);
    fn_vec3 to = fn_offset_origin(&light_sp, fn_neg(wi));
    fn_ray shadow = {from, fn_sub(to, from), 0.0f, 1.0f - SHADOW_EPSILON};
    counters->rays++;
    if (fn_accel_any_hit(accel, &shadow)) {
        return black;
    }
    return fn_rgb_scale(fn_rgb_mul(f, le), g / ls.pdf_area);
}

static fn_rgb path_radiance(const fn_integrator *integ, const fn_scene *scene, const fn_accel *accel,
                            const fn_ray *camera_ray, fn_rng *rng, fn_path_counters *counters)
{
    const fn_prims *prims = fn_scene_prims(scene);
    fn_rgb radiance = fn_rgb3(0.0f, 0.0f, 0.0f);
    fn_rgb throughput = fn_rgb3(1.0f, 1.0f, 1.0f);
    fn_ray ray = *camera_ray;
    bool count_emission = true; /* the camera ray, and rays leaving a delta lobe */
    for (uint32_t depth = 0;; ++depth) {
        fn_hit hit;
        counters->rays++;
        if (!fn_accel_closest_hit(accel, &ray, &hit)) {
            break; /* no environment light yet: the background is black */
        }
        fn_surface_point sp = fn_prims_surface_point(prims, &ray, &hit);
        const fn_material *mat = fn_scene_prim_material(scene, hit.prim);
        fn_vec3 wo = fn_neg(fn_normalize(ray.dir));
        if (count_emission) {
            fn_rgb le = fault_scale(integ, FN_FAULT_EMISSION_HIGH, fn_material_emitted(mat, sp.n, wo));
            radiance = fn_rgb_add(radiance, fn_rgb_mul(throughput, le));
        }
        if (depth >= integ->max_depth) {
            break;
        }
        if (!fn_material_is_specular(mat)) {
            fn_rgb direct = direct_light(integ, scene, accel, &sp, mat, wo, rng, counters);
            radiance = fn_rgb_add(radiance, fn_rgb_mul(throughput, direct));
        }

        float uc = fn_rng_float(rng), u1 = fn_rng_float(rng), u2 = fn_rng_float(rng);
        fn_bsdf_sample bs;
        fn_shading sh = {sp.p, sp.n};
        if (!fn_material_sample(mat, &sh, wo, uc, u1, u2, &bs)) {
            break;
        }
        throughput = fn_rgb_mul(throughput, bs.weight);
        if (!bs.delta) {
            throughput = fault_scale(integ, FN_FAULT_ALBEDO_LOW, throughput);
        } else if (integ->fault == FN_FAULT_SWAPPED_FRESNEL && bs.pdf > 0.0f && bs.pdf < 1.0f) {
            /* Glass picks a lobe with probability F or 1 - F: swapping F and 1 - F reweights the
             * chosen lobe by (1 - pdf) / pdf. A mirror (pdf 1) and total internal reflection stay. */
            throughput = fn_rgb_scale(throughput, (1.0f - bs.pdf) / bs.pdf);
        }
        count_emission = bs.delta;
        float u_rr = fn_rng_float(rng);
        if (depth + 1 >= RR_START_DEPTH) {
            float survive = fminf(1.0f, fn_rgb_max(throughput));
            if (!(u_rr < survive)) {
                break;
            }
            if (integ->fault != FN_FAULT_NO_RR_DIVISION) {
                throughput = fn_rgb_scale(throughput, 1.0f / survive);
            }
        }
        ray = (fn_ray){fn_offset_origin(&sp, bs.wi), bs.wi, 0.0f, INFINITY};
    }
    return radiance;
}

const fn_integrator_algo fn_integrator_path = {"path", path_radiance};
