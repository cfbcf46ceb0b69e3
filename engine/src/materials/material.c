/* Materials: lookup of the BSDF model by name, validation, and emission. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fn_sampling.h"
#include "material_model.h"

static const fn_bsdf_model *const models[] = {&fn_model_lambert, &fn_model_black, &fn_model_mirror,
                                             &fn_model_dielectric, &fn_model_phong, &fn_model_conductor,
                                             &fn_model_rough_dielectric};

static bool rgb_in_unit_range(fn_rgb c)
{
    return c.r >= 0.0f && c.r <= 1.0f && c.g >= 0.0f && c.g <= 1.0f && c.b >= 0.0f && c.b <= 1.0f;
}

static bool rgb_finite_non_negative(fn_rgb c)
{
    return isfinite(c.r) && isfinite(c.g) && isfinite(c.b) && c.r >= 0.0f && c.g >= 0.0f && c.b >= 0.0f;
}

fn_status fn_material_create(fn_context *ctx, const fn_material_desc *desc, fn_material **out)
{
    *out = NULL;
    const fn_bsdf_model *model = NULL;
    for (size_t i = 0; i < sizeof models / sizeof models[0]; ++i) {
        if (desc->model && strcmp(desc->model, models[i]->name) == 0) {
            model = models[i];
        }
    }
    if (!model) {
        char known[256] = "";
        for (size_t i = 0; i < sizeof models / sizeof models[0]; ++i) {
            size_t len = strlen(known);
            snprintf(known + len, sizeof known - len, "%s%s", i ? ", " : "", models[i]->name);
        }
        return fn_fail(ctx, FN_ERROR_UNKNOWN_NAME, "unknown material type '%s' (known: %s)",
                       desc->model ? desc->model : "(null)", known);
    }
    fn_rgb albedo = desc->albedo_texture ? fn_texture_max(desc->albedo_texture) : desc->albedo;
    if (model == &fn_model_lambert && !rgb_in_unit_range(albedo)) {
        return fn_fail(ctx, FN_ERROR_INPUT, "albedo (%g, %g, %g) must lie in [0, 1]", (double)desc->albedo.r,
                       (double)desc->albedo.g, (double)desc->albedo.b);
    }
    if (!rgb_finite_non_negative(desc->emission)) {
        return fn_fail(ctx, FN_ERROR_INPUT, "emission (%g, %g, %g) must be finite and non-negative",
                       (double)desc->emission.r, (double)desc->emission.g, (double)desc->emission.b);
    }
    fn_material *m = calloc(1, sizeof *m);
    if (!m) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory creating a material");
    }
    m->model = model;
    bool has_albedo = model == &fn_model_lambert || model == &fn_model_phong;
    m->albedo = has_albedo ? albedo : fn_rgb3(0.0f, 0.0f, 0.0f);
    m->albedo_texture = has_albedo ? desc->albedo_texture : NULL;
    m->emission = desc->emission;
    m->two_sided_emission = desc->two_sided_emission;
    m->specular = desc->specular;
    m->roughness = desc->roughness;
    m->ior = desc->ior;
    m->exponent = desc->exponent;
    char err[256] = "";
    if (model->validate && !model->validate(m, err, sizeof err)) {
        free(m);
        return fn_fail(ctx, FN_ERROR_INPUT, "%s", err);
    }
    *out = m;
    return FN_OK;
}

void fn_material_release(fn_material *m) { free(m); }

const char *fn_material_model(const fn_material *m) { return m->model->name; }

fn_rgb fn_material_eval(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    return m->model->eval(m, sh, wo, wi);
}

float fn_material_pdf(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    return m->model->pdf(m, sh, wo, wi);
}

bool fn_material_sample(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1, float u2,
                        fn_bsdf_sample *s)
{
    return m->model->sample(m, sh, wo, uc, u1, u2, s);
}

bool fn_material_is_specular(const fn_material *m) { return m->model->specular; }

bool fn_material_transmits(const fn_material *m) { return m->model->transmits; }

fn_rgb fn_material_emitted(const fn_material *m, fn_vec3 n, fn_vec3 w)
{
    if (!m->two_sided_emission && fn_dot(n, w) <= 0.0f) {
        return fn_rgb3(0.0f, 0.0f, 0.0f);
    }
    return m->emission;
}

bool fn_material_is_emissive(const fn_material *m) { return !fn_rgb_is_black(m->emission); }

fn_rgb fn_material_albedo(const fn_material *m, const fn_shading *sh) { return fn_model_albedo(m, sh); }

fn_rgb fn_material_exitance(const fn_material *m)
{
    return fn_rgb_scale(m->emission, FN_PI * (m->two_sided_emission ? 2.0f : 1.0f));
}
