/* Energy-conserving Blinn-Phong: a Lambertian base plus a half-vector lobe,
 *     f = albedo / pi + specular * c(e) * cos^e(theta_h),   h = normalize(wo + wi),
 * two-sided (it reflects on the side wo lies on; theta_h is measured from the normal on that side).
 *
 * Normalisation: c(e) is exact, not Akenine-Moller's (e + 8) / (8 pi). At normal incidence the
 * lobe's directional albedo is (wi = reflection of wo about h, theta_i = 2 theta_h,
 * dw_i = 4 cos theta_h dw_h)
 *     c * 8 pi * integral_{1/sqrt 2}^{1} x^(e+1) (2 x^2 - 1) dx = c * 8 pi (2^(-e/2) + e) / ((e + 2)(e + 4)),
 * so c(e) = (e + 2)(e + 4) / (8 pi (2^(-e/2) + e)) makes it exactly 1 (Giesen 2009). The RTR
 * approximation exceeds this by up to 7.5 % (e = 8), which would create energy when
 * albedo + specular = 1. The lobe's albedo is largest at normal incidence (checked numerically
 * over theta_o for e from 1 to 500), so albedo + specular <= 1 per channel conserves energy at
 * every angle.
 *
 * Sampling: uc picks the specular lobe with probability max(specular) / (max(albedo) +
 * max(specular)), else the diffuse one. Diffuse: cosine-weighted. Specular: h with density
 * (e + 1) / (2 pi) cos^e(theta_h), reflected to wi, whose density is that times the Jacobian
 * 1 / (4 wo.h); samples that reflect below the surface are lost (and pdf() is 0 there). pdf() is
 * the mixture of both, and the weight is eval |cos theta_i| / pdf. */
#include <stdio.h>

#include "fn_sampling.h"
#include "material_model.h"
#include "fn_mutant.h"

#define PHONG_DEFAULT_EXPONENT 32.0f
#define PHONG_MIN_EXPONENT 1.0f
#define PHONG_MAX_EXPONENT 1e5f

/* zero means the default */
static float phong_exponent(float e) { return e == 0.0f ? PHONG_DEFAULT_EXPONENT : e; }

static float phong_norm(float e) { return (e + 2.0f) * (e + 4.0f) / (8.0f * FN_PI * (exp2f(-0.5f * e) + e)); }

/* The probability of sampling the specular lobe; negative when the material reflects nothing. */
static float phong_specular_probability(const fn_material *m)
{
    float d = fn_rgb_max(m->albedo), s = fn_rgb_max(m->params.phong.specular);
    if (d + s <= 0.0f) {
        return -1.0f;
    }
    return s / (d + s);
}

/* The normal on wo's side, and whether wi lies on it too; false when no reflection connects them. */
static bool phong_side(const fn_shading *sh, fn_vec3 wo, fn_vec3 wi, fn_vec3 *side)
{
    float cos_o = fn_dot(sh->n, wo), cos_i = fn_dot(sh->n, wi);
    if (cos_o * cos_i <= 0.0f) {
        return false;
    }
    *side = cos_o < 0.0f ? fn_neg(sh->n) : sh->n;
    return true;
}

static fn_rgb phong_eval(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    fn_vec3 side;
    if (!phong_side(sh, wo, wi, &side)) {
        return fn_rgb3(0.0f, 0.0f, 0.0f);
    }
    fn_vec3 h = fn_normalize(fn_add(wo, wi));
    float cos_h = fmaxf(0.0f, fn_dot(h, side));
    float e = m->params.phong.exponent;
    float lobe = phong_norm(e) * powf(cos_h, e);
    return fn_rgb_add(fn_rgb_scale(fn_model_albedo(m, sh), FN_INV_PI), fn_rgb_scale(m->params.phong.specular, lobe));
}

static float phong_pdf(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    float p_spec = phong_specular_probability(m);
    fn_vec3 side;
    if (p_spec < 0.0f || !phong_side(sh, wo, wi, &side)) {
        return 0.0f;
    }
    fn_vec3 h = fn_normalize(fn_add(wo, wi));
    float cos_h = fmaxf(0.0f, fn_dot(h, side));
    float wo_h = fn_dot(wo, h); /* = wi.h > 0 for wo, wi on one side */
    float pdf_spec = 0.0f;
    if (wo_h > 0.0f) {
        float e = m->params.phong.exponent;
        pdf_spec = (e + (FN_MUTANT(phong_pdf_exponent) ? 2.0f : 1.0f)) / (2.0f * FN_PI) * powf(cos_h, e) / (4.0f * wo_h);
    }
    float pdf_diffuse = fn_pdf_cosine_hemisphere(fn_dot(wi, side));
    return (1.0f - p_spec) * pdf_diffuse + p_spec * pdf_spec;
}

static bool phong_sample(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1, float u2,
                         fn_bsdf_sample *s)
{
    float p_spec = phong_specular_probability(m);
    float cos_o = fn_dot(sh->n, wo);
    if (p_spec < 0.0f || cos_o == 0.0f) {
        return false;
    }
    fn_vec3 side = cos_o < 0.0f ? fn_neg(sh->n) : sh->n;
    fn_vec3 wi;
    if (uc < p_spec) {
        /* Invert the cdf of cos theta_h, 1 - cos^(e+1): cos theta_h = u^(1 / (e + 1)). */
        float cos_h = powf(u1, 1.0f / (m->params.phong.exponent + 1.0f));
        float sin_h = sqrtf(fmaxf(0.0f, 1.0f - cos_h * cos_h));
        float phi = 2.0f * FN_PI * u2;
        fn_vec3 h = fn_local_to_world(fn_v3(sin_h * cosf(phi), sin_h * sinf(phi), cos_h), side);
        float wo_h = fn_dot(wo, h);
        if (!(wo_h > 0.0f)) {
            return false; /* h faces away from wo: its reflection lies below the surface */
        }
        wi = fn_sub(fn_scale(h, 2.0f * wo_h), wo);
    } else {
        fn_vec3 local = fn_sample_cosine_hemisphere(u1, u2);
        if (!(local.z > 0.0f)) {
            return false; /* the horizon, where pdf = 0 */
        }
        wi = fn_local_to_world(local, side);
    }
    float cos_i = fn_dot(wi, side);
    if (!(cos_i > 0.0f)) {
        return false; /* reflected below the surface: the sample is lost */
    }
    /* Weight from eval and pdf themselves, so sample, eval and pdf cannot disagree. */
    float pdf = phong_pdf(m, sh, wo, wi);
    if (!(pdf > 0.0f)) {
        return false;
    }
    s->wi = wi;
    s->pdf = pdf;
    s->weight = fn_rgb_scale(phong_eval(m, sh, wo, wi), cos_i / pdf);
    s->delta = false;
    s->diffuse = !(uc < p_spec);
    return true;
}

static const char *phong_validate(const fn_material_desc *desc, char *reason, size_t len)
{
    const fn_material_phong *p = &desc->phong;
    /* Zero albedo or specular is meaningful (no diffuse, no gloss), so neither has a default. */
    fn_rgb d = p->albedo_texture ? fn_texture_max(p->albedo_texture) : p->albedo, s = p->specular;
    if (!fn_model_check_unit_rgb(d, reason, len)) {
        return "albedo";
    }
    if (!fn_model_check_unit_rgb(s, reason, len)) {
        return "specular";
    }
    /* The lobes' albedos add up (each is at most its colour), so their sum bounds the reflectance;
     * the slack forgives the rounding of decimal inputs such as 0.3 + 0.7. */
    const float slack = 1e-6f;
    if (d.r + s.r > 1.0f + slack || d.g + s.g > 1.0f + slack || d.b + s.b > 1.0f + slack) {
        snprintf(reason, len,
                 "(%g, %g, %g) plus albedo (%g, %g, %g) must not exceed 1 in any channel (energy conservation)",
                 (double)s.r, (double)s.g, (double)s.b, (double)d.r, (double)d.g, (double)d.b);
        return "specular";
    }
    float e = phong_exponent(p->exponent);
    if (!(e >= PHONG_MIN_EXPONENT && e <= PHONG_MAX_EXPONENT)) {
        snprintf(reason, len, "%g must lie in [%g, %g]", (double)e, (double)PHONG_MIN_EXPONENT,
                 (double)PHONG_MAX_EXPONENT);
        return "exponent";
    }
    return NULL;
}

static void phong_init(fn_material *m, const fn_material_desc *desc)
{
    const fn_material_phong *p = &desc->phong;
    m->params.phong = *p;
    m->params.phong.exponent = phong_exponent(p->exponent);
    m->albedo = p->albedo_texture ? fn_texture_max(p->albedo_texture) : p->albedo;
    m->albedo_texture = p->albedo_texture;
}

const fn_bsdf_model fn_model_phong = {
    .name = "phong",
    .eval = phong_eval,
    .pdf = phong_pdf,
    .sample = phong_sample,
    .validate = phong_validate,
    .init = phong_init,
};
