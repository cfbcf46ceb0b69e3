/* GGX microfacet distribution, Smith masking-shadowing, visible-normal sampling and the dielectric
 * Fresnel term (see ggx.h for the conventions). Sines come from the x and y components rather than
 * from 1 - z^2, so that D and Lambda keep their precision near the normal, where a small alpha
 * puts all of the lobe. */
#include "ggx.h"

#include "fn_sampling.h"
#include "fn_mutant.h"

float fn_ggx_alpha(float roughness)
{
    return fmaxf(FN_MUTANT(ggx_alpha_linear) ? roughness : roughness * roughness, FN_GGX_MIN_ALPHA);
}

float fn_ggx_d(fn_vec3 h, float alpha)
{
    if (!(h.z > 0.0f)) {
        return 0.0f;
    }
    /* alpha^2 / (pi (cos^2 (alpha^2 - 1) + 1)^2), with cos^2 (alpha^2 - 1) + 1 = sin^2 + alpha^2 cos^2 */
    float a2 = alpha * alpha;
    float t = h.x * h.x + h.y * h.y + a2 * h.z * h.z;
    return a2 / (FN_PI * t * t);
}

float fn_ggx_lambda(fn_vec3 w, float alpha)
{
    float z2 = w.z * w.z;
    if (z2 == 0.0f) {
        return INFINITY; /* grazing: the direction sees no microfacet unmasked */
    }
    float s = alpha * alpha * (w.x * w.x + w.y * w.y) / z2; /* alpha^2 tan^2 theta */
    if (isinf(s)) {
        return INFINITY;
    }
    /* (sqrt(1 + s) - 1) / 2 without the cancellation for small s */
    return 0.5f * s / (sqrtf(1.0f + s) + 1.0f);
}

float fn_ggx_g1(fn_vec3 w, float alpha) { return 1.0f / (1.0f + fn_ggx_lambda(w, alpha)); }

float fn_ggx_g2(fn_vec3 wo, fn_vec3 wi, float alpha, bool height_correlated)
{
    float lambda_i = FN_MUTANT(ggx_g2_drops_wi) ? 0.0f : fn_ggx_lambda(wi, alpha);
    if (height_correlated) {
        return 1.0f / (1.0f + fn_ggx_lambda(wo, alpha) + lambda_i);
    }
    return fn_ggx_g1(wo, alpha) / (1.0f + lambda_i);
}

fn_vec3 fn_ggx_sample_visible(fn_vec3 wo, float alpha, float u1, float u2)
{
    /* Heitz 2018: stretch wo to the configuration where alpha = 1 (a hemisphere of normals), sample
     * the projected disc of that hemisphere seen from wo, lift the point onto it, unstretch. */
    fn_vec3 vh = fn_normalize(fn_v3(alpha * wo.x, alpha * wo.y, wo.z));
    float lensq = vh.x * vh.x + vh.y * vh.y;
    fn_vec3 t1 = lensq > 0.0f ? fn_scale(fn_v3(-vh.y, vh.x, 0.0f), 1.0f / sqrtf(lensq)) : fn_v3(1.0f, 0.0f, 0.0f);
    fn_vec3 t2 = fn_cross(vh, t1);
    float r = sqrtf(u1), phi = 2.0f * FN_PI * u2;
    float p1 = r * cosf(phi), p2 = r * sinf(phi);
    /* the part of the disc hidden behind the hemisphere's rim folds onto the visible part */
    float s = 0.5f * (1.0f + vh.z);
    p2 = (1.0f - s) * sqrtf(fmaxf(0.0f, 1.0f - p1 * p1)) + s * p2;
    float pz = sqrtf(fmaxf(0.0f, 1.0f - p1 * p1 - p2 * p2));
    fn_vec3 nh = fn_add(fn_add(fn_scale(t1, p1), fn_scale(t2, p2)), fn_scale(vh, pz));
    return fn_normalize(fn_v3(alpha * nh.x, alpha * nh.y, fmaxf(0.0f, nh.z)));
}

float fn_ggx_pdf_visible(fn_vec3 wo, fn_vec3 h, float alpha)
{
    float cos_oh = fn_dot(wo, h);
    if (!(wo.z > 0.0f) || !(cos_oh > 0.0f)) {
        return 0.0f;
    }
    return fn_ggx_g1(wo, alpha) * cos_oh * fn_ggx_d(h, alpha) / wo.z;
}

float fn_ggx_fresnel_dielectric(float cos_i, float eta)
{
    cos_i = fminf(1.0f, fmaxf(-1.0f, cos_i));
    if (cos_i < 0.0f) {
        eta = FN_MUTANT(fresnel_eta_not_inverted) ? eta : 1.0f / eta;
        cos_i = -cos_i;
    }
    float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta); /* Snell */
    if (sin2_t >= 1.0f) {
        return 1.0f; /* total internal reflection */
    }
    float cos_t = sqrtf(fmaxf(0.0f, 1.0f - sin2_t));
    float r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    float r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return 0.5f * (r_parl * r_parl + r_perp * r_perp);
}
