/* Brute force: every primitive for every ray. The reference every other backend is tested against. */
#include "accel_backend.h"

static fn_status brute_build(fn_context *ctx, const fn_prims *prims, const fn_accel_params *params, void **impl,
                             fn_accel_stats *stats)
{
    (void)ctx;
    (void)params;
    *impl = NULL;
    stats->leaves = 1;
    stats->max_leaf_prims = fn_prims_count(prims);
    /* One leaf holding everything: the SAH cost is the primitive count. */
    stats->sah_cost = fn_prims_count(prims);
    return FN_OK;
}

static bool brute_closest(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_hit *hit,
                          fn_trace_counts *counts)
{
    (void)impl;
    fn_ray r = *ray;
    bool found = false;
    uint32_t n = fn_prims_count(prims);
    if (counts) {
        counts->prims_tested += n;
    }
    for (uint32_t i = 0; i < n; ++i) {
        if (fn_prims_intersect(prims, i, &r, hit)) {
            r.tmax = hit->t;
            found = true;
        }
    }
    return found;
}

static bool brute_any(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_trace_counts *counts)
{
    (void)impl;
    fn_hit hit;
    uint32_t n = fn_prims_count(prims);
    for (uint32_t i = 0; i < n; ++i) {
        if (fn_prims_intersect(prims, i, ray, &hit)) {
            if (counts) {
                counts->prims_tested += i + 1;
            }
            return true;
        }
    }
    if (counts) {
        counts->prims_tested += n;
    }
    return false;
}

static void brute_release(void *impl) { (void)impl; }

const fn_accel_backend fn_accel_brute = {"brute", NULL, brute_build, brute_closest, brute_any, brute_release};
