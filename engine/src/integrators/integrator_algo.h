/* The table every light transport algorithm provides (one algorithm per file in this folder). */
#ifndef FN_INTEGRATOR_ALGO_H
#define FN_INTEGRATOR_ALGO_H

#include "fn_integrator.h"

typedef struct fn_integrator_algo {
    const char *name;
    fn_rgb (*radiance)(const fn_integrator *integ, const fn_scene *scene, const fn_accel *accel,
                       const fn_ray *ray, fn_rng *rng, fn_path_counters *counters);
} fn_integrator_algo;

struct fn_integrator {
    const fn_integrator_algo *algo;
    uint32_t max_depth;
    fn_fault fault;
};

extern const fn_integrator_algo fn_integrator_path;

#endif
