/* fn_integrator.h: light transport algorithms, chosen by name ("path": next-event estimation with
 * indirect hemisphere sampling and Russian roulette). One algorithm per file under src/integrators/. */
#ifndef FN_INTEGRATOR_H
#define FN_INTEGRATOR_H

#include <stdint.h>
#include "fn_accel.h"
#include "fn_context.h"
#include "fn_rng.h"
#include "fn_scene.h"

typedef struct fn_integrator fn_integrator;

/* Deliberate errors, so that tests can show that they catch them. Never set in production. */
typedef enum fn_fault {
    FN_FAULT_NONE = 0,
    FN_FAULT_NO_LIGHT_COSINE,    /* drop cos theta' at the emitter in light sampling */
    FN_FAULT_NO_SURFACE_COSINE,  /* drop cos theta at the receiver in light sampling */
    FN_FAULT_NO_RR_DIVISION,     /* Russian roulette without dividing by the survival probability */
    FN_FAULT_NAN_SAMPLE,         /* one path in 16 (by its first random number) returns NaN */
    FN_FAULT_COUNT
} fn_fault;

const char *fn_fault_name(fn_fault f);
/* FN_FAULT_COUNT when the name is unknown. */
fn_fault fn_fault_from_name(const char *name);

const char *const *fn_integrator_names(void);
fn_status fn_integrator_create(fn_context *ctx, const char *name, fn_integrator **out);
void fn_integrator_release(fn_integrator *integ); /* accepts NULL */
const char *fn_integrator_name(const fn_integrator *integ);

/* Bounces after the camera ray: 0 shows emitters only, 1 adds direct light, and so on. */
void fn_integrator_set_max_depth(fn_integrator *integ, uint32_t max_depth);
void fn_integrator_set_fault(fn_integrator *integ, fn_fault fault);

/* What one camera path cost, for rays-per-second figures. */
typedef struct fn_path_counters {
    uint64_t rays;
} fn_path_counters;

/* The radiance arriving along -ray->dir at ray->org, one Monte Carlo estimate. */
fn_rgb fn_integrator_radiance(const fn_integrator *integ, const fn_scene *scene, const fn_accel *accel,
                              const fn_ray *ray, fn_rng *rng, fn_path_counters *counters);

#endif
