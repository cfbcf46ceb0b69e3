/* Materials: the registry of BSDF models by name, validation, creation, and emission. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fn_sampling.h"
#include "material_model.h"

static const fn_bsdf_model *const models[] = {&fn_model_lambert, &fn_model_black, &fn_model_mirror,
                                             &fn_model_dielectric, &fn_model_phong, &fn_model_conductor,
                                             &fn_model_rough_dielectric};
#define NMODELS (sizeof models / sizeof models[0])

const char *fn_material_registered(size_t index) { return index < NMODELS ? models[index]->name : NULL; }

static const fn_bsdf_model *model_named(const char *name)
{
    for (size_t i = 0; name && i < NMODELS; ++i) {
        if (strcmp(name, models[i]->name) == 0) {
            return models[i];
        }
    }
    return NULL;
}

bool fn_model_check_unit_rgb(fn_rgb c, char *reason, size_t len)
{
    if (c.r >= 0.0f && c.r <= 1.0f && c.g >= 0.0f && c.g <= 1.0f && c.b >= 0.0f && c.b <= 1.0f) {
        return true;
    }
    snprintf(reason, len, "(%g, %g, %g) must lie in [0, 1]", (double)c.r, (double)c.g, (double)c.b);
    return false;
}

bool fn_model_check_radiance(fn_rgb c, char *reason, size_t len)
{
    if (isfinite(c.r) && isfinite(c.g) && isfinite(c.b) && c.r >= 0.0f && c.g >= 0.0f && c.b >= 0.0f) {
        return true;
    }
    snprintf(reason, len, "(%g, %g, %g) must be finite and non-negative", (double)c.r, (double)c.g, (double)c.b);
    return false;
}

bool fn_material_validate(const fn_material_desc *desc, fn_material_error *error)
{
    error->field = NULL;
    error->reason[0] = '\0';
    const fn_bsdf_model *model = model_named(desc->model);
    if (!model) {
        error->field = "model";
        size_t len = (size_t)snprintf(error->reason, sizeof error->reason,
                                      "'%s' is not a material model (known:", desc->model ? desc->model : "(null)");
        for (size_t i = 0; i < NMODELS && len < sizeof error->reason; ++i) {
            len += (size_t)snprintf(error->reason + len, sizeof error->reason - len, " %s%s", models[i]->name,
                                    i + 1 < NMODELS ? "," : ")");
        }
        return false;
    }
    error->field = model->validate(desc, error->reason, sizeof error->reason);
    return error->field == NULL;
}

fn_material fn_model_material(const fn_bsdf_model *model, const fn_material_desc *desc)
{
    fn_material m = {.model = model};
    model->init(&m, desc);
    m.params.model = model->name; /* the caller's string may not outlive the material */
    return m;
}

fn_status fn_material_create(fn_context *ctx, const fn_material_desc *desc, fn_material **out)
{
    *out = NULL;
    const fn_bsdf_model *model = model_named(desc->model);
    if (!model) {
        char known[256] = "";
        for (size_t i = 0; i < NMODELS; ++i) {
            size_t len = strlen(known);
            snprintf(known + len, sizeof known - len, "%s%s", i ? ", " : "", models[i]->name);
        }
        return fn_fail(ctx, FN_ERROR_UNKNOWN_NAME, "unknown material type '%s' (known: %s)",
                       desc->model ? desc->model : "(null)", known);
    }
    fn_material_error error;
    if (!fn_material_validate(desc, &error)) {
        return fn_fail(ctx, FN_ERROR_INPUT, "%s %s %s", model->name, error.field, error.reason);
    }
    fn_material *m = malloc(sizeof *m);
    if (!m) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory creating a material");
    }
    *m = fn_model_material(model, desc);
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
    s->diffuse = false; /* set by the models with a diffuse lobe */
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
