/* A rough conductor (metal): the GGX microfacet reflection model with Smith masking-shadowing
 * (Walter et al. 2007), uncorrelated G2 = G1(wo) G1(wi) by default, as Cycles 3.4 computes it, or
 * height-correlated with height_correlated (Heitz 2014, pbrt-v4; ggx.h),
 *     f(wo, wi) = F D(h) G2(wo, wi) / (4 |n.wo| |n.wi|),   h = (wo + wi) / |wo + wi|,
 * with F = specular, a constant tint. There is no Fresnel term: this is what Cycles' Glossy BSDF
 * (GGX) computes, so that scenes match their Cycles references; a white conductor then loses only
 * the energy that single scattering misses (more at high roughness, where light that would bounce
 * between microfacets is dropped). Parameters: specular in [0, 1] per channel, default (1, 1, 1);
 * roughness in (0, 1], default 0.3, alpha = roughness^2 (clamped, see ggx.h); height_correlated,
 * default false. Measured (docs/references.md): a white sphere of roughness 1 under a white sky
 * matches Cycles 3.4 to 0.1 % with G1 G1, and is 4.5 % brighter than it at the rim with the
 * height-correlated G2.
 *
 * Two-sided: it reflects on the side wo is on (mirrored to the upper side in the local frame).
 * Sampling draws a visible normal h for wo and reflects wo about it; the Jacobian of the reflection
 * dh/dwi = 1 / (4 wo.h) gives pdf(wi) = D_wo(h) / (4 wo.h), and the weight simplifies to
 * F G2(wo, wi) / G1(wo), computed directly rather than as a ratio of D's. */
#include <stdio.h>

#include "ggx.h"
#include "material_model.h"

#define CONDUCTOR_DEFAULT_ROUGHNESS 0.3f

/* Local coordinates of wo and wi, mirrored so that wo is on the upper side. */
static void conductor_local(const fn_shading *sh, fn_vec3 wo, fn_vec3 wi, fn_vec3 *lo, fn_vec3 *li)
{
    fn_ggx_frame f = fn_ggx_frame_of(sh->n);
    *lo = fn_ggx_to_local(&f, wo);
    *li = fn_ggx_to_local(&f, wi);
    if (lo->z < 0.0f) {
        lo->z = -lo->z;
        li->z = -li->z;
    }
}

static fn_rgb conductor_eval(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    fn_vec3 lo, li;
    conductor_local(sh, wo, wi, &lo, &li);
    if (!(lo.z > 0.0f) || !(li.z > 0.0f)) {
        return fn_rgb3(0.0f, 0.0f, 0.0f); /* wi on the other side, or a grazing direction */
    }
    float alpha = fn_ggx_alpha(m->params.conductor.roughness);
    fn_vec3 h = fn_normalize(fn_add(lo, li));
    float f = fn_ggx_d(h, alpha) * fn_ggx_g2(lo, li, alpha, m->params.conductor.height_correlated) /
              (4.0f * lo.z * li.z);
    return fn_rgb_scale(m->params.conductor.specular, f);
}

static float conductor_pdf(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    fn_vec3 lo, li;
    conductor_local(sh, wo, wi, &lo, &li);
    if (!(lo.z > 0.0f) || !(li.z > 0.0f)) {
        return 0.0f;
    }
    float alpha = fn_ggx_alpha(m->params.conductor.roughness);
    fn_vec3 h = fn_normalize(fn_add(lo, li));
    float cos_oh = fn_dot(lo, h);
    if (!(cos_oh > 0.0f)) {
        return 0.0f;
    }
    return fn_ggx_pdf_visible(lo, h, alpha) / (4.0f * cos_oh);
}

static bool conductor_sample(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1, float u2,
                             fn_bsdf_sample *s)
{
    (void)uc; /* one lobe */
    fn_ggx_frame f = fn_ggx_frame_of(sh->n);
    fn_vec3 lo = fn_ggx_to_local(&f, wo);
    bool below = lo.z < 0.0f;
    if (below) {
        lo.z = -lo.z;
    }
    if (!(lo.z > 0.0f)) {
        return false; /* wo in the tangent plane sees no microfacet */
    }
    float alpha = fn_ggx_alpha(m->params.conductor.roughness);
    fn_vec3 h = fn_ggx_sample_visible(lo, alpha, u1, u2);
    float cos_oh = fn_dot(lo, h);
    if (!(cos_oh > 0.0f)) {
        return false;
    }
    fn_vec3 li = fn_sub(fn_scale(h, 2.0f * cos_oh), lo);
    if (!(li.z > 0.0f)) {
        return false; /* reflected below the horizon: the masking-shadowing loss of single scattering */
    }
    float pdf = fn_ggx_pdf_visible(lo, h, alpha) / (4.0f * cos_oh);
    if (!(pdf > 0.0f) || !isfinite(pdf)) {
        return false;
    }
    /* f |cos_i| / pdf = [F D G2 / (4 cos_o cos_i)] cos_i / [G1(wo) (wo.h) D / (4 cos_o (wo.h))] */
    float g = fn_ggx_g2(lo, li, alpha, m->params.conductor.height_correlated) / fn_ggx_g1(lo, alpha);
    if (below) {
        li.z = -li.z;
    }
    s->wi = fn_ggx_to_world(&f, li);
    s->weight = fn_rgb_scale(m->params.conductor.specular, g);
    s->pdf = pdf;
    s->delta = false;
    return true;
}

/* zero means the default: a white metal of roughness 0.3 */
static fn_material_conductor conductor_params(fn_material_conductor c)
{
    if (fn_rgb_is_black(c.specular)) {
        c.specular = fn_rgb3(1.0f, 1.0f, 1.0f);
    }
    if (c.roughness == 0.0f) {
        c.roughness = CONDUCTOR_DEFAULT_ROUGHNESS;
    }
    return c;
}

static const char *conductor_validate(const fn_material_desc *desc, char *reason, size_t len)
{
    fn_material_conductor c = conductor_params(desc->conductor);
    if (!fn_model_check_unit_rgb(c.specular, reason, len)) {
        return "specular";
    }
    if (!(c.roughness > 0.0f && c.roughness <= 1.0f)) {
        snprintf(reason, len, "%g must lie in (0, 1]", (double)c.roughness);
        return "roughness";
    }
    return NULL;
}

static void conductor_init(fn_material *m, const fn_material_desc *desc)
{
    m->params.conductor = conductor_params(desc->conductor);
}

const fn_bsdf_model fn_model_conductor = {
    .name = "conductor",
    .eval = conductor_eval,
    .pdf = conductor_pdf,
    .sample = conductor_sample,
    .validate = conductor_validate,
    .init = conductor_init,
};
