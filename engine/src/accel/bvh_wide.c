/* Eight-wide bounding volume hierarchy (BVH8, as in Embree): the binned SAH binary tree
 * (bvh_sah_build.c, with leaves costed in blocks of four) collapsed so that each node holds up to
 * eight children, whose boxes are tested against the ray at once: with AVX2 where the CPU has it
 * (chosen when the tree is built), else as two four-wide SSE halves with the same arithmetic. Hit
 * children are visited nearest first; the stack keeps each child's entry distance so that
 * children beyond the closest hit so far are skipped. nodes_visited counts wide nodes and leaves. */
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <immintrin.h>

#include "bvh_sah_build.h"
#include "core/huge_alloc.h"
#include "geometry/float_error.h"
#include "geometry/watertight.h"
#include "fn_mutant.h"

#define WIDTH 8
/* Each level pushes at most WIDTH - 1 entries and the tree is at most FN_SAH_MAX_DEPTH deep. */
#define STACK_SIZE ((WIDTH - 1) * FN_SAH_MAX_DEPTH + 1)

/* 256 bytes, four cache lines. Empty slots have an empty box (lo = +inf, hi = -inf), which the
 * slab test below never hits for a finite ray. */
typedef struct wide_node {
    _Alignas(64) float bounds[6][WIDTH]; /* [2 axis] lo, [2 axis + 1] hi of each child */
    uint32_t ref[WIDTH];                 /* inner child: node index; leaf: first packet */
    uint32_t count[WIDTH];               /* leaf: packet counts or lanes (below); inner or empty: 0 */
} wide_node;

/* The leaves hold their primitives inline, in leaf order (as Embree's leaves hold their
 * triangles): triangles in packets of eight with the vertices as stored (structure of arrays), then
 * spheres in packets of eight. A leaf slot's ref is its first packet and its count the number of
 * triangle packets plus 65536 times the number of sphere packets, or, for a leaf of at most eight
 * triangles, LANES_FLAG and the lanes it has in a packet shared with its siblings. The triangle
 * test is fn_intersect_triangle's (watertight.h), operation for operation, on the eight lanes at
 * once (AVX2, float, no FMA) or one lane at a time, so t, u and v are bit-identical to it.
 * Degenerate triangles, which that test refuses before anything else, are left out of the packets. */
#define PACK 8
#define PAD_ID UINT32_MAX
/* A leaf slot's count with this bit set is a lane mask (bits 0..7) of the one triangle packet at
 * ref, which sibling leaves share. Other counts stay below 2^30. */
#define LANES_FLAG 0x80000000u
#define LANES_MASK 0xffu

typedef struct prim_packet {
    /* triangles: v0.xyz, v1.xyz, v2.xyz; spheres: centre.xyz, radius in rows 0..3 */
    _Alignas(32) float v[9][PACK];
    uint32_t id[PACK]; /* the caller's primitive index; PAD_ID in an empty lane */
} prim_packet;

typedef struct wide_bvh {
    wide_node *nodes;
    uint32_t nnodes;
    uint32_t nprims;
    prim_packet *packets;
    uint32_t npackets;
    bool avx2;
} wide_bvh;

typedef struct collapser {
    const fn_sah_tree *bin;
    wide_node *nodes;
    uint32_t nnodes;
    fn_accel_stats *stats;
    double inner_area, leaf_area;
    const fn_prims *prims;
    const bool *degenerate; /* per triangle: fn_triangle_is_degenerate */
    prim_packet *packets;
    uint32_t npackets;
} collapser;

/* A packet of empty lanes. The collapse places only the primitives' ids; fill_packets writes the
 * coordinates afterwards. */
static void init_packet(prim_packet *pk)
{
    _mm_storeu_ps((float *)pk->id, _mm_castsi128_ps(_mm_set1_epi32(-1)));
    _mm_storeu_ps((float *)pk->id + 4, _mm_castsi128_ps(_mm_set1_epi32(-1)));
}

/* Writes every packet's coordinates from its ids: triangles' vertices as stored, spheres' centre and
 * radius, zeros in empty lanes (never tested: lane masks and PAD_ID exclude them; zeros keep them
 * finite). The collapse walks the tree in order and cannot be split among threads without changing
 * where nodes go, but these reads of the caller's triangles, scattered over its array, are most of
 * its time and can: so they come after it, a packet at a time, on all build threads. */
static void fill_packets(prim_packet *packets, uint32_t npackets, const fn_prims *prims, int threads)
{
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (uint32_t k = 0; k < npackets; ++k) {
        prim_packet *pk = &packets[k];
        for (int lane = 0; lane < PACK; ++lane) {
            uint32_t p = pk->id[lane];
            if (p == PAD_ID) {
                for (int j = 0; j < 9; ++j) {
                    pk->v[j][lane] = 0.0f;
                }
            } else if (p < prims->ntriangles) {
                const fn_triangle *t = &prims->triangles[p];
                const fn_vec3 vs[3] = {t->v0, t->v1, t->v2};
                for (int j = 0; j < 3; ++j) {
                    pk->v[3 * j][lane] = vs[j].x;
                    pk->v[3 * j + 1][lane] = vs[j].y;
                    pk->v[3 * j + 2][lane] = vs[j].z;
                }
            } else {
                const fn_sphere *sp = &prims->spheres[p - prims->ntriangles];
                pk->v[0][lane] = sp->centre.x;
                pk->v[1][lane] = sp->centre.y;
                pk->v[2][lane] = sp->centre.z;
                pk->v[3][lane] = sp->radius;
            }
        }
    }
}

/* The triangles of prim_ids[first .. first + count) that a ray can hit (not degenerate), or
 * UINT32_MAX when the range holds a sphere. */
static uint32_t hittable_triangles(const collapser *c, uint32_t first, uint32_t count)
{
    uint32_t n = 0;
    for (uint32_t i = first; i < first + count; ++i) {
        uint32_t p = c->bin->prim_ids[i];
        if (p >= c->prims->ntriangles) {
            return UINT32_MAX;
        }
        n += !c->degenerate[p];
    }
    return n;
}

/* Puts the ids of the hittable triangles of prim_ids[first .. first + count) into lanes lane,
 * lane + 1, ... of packets pk, pk + 1, ... (each new one initialised) and returns the lane after the
 * last. */
static uint32_t put_triangles(const collapser *c, prim_packet *pk, uint32_t lane, uint32_t first, uint32_t count)
{
    for (uint32_t i = first; i < first + count; ++i) {
        uint32_t p = c->bin->prim_ids[i];
        if (p >= c->prims->ntriangles || c->degenerate[p]) {
            continue;
        }
        if (lane == PACK) {
            init_packet(++pk);
            lane = 0;
        }
        pk->id[lane++] = p;
    }
    return lane;
}

/* Places the packets of the leaf over prim_ids[first .. first + count), of which ntris are hittable
 * triangles, and returns its count code. */
static uint32_t emit_leaf(collapser *c, uint32_t first, uint32_t count, uint32_t ntris)
{
    const uint32_t *ids = c->bin->prim_ids;
    const fn_prims *pr = c->prims;
    uint32_t nt = pr->ntriangles, ntp = (ntris + PACK - 1) / PACK, nsp = 0, lane = PACK;
    if (ntp > 0) {
        init_packet(&c->packets[c->npackets]);
        put_triangles(c, &c->packets[c->npackets], 0, first, count);
        c->npackets += ntp;
    }
    prim_packet *pk = NULL;
    for (uint32_t i = first; i < first + count; ++i) {
        uint32_t p = ids[i];
        if (p < nt) {
            continue;
        }
        if (lane == PACK) {
            pk = &c->packets[c->npackets++];
            init_packet(pk);
            nsp++;
            lane = 0;
        }
        pk->id[lane++] = p;
    }
    return ntp | nsp << 16;
}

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
 * are WIDTH children or only leaves (Wald et al. 2008; Ernst and Greiner 2008). */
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
    uint32_t open = UINT32_MAX, used = 0;
    for (int i = 0; i < WIDTH; ++i) {
        if (i >= n) {
            set_slot(&c->nodes[index], i, fn_bbox_empty(), 0, 0);
            continue;
        }
        const fn_sah_node *k = &bn[kids[i]];
        if (k->count > 0) {
            uint32_t ntris = hittable_triangles(c, k->offset, k->count);
            if (ntris <= PACK) {
                /* Sibling leaves of up to eight triangles share packets, each its own lanes. */
                if (open == UINT32_MAX || used + ntris > PACK) {
                    open = c->npackets++;
                    init_packet(&c->packets[open]);
                    used = 0;
                }
                uint32_t lanes = ((1u << ntris) - 1) << used;
                put_triangles(c, &c->packets[open], used, k->offset, k->count);
                used += ntris;
                set_slot(&c->nodes[index], i, k->box, open, LANES_FLAG | lanes);
            } else {
                ntris = 0;
                for (uint32_t j = k->offset; j < k->offset + k->count; ++j) {
                    uint32_t p = c->bin->prim_ids[j];
                    ntris += p < c->prims->ntriangles && !c->degenerate[p];
                }
                uint32_t first = c->npackets;
                set_slot(&c->nodes[index], i, k->box, first, emit_leaf(c, k->offset, k->count, ntris));
            }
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
        free(w->packets);
        free(w);
    }
}

/* The stats' sah_cost is that of the wide tree with C_node = C_prim = 1: one cost per wide node
 * (its eight box tests count as one step), so it is lower than the binary tree's. */
static const fn_accel_param_spec wide_params[] = {
    {"bins", 16, 8, FN_SAH_MAX_BINS, "centroid bins per axis for the split search (small nodes: 4 + count / 20)"},
    {"traversal_cost", 1, 0, 100, "SAH cost of visiting a binary inner node, relative to intersection_cost"},
    {"intersection_cost", 1, 0.01, 100, "SAH cost of one ray-primitive test"},
    {"max_leaf_size", 8, 1, 255, "larger nodes are always split unless their centroids coincide"},
    {"threads", 1, 0, 4096, "build threads (the tree is the same at any count); 0: all hardware threads"},
    {NULL, 0, 0, 0, NULL},
};

static fn_status wide_build(fn_context *ctx, const fn_prims *prims, const fn_accel_params *params, void **impl,
                            fn_accel_stats *stats)
{
    fn_sah_tree bin;
    fn_sah_config cfg = fn_sah_config_from(params);
    cfg.block = PACK; /* the leaves test triangles eight at a time */
    cfg.quick_search = true;
    double threads = fn_accel_param(params, "threads");
    if (threads != floor(threads)) {
        return fn_fail(ctx, FN_ERROR_INPUT, "accelerator 'bvh-wide': threads = %g must be a whole number", threads);
    }
    cfg.threads = threads > 0 ? (int)threads : omp_get_num_procs();
    fn_status st = fn_sah_build(ctx, "bvh-wide", prims, &cfg, &bin);
    if (st != FN_OK) {
        return st;
    }
    wide_bvh *w = calloc(1, sizeof *w);
    /* Every wide node but a leaf root consumes at least one binary inner node. */
    size_t bound = bin.nnodes / 2 + 1;
    wide_node *nodes = bin.nnodes > 0 ? fn_huge_alloc(bound * sizeof *nodes) : NULL;
    /* A leaf takes at most its triangles and its spheres, each rounded up to whole packets. */
    size_t npk = 1;
    for (uint32_t i = 0; i < bin.nnodes; ++i) {
        const fn_sah_node *nd = &bin.nodes[i];
        uint32_t nt = 0;
        for (uint32_t j = nd->offset; nd->count > 0 && j < nd->offset + nd->count; ++j) {
            nt += bin.prim_ids[j] < prims->ntriangles;
        }
        npk += nd->count > 0 ? (nt + PACK - 1) / PACK + (nd->count - nt + PACK - 1) / PACK : 0;
    }
    prim_packet *packets = bin.nprims > 0 ? fn_huge_alloc(npk * sizeof *packets) : NULL;
    if (!w || (bin.nnodes > 0 && !nodes) || (bin.nprims > 0 && !packets)) {
        free(w);
        free(nodes);
        free(packets);
        fn_sah_tree_free(&bin);
        return fn_fail(ctx, FN_ERROR_MEMORY, "accelerator 'bvh-wide': out of memory collapsing the tree");
    }
    bool *degenerate = malloc((size_t)prims->ntriangles + 1);
    if (!degenerate) {
        free(w);
        free(nodes);
        free(packets);
        fn_sah_tree_free(&bin);
        return fn_fail(ctx, FN_ERROR_MEMORY, "accelerator 'bvh-wide': out of memory collapsing the tree");
    }
#pragma omp parallel for schedule(static) num_threads(cfg.threads) if (cfg.threads > 1)
    for (uint32_t i = 0; i < prims->ntriangles; ++i) {
        degenerate[i] = fn_triangle_is_degenerate(&prims->triangles[i]);
    }
    w->nprims = bin.nprims;
    w->avx2 = __builtin_cpu_supports("avx2");
    if (bin.nnodes > 0) {
        collapser c = {.bin = &bin, .nodes = nodes, .stats = stats, .prims = prims, .degenerate = degenerate,
                       .packets = packets};
        collapse(&c, 0, 0);
        fill_packets(packets, c.npackets, prims, cfg.threads);
        w->nnodes = c.nnodes;
        w->npackets = c.npackets;
        double root_area = fn_bbox_area(bin.nodes[0].box);
        stats->sah_cost = root_area > 0.0 ? (c.inner_area + c.leaf_area) / root_area : (double)bin.nprims;
    }
    free(degenerate);
    w->nodes = nodes;
    w->packets = packets;
    fn_sah_tree_free(&bin);
    stats->nodes = w->nnodes;
    stats->memory_bytes = (size_t)w->nnodes * sizeof(wide_node) + (size_t)w->npackets * sizeof(prim_packet);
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

/* Lane k of a packet through fn_intersect_triangle. */
static inline bool tri_lane(const prim_packet *pk, int k, const fn_ray *r, float *t, float *u, float *v)
{
    const fn_triangle tri = {fn_v3(pk->v[0][k], pk->v[1][k], pk->v[2][k]), fn_v3(pk->v[3][k], pk->v[4][k], pk->v[5][k]),
                             fn_v3(pk->v[6][k], pk->v[7][k], pk->v[8][k])};
    return fn_intersect_triangle(&tri, r, t, u, v);
}

/* The lanes of mask in order, each through fn_intersect_triangle against the closest hit so far. */
static inline bool tris_lanes(const prim_packet *pk, int mask, fn_ray *r, fn_hit *hit, bool any_hit)
{
    bool found = false;
    for (; mask != 0; mask &= mask - 1) {
        int k = __builtin_ctz((unsigned)mask);
        float t, u, v;
        if (tri_lane(pk, k, r, &t, &u, &v)) {
            found = true;
            hit->t = t;
            hit->u = u;
            hit->v = v;
            hit->prim = pk->id[k];
            if (any_hit) {
                return true;
            }
            r->tmax = t;
        }
    }
    return found;
}

/* The lanes in use of a packet: asked for, and not padding. */
static inline int live_lanes(const prim_packet *pk, int lanes)
{
    int live = 0;
    for (int k = 0; k < PACK; ++k) {
        live |= (pk->id[k] != PAD_ID) << k;
    }
    return lanes & live;
}

/* Without AVX2: every lane in use through fn_intersect_triangle. */
static inline bool tris_scalar(const prim_packet *pk, uint32_t n, fn_ray *r, const fn_tri_ray *tr, fn_hit *hit,
                               bool any_hit, int lanes)
{
    (void)tr;
    bool found = false;
    for (uint32_t j = 0; j < n; ++j, ++pk) {
        if (tris_lanes(pk, live_lanes(pk, lanes), r, hit, any_hit)) {
            found = true;
            if (any_hit) {
                return true;
            }
        }
    }
    return found;
}

#define TARGET_AVX2 __attribute__((target("avx2")))

static inline TARGET_AVX2 __m256 abs8(__m256 x) { return _mm256_and_ps(x, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff))); }

/* The eight lanes at once through the conservative prefilter of watertight.h (float edge functions
 * of the sheared triangle and their error bound); the lanes it cannot refuse go, in order, through
 * fn_intersect_triangle, which decides: so the answers are exactly those of testing every lane. */
static inline TARGET_AVX2 bool tris_avx2(const prim_packet *pk, uint32_t n, fn_ray *r, const fn_tri_ray *tr,
                                         fn_hit *hit, bool any_hit, int lanes)
{
    const int kx = tr->kx, ky = tr->ky, kz = tr->kz;
    const __m256 ox = _mm256_set1_ps(tr->org[kx]), oy = _mm256_set1_ps(tr->org[ky]), oz = _mm256_set1_ps(tr->org[kz]);
    const __m256 sx = _mm256_set1_ps(tr->sx), sy = _mm256_set1_ps(tr->sy);
    const __m256 ge = _mm256_set1_ps(fn_gamma(FN_WT_E_GAMMA)), gp = _mm256_set1_ps(2.0f * fn_gamma(FN_WT_PRODUCT_GAMMA));
    const __m256 two = _mm256_set1_ps(2.0f), slack = _mm256_set1_ps(FN_WT_BOUND_SLACK);
    const __m256i pad = _mm256_set1_epi32(-1);
    bool found = false;
    for (uint32_t j = 0; j < n; ++j, ++pk) {
        __m256 px[3], py[3], mag = _mm256_setzero_ps();
        for (int q = 0; q < 3; ++q) {
            __m256 a = _mm256_sub_ps(_mm256_load_ps(pk->v[3 * q + kx]), ox);
            __m256 b = _mm256_sub_ps(_mm256_load_ps(pk->v[3 * q + ky]), oy);
            __m256 c = _mm256_sub_ps(_mm256_load_ps(pk->v[3 * q + kz]), oz);
            px[q] = _mm256_add_ps(a, _mm256_mul_ps(sx, c));
            py[q] = _mm256_add_ps(b, _mm256_mul_ps(sy, c));
            mag = _mm256_max_ps(mag, _mm256_add_ps(_mm256_add_ps(abs8(a), abs8(b)), abs8(c)));
        }
        __m256 e0 = _mm256_sub_ps(_mm256_mul_ps(px[1], py[2]), _mm256_mul_ps(py[1], px[2]));
        __m256 e1 = _mm256_sub_ps(_mm256_mul_ps(px[2], py[0]), _mm256_mul_ps(py[2], px[0]));
        __m256 e2 = _mm256_sub_ps(_mm256_mul_ps(px[0], py[1]), _mm256_mul_ps(py[0], px[1]));
        __m256 mx = _mm256_max_ps(_mm256_max_ps(abs8(px[0]), abs8(px[1])), abs8(px[2]));
        __m256 my = _mm256_max_ps(_mm256_max_ps(abs8(py[0]), abs8(py[1])), abs8(py[2]));
        __m256 e = _mm256_mul_ps(ge, mag);
        __m256 bound = _mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(two, e), _mm256_add_ps(_mm256_add_ps(mx, my), _mm256_mul_ps(two, e))),
                                     _mm256_mul_ps(_mm256_mul_ps(gp, mx), my));
        bound = FN_MUTANT(wide_prefilter_no_bound) ? _mm256_setzero_ps() : _mm256_mul_ps(bound, slack);
        __m256 nbound = _mm256_sub_ps(_mm256_setzero_ps(), bound);
        __m256 neg = _mm256_or_ps(_mm256_or_ps(_mm256_cmp_ps(e0, nbound, _CMP_LT_OQ), _mm256_cmp_ps(e1, nbound, _CMP_LT_OQ)),
                                  _mm256_cmp_ps(e2, nbound, _CMP_LT_OQ));
        __m256 pos = _mm256_or_ps(_mm256_or_ps(_mm256_cmp_ps(e0, bound, _CMP_GT_OQ), _mm256_cmp_ps(e1, bound, _CMP_GT_OQ)),
                                  _mm256_cmp_ps(e2, bound, _CMP_GT_OQ));
        /* Refused: signs surely mixed. A NaN anywhere fails both comparisons: not refused. */
        int refused = _mm256_movemask_ps(_mm256_and_ps(neg, pos));
        int live = lanes & ~_mm256_movemask_ps(_mm256_castsi256_ps(
                               _mm256_cmpeq_epi32(_mm256_loadu_si256((const __m256i *)pk->id), pad)));
        int mask = live & ~refused;
        if (mask != 0 && tris_lanes(pk, mask, r, hit, any_hit)) {
            found = true;
            if (any_hit) {
                return true;
            }
        }
    }
    return found;
}

static inline bool spheres_leaf(const prim_packet *pk, uint32_t n, fn_ray *r, fn_hit *hit, bool any_hit)
{
    bool found = false;
    for (uint32_t j = 0; j < n; ++j, ++pk) {
        for (int k = 0; k < PACK && pk->id[k] != PAD_ID; ++k) {
            fn_sphere s = {fn_v3(pk->v[0][k], pk->v[1][k], pk->v[2][k]), pk->v[3][k]};
            float t;
            if (fn_intersect_sphere(&s, r, &t)) {
                found = true;
                hit->t = t;
                hit->u = 0.0f;
                hit->v = 0.0f;
                hit->prim = pk->id[k];
                if (any_hit) {
                    return true;
                }
                r->tmax = t;
            }
        }
    }
    return found;
}

static inline uint32_t packet_prims(const prim_packet *pk, uint32_t n)
{
    uint32_t c = 0;
    for (uint32_t j = 0; j < n; ++j) {
        for (int k = 0; k < PACK; ++k) {
            c += pk[j].id[k] != PAD_ID;
        }
    }
    return c;
}

/* The eight slab tests of a node: the entry distances into tv and the mask of hit children. */
static inline int boxes_sse(const wide_node *nd, const __m128 *o, const __m128 *inv, const int *pl, __m128 tmin,
                            float tmax, float *tv)
{
    const __m128 widen = _mm_set1_ps(1.0f + 2.0f * fn_gamma(3));
    int mask = 0;
    for (int h = 0; h < WIDTH; h += 4) {
        __m128 tn = tmin, tf = _mm_set1_ps(tmax);
        for (int a = 0; a < 3; ++a) {
            tn = _mm_max_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(&nd->bounds[pl[2 * a]][h]), o[a]), inv[a]), tn);
            tf = _mm_min_ps(
                _mm_mul_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(&nd->bounds[pl[2 * a + 1]][h]), o[a]), inv[a]), widen),
                tf);
        }
        mask |= _mm_movemask_ps(_mm_cmple_ps(tn, tf)) << h;
        _mm_storeu_ps(tv + h, tn);
    }
    return mask;
}

static inline TARGET_AVX2 int boxes_avx2(const wide_node *nd, const float *org, const float *inv_dir,
                                         const int *pl, float tmin, float tmax, float *tv)
{
    const __m256 widen = _mm256_set1_ps(1.0f + 2.0f * fn_gamma(3));
    const __m256 o[3] = {_mm256_set1_ps(org[0]), _mm256_set1_ps(org[1]), _mm256_set1_ps(org[2])};
    const __m256 inv[3] = {_mm256_set1_ps(inv_dir[0]), _mm256_set1_ps(inv_dir[1]), _mm256_set1_ps(inv_dir[2])};
    __m256 tn = _mm256_set1_ps(tmin), tf = _mm256_set1_ps(tmax);
    for (int a = 0; a < 3; ++a) {
        tn = _mm256_max_ps(_mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(nd->bounds[pl[2 * a]]), o[a]), inv[a]), tn);
        tf = _mm256_min_ps(
            _mm256_mul_ps(_mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(nd->bounds[pl[2 * a + 1]]), o[a]), inv[a]),
                          widen),
            tf);
    }
    _mm256_storeu_ps(tv, tn);
    return _mm256_movemask_ps(_mm256_cmp_ps(tn, tf, _CMP_LE_OQ));
}

static inline __attribute__((always_inline)) bool traverse(const wide_bvh *w, const fn_prims *prims,
                                                           const fn_ray *ray, fn_hit *hit, bool any_hit,
                                                           fn_trace_counts *counts, bool avx2)
{
    if (w->nnodes == 0) {
        return false;
    }
    if (!fn_vec3_is_finite(ray->org) || !fn_vec3_is_finite(ray->dir)) {
        return brute_force(prims, ray, hit, any_hit, counts);
    }
    fn_ray r = *ray;
    fn_ray_inv inv = fn_ray_inverse(&r);
    fn_tri_ray tr = fn_tri_ray_of(&r);
    /* The same products as fn_bbox_intersect: (plane - o) * (1 / d), the exit widened by
     * 1 + 2 gamma(3). A zero direction component gives 1 / d = +-inf and, for an origin on the
     * plane, 0 * inf = NaN; min/max below keep their second operand when the first is NaN, so
     * such a plane constrains nothing, which is what the exact test decides for an origin on
     * the slab's boundary. Taking the near plane by the sign of 1 / d keeps empty slots empty. */
    const int nx = inv.inv_dir.x < 0.0f, ny = inv.inv_dir.y < 0.0f, nz = inv.inv_dir.z < 0.0f;
    const int pl[6] = {nx, 1 - nx, 2 + ny, 3 - ny, 4 + nz, 5 - nz};
    __m128 o4[3] = {_mm_set1_ps(r.org.x), _mm_set1_ps(r.org.y), _mm_set1_ps(r.org.z)};
    __m128 i4[3] = {_mm_set1_ps(inv.inv_dir.x), _mm_set1_ps(inv.inv_dir.y), _mm_set1_ps(inv.inv_dir.z)};
    const float o8[3] = {r.org.x, r.org.y, r.org.z}, i8[3] = {inv.inv_dir.x, inv.inv_dir.y, inv.inv_dir.z};
    const __m128 tmin4 = _mm_set1_ps(r.tmin);
    wide_entry stack[STACK_SIZE];
    uint32_t top = 0;
    wide_entry cur = {r.tmin, 0, 0};
    bool found = false;
    uint64_t visited = 0, tested = 0;
    for (;;) {
        visited++;
        if (cur.count == 0) {
            const wide_node *nd = &w->nodes[cur.ref];
            float tv[WIDTH];
            int mask = avx2 ? boxes_avx2(nd, o8, i8, pl, r.tmin, r.tmax, tv)
                            : boxes_sse(nd, o4, i4, pl, tmin4, r.tmax, tv);
            if (mask != 0) {
                /* Node fetches are what the traversal waits for: start them all now. */
                for (int m = mask; m != 0; m &= m - 1) {
                    int i = __builtin_ctz((unsigned)m);
                    if (nd->count[i] == 0) {
                        const char *next = (const char *)&w->nodes[nd->ref[i]];
                        _mm_prefetch(next, _MM_HINT_T0);
                        _mm_prefetch(next + 64, _MM_HINT_T0);
                        _mm_prefetch(next + 128, _MM_HINT_T0);
                        _mm_prefetch(next + 192, _MM_HINT_T0);
                    } else {
                        const char *next = (const char *)&w->packets[nd->ref[i]];
                        _mm_prefetch(next, _MM_HINT_T0);
                        _mm_prefetch(next + 64, _MM_HINT_T0);
                        _mm_prefetch(next + 128, _MM_HINT_T0);
                        _mm_prefetch(next + 192, _MM_HINT_T0);
                        _mm_prefetch(next + 256, _MM_HINT_T0);
                    }
                }
                int i0 = __builtin_ctz((unsigned)mask);
                wide_entry first = {tv[i0], nd->ref[i0], nd->count[i0]};
                mask &= mask - 1;
                if (mask == 0) {
                    cur = first;
                    continue;
                }
                /* Nearest first, for any-hit queries too (the nearest box is the likeliest to
                 * hold a hit before tmax): push the children in decreasing entry order (insertion sort on
                 * the stack's top), then pop the nearest. */
                uint32_t base = top;
                stack[top++] = first;
                for (; mask != 0; mask &= mask - 1) {
                    int i = __builtin_ctz((unsigned)mask);
                    wide_entry e = {tv[i], nd->ref[i], nd->count[i]};
                    uint32_t j = top++;
                    while (j > base && stack[j - 1].t < e.t) {
                        stack[j] = stack[j - 1];
                        j--;
                    }
                    stack[j] = e;
                }
                cur = stack[--top];
                continue;
            }
        } else {
            const prim_packet *pk = &w->packets[cur.ref];
            bool h;
            if (cur.count & LANES_FLAG) {
                int lanes = (int)(cur.count & LANES_MASK) & (FN_MUTANT(wide_lanes_drop_first) ? ~1 : ~0);
                tested += (uint64_t)__builtin_popcount((unsigned)lanes);
                h = avx2 ? tris_avx2(pk, 1, &r, &tr, hit, any_hit, lanes)
                         : tris_scalar(pk, 1, &r, &tr, hit, any_hit, lanes);
            } else {
                uint32_t ntp = cur.count & 0xffffu, nsp = cur.count >> 16;
                if (counts) {
                    tested += packet_prims(pk, ntp + nsp);
                }
                h = ntp > 0 && (avx2 ? tris_avx2(pk, ntp, &r, &tr, hit, any_hit, LANES_MASK)
                                     : tris_scalar(pk, ntp, &r, &tr, hit, any_hit, LANES_MASK));
                if (nsp > 0 && !(h && any_hit)) {
                    h = spheres_leaf(pk + ntp, nsp, &r, hit, any_hit) || h;
                }
            }
            found = found || h;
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
    if (counts) {
        counts->nodes_visited += visited;
        counts->prims_tested += tested;
    }
    return found;
}

static TARGET_AVX2 bool closest_avx2(const wide_bvh *w, const fn_prims *prims, const fn_ray *ray, fn_hit *hit,
                                     fn_trace_counts *counts)
{
    return traverse(w, prims, ray, hit, false, counts, true);
}

static TARGET_AVX2 bool any_avx2(const wide_bvh *w, const fn_prims *prims, const fn_ray *ray,
                                 fn_trace_counts *counts)
{
    fn_hit hit;
    return traverse(w, prims, ray, &hit, true, counts, true);
}

static bool wide_closest(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_hit *hit,
                         fn_trace_counts *counts)
{
    const wide_bvh *w = impl;
    if (w->avx2) {
        return closest_avx2(w, prims, ray, hit, counts);
    }
    return traverse(w, prims, ray, hit, false, counts, false);
}

static bool wide_any(const void *impl, const fn_prims *prims, const fn_ray *ray, fn_trace_counts *counts)
{
    const wide_bvh *w = impl;
    fn_hit hit;
    if (w->avx2) {
        return any_avx2(w, prims, ray, counts);
    }
    return traverse(w, prims, ray, &hit, true, counts, false);
}

const fn_accel_backend fn_accel_bvh_wide = {"bvh-wide", wide_params, wide_build, wide_closest, wide_any,
                                            wide_release};
