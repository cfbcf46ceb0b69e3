/* The binned SAH builder (Wald, "On fast construction of SAH-based bounding volume hierarchies",
 * 2007): centroids are binned on all three axes of the node's centroid bounds and the cheapest of
 * the bins - 1 planes per axis is taken, unless a leaf is cheaper. Split costs are compared
 * unnormalised (times the node's area) so that zero-area nodes need no division. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <emmintrin.h>

#include "bvh_sah_build.h"
#include "core/huge_alloc.h"
#include "select_kth.h"
#include "fn_mutant.h"

/* A primitive's box and index, moved along by the partitions so that every pass over a node's
 * primitives reads memory in order. */
typedef struct sah_ref {
    _Alignas(16) float lo[3];
    uint32_t id; /* lane 3 of the vector that holds lo: masked off wherever lo is loaded */
    float hi[4]; /* hi[3] = 0 */
} sah_ref;

typedef struct sah_bin {
    _Alignas(16) float lo[4], hi[4];
    uint32_t count;
} sah_bin;

typedef struct sah_split {
    bool valid;
    int axis;
    uint32_t bin; /* keys in bins below this one go left */
    double cost;  /* C_trav A + C_isect (A_L N_L + A_R N_R) */
} sah_split;

/* A box and the bounds of its primitives' keys. */
typedef struct sah_bounds {
    _Alignas(16) float lo[4], hi[4];
    float klo[4], khi[4];
} sah_bounds;

/* What the builds of all subtrees share; each reads it and writes only its own part of refs and
 * of the node array. */
typedef struct builder {
    fn_sah_node *nodes;
    fn_sah_config cfg;
    sah_ref *refs;
} builder;

/* The scratch of one split search; on the stack of whoever searches. */
typedef struct split_scratch {
    sah_bin bins[3][FN_SAH_MAX_BINS];
    double right_area[FN_SAH_MAX_BINS];
    uint32_t right_count[FN_SAH_MAX_BINS];
} split_scratch;

/* A subtree's shape, summed children first, left before right: the same sums at any thread count. */
typedef struct subtree_stats {
    uint32_t extent; /* the slots from the subtree's root to its last node: more than its nodes
                        where tasks left room unused */
    uint32_t nodes;
    uint64_t leaves;
    uint32_t depth;
    uint32_t max_leaf_prims;
    double inner_area, leaf_area;
} subtree_stats;

/* Subtrees of more primitives than this are built as tasks of their own when threads > 1. */
#define TASK_MIN_PRIMS 8192
/* With quick_search, nodes of more primitives than this find their split from an even sample of
 * this many (the partition still moves and bounds every primitive): at the top of the tree the
 * sample's split costs next to nothing more and its binning a fraction of the time. */
#define BIN_SAMPLE 8192

fn_sah_config fn_sah_config_from(const fn_accel_params *params)
{
    fn_sah_config c;
    c.bins = (uint32_t)fn_accel_param(params, "bins");
    c.bins = c.bins < 2 ? 2 : (c.bins > FN_SAH_MAX_BINS ? FN_SAH_MAX_BINS : c.bins);
    c.traversal_cost = fn_accel_param(params, "traversal_cost");
    c.intersection_cost = fn_accel_param(params, "intersection_cost");
    c.max_leaf_size = (uint32_t)fn_accel_param(params, "max_leaf_size");
    c.max_leaf_size = c.max_leaf_size < 1 ? 1 : (c.max_leaf_size > UINT16_MAX ? UINT16_MAX : c.max_leaf_size);
    c.block = 1;
    c.threads = 1;
    c.quick_search = false;
    return c;
}

/* The binning key: twice the centroid, lo + hi. Binning, partitioning and the coincidence test
 * all use this one value, so they agree. */
static inline float key_of(const sah_ref *r, int a) { return r->lo[a] + r->hi[a]; }

static inline void empty_bounds(float *lo, float *hi)
{
    for (int a = 0; a < 4; ++a) {
        lo[a] = INFINITY;
        hi[a] = -INFINITY;
    }
}

/* The ref's lo (lane 3 cleared of the id) and hi as vectors. */
static inline __m128 ref_lo(const sah_ref *r)
{
    return _mm_and_ps(_mm_load_ps(r->lo), _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1)));
}

/* The ref grown into the bounds and its key (lo + hi, as key_of) into the key bounds, four lanes at
 * once (lane 3 stays 0 or empty). */
static inline void grow_ref(sah_bounds *b, const sah_ref *r)
{
    __m128 lo = ref_lo(r), hi = _mm_load_ps(r->hi), k = _mm_add_ps(lo, hi);
    _mm_store_ps(b->lo, _mm_min_ps(lo, _mm_load_ps(b->lo)));
    _mm_store_ps(b->hi, _mm_max_ps(hi, _mm_load_ps(b->hi)));
    _mm_store_ps(b->klo, _mm_min_ps(k, _mm_load_ps(b->klo)));
    _mm_store_ps(b->khi, _mm_max_ps(k, _mm_load_ps(b->khi)));
}

static inline void empty_sah_bounds(sah_bounds *b)
{
    empty_bounds(b->lo, b->hi);
    empty_bounds(b->klo, b->khi);
}

/* Area in double: the SAH sums of many tiny boxes must not lose them to rounding. */
static inline double area_d(const float *lo, const float *hi)
{
    if (!(lo[0] <= hi[0] && lo[1] <= hi[1] && lo[2] <= hi[2])) {
        return 0.0;
    }
    double dx = (double)hi[0] - lo[0], dy = (double)hi[1] - lo[1], dz = (double)hi[2] - lo[2];
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

static fn_bbox to_bbox(const sah_bounds *b)
{
    return (fn_bbox){fn_v3(b->lo[0], b->lo[1], b->lo[2]), fn_v3(b->hi[0], b->hi[1], b->hi[2])};
}

/* The bin of key k; scale = bins / extent in double, so a subnormal extent cannot overflow it. */
static inline uint32_t bin_of(float k, float lo, double scale, uint32_t nbins)
{
    double x = ((double)k - (double)lo) * scale;
    uint32_t i = x > 0.0 ? (uint32_t)x : 0u;
    return i < nbins ? i : nbins - 1;
}

static void range_bounds(const builder *b, uint32_t first, uint32_t count, sah_bounds *out)
{
    empty_sah_bounds(out);
    for (uint32_t i = first; i < first + count; ++i) {
        grow_ref(out, &b->refs[i]);
    }
}

/* A count as the SAH charges it: rounded up to whole blocks. */
static inline double blocks(const builder *b, uint32_t n)
{
    uint64_t k = b->cfg.block;
    return k <= 1 ? (double)n : (double)(((uint64_t)n + k - 1) / k * k);
}

/* Fewer bins for small nodes, as Embree's builder has (4 + count / 20): the split search's fixed
 * cost, clearing and sweeping the bins, is most of a small node's build. */
static inline uint32_t bins_for(const builder *b, uint32_t count)
{
    if (!b->cfg.quick_search) {
        return b->cfg.bins;
    }
    uint32_t n = 4 + count / 20;
    return n < b->cfg.bins ? n : b->cfg.bins;
}

static sah_split find_split(const builder *b, split_scratch *sc, uint32_t first, uint32_t count,
                            const sah_bounds *nb_bounds)
{
    const uint32_t nb = bins_for(b, count);
    const uint32_t stride = b->cfg.quick_search && count > BIN_SAMPLE ? count / BIN_SAMPLE : 1;
    double scale[3];
    bool live[3];
    for (int a = 0; a < 3; ++a) {
        double extent = (double)nb_bounds->khi[a] - (double)nb_bounds->klo[a];
        live[a] = extent > 0.0;
        scale[a] = live[a] ? (double)nb / extent : 0.0;
        for (uint32_t k = 0; k < nb; ++k) {
            empty_bounds(sc->bins[a][k].lo, sc->bins[a][k].hi);
            sc->bins[a][k].count = 0;
        }
    }
    /* bin_of on the three axes at once, in double as there: max keeps 0 for NaN and negative
     * x and min clamps to the last bin before the truncation, which is what bin_of decides. */
    const __m128d klo01 = _mm_set_pd(nb_bounds->klo[1], nb_bounds->klo[0]), klo2 = _mm_set_sd(nb_bounds->klo[2]);
    const __m128d sc01 = _mm_set_pd(scale[1], scale[0]), sc2 = _mm_set_sd(scale[2]);
    const __m128d zero = _mm_setzero_pd(), last = _mm_set1_pd((double)(nb - 1));
    for (uint32_t i = first; i < first + count; i += stride) {
        const sah_ref *r = &b->refs[i];
        __m128 lo = ref_lo(r), hi = _mm_load_ps(r->hi), k = _mm_add_ps(lo, hi);
        __m128d x01 = _mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(k), klo01), sc01);
        __m128d x2 = _mm_mul_pd(_mm_sub_pd(_mm_cvtps_pd(_mm_movehl_ps(k, k)), klo2), sc2);
        x01 = _mm_min_pd(_mm_max_pd(x01, zero), last);
        x2 = _mm_min_pd(_mm_max_pd(x2, zero), last);
        __m128i i01 = _mm_cvttpd_epi32(x01), i2 = _mm_cvttpd_epi32(x2);
        uint32_t idx[3] = {(uint32_t)_mm_cvtsi128_si32(i01), (uint32_t)_mm_cvtsi128_si32(_mm_shuffle_epi32(i01, 1)),
                           (uint32_t)_mm_cvtsi128_si32(i2)};
        for (int a = 0; a < 3; ++a) {
            sah_bin *bin = &sc->bins[a][idx[a]];
            _mm_store_ps(bin->lo, _mm_min_ps(lo, _mm_load_ps(bin->lo)));
            _mm_store_ps(bin->hi, _mm_max_ps(hi, _mm_load_ps(bin->hi)));
            bin->count++;
        }
    }
    sah_split best = {false, 0, 0, 0.0};
    const double area = area_d(nb_bounds->lo, nb_bounds->hi);
    for (int a = 0; a < 3; ++a) {
        if (!live[a]) {
            continue;
        }
        /* An empty bin leaves the running bounds and their area as they are. */
        _Alignas(16) float lo[4], hi[4];
        empty_bounds(lo, hi);
        uint32_t n = 0;
        double run_area = 0.0;
        for (uint32_t k = nb - 1; k >= 1; --k) {
            const sah_bin *bin = &sc->bins[a][k];
            if (bin->count > 0) {
                _mm_store_ps(lo, _mm_min_ps(_mm_load_ps(bin->lo), _mm_load_ps(lo)));
                _mm_store_ps(hi, _mm_max_ps(_mm_load_ps(bin->hi), _mm_load_ps(hi)));
                n += bin->count;
                run_area = area_d(lo, hi);
            }
            sc->right_area[k] = run_area;
            sc->right_count[k] = n;
        }
        empty_bounds(lo, hi);
        n = 0;
        run_area = 0.0;
        for (uint32_t k = 1; k < nb; ++k) {
            const sah_bin *bin = &sc->bins[a][k - 1];
            if (bin->count > 0) {
                _mm_store_ps(lo, _mm_min_ps(_mm_load_ps(bin->lo), _mm_load_ps(lo)));
                _mm_store_ps(hi, _mm_max_ps(_mm_load_ps(bin->hi), _mm_load_ps(hi)));
                n += bin->count;
                run_area = area_d(lo, hi);
            }
            if (n == 0 || sc->right_count[k] == 0) {
                continue;
            }
            /* A sample's counts stand for stride times as many. */
            double cost = b->cfg.traversal_cost * area +
                          b->cfg.intersection_cost * (run_area * blocks(b, n * stride) +
                                                      sc->right_area[k] * blocks(b, sc->right_count[k] * stride));
            if (!best.valid || cost < best.cost) {
                best = (sah_split){true, a, k, cost};
            }
        }
    }
    return best;
}

static inline float ref_key(const void *unused, const sah_ref *r, int a)
{
    (void)unused;
    return key_of(r, a);
}

FN_DEFINE_SELECT_KTH(select_kth_refs, sah_ref, const void *, ref_key)

/* Builds the subtree over refs[first .. first + count) at nodes[index ..], in at most 2 count - 1
 * slots, its first child's subtree right after it. The tree does not depend on the thread count;
 * where its nodes lie does, until fn_sah_build puts them in depth-first order. */
static subtree_stats build_node(const builder *b, uint32_t index, uint32_t first, uint32_t count,
                                const sah_bounds *bounds, uint32_t depth)
{
    fn_sah_node *node = &b->nodes[index];
    fn_bbox box = to_bbox(bounds);
    node->box = box;
    bool coincident = true;
    for (int a = 0; a < 3; ++a) {
        coincident = coincident && !(bounds->khi[a] > bounds->klo[a]);
    }
    double leaf_cost = b->cfg.intersection_cost * blocks(b, count) * area_d(bounds->lo, bounds->hi);
    bool leaf = count == 1 || (coincident && count <= UINT16_MAX);
    sah_split s = {false, 0, 0, 0.0};
    if (!leaf && !coincident && depth < FN_SAH_DEPTH_SAH) {
        split_scratch sc;
        s = find_split(b, &sc, first, count, bounds);
        leaf = count <= b->cfg.max_leaf_size && (!s.valid || leaf_cost <= s.cost);
    } else if (!leaf) {
        leaf = count <= b->cfg.max_leaf_size;
    }
    if (leaf) {
        node->offset = first;
        node->count = (uint16_t)count;
        node->axis = 0;
        return (subtree_stats){1, 1, 1, depth, count, 0.0, (double)count * fn_bbox_area(box)};
    }
    sah_ref *refs = b->refs;
    uint32_t nleft = 0;
    int axis = 0;
    sah_bounds left, right;
    empty_sah_bounds(&left);
    empty_sah_bounds(&right);
    if (s.valid) {
        axis = s.axis;
        float lo = bounds->klo[axis];
        const uint32_t nb = bins_for(b, count);
        double scale = (double)nb / ((double)bounds->khi[axis] - (double)lo);
        uint32_t i = first, j = first + count;
        while (i < j) {
            if (bin_of(key_of(&refs[i], axis), lo, scale, nb) < s.bin) {
                grow_ref(&left, &refs[i]);
                i++;
            } else {
                bool late = FN_MUTANT(sah_grow_after_swap);
                if (!late) grow_ref(&right, &refs[i]);
                sah_ref tmp = refs[i];
                refs[i] = refs[--j];
                refs[j] = tmp;
                if (late) grow_ref(&right, &refs[i]); /* the ref swapped in, not the one moved right */
            }
        }
        nleft = i - first;
    }
    if (nleft == 0 || nleft == count) {
        /* Too deep for SAH, coincident centroids too many for one leaf, or a sampled split that
         * put everything on one side: the median halves the count, which bounds the depth. */
        axis = 0;
        for (int a = 1; a < 3; ++a) {
            if ((double)bounds->khi[a] - bounds->klo[a] > (double)bounds->khi[axis] - bounds->klo[axis]) {
                axis = a;
            }
        }
        nleft = count / 2;
        select_kth_refs(NULL, refs, first, first + count, first + nleft, axis);
        range_bounds(b, first, nleft, &left);
        range_bounds(b, first + nleft, count - nleft, &right);
    }
    node->count = 0;
    node->axis = (uint16_t)axis;
    subtree_stats ls, rs;
    if (b->cfg.threads > 1 && nleft >= TASK_MIN_PRIMS && count - nleft >= TASK_MIN_PRIMS) {
        /* Both children at once: the second child's subtree goes after all the room the first
         * may take (2 nleft - 1 slots). */
        uint32_t second = index + 2 * nleft;
        node->offset = second;
#pragma omp task default(none) shared(ls, left) firstprivate(b, index, first, nleft, depth)
        ls = build_node(b, index + 1, first, nleft, &left, depth + 1);
        rs = build_node(b, second, first + nleft, count - nleft, &right, depth + 1);
#pragma omp taskwait
    } else {
        /* One after the other: the second child's subtree right after the first's last node. */
        ls = build_node(b, index + 1, first, nleft, &left, depth + 1);
        node->offset = index + 1 + ls.extent;
        rs = build_node(b, node->offset, first + nleft, count - nleft, &right, depth + 1);
    }
    return (subtree_stats){node->offset - index + rs.extent,
                           1 + ls.nodes + rs.nodes,
                           ls.leaves + rs.leaves,
                           ls.depth > rs.depth ? ls.depth : rs.depth,
                           ls.max_leaf_prims > rs.max_leaf_prims ? ls.max_leaf_prims : rs.max_leaf_prims,
                           fn_bbox_area(box) + (ls.inner_area + rs.inner_area),
                           ls.leaf_area + rs.leaf_area};
}

void fn_sah_tree_free(fn_sah_tree *tree)
{
    free(tree->nodes);
    free(tree->prim_ids);
    memset(tree, 0, sizeof *tree);
}

/* Copies the subtree at from[index] to to[] in depth-first order (a first child right after its
 * parent), returning its new index. */
static uint32_t compact(const fn_sah_node *from, uint32_t index, fn_sah_node *to, uint32_t *next)
{
    uint32_t at = (*next)++;
    to[at] = from[index];
    if (from[index].count == 0) {
        compact(from, index + 1, to, next);
        to[at].offset = compact(from, from[index].offset, to, next);
    }
    return at;
}

fn_status fn_sah_build(fn_context *ctx, const char *backend, const fn_prims *prims, const fn_sah_config *config,
                       fn_sah_tree *tree)
{
    memset(tree, 0, sizeof *tree);
    uint32_t n = fn_prims_count(prims);
    if (n == 0) {
        return FN_OK;
    }
    if (n > UINT32_MAX / 2) {
        return fn_fail(ctx, FN_ERROR_INPUT, "accelerator '%s': %u primitives are more than a tree can index",
                       backend, n);
    }
    sah_ref *refs = fn_huge_alloc((size_t)n * sizeof *refs);
    /* A binary tree with leaves of at least one primitive has at most 2n - 1 nodes: the build
     * places subtrees in that room, and the tree is then copied into as many nodes as it has. */
    fn_sah_node *room = fn_huge_alloc(((size_t)n * 2 - 1) * sizeof *room);
    tree->prim_ids = fn_huge_alloc((size_t)n * sizeof *tree->prim_ids);
    if (!refs || !room || !tree->prim_ids) {
        free(refs);
        free(room);
        fn_sah_tree_free(tree);
        return fn_fail(ctx, FN_ERROR_MEMORY, "accelerator '%s': out of memory building a BVH over %u primitives",
                       backend, n);
    }
    builder b = {room, *config, refs};
    const int threads = config->threads > 1 ? config->threads : 1;
    tree->nprims = n;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (uint32_t i = 0; i < n; ++i) {
        fn_bbox pb = fn_prims_bounds_of(prims, i);
        refs[i] = (sah_ref){{pb.lo.x, pb.lo.y, pb.lo.z}, i, {pb.hi.x, pb.hi.y, pb.hi.z, 0.0f}};
    }
    sah_bounds root;
    empty_sah_bounds(&root);
    for (uint32_t i = 0; i < n; ++i) {
        grow_ref(&root, &refs[i]);
    }
    subtree_stats st;
    if (threads > 1) {
#pragma omp parallel num_threads(threads) default(none) shared(b, n, root, st)
#pragma omp single
        st = build_node(&b, 0, 0, n, &root, 0);
    } else {
        st = build_node(&b, 0, 0, n, &root, 0);
    }
    tree->nnodes = st.nodes;
    tree->leaves = st.leaves;
    tree->depth = st.depth;
    tree->max_leaf_prims = st.max_leaf_prims;
    tree->inner_area = st.inner_area;
    tree->leaf_area = st.leaf_area;
    for (uint32_t i = 0; i < n; ++i) {
        tree->prim_ids[i] = refs[i].id;
    }
    free(refs);
    if (st.extent == st.nodes) {
        /* Depth-first already, no room left between subtrees: give back the rest. */
        fn_sah_node *shrunk = realloc(room, (size_t)st.nodes * sizeof *room);
        tree->nodes = shrunk ? shrunk : room;
        return FN_OK;
    }
    tree->nodes = fn_huge_alloc((size_t)st.nodes * sizeof *tree->nodes);
    if (!tree->nodes) {
        free(room);
        fn_sah_tree_free(tree);
        return fn_fail(ctx, FN_ERROR_MEMORY, "accelerator '%s': out of memory building a BVH over %u primitives",
                       backend, n);
    }
    uint32_t next = 0;
    compact(room, 0, tree->nodes, &next);
    free(room);
    return FN_OK;
}

double fn_sah_tree_cost(const fn_sah_tree *tree)
{
    double root_area = tree->nnodes > 0 ? fn_bbox_area(tree->nodes[0].box) : 0.0;
    return root_area > 0.0 ? (tree->inner_area + tree->leaf_area) / root_area : (double)tree->nprims;
}
