/* fn_material.h: materials. A material is a BSDF model, chosen by name from a table of function
 * pointers (one model per file under src/materials/), plus optional emission. Conventions:
 * directions point away from the surface; eval returns f(wo, wi) without the cosine; a sample's
 * weight is f |cos theta_i| / pdf; radiance in W / (m^2 sr) (unitless linear RGB in practice). */
#ifndef FN_MATERIAL_H
#define FN_MATERIAL_H

#include <stdbool.h>
#include "fn_context.h"
#include "fn_vec.h"

typedef struct fn_material fn_material;

typedef struct fn_material_desc {
    const char *model;     /* "diffuse" (Lambert) or "emission" (black, emits only) */
    fn_rgb albedo;         /* diffuse reflectance in [0, 1] */
    fn_rgb emission;       /* emitted radiance; black for none */
    bool two_sided_emission; /* default: emits only on the side the normal faces */
} fn_material_desc;

typedef struct fn_bsdf_sample {
    fn_vec3 wi;
    fn_rgb weight; /* f |cos| / pdf */
    float pdf;
} fn_bsdf_sample;

/* Checks the description (known model, albedo in [0, 1], finite non-negative emission). */
fn_status fn_material_create(fn_context *ctx, const fn_material_desc *desc, fn_material **out);
void fn_material_release(fn_material *m); /* accepts NULL */

const char *fn_material_model(const fn_material *m);
fn_rgb fn_material_eval(const fn_material *m, fn_vec3 n, fn_vec3 wo, fn_vec3 wi);
float fn_material_pdf(const fn_material *m, fn_vec3 n, fn_vec3 wo, fn_vec3 wi);
bool fn_material_sample(const fn_material *m, fn_vec3 n, fn_vec3 wo, float u1, float u2,
                        fn_bsdf_sample *s);
/* Radiance leaving the surface towards w (unit, pointing away from it); n is the geometric normal. */
fn_rgb fn_material_emitted(const fn_material *m, fn_vec3 n, fn_vec3 w);
bool fn_material_is_emissive(const fn_material *m);
/* Emitted power per unit area over both sides (pi L for one side), for light selection. */
fn_rgb fn_material_exitance(const fn_material *m);

#endif
