/* Lambertian diffuse reflection, f = albedo / pi, sampled by the cosine-weighted hemisphere.
 * Two-sided: it reflects on whichever side wo lies. */
#include <stdio.h>

#include "fn_sampling.h"
#include "material_model.h"
#include "fn_mutant.h"

static fn_rgb lambert_eval(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    fn_vec3 n = sh->n;
    if (fn_dot(n, wo) * fn_dot(n, wi) <= 0.0f) {
        return fn_rgb3(0.0f, 0.0f, 0.0f);
    }
    return fn_rgb_scale(fn_model_albedo(m, sh), FN_MUTANT(lambert_no_inv_pi) ? 1.0f : FN_INV_PI);
}

static float lambert_pdf(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    (void)m;
    fn_vec3 n = sh->n;
    float cos_o = fn_dot(n, wo), cos_i = fn_dot(n, wi);
    if (cos_o * cos_i <= 0.0f) {
        return 0.0f;
    }
    return fn_pdf_cosine_hemisphere(fabsf(cos_i));
}

static bool lambert_sample(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1, float u2,
                           fn_bsdf_sample *s)
{
    (void)uc;
    fn_vec3 n = sh->n;
    fn_vec3 side = fn_dot(n, wo) < 0.0f ? fn_neg(n) : n;
    fn_vec3 local = fn_sample_cosine_hemisphere(u1, u2);
    if (!(local.z > 0.0f)) {
        return false; /* the horizon, where pdf = 0 */
    }
    s->wi = fn_local_to_world(local, side);
    s->pdf = fn_pdf_cosine_hemisphere(local.z);
    /* f cos / pdf = (albedo / pi) cos / (cos / pi) */
    s->weight = fn_model_albedo(m, sh);
    s->delta = false;
    s->diffuse = true;
    return true;
}

static const char *lambert_validate(const fn_material_desc *desc, char *reason, size_t len)
{
    const fn_material_diffuse *d = &desc->diffuse;
    if (d->albedo_texture) {
        fn_rgb max = fn_texture_max(d->albedo_texture);
        if (!fn_model_check_unit_rgb(max, reason, len)) {
            snprintf(reason, len, "texture values up to (%g, %g, %g) must lie in [0, 1]", (double)max.r, (double)max.g,
                     (double)max.b);
            return "albedo";
        }
    } else if (!fn_model_check_unit_rgb(d->albedo, reason, len)) {
        return "albedo";
    }
    return fn_model_check_radiance(d->emission, reason, len) ? NULL : "emission";
}

static void lambert_init(fn_material *m, const fn_material_desc *desc)
{
    const fn_material_diffuse *d = &desc->diffuse;
    m->params.diffuse = *d;
    m->albedo = d->albedo_texture ? fn_texture_max(d->albedo_texture) : d->albedo;
    m->albedo_texture = d->albedo_texture;
    m->emission = d->emission;
    m->two_sided_emission = d->two_sided;
}

const fn_bsdf_model fn_model_lambert = {
    .name = "diffuse",
    .eval = lambert_eval,
    .pdf = lambert_pdf,
    .sample = lambert_sample,
    .validate = lambert_validate,
    .init = lambert_init,
};
