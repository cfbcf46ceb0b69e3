/* kd-tree specific differential tests against brute force: rays in and starting on split planes,
 * axis-parallel rays along box edges, primitives lying in split planes, coincident and straddling
 * primitives (the depth and reference caps must end the build), flat scenes, extreme scales,
 * grid-snapped scenes with rays inside split planes, the parameters, and the SAH's saving in
 * primitive tests. */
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

typedef struct param {
    const char *name;
    double value;
} param;

static float uniform(fn_rng *r, float lo, float hi) { return lo + (hi - lo) * fn_rng_float(r); }


static fn_accel *build(fn_context *ctx, const char *name, const fn_prims *prims, const param *params, size_t nparams)
{
    fn_accel *a = NULL;
    assert_int_equal(fn_accel_create(ctx, name, &a), FN_OK);
    for (size_t k = 0; k < nparams; ++k) {
        assert_int_equal(fn_accel_set_param(a, params[k].name, params[k].value), FN_OK);
    }
    if (fn_accel_build(a, prims) != FN_OK) {
        fail_msg("%s: %s", name, fn_context_error(ctx));
    }
    return a;
}

/* Closest and any hit of the kd-tree against brute force on the given rays; returns the hits. */
static int compare_rays(const fn_prims *prims, const fn_ray *rays, int nrays, const param *params, size_t nparams,
                        const char *what)
{
    fn_context *ctx = fn_context_create();
    fn_accel *ref = build(ctx, "brute", prims, NULL, 0);
    fn_accel *kd = build(ctx, "kdtree", prims, params, nparams);
    int hits = 0;
    for (int i = 0; i < nrays; ++i) {
        const fn_ray *ray = &rays[i];
        fn_hit a = {0}, b = {0};
        bool ha = fn_accel_closest_hit(ref, ray, &a);
        bool hb = fn_accel_closest_hit(kd, ray, &b);
        if (ha != hb) {
            fail_msg("%s: ray %d (%g %g %g) -> (%g %g %g): brute %s, kdtree %s", what, i, ray->org.x, ray->org.y,
                     ray->org.z, ray->dir.x, ray->dir.y, ray->dir.z, ha ? "hit" : "missed", hb ? "hit" : "missed");
        }
        if (ha) {
            hits++;
            if (a.t != b.t) {
                fail_msg("%s: ray %d: brute t = %.9g (prim %u), kdtree t = %.9g (prim %u)", what, i, a.t, a.prim, b.t,
                         b.prim);
            }
            if (a.prim != b.prim) {
                /* only a tie in t may pick another primitive */
                fn_hit c;
                fn_ray again = *ray;
                again.tmax = INFINITY;
                assert_true(fn_prims_intersect(prims, b.prim, &again, &c) && c.t == a.t);
            }
        }
        if (fn_accel_any_hit(kd, ray) != ha) {
            fail_msg("%s: ray %d: any_hit disagrees with closest_hit", what, i);
        }
    }
    fn_accel_release(ref);
    fn_accel_release(kd);
    fn_context_release(ctx);
    return hits;
}

/* Two triangles of an axis-aligned box face. */
static void add_quad(fn_triangle *t, fn_vec3 a, fn_vec3 b, fn_vec3 c, fn_vec3 d)
{
    t[0] = (fn_triangle){a, b, c};
    t[1] = (fn_triangle){a, c, d};
}

/* The 12 triangles of the box [lo, hi]. */
static void add_box(fn_triangle *t, fn_vec3 lo, fn_vec3 hi)
{
    fn_vec3 p[8];
    for (int i = 0; i < 8; ++i) {
        p[i] = fn_v3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
    }
    add_quad(t + 0, p[0], p[1], p[3], p[2]);
    add_quad(t + 2, p[4], p[5], p[7], p[6]);
    add_quad(t + 4, p[0], p[1], p[5], p[4]);
    add_quad(t + 6, p[2], p[3], p[7], p[6]);
    add_quad(t + 8, p[0], p[2], p[6], p[4]);
    add_quad(t + 10, p[1], p[3], p[7], p[5]);
}

/* A coordinate on the lattice of box faces (integers and halves), or random. */
static float lattice(fn_rng *r, float lo, float hi)
{
    float u = fn_rng_float(r);
    if (u < 0.4f) {
        return floorf(uniform(r, lo, hi));
    }
    if (u < 0.7f) {
        return floorf(uniform(r, lo, hi)) + 0.5f;
    }
    return uniform(r, lo, hi);
}

/* Components 0, +-1 or random: axis-parallel, diagonal and general directions. */
static fn_vec3 lattice_direction(fn_rng *r)
{
    for (;;) {
        float c[3];
        for (int k = 0; k < 3; ++k) {
            float u = fn_rng_float(r);
            c[k] = u < 0.4f ? 0.0f : (u < 0.6f ? 1.0f : (u < 0.8f ? -1.0f : uniform(r, -1.0f, 1.0f)));
        }
        if (c[0] != 0.0f || c[1] != 0.0f || c[2] != 0.0f) {
            return fn_v3(c[0], c[1], c[2]);
        }
    }
}

/* Rays whose origins lie on the lattice planes (so on split planes: the kd-tree splits at box
 * faces) and whose directions are often axis-parallel or lie in a plane. */
static void lattice_rays(fn_ray *rays, int n, uint64_t seed, float lo, float hi)
{
    fn_rng r = fn_rng_seeded(seed, 3);
    for (int i = 0; i < n; ++i) {
        fn_vec3 o = fn_v3(lattice(&r, lo, hi), lattice(&r, lo, hi), lattice(&r, lo, hi));
        rays[i] = (fn_ray){o, lattice_direction(&r), 0.0f, INFINITY};
        if (i % 4 == 1) {
            rays[i].tmax = uniform(&r, 0.0f, 3.0f);
        }
        if (i % 6 == 2) {
            rays[i].tmin = uniform(&r, 0.0f, 1.0f);
        }
    }
}

static void test_split_planes_on_box_lattice(void **state)
{
    (void)state;
    /* 4 x 4 x 4 boxes [i, i + 0.5]^3: every face is a candidate split plane, and every face
     * triangle lies in one. */
    enum { side = 4, nboxes = side * side * side };
    fn_triangle *tris = malloc(nboxes * 12 * sizeof *tris);
    int k = 0;
    for (int i = 0; i < side; ++i) {
        for (int j = 0; j < side; ++j) {
            for (int l = 0; l < side; ++l) {
                fn_vec3 lo = fn_v3((float)i, (float)j, (float)l);
                add_box(tris + 12 * k++, lo, fn_add(lo, fn_v3(0.5f, 0.5f, 0.5f)));
            }
        }
    }
    fn_prims p = {tris, nboxes * 12, NULL, 0, NULL, 0};
    enum { nrays = 20000 };
    fn_ray *rays = malloc(nrays * sizeof *rays);
    lattice_rays(rays, nrays, 11, -1.0f, side + 1.0f);
    int hits = compare_rays(&p, rays, nrays, NULL, 0, "box lattice");
    assert_true(hits > nrays / 10);
    /* Leaves of one primitive force splits through every face plane. */
    param deep[] = {{"leaf_size", 1}, {"traversal_cost", 0.01}};
    compare_rays(&p, rays, nrays, deep, 2, "box lattice, deep");
    free(rays);
    free(tris);
}

static void test_spheres_touching_split_planes(void **state)
{
    (void)state;
    /* Spheres whose boxes touch at the half-integer planes, and triangles through their centres. */
    enum { side = 5 };
    fn_sphere spheres[side * side];
    fn_triangle tris[side * side];
    for (int i = 0; i < side; ++i) {
        for (int j = 0; j < side; ++j) {
            fn_vec3 c = fn_v3((float)i, (float)j, 0.0f);
            spheres[i * side + j] = (fn_sphere){c, 0.5f};
            tris[i * side + j] = (fn_triangle){fn_add(c, fn_v3(-0.5f, 0, 0)), fn_add(c, fn_v3(0.5f, 0, 0)),
                                               fn_add(c, fn_v3(0, 0.5f, 0.5f))};
        }
    }
    fn_prims p = {tris, side * side, spheres, side * side, NULL, 0};
    enum { nrays = 20000 };
    fn_ray *rays = malloc(nrays * sizeof *rays);
    lattice_rays(rays, nrays, 12, -1.0f, side);
    int hits = compare_rays(&p, rays, nrays, NULL, 0, "spheres on planes");
    assert_true(hits > nrays / 10);
    free(rays);
}

static void test_stacked_planes(void **state)
{
    (void)state;
    /* Ten quads filling z = 0..9 planes with small triangles between: the quads are planar
     * primitives in the best split planes. Rays cross the planes, start on them, or lie in them. */
    enum { nquads = 10, nsmall = 2000 };
    fn_triangle *tris = malloc((2 * nquads + nsmall) * sizeof *tris);
    for (int i = 0; i < nquads; ++i) {
        float z = (float)i;
        add_quad(tris + 2 * i, fn_v3(0, 0, z), fn_v3(10, 0, z), fn_v3(10, 10, z), fn_v3(0, 10, z));
    }
    fn_rng r = fn_rng_seeded(13, 1);
    for (int i = 0; i < nsmall; ++i) {
        fn_vec3 c = fn_v3(uniform(&r, 0, 10), uniform(&r, 0, 10), uniform(&r, 0, 9));
        tris[2 * nquads + i] = (fn_triangle){fn_add(c, random_point(&r, 0.3f)), fn_add(c, random_point(&r, 0.3f)),
                                             fn_add(c, random_point(&r, 0.3f))};
    }
    fn_prims p = {tris, 2 * nquads + nsmall, NULL, 0, NULL, 0};
    enum { nrays = 20000 };
    fn_ray *rays = malloc(nrays * sizeof *rays);
    lattice_rays(rays, nrays, 14, -1.0f, 11.0f);
    for (int i = 0; i < nrays; i += 3) {
        /* origins exactly on a quad's plane, heading anywhere */
        rays[i].org.z = floorf(uniform(&r, 0.0f, 10.0f));
        rays[i].dir = i % 2 ? random_direction(&r) : rays[i].dir;
    }
    int hits = compare_rays(&p, rays, nrays, NULL, 0, "stacked planes");
    assert_true(hits > nrays / 5);
    free(rays);
    free(tris);
}

/* A coordinate on a grid of step q with probability 0.6, else anywhere in [lo, hi). */
static float snapped(fn_rng *r, float lo, float hi, float q)
{
    float x = uniform(r, lo, hi);
    return fn_rng_float(r) < 0.6f ? q * floorf(x / q) : x;
}

static void test_quantised_scenes(void **state)
{
    (void)state;
    /* Small scenes of triangles and spheres snapped to a grid, at scales from 1e-5 to 1e5, some
     * flat, some with repeated triangles; rays start on grid planes with zero direction
     * components, so they often run inside split planes, where the traversal takes both sides
     * for the whole interval and the stacked entries are not sorted by t. */
    enum { nscenes = 40, nrays = 2000, max_tris = 400, max_spheres = 20 };
    fn_triangle *t = malloc(max_tris * sizeof *t);
    fn_sphere *sph = malloc(max_spheres * sizeof *sph);
    fn_ray *rays = malloc(nrays * sizeof *rays);
    for (int sc = 0; sc < nscenes; ++sc) {
        fn_rng r = fn_rng_seeded(1000 + (uint64_t)sc, 7);
        int nt = 1 + (int)(fn_rng_float(&r) * (max_tris - 1)), ns = (int)(fn_rng_float(&r) * max_spheres);
        float scale = powf(10.0f, uniform(&r, -5.0f, 5.0f));
        float q = scale * (fn_rng_float(&r) < 0.5f ? 0.25f : 0.5f);
        bool flat = fn_rng_float(&r) < 0.3f;
        int flat_axis = (int)(fn_rng_float(&r) * 3.0f) % 3;
        for (int i = 0; i < nt; ++i) {
            float v[3][3], c[3];
            for (int a = 0; a < 3; ++a) {
                c[a] = snapped(&r, -4.0f * scale, 4.0f * scale, q);
            }
            float size = scale * uniform(&r, 0.01f, 2.0f);
            for (int k = 0; k < 3; ++k) {
                for (int a = 0; a < 3; ++a) {
                    v[k][a] = fn_rng_float(&r) < 0.3f ? c[a] : snapped(&r, c[a] - size, c[a] + size, q);
                    if (flat && a == flat_axis) {
                        v[k][a] = (float)(i % 3) * q;
                    }
                }
            }
            t[i] = (fn_triangle){fn_v3(v[0][0], v[0][1], v[0][2]), fn_v3(v[1][0], v[1][1], v[1][2]),
                                 fn_v3(v[2][0], v[2][1], v[2][2])};
            if (i > 0 && fn_rng_float(&r) < 0.05f) {
                t[i] = t[i - 1];
            }
        }
        for (int i = 0; i < ns; ++i) {
            fn_vec3 c = fn_v3(snapped(&r, -4.0f * scale, 4.0f * scale, q), snapped(&r, -4.0f * scale, 4.0f * scale, q),
                              snapped(&r, -4.0f * scale, 4.0f * scale, q));
            sph[i] = (fn_sphere){c, scale * (fn_rng_float(&r) < 0.5f ? 0.5f : uniform(&r, 0.05f, 1.0f))};
        }
        for (int i = 0; i < nrays; ++i) {
            fn_vec3 o = fn_v3(snapped(&r, -5.0f * scale, 5.0f * scale, q), snapped(&r, -5.0f * scale, 5.0f * scale, q),
                              snapped(&r, -5.0f * scale, 5.0f * scale, q));
            fn_vec3 d = lattice_direction(&r);
            if (i % 3 == 0) {
                /* at a vertex or a centroid */
                const fn_triangle *g = &t[(int)(fn_rng_float(&r) * (float)nt) % nt];
                fn_vec3 target = i % 6 == 0 ? g->v1 : fn_scale(fn_add(fn_add(g->v0, g->v1), g->v2), 1.0f / 3.0f);
                d = fn_sub(target, o);
            }
            rays[i] = (fn_ray){o, d, 0.0f, i % 7 == 0 ? uniform(&r, 0.0f, 3.0f) : INFINITY};
        }
        fn_prims p = {t, (uint32_t)nt, sph, (uint32_t)ns, NULL, 0};
        param deep[] = {{"traversal_cost", 0.01}};
        compare_rays(&p, rays, nrays, deep, sc % 2, "quantised");
    }
    free(rays);
    free(sph);
    free(t);
}

static void test_coincident_and_straddling(void **state)
{
    (void)state;
    /* 3000 copies of one small triangle, 2000 copies of one triangle spanning the whole scene
     * (it straddles every split) and 2000 random small ones: duplication must stay capped. */
    enum { ncopies = 3000, nbig = 2000, nsmall = 2000, n = ncopies + nbig + nsmall };
    fn_triangle *tris = malloc(n * sizeof *tris);
    fn_rng r = fn_rng_seeded(15, 1);
    for (int i = 0; i < ncopies; ++i) {
        tris[i] = (fn_triangle){fn_v3(1, 1, 1), fn_v3(1.2f, 1, 1), fn_v3(1, 1.3f, 1.1f)};
    }
    for (int i = 0; i < nbig; ++i) {
        tris[ncopies + i] = (fn_triangle){fn_v3(-10, -10, -10), fn_v3(10, -10, 10), fn_v3(0, 10, 0)};
    }
    for (int i = 0; i < nsmall; ++i) {
        fn_vec3 c = random_point(&r, 10.0f);
        tris[ncopies + nbig + i] = (fn_triangle){fn_add(c, random_point(&r, 0.3f)),
                                                 fn_add(c, random_point(&r, 0.3f)), fn_add(c, random_point(&r, 0.3f))};
    }
    fn_prims p = {tris, n, NULL, 0, NULL, 0};
    const double caps[] = {8, 2, 1};
    for (size_t c = 0; c < sizeof caps / sizeof caps[0]; ++c) {
        fn_context *ctx = fn_context_create();
        param prm[] = {{"max_refs", caps[c]}};
        fn_accel *a = build(ctx, "kdtree", &p, prm, 1);
        fn_accel_stats st;
        fn_accel_get_stats(a, &st);
        assert_true(st.depth <= 64);
        /* 8-byte nodes and 4-byte references, at most max_refs per primitive, and a header */
        assert_true(st.memory_bytes <= st.nodes * 8 + (size_t)(caps[c] * n) * 4 + 256);
        assert_true(st.max_leaf_prims >= ncopies);
        fn_accel_release(a);
        fn_context_release(ctx);
    }
    enum { nrays = 4000 };
    fn_ray *rays = malloc(nrays * sizeof *rays);
    for (int i = 0; i < nrays; ++i) {
        rays[i] = (fn_ray){random_point(&r, 12.0f), random_direction(&r), 0.0f, INFINITY};
        if (i % 3 == 0) {
            /* aimed at the copies */
            rays[i].dir = fn_normalize(fn_sub(fn_v3(1.05f, 1.05f, 1.02f), rays[i].org));
        }
    }
    int hits = compare_rays(&p, rays, nrays, NULL, 0, "coincident");
    assert_true(hits > nrays / 3);
    param tight[] = {{"max_refs", 1}};
    compare_rays(&p, rays, nrays, tight, 1, "coincident, max_refs 1");
    free(rays);
    free(tris);
}

static void test_flat_scenes(void **state)
{
    (void)state;
    /* Triangles all in z = 0, then in a slab 1e-6 thick, then all in x = 5. */
    enum { n = 3000, nrays = 6000 };
    fn_triangle *tris = malloc(n * sizeof *tris);
    fn_ray *rays = malloc(nrays * sizeof *rays);
    for (int variant = 0; variant < 3; ++variant) {
        fn_rng r = fn_rng_seeded(16 + (uint64_t)variant, 1);
        for (int i = 0; i < n; ++i) {
            fn_vec3 c = random_point(&r, 10.0f);
            fn_vec3 v[3];
            for (int k = 0; k < 3; ++k) {
                v[k] = fn_add(c, random_point(&r, 0.5f));
                if (variant == 0) {
                    v[k].z = 0.0f;
                } else if (variant == 1) {
                    v[k].z = 1e-6f * fn_rng_float(&r);
                } else {
                    v[k].x = 5.0f;
                }
            }
            tris[i] = (fn_triangle){v[0], v[1], v[2]};
        }
        for (int i = 0; i < nrays; ++i) {
            fn_vec3 o = random_point(&r, 12.0f);
            fn_vec3 d = random_direction(&r);
            if (i % 4 == 0) {
                /* grazing: almost in the plane */
                if (variant == 2) {
                    o.x = 5.0f + uniform(&r, -1e-3f, 1e-3f);
                    d.x = uniform(&r, -1e-4f, 1e-4f);
                } else {
                    o.z = uniform(&r, -1e-3f, 1e-3f);
                    d.z = uniform(&r, -1e-4f, 1e-4f);
                }
            } else if (i % 4 == 1) {
                /* in the plane, or straight at it */
                if (variant == 2) {
                    o.x = 5.0f;
                    d = i % 8 == 1 ? fn_v3(0.0f, d.y, d.z) : fn_v3(-1.0f, 0.0f, 0.0f);
                    o.x = i % 8 == 1 ? 5.0f : 7.0f;
                } else {
                    o.z = i % 8 == 1 ? 0.0f : 3.0f;
                    d = i % 8 == 1 ? fn_v3(d.x, d.y, 0.0f) : fn_v3(0.0f, 0.0f, -1.0f);
                }
            }
            rays[i] = (fn_ray){o, d, 0.0f, INFINITY};
        }
        fn_prims p = {tris, n, NULL, 0, NULL, 0};
        const char *what = variant == 0 ? "flat z" : (variant == 1 ? "thin z" : "flat x");
        int hits = compare_rays(&p, rays, nrays, NULL, 0, what);
        assert_true(hits > nrays / 20);
    }
    free(rays);
    free(tris);
}

static void test_extreme_scales(void **state)
{
    (void)state;
    enum { n = 2000, ns = 40, nrays = 4000 };
    const float scales[] = {1e-6f, 1e6f};
    fn_triangle *tris = malloc(n * sizeof *tris);
    fn_sphere *spheres = malloc(ns * sizeof *spheres);
    fn_ray *rays = malloc(nrays * sizeof *rays);
    for (size_t k = 0; k < 2; ++k) {
        float sc = scales[k];
        fn_rng r = fn_rng_seeded(20 + k, 1);
        for (int i = 0; i < n; ++i) {
            fn_vec3 c = random_point(&r, 10.0f * sc);
            tris[i] = (fn_triangle){fn_add(c, random_point(&r, sc)), fn_add(c, random_point(&r, sc)),
                                    fn_add(c, random_point(&r, sc))};
        }
        for (int i = 0; i < ns; ++i) {
            spheres[i] = (fn_sphere){random_point(&r, 8.0f * sc), sc * uniform(&r, 0.1f, 1.5f)};
        }
        for (int i = 0; i < nrays; ++i) {
            rays[i] = (fn_ray){random_point(&r, 12.0f * sc), random_direction(&r), 0.0f, INFINITY};
            if (i % 5 == 0) {
                rays[i].dir = fn_v3(0.0f, i % 10 == 0 ? 1.0f : -1.0f, 0.0f);
            }
        }
        fn_prims p = {tris, n, spheres, ns, NULL, 0};
        int hits = compare_rays(&p, rays, nrays, NULL, 0, k == 0 ? "tiny" : "huge");
        assert_true(hits > nrays / 10);
    }
    free(rays);
    free(spheres);
    free(tris);
}

static void test_params(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_accel *a = NULL;
    assert_int_equal(fn_accel_create(ctx, "kdtree", &a), FN_OK);
    assert_int_equal(fn_accel_set_param(a, "empty_bonus", 1.5), FN_ERROR_INPUT);
    assert_int_equal(fn_accel_set_param(a, "max_depth", 65), FN_ERROR_INPUT);
    assert_int_equal(fn_accel_set_param(a, "leaf_size", 0), FN_ERROR_INPUT);
    assert_int_equal(fn_accel_set_param(a, "lambda", 3), FN_ERROR_INPUT);
    assert_int_equal(fn_accel_set_param(a, "intersection_cost", 20), FN_OK);
    fn_accel_release(a);

    enum { n = 3000, nrays = 3000 };
    fn_triangle *tris = malloc(n * sizeof *tris);
    fn_sphere spheres[30];
    fn_rng r = fn_rng_seeded(30, 1);
    for (int i = 0; i < n; ++i) {
        fn_vec3 c = random_point(&r, 10.0f);
        tris[i] = (fn_triangle){fn_add(c, random_point(&r, 0.5f)), fn_add(c, random_point(&r, 0.5f)),
                                fn_add(c, random_point(&r, 0.5f))};
    }
    for (int i = 0; i < 30; ++i) {
        spheres[i] = (fn_sphere){random_point(&r, 8.0f), uniform(&r, 0.1f, 1.0f)};
    }
    fn_prims p = {tris, n, spheres, 30, NULL, 0};
    fn_accel_stats st;

    param shallow[] = {{"max_depth", 1}};
    a = build(ctx, "kdtree", &p, shallow, 1);
    fn_accel_get_stats(a, &st);
    assert_true(st.depth <= 1 && st.nodes <= 3);
    fn_accel_release(a);

    param one_leaf[] = {{"leaf_size", 1e6}};
    a = build(ctx, "kdtree", &p, one_leaf, 1);
    fn_accel_get_stats(a, &st);
    assert_int_equal(st.leaves, 1);
    assert_int_equal(st.nodes, 1);
    assert_int_equal(st.max_leaf_prims, n + 30);
    assert_true(fabs(st.sah_cost - (n + 30)) < 1e-6);
    fn_accel_release(a);

    a = build(ctx, "kdtree", &p, NULL, 0);
    fn_accel_get_stats(a, &st);
    assert_true(st.leaves > 100 && st.nodes == 2 * st.leaves - 1);
    /* the automatic cap: 8 + 2 log2 N with log2 N = 11 */
    assert_true(st.depth <= 30);
    assert_true(st.sah_cost > 1.0 && st.sah_cost < n);
    assert_true(st.memory_bytes >= st.nodes * 8);
    fn_accel_release(a);
    fn_context_release(ctx);

    fn_ray *rays = malloc(nrays * sizeof *rays);
    for (int i = 0; i < nrays; ++i) {
        rays[i] = (fn_ray){random_point(&r, 12.0f), random_direction(&r), 0.0f, i % 3 ? INFINITY : 4.0f};
    }
    param sets[][3] = {
        {{"max_depth", 1}, {"leaf_size", 1}, {"max_refs", 8}},
        {{"traversal_cost", 0}, {"empty_bonus", 1}, {"max_depth", 64}},
        {{"intersection_cost", 1}, {"traversal_cost", 1000}, {"empty_bonus", 0}},
        {{"leaf_size", 16}, {"max_refs", 1}, {"empty_bonus", 0.9}},
    };
    for (size_t k = 0; k < sizeof sets / sizeof sets[0]; ++k) {
        compare_rays(&p, rays, nrays, sets[k], 3, "params");
    }
    free(rays);
    free(tris);
}

static void test_sah_beats_brute(void **state)
{
    (void)state;
    enum { n = 10000, nrays = 2000 };
    fn_triangle *tris = malloc(n * sizeof *tris);
    fn_rng r = fn_rng_seeded(40, 1);
    for (int i = 0; i < n; ++i) {
        fn_vec3 c = random_point(&r, 10.0f);
        tris[i] = (fn_triangle){fn_add(c, random_point(&r, 0.3f)), fn_add(c, random_point(&r, 0.3f)),
                                fn_add(c, random_point(&r, 0.3f))};
    }
    fn_prims p = {tris, n, NULL, 0, NULL, 0};
    fn_context *ctx = fn_context_create();
    fn_accel *ref = build(ctx, "brute", &p, NULL, 0);
    fn_accel *kd = build(ctx, "kdtree", &p, NULL, 0);
    fn_trace_counts cb = {0}, ck = {0};
    for (int i = 0; i < nrays; ++i) {
        fn_ray ray = {random_point(&r, 12.0f), random_direction(&r), 0.0f, INFINITY};
        fn_hit a, b;
        bool ha = fn_accel_closest_hit_counted(ref, &ray, &a, &cb);
        bool hb = fn_accel_closest_hit_counted(kd, &ray, &b, &ck);
        assert_int_equal(ha, hb);
        assert_true(!ha || a.t == b.t);
    }
    assert_int_equal(ck.rays, nrays);
    assert_true(ck.nodes_visited > ck.rays);
    /* brute force tests all 10000 per ray; the kd-tree a few dozen */
    assert_true(ck.prims_tested * 50 < cb.prims_tested);
    fn_accel_stats st;
    fn_accel_get_stats(kd, &st);
    assert_true(st.sah_cost < 0.02 * n);
    fn_accel_release(ref);
    fn_accel_release(kd);
    fn_context_release(ctx);
    free(tris);
}

static void test_tiny_inputs(void **state)
{
    (void)state;
    /* Nothing, one triangle, one sphere, one degenerate triangle, points. */
    fn_triangle tri = {fn_v3(0, 0, 0), fn_v3(1, 0, 0), fn_v3(0, 1, 0)};
    fn_triangle line[3] = {{fn_v3(0, 0, 0), fn_v3(1, 1, 1), fn_v3(2, 2, 2)},
                           {fn_v3(1, 1, 1), fn_v3(3, 3, 3), fn_v3(2, 2, 2)},
                           {fn_v3(1, 1, 1), fn_v3(1, 1, 1), fn_v3(1, 1, 1)}};
    fn_sphere sph = {fn_v3(0, 0, 0), 1.0f};
    fn_sphere dots[2] = {{fn_v3(1, 1, 1), 0.0f}, {fn_v3(1, 1, 1), 0.0f}};
    const fn_prims cases[] = {
        {NULL, 0, NULL, 0, NULL, 0}, {&tri, 1, NULL, 0, NULL, 0}, {NULL, 0, &sph, 1, NULL, 0}, {line, 3, NULL, 0, NULL, 0},
        {&tri, 1, dots, 2, NULL, 0},
    };
    enum { nrays = 2000 };
    fn_ray *rays = malloc(nrays * sizeof *rays);
    lattice_rays(rays, nrays, 50, -2.0f, 3.0f);
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        compare_rays(&cases[k], rays, nrays, NULL, 0, "tiny input");
    }
    free(rays);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_split_planes_on_box_lattice),
        cmocka_unit_test(test_spheres_touching_split_planes),
        cmocka_unit_test(test_stacked_planes),
        cmocka_unit_test(test_quantised_scenes),
        cmocka_unit_test(test_coincident_and_straddling),
        cmocka_unit_test(test_flat_scenes),
        cmocka_unit_test(test_extreme_scales),
        cmocka_unit_test(test_params),
        cmocka_unit_test(test_sah_beats_brute),
        cmocka_unit_test(test_tiny_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
