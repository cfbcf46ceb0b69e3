/* Unit tests: ray-sphere, ray-plane, ray-triangle, the primitive list, and ray-origin offsetting. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>

#include "fn_geometry.h"
#include "fn_rng.h"
#include "fn_sampling.h"
#include "test_asserts.h"

static fn_ray make_ray(fn_vec3 o, fn_vec3 d, float tmin, float tmax) { return (fn_ray){o, d, tmin, tmax}; }

static fn_vec3 lerp3(const fn_triangle *t, float u, float v)
{
    return fn_add(fn_add(fn_scale(t->v0, 1.0f - u - v), fn_scale(t->v1, u)), fn_scale(t->v2, v));
}

/* A point with coordinates 10^U(-4, 4), as in pbrt-v4's tests. */
static fn_vec3 p_exp(fn_rng *r)
{
    float x = powf(10.0f, -4.0f + 8.0f * fn_rng_float(r));
    float y = powf(10.0f, -4.0f + 8.0f * fn_rng_float(r));
    float z = powf(10.0f, -4.0f + 8.0f * fn_rng_float(r));
    return fn_v3(x, y, z);
}

/* Reference ray-sphere roots in long double (stable quadratic); returns the count of real roots. */
static int sphere_roots_ref(const fn_sphere *s, const fn_ray *r, long double *t0, long double *t1)
{
    long double fx = (long double)r->org.x - s->centre.x, fy = (long double)r->org.y - s->centre.y,
                fz = (long double)r->org.z - s->centre.z;
    long double dx = r->dir.x, dy = r->dir.y, dz = r->dir.z;
    long double a = dx * dx + dy * dy + dz * dz, b = fx * dx + fy * dy + fz * dz;
    long double lx = fx - b / a * dx, ly = fy - b / a * dy, lz = fz - b / a * dz;
    long double rr = (long double)s->radius * s->radius;
    long double disc = a * (rr - (lx * lx + ly * ly + lz * lz));
    if (disc < 0) {
        return 0;
    }
    long double c = fx * fx + fy * fy + fz * fz - rr;
    long double q = -b - copysignl(sqrtl(disc), b);
    long double x0 = c / q, x1 = q / a;
    *t0 = fminl(x0, x1);
    *t1 = fmaxl(x0, x1);
    return 2;
}

/* ---- sphere ---- */

static void test_sphere_basic(void **state)
{
    (void)state;
    fn_sphere s = {{0, 0, 10}, 2};
    float t = -1.0f;
    /* From outside: the nearer root; a non-unit direction scales t. */
    assert_true(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 0}, {0, 0, 1}, 0.0f, INFINITY}, &t));
    assert_feq(t, 8.0f);
    assert_true(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 0}, {0, 0, 4}, 0.0f, INFINITY}, &t));
    assert_feq(t, 2.0f);
    assert_true(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 20}, {0, 0, -1}, 0.0f, INFINITY}, &t));
    assert_feq(t, 8.0f);
    /* Origin inside: the far root. */
    assert_true(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 10}, {0, 1, 0}, 0.0f, INFINITY}, &t));
    assert_feq(t, 2.0f);
    assert_true(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 9}, {0, 0, 1}, 0.0f, INFINITY}, &t));
    assert_feq(t, 3.0f);
    assert_true(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 9}, {0, 0, -1}, 0.0f, INFINITY}, &t));
    assert_feq(t, 1.0f);
    /* Tangent: the double root. */
    assert_true(fn_intersect_sphere(&s, &(fn_ray){{2, 0, 0}, {0, 0, 1}, 0.0f, INFINITY}, &t));
    assert_near(t, 10.0, 1e-5);
    /* Miss beside, just outside the tangent, and behind. */
    assert_false(fn_intersect_sphere(&s, &(fn_ray){{3, 0, 0}, {0, 0, 1}, 0.0f, INFINITY}, &t));
    assert_false(fn_intersect_sphere(&s, &(fn_ray){{2.0001f, 0, 0}, {0, 0, 1}, 0.0f, INFINITY}, &t));
    assert_false(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 0}, {0, 0, -1}, 0.0f, INFINITY}, &t));
    assert_false(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 13}, {0, 0.3f, 1}, 0.0f, INFINITY}, &t));
    /* Zero direction and NaN never hit. */
    assert_false(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 10}, {0, 0, 0}, 0.0f, INFINITY}, &t));
    assert_false(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 0}, {0, NAN, 1}, 0.0f, INFINITY}, &t));
    assert_false(fn_intersect_sphere(&s, &(fn_ray){{NAN, 0, 0}, {0, 0, 1}, 0.0f, INFINITY}, &t));
    assert_false(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 0}, {0, 0, 1}, NAN, INFINITY}, &t));
    assert_false(fn_intersect_sphere(&s, &(fn_ray){{0, 0, 0}, {0, 0, 1}, 0.0f, NAN}, &t));
}

static void test_sphere_interval(void **state)
{
    (void)state;
    fn_sphere s = {{0, 0, 10}, 2};
    fn_vec3 o = fn_v3(0, 0, 0), d = fn_v3(0, 0, 1);
    float t = -1.0f;
    assert_false(fn_intersect_sphere(&s, &(fn_ray){o, d, 0.0f, 7.5f}, &t));
    assert_false(fn_intersect_sphere(&s, &(fn_ray){o, d, 0.0f, 8.0f}, &t)); /* open interval */
    assert_true(fn_intersect_sphere(&s, &(fn_ray){o, d, 0.0f, nextafterf(8.0f, 9.0f)}, &t));
    assert_feq(t, 8.0f);
    /* tmin past the near root: the far one. */
    assert_true(fn_intersect_sphere(&s, &(fn_ray){o, d, 8.0f, INFINITY}, &t));
    assert_feq(t, 12.0f);
    assert_true(fn_intersect_sphere(&s, &(fn_ray){o, d, 9.0f, 12.5f}, &t));
    assert_feq(t, 12.0f);
    assert_false(fn_intersect_sphere(&s, &(fn_ray){o, d, 9.0f, 12.0f}, &t));
    assert_false(fn_intersect_sphere(&s, &(fn_ray){o, d, 12.0f, INFINITY}, &t));
    assert_false(fn_intersect_sphere(&s, &(fn_ray){o, d, 8.5f, 11.5f}, &t)); /* between the roots */
    /* Negative tmin admits a root behind. */
    assert_true(fn_intersect_sphere(&s, &(fn_ray){fn_v3(0, 0, 20), d, -100.0f, INFINITY}, &t));
    assert_feq(t, -12.0f);
}

static void test_sphere_grazing(void **state)
{
    (void)state;
    fn_sphere s = {{0, 0, 10}, 2};
    const float xs[] = {1.999f, 1.9999f, 1.99999f, 1.999999f};
    for (int i = 0; i < 4; ++i) {
        fn_ray r = make_ray(fn_v3(xs[i], 0.0f, 0.0f), fn_v3(0, 0, 1), 0.0f, INFINITY);
        long double t0 = 0, t1 = 0;
        assert_int_equal(sphere_roots_ref(&s, &r, &t0, &t1), 2);
        float t;
        assert_true(fn_intersect_sphere(&s, &r, &t));
        assert_near(t, (double)t0, 2.0 * FLT_EPSILON * (double)t0);
        /* The far root, through tmin just past the midpoint. */
        r.tmin = 10.0f;
        assert_true(fn_intersect_sphere(&s, &r, &t));
        assert_near(t, (double)t1, 2.0 * FLT_EPSILON * (double)t1);
    }
    /* Oblique grazing rays from a random set of origins. */
    fn_rng rng = fn_rng_seeded(31, 0);
    for (int i = 0; i < 10000; ++i) {
        fn_vec3 w = fn_sample_uniform_sphere(fn_rng_float(&rng), fn_rng_float(&rng));
        fn_vec3 o = fn_add(s.centre, fn_scale(w, 50.0f));
        /* Aim at a point at distance (1 - e) r from the centre, perpendicular to the view. */
        fn_vec3 t_, b_;
        fn_basis(fn_neg(w), &t_, &b_);
        float e = powf(10.0f, -1.0f - 5.0f * fn_rng_float(&rng));
        fn_vec3 aim = fn_add(s.centre, fn_scale(t_, (1.0f - e) * s.radius));
        fn_ray r = make_ray(o, fn_sub(aim, o), 0.0f, INFINITY);
        long double t0 = 0, t1 = 0;
        float t;
        if (sphere_roots_ref(&s, &r, &t0, &t1) == 0) {
            assert_false(fn_intersect_sphere(&s, &r, &t));
            continue;
        }
        assert_true(fn_intersect_sphere(&s, &r, &t));
        assert_near(t, (double)t0, 2.0 * FLT_EPSILON * (double)t0);
    }
}

static void test_sphere_far_away(void **state)
{
    (void)state;
    /* Radius 1 at distance 1e5: t^2 coefficients ~1e10 that a float discriminant would cancel.
     * Tolerance: 4 FLT_EPSILON relative to a long double reference on the same float inputs. */
    const double rel = 4.0 * FLT_EPSILON;
    const fn_vec3 centres[] = {{0, 0, 1e5f}, {6e4f, -8e4f, 0}, {-57735.0f, 57735.0f, -57735.0f}};
    fn_rng rng = fn_rng_seeded(32, 0);
    for (int c = 0; c < 3; ++c) {
        fn_sphere s = {centres[c], 1.0f};
        fn_vec3 view = fn_normalize(s.centre), t_, b_;
        fn_basis(view, &t_, &b_);
        for (int i = 0; i < 2000; ++i) {
            /* Aim at a point within 0.95 r of the centre in the silhouette plane. */
            float a = 2.0f * FN_PI * fn_rng_float(&rng), rad = 0.95f * sqrtf(fn_rng_float(&rng));
            fn_vec3 aim = fn_add(s.centre, fn_add(fn_scale(t_, rad * cosf(a)), fn_scale(b_, rad * sinf(a))));
            fn_vec3 o = fn_v3(0.5f * fn_rng_float(&rng), 0.5f * fn_rng_float(&rng), 0.5f * fn_rng_float(&rng));
            fn_ray r = make_ray(o, fn_normalize(fn_sub(aim, o)), 0.0f, INFINITY);
            long double t0 = 0, t1 = 0;
            assert_int_equal(sphere_roots_ref(&s, &r, &t0, &t1), 2);
            float t;
            if (!fn_intersect_sphere(&s, &r, &t)) {
                fail_msg("far sphere %d ray %d missed (reference t = %.9Lg)", c, i, t0);
            }
            assert_near(t, (double)t0, rel * (double)t0);
            r.tmin = (float)((t0 + t1) / 2);
            assert_true(fn_intersect_sphere(&s, &r, &t));
            assert_near(t, (double)t1, rel * (double)t1);
        }
    }
}

/* ---- plane ---- */

static void test_plane(void **state)
{
    (void)state;
    fn_vec3 n = fn_v3(0, 0, 1);
    float t = -1.0f;
    assert_true(fn_intersect_plane(n, 5.0f, &(fn_ray){{1, 2, 0}, {0, 0, 1}, 0.0f, INFINITY}, &t));
    assert_feq(t, 5.0f);
    assert_true(fn_intersect_plane(n, 5.0f, &(fn_ray){{1, 2, 0}, {3, -1, 2}, 0.0f, INFINITY}, &t));
    assert_feq(t, 2.5f);
    assert_true(fn_intersect_plane(n, 5.0f, &(fn_ray){{0, 0, 9}, {0, 0, -2}, 0.0f, INFINITY}, &t));
    assert_feq(t, 2.0f);
    /* Oblique plane x + y + z = 3 (n unnormalised is fine for t). */
    assert_true(fn_intersect_plane(fn_v3(1, 1, 1), 3.0f, &(fn_ray){{0, 0, 0}, {1, 1, 1}, 0.0f, INFINITY}, &t));
    assert_feq(t, 1.0f);
    /* Parallel above; lying in the plane; negative zero direction. */
    assert_false(fn_intersect_plane(n, 5.0f, &(fn_ray){{0, 0, 0}, {1, 1, 0}, 0.0f, INFINITY}, &t));
    assert_false(fn_intersect_plane(n, 5.0f, &(fn_ray){{0, 0, 5}, {1, 0, 0}, -INFINITY, INFINITY}, &t));
    assert_false(fn_intersect_plane(n, 5.0f, &(fn_ray){{0, 0, 5}, {1, 0, -0.0f}, -INFINITY, INFINITY}, &t));
    /* Behind, and cut off by tmax / tmin (open interval). */
    assert_false(fn_intersect_plane(n, 5.0f, &(fn_ray){{0, 0, 0}, {0, 0, -1}, 0.0f, INFINITY}, &t));
    assert_false(fn_intersect_plane(n, 5.0f, &(fn_ray){{0, 0, 0}, {0, 0, 1}, 0.0f, 5.0f}, &t));
    assert_false(fn_intersect_plane(n, 5.0f, &(fn_ray){{0, 0, 0}, {0, 0, 1}, 5.0f, INFINITY}, &t));
    assert_true(fn_intersect_plane(n, 5.0f, &(fn_ray){{0, 0, 0}, {0, 0, -1}, -INFINITY, 0.0f}, &t));
    assert_feq(t, -5.0f);
    /* NaN. */
    assert_false(fn_intersect_plane(n, 5.0f, &(fn_ray){{0, 0, 0}, {0, NAN, 1}, 0.0f, INFINITY}, &t));
    assert_false(fn_intersect_plane(n, 5.0f, &(fn_ray){{0, 0, NAN}, {0, 0, 1}, 0.0f, INFINITY}, &t));
}

/* ---- triangle ---- */

static const fn_triangle unit_tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

/* Ray towards p on the z = 0 plane from p - dir, so the hit is at t = 1. */
static bool tri_hit_at(const fn_triangle *tri, fn_vec3 p, fn_vec3 dir, float *t, float *u, float *v)
{
    fn_ray r = make_ray(fn_sub(p, dir), dir, 0.0f, INFINITY);
    return fn_intersect_triangle(tri, &r, t, u, v);
}

static void test_triangle_centre(void **state)
{
    (void)state;
    fn_triangle tri = {{1, 2, 3}, {4, -1, 2}, {-2, 0, 5}};
    fn_vec3 p = lerp3(&tri, 0.5f, 0.3f); /* weights 0.2 v0 + 0.5 v1 + 0.3 v2 */
    fn_vec3 o = fn_v3(10, 10, -10);
    float t, u, v;
    assert_true(fn_intersect_triangle(&tri, &(fn_ray){o, fn_sub(p, o), 0.0f, INFINITY}, &t, &u, &v));
    assert_near(t, 1.0, 1e-5);
    assert_near(u, 0.5, 1e-5);
    assert_near(v, 0.3, 1e-5);
    fn_ray r2 = make_ray(o, fn_scale(fn_sub(p, o), 4.0f), 0.0f, INFINITY);
    assert_true(fn_intersect_triangle(&tri, &r2, &t, &u, &v));
    assert_near(t, 0.25, 1e-5);
    assert_v3_near(lerp3(&tri, u, v), fn_add(o, fn_scale(r2.dir, t)), 1e-4);
    /* Centroid of the unit triangle. */
    assert_true(tri_hit_at(&unit_tri, fn_v3(1.0f / 3, 1.0f / 3, 0), fn_v3(0, 0, -1), &t, &u, &v));
    assert_feq(t, 1.0f);
    assert_near(u, 1.0 / 3, 1e-7);
    assert_near(v, 1.0 / 3, 1e-7);
    /* u belongs to v1 and v to v2. */
    assert_true(tri_hit_at(&unit_tri, fn_v3(0.25f, 0.5f, 0), fn_v3(0, 0, -1), &t, &u, &v));
    assert_feq(u, 0.25f);
    assert_feq(v, 0.5f);
}

static void test_triangle_edges_vertices(void **state)
{
    (void)state;
    /* Points on each edge and at each vertex, from an oblique and a straight direction. */
    const fn_vec3 pts[] = {{0.5f, 0, 0}, {0, 0.5f, 0}, {0.5f, 0.5f, 0}, {0.25f, 0.75f, 0},
                           {0, 0, 0},    {1, 0, 0},    {0, 1, 0}};
    const float eu[] = {0.5f, 0, 0.5f, 0.25f, 0, 1, 0}, ev[] = {0, 0.5f, 0.5f, 0.75f, 0, 0, 1};
    const fn_vec3 dirs[] = {{0, 0, -1}, {0.25f, 0.5f, -1}, {-0.5f, 0.25f, 1}};
    for (size_t i = 0; i < sizeof pts / sizeof pts[0]; ++i) {
        for (size_t j = 0; j < sizeof dirs / sizeof dirs[0]; ++j) {
            float t, u, v;
            if (!tri_hit_at(&unit_tri, pts[i], dirs[j], &t, &u, &v)) {
                fail_msg("boundary point %zu (direction %zu) missed", i, j);
            }
            assert_feq(t, 1.0f);
            assert_feq(u, eu[i]);
            assert_feq(v, ev[i]);
        }
    }
}

static void test_triangle_just_outside(void **state)
{
    (void)state;
    const float e = 1e-6f;
    const fn_vec3 pts[] = {{0.5f, -e, 0}, {-e, 0.5f, 0}, {0.5f + e, 0.5f, 0}, {0.5f, 0.5f + e, 0},
                           {-e, -e, 0},   {1 + e, 0, 0}, {0, 1 + e, 0},       {1, -e, 0}};
    const fn_vec3 dirs[] = {{0, 0, -1}, {0.25f, 0.5f, -1}, {-0.5f, 0.25f, 1}};
    for (size_t i = 0; i < sizeof pts / sizeof pts[0]; ++i) {
        for (size_t j = 0; j < sizeof dirs / sizeof dirs[0]; ++j) {
            float t, u, v;
            if (tri_hit_at(&unit_tri, pts[i], dirs[j], &t, &u, &v)) {
                fail_msg("outside point %zu (direction %zu) hit with u = %g, v = %g", i, j, (double)u,
                         (double)v);
            }
        }
    }
}

static void test_triangle_parallel_and_in_plane(void **state)
{
    (void)state;
    float t, u, v;
    /* Parallel, above the plane. */
    const fn_ray rays[] = {
        {{0.2f, 0.2f, 1}, {1, 0, 0}, -INFINITY, INFINITY},
        {{0.2f, 0.2f, 1}, {-1, 1, 0}, -INFINITY, INFINITY},
        /* In the plane, through the interior. */
        {{-1, 0.2f, 0}, {1, 0, 0}, -INFINITY, INFINITY},
        {{0.2f, 0.2f, 0}, {1, 1, 0}, -INFINITY, INFINITY},
        {{0.2f, 0.2f, 0}, {1, 1, -0.0f}, -INFINITY, INFINITY},
    };
    for (size_t i = 0; i < sizeof rays / sizeof rays[0]; ++i) {
        if (fn_intersect_triangle(&unit_tri, &rays[i], &t, &u, &v)) {
            fail_msg("parallel ray %zu hit at t = %g", i, (double)t);
        }
    }
    /* A tilted triangle in the plane x = y, ray along its plane. */
    fn_triangle tilt = {{0, 0, 0}, {1, 1, 0}, {0, 0, 1}};
    assert_false(fn_intersect_triangle(&tilt, &(fn_ray){{-1, -1, 0.25f}, {1, 1, 0}, -INFINITY, INFINITY}, &t, &u, &v));
}

static void test_triangle_back_face(void **state)
{
    (void)state;
    float t, u, v, tb, ub, vb;
    assert_true(tri_hit_at(&unit_tri, fn_v3(0.2f, 0.3f, 0), fn_v3(0, 0, -1), &t, &u, &v)); /* front */
    assert_true(tri_hit_at(&unit_tri, fn_v3(0.2f, 0.3f, 0), fn_v3(0, 0, 1), &tb, &ub, &vb)); /* back */
    assert_feq(tb, 1.0f);
    assert_feq(ub, u);
    assert_feq(vb, v);
    /* Reversed winding hits too. */
    fn_triangle rev = {unit_tri.v0, unit_tri.v2, unit_tri.v1};
    assert_true(tri_hit_at(&rev, fn_v3(0.2f, 0.3f, 0), fn_v3(0, 0, -1), &t, &u, &v));
    assert_feq(u, 0.3f);
    assert_feq(v, 0.2f);
}

/* Counts hits over random rays through a point of the (degenerate) triangle. */
static int degenerate_hits(const fn_triangle *tri, fn_vec3 through, fn_rng *rng, int n)
{
    int hits = 0;
    for (int i = 0; i < n; ++i) {
        fn_vec3 o = fn_add(through, fn_scale(fn_sample_uniform_sphere(fn_rng_float(rng), fn_rng_float(rng)), 50.0f));
        float t, u, v;
        hits += fn_intersect_triangle(tri, &(fn_ray){o, fn_sub(through, o), 0.0f, INFINITY}, &t, &u, &v);
    }
    return hits;
}

static float rand_int(fn_rng *r, int n) { return (float)((int)(fn_rng_u32(r) % (uint32_t)(2 * n + 1)) - n); }

static void test_triangle_degenerate(void **state)
{
    (void)state;
    float t, u, v;
    fn_rng rng = fn_rng_seeded(33, 0);
    /* Repeated vertex v0 = v1, v0 = v2, all three equal. */
    fn_triangle a = {{1, 1, 0}, {1, 1, 0}, {0, 2, 0}};
    fn_triangle b = {{1, 1, 0}, {0, 2, 0}, {1, 1, 0}};
    fn_triangle c = {{1, 1, 0}, {1, 1, 0}, {1, 1, 0}};
    assert_int_equal(degenerate_hits(&a, fn_v3(0.5f, 1.5f, 0), &rng, 1000), 0);
    assert_int_equal(degenerate_hits(&b, fn_v3(0.5f, 1.5f, 0), &rng, 1000), 0);
    assert_int_equal(degenerate_hits(&c, fn_v3(1, 1, 0), &rng, 1000), 0);

    /* v1 = v2 (integer vertices, exactly degenerate) hit through the segment's midpoint. */
    fn_vec3 p = fn_v3(79, -28, 53), d = fn_v3(8, -7, 8);
    fn_triangle rep = {p, fn_add(p, d), fn_add(p, d)};
    fn_vec3 o = fn_v3(0x1.e1p+6f, -0x1.6428f4p+8f, -0x1.c887aep+8f);
    fn_vec3 mid = fn_add(p, fn_scale(d, 0.5f));
    bool rep_hit = fn_intersect_triangle(&rep, &(fn_ray){o, fn_sub(mid, o), 0.0f, INFINITY}, &t, &u, &v);
    /* Exactly collinear integer vertices v0, v0 + d, v0 + 5d. */
    p = fn_v3(-36, 61, -36);
    d = fn_v3(-4, 9, 6);
    fn_triangle col = {p, fn_add(p, d), fn_add(p, fn_scale(d, 5.0f))};
    o = fn_v3(-0x1.1c87aep+8f, 0x1.16c7aep+7f, -0x1.60deb8p+9f);
    mid = fn_add(p, fn_scale(d, 0.5f));
    bool col_hit = fn_intersect_triangle(&col, &(fn_ray){o, fn_sub(mid, o), 0.0f, INFINITY}, &t, &u, &v);
    /* Many random exactly collinear or repeated-vertex triangles. */
    int hits = 0, n = 20000;
    for (int i = 0; i < n; ++i) {
        p = fn_v3(rand_int(&rng, 100), rand_int(&rng, 100), rand_int(&rng, 100));
        d = fn_v3(rand_int(&rng, 10), rand_int(&rng, 10), rand_int(&rng, 10));
        float k = i % 2 ? rand_int(&rng, 5) : 1.0f;
        fn_triangle tri = {p, fn_add(p, d), fn_add(p, fn_scale(d, k))};
        mid = fn_add(p, fn_scale(d, 0.5f));
        o = fn_v3(rand_int(&rng, 1000) * 0.37f, rand_int(&rng, 1000) * 0.53f, rand_int(&rng, 1000) * 0.71f);
        hits += fn_intersect_triangle(&tri, &(fn_ray){o, fn_sub(mid, o), 0.0f, INFINITY}, &t, &u, &v);
    }
    if (rep_hit || col_hit || hits) {
        fail_msg("degenerate triangles hit: v1 == v2 case %d, collinear case %d, random %d of %d", rep_hit, col_hit,
                 hits, n);
    }
}

static void test_triangle_nan(void **state)
{
    (void)state;
    const fn_ray good = {{0.25f, 0.25f, 1}, {0, 0, -1}, 0.0f, INFINITY};
    float t, u, v;
    assert_true(fn_intersect_triangle(&unit_tri, &good, &t, &u, &v));
    for (int i = 0; i < 8; ++i) {
        fn_ray r = good;
        switch (i) {
        case 0: r.org.x = NAN; break;
        case 1: r.org.y = NAN; break;
        case 2: r.org.z = NAN; break;
        case 3: r.dir.x = NAN; break;
        case 4: r.dir.y = NAN; break;
        case 5: r.dir.z = NAN; break;
        case 6: r.tmin = NAN; break;
        default: r.tmax = NAN; break;
        }
        if (fn_intersect_triangle(&unit_tri, &r, &t, &u, &v)) {
            fail_msg("NaN in ray field %d reported a hit (t = %g)", i, (double)t);
        }
    }
    /* NaN in a vertex. */
    fn_triangle bad = {{0, 0, 0}, {1, NAN, 0}, {0, 1, 0}};
    assert_false(fn_intersect_triangle(&bad, &good, &t, &u, &v));
}

static void test_triangle_interval(void **state)
{
    (void)state;
    fn_vec3 o = fn_v3(0.25f, 0.25f, 1), d = fn_v3(0, 0, -1); /* hit at t = 1 */
    float t, u, v;
    assert_true(fn_intersect_triangle(&unit_tri, &(fn_ray){o, d, 0.0f, INFINITY}, &t, &u, &v));
    assert_false(fn_intersect_triangle(&unit_tri, &(fn_ray){o, d, 0.0f, 1.0f}, &t, &u, &v));
    assert_true(fn_intersect_triangle(&unit_tri, &(fn_ray){o, d, 0.0f, nextafterf(1.0f, 2.0f)}, &t, &u, &v));
    assert_false(fn_intersect_triangle(&unit_tri, &(fn_ray){o, d, 0.0f, 0.5f}, &t, &u, &v));
    assert_false(fn_intersect_triangle(&unit_tri, &(fn_ray){o, d, 1.0f, INFINITY}, &t, &u, &v));
    assert_false(fn_intersect_triangle(&unit_tri, &(fn_ray){o, d, 1.5f, INFINITY}, &t, &u, &v));
    assert_true(fn_intersect_triangle(&unit_tri, &(fn_ray){o, d, 0.5f, 1.5f}, &t, &u, &v));
    /* Behind the origin. */
    assert_false(fn_intersect_triangle(&unit_tri, &(fn_ray){o, fn_neg(d), 0.0f, INFINITY}, &t, &u, &v));
}

static void test_triangle_helpers(void **state)
{
    (void)state;
    assert_v3_near(fn_triangle_normal(&unit_tri), fn_v3(0, 0, 1), 0.0);
    fn_triangle rev = {unit_tri.v0, unit_tri.v2, unit_tri.v1};
    assert_v3_near(fn_triangle_normal(&rev), fn_v3(0, 0, -1), 0.0);
    fn_triangle big = {{0, 0, 0}, {0, 4, 0}, {0, 0, 3}};
    assert_v3_near(fn_triangle_normal(&big), fn_v3(1, 0, 0), 1e-7);
    assert_near(fn_triangle_area(&big), 6.0, 1e-6);
    fn_bbox bb = fn_triangle_bounds(&(fn_triangle){{1, -2, 3}, {-4, 5, 0}, {2, 2, 7}});
    assert_v3_near(bb.lo, fn_v3(-4, -2, 0), 0.0);
    assert_v3_near(bb.hi, fn_v3(2, 5, 7), 0.0);
    fn_bbox sb = fn_sphere_bounds(&(fn_sphere){{1, 2, 3}, 0.5f});
    assert_v3_near(sb.lo, fn_v3(0.5f, 1.5f, 2.5f), 0.0);
    assert_v3_near(sb.hi, fn_v3(1.5f, 2.5f, 3.5f), 0.0);
}

/* ---- the primitive list ---- */

static void test_prims_dispatch(void **state)
{
    (void)state;
    const fn_triangle tris[2] = {
        {{-1, -1, 5}, {3, -1, 5}, {-1, 3, 5}},  /* 0: hit at t = 5 */
        {{10, 10, 3}, {11, 10, 3}, {10, 11, 3}}, /* 1: beside the ray */
    };
    const fn_sphere sph[2] = {
        {{0, 0, 8}, 1.0f},   /* 2: hit at t = 7 */
        {{0, 0, 2}, 0.5f},   /* 3: hit at t = 1.5 */
    };
    fn_prims p = {tris, 2, sph, 2, NULL, 0};
    assert_int_equal(fn_prims_count(&p), 4);
    fn_ray r = make_ray(fn_v3(0, 0, 0), fn_v3(0, 0, 1), 0.0f, INFINITY);
    fn_hit h;
    assert_true(fn_prims_intersect(&p, 0, &r, &h));
    assert_int_equal(h.prim, 0);
    assert_feq(h.t, 5.0f);
    assert_feq(h.u, 0.25f);
    assert_feq(h.v, 0.25f);
    assert_false(fn_prims_intersect(&p, 1, &r, &h));
    assert_true(fn_prims_intersect(&p, 2, &r, &h));
    assert_int_equal(h.prim, 2);
    assert_feq(h.t, 7.0f);
    assert_true(fn_prims_intersect(&p, 3, &r, &h));
    assert_int_equal(h.prim, 3);
    assert_feq(h.t, 1.5f);

    /* Closest-hit loop, shrinking tmax. */
    fn_hit best = {INFINITY, 0, 0, FN_NO_PRIM};
    for (uint32_t i = 0; i < fn_prims_count(&p); ++i) {
        if (fn_prims_intersect(&p, i, &r, &best)) {
            r.tmax = best.t;
        }
    }
    assert_int_equal(best.prim, 3);
    assert_feq(best.t, 1.5f);
    /* tmax before every primitive. */
    r.tmax = 1.0f;
    for (uint32_t i = 0; i < 4; ++i) {
        assert_false(fn_prims_intersect(&p, i, &r, &h));
    }
    /* Bounds follow the same numbering. */
    fn_bbox b1 = fn_prims_bounds_of(&p, 1), b3 = fn_prims_bounds_of(&p, 3);
    assert_v3_near(b1.lo, fn_v3(10, 10, 3), 0.0);
    assert_v3_near(b1.hi, fn_v3(11, 11, 3), 0.0);
    assert_v3_near(b3.lo, fn_v3(-0.5f, -0.5f, 1.5f), 0.0);
    assert_v3_near(b3.hi, fn_v3(0.5f, 0.5f, 2.5f), 0.0);
    /* Spheres only. */
    fn_prims s_only = {NULL, 0, sph, 2, NULL, 0};
    r.tmax = INFINITY;
    assert_true(fn_prims_intersect(&s_only, 0, &r, &h));
    assert_feq(h.t, 7.0f);
    assert_int_equal(h.prim, 0);
}

static void test_surface_point_and_offset(void **state)
{
    (void)state;
    fn_triangle tri = {{0, 0, 3}, {1, 0, 3}, {0, 1, 3}};
    fn_sphere sph = {{0, 0, 10}, 2};
    fn_prims p = {&tri, 1, &sph, 1, NULL, 0};
    fn_ray r = make_ray(fn_v3(0.25f, 0.5f, 4), fn_v3(0, 0, -1), 0.0f, INFINITY);
    fn_hit h;
    assert_true(fn_prims_intersect(&p, 0, &r, &h));
    fn_surface_point sp = fn_prims_surface_point(&p, &r, &h);
    assert_v3_near(sp.p, fn_v3(0.25f, 0.5f, 3), 0.0);
    assert_v3_near(sp.n, fn_v3(0, 0, 1), 0.0);
    assert_true(sp.p_error.x >= 0 && sp.p_error.y >= 0 && sp.p_error.z > 0);
    assert_true(sp.p_error.x < 1e-5f && sp.p_error.y < 1e-5f && sp.p_error.z < 1e-5f);
    /* Offset only along the normal, to the side of the new direction. */
    fn_vec3 up = fn_offset_origin(&sp, fn_v3(0.3f, 0.1f, 1));
    fn_vec3 down = fn_offset_origin(&sp, fn_v3(0.3f, 0.1f, -1));
    assert_feq(up.x, 0.25f);
    assert_feq(up.y, 0.5f);
    assert_true(up.z > 3.0f && up.z < 3.00001f);
    assert_feq(down.x, 0.25f);
    assert_feq(down.y, 0.5f);
    assert_true(down.z < 3.0f && down.z > 2.99999f);
    /* Exact zero error (vertices on z = 0): the point itself is a valid origin. */
    fn_triangle flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    fn_prims pf = {&flat, 1, NULL, 0, NULL, 0};
    r = make_ray(fn_v3(0.25f, 0.5f, 1), fn_v3(0, 0, -1), 0.0f, INFINITY);
    assert_true(fn_prims_intersect(&pf, 0, &r, &h));
    sp = fn_prims_surface_point(&pf, &r, &h);
    fn_ray again = make_ray(fn_offset_origin(&sp, fn_v3(0.1f, 0.2f, 1)), fn_v3(0.1f, 0.2f, 1), 0.0f, INFINITY);
    assert_false(fn_prims_intersect(&pf, 0, &again, &h));

    /* Sphere: the point on the surface, the outward normal. */
    r = make_ray(fn_v3(1, 0.5f, 0), fn_v3(0, 0, 1), 0.0f, INFINITY);
    assert_true(fn_prims_intersect(&p, 1, &r, &h));
    sp = fn_prims_surface_point(&p, &r, &h);
    assert_near(fn_length(fn_sub(sp.p, sph.centre)), 2.0, 4e-6);
    assert_v3_near(sp.n, fn_scale(fn_sub(sp.p, sph.centre), 0.5f), 4e-6);
    assert_true(sp.n.z < 0.0f);
    fn_vec3 inside = fn_offset_origin(&sp, fn_neg(sp.n)), outside = fn_offset_origin(&sp, sp.n);
    assert_true(fn_length(fn_sub(outside, sph.centre)) > 2.0f);
    assert_true(fn_length(fn_sub(inside, sph.centre)) < 2.0f);
}

/* pbrt-v4's Triangle.Reintersect: rays leaving a hit point, offset by its error bound, in any
 * direction, never hit the triangle again. */
static void test_triangle_reintersect(void **state)
{
    (void)state;
    int tested = 0, bad_tris = 0, first_bad = -1;
    long fails = 0;
    for (int i = 0; i < 1000; ++i) {
        fn_rng r = fn_rng_seeded(2024, (uint64_t)i);
        fn_triangle tri = {p_exp(&r), p_exp(&r), p_exp(&r)};
        float b1, b2;
        fn_sample_uniform_triangle(fn_rng_float(&r), fn_rng_float(&r), &b1, &b2);
        fn_vec3 target = lerp3(&tri, b1, b2);
        fn_vec3 o = p_exp(&r);
        fn_ray ray = make_ray(o, fn_sub(target, o), 0.0f, INFINITY);
        fn_prims p = {&tri, 1, NULL, 0, NULL, 0};
        fn_hit h;
        if (!fn_prims_intersect(&p, 0, &ray, &h)) {
            continue;
        }
        ++tested;
        fn_surface_point sp = fn_prims_surface_point(&p, &ray, &h);
        int f = 0;
        for (int j = 0; j < 1000; ++j) {
            fn_vec3 w = fn_sample_uniform_sphere(fn_rng_float(&r), fn_rng_float(&r));
            fn_ray out = make_ray(fn_offset_origin(&sp, w), w, 0.0f, INFINITY);
            fn_hit h2;
            f += fn_prims_intersect(&p, 0, &out, &h2);
        }
        if (f) {
            fails += f;
            if (first_bad < 0) {
                first_bad = i;
            }
            ++bad_tris;
        }
    }
    assert_true(tested > 900);
    if (bad_tris) {
        fail_msg("%d of %d triangles re-hit by offset rays (%ld rays; first: triangle %d)", bad_tris, tested,
                 fails, first_bad);
    }
}

/* The same for spheres: outgoing rays miss; rays into the sphere hit its far side, not the start. */
static void test_sphere_reintersect(void **state)
{
    (void)state;
    int tested = 0;
    long out_fail = 0, in_fail = 0, in_checked = 0;
    for (int i = 0; i < 1000; ++i) {
        fn_rng r = fn_rng_seeded(2025, (uint64_t)i);
        fn_sphere s = {p_exp(&r), powf(10.0f, -4.0f + 8.0f * fn_rng_float(&r))};
        fn_vec3 on = fn_add(s.centre, fn_scale(fn_sample_uniform_sphere(fn_rng_float(&r), fn_rng_float(&r)), s.radius));
        fn_vec3 o = p_exp(&r);
        fn_ray ray = make_ray(o, fn_sub(on, o), 0.0f, INFINITY);
        fn_prims p = {NULL, 0, &s, 1, NULL, 0};
        fn_hit h;
        if (!fn_prims_intersect(&p, 0, &ray, &h)) {
            continue;
        }
        ++tested;
        fn_surface_point sp = fn_prims_surface_point(&p, &ray, &h);
        float offset = fn_dot(fn_vabs(sp.n), sp.p_error);
        for (int j = 0; j < 1000; ++j) {
            fn_vec3 w = fn_sample_uniform_sphere(fn_rng_float(&r), fn_rng_float(&r));
            fn_ray out = make_ray(fn_offset_origin(&sp, w), w, 0.0f, INFINITY);
            fn_hit h2;
            bool hit = fn_prims_intersect(&p, 0, &out, &h2);
            double c = fn_dot(w, sp.n);
            if (c > 0.0) {
                out_fail += hit;
                continue;
            }
            /* Inward: only where float resolves the sphere (offset below 1% of the chord). */
            double chord = -2.0 * c * s.radius;
            if (offset > 0.01 * chord) {
                continue;
            }
            ++in_checked;
            in_fail += !hit || h2.t < 0.5 * chord;
        }
    }
    assert_true(tested > 900);
    assert_true(in_checked > 100000);
    if (out_fail || in_fail) {
        fail_msg("sphere re-intersection: %ld outgoing rays hit, %ld of %ld inward rays wrong", out_fail, in_fail,
                 in_checked);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_basic),
        cmocka_unit_test(test_sphere_interval),
        cmocka_unit_test(test_sphere_grazing),
        cmocka_unit_test(test_sphere_far_away),
        cmocka_unit_test(test_plane),
        cmocka_unit_test(test_triangle_centre),
        cmocka_unit_test(test_triangle_edges_vertices),
        cmocka_unit_test(test_triangle_just_outside),
        cmocka_unit_test(test_triangle_parallel_and_in_plane),
        cmocka_unit_test(test_triangle_back_face),
        cmocka_unit_test(test_triangle_degenerate),
        cmocka_unit_test(test_triangle_nan),
        cmocka_unit_test(test_triangle_interval),
        cmocka_unit_test(test_triangle_helpers),
        cmocka_unit_test(test_prims_dispatch),
        cmocka_unit_test(test_surface_point_and_offset),
        cmocka_unit_test(test_triangle_reintersect),
        cmocka_unit_test(test_sphere_reintersect),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
