/* The table of functions every BSDF model provides (one model per file in this folder). */
#ifndef FN_MATERIAL_MODEL_H
#define FN_MATERIAL_MODEL_H

#include "fn_material.h"

struct fn_material {
    const struct fn_bsdf_model *model;
    fn_rgb albedo;
    fn_rgb emission;
    bool two_sided_emission;
};

typedef struct fn_bsdf_model {
    const char *name;
    fn_rgb (*eval)(const fn_material *m, fn_vec3 n, fn_vec3 wo, fn_vec3 wi);
    float (*pdf)(const fn_material *m, fn_vec3 n, fn_vec3 wo, fn_vec3 wi);
    bool (*sample)(const fn_material *m, fn_vec3 n, fn_vec3 wo, float u1, float u2, fn_bsdf_sample *s);
} fn_bsdf_model;

extern const fn_bsdf_model fn_model_lambert;
extern const fn_bsdf_model fn_model_black;

#endif
