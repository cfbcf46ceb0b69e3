/* Four-wide bounding volume hierarchy (BVH4, as in Embree): the binned SAH binary tree
 * (bvh_sah_build.c) collapsed so that each node holds up to four children, whose boxes are tested
 * against the ray at once with SSE. Hit children are visited nearest first; the stack keeps each
 * child's entry distance so that children beyond the closest hit so far are skipped. Only SSE1
 * instructions are used, so it runs on every x86-64. nodes_visited counts wide nodes and leaves. */
#include <stdlib.h>
#include <string.h>
#include <xmmintrin.h>

#include "bvh_sah_build.h"
#include "geometry/float_error.h"

#define WIDTH 4
/* Each level pushes at most WIDTH - 1 entries and the tree is at most FN_SAH_MAX_DEPTH deep. */
#define STACK_SIZE ((WIDTH - 1) * FN_SAH_MAX_DEPTH + 1)

/* 128 bytes, two cache lines. Empty slots have an empty box (lo = +inf, hi = -inf), which the
 * slab test below never hits for a finite ray. */
typedef struct wide_node {
    _Alignas(64) float bounds[6][WIDTH]; /* [2 axis] lo, [2 axis + 1] hi of each child */
    uint32_t ref[WIDTH];                 /* inner child: node index; leaf: first index into prim_ids */
    uint32_t count[WIDTH];               /* leaf: primitive count; inner child or empty slot: 0 */
} wide_node;

/* The leaves test copies of the primitives stored in leaf order (as Embree's leaves hold their
 * triangles), so that a leaf's primitives are adjacent in memory; the copies go through
 * fn_prims_intersect like the originals, so t is the same. */
typedef struct wide_bvh {
    wide_node *nodes;
    uint32_t nnodes;
    uint32_t nprims;
    fn_prims local;      /* the copies: triangles, then spheres, each in leaf order */
    uint32_t *local_ids; /* leaf slot -> index into `local` */
    uint32_t *orig_ids;  /* index into `local` -> the caller's primitive index */
} wide_bvh;

typedef struct collapser {
    const fn_sah_tree *bin;
    wide_node *nodes;
    uint32_t nnodes;
    fn_accel_stats *stats;
    double inner_area, leaf_area;
} collapser;

static void set_slot(wide_node *nd, int i, fn_bbox box, uint32_t ref, uint32_t count)
{
    nd->bounds[0][i] = box.lo.x;
    nd->bounds[1][i] = box.hi.x;
    nd->bounds[2][i] = box.lo.y;
    nd->bounds[3][i] = box.hi.y;
    nd->bounds[4][i] = box.lo.z;
    nd->bounds[5][i] = box.hi.z;
    nd->ref[i] = ref;
    nd->count[i] = count;
}

/* Makes a wide node of binary node `bnode`: opens the child with the largest area until there
 * are four children or only leaves (Wald et al. 2008; Ernst and Greiner 2008). */
static uint32_t collapse(collapser *c, uint32_t bnode, uint32_t depth)
{
    const fn_sah_node *bn = c->bin->nodes;
    uint32_t index = c->nnodes++;
    uint32_t kids[WIDTH];
    int n = 0;
    if (bn[bnode].count > 0) {
        kids[n++] = bnode; /* a root that is a leaf */
    } else {
        kids[n++] = bnode + 1;
        kids[n++] = bn[bnode].offset;
        while (n < WIDTH) {
            int best = -1;
            float best_area = -1.0f;
            for (int i = 0; i < n; ++i) {
                float a = fn_bbox_area(bn[kids[i]].box);
                if (bn[kids[i]].count == 0 && a > best_area) {
                    best = i;
                    best_area = a;
                }
            }
            if (best < 0) {
                break;
            }
            uint32_t open = kids[best];
            kids[best] = open + 1;
            kids[n++] = bn[open].offset;
        }
    }
    c->inner_area += fn_bbox_area(bn[bnode].box);
    for (int i = 0; i < WIDTH; ++i) {
        if (i >= n) {
            set_slot(&c->nodes[index], i, fn_bbox_empty(), 0, 0);
            continue;
        }
        const fn_sah_node *k = &bn[kids[i]];
        if (k->count > 0) {
            set_slot(&c->nodes[index], i, k->box, k->offset, k->count);
            c->stats->leaves++;
            c->leaf_area += (double)k->count * fn_bbox_area(k->box);
            c->stats->depth = depth + 1 > c->stats->depth ? depth + 1 : c->stats->depth;
            c->stats->max_leaf_prims = k->count > c->stats->max_leaf_prims ? k->count : c->stats->max_leaf_prims;
        } else {
            uint32_t child = collapse(c, kids[i], depth + 1);
            set_slot(&c->nodes[index], i, k->box, child, 0);
        }
    }
    return index;
}

static void wide_release(void *impl)
{
    wide_bvh *w = impl;
    if (w) {
        free(w->nodes);
        free((void *)w->local.triangles);
        free((void *)w->local.spheres);
        free(w->local_ids);
        free(w->orig_ids);
        free(w);
    }
}

/* The stats' sah_cost is that of the wide tree with C_node = C_prim = 1: one cost per wide node
 * (its four box tests count as one step), so it is lower than the binary tree's. */
static const fn_accel_param_spec wide_params[] = {
    {"bins", 16, 8, FN_SAH_MAX_BINS, "centroid bins per axis for the split search"},
    {"traversal_cost", 1, 0, 100, "SAH cost of visiting a binary inner node, relative to intersection_cost"},
    {"intersection_cost", 1, 0.01, 100, "SAH cost of one ray-primitive test"},
    {"max_leaf_size", 8, 1, 255, "larger nodes are always split unless their centroids coincide"},
    {NULL, 0, 0, 0, NULL},
};

/* Copies the primitives in the order of the leaf slots `slot_prims`. */
static bool copy_prims(wide_bvh *w, const fn_prims *prims, const uint32_t *slot_prims)
{
    uint32_t n = w->nprims, nt = prims->ntriangles, ns = prims->nspheres;
    fn_triangle *tris = nt > 0 ? malloc((size_t)nt * sizeof *tris) : NULL;
    fn_sphere *spheres = ns > 0 ? malloc((size_t)ns * sizeof *spheres) : NULL;
    w->local = (fn_prims){tris, nt, spheres, ns};
    w->local_ids = n > 0 ? malloc((size_t)n * sizeof *w->local_ids) : NULL;
    w->orig_ids = n > 0 ? malloc((size_t)n * sizeof *w->orig_ids) : NULL;
    if ((nt > 0 && !tris) || (ns > 0 && !spheres) || (n > 0 && (!w->local_ids || !w->orig_ids))) {
        return false;
    }
    uint32_t ti = 0, si = 0;
    for (uint32_t i = 0; i < n; ++i) {
        uint32_t p = slot_prims[i];
        uint32_t local = p < nt ? ti++ : nt + si++;
        if (p < nt) {
            tris[local] = prims->triangles[p];
        } else {
            spheres[local - nt] = prims->spheres[p - nt];
        }
        w->local_ids[i] = local;
        w->orig_ids[local] = p;
    }
    return true;
}

static fn_status wide_build(fn_context *ctx, const fn_prims *prims, const fn_accel_params *params, void **impl,
                            fn_accel_stats *stats)
{
    fn_sah_tree bin;
    fn_sah_config cfg = fn_sah_config_from(params);
    fn_status st = fn_sah_build(ctx, "bvh-wide", prims, &cfg, &bin);
    if (st != FN_OK) {
        return st;
    }
    wide_bvh *w = calloc(1, sizeof *w);
    /* Every wide node but a leaf root consumes at least one binary inner node. */
    size_t bound = bin.nnodes / 2 + 1;
    wide_node *scratch = bin.nnodes > 0 ? aligned_alloc(_Alignof(wide_node), bound * sizeof *scratch) : NULL;
    if (!w || (bin.nnodes > 0 && !scratch)) {
        free(w);
        free(scratch);
        fn_sah_tree_free(&bin);
        return fn_fail(ctx, FN_ERROR_MEMORY, "accelerator 'bvh-wide': out of memory collapsing the tree");
    }
    w->nprims = bin.nprims;
    if (bin.nnodes > 0) {
        collapser c = {&bin, scratch, 0, stats, 0.0, 0.0};
        collapse(&c, 0, 0);
        /* aligned_alloc wants a multiple of the alignment, which sizeof(wide_node) is. */
        w->nodes = aligned_alloc(_Alignof(wide_node), (size_t)c.nnodes * sizeof *w->nodes);
        if (!w->nodes) {
            free(w);
            free(scratch);
            fn_sah_tree_free(&bin);
            return fn_fail(ctx, FN_ERROR_MEMORY, "accelerator 'bvh-wide': out of memory for %u nodes", c.nnodes);
        }
        memcpy(w->nodes, scratch, (size_t)c.nnodes * sizeof *w->nodes);
        w->nnodes = c.nnodes;
        double root_area = fn_bbox_area(bin.nodes[0].box);
        stats->sah_cost = root_area > 0.0 ? (c.inner_area + c.leaf_area) / root_area : (double)bin.nprims;
    }
    free(scratch);
    free(bin.nodes);
    if (!copy_prims(w, prims, bin.prim_ids)) {
        free(bin.prim_ids);
        wide_release(w);
        return fn_fail(ctx, FN_ERROR_MEMORY, "accelerator 'bvh-wide': out of memory copying %u primitives",
                       bin.nprims);
    }
    free(bin.prim_ids);
    stats->nodes = w->nnodes;
    stats->memory_bytes = (size_t)w->nnodes * sizeof(wide_node) + (size_t)w->nprims * 2 * sizeof(uint32_t) +
                          (size_t)w->local.ntriangles * sizeof(fn_triangle) +
                          (size_t)w->local.nspheres * sizeof(fn_sphere);
    *impl = w;
    return FN_OK;
}

/* Rays with an infinite or NaN component could make (lo - o) * (1 / d) NaN on every plane and so
 * "hit" empty slots; they are rare enough to answer exactly the way brute force does. */
static bool brute_force(const fn_prims *prims, const fn_ray *ray, fn_hit *hit, bool any_hit,
                        fn_trace_counts *counts)
{
    fn_ray r = *ray;
    bool found = false;
    uint32_t n = fn_prims_count(prims), i = 0;
    for (; i < n; ++i) {
        if (fn_prims_intersect(prims, i, &r, hit)) {
            found = true;
            if (any_hit) {
                i++;
                break;
            }
            r.tmax = hit->t;
        }
    }
    if (counts) {
        counts->prims_tested += i;
    }
    return found;
}

typedef struct wide_entry {
    float t; /* entry distance into the child's box */
    uint32_t ref, count;
} wide_entry;

static inline void order(wide_entry *a, wide_entry *b)
{
    if (b->t < a->t) {
        wide_entry tmp = *a;
        *a = *b;
        *b = tmp;
    }
}

static inline bool traverse(const wide_bvh *w, const fn_prims *prims, const fn_ray *ray, fn_hit *hit, bool any_hit,
                            fn_trace_counts *counts)
{
    if (w->nnodes == 0) {
        return false;
    }
    if (!fn_vec3_is_finite(ray->org) || !fn_vec3_is_finite(ray->dir)) {
        return brute_force(prims, ray, hit, any_hit, counts);
    }
    fn_ray r = *ray;
    fn_ray_inv inv = fn_ray_inverse(&r);
    /* The same products as fn_bbox_intersect: (plane - o) * (1 / d), the exit widened by
     * 1 + 2 gamma(3). A zero direction component gives 1 / d = +-inf and, for an origin on the
     * plane, 0 * inf = NaN; min/max below keep their second operand when the first is NaN, so
     * such a plane constrains nothing, which is what the exact test decides for an origin on
     * the slab's boundary. Taking the near plane by the sign of 1 / d keeps empty slots empty. */
    const __m128 ox = _mm_set1_ps(r.org.x), oy = _mm_set1_ps(r.org.y), oz = _mm_set1_ps(r.org.z);
    const __m128 ix = _mm_set1_ps(inv.inv_dir.x), iy = _mm_set1_ps(inv.inv_dir.y), iz = _mm_set1_ps(inv.inv_dir.z);
    const __m128 widen = _mm_set1_ps(1.0f + 2.0f * fn_gamma(3));
    const __m128 tmin = _mm_set1_ps(r.tmin);
    const int nx = inv.inv_dir.x < 0.0f, ny = inv.inv_dir.y < 0.0f, nz = inv.inv_dir.z < 0.0f;
    const int near_x = nx, far_x = 1 - nx, near_y = 2 + ny, far_y = 3 - ny, near_z = 4 + nz, far_z = 5 - nz;
    wide_entry stack[STACK_SIZE];
    uint32_t top = 0;
    wide_entry cur = {r.tmin, 0, 0};
    bool found = false;
    uint64_t visited = 0, tested = 0;
    for (;;) {
        visited++;
        if (cur.count == 0) {
            const wide_node *nd = &w->nodes[cur.ref];
            __m128 tn = tmin, tf = _mm_set1_ps(r.tmax);
            tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(nd->bounds[near_x]), ox), ix), tn);
            tf = _mm_min_ps(_mm_mul_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(nd->bounds[far_x]), ox), ix), widen), tf);
            tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(nd->bounds[near_y]), oy), iy), tn);
            tf = _mm_min_ps(_mm_mul_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(nd->bounds[far_y]), oy), iy), widen), tf);
            tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(nd->bounds[near_z]), oz), iz), tn);
            tf = _mm_min_ps(_mm_mul_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(nd->bounds[far_z]), oz), iz), widen), tf);
            int mask = _mm_movemask_ps(_mm_cmple_ps(tn, tf));
            if (mask != 0) {
                /* Node fetches are what the traversal waits for: start them all now. */
                for (int i = 0; i < WIDTH; ++i) {
                    if ((mask & (1 << i)) && nd->count[i] == 0) {
                        const char *next = (const char *)&w->nodes[nd->ref[i]];
                        _mm_prefetch(next, _MM_HINT_T0);
                        _mm_prefetch(next + 64, _MM_HINT_T0);
                    }
                }
                float tv[WIDTH];
                _mm_storeu_ps(tv, tn);
                wide_entry e[WIDTH];
                int k = 0;
                for (int i = 0; i < WIDTH; ++i) {
                    if (mask & (1 << i)) {
                        e[k++] = (wide_entry){tv[i], nd->ref[i], nd->count[i]};
                    }
                }
                /* Nearest first; the order does not matter to an any-hit query. */
                if (!any_hit) {
                    if (k == 2) {
                        order(&e[0], &e[1]);
                    } else if (k == 3) {
                        order(&e[0], &e[1]);
                        order(&e[1], &e[2]);
                        order(&e[0], &e[1]);
                    } else if (k == 4) {
                        order(&e[0], &e[1]);
                        order(&e[2], &e[3]);
                        order(&e[0], &e[2]);
                        order(&e[1], &e[3]);
                        order(&e[1], &e[2]);
                    }
                }
                for (int i = k - 1; i >= 1; --i) {
                    stack[top++] = e[i];
                }
                cur = e[0];
                continue;
            }
        } else {
            tested += cur.count;
            for (uint32_t i = cur.ref; i < cur.ref + cur.count; ++i) {
                if (fn_prims_intersect(&w->local, w->local_ids[i], &r, hit)) {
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
        }
        /* Entries that start beyond the closest hit cannot hold a closer one. */
        while (top > 0 && stack[top - 1].t > r.tmax) {
            top--;
        }
        if (top == 0) {
            break;
        }
        cur = stack[--top];
    }
    if (found) {
        hit->prim = w->orig_ids[hit->prim];
    }
    if (counts) {
        counts->nodes_visited += visited;
        counts->prims_tested += tested;
    }
    return found;
}

static bool wide_closest(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_hit *hit,
                         fn_trace_counts *counts)
{
    return traverse(impl, prims, ray, hit, false, counts);
}

static bool wide_any(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_trace_counts *counts)
{
    fn_hit hit;
    return traverse(impl, prims, ray, &hit, true, counts);
}

const fn_accel_backend fn_accel_bvh_wide = {"bvh-wide", wide_params, wide_build, wide_closest, wide_any,
                                            wide_release};
