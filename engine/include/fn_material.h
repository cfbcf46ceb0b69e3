/* fn_material.h: materials. A material is a BSDF model, chosen by name (fn_material_registered()) from a
 * table of function pointers, one model per file under src/materials/, with that model's own
 * parameters. Conventions: directions point away from the surface; eval returns f(wo, wi) without
 * the cosine; a sample's weight is f |cos theta_i| / pdf; radiance in W / (m^2 sr) (unitless linear
 * RGB in practice). */
#ifndef FN_MATERIAL_H
#define FN_MATERIAL_H

#include <stdbool.h>
#include "fn_context.h"
#include "fn_texture.h"
#include "fn_vec.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fn_material fn_material;

/* Each model's parameters. A member's name is its key in the scene format (docs/scene-format.md);
 * where a default is named, zero means it. A texture must outlive the material (a scene owns its
 * textures: fn_scene_add_texture). */

/* "diffuse": Lambertian reflection, f = albedo / pi, which may also emit. */
typedef struct fn_material_diffuse {
    fn_rgb albedo;                    /* in [0, 1] */
    const fn_texture *albedo_texture; /* when set, the albedo varies over the surface (values in [0, 1]) */
    fn_rgb emission;                  /* emitted radiance, finite and non-negative; black for none */
    bool two_sided;                   /* emits on both sides; else only on the side the normal faces */
} fn_material_diffuse;

/* "emission": a black surface that emits. */
typedef struct fn_material_emission {
    fn_rgb radiance; /* finite and non-negative */
    bool two_sided;
} fn_material_emission;

/* "mirror": perfect specular reflection. */
typedef struct fn_material_mirror {
    fn_rgb specular; /* the reflectance, in [0, 1]; default white (lossless) */
} fn_material_mirror;

/* "dielectric": smooth glass. */
typedef struct fn_material_dielectric {
    float ior; /* index of refraction inside the surface (outside is 1), in (0, 10]; default 1.5 */
} fn_material_dielectric;

/* "phong": energy-normalised Blinn-Phong over a Lambertian base. */
typedef struct fn_material_phong {
    fn_rgb albedo;                    /* in [0, 1], with albedo + specular <= 1 per channel */
    const fn_texture *albedo_texture; /* as diffuse's */
    fn_rgb specular;                  /* in [0, 1] */
    float exponent;                   /* in [1, 1e5]; default 32 */
} fn_material_phong;

/* "conductor": rough metal, GGX microfacets (alpha = roughness^2, as in Cycles). Masking-shadowing
 * is Smith's uncorrelated G1(wo) G1(wi), as Cycles 3.4 computes it, or with height_correlated Heitz
 * 2014's height-correlated form (pbrt-v4), the same for rough-dielectric. */
typedef struct fn_material_conductor {
    fn_rgb specular;        /* tint in [0, 1]; default white */
    float roughness;        /* in (0, 1]; default 0.3 */
    bool height_correlated; /* default false: Cycles 3.4's masking */
} fn_material_conductor;

/* "rough-dielectric": rough glass, GGX microfacets. By default its Fresnel term is taken at the
 * shading normal and splits a reflecting and a refracting lobe, as Blender Cycles 3.4's Glass BSDF
 * does; microfacet_fresnel takes it at each microfacet normal instead (Walter et al. 2007, pbrt-v4). */
typedef struct fn_material_rough_dielectric {
    float ior;               /* finite, positive and not 1; default 1.5 */
    float roughness;         /* in (0, 1]; default 0.3 */
    bool microfacet_fresnel; /* default false: Cycles 3.4's model */
    bool height_correlated;  /* as conductor's */
} fn_material_rough_dielectric;

/* A material description: the model's name and, in the member for that model, its parameters:
 *     fn_material_desc d = {.model = "conductor", .conductor = {.roughness = 0.2f}}; */
typedef struct fn_material_desc {
    const char *model;
    union {
        fn_material_diffuse diffuse;
        fn_material_emission emission;
        fn_material_mirror mirror;
        fn_material_dielectric dielectric;
        fn_material_phong phong;
        fn_material_conductor conductor;
        fn_material_rough_dielectric rough_dielectric;
    };
} fn_material_desc;

/* Why a description is invalid: the parameter at fault, by its member name ("model" when the model
 * is unknown), and the reason, which starts with the value given, e.g. "2 must lie in (0, 1]". */
typedef struct fn_material_error {
    const char *field;
    char reason[256];
} fn_material_error;

/* The models' names, NULL-terminated. */
const char *fn_material_registered(size_t index); /* in order, then NULL */

/* Checks a description against its model; false, with the first bad parameter, when invalid. */
bool fn_material_validate(const fn_material_desc *desc, fn_material_error *error);

/* Validates the description (on failure the message is "MODEL FIELD REASON", or names the known
 * models) and creates the material. */
fn_status fn_material_create(fn_context *ctx, const fn_material_desc *desc, fn_material **out);
void fn_material_release(fn_material *m); /* accepts NULL */

/* Where a BSDF is evaluated: the point and the unit geometric normal as the primitive defines it
 * (right-hand rule for triangles, outward for spheres), so that dielectrics know inside from outside. */
typedef struct fn_shading {
    fn_vec3 p;
    fn_vec3 n;
    float u, v; /* texture coordinates (fn_scene_shading) */
} fn_shading;

typedef struct fn_bsdf_sample {
    fn_vec3 wi;
    fn_rgb weight; /* f |cos| / pdf; for a delta lobe, the lobe's reflectance or transmittance */
    float pdf;     /* solid-angle density; for a delta lobe the probability of choosing it */
    bool delta;    /* a perfectly specular direction: eval and pdf of it are 0 */
    bool diffuse;  /* drawn from a diffuse (Lambertian) lobe: the only bounce after which the path
                    * tracer plays Russian roulette (docs/integrators.md) */
} fn_bsdf_sample;

const char *fn_material_model(const fn_material *m);
fn_rgb fn_material_eval(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi);
float fn_material_pdf(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi);
/* uc chooses a lobe, (u1, u2) the direction within it; false when no direction results. */
bool fn_material_sample(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1, float u2,
                        fn_bsdf_sample *s);
/* Whether every lobe is a delta (mirror, smooth glass): light sampling cannot help there. */
bool fn_material_is_specular(const fn_material *m);
/* Whether light can pass through to the other side (glass). */
bool fn_material_transmits(const fn_material *m);
/* Radiance leaving the surface towards w (unit, pointing away from it); n is the geometric normal. */
fn_rgb fn_material_emitted(const fn_material *m, fn_vec3 n, fn_vec3 w);
bool fn_material_is_emissive(const fn_material *m);
/* The diffuse albedo at a shading point: the texture's value there, or the constant albedo. */
fn_rgb fn_material_albedo(const fn_material *m, const fn_shading *sh);
/* Emitted power per unit area over both sides (pi L for one side), for light selection. */
fn_rgb fn_material_exitance(const fn_material *m);

#ifdef __cplusplus
}
#endif
#endif
