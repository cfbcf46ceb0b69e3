/* fn_light.h: lights and their samples; a light set (fn_light_set.h) holds a scene's lights.
 *
 * A scene's lights are the lights it declares (point, spot, environment) plus one area light per
 * emissive primitive (or per quad: fn_light_set.h). Units, as in Cycles: point and spot lights have
 * radiant intensity I in W/sr, so a surface at distance d facing the light receives irradiance
 * I / d^2; an emitter of radiance L and the constant environment of radiance L are seen by the
 * camera with pixel value L.
 *
 * Next-event estimation picks one light with probability proportional to its power (the mean of its
 * RGB power; the environment beside other lights takes half: fn_light_set.h), then a point or direction on it: triangles uniformly by area, spheres uniformly in the
 * cone they subtend (by area from inside), the environment uniformly over the sphere. Every pdf is
 * with respect to solid angle at the receiver and includes the probability of picking the light. */
#ifndef FN_LIGHT_H
#define FN_LIGHT_H

#include <stdbool.h>
#include <stdint.h>
#include "fn_vec.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum fn_light_kind {
    FN_LIGHT_POINT,
    FN_LIGHT_SPOT,
    FN_LIGHT_ENVIRONMENT,
    FN_LIGHT_AREA, /* made by the light set from an emissive primitive; not declared */
} fn_light_kind;

typedef struct fn_light_desc {
    fn_light_kind kind;
    fn_vec3 position;  /* point, spot */
    fn_vec3 direction; /* spot: the axis it shines along (need not be unit) */
    fn_rgb intensity;  /* point, spot: W/sr (on the axis for a spot) */
    /* spot, as Cycles 3.4: full cone angle in degrees, and the fraction of it over which the
     * light fades in (smoothstep); within the cone the intensity also falls with the cosine
     * to the axis, as Cycles' spot_attenuation does. */
    float spot_size;
    float spot_blend;
    fn_rgb radiance; /* environment: radiance arriving from every direction */
} fn_light_desc;

/* One light sample for a receiver at a point. */
typedef struct fn_light_sample {
    fn_vec3 wi;      /* unit direction from the receiver towards the light */
    float dist;      /* distance to the light point; INFINITY for the environment */
    fn_rgb li;       /* incident radiance along wi (for delta lights: I / d^2, the irradiance) */
    float pdf;       /* solid angle, including the choice of light; for delta lights that choice alone */
    bool delta;      /* a point or spot light: no BSDF sample can hit it (no MIS weight) */
    uint32_t light;  /* index in the light set */
    /* the light point and its error bound and unit normal, for the shadow ray (area lights) */
    fn_vec3 p, p_error, n;
} fn_light_sample;

/* Radiant intensity (W/sr) of a point or spot light towards the unit direction w leaving it. */
fn_rgb fn_light_intensity(const fn_light_desc *light, fn_vec3 w);

#ifdef __cplusplus
}
#endif
#endif
