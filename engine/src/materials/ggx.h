/* The GGX (Trowbridge-Reitz) microfacet distribution with Smith masking-shadowing, shared by the
 * microfacet models (conductor.c, rough_dielectric.c).
 *
 * Every function works in the local frame whose z axis is the macro normal; directions are unit
 * and point away from the surface. The distribution is isotropic with alpha = roughness^2 (Cycles'
 * convention), clamped to at least FN_GGX_MIN_ALPHA: below it D's peak 1 / (pi alpha^2) and its
 * square in the denominators overflow the precision single floats give to the half vector, so a
 * smaller roughness would only add noise, not sharpness (use a delta model for a perfect mirror).
 *
 * Conventions follow Heitz 2014 ("Understanding the Masking-Shadowing Function") and pbrt-v4:
 *   D(h)        normalised so that the projected microfacet area is 1: int D(h) (n.h) dh = 1;
 *   Lambda(w)   Smith's auxiliary function, (sqrt(1 + alpha^2 tan^2 theta) - 1) / 2;
 *   G1(w)       1 / (1 + Lambda(w));
 *   G2(wo, wi)  masking-shadowing: uncorrelated, G1(wo) G1(wi), as Blender Cycles 3.4 (and Mitsuba 3)
 *               compute it, or height-correlated, 1 / (1 + Lambda(wo) + Lambda(wi)) (Heitz 2014,
 *               pbrt-v4), which is never smaller and is up to 30 % larger at grazing angles (roughness
 *               1, cos theta_o 0.15).
 * Sampling draws visible normals (Heitz 2018, "Sampling the GGX Distribution of Visible
 * Normals"): density D_wo(h) = G1(wo) max(0, wo.h) D(h) / (wo.n) over h, for wo above the surface. */
#ifndef FN_GGX_H
#define FN_GGX_H

#include <stdbool.h>

#include "fn_vec.h"

#define FN_GGX_MIN_ALPHA 1e-4f

/* alpha = max(roughness^2, FN_GGX_MIN_ALPHA). */
float fn_ggx_alpha(float roughness);

/* The microfacet normal density D(h); 0 for h at or below the horizon. h must be unit. */
float fn_ggx_d(fn_vec3 h, float alpha);
/* Smith's Lambda; symmetric in w.z (the side does not matter); infinite at the horizon. */
float fn_ggx_lambda(fn_vec3 w, float alpha);
float fn_ggx_g1(fn_vec3 w, float alpha);
float fn_ggx_g2(fn_vec3 wo, fn_vec3 wi, float alpha, bool height_correlated);

/* A visible normal for wo (wo.z > 0) from (u1, u2) in [0, 1)^2; the result has h.z >= 0. */
fn_vec3 fn_ggx_sample_visible(fn_vec3 wo, float alpha, float u1, float u2);
/* Its density over h: G1(wo) max(0, wo.h) D(h) / wo.z; 0 when wo.z <= 0. */
float fn_ggx_pdf_visible(fn_vec3 wo, fn_vec3 h, float alpha);

/* Unpolarised Fresnel reflectance of a smooth dielectric boundary. cos_i = cos of the angle between
 * the incident direction and the boundary normal, eta = (ior on the side the normal points away
 * from) / (ior on its side); a negative cos_i means the incident direction is on the other side, so
 * the ratio inverts. Total internal reflection gives 1. */
float fn_ggx_fresnel_dielectric(float cos_i, float eta);

/* An orthonormal frame around a unit normal, for the change to and from local coordinates. */
typedef struct fn_ggx_frame {
    fn_vec3 t, b, n;
} fn_ggx_frame;

static inline fn_ggx_frame fn_ggx_frame_of(fn_vec3 n)
{
    fn_ggx_frame f;
    f.n = n;
    fn_basis(n, &f.t, &f.b);
    return f;
}

static inline fn_vec3 fn_ggx_to_local(const fn_ggx_frame *f, fn_vec3 w)
{
    return fn_v3(fn_dot(w, f->t), fn_dot(w, f->b), fn_dot(w, f->n));
}

static inline fn_vec3 fn_ggx_to_world(const fn_ggx_frame *f, fn_vec3 w)
{
    return fn_add(fn_add(fn_scale(f->t, w.x), fn_scale(f->b, w.y)), fn_scale(f->n, w.z));
}

#endif
