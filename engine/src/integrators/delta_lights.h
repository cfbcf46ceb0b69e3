/* Shared by raycast, shadowmap and whitted: direct light from the scene's point and spot lights,
 * every light summed (no light sampling, so no noise), with visibility decided by the caller. */
#ifndef FN_DELTA_LIGHTS_H
#define FN_DELTA_LIGHTS_H

#include "fn_accel.h"
#include "fn_integrator.h"
#include "fn_scene.h"

/* The fraction in [0, 1] of the light sample that reaches the surface point (1 or 0 for a shadow
 * ray, fractional with filtered shadow maps). */
typedef float (*fn_visibility_fn)(const void *user, const fn_accel *accel, const fn_surface_point *sp,
                                  const fn_light_sample *ls, fn_path_counters *counters);

/* Visibility by a shadow ray from the offset surface point to the light position. */
float fn_shadow_ray_visibility(const void *user, const fn_accel *accel, const fn_surface_point *sp,
                               const fn_light_sample *ls, fn_path_counters *counters);

/* sum over point and spot lights of f(wo, wi) I(wi) |cos theta_i| / d^2 * visibility. */
fn_rgb fn_delta_lights_direct(const fn_scene *scene, const fn_accel *accel, const fn_surface_point *sp,
                              const fn_shading *sh, const fn_material *mat, fn_vec3 wo, fn_visibility_fn visibility,
                              const void *user, fn_path_counters *counters);

#endif
