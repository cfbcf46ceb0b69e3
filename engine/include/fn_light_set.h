/* fn_light_set.h: the lights of a scene and how light sampling picks among them.
 *
 * A light set holds the declared lights (point, spot, environment: fn_light.h) and, once committed
 * over the primitives, one area light per primitive whose material emits, except that two
 * consecutive triangles of one material that tile a parallelogram exactly (a quad's halves) are one
 * light, sampled as the parallelogram. Lights are numbered in that order: the declared lights as
 * added, then the area lights in primitive order. A scene owns one (fn_scene_lights); it can also
 * be built alone, over any primitives.
 *
 * Choosing a light: light i with probability pmf_i = P_i / sum P, P the mean of its RGB power
 * (fn_light.h lists them), except that the environment, when there are other lights, takes half
 * whatever its power (light_set.c says why); found by binary search of the cumulative shares, so a
 * zero-power light is never chosen. Every pdf below is with respect to
 * solid angle at the receiver and includes pmf_i, so MIS weights compare like with like. */
#ifndef FN_LIGHT_SET_H
#define FN_LIGHT_SET_H

#include <stdbool.h>
#include <stdint.h>
#include "fn_context.h"
#include "fn_geometry.h"
#include "fn_light.h"
#include "fn_material.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct fn_light_set fn_light_set;

fn_status fn_light_set_create(fn_context *ctx, fn_light_set **out);
void fn_light_set_release(fn_light_set *set); /* accepts NULL */

/* Declares a point, spot or environment light (at most one environment) after checking it: finite
 * positions and directions, non-negative finite intensities and radiances, spot_size in (0, 180]
 * degrees, spot_blend in [0, 1]. Only before commit. */
fn_status fn_light_set_add(fn_light_set *set, const fn_light_desc *light);

/* The material of primitive prim (for commit). */
typedef const fn_material *(*fn_prim_material_fn)(const void *user, uint32_t prim);

/* Adds an area light for every triangle and sphere whose material emits and prepares the power
 * distribution. The set keeps pointers to the primitives and materials: they must not change or go
 * away while it lives. Analytic surfaces (prims->surfaces) cannot be sampled and must not emit. */
fn_status fn_light_set_commit(fn_light_set *set, const fn_prims *prims, fn_prim_material_fn material_of,
                              const void *user);

uint32_t fn_light_set_count(const fn_light_set *set);
fn_light_kind fn_light_set_kind(const fn_light_set *set, uint32_t light);
/* What was declared; an area light's has only kind = FN_LIGHT_AREA. */
const fn_light_desc *fn_light_set_desc(const fn_light_set *set, uint32_t light);
/* The probability with which light sampling picks this light (its share of the power). */
float fn_light_set_pmf(const fn_light_set *set, uint32_t light);
/* The light u in [0, 1) picks, with its pmf; UINT32_MAX when no light carries power. */
uint32_t fn_light_set_choose(const fn_light_set *set, float u, float *pmf);

/* Next-event estimation: u0 chooses a light, (u1, u2) a point or direction on it, for a receiver at
 * ref. False when there is no light or the sample carries nothing. */
bool fn_light_set_sample(const fn_light_set *set, fn_vec3 ref, float u0, float u1, float u2, fn_light_sample *ls);
/* The sample of one point or spot light for a receiver at ref, pdf 1 (no choice); false for the
 * other kinds and when it sends nothing towards ref. For integrators that sum every light. */
bool fn_light_set_delta_sample(const fn_light_set *set, uint32_t light, fn_vec3 ref, fn_light_sample *ls);
/* The density with which fn_light_set_sample yields direction wi from ref to the point p (unit
 * normal n) of primitive prim: 0 if prim does not emit. For MIS after BSDF sampling hit it. */
float fn_light_set_pdf_prim(const fn_light_set *set, fn_vec3 ref, uint32_t prim, fn_vec3 p, fn_vec3 n, fn_vec3 wi);
/* Radiance arriving from direction dir, for a ray that leaves the scene along it; black without an
 * environment. */
fn_rgb fn_light_set_environment_radiance(const fn_light_set *set, fn_vec3 dir);
/* The density with which fn_light_set_sample yields the escaping direction dir. */
float fn_light_set_environment_pdf(const fn_light_set *set, fn_vec3 dir);

#ifdef __cplusplus
}
#endif
#endif
