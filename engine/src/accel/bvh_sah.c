/* Binary bounding volume hierarchy built with the binned surface area heuristic (bvh_sah_build.c).
 * 32-byte nodes in one flat array in depth-first order, walked front to back with a stack. */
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

/* Walks the tree front to back. With any_hit it stops at the first hit. */
static bool traverse(const fn_sah_tree *t, const fn_prims *prims, const fn_ray *ray, fn_hit *hit, bool any_hit,
                     fn_trace_counts *counts)
{
    if (t->nnodes == 0) {
        return false;
    }
    fn_ray r = *ray;
    fn_ray_inv inv = fn_ray_inverse(&r);
    /* The sign of 1/d, not of d, so that -0 counts as negative like the slab test does. */
    bool dir_neg[3] = {inv.inv_dir.x < 0.0f, inv.inv_dir.y < 0.0f, inv.inv_dir.z < 0.0f};
    uint32_t stack[FN_SAH_MAX_DEPTH];
    uint32_t top = 0;
    uint32_t node = 0;
    bool found = false;
    uint64_t visited = 0, tested = 0;
    for (;;) {
        const fn_sah_node *nd = &t->nodes[node];
        visited++;
        if (fn_bbox_intersect(nd->box, &r, &inv, NULL, NULL)) {
            if (nd->count > 0) {
                tested += nd->count;
                for (uint32_t i = nd->offset; i < nd->offset + nd->count; ++i) {
                    if (fn_prims_intersect(prims, t->prim_ids[i], &r, hit)) {
                        found = true;
                        if (any_hit) {
                            break;
                        }
                        r.tmax = hit->t;
                    }
                }
                if (found && any_hit) {
                    break;
                }
            } else if (dir_neg[nd->axis]) {
                stack[top++] = node + 1;
                node = nd->offset;
                continue;
            } else {
                stack[top++] = nd->offset;
                node = node + 1;
                continue;
            }
        }
        if (top == 0) {
            break;
        }
        node = stack[--top];
    }
    if (counts) {
        counts->nodes_visited += visited;
        counts->prims_tested += tested;
    }
    return found;
}

static bool sah_closest(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_hit *hit,
                        fn_trace_counts *counts)
{
    return traverse(impl, prims, ray, hit, false, counts);
}

static bool sah_any(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_trace_counts *counts)
{
    fn_hit hit;
    return traverse(impl, prims, ray, &hit, true, counts);
}

const fn_accel_backend fn_accel_bvh_sah = {"bvh-sah", sah_params, sah_build, sah_closest, sah_any, sah_release};
