/* Integrators: lookup by name and settings. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "integrator_algo.h"

static const fn_integrator_algo *const algos[] = {&fn_integrator_path};
static const char *const algo_names[] = {"path", NULL};
static const char *const fault_names[FN_FAULT_COUNT] = {"none", "no-light-cosine", "no-surface-cosine",
                                                         "no-rr-division", "nan-sample"};

const char *const *fn_integrator_names(void) { return algo_names; }

const char *fn_fault_name(fn_fault f) { return f < FN_FAULT_COUNT ? fault_names[f] : "unknown"; }

fn_fault fn_fault_from_name(const char *name)
{
    for (int i = 0; i < FN_FAULT_COUNT; ++i) {
        if (strcmp(name, fault_names[i]) == 0) {
            return (fn_fault)i;
        }
    }
    return FN_FAULT_COUNT;
}

fn_status fn_integrator_create(fn_context *ctx, const char *name, fn_integrator **out)
{
    *out = NULL;
    for (size_t i = 0; i < sizeof algos / sizeof algos[0]; ++i) {
        if (strcmp(name, algos[i]->name) == 0) {
            fn_integrator *integ = calloc(1, sizeof *integ);
            if (!integ) {
                return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory creating integrator '%s'", name);
            }
            integ->algo = algos[i];
            integ->max_depth = 64;
            *out = integ;
            return FN_OK;
        }
    }
    return fn_fail(ctx, FN_ERROR_UNKNOWN_NAME, "unknown integrator '%s' (known: path)", name);
}

void fn_integrator_release(fn_integrator *integ) { free(integ); }

const char *fn_integrator_name(const fn_integrator *integ) { return integ->algo->name; }

void fn_integrator_set_max_depth(fn_integrator *integ, uint32_t max_depth) { integ->max_depth = max_depth; }

void fn_integrator_set_fault(fn_integrator *integ, fn_fault fault) { integ->fault = fault; }

fn_rgb fn_integrator_radiance(const fn_integrator *integ, const fn_scene *scene, const fn_accel *accel,
                              const fn_ray *ray, fn_rng *rng, fn_path_counters *counters)
{
    if (integ->fault == FN_FAULT_NAN_SAMPLE && fn_rng_float(rng) < 1.0f / 16.0f) {
        return fn_rgb3(NAN, 0.0f, 0.0f);
    }
    return integ->algo->radiance(integ, scene, accel, ray, rng, counters);
}
