/* The light set: the declared lights, one area light per emissive primitive, the choice of a light,
 * and the pdfs that multiple importance sampling needs for directions found by BSDF sampling.
 *
 * The choice: the environment (a scene has at most one) takes half of the choices when there are
 * other lights, which share the other half in proportion to their power, as pbrt-v4's BVH light
 * sampler shares between its infinite lights and the rest.
 * An environment's power is only an estimate from the scene's radius (environment.c) and grows with
 * it, so by power alone a large floor under a sky gave a 2 x 2 lamp 13 % of the choices: the lamp's
 * glossy reflections then came mostly from rare light samples weighted 7.7 x, and 0.34 % of the
 * rough metal spheres' pixels failed their gate at 64 spp with the per-pixel variance 2-3 x higher
 * (scenes/rough-metal-spheres.json, measured 2026-12-22; with the fixed share 0.002 % fail). */
#include <stdlib.h>

#include "fn_light_set.h"
#include "light_impl.h"
#include "fn_mutant.h"

struct fn_light_set {
    fn_context *ctx;
    bool committed;
    fn_light_desc *declared;
    uint32_t ndeclared, cap_declared;
    /* after commit: the declared lights, then the area lights */
    fn_light *lights;
    uint32_t nlights;
    uint32_t nprims;
    uint32_t *light_of_prim; /* light index of each primitive, UINT32_MAX if it does not emit */
    double *cdf;             /* cumulative share of the total power */
    float *pmf;
    double power;
    uint32_t environment; /* light index of the environment, UINT32_MAX if none */
};

fn_status fn_light_set_create(fn_context *ctx, fn_light_set **out)
{
    *out = NULL;
    fn_light_set *set = calloc(1, sizeof *set);
    if (!set) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory creating a light set");
    }
    set->ctx = ctx;
    set->environment = UINT32_MAX;
    *out = set;
    return FN_OK;
}

void fn_light_set_release(fn_light_set *set)
{
    if (!set) {
        return;
    }
    free(set->declared);
    free(set->lights);
    free(set->light_of_prim);
    free(set->cdf);
    free(set->pmf);
    free(set);
}

static bool rgb_valid(fn_rgb c)
{
    return isfinite(c.r) && isfinite(c.g) && isfinite(c.b) && c.r >= 0.0f && c.g >= 0.0f && c.b >= 0.0f;
}

static fn_status check_declared(const fn_light_set *set, const fn_light_desc *l)
{
    switch (l->kind) {
    case FN_LIGHT_POINT:
    case FN_LIGHT_SPOT:
        if (!fn_vec3_is_finite(l->position)) {
            return fn_fail(set->ctx, FN_ERROR_INPUT, "light position is not finite");
        }
        if (!rgb_valid(l->intensity)) {
            return fn_fail(set->ctx, FN_ERROR_INPUT, "light intensity must be finite and non-negative");
        }
        if (l->kind == FN_LIGHT_SPOT) {
            if (!fn_vec3_is_finite(l->direction) || !(fn_length(l->direction) > 0.0f)) {
                return fn_fail(set->ctx, FN_ERROR_INPUT, "spot light direction must be a finite non-zero vector");
            }
            if (!(l->spot_size > 0.0f && l->spot_size <= 180.0f)) {
                return fn_fail(set->ctx, FN_ERROR_INPUT, "spot_size must be in (0, 180] degrees");
            }
            if (!(l->spot_blend >= 0.0f && l->spot_blend <= 1.0f)) {
                return fn_fail(set->ctx, FN_ERROR_INPUT, "spot_blend must be in [0, 1]");
            }
        }
        return FN_OK;
    case FN_LIGHT_ENVIRONMENT:
        if (!rgb_valid(l->radiance)) {
            return fn_fail(set->ctx, FN_ERROR_INPUT, "environment radiance must be finite and non-negative");
        }
        for (uint32_t i = 0; i < set->ndeclared; ++i) {
            if (set->declared[i].kind == FN_LIGHT_ENVIRONMENT) {
                return fn_fail(set->ctx, FN_ERROR_INPUT, "a scene has at most one environment");
            }
        }
        return FN_OK;
    default:
        return fn_fail(set->ctx, FN_ERROR_INPUT, "area lights come from emissive materials, not from lights");
    }
}

fn_status fn_light_set_add(fn_light_set *set, const fn_light_desc *light)
{
    if (set->committed) {
        return fn_fail(set->ctx, FN_ERROR_INPUT, "lights cannot be added after commit");
    }
    fn_status st = check_declared(set, light);
    if (st != FN_OK) {
        return st;
    }
    if (set->ndeclared == set->cap_declared) {
        uint32_t cap = set->cap_declared ? 2 * set->cap_declared : 8;
        fn_light_desc *p = set->cap_declared <= UINT32_MAX / 2 ? realloc(set->declared, (size_t)cap * sizeof *p) : NULL;
        if (!p) {
            return fn_fail(set->ctx, FN_ERROR_MEMORY, "out of memory adding a light");
        }
        set->declared = p;
        set->cap_declared = cap;
    }
    set->declared[set->ndeclared++] = *light;
    return FN_OK;
}

static const fn_light_ops *ops_of(fn_light_kind kind)
{
    switch (kind) {
    case FN_LIGHT_POINT:
        return &fn_light_point_ops;
    case FN_LIGHT_SPOT:
        return &fn_light_spot_ops;
    case FN_LIGHT_ENVIRONMENT:
        return &fn_light_environment_ops;
    default:
        return NULL;
    }
}

static float mean3(fn_rgb c) { return (c.r + c.g + c.b) / 3.0f; }

fn_status fn_light_set_commit(fn_light_set *set, const fn_prims *prims, fn_prim_material_fn material_of,
                              const void *user)
{
    if (set->committed) {
        return fn_fail(set->ctx, FN_ERROR_INPUT, "light set is already committed");
    }
    /* after a failed commit, a second one starts afresh */
    free(set->light_of_prim), free(set->lights), free(set->cdf), free(set->pmf);
    set->light_of_prim = NULL, set->lights = NULL, set->cdf = NULL, set->pmf = NULL;
    set->nlights = set->nprims = 0;
    set->environment = UINT32_MAX;
    uint32_t nprims = fn_prims_count(prims), nshapes = prims->ntriangles + prims->nspheres, nemissive = 0;
    for (uint32_t i = 0; i < nprims; ++i) {
        if (fn_material_is_emissive(material_of(user, i))) {
            if (i >= nshapes) {
                return fn_fail(set->ctx, FN_ERROR_INPUT,
                               "implicit surfaces cannot emit (they are not sampled as lights)");
            }
            nemissive++;
        }
    }
    uint32_t n = set->ndeclared + nemissive;
    set->light_of_prim = malloc((size_t)(nprims ? nprims : 1) * sizeof *set->light_of_prim);
    set->lights = calloc(n ? n : 1, sizeof *set->lights);
    set->cdf = malloc((size_t)(n ? n : 1) * sizeof *set->cdf);
    set->pmf = malloc((size_t)(n ? n : 1) * sizeof *set->pmf);
    if (!set->light_of_prim || !set->lights || !set->cdf || !set->pmf) {
        return fn_fail(set->ctx, FN_ERROR_MEMORY, "out of memory listing %u lights", n);
    }
    fn_bbox bounds = fn_bbox_empty();
    for (uint32_t i = 0; i < nprims; ++i) {
        bounds = fn_bbox_union(bounds, fn_prims_bounds_of(prims, i));
    }
    float radius = nprims ? 0.5f * fn_length(fn_sub(bounds.hi, bounds.lo)) : 1.0f;
    uint32_t k = 0;
    for (uint32_t i = 0; i < set->ndeclared; ++i, ++k) {
        set->lights[k] = (fn_light){.ops = ops_of(set->declared[i].kind), .desc = set->declared[i],
                                    .prim = UINT32_MAX, .scene_radius = radius};
        if (set->declared[i].kind == FN_LIGHT_ENVIRONMENT) {
            set->environment = k;
        }
    }
    for (uint32_t i = 0; i < nprims; ++i) {
        set->light_of_prim[i] = UINT32_MAX;
        const fn_material *m = material_of(user, i);
        if (!fn_material_is_emissive(m)) {
            continue;
        }
        bool triangle = i < prims->ntriangles;
        set->lights[k] = (fn_light){
            .ops = triangle ? &fn_light_area_triangle_ops : &fn_light_area_sphere_ops,
            .desc = {.kind = FN_LIGHT_AREA},
            .prim = i,
            .triangle = triangle ? &prims->triangles[i] : NULL,
            .sphere = triangle ? NULL : &prims->spheres[i - prims->ntriangles],
            .material = m,
            .scene_radius = radius,
        };
        set->light_of_prim[i] = k;
        /* a quad arrives as two consecutive triangles: one light, so that its 2D points stay
         * stratified (the second triangle is skipped here, its light_of_prim set) */
        if (triangle && i + 1 < prims->ntriangles && material_of(user, i + 1) == m &&
            fn_light_quad_from_triangles(&prims->triangles[i], &prims->triangles[i + 1], &set->lights[k].quad)) {
            set->lights[k].ops = &fn_light_area_parallelogram_ops;
            set->light_of_prim[++i] = k;
        }
        k++;
    }
    set->nlights = n = k;
    set->nprims = nprims;
    /* each light's weight, its power, into cdf; then the environment's replaced and summed up */
    double placed_power = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        set->cdf[i] = mean3(set->lights[i].ops->power(&set->lights[i]));
        placed_power += set->lights[i].desc.kind != FN_LIGHT_ENVIRONMENT ? set->cdf[i] : 0.0;
    }
    double total = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        if (set->lights[i].desc.kind == FN_LIGHT_ENVIRONMENT && set->cdf[i] > 0.0 && placed_power > 0.0) {
            set->cdf[i] = placed_power; /* a share equal to all the placed lights' together */
        }
        total += set->cdf[i];
        set->cdf[i] = total;
    }
    for (uint32_t i = n; i-- > 0;) { /* backwards: each pmf needs the unnormalised entry before it */
        double prev = i ? set->cdf[i - 1] : 0.0;
        set->pmf[i] = total > 0.0 ? (float)((set->cdf[i] - prev) / total) : 0.0f;
        set->cdf[i] = total > 0.0 ? set->cdf[i] / total : 0.0;
    }
    set->power = total;
    set->committed = true;
    return FN_OK;
}

uint32_t fn_light_set_count(const fn_light_set *set) { return set->nlights; }

fn_light_kind fn_light_set_kind(const fn_light_set *set, uint32_t light) { return set->lights[light].desc.kind; }

const fn_light_desc *fn_light_set_desc(const fn_light_set *set, uint32_t light) { return &set->lights[light].desc; }

float fn_light_set_pmf(const fn_light_set *set, uint32_t light) { return set->pmf[light]; }

uint32_t fn_light_set_choose(const fn_light_set *set, float u, float *pmf)
{
    if (!(set->power > 0.0)) {
        return UINT32_MAX;
    }
    /* the first light whose cumulative share reaches u; zero-power lights are never chosen */
    uint32_t lo = 0, hi = set->nlights - 1;
    if (FN_MUTANT(light_choice_uniform)) { /* every light equally often, the pmf still by power */
        lo = hi = (uint32_t)fminf((float)(set->nlights - 1), u * (float)set->nlights);
    }
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (set->cdf[mid] <= (double)u) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    *pmf = set->pmf[lo];
    return lo;
}

bool fn_light_set_sample(const fn_light_set *set, fn_vec3 ref, float u0, float u1, float u2, fn_light_sample *ls)
{
    float pmf;
    uint32_t chosen = fn_light_set_choose(set, u0, &pmf);
    if (chosen == UINT32_MAX) {
        return false;
    }
    const fn_light *light = &set->lights[chosen];
    if (!light->ops->sample(light, ref, u1, u2, ls)) {
        return false;
    }
    ls->light = chosen;
    ls->pdf *= pmf;
    return ls->pdf > 0.0f;
}

bool fn_light_set_delta_sample(const fn_light_set *set, uint32_t light, fn_vec3 ref, fn_light_sample *ls)
{
    const fn_light *l = &set->lights[light];
    if (l->ops->pdf != NULL || !l->ops->sample(l, ref, 0.5f, 0.5f, ls)) {
        return false;
    }
    ls->light = light;
    return true;
}

float fn_light_set_pdf_prim(const fn_light_set *set, fn_vec3 ref, uint32_t prim, fn_vec3 p, fn_vec3 n, fn_vec3 wi)
{
    uint32_t k = prim < set->nprims ? set->light_of_prim[prim] : UINT32_MAX;
    if (k == UINT32_MAX) {
        return 0.0f;
    }
    return set->pmf[k] * set->lights[k].ops->pdf(&set->lights[k], ref, p, n, wi);
}

fn_rgb fn_light_set_environment_radiance(const fn_light_set *set, fn_vec3 dir)
{
    (void)dir;
    return set->environment == UINT32_MAX ? fn_rgb3(0.0f, 0.0f, 0.0f) : set->lights[set->environment].desc.radiance;
}

float fn_light_set_environment_pdf(const fn_light_set *set, fn_vec3 dir)
{
    if (set->environment == UINT32_MAX) {
        return 0.0f;
    }
    const fn_light *l = &set->lights[set->environment];
    return set->pmf[set->environment] * l->ops->pdf(l, fn_v3(0, 0, 0), fn_v3(0, 0, 0), fn_v3(0, 0, 0), dir);
}
