/* The uniform grid against brute force on the cases that are hard for grids: a dense cluster in a
 * huge box, rays along and starting on cell boundaries, huge primitives spanning many cells, flat
 * and badly scaled scenes; and its mailbox, statistics and parameters. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fn_accel.h"
#include "fn_rng.h"
#include "test_random.h"


/* Brute force and the grid built over the same primitives. */
typedef struct pair {
    fn_context *ctx;
    fn_accel *ref, *grid;
    const fn_prims *prims;
    int rays, hits;
} pair;

static pair open_pair(const fn_prims *prims, double lambda)
{
    pair p = {fn_context_create(), NULL, NULL, prims, 0, 0};
    assert_int_equal(fn_accel_create(p.ctx, "brute", &p.ref), FN_OK);
    assert_int_equal(fn_accel_create(p.ctx, "grid", &p.grid), FN_OK);
    if (lambda > 0.0) {
        assert_int_equal(fn_accel_set_param(p.grid, "lambda", lambda), FN_OK);
    }
    assert_int_equal(fn_accel_build(p.ref, prims), FN_OK);
    if (fn_accel_build(p.grid, prims) != FN_OK) {
        fail_msg("grid build: %s", fn_context_error(p.ctx));
    }
    return p;
}

static void close_pair(pair *p)
{
    fn_accel_release(p->ref);
    fn_accel_release(p->grid);
    fn_context_release(p->ctx);
}

/* Closest hit and any hit must agree with brute force: t bit-equal, the primitive only at a tie. */
static void check_ray(pair *p, const fn_ray *ray)
{
    fn_hit a = {0}, b = {0};
    bool ha = fn_accel_closest_hit(p->ref, ray, &a);
    bool hb = fn_accel_closest_hit(p->grid, ray, &b);
    if (ha != hb) {
        fail_msg("ray %d org (%.9g %.9g %.9g) dir (%.9g %.9g %.9g) [%g, %g]: brute %s (t %.9g), grid %s", p->rays,
                 ray->org.x, ray->org.y, ray->org.z, ray->dir.x, ray->dir.y, ray->dir.z, ray->tmin, ray->tmax,
                 ha ? "hit" : "missed", ha ? a.t : 0.0f, hb ? "hit" : "missed");
    }
    if (ha) {
        p->hits++;
        if (a.t != b.t) {
            fail_msg("ray %d: brute t %.9g (prim %u), grid t %.9g (prim %u)", p->rays, a.t, a.prim, b.t, b.prim);
        }
        if (a.prim != b.prim) {
            fn_hit c;
            fn_ray again = *ray;
            again.tmax = INFINITY;
            assert_true(fn_prims_intersect(p->prims, b.prim, &again, &c) && c.t == a.t);
        }
    }
    assert_int_equal(fn_accel_any_hit(p->grid, ray), ha);
    p->rays++;
}

/* Random rays around a scene of the given scale, a seventh of them axis-parallel. */
static void check_random_rays(pair *p, uint64_t seed, int n, float scale)
{
    fn_rng r = fn_rng_seeded(seed, 2);
    for (int i = 0; i < n; ++i) {
        fn_ray ray = {random_point(&r, 1.2f * scale), random_direction(&r), 0.0f, INFINITY};
        if (i % 7 == 0) {
            int axis = i % 3;
            float s = i % 2 ? 1.0f : -1.0f;
            ray.dir = fn_v3(axis == 0 ? s : 0.0f, axis == 1 ? s : 0.0f, axis == 2 ? s : 0.0f);
        }
        if (i % 5 == 0) {
            ray.tmax = 0.5f * scale * fn_rng_float(&r);
        }
        check_ray(p, &ray);
    }
}

static fn_triangle random_triangle(fn_rng *r, fn_vec3 c, float size)
{
    return (fn_triangle){fn_add(c, random_point(r, size)), fn_add(c, random_point(r, size)),
                         fn_add(c, random_point(r, size))};
}

static void test_teapot_in_a_stadium(void **state)
{
    (void)state;
    /* A closed box 2000 wide around a cluster 0.05 wide holding nearly every primitive, so that
     * the cluster falls into one or a few cells. */
    enum { NCLUSTER = 6000, NBOX = 12, NSPHERES = 40 };
    static fn_triangle tris[NCLUSTER + NBOX];
    static fn_sphere spheres[NSPHERES];
    fn_rng r = fn_rng_seeded(11, 1);
    const fn_vec3 centre = fn_v3(3.0f, -2.0f, 1.0f);
    for (int i = 0; i < NCLUSTER; ++i) {
        tris[i] = random_triangle(&r, fn_add(centre, random_point(&r, 0.025f)), 0.002f);
    }
    const float s = 1000.0f;
    fn_vec3 v[8];
    for (int i = 0; i < 8; ++i) {
        v[i] = fn_v3(i & 1 ? s : -s, i & 2 ? s : -s, i & 4 ? s : -s);
    }
    const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
    for (int f = 0; f < 6; ++f) {
        tris[NCLUSTER + 2 * f] = (fn_triangle){v[faces[f][0]], v[faces[f][1]], v[faces[f][2]]};
        tris[NCLUSTER + 2 * f + 1] = (fn_triangle){v[faces[f][0]], v[faces[f][2]], v[faces[f][3]]};
    }
    for (int i = 0; i < NSPHERES; ++i) {
        spheres[i] = (fn_sphere){fn_add(centre, random_point(&r, 0.03f)), 0.001f + 0.004f * fn_rng_float(&r)};
    }
    fn_prims prims = {tris, NCLUSTER + NBOX, spheres, NSPHERES, NULL, 0};
    pair p = open_pair(&prims, 0.0);
    /* From anywhere in the stadium towards the cluster; from near the cluster in any direction. */
    for (int i = 0; i < 1500; ++i) {
        fn_vec3 org = random_point(&r, 900.0f);
        fn_vec3 target = fn_add(centre, random_point(&r, 0.03f));
        fn_ray ray = {org, fn_normalize(fn_sub(target, org)), 0.0f, INFINITY};
        check_ray(&p, &ray);
        fn_ray near = {fn_add(centre, random_point(&r, 0.06f)), random_direction(&r), 0.0f, INFINITY};
        check_ray(&p, &near);
    }
    /* from outside the stadium */
    for (int i = 0; i < 300; ++i) {
        fn_vec3 org = fn_add(fn_v3(0.0f, 0.0f, 3000.0f), random_point(&r, 500.0f));
        fn_ray ray = {org, fn_normalize(fn_sub(fn_add(centre, random_point(&r, 0.03f)), org)), 0.0f, INFINITY};
        check_ray(&p, &ray);
    }
    check_random_rays(&p, 12, 500, 1000.0f);
    /* every ray inside the closed box hits something */
    assert_true(p.hits >= 3000);
    close_pair(&p);
}

/* The lattice scene: in [0, 8]^3 spheres of radius 0.5 in some unit cells (touching the cell
 * faces), unit squares in the planes x, y or z = integer, and triangles with lattice vertices
 * spanning several cells. With lambda = 512 / N the grid is 8 x 8 x 8, its boundaries within a
 * few ulps of the integers. */
typedef struct lattice {
    fn_triangle tris[1024];
    fn_sphere spheres[512];
    fn_prims prims;
} lattice;

static void make_lattice(lattice *l)
{
    uint32_t nt = 0, ns = 0;
    for (int i = 0; i < 8; ++i) {
        for (int j = 0; j < 8; ++j) {
            for (int k = 0; k < 8; ++k) {
                float x = (float)i, y = (float)j, z = (float)k;
                if ((i + j + k) % 5 == 0 || (i == 7 && j == 7 && k == 7)) {
                    l->spheres[ns++] = (fn_sphere){fn_v3(x + 0.5f, y + 0.5f, z + 0.5f), 0.5f};
                }
                int sel = (i + 2 * j + 3 * k) % 7;
                fn_vec3 a = fn_v3(x, y, z);
                fn_vec3 ex = fn_v3(x + 1, y, z), ey = fn_v3(x, y + 1, z), ez = fn_v3(x, y, z + 1);
                fn_vec3 exy = fn_v3(x + 1, y + 1, z), eyz = fn_v3(x, y + 1, z + 1), exz = fn_v3(x + 1, y, z + 1);
                if (sel == 0) {
                    l->tris[nt++] = (fn_triangle){a, ex, exy};
                    l->tris[nt++] = (fn_triangle){a, exy, ey};
                } else if (sel == 1) {
                    l->tris[nt++] = (fn_triangle){a, ey, eyz};
                    l->tris[nt++] = (fn_triangle){a, eyz, ez};
                } else if (sel == 2) {
                    l->tris[nt++] = (fn_triangle){a, ez, exz};
                    l->tris[nt++] = (fn_triangle){a, exz, ex};
                } else if (sel == 3 && i < 6 && j < 6 && k < 6) {
                    l->tris[nt++] = (fn_triangle){a, fn_v3(x + 2, y, z + 1), fn_v3(x, y + 2, z + 2)};
                }
            }
        }
    }
    l->prims = (fn_prims){l->tris, nt, l->spheres, ns, NULL, 0};
}

/* Coordinates on and next to the lattice's cell boundaries: the integers, their float
 * neighbours, and the boundaries as grid.c places them (bounds padded by 2^-20 of the largest
 * coordinate, rounded outwards), which the test does not depend on. */
static int boundary_coords(float *out)
{
    const int ks[] = {0, 1, 3, 4, 7, 8};
    double pad = 8.0 * 0x1p-20;
    double lo = nextafterf((float)(0.0 - pad), -INFINITY), hi = nextafterf((float)(8.0 + pad), INFINITY);
    int n = 0;
    for (size_t i = 0; i < sizeof ks / sizeof ks[0]; ++i) {
        float k = (float)ks[i];
        out[n++] = k;
        out[n++] = nextafterf(k, -INFINITY);
        out[n++] = nextafterf(k, INFINITY);
        out[n++] = (float)(lo + ks[i] * ((hi - lo) / 8.0));
    }
    return n;
}

static void test_rays_along_cell_boundaries(void **state)
{
    (void)state;
    static lattice l;
    make_lattice(&l);
    uint32_t n = fn_prims_count(&l.prims);
    pair p = open_pair(&l.prims, 512.0 / n);
    fn_accel_stats st;
    fn_accel_get_stats(p.grid, &st);
    assert_int_equal(st.nodes, 512);
    float c[32];
    int nc = boundary_coords(c);
    const float starts[] = {-1.0f, 0.0f, 3.0f, 4.0f, 9.0f};
    /* Axis-parallel rays with both other coordinates on or next to boundaries. */
    for (int axis = 0; axis < 3; ++axis) {
        for (int a = 0; a < nc; ++a) {
            for (int b = 0; b < nc; ++b) {
                for (size_t s = 0; s < sizeof starts / sizeof starts[0]; ++s) {
                    for (int sign = -1; sign <= 1; sign += 2) {
                        float o[3], d[3] = {0.0f, 0.0f, 0.0f};
                        o[axis] = starts[s];
                        o[(axis + 1) % 3] = c[a];
                        o[(axis + 2) % 3] = c[b];
                        d[axis] = (float)sign;
                        fn_ray ray = {fn_v3(o[0], o[1], o[2]), fn_v3(d[0], d[1], d[2]), 0.0f, INFINITY};
                        check_ray(&p, &ray);
                    }
                }
            }
        }
    }
    /* Diagonals through lattice corners and along boundary planes. */
    const fn_vec3 dirs[] = {fn_v3(1, 1, 1), fn_v3(1, 1, 0), fn_v3(1, -1, 0), fn_v3(0, 1, -1), fn_v3(-1, 1, 1),
                            fn_v3(1, 2, 0), fn_v3(2, 0, 1), fn_v3(1, 2, 3)};
    for (int a = 0; a < nc; ++a) {
        for (int b = 0; b < nc; b += 3) {
            for (size_t k = 0; k < sizeof dirs / sizeof dirs[0]; ++k) {
                fn_ray ray = {fn_v3(-1.0f, c[a] - 1.0f, c[b]), dirs[k], 0.0f, INFINITY};
                check_ray(&p, &ray);
                ray.org = fn_v3(c[a], c[b], c[(a + b) % nc]);
                check_ray(&p, &ray);
                ray.dir = fn_neg(ray.dir);
                check_ray(&p, &ray);
            }
        }
    }
    assert_true(p.hits > p.rays / 3);
    close_pair(&p);
}

static void test_rays_starting_on_cell_boundaries(void **state)
{
    (void)state;
    static lattice l;
    make_lattice(&l);
    pair p = open_pair(&l.prims, 512.0 / fn_prims_count(&l.prims));
    float c[32];
    int nc = boundary_coords(c);
    fn_rng r = fn_rng_seeded(5, 3);
    for (int i = 0; i < 6000; ++i) {
        /* on a boundary in one, two or three coordinates, the others anywhere */
        float o[3];
        for (int a = 0; a < 3; ++a) {
            o[a] = (int)(fn_rng_u32(&r) % 3) <= (i % 3) ? c[fn_rng_u32(&r) % (uint32_t)nc] : 8.0f * fn_rng_float(&r);
        }
        fn_ray ray = {fn_v3(o[0], o[1], o[2]), random_direction(&r), 0.0f, INFINITY};
        if (i % 4 == 0) {
            int axis = (int)(fn_rng_u32(&r) % 3);
            float s = fn_rng_u32(&r) % 2 ? 1.0f : -1.0f;
            ray.dir = fn_v3(axis == 0 ? s : 0.0f, axis == 1 ? s : 0.0f, axis == 2 ? s : 0.0f);
        }
        if (i % 6 == 0) {
            ray.tmax = 3.0f * fn_rng_float(&r);
        }
        if (i % 10 == 0) {
            /* tmin > 0: the walk starts inside the grid, not at the origin */
            ray.tmin = 2.0f * fn_rng_float(&r);
        }
        check_ray(&p, &ray);
    }
    assert_true(p.hits > 2000);
    close_pair(&p);
}

static void test_huge_triangles_spanning_all_cells(void **state)
{
    (void)state;
    /* Two triangles forming a 20 x 20 square in z = 0 and small primitives just above it: the
     * grid is one cell thick and every cell holds part of the square. */
    enum { NSMALL = 300, NSPHERES = 100 };
    static fn_triangle tris[NSMALL + 2];
    static fn_sphere spheres[NSPHERES];
    fn_rng r = fn_rng_seeded(21, 1);
    tris[0] = (fn_triangle){fn_v3(-10, -10, 0), fn_v3(10, -10, 0), fn_v3(10, 10, 0)};
    tris[1] = (fn_triangle){fn_v3(-10, -10, 0), fn_v3(10, 10, 0), fn_v3(-10, 10, 0)};
    for (int i = 0; i < NSMALL; ++i) {
        fn_vec3 c = random_point(&r, 9.0f);
        c.z = 0.03f;
        tris[i + 2] = random_triangle(&r, c, 0.2f);
        tris[i + 2].v0.z = tris[i + 2].v1.z = tris[i + 2].v2.z = 0.01f + 0.04f * fn_rng_float(&r);
        tris[i + 2].v2.z += 0.005f;
    }
    for (int i = 0; i < NSPHERES; ++i) {
        fn_vec3 c = random_point(&r, 9.0f);
        c.z = 0.03f;
        spheres[i] = (fn_sphere){c, 0.02f};
    }
    fn_prims prims = {tris, NSMALL + 2, spheres, NSPHERES, NULL, 0};
    pair p = open_pair(&prims, 0.0);
    fn_accel_stats st;
    fn_accel_get_stats(p.grid, &st);
    assert_true(st.nodes > 1000);
    assert_int_equal(st.leaves, st.nodes);
    check_random_rays(&p, 22, 3000, 10.0f);
    /* grazing rays nearly in the square's plane, and rays in it */
    for (int i = 0; i < 2000; ++i) {
        fn_vec3 o = random_point(&r, 12.0f);
        o.z = i % 2 ? 0.0f : 0.01f * fn_rng_float(&r);
        fn_vec3 d = random_direction(&r);
        d.z = i % 2 ? 0.0f : -1e-3f * fn_rng_float(&r);
        fn_ray ray = {o, d, 0.0f, INFINITY};
        check_ray(&p, &ray);
    }
    assert_true(p.hits > 500);
    close_pair(&p);

    /* One huge triangle alone, tilted through a fine grid. */
    fn_triangle big = {fn_v3(-100, -100, -50), fn_v3(100, -100, 50), fn_v3(0, 100, 0)};
    fn_prims one = {&big, 1, NULL, 0, NULL, 0};
    p = open_pair(&one, 2000.0);
    fn_accel_get_stats(p.grid, &st);
    assert_true(st.leaves > 100);
    check_random_rays(&p, 23, 2000, 100.0f);
    close_pair(&p);
}

static void test_mailbox_tests_each_prim_once(void **state)
{
    (void)state;
    /* One triangle in z = 0 over a 100 x 100 x 1 grid: rays crossing many of its cells test it once. */
    fn_triangle big = {fn_v3(-10, -10, 0), fn_v3(30, -10, 0), fn_v3(-10, 30, 0)};
    fn_prims one = {&big, 1, NULL, 0, NULL, 0};
    pair p = open_pair(&one, 10000.0);
    fn_accel_stats st;
    fn_accel_get_stats(p.grid, &st);
    assert_int_equal(st.nodes, 10000);
    assert_true(st.leaves > 4000);
    assert_int_equal(st.max_leaf_prims, 1);
    const fn_ray rays[] = {
        /* in the plane: misses (parallel), walking every cell across the triangle */
        {fn_v3(-9.5f, -9.5f, 0.0f), fn_normalize(fn_v3(1, 1, 0)), 0.0f, INFINITY},
        {fn_v3(-9.5f, 0.5f, 0.0f), fn_v3(1, 0, 0), 0.0f, INFINITY},
        /* nearly in the plane, inside the grid's thin slab: hits at t = 10 after crossing many cells */
        {fn_v3(-9.0f, -9.0f, 1e-5f), fn_v3(1, 1, -1e-6f), 0.0f, INFINITY},
    };
    for (size_t i = 0; i < sizeof rays / sizeof rays[0]; ++i) {
        fn_trace_counts closest = {0}, any = {0};
        fn_hit h;
        bool hit = fn_accel_closest_hit_counted(p.grid, &rays[i], &h, &closest);
        assert_int_equal(hit, i == 2);
        assert_int_equal(fn_accel_any_hit_counted(p.grid, &rays[i], &any), i == 2);
        assert_int_equal(closest.prims_tested, 1);
        assert_int_equal(any.prims_tested, 1);
        /* without the mailbox every cell visited would have tested it */
        assert_true(closest.nodes_visited >= 20);
        if (i == 2) {
            assert_float_equal(h.t, 10.0f, 1e-4f);
        }
        check_ray(&p, &rays[i]);
    }
    close_pair(&p);
}

/* Soups scaled to 1e-6 and 1e6, a flat soup, and coincident triangles. */
static void test_scales_flat_and_coincident(void **state)
{
    (void)state;
    enum { N = 3000, NS = 60 };
    static fn_triangle tris[N];
    static fn_sphere spheres[NS];
    const float scales[] = {1e-6f, 1.0f, 1e6f};
    for (size_t k = 0; k < sizeof scales / sizeof scales[0]; ++k) {
        float s = scales[k];
        fn_rng r = fn_rng_seeded(31 + k, 1);
        for (int i = 0; i < N; ++i) {
            tris[i] = random_triangle(&r, random_point(&r, s), 0.05f * s);
        }
        for (int i = 0; i < NS; ++i) {
            spheres[i] = (fn_sphere){random_point(&r, 0.8f * s), s * (0.01f + 0.05f * fn_rng_float(&r))};
        }
        fn_prims prims = {tris, N, spheres, NS, NULL, 0};
        pair p = open_pair(&prims, 0.0);
        check_random_rays(&p, 32 + k, 2000, s);
        assert_true(p.hits > 200);
        close_pair(&p);
        if (k == 2) {
            /* far from the origin: a scene 20 wide at coordinates near 1e6 */
            const fn_vec3 off = fn_v3(1e5f, -3e5f, 7e5f);
            for (int i = 0; i < N; ++i) {
                tris[i].v0 = fn_add(fn_scale(tris[i].v0, 1e-5f), off);
                tris[i].v1 = fn_add(fn_scale(tris[i].v1, 1e-5f), off);
                tris[i].v2 = fn_add(fn_scale(tris[i].v2, 1e-5f), off);
            }
            fn_prims far = {tris, N, NULL, 0, NULL, 0};
            p = open_pair(&far, 0.0);
            fn_rng q = fn_rng_seeded(33, 2);
            for (int i = 0; i < 2000; ++i) {
                fn_vec3 o = fn_add(off, random_point(&q, 15.0f));
                fn_ray ray = {o, random_direction(&q), 0.0f, INFINITY};
                check_ray(&p, &ray);
            }
            close_pair(&p);
        }
    }
    /* flat: every triangle and sphere centre in z = 0 */
    fn_rng r = fn_rng_seeded(41, 1);
    for (int i = 0; i < N; ++i) {
        tris[i] = random_triangle(&r, random_point(&r, 10.0f), 0.5f);
        tris[i].v0.z = tris[i].v1.z = tris[i].v2.z = 0.0f;
    }
    fn_prims flat = {tris, N, NULL, 0, NULL, 0};
    pair p = open_pair(&flat, 0.0);
    fn_accel_stats st;
    fn_accel_get_stats(p.grid, &st);
    assert_true(st.nodes > 1000);
    check_random_rays(&p, 42, 3000, 10.0f);
    assert_true(p.hits > 100);
    close_pair(&p);
    /* coincident: no cell separates them */
    for (int i = 0; i < 300; ++i) {
        tris[i] = (fn_triangle){fn_v3(-1, -1, 0), fn_v3(1, -1, 0), fn_v3(0, 1, 0)};
    }
    fn_prims same = {tris, 300, NULL, 0, NULL, 0};
    p = open_pair(&same, 0.0);
    fn_accel_get_stats(p.grid, &st);
    assert_int_equal(st.max_leaf_prims, 300);
    check_random_rays(&p, 43, 1000, 2.0f);
    close_pair(&p);
    /* a single point-sized sphere: zero extent on every axis */
    fn_sphere dot = {fn_v3(0.5f, 0.5f, 0.5f), 0.0f};
    fn_prims point = {NULL, 0, &dot, 1, NULL, 0};
    p = open_pair(&point, 0.0);
    fn_accel_get_stats(p.grid, &st);
    assert_int_equal(st.nodes, 1);
    check_random_rays(&p, 44, 200, 1.0f);
    close_pair(&p);
}

static void test_params_and_stats(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_accel *a = NULL;
    assert_int_equal(fn_accel_create(ctx, "grid", &a), FN_OK);
    assert_int_equal(fn_accel_set_param(a, "lambda", 0.0), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "lambda"));
    assert_int_equal(fn_accel_set_param(a, "max_cells", 0.0), FN_ERROR_INPUT);
    assert_int_equal(fn_accel_set_param(a, "leaf_size", 4.0), FN_ERROR_INPUT);
    enum { N = 4000 };
    static fn_triangle tris[N];
    fn_rng r = fn_rng_seeded(51, 1);
    for (int i = 0; i < N; ++i) {
        tris[i] = random_triangle(&r, random_point(&r, 10.0f), 0.3f);
    }
    fn_prims prims = {tris, N, NULL, 0, NULL, 0};
    assert_int_equal(fn_accel_build(a, &prims), FN_OK);
    fn_accel_stats st;
    fn_accel_get_stats(a, &st);
    /* about lambda x N = 108000 cells */
    assert_true(st.nodes > 80000 && st.nodes < 140000);
    assert_true(st.leaves > 0 && st.leaves <= st.nodes);
    assert_int_equal(st.depth, 0);
    assert_true(st.max_leaf_prims >= 1 && st.max_leaf_prims < 100);
    assert_true(st.memory_bytes > st.nodes * 4);
    assert_true(st.sah_cost > 0.0);
    assert_int_equal(fn_accel_set_param(a, "max_cells", 100.0), FN_OK);
    assert_int_equal(fn_accel_build(a, &prims), FN_OK);
    fn_accel_get_stats(a, &st);
    assert_true(st.nodes <= 100 && st.nodes >= 27);
    fn_accel_release(a);
    /* lambda = 1 and 100 both give correct results */
    const double lambdas[] = {1.0, 100.0};
    for (size_t k = 0; k < 2; ++k) {
        pair p = open_pair(&prims, lambdas[k]);
        check_random_rays(&p, 52 + k, 1000, 10.0f);
        close_pair(&p);
    }
    /* a non-finite coordinate is an input error naming the backend */
    assert_int_equal(fn_accel_create(ctx, "grid", &a), FN_OK);
    tris[7].v1.x = NAN;
    assert_int_equal(fn_accel_build(a, &prims), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "grid"));
    fn_accel_release(a);
    fn_context_release(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_teapot_in_a_stadium),
        cmocka_unit_test(test_rays_along_cell_boundaries),
        cmocka_unit_test(test_rays_starting_on_cell_boundaries),
        cmocka_unit_test(test_huge_triangles_spanning_all_cells),
        cmocka_unit_test(test_mailbox_tests_each_prim_once),
        cmocka_unit_test(test_scales_flat_and_coincident),
        cmocka_unit_test(test_params_and_stats),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
