/* Bounding volume hierarchy split at the median primitive (by centroid) on the longest axis of the
 * centroid bounds, as in pbrt's "equal counts" split, in the shared binary layout (bvh_binary.h). */
#include <stdlib.h>
#include <string.h>

#include "bvh_binary.h"
#include "select_kth.h"



typedef struct bvh {
    fn_bvh2_node *nodes;
    uint32_t nnodes;
    uint32_t *prim_ids;
} bvh;

typedef struct builder {
    bvh *tree;
    uint32_t leaf_max;
    fn_bbox *prim_box;
    fn_vec3 *centroid;
    fn_accel_stats *stats;
    double inner_area, leaf_area; /* sums for the SAH cost */
} builder;

static float centroid_on(const builder *b, uint32_t prim, int axis) { return fn_vget(b->centroid[prim], axis); }

static inline float centroid_key(const builder *b, const uint32_t *id, int axis) { return centroid_on(b, *id, axis); }

FN_DEFINE_SELECT_KTH(select_kth, uint32_t, const builder *, centroid_key)

static uint32_t build_node(builder *b, uint32_t first, uint32_t count, uint32_t depth)
{
    bvh *t = b->tree;
    uint32_t index = t->nnodes++;
    fn_bvh2_node *node = &t->nodes[index];
    fn_bbox box = fn_bbox_empty(), cbox = fn_bbox_empty();
    for (uint32_t i = first; i < first + count; ++i) {
        box = fn_bbox_union(box, b->prim_box[t->prim_ids[i]]);
        cbox = fn_bbox_add_point(cbox, b->centroid[t->prim_ids[i]]);
    }
    node->box = box;
    int axis = fn_bbox_longest_axis(cbox);
    /* All centroids equal: no split separates them, so they share a leaf. */
    bool flat = !(fn_vget(cbox.hi, axis) > fn_vget(cbox.lo, axis));
    if (count <= b->leaf_max || flat || depth + 1 >= FN_BVH2_MAX_DEPTH || count > UINT16_MAX) {
        if (count <= UINT16_MAX) {
            node->offset = first;
            node->count = (uint16_t)count;
            node->axis = 0;
            b->stats->leaves++;
            b->leaf_area += (double)count * fn_bbox_area(box);
            b->stats->depth = depth > b->stats->depth ? depth : b->stats->depth;
            b->stats->max_leaf_prims = count > b->stats->max_leaf_prims ? count : b->stats->max_leaf_prims;
            return index;
        }
    }
    uint32_t half = count / 2;
    select_kth(b, t->prim_ids, first, first + count, first + half, axis);
    node->count = 0;
    node->axis = (uint16_t)axis;
    b->inner_area += fn_bbox_area(box);
    build_node(b, first, half, depth + 1);
    uint32_t second = build_node(b, first + half, count - half, depth + 1);
    t->nodes[index].offset = second;
    return index;
}

static void bvh_release(void *impl)
{
    bvh *t = impl;
    if (t) {
        free(t->nodes);
        free(t->prim_ids);
        free(t);
    }
}

static const fn_accel_param_spec bvh_params[] = {
    {"leaf_size", 4, 1, 255, "a node with at most this many primitives becomes a leaf"},
    {NULL, 0, 0, 0, NULL},
};

static fn_status bvh_build(fn_context *ctx, const fn_prims *prims, const fn_accel_params *params, void **impl,
                           fn_accel_stats *stats)
{
    uint32_t n = fn_prims_count(prims);
    bvh *t = calloc(1, sizeof *t);
    builder b = {t, (uint32_t)params->value[0], NULL, NULL, stats, 0.0, 0.0};
    if (t) {
        /* A binary tree with leaves of at least one primitive has at most 2n - 1 nodes. */
        t->nodes = malloc(((size_t)n * 2 + 1) * sizeof *t->nodes);
        t->prim_ids = malloc(((size_t)n + 1) * sizeof *t->prim_ids);
        b.prim_box = malloc(((size_t)n + 1) * sizeof *b.prim_box);
        b.centroid = malloc(((size_t)n + 1) * sizeof *b.centroid);
    }
    if (!t || !t->nodes || !t->prim_ids || !b.prim_box || !b.centroid) {
        bvh_release(t);
        free(b.prim_box);
        free(b.centroid);
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory building a BVH over %u primitives", n);
    }
    for (uint32_t i = 0; i < n; ++i) {
        t->prim_ids[i] = i;
        b.prim_box[i] = fn_prims_bounds_of(prims, i);
        b.centroid[i] = fn_bbox_centre(b.prim_box[i]);
    }
    if (n > 0) {
        build_node(&b, 0, n, 0);
    }
    free(b.prim_box);
    free(b.centroid);
    stats->nodes = t->nnodes;
    stats->memory_bytes = (size_t)t->nnodes * sizeof(fn_bvh2_node) + (size_t)n * sizeof(uint32_t);
    double root_area = n > 0 ? fn_bbox_area(t->nodes[0].box) : 0.0;
    stats->sah_cost = root_area > 0.0 ? (b.inner_area + b.leaf_area) / root_area : (double)n;
    *impl = t;
    return FN_OK;
}

static bool bvh_closest(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_hit *hit,
                        fn_trace_counts *counts)
{
    const bvh *t = impl;
    return fn_bvh2_traverse(t->nodes, t->nnodes, t->prim_ids, prims, ray, hit, false, counts);
}

static bool bvh_any(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_trace_counts *counts)
{
    const bvh *t = impl;
    fn_hit hit;
    return fn_bvh2_traverse(t->nodes, t->nnodes, t->prim_ids, prims, ray, &hit, true, counts);
}

const fn_accel_backend fn_accel_bvh_median = {"bvh-median", bvh_params, bvh_build, bvh_closest, bvh_any, bvh_release};
