/* The scene's lights: building them at commit, choosing one in proportion to power, and the pdfs
 * that multiple importance sampling needs for directions found by BSDF sampling. */
#include <stdlib.h>

#include "light_impl.h"
#include "scene/scene_impl.h"

fn_rgb fn_light_intensity(const fn_light_desc *light, fn_vec3 w)
{
    switch (light->kind) {
    case FN_LIGHT_POINT:
        return fn_light_point_intensity(light, w);
    case FN_LIGHT_SPOT:
        return fn_light_spot_intensity(light, w);
    default:
        return fn_rgb3(0.0f, 0.0f, 0.0f);
    }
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

fn_status fn_scene_build_lights(fn_scene *s)
{
    uint32_t nprims = fn_prims_count(&s->prims), nemissive = 0;
    for (uint32_t i = 0; i < nprims; ++i) {
        nemissive += fn_material_is_emissive(fn_scene_prim_material(s, i));
    }
    uint32_t n = s->ndeclared_lights + nemissive;
    s->light_of_prim = malloc((size_t)(nprims ? nprims : 1) * sizeof *s->light_of_prim);
    s->lights = calloc(n ? n : 1, sizeof *s->lights);
    s->light_cdf = malloc((size_t)(n ? n : 1) * sizeof *s->light_cdf);
    s->light_pmf = malloc((size_t)(n ? n : 1) * sizeof *s->light_pmf);
    if (!s->light_of_prim || !s->lights || !s->light_cdf || !s->light_pmf) {
        return fn_fail(s->ctx, FN_ERROR_MEMORY, "out of memory listing %u lights", n);
    }
    fn_bbox bounds = fn_bbox_empty();
    for (uint32_t i = 0; i < nprims; ++i) {
        bounds = fn_bbox_union(bounds, fn_prims_bounds_of(&s->prims, i));
    }
    float radius = nprims ? 0.5f * fn_length(fn_sub(bounds.hi, bounds.lo)) : 1.0f;
    uint32_t k = 0;
    for (uint32_t i = 0; i < s->ndeclared_lights; ++i, ++k) {
        s->lights[k] = (fn_light){ops_of(s->declared_lights[i].kind), s->declared_lights[i], UINT32_MAX, radius};
        if (s->declared_lights[i].kind == FN_LIGHT_ENVIRONMENT) {
            s->environment = k;
        }
    }
    for (uint32_t i = 0; i < nprims; ++i) {
        s->light_of_prim[i] = UINT32_MAX;
        if (fn_material_is_emissive(fn_scene_prim_material(s, i))) {
            const fn_light_ops *ops = i < s->ntriangles ? &fn_light_area_triangle_ops : &fn_light_area_sphere_ops;
            s->lights[k] = (fn_light){ops, {.kind = FN_LIGHT_AREA}, i, radius};
            s->light_of_prim[i] = k++;
        }
    }
    s->nlights = n;
    double total = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
        total += mean3(s->lights[i].ops->power(&s->lights[i], s));
        s->light_cdf[i] = total;
    }
    for (uint32_t i = n; i-- > 0;) { /* backwards: each pmf needs the unnormalised entry before it */
        double prev = i ? s->light_cdf[i - 1] : 0.0;
        s->light_pmf[i] = total > 0.0 ? (float)((s->light_cdf[i] - prev) / total) : 0.0f;
        s->light_cdf[i] = total > 0.0 ? s->light_cdf[i] / total : 0.0;
    }
    s->light_power = total;
    return FN_OK;
}

uint32_t fn_scene_light_count(const fn_scene *s) { return s->nlights; }

fn_light_kind fn_scene_light_kind(const fn_scene *s, uint32_t light) { return s->lights[light].desc.kind; }

const fn_light_desc *fn_scene_light_desc(const fn_scene *s, uint32_t light) { return &s->lights[light].desc; }

float fn_scene_light_pmf(const fn_scene *s, uint32_t light) { return s->light_pmf[light]; }

bool fn_scene_sample_light(const fn_scene *s, fn_vec3 ref, float u0, float u1, float u2, fn_light_sample *ls)
{
    if (!(s->light_power > 0.0)) {
        return false;
    }
    /* the first light whose cumulative share reaches u0; zero-power lights are never chosen */
    uint32_t lo = 0, hi = s->nlights - 1;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (s->light_cdf[mid] <= (double)u0) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    const fn_light *light = &s->lights[lo];
    if (!light->ops->sample(light, s, ref, u1, u2, ls)) {
        return false;
    }
    ls->light = lo;
    ls->pdf *= s->light_pmf[lo];
    return ls->pdf > 0.0f;
}

bool fn_scene_delta_light_sample(const fn_scene *s, uint32_t light, fn_vec3 ref, fn_light_sample *ls)
{
    const fn_light *l = &s->lights[light];
    if (l->ops->pdf != NULL || !l->ops->sample(l, s, ref, 0.5f, 0.5f, ls)) {
        return false;
    }
    ls->light = light;
    return true;
}

float fn_scene_light_pdf_prim(const fn_scene *s, fn_vec3 ref, uint32_t prim, fn_vec3 p, fn_vec3 n, fn_vec3 wi)
{
    uint32_t k = prim < fn_prims_count(&s->prims) ? s->light_of_prim[prim] : UINT32_MAX;
    if (k == UINT32_MAX) {
        return 0.0f;
    }
    return s->light_pmf[k] * s->lights[k].ops->pdf(&s->lights[k], s, ref, p, n, wi);
}

fn_rgb fn_scene_environment(const fn_scene *s, fn_vec3 dir)
{
    (void)dir;
    return s->environment == UINT32_MAX ? fn_rgb3(0.0f, 0.0f, 0.0f) : s->lights[s->environment].desc.radiance;
}

float fn_scene_light_pdf_environment(const fn_scene *s, fn_vec3 dir)
{
    if (s->environment == UINT32_MAX) {
        return 0.0f;
    }
    const fn_light *l = &s->lights[s->environment];
    return s->light_pmf[s->environment] * l->ops->pdf(l, s, fn_v3(0, 0, 0), fn_v3(0, 0, 0), fn_v3(0, 0, 0), dir);
}
