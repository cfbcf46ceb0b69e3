/* Eight-wide bounding volume hierarchy (BVH8, as in Embree): the binned SAH binary tree
 * (bvh_sah_build.c, with leaves costed in blocks of four) collapsed so that each node holds up to
 * eight children, whose boxes are tested against the ray at once: with AVX2 where the CPU has it
 * (chosen when the tree is built), else as two four-wide SSE halves with the same arithmetic. Hit
 * children are visited nearest first; the stack keeps each child's entry distance so that
 * children beyond the closest hit so far are skipped. nodes_visited counts wide nodes and leaves. */
#include <stdlib.h>
#include <string.h>
#include <immintrin.h>

#include "bvh_sah_build.h"
#include "geometry/float_error.h"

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
 * triangles): triangles in packets of four with the vertices as stored (structure of arrays), then
 * spheres in packets of four. A leaf slot's ref is its first packet and its count the number of
 * triangle packets plus 65536 times the number of sphere packets, or, for a leaf of at most four
 * triangles, LANES_FLAG and the lanes it has in a packet shared with its siblings. The triangle
 * test is fn_intersect_triangle's arithmetic, operation for operation, on the four lanes at once (AVX2,
 * double precision, no FMA) or one lane at a time, so t, u and v are bit-identical to it. */
#define PACK 4
#define PAD_ID UINT32_MAX
/* A leaf slot's count with this bit set is a lane mask (bits 0..3) of the one triangle packet at
 * ref, which sibling leaves share. Other counts stay below 2^30. */
#define LANES_FLAG 0x80000000u

typedef struct prim_packet {
    /* triangles: v0.xyz, v1.xyz, v2.xyz; spheres: centre.xyz, radius in rows 0..3 */
    float v[9][PACK];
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
    prim_packet *packets;
    uint32_t npackets;
} collapser;

static void init_packet(prim_packet *pk)
{
    /* An all-zero triangle is degenerate: its lane never hits. (Vector stores rather than a
     * memset, which compiles to a slow rep stos for this size.) */
    for (int j = 0; j < 9; ++j) {
        _mm_storeu_ps(pk->v[j], _mm_setzero_ps());
    }
    _mm_storeu_ps((float *)pk->id, _mm_castsi128_ps(_mm_set1_epi32(-1)));
}

/* Whether the leaf over prim_ids[first .. first + count) is at most one packet of triangles. */
static bool small_leaf(const collapser *c, uint32_t first, uint32_t count)
{
    if (count > PACK) {
        return false;
    }
    for (uint32_t i = first; i < first + count; ++i) {
        if (c->bin->prim_ids[i] >= c->prims->ntriangles) {
            return false;
        }
    }
    return true;
}

/* Puts the triangles prim_ids[first .. first + count) into lanes lane, lane + 1, ... of pk. */
static void put_triangles(const collapser *c, prim_packet *pk, uint32_t lane, uint32_t first, uint32_t count)
{
    for (uint32_t i = first; i < first + count; ++i, ++lane) {
        uint32_t p = c->bin->prim_ids[i];
        const fn_triangle *t = &c->prims->triangles[p];
        const fn_vec3 vs[3] = {t->v0, t->v1, t->v2};
        for (int j = 0; j < 3; ++j) {
            pk->v[3 * j][lane] = vs[j].x;
            pk->v[3 * j + 1][lane] = vs[j].y;
            pk->v[3 * j + 2][lane] = vs[j].z;
        }
        pk->id[lane] = p;
    }
}

/* Writes the packets of the leaf over prim_ids[first .. first + count) and returns its count code. */
static uint32_t emit_leaf(collapser *c, uint32_t first, uint32_t count)
{
    const uint32_t *ids = c->bin->prim_ids;
    const fn_prims *pr = c->prims;
    uint32_t nt = pr->ntriangles, ntp = 0, nsp = 0, lane = PACK;
    prim_packet *pk = NULL;
    for (uint32_t i = first; i < first + count; ++i) {
        uint32_t p = ids[i];
        if (p >= nt) {
            continue;
        }
        if (lane == PACK) {
            pk = &c->packets[c->npackets++];
            init_packet(pk);
            ntp++;
            lane = 0;
        }
        const fn_triangle *t = &pr->triangles[p];
        const fn_vec3 vs[3] = {t->v0, t->v1, t->v2};
        for (int j = 0; j < 3; ++j) {
            pk->v[3 * j][lane] = vs[j].x;
            pk->v[3 * j + 1][lane] = vs[j].y;
            pk->v[3 * j + 2][lane] = vs[j].z;
        }
        pk->id[lane++] = p;
    }
    lane = PACK;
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
        const fn_sphere *s = &pr->spheres[p - nt];
        pk->v[0][lane] = s->centre.x;
        pk->v[1][lane] = s->centre.y;
        pk->v[2][lane] = s->centre.z;
        pk->v[3][lane] = s->radius;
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
    /* The leaves' triangles are scattered over the caller's array: start fetching them all. */
    for (int i = 0; i < n; ++i) {
        const fn_sah_node *k = &bn[kids[i]];
        for (uint32_t j = k->offset; k->count > 0 && j < k->offset + k->count; ++j) {
            uint32_t p = c->bin->prim_ids[j];
            if (p < c->prims->ntriangles) {
                const char *t = (const char *)&c->prims->triangles[p];
                _mm_prefetch(t, _MM_HINT_T0);
                _mm_prefetch(t + sizeof(fn_triangle) - 1, _MM_HINT_T0);
            }
        }
    }
    uint32_t open = UINT32_MAX, used = 0;
    for (int i = 0; i < WIDTH; ++i) {
        if (i >= n) {
            set_slot(&c->nodes[index], i, fn_bbox_empty(), 0, 0);
            continue;
        }
        const fn_sah_node *k = &bn[kids[i]];
        if (k->count > 0) {
            if (small_leaf(c, k->offset, k->count)) {
                /* Sibling leaves of up to four triangles share packets, each its own lanes. */
                if (open == UINT32_MAX || used + k->count > PACK) {
                    open = c->npackets++;
                    init_packet(&c->packets[open]);
                    used = 0;
                }
                uint32_t lanes = ((1u << k->count) - 1) << used;
                put_triangles(c, &c->packets[open], used, k->offset, k->count);
                used += k->count;
                set_slot(&c->nodes[index], i, k->box, open, LANES_FLAG | lanes);
            } else {
                uint32_t first = c->npackets;
                set_slot(&c->nodes[index], i, k->box, first, emit_leaf(c, k->offset, k->count));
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
    {"bins", 16, 8, FN_SAH_MAX_BINS, "centroid bins per axis for the split search"},
    {"traversal_cost", 1, 0, 100, "SAH cost of visiting a binary inner node, relative to intersection_cost"},
    {"intersection_cost", 1, 0.01, 100, "SAH cost of one ray-primitive test"},
    {"max_leaf_size", 8, 1, 255, "larger nodes are always split unless their centroids coincide"},
    {NULL, 0, 0, 0, NULL},
};

static fn_status wide_build(fn_context *ctx, const fn_prims *prims, const fn_accel_params *params, void **impl,
                            fn_accel_stats *stats)
{
    fn_sah_tree bin;
    fn_sah_config cfg = fn_sah_config_from(params);
    cfg.block = PACK; /* the leaves test triangles four at a time */
    fn_status st = fn_sah_build(ctx, "bvh-wide", prims, &cfg, &bin);
    if (st != FN_OK) {
        return st;
    }
    wide_bvh *w = calloc(1, sizeof *w);
    /* Every wide node but a leaf root consumes at least one binary inner node. */
    size_t bound = bin.nnodes / 2 + 1;
    wide_node *nodes = bin.nnodes > 0 ? aligned_alloc(_Alignof(wide_node), bound * sizeof *nodes) : NULL;
    /* A leaf of n primitives takes at most n / 4 + 2 packets (triangles and spheres each round up). */
    size_t npk = (size_t)bin.nprims / 4 + 2 * (size_t)bin.leaves + 1;
    prim_packet *packets = bin.nprims > 0 ? malloc(npk * sizeof *packets) : NULL;
    if (!w || (bin.nnodes > 0 && !nodes) || (bin.nprims > 0 && !packets)) {
        free(w);
        free(nodes);
        free(packets);
        fn_sah_tree_free(&bin);
        return fn_fail(ctx, FN_ERROR_MEMORY, "accelerator 'bvh-wide': out of memory collapsing the tree");
    }
    w->nprims = bin.nprims;
    w->avx2 = __builtin_cpu_supports("avx2");
    if (bin.nnodes > 0) {
        collapser c = {&bin, nodes, 0, stats, 0.0, 0.0, prims, packets, 0};
        collapse(&c, 0, 0);
        w->nnodes = c.nnodes;
        w->npackets = c.npackets;
        double root_area = fn_bbox_area(bin.nodes[0].box);
        stats->sah_cost = root_area > 0.0 ? (c.inner_area + c.leaf_area) / root_area : (double)bin.nprims;
        /* The bounds are generous: give back what is unused. */
        prim_packet *shrunk = realloc(packets, (size_t)c.npackets * sizeof *packets);
        packets = shrunk ? shrunk : packets;
    }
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

/* One lane of fn_intersect_triangle, the same operations in the same order. */
static inline bool tri_lane(const prim_packet *pk, int k, const fn_ray *ray, float *t, float *u, float *v)
{
    double v0x = pk->v[0][k], v0y = pk->v[1][k], v0z = pk->v[2][k];
    double e1x = (double)pk->v[3][k] - v0x, e1y = (double)pk->v[4][k] - v0y, e1z = (double)pk->v[5][k] - v0z;
    double e2x = (double)pk->v[6][k] - v0x, e2y = (double)pk->v[7][k] - v0y, e2z = (double)pk->v[8][k] - v0z;
    double ngx = e1y * e2z - e1z * e2y, ngy = e1z * e2x - e1x * e2z, ngz = e1x * e2y - e1y * e2x;
    if (ngx == 0.0 && ngy == 0.0 && ngz == 0.0) {
        return false;
    }
    double dx = ray->dir.x, dy = ray->dir.y, dz = ray->dir.z;
    double px = dy * e2z - dz * e2y, py = dz * e2x - dx * e2z, pz = dx * e2y - dy * e2x;
    double det = e1x * px + e1y * py + e1z * pz;
    if (det == 0.0) {
        return false;
    }
    double inv_det = 1.0 / det;
    double sx = (double)ray->org.x - v0x, sy = (double)ray->org.y - v0y, sz = (double)ray->org.z - v0z;
    double uu = (sx * px + sy * py + sz * pz) * inv_det;
    if (!(uu >= 0.0 && uu <= 1.0)) {
        return false;
    }
    double qx = sy * e1z - sz * e1y, qy = sz * e1x - sx * e1z, qz = sx * e1y - sy * e1x;
    double vv = (dx * qx + dy * qy + dz * qz) * inv_det;
    if (!(vv >= 0.0 && uu + vv <= 1.0)) {
        return false;
    }
    float tt = (float)((e2x * qx + e2y * qy + e2z * qz) * inv_det);
    if (!(tt > ray->tmin && tt < ray->tmax)) {
        return false;
    }
    *t = tt;
    *u = (float)uu;
    *v = (float)vv;
    return true;
}

/* The triangle packets of a leaf one lane at a time, each against the closest hit so far. */
static inline bool tris_scalar(const prim_packet *pk, uint32_t n, fn_ray *r, fn_hit *hit, bool any_hit,
                               int lanes)
{
    bool found = false;
    for (uint32_t j = 0; j < n; ++j, ++pk) {
        for (int k = 0; k < PACK; ++k) {
            float t, u, v;
            if ((lanes & (1 << k)) && tri_lane(pk, k, r, &t, &u, &v)) {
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
    }
    return found;
}

#define TARGET_AVX2 __attribute__((target("avx2")))

/* The four lanes at once: every lane computes exactly what tri_lane does (IEEE double adds,
 * multiplies and a division, no contraction), and lanes are then taken in order, each kept only
 * if it is closer than the ones before, which is what testing them one by one decides. */
static inline TARGET_AVX2 bool tris_avx2(const prim_packet *pk, uint32_t n, fn_ray *r, fn_hit *hit, bool any_hit,
                                         int lanes)
{
    const __m256d dx = _mm256_set1_pd(r->dir.x), dy = _mm256_set1_pd(r->dir.y), dz = _mm256_set1_pd(r->dir.z);
    const __m256d ox = _mm256_set1_pd(r->org.x), oy = _mm256_set1_pd(r->org.y), oz = _mm256_set1_pd(r->org.z);
    const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0);
    const __m128 tmin = _mm_set1_ps(r->tmin);
    bool found = false;
    for (uint32_t j = 0; j < n; ++j, ++pk) {
        __m256d v0x = _mm256_cvtps_pd(_mm_loadu_ps(pk->v[0]));
        __m256d v0y = _mm256_cvtps_pd(_mm_loadu_ps(pk->v[1]));
        __m256d v0z = _mm256_cvtps_pd(_mm_loadu_ps(pk->v[2]));
        __m256d e1x = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(pk->v[3])), v0x);
        __m256d e1y = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(pk->v[4])), v0y);
        __m256d e1z = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(pk->v[5])), v0z);
        __m256d e2x = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(pk->v[6])), v0x);
        __m256d e2y = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(pk->v[7])), v0y);
        __m256d e2z = _mm256_sub_pd(_mm256_cvtps_pd(_mm_loadu_ps(pk->v[8])), v0z);
        __m256d ngx = _mm256_sub_pd(_mm256_mul_pd(e1y, e2z), _mm256_mul_pd(e1z, e2y));
        __m256d ngy = _mm256_sub_pd(_mm256_mul_pd(e1z, e2x), _mm256_mul_pd(e1x, e2z));
        __m256d ngz = _mm256_sub_pd(_mm256_mul_pd(e1x, e2y), _mm256_mul_pd(e1y, e2x));
        __m256d degenerate = _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(ngx, zero, _CMP_EQ_OQ),
                                                         _mm256_cmp_pd(ngy, zero, _CMP_EQ_OQ)),
                                           _mm256_cmp_pd(ngz, zero, _CMP_EQ_OQ));
        __m256d px = _mm256_sub_pd(_mm256_mul_pd(dy, e2z), _mm256_mul_pd(dz, e2y));
        __m256d py = _mm256_sub_pd(_mm256_mul_pd(dz, e2x), _mm256_mul_pd(dx, e2z));
        __m256d pz = _mm256_sub_pd(_mm256_mul_pd(dx, e2y), _mm256_mul_pd(dy, e2x));
        __m256d det = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(e1x, px), _mm256_mul_pd(e1y, py)),
                                    _mm256_mul_pd(e1z, pz));
        __m256d inv_det = _mm256_div_pd(one, det);
        __m256d sx = _mm256_sub_pd(ox, v0x), sy = _mm256_sub_pd(oy, v0y), sz = _mm256_sub_pd(oz, v0z);
        __m256d uu = _mm256_mul_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(sx, px), _mm256_mul_pd(sy, py)), _mm256_mul_pd(sz, pz)),
            inv_det);
        __m256d qx = _mm256_sub_pd(_mm256_mul_pd(sy, e1z), _mm256_mul_pd(sz, e1y));
        __m256d qy = _mm256_sub_pd(_mm256_mul_pd(sz, e1x), _mm256_mul_pd(sx, e1z));
        __m256d qz = _mm256_sub_pd(_mm256_mul_pd(sx, e1y), _mm256_mul_pd(sy, e1x));
        __m256d vv = _mm256_mul_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, qx), _mm256_mul_pd(dy, qy)), _mm256_mul_pd(dz, qz)),
            inv_det);
        __m256d tw = _mm256_mul_pd(
            _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(e2x, qx), _mm256_mul_pd(e2y, qy)), _mm256_mul_pd(e2z, qz)),
            inv_det);
        /* Ordered comparisons fail on NaN, as the scalar tests do; det != 0 is the unordered
         * negation of det == 0, so a NaN det goes on to fail the range tests like there. */
        __m256d ok = _mm256_andnot_pd(degenerate, _mm256_cmp_pd(det, zero, _CMP_NEQ_UQ));
        ok = _mm256_and_pd(ok, _mm256_cmp_pd(uu, zero, _CMP_GE_OQ));
        ok = _mm256_and_pd(ok, _mm256_cmp_pd(uu, one, _CMP_LE_OQ));
        ok = _mm256_and_pd(ok, _mm256_cmp_pd(vv, zero, _CMP_GE_OQ));
        ok = _mm256_and_pd(ok, _mm256_cmp_pd(_mm256_add_pd(uu, vv), one, _CMP_LE_OQ));
        int mask = _mm256_movemask_pd(ok) & lanes;
        if (mask == 0) {
            continue;
        }
        __m128 tt = _mm256_cvtpd_ps(tw);
        __m128 tin = _mm_and_ps(_mm_cmpgt_ps(tt, tmin), _mm_cmplt_ps(tt, _mm_set1_ps(r->tmax)));
        mask &= _mm_movemask_ps(tin);
        if (mask == 0) {
            continue;
        }
        float tv[PACK], uv[PACK], vvv[PACK];
        _mm_storeu_ps(tv, tt);
        _mm_storeu_ps(uv, _mm256_cvtpd_ps(uu));
        _mm_storeu_ps(vvv, _mm256_cvtpd_ps(vv));
        for (int k = 0; k < PACK; ++k) {
            if ((mask & (1 << k)) && tv[k] < r->tmax) {
                found = true;
                hit->t = tv[k];
                hit->u = uv[k];
                hit->v = vvv[k];
                hit->prim = pk->id[k];
                if (any_hit) {
                    return true;
                }
                r->tmax = tv[k];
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
                    }
                }
                int i0 = __builtin_ctz((unsigned)mask);
                wide_entry first = {tv[i0], nd->ref[i0], nd->count[i0]};
                mask &= mask - 1;
                if (mask == 0) {
                    cur = first;
                    continue;
                }
                if (any_hit) {
                    /* The order does not matter to an any-hit query. */
                    for (; mask != 0; mask &= mask - 1) {
                        int i = __builtin_ctz((unsigned)mask);
                        stack[top++] = (wide_entry){tv[i], nd->ref[i], nd->count[i]};
                    }
                    cur = first;
                    continue;
                }
                /* Nearest first: push the children in decreasing entry order (insertion sort on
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
                int lanes = (int)(cur.count & 0xfu);
                tested += (uint64_t)__builtin_popcount((unsigned)lanes);
                h = avx2 ? tris_avx2(pk, 1, &r, hit, any_hit, lanes) : tris_scalar(pk, 1, &r, hit, any_hit, lanes);
            } else {
                uint32_t ntp = cur.count & 0xffffu, nsp = cur.count >> 16;
                if (counts) {
                    tested += packet_prims(pk, ntp + nsp);
                }
                h = ntp > 0 && (avx2 ? tris_avx2(pk, ntp, &r, hit, any_hit, 0xf)
                                     : tris_scalar(pk, ntp, &r, hit, any_hit, 0xf));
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
