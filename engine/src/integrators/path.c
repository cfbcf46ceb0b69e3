/* Path tracing of the rendering equation, in the textbook's steps, each registered under its own
 * name so that the harness can compare their cost and noise (all converge to the same image):
 *
 *   path-uniform     directions uniform over the hemisphere on wo's side (the sphere for materials
 *                    that transmit); light is found only by hitting it; paths end at max_depth.
 *   path-uniform-rr  the same with Russian roulette.
 *   path-nee         BSDF importance sampling (cosine-weighted for Lambert) and next-event
 *                    estimation: one light chosen by power, one point on it, a shadow ray;
 *                    emitters hit by bounce rays are then not counted again, except after a delta
 *                    bounce, which light sampling cannot follow. Russian roulette.
 *   path-mis, path   both strategies for every vertex, weighted by the power heuristic (Veach 1997):
 *                    w_light = p_light^2 / (p_light^2 + p_bsdf^2) and the converse. Russian roulette.
 *
 * Russian roulette starts at the third bounce with survival probability min(1, sqrt(max
 * throughput)), as Cycles', and divides by it, so the estimator stays unbiased. The square root
 * keeps more of the long paths that carry caustics and indirect light into dark corners: measured at
 * equal time (64 spp, 3 seeds) it is 12 % more efficient than min(1, max throughput) on the Cornell
 * box and 35-39 % on the spheres and glossy boxes (docs/samplers.md). The roulette follows only a
 * bounce off a diffuse lobe (bs.diffuse; with path-uniform-rr, every bounce). After a mirror, glass
 * or glossy bounce, what the ray finds is often a caustic, a rare bright path, and a roulette there
 * turned it into a rarer, brighter one (1 / survival): the fireflies that dominated the spheres and
 * glossy boxes' error. Without it their relMSE at equal spp is 38-39 % lower for 4-9 % more rays
 * (docs/integrators.md). Delta lights (point, spot) have no MIS. */
#include "fn_mutant.h"
#include "fn_sampling.h"
#include "integrator_algo.h"
#include "shadow_rays.h"

#define RR_START_DEPTH 3

/* A mutant that scales a colour (fn_mutant.h): c unless that mutant is active. */
static fn_rgb mutant_scale(bool active, float scale, fn_rgb c) { return active ? fn_rgb_scale(c, scale) : c; }

typedef struct path_variant {
    bool uniform; /* uniform directions instead of BSDF importance sampling */
    bool rr;
    bool nee;
    bool mis;
} path_variant;


/* Next-event estimation at one vertex, MIS-weighted against BSDF sampling when asked. */
static fn_rgb direct_light(const path_variant *v, const fn_scene *scene,
                           const fn_accel *accel, const fn_surface_point *sp, const fn_shading *sh,
                           const fn_material *mat, fn_vec3 wo, uint32_t vertex, fn_sampler_stream *samples,
                           fn_path_counters *counters)
{
    const fn_rgb black = fn_rgb3(0.0f, 0.0f, 0.0f);
    float u0 = fn_sample_1d(samples, FN_DIM_LIGHT_CHOICE, vertex), u[2];
    fn_sample_2d(samples, FN_DIM_LIGHT_POINT, vertex, u);
    fn_light_sample ls;
    if (!fn_light_set_sample(fn_scene_lights(scene), sp->p, u0, u[0], u[1], &ls)) {
        return black;
    }
    fn_rgb f = mutant_scale(FN_MUTANT(albedo_low), 0.98f, fn_material_eval(mat, sh, wo, ls.wi));
    ls.li = mutant_scale(FN_MUTANT(emission_high), 1.01f, ls.li);
    if (fn_rgb_is_black(f)) {
        return black;
    }
    float cos_surface = FN_MUTANT(no_surface_cosine) ? 1.0f : fabsf(fn_dot(sp->n, ls.wi));
    float cos_light_fix = 1.0f;
    if (FN_MUTANT(no_light_cosine) && !ls.delta && !isinf(ls.dist)) {
        /* the pdf holds 1 / |cos theta'|: undoing it drops the emitter's cosine */
        cos_light_fix = 1.0f / fabsf(fn_dot(ls.n, ls.wi));
    }
    if (!fn_light_sample_unoccluded(accel, sp, &ls, counters)) {
        return black;
    }
    float weight = 1.0f;
    if (v->mis && !ls.delta) {
        weight = fn_power_heuristic(ls.pdf, fn_material_pdf(mat, sh, wo, ls.wi));
    }
    return fn_rgb_scale(fn_rgb_mul(f, ls.li), weight * cos_surface * cos_light_fix / ls.pdf);
}

/* A direction uniform over wo's hemisphere (or the sphere), weighted f |cos| / pdf. */
static bool sample_uniform(const fn_material *mat, const fn_shading *sh, fn_vec3 wo, float u1, float u2,
                           fn_bsdf_sample *bs)
{
    bool sphere = fn_material_transmits(mat);
    fn_vec3 side = fn_dot(sh->n, wo) < 0.0f ? fn_neg(sh->n) : sh->n;
    fn_vec3 local = sphere ? fn_sample_uniform_sphere(u1, u2) : fn_sample_uniform_hemisphere(u1, u2);
    bs->wi = fn_local_to_world(local, side);
    bs->pdf = sphere ? 1.0f / (4.0f * FN_PI) : 1.0f / (2.0f * FN_PI);
    bs->delta = false;
    bs->diffuse = true; /* the textbook's roulette: after every bounce */
    bs->weight = fn_rgb_scale(fn_material_eval(mat, sh, wo, bs->wi), fabsf(fn_dot(sh->n, bs->wi)) / bs->pdf);
    return true;
}

static fn_rgb trace(const fn_integrator *integ, const path_variant *v, const fn_scene *scene,
                    const fn_accel *accel, const fn_ray *camera_ray, fn_sampler_stream *samples,
                    fn_path_counters *counters)
{
    const fn_prims *prims = fn_scene_prims(scene);
    const fn_light_set *lights = fn_scene_lights(scene);
    fn_rgb radiance = fn_rgb3(0.0f, 0.0f, 0.0f);
    fn_rgb throughput = fn_rgb3(1.0f, 1.0f, 1.0f);
    fn_ray ray = *camera_ray;
    /* How emission found by this ray is weighted: 1 for the camera ray, after a delta bounce and
     * without light sampling; the MIS weight of the BSDF sample with MIS; 0 with plain NEE. */
    bool previous_delta = true;
    float previous_pdf = 0.0f;
    fn_vec3 previous_p = ray.org;
    for (uint32_t depth = 0;; ++depth) {
        fn_hit hit;
        counters->rays++;
        bool found = fn_accel_closest_hit(accel, &ray, &hit);
        fn_vec3 wo = fn_neg(fn_normalize(ray.dir));
        fn_surface_point sp;
        fn_rgb le;
        float light_pdf = 0.0f;
        if (found) {
            sp = fn_prims_surface_point(prims, &ray, &hit);
            le = fn_material_emitted(fn_scene_prim_material(scene, hit.prim), sp.n, wo);
            if (v->mis && !previous_delta && !fn_rgb_is_black(le)) {
                light_pdf = fn_light_set_pdf_prim(lights, previous_p, hit.prim, sp.p, sp.n, fn_neg(wo));
            }
        } else {
            le = fn_light_set_environment_radiance(lights, ray.dir);
            if (v->mis && !previous_delta && !fn_rgb_is_black(le)) {
                light_pdf = fn_light_set_environment_pdf(lights, fn_neg(wo));
            }
        }
        le = mutant_scale(FN_MUTANT(emission_high), 1.01f, le);
        if (!fn_rgb_is_black(le)) {
            float w = 1.0f;
            if (!previous_delta && v->nee) {
                w = v->mis ? fn_power_heuristic(previous_pdf, light_pdf) : 0.0f;
            }
            radiance = fn_rgb_add(radiance, fn_rgb_scale(fn_rgb_mul(throughput, le), w));
        }
        if (!found || depth >= integ->max_depth) {
            break;
        }
        const fn_material *mat = fn_scene_prim_material(scene, hit.prim);
        fn_shading sh = fn_scene_shading(scene, &hit, &sp);
        if (v->nee && !fn_material_is_specular(mat)) {
            fn_rgb direct = direct_light(v, scene, accel, &sp, &sh, mat, wo, depth, samples, counters);
            radiance = fn_rgb_add(radiance, fn_rgb_mul(throughput, direct));
        }

        float uc = fn_sample_1d(samples, FN_DIM_BSDF_LOBE, depth), u[2];
        fn_sample_2d(samples, FN_DIM_BSDF_DIRECTION, depth, u);
        fn_bsdf_sample bs;
        bool ok = v->uniform && !fn_material_is_specular(mat) ? sample_uniform(mat, &sh, wo, u[0], u[1], &bs)
                                                              : fn_material_sample(mat, &sh, wo, uc, u[0], u[1], &bs);
        if (!ok || fn_rgb_is_black(bs.weight)) {
            break;
        }
        throughput = fn_rgb_mul(throughput, bs.weight);
        if (!bs.delta) {
            throughput = mutant_scale(FN_MUTANT(albedo_low), 0.98f, throughput);
        } else if (FN_MUTANT(swapped_fresnel) && bs.pdf > 0.0f && bs.pdf < 1.0f) {
            /* Glass picks a lobe with probability F or 1 - F: swapping F and 1 - F reweights the
             * chosen lobe by (1 - pdf) / pdf. A mirror (pdf 1) and total internal reflection stay. */
            throughput = fn_rgb_scale(throughput, (1.0f - bs.pdf) / bs.pdf);
        }
        previous_delta = bs.delta;
        previous_pdf = bs.pdf;
        previous_p = sp.p;
        float u_rr = fn_sample_1d(samples, FN_DIM_ROULETTE, depth);
        if (v->rr && depth + 1 >= RR_START_DEPTH && bs.diffuse) {
            float survive = fminf(1.0f, sqrtf(fn_rgb_max(throughput)));
            if (!(u_rr < survive)) {
                break;
            }
            if (!FN_MUTANT(no_rr_division)) {
                throughput = fn_rgb_scale(throughput, 1.0f / survive);
            }
        }
        ray = (fn_ray){fn_offset_origin(&sp, bs.wi), bs.wi, 0.0f, INFINITY};
    }
    return radiance;
}

#define PATH_VARIANT(fn, ...)                                                                                    \
    static fn_rgb fn(const fn_integrator *integ, const fn_scene *scene, const fn_accel *accel, const fn_ray *ray, \
                     fn_sampler_stream *samples, fn_path_counters *counters)                                     \
    {                                                                                                            \
        static const path_variant v = {__VA_ARGS__};                                                             \
        return trace(integ, &v, scene, accel, ray, samples, counters);                                           \
    }

PATH_VARIANT(radiance_uniform, .uniform = true)
PATH_VARIANT(radiance_uniform_rr, .uniform = true, .rr = true)
PATH_VARIANT(radiance_nee, .rr = true, .nee = true)
PATH_VARIANT(radiance_mis, .rr = true, .nee = true, .mis = true)

const fn_integrator_algo fn_integrator_path_uniform = {
    .name = "path-uniform",
    .summary = "uniform hemisphere sampling; light only by hitting it",
    .radiance = radiance_uniform,
};
const fn_integrator_algo fn_integrator_path_uniform_rr = {
    .name = "path-uniform-rr",
    .summary = "path-uniform with Russian roulette",
    .radiance = radiance_uniform_rr,
};
const fn_integrator_algo fn_integrator_path_nee = {
    .name = "path-nee",
    .summary = "BSDF sampling plus light sampling (next-event estimation), Russian roulette",
    .radiance = radiance_nee,
};
const fn_integrator_algo fn_integrator_path_mis = {
    .name = "path-mis",
    .summary = "BSDF and light sampling combined by MIS (power heuristic), Russian roulette",
    .radiance = radiance_mis,
};
const fn_integrator_algo fn_integrator_path = {
    .name = "path",
    .summary = "the default path tracer: path-mis",
    .radiance = radiance_mis,
};
