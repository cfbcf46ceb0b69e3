/* Binary bounding volume hierarchy built with the binned surface area heuristic (bvh_sah_build.c).
 * 32-byte nodes in one flat array in depth-first order, walked front to back (bvh_binary.c). */
#include <stdlib.h>

#include "bvh_sah_build.h"

static void sah_release(void *impl)
{
    fn_sah_tree *t = impl;
    if (t) {
        fn_sah_tree_free(t);
        free(t);
    }
}

/* The split decision's costs are the build's only; the stats' sah_cost always uses C_node = C_prim
 * = 1, so that trees built with different settings compare. */
static const fn_accel_param_spec sah_params[] = {
    {"bins", 16, 8, FN_SAH_MAX_BINS, "centroid bins per axis for the split search"},
    {"traversal_cost", 1, 0, 100, "SAH cost of visiting an inner node, relative to intersection_cost"},
    {"intersection_cost", 1, 0.01, 100, "SAH cost of one ray-primitive test"},
    {"max_leaf_size", 8, 1, 255, "larger nodes are always split unless their centroids coincide"},
    {NULL, 0, 0, 0, NULL},
};

static fn_status sah_build(fn_context *ctx, const fn_prims *prims, const fn_accel_params *params, void **impl,
                           fn_accel_stats *stats)
{
    fn_sah_tree *t = calloc(1, sizeof *t);
    if (!t) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "accelerator 'bvh-sah': out of memory");
    }
    fn_sah_config cfg = fn_sah_config_from(params);
    fn_status st = fn_sah_build(ctx, "bvh-sah", prims, &cfg, t);
    if (st != FN_OK) {
        free(t);
        return st;
    }
    stats->nodes = t->nnodes;
    stats->leaves = t->leaves;
    stats->depth = t->depth;
    stats->max_leaf_prims = t->max_leaf_prims;
    stats->memory_bytes = (size_t)t->nnodes * sizeof(fn_sah_node) + (size_t)t->nprims * sizeof(uint32_t);
    stats->sah_cost = fn_sah_tree_cost(t);
    *impl = t;
    return FN_OK;
}

static bool sah_closest(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_hit *hit,
                        fn_trace_counts *counts)
{
    const fn_sah_tree *t = impl;
    return fn_bvh2_traverse(t->nodes, t->nnodes, t->prim_ids, prims, ray, hit, false, counts);
}

static bool sah_any(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_trace_counts *counts)
{
    const fn_sah_tree *t = impl;
    fn_hit hit;
    return fn_bvh2_traverse(t->nodes, t->nnodes, t->prim_ids, prims, ray, &hit, true, counts);
}

const fn_accel_backend fn_accel_bvh_sah = {"bvh-sah", sah_params, sah_build, sah_closest, sah_any, sah_release};
