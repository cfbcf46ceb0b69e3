/* A perfect mirror: f = specular * delta(wi - R(wo)) / |cos theta_i|, R the reflection about the
 * normal. Two-sided: it reflects on whichever side wo lies. The tint is the reflectance (no Fresnel
 * term), so a white mirror is lossless. */
#include <stdio.h>

#include "material_model.h"

static bool unit_channel(float c) { return c >= 0.0f && c <= 1.0f; } /* false for NaN too */

static fn_rgb mirror_eval(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    (void)m, (void)sh, (void)wo, (void)wi;
    return fn_rgb3(0.0f, 0.0f, 0.0f); /* a delta lobe has no finite value */
}

static float mirror_pdf(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    (void)m, (void)sh, (void)wo, (void)wi;
    return 0.0f;
}

static bool mirror_sample(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1, float u2,
                          fn_bsdf_sample *s)
{
    (void)uc, (void)u1, (void)u2;
    fn_vec3 n = sh->n;
    float cos_o = fn_dot(n, wo);
    if (cos_o == 0.0f) {
        return false; /* wo in the tangent plane: its reflection would be -wo, no scattering */
    }
    /* 2 (wo.n) n - wo holds on either side: the sign of cos_o carries the side. */
    s->wi = fn_sub(fn_scale(n, 2.0f * cos_o), wo);
    s->weight = m->specular; /* f |cos| / pdf = (specular / |cos|) |cos| / 1 */
    s->pdf = 1.0f;           /* the only lobe, always chosen */
    s->delta = true;
    return true;
}

static bool mirror_validate(fn_material *m, char *err, size_t errlen)
{
    fn_rgb c = m->specular;
    if (fn_rgb_is_black(c)) {
        m->specular = fn_rgb3(1.0f, 1.0f, 1.0f); /* zero means the default: a lossless mirror */
        return true;
    }
    if (!unit_channel(c.r) || !unit_channel(c.g) || !unit_channel(c.b)) {
        snprintf(err, errlen, "mirror specular (%g, %g, %g) must lie in [0, 1]", (double)c.r, (double)c.g,
                 (double)c.b);
        return false;
    }
    return true;
}

const fn_bsdf_model fn_model_mirror = {"mirror", mirror_eval, mirror_pdf, mirror_sample, true, mirror_validate, false};
