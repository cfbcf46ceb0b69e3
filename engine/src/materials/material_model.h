/* The table of functions every BSDF model provides (one model per file in this folder). */
#ifndef FN_MATERIAL_MODEL_H
#define FN_MATERIAL_MODEL_H

#include <stddef.h>

#include "fn_material.h"

struct fn_material {
    const struct fn_bsdf_model *model;
    fn_rgb albedo;
    fn_rgb emission;
    bool two_sided_emission;
    fn_rgb specular;
    float roughness;
    float ior;
    float exponent;
    const fn_texture *albedo_texture;
};

/* The albedo at the shading point (textured or constant); m->albedo bounds it per channel. */
static inline fn_rgb fn_model_albedo(const fn_material *m, const fn_shading *sh)
{
    if (!m->albedo_texture) {
        return m->albedo;
    }
    fn_texture_point at = {sh->p, sh->u, sh->v};
    return fn_texture_eval(m->albedo_texture, &at);
}

typedef struct fn_bsdf_model {
    const char *name;
    fn_rgb (*eval)(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi);
    float (*pdf)(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi);
    bool (*sample)(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1, float u2,
                   fn_bsdf_sample *s);
    bool specular; /* only delta lobes */
    /* Checks the model's parameters and fills defaults; NULL when it has none. On failure writes a
     * message into err. */
    bool (*validate)(fn_material *m, char *err, size_t errlen);
    bool transmits; /* has a transmission lobe: light passes to the other side */
} fn_bsdf_model;

extern const fn_bsdf_model fn_model_lambert;
extern const fn_bsdf_model fn_model_black;
extern const fn_bsdf_model fn_model_mirror;
extern const fn_bsdf_model fn_model_dielectric;
extern const fn_bsdf_model fn_model_phong;
extern const fn_bsdf_model fn_model_conductor;
extern const fn_bsdf_model fn_model_rough_dielectric;

#endif
