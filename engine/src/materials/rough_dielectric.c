/* Rough glass: GGX microfacets with Smith G2 (ggx.h: uncorrelated unless height_correlated), after
 * Walter et al. 2007 ("Microfacet Models for Refraction through Rough Surfaces"); the formulation
 * follows pbrt-v4's DielectricBxDF. Parameters: ior (inside; the side the geometric normal points
 * to is outside, ior 1), default 1.5, finite, > 0 and not 1 (an index-matched boundary passes light
 * straight through, a delta this model has no lobe for); roughness in (0, 1], default 0.3, alpha =
 * roughness^2 (clamped, see ggx.h); microfacet_fresnel and height_correlated, default false. No tint.
 *
 * The Fresnel term F that splits reflection from refraction is, by default, F(wo.n) at the shading
 * normal: a GGX reflecting lobe of weight F and a GGX refracting lobe of weight 1 - F, which is what
 * Blender Cycles 3.4's Glass BSDF (GGX) computes, so that scenes match their Cycles references. With
 * microfacet_fresnel it is F(wo.h) at the microfacet normal, Walter's and pbrt-v4's model. Measured on
 * the glossy Cornell box at 1024 spp against its Cycles reference (docs/references.md): the microfacet
 * model is 1-2 % brighter around the frosted sphere and fails the whole-image z-test (z 7.3 against
 * 2.9), the default passes (z 1.6 with the default masking, 1.1 with the height-correlated one).
 * The default is not reciprocal (F(wo.n) is not F(wi.n)).
 *
 * In the local frame (z = n) let etap = 1 for reflection and, for transmission, the ratio of the
 * index on wi's side to the index on wo's side (ior when wo is outside, 1 / ior when inside). The
 * generalised half vector h = normalize(etap wi + wo), turned to the upper side, is the microfacet
 * normal that scatters wo into wi in both cases; pairs whose wo or wi lies behind h on its own side
 * have no microfacet and get f = pdf = 0. With F as above:
 *     reflection    f_r = F D(h) G2 / (4 |cos_o| |cos_i|)
 *     transmission  f_t = (1 - F) D(h) G2 |wi.h| |wo.h| / (|cos_o| |cos_i| (wi.h + wo.h / etap)^2) / etap^2
 * G2 = G1(wo) G1(wi) for both, as Cycles 3.4 computes it, or with height_correlated 1 / (1 +
 * Lambda(wo) + Lambda(wi)), as pbrt-v4 (for transmission an approximation of Heitz 2014's form).
 *
 * Transport: f is the RADIANCE BSDF (pbrt-v4's TransportMode::Radiance). The 1 / etap^2 in f_t is
 * the change of radiance across the boundary (L / ior^2 is conserved along a refracted ray), so a
 * camera path entering glass carries (1 / ior^2) of the radiance arriving from inside. Hence a
 * lossless boundary's weights do NOT average to 1 over both lobes: E[weight] = R + T / etap^2, and it
 * is R + T (with etap^2 undone on the transmitted part) that is at most 1, and close to 1 at low
 * roughness. Paths that enter and leave the glass pick up ior^2 and 1 / ior^2, which cancel (Cycles
 * applies neither, to the same product).
 *
 * Sampling: a visible normal h for wo (seen from wo's side), then reflection with probability F and
 * refraction with probability 1 - F, by uc; a refraction that h reflects totally is refused (with the
 * default F; with the microfacet's F it has probability 0). The Jacobians of the two maps from h to wi:
 *     reflection    dh/dwi = 1 / (4 |wi.h|)                          (|wi.h| = |wo.h|)
 *     transmission  dh/dwi = |wi.h| / (wi.h + wo.h / etap)^2          (Walter eq. 17, divided by etap^2
 *                                                                       in numerator and denominator)
 * so pdf = F D_wo(h) / (4 |wo.h|) + (1 - F) D_wo(h) |wi.h| / (wi.h + wo.h / etap)^2, only one of which
 * is nonzero for a given wi. The weights simplify to G2 / G1(wo) and G2 / (G1(wo) etap^2). */
#include <stdio.h>

#include "fn_mutant.h"
#include "ggx.h"
#include "material_model.h"

#define ROUGH_DIELECTRIC_DEFAULT_IOR 1.5f
#define ROUGH_DIELECTRIC_DEFAULT_ROUGHNESS 0.3f

/* The microfacet normal that scatters lo into li (local frame), with etap and the lobe; false when no
 * microfacet does (grazing directions, or h behind wo or wi on their own sides). */
static bool dielectric_half(fn_vec3 lo, fn_vec3 li, float eta, fn_vec3 *h, float *etap, bool *reflect)
{
    float cos_o = lo.z, cos_i = li.z;
    if (cos_o == 0.0f || cos_i == 0.0f) {
        return false;
    }
    *reflect = cos_o * cos_i > 0.0f;
    *etap = *reflect ? 1.0f : (cos_o > 0.0f ? eta : 1.0f / eta);
    fn_vec3 wm = fn_add(fn_scale(li, *etap), lo);
    float len2 = fn_dot(wm, wm);
    if (!(len2 > 0.0f)) {
        return false;
    }
    wm = fn_scale(wm, 1.0f / sqrtf(len2));
    if (wm.z < 0.0f) {
        wm = fn_neg(wm);
    }
    if (!(fn_dot(wm, li) * cos_i > 0.0f) || !(fn_dot(wm, lo) * cos_o > 0.0f)) {
        return false;
    }
    *h = wm;
    return true;
}

/* wo as the visible-normal density sees it: from its own side, so mirrored through the origin when
 * it is inside (the microfacets it sees then face away from it). */
static fn_vec3 viewer(fn_vec3 lo) { return lo.z < 0.0f ? fn_neg(lo) : lo; }

/* F for the split between the lobes: at the shading normal (cos_o = wo.n) or at the microfacet's
 * (cos_oh = wo.h), see the top of the file. */
static float lobe_fresnel(const fn_material_rough_dielectric *p, float cos_o, float cos_oh)
{
    bool microfacet = p->microfacet_fresnel || FN_MUTANT(glass_fresnel_always_microfacet);
    return fn_ggx_fresnel_dielectric(microfacet ? cos_oh : cos_o, p->ior);
}

static fn_rgb rough_dielectric_eval(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    const fn_material_rough_dielectric *p = &m->params.rough_dielectric;
    fn_ggx_frame fr = fn_ggx_frame_of(sh->n);
    fn_vec3 lo = fn_ggx_to_local(&fr, wo), li = fn_ggx_to_local(&fr, wi), h;
    float etap;
    bool reflect;
    if (!dielectric_half(lo, li, p->ior, &h, &etap, &reflect)) {
        return fn_rgb3(0.0f, 0.0f, 0.0f);
    }
    float alpha = fn_ggx_alpha(p->roughness);
    float cos_oh = fn_dot(lo, h), cos_ih = fn_dot(li, h);
    float fresnel = lobe_fresnel(p, lo.z, cos_oh);
    float dg = fn_ggx_d(h, alpha) * fn_ggx_g2(lo, li, alpha, p->height_correlated);
    float f;
    if (reflect) {
        f = fresnel * dg / (4.0f * fabsf(lo.z * li.z));
    } else {
        float denom = cos_ih + cos_oh / etap;
        f = (1.0f - fresnel) * dg * fabsf(cos_ih * cos_oh) / (fabsf(lo.z * li.z) * denom * denom);
        f /= etap * etap; /* radiance transport, see the top of the file */
    }
    return fn_rgb3(f, f, f);
}

static float rough_dielectric_pdf(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    const fn_material_rough_dielectric *p = &m->params.rough_dielectric;
    fn_ggx_frame fr = fn_ggx_frame_of(sh->n);
    fn_vec3 lo = fn_ggx_to_local(&fr, wo), li = fn_ggx_to_local(&fr, wi), h;
    float etap;
    bool reflect;
    if (!dielectric_half(lo, li, p->ior, &h, &etap, &reflect)) {
        return 0.0f;
    }
    float alpha = fn_ggx_alpha(p->roughness);
    float cos_oh = fn_dot(lo, h), cos_ih = fn_dot(li, h);
    float fresnel = lobe_fresnel(p, lo.z, cos_oh);
    float pdf_h = fn_ggx_pdf_visible(viewer(lo), h, alpha);
    if (reflect) {
        return fresnel * pdf_h / (4.0f * fabsf(cos_oh));
    }
    float denom = cos_ih + cos_oh / etap;
    return (1.0f - fresnel) * pdf_h * fabsf(cos_ih) / (denom * denom);
}

static bool rough_dielectric_sample(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1,
                                    float u2, fn_bsdf_sample *s)
{
    const fn_material_rough_dielectric *p = &m->params.rough_dielectric;
    fn_ggx_frame fr = fn_ggx_frame_of(sh->n);
    fn_vec3 lo = fn_ggx_to_local(&fr, wo);
    if (lo.z == 0.0f) {
        return false;
    }
    float alpha = fn_ggx_alpha(p->roughness);
    fn_vec3 v = viewer(lo);
    fn_vec3 h = fn_ggx_sample_visible(v, alpha, u1, u2);
    float cos_oh = fn_dot(lo, h); /* has the sign of lo.z: h faces wo's side */
    float pdf_h = fn_ggx_pdf_visible(v, h, alpha);
    if (cos_oh == 0.0f || !(pdf_h > 0.0f)) {
        return false;
    }
    float fresnel = lobe_fresnel(p, lo.z, cos_oh);
    fn_vec3 li;
    float pdf, weight;
    if (uc < fresnel) {
        li = fn_sub(fn_scale(h, 2.0f * cos_oh), lo);
        if (!(li.z * lo.z > 0.0f)) {
            return false; /* reflected through the macro surface */
        }
        pdf = fresnel * pdf_h / (4.0f * fabsf(cos_oh));
        weight = fn_ggx_g2(lo, li, alpha, p->height_correlated) / fn_ggx_g1(lo, alpha);
    } else {
        /* Snell at h, with nn the side of h that wo is on */
        float etap = cos_oh > 0.0f ? p->ior : 1.0f / p->ior;
        fn_vec3 nn = cos_oh > 0.0f ? h : fn_neg(h);
        float c = fabsf(cos_oh);
        float sin2_t = (1.0f - c * c) / (etap * etap);
        if (sin2_t >= 1.0f) {
            return false; /* h reflects totally: lost with the shading normal's F (else F = 1 > uc) */
        }
        float cos_t = sqrtf(fmaxf(0.0f, 1.0f - sin2_t));
        li = fn_add(fn_scale(lo, -1.0f / etap), fn_scale(nn, c / etap - cos_t));
        if (!(li.z * lo.z < 0.0f)) {
            return false; /* refracted back to wo's side of the macro surface */
        }
        float cos_ih = fn_dot(li, h);
        float denom = cos_ih + cos_oh / etap;
        pdf = (1.0f - fresnel) * pdf_h * fabsf(cos_ih) / (denom * denom);
        weight = fn_ggx_g2(lo, li, alpha, p->height_correlated) / (fn_ggx_g1(lo, alpha) * etap * etap);
    }
    if (!(pdf > 0.0f) || !isfinite(pdf)) {
        return false;
    }
    s->wi = fn_normalize(fn_ggx_to_world(&fr, li));
    s->weight = fn_rgb3(weight, weight, weight);
    s->pdf = pdf;
    s->delta = false;
    return true;
}

/* zero means the default: glass of roughness 0.3 */
static fn_material_rough_dielectric rough_dielectric_params(fn_material_rough_dielectric d)
{
    if (d.ior == 0.0f) {
        d.ior = ROUGH_DIELECTRIC_DEFAULT_IOR;
    }
    if (d.roughness == 0.0f) {
        d.roughness = ROUGH_DIELECTRIC_DEFAULT_ROUGHNESS;
    }
    return d;
}

static const char *rough_dielectric_validate(const fn_material_desc *desc, char *reason, size_t len)
{
    fn_material_rough_dielectric d = rough_dielectric_params(desc->rough_dielectric);
    if (!(d.ior > 0.0f) || !isfinite(d.ior) || d.ior == 1.0f) {
        snprintf(reason, len, "%g must be finite, positive and not 1", (double)d.ior);
        return "ior";
    }
    if (!(d.roughness > 0.0f && d.roughness <= 1.0f)) {
        snprintf(reason, len, "%g must lie in (0, 1]", (double)d.roughness);
        return "roughness";
    }
    return NULL;
}

static void rough_dielectric_init(fn_material *m, const fn_material_desc *desc)
{
    m->params.rough_dielectric = rough_dielectric_params(desc->rough_dielectric);
}

const fn_bsdf_model fn_model_rough_dielectric = {
    .name = "rough-dielectric",
    .eval = rough_dielectric_eval,
    .pdf = rough_dielectric_pdf,
    .sample = rough_dielectric_sample,
    .transmits = true,
    .validate = rough_dielectric_validate,
    .init = rough_dielectric_init,
};
