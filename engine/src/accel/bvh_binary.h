/* Internal: the binary BVH layout shared by "bvh-median" and "bvh-sah", and its traversal. Nodes
 * lie in one flat array in depth-first order: an inner node's first child follows it, the second is
 * at `offset`. */
#ifndef FN_BVH_BINARY_H
#define FN_BVH_BINARY_H

#include "accel_backend.h"

/* No leaf is deeper than this (root = 0); the builders guarantee it, traversal stacks rely on it. */
#define FN_BVH2_MAX_DEPTH 128

typedef struct fn_bvh2_node {
    fn_bbox box;
    uint32_t offset; /* leaf: first index into prim_ids; inner: second child */
    uint16_t count;  /* leaf: primitive count (>= 1); inner: 0 */
    uint16_t axis;   /* inner: the split axis, for front-to-back order */
} fn_bvh2_node;

/* Walks the tree front to back (the child on the near side of the split axis first). With any_hit
 * it stops at the first hit. counts may be NULL. */
bool fn_bvh2_traverse(const fn_bvh2_node *nodes, uint32_t nnodes, const uint32_t *prim_ids, const fn_prims *prims,
                      const fn_ray *ray, fn_hit *hit, bool any_hit, fn_trace_counts *counts);

#endif
