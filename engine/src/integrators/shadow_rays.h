/* Shared by the integrators that sample lights: the shadow-ray test and the MIS weight. */
#ifndef FN_SHADOW_RAYS_H
#define FN_SHADOW_RAYS_H

#include "fn_accel.h"
#include "fn_integrator.h"
#include "fn_scene.h"

/* A shadow ray stops this fraction short of the light point (pbrt's ShadowEpsilon): both ends
 * are already offset by their error bounds, this keeps the light's own surface out of the test. */
#define FN_SHADOW_EPSILON 1e-4f

/* Whether the segment from the surface point to the light sample (or, for the environment, the
 * ray towards it) is unblocked; counts the ray. */
bool fn_light_sample_unoccluded(const fn_accel *accel, const fn_surface_point *sp, const fn_light_sample *ls,
                                fn_path_counters *counters);

/* Veach's power heuristic for one sample of each strategy: f^2 / (f^2 + g^2). */
static inline float fn_power_heuristic(float f, float g)
{
    float f2 = f * f, g2 = g * g;
    return f2 + g2 > 0.0f ? f2 / (f2 + g2) : 0.0f;
}

#endif
