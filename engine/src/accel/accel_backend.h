/* The table of functions every accelerator backend provides (one backend per file here). */
#ifndef FN_ACCEL_BACKEND_H
#define FN_ACCEL_BACKEND_H

#include "fn_accel.h"

typedef struct fn_accel_backend {
    const char *name;
    /* Builds the structure over prims and returns it in *impl; fills the shape statistics
     * (nodes, leaves, depth, memory, SAH cost). */
    fn_status (*build)(fn_context *ctx, const fn_prims *prims, void **impl, fn_accel_stats *stats);
    bool (*closest_hit)(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_hit *hit);
    bool (*any_hit)(const void *impl, const fn_prims *prims, const fn_ray *ray);
    void (*release)(void *impl);
} fn_accel_backend;

extern const fn_accel_backend fn_accel_brute;
extern const fn_accel_backend fn_accel_bvh_median;

#endif
