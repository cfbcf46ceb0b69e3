/* Unit tests: vectors, bases, boxes and the slab test, random numbers, sampling warps. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <stdlib.h>

#include "fn_ray.h"
#include "fn_rng.h"
#include "fn_sampling.h"
#include "fn_vec.h"
#include "geometry/float_error.h"
#include "test_asserts.h"

#define assert_v3_eq(a, b)                                                                         \
    do {                                                                                           \
        fn_vec3 va_ = (a), vb_ = (b);                                                              \
        assert_feq(va_.x, vb_.x);                                                                  \
        assert_feq(va_.y, vb_.y);                                                                  \
        assert_feq(va_.z, vb_.z);                                                                  \
    } while (0)

static fn_ray make_ray(fn_vec3 o, fn_vec3 d, float tmin, float tmax) { return (fn_ray){o, d, tmin, tmax}; }

static fn_bbox box(float x0, float y0, float z0, float x1, float y1, float z1)
{
    return (fn_bbox){fn_v3(x0, y0, z0), fn_v3(x1, y1, z1)};
}

/* Slab test with the ray's own inverse; returns the hit and fills t0, t1 (NaN when missed). */
static bool slab(fn_bbox b, fn_ray r, float *t0, float *t1)
{
    fn_ray_inv inv = fn_ray_inverse(&r);
    *t0 = *t1 = NAN;
    return fn_bbox_intersect(b, &r, &inv, t0, t1);
}

#define TEST_PI 3.14159265358979323846

/* The exit is widened to t (1 + 2 gamma(3)), to one rounding either way. */
static void assert_exit(float t1, float exact)
{
    const float widen = 1.0f + 2.0f * fn_gamma(3);
    float w = exact * widen;
    if (!(t1 >= nextafterf(w, 0.0f) && t1 <= nextafterf(w, INFINITY))) {
        fail_msg("exit %.9g outside [%.9g, %.9g]", (double)t1, (double)exact, (double)(exact * widen));
    }
}

/* ---- vectors ---- */

static void test_vec_ops(void **state)
{
    (void)state;
    fn_vec3 a = fn_v3(1.0f, -2.0f, 3.0f), b = fn_v3(4.0f, 5.0f, -6.0f);
    assert_v3_eq(fn_add(a, b), fn_v3(5.0f, 3.0f, -3.0f));
    assert_v3_eq(fn_sub(a, b), fn_v3(-3.0f, -7.0f, 9.0f));
    assert_v3_eq(fn_mul(a, b), fn_v3(4.0f, -10.0f, -18.0f));
    assert_v3_eq(fn_scale(a, -0.5f), fn_v3(-0.5f, 1.0f, -1.5f));
    assert_v3_eq(fn_neg(a), fn_v3(-1.0f, 2.0f, -3.0f));
    assert_feq(fn_dot(a, b), -24.0f);
    assert_feq(fn_length(fn_v3(2.0f, 3.0f, 6.0f)), 7.0f);
    assert_near(fn_length(fn_normalize(fn_v3(3.0f, -4.0f, 12.0f))), 1.0, 1e-7);
    assert_v3_near(fn_normalize(fn_v3(0.0f, 0.0f, -5.0f)), fn_v3(0.0f, 0.0f, -1.0f), 0.0);
    assert_v3_eq(fn_vmin(a, b), fn_v3(1.0f, -2.0f, -6.0f));
    assert_v3_eq(fn_vmax(a, b), fn_v3(4.0f, 5.0f, 3.0f));
    assert_v3_eq(fn_vabs(fn_v3(-1.5f, 0.0f, 2.0f)), fn_v3(1.5f, 0.0f, 2.0f));
    assert_false(signbit(fn_vabs(fn_v3(-0.0f, 0.0f, 0.0f)).x));
    assert_feq(fn_vget(a, 0), 1.0f);
    assert_feq(fn_vget(a, 1), -2.0f);
    assert_feq(fn_vget(a, 2), 3.0f);
    assert_feq(fn_max_component(fn_v3(-7.0f, 2.0f, 1.0f)), 2.0f);
    assert_feq(fn_max_component(fn_v3(-7.0f, -2.0f, -1.0f)), -1.0f);
    assert_true(fn_vec3_is_finite(a));
    assert_false(fn_vec3_is_finite(fn_v3(NAN, 0.0f, 0.0f)));
    assert_false(fn_vec3_is_finite(fn_v3(0.0f, INFINITY, 0.0f)));
    assert_false(fn_vec3_is_finite(fn_v3(0.0f, 0.0f, -INFINITY)));
}

static void test_rgb_ops(void **state)
{
    (void)state;
    fn_rgb a = fn_rgb3(0.5f, 1.0f, 2.0f), b = fn_rgb3(2.0f, 3.0f, 0.25f);
    fn_rgb s = fn_rgb_add(a, b), m = fn_rgb_mul(a, b), k = fn_rgb_scale(a, 4.0f);
    assert_feq(s.r, 2.5f);
    assert_feq(s.g, 4.0f);
    assert_feq(s.b, 2.25f);
    assert_feq(m.r, 1.0f);
    assert_feq(m.g, 3.0f);
    assert_feq(m.b, 0.5f);
    assert_feq(k.b, 8.0f);
    assert_feq(fn_rgb_max(a), 2.0f);
    assert_true(fn_rgb_is_black(fn_rgb3(0.0f, -0.0f, 0.0f)));
    assert_false(fn_rgb_is_black(fn_rgb3(0.0f, 0.0f, 1e-30f)));
    assert_near(fn_rgb_luminance(fn_rgb3(1.0f, 1.0f, 1.0f)), 1.0, 1e-6);
    assert_near(fn_rgb_luminance(fn_rgb3(0.0f, 1.0f, 0.0f)), 0.7152, 1e-7);
}

static void test_cross_handedness(void **state)
{
    (void)state;
    fn_vec3 x = fn_v3(1, 0, 0), y = fn_v3(0, 1, 0), z = fn_v3(0, 0, 1);
    assert_v3_eq(fn_cross(x, y), z);
    assert_v3_eq(fn_cross(y, z), x);
    assert_v3_eq(fn_cross(z, x), y);
    assert_v3_eq(fn_cross(y, x), fn_neg(z));
    assert_v3_eq(fn_cross(fn_v3(1, 2, 3), fn_v3(4, 5, 6)), fn_v3(-3, 6, -3));
    fn_vec3 a = fn_v3(0.3f, -1.7f, 2.2f), b = fn_v3(-4.1f, 0.6f, 1.3f), c = fn_cross(a, b);
    assert_near(fn_dot(c, a), 0.0, 1e-5);
    assert_near(fn_dot(c, b), 0.0, 1e-5);
    assert_v3_eq(fn_cross(b, a), fn_neg(c));
}

/* Checks that (t, b, n) is a right-handed orthonormal frame. */
static void check_basis(fn_vec3 n)
{
    fn_vec3 t, b;
    fn_basis(n, &t, &b);
    if (!(fn_vec3_is_finite(t) && fn_vec3_is_finite(b))) {
        fail_msg("basis of (%.9g %.9g %.9g) is not finite", (double)n.x, (double)n.y, (double)n.z);
    }
    const double tol = 4e-6;
    assert_near(fn_length(t), 1.0, tol);
    assert_near(fn_length(b), 1.0, tol);
    assert_near(fn_dot(t, b), 0.0, tol);
    assert_near(fn_dot(t, n), 0.0, tol);
    assert_near(fn_dot(b, n), 0.0, tol);
    assert_v3_near(fn_cross(t, b), n, tol);
}

static void test_basis_special_normals(void **state)
{
    (void)state;
    const fn_vec3 ns[] = {
        {0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0},
        {1, 0, -0.0f}, {0, -1, -0.0f}, {0.6f, 0.8f, 0}, {0.6f, 0.8f, -0.0f},
    };
    for (size_t i = 0; i < sizeof ns / sizeof ns[0]; ++i) {
        check_basis(ns[i]);
    }
    /* n = (0,0,-1) exactly: t and b must be finite and exact. */
    fn_vec3 t, b;
    fn_basis(fn_v3(0, 0, -1), &t, &b);
    assert_v3_near(t, fn_v3(1, 0, 0), 0.0);
    assert_v3_near(b, fn_v3(0, -1, 0), 0.0);
    /* Just off -z, where 1 / (1 + n.z) would blow up. */
    for (int e = 1; e <= 30; ++e) {
        float s = powf(10.0f, -(float)e);
        check_basis(fn_normalize(fn_v3(s, 0, -1)));
        check_basis(fn_normalize(fn_v3(-s, s, -1)));
        check_basis(fn_normalize(fn_v3(0, -s, -1)));
        check_basis(fn_normalize(fn_v3(s, s, 1)));
    }
    check_basis(fn_v3(FLT_MIN, 0, -1));
    check_basis(fn_v3(0, -FLT_TRUE_MIN, -1));
}

static void test_basis_random_normals(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(1234, 0);
    for (int i = 0; i < 20000; ++i) {
        fn_vec3 n = fn_sample_uniform_sphere(fn_rng_float(&r), fn_rng_float(&r));
        check_basis(fn_normalize(n));
    }
    /* Concentrated around -z: n = normalize(s x, s y, -1), s = 10^U(-8, 0). */
    for (int i = 0; i < 20000; ++i) {
        float s = powf(10.0f, -8.0f * fn_rng_float(&r));
        float x = 2.0f * fn_rng_float(&r) - 1.0f, y = 2.0f * fn_rng_float(&r) - 1.0f;
        check_basis(fn_normalize(fn_v3(s * x, s * y, -1.0f)));
    }
}

/* ---- boxes ---- */

static void test_bbox_empty_union(void **state)
{
    (void)state;
    fn_bbox e = fn_bbox_empty();
    assert_true(fn_bbox_is_empty(e));
    assert_feq(fn_bbox_area(e), 0.0f);
    fn_bbox a = box(-1, 0, 2, 3, 1, 5);
    assert_false(fn_bbox_is_empty(a));
    fn_bbox u = fn_bbox_union(e, a);
    assert_v3_eq(u.lo, a.lo);
    assert_v3_eq(u.hi, a.hi);
    u = fn_bbox_union(a, e);
    assert_v3_eq(u.lo, a.lo);
    assert_v3_eq(u.hi, a.hi);
    assert_true(fn_bbox_is_empty(fn_bbox_union(e, e)));

    fn_bbox b = box(2, -3, 4, 6, 0.5f, 4.5f);
    u = fn_bbox_union(a, b);
    assert_v3_eq(u.lo, fn_v3(-1, -3, 2));
    assert_v3_eq(u.hi, fn_v3(6, 1, 5));

    /* One point: a non-empty box of zero area. */
    fn_bbox p = fn_bbox_add_point(e, fn_v3(1, 2, 3));
    assert_false(fn_bbox_is_empty(p));
    assert_v3_eq(p.lo, fn_v3(1, 2, 3));
    assert_v3_eq(p.hi, fn_v3(1, 2, 3));
    assert_feq(fn_bbox_area(p), 0.0f);
    p = fn_bbox_add_point(p, fn_v3(-1, 5, 3));
    assert_v3_eq(p.lo, fn_v3(-1, 2, 3));
    assert_v3_eq(p.hi, fn_v3(1, 5, 3));

    /* Inverted on one axis only, or NaN: empty. */
    assert_true(fn_bbox_is_empty(box(0, 0, 1, 1, 1, 0)));
    assert_true(fn_bbox_is_empty(box(0, NAN, 0, 1, 1, 1)));
    assert_feq(fn_bbox_area(box(0, 0, 1, 1, 1, 0)), 0.0f);
}

static void test_bbox_area_centre_axis(void **state)
{
    (void)state;
    fn_bbox a = box(0, 0, 0, 1, 2, 3);
    assert_feq(fn_bbox_area(a), 22.0f);
    assert_feq(fn_bbox_area(box(-1, -1, -1, 1, 1, 1)), 24.0f);
    assert_feq(fn_bbox_area(box(0, 0, 0, 4, 5, 0)), 40.0f); /* flat */
    assert_v3_eq(fn_bbox_centre(box(-2, 0, 1, 4, 2, 1)), fn_v3(1, 1, 1));
    assert_int_equal(fn_bbox_longest_axis(box(0, 0, 0, 5, 2, 3)), 0);
    assert_int_equal(fn_bbox_longest_axis(box(0, 0, 0, 1, 7, 3)), 1);
    assert_int_equal(fn_bbox_longest_axis(box(0, 0, 0, 1, 2, 3)), 2);
    assert_int_equal(fn_bbox_longest_axis(box(-10, 0, 0, -9, 0, 0.5f)), 0);
    assert_int_equal(fn_bbox_longest_axis(box(0, -8, -1, 1, -1, 1)), 1);
}

/* ---- slab test ---- */

static void test_slab_origin_inside(void **state)
{
    (void)state;
    fn_bbox b = box(-1, -1, -1, 1, 1, 1);
    float t0, t1;
    assert_true(slab(b, make_ray(fn_v3(0, 0, 0), fn_v3(0.3f, 0.5f, 0.8f), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 0.0f);
    assert_exit(t1, 1.0f / 0.8f);
    assert_true(slab(b, make_ray(fn_v3(0.5f, -0.5f, 0.25f), fn_v3(-2, 1, 4), 0.125f, INFINITY), &t0, &t1));
    assert_feq(t0, 0.125f);
    assert_exit(t1, 0.1875f);
    /* Inside with tmax before the exit: the interval is [tmin, tmax]. */
    assert_true(slab(b, make_ray(fn_v3(0, 0, 0), fn_v3(1, 0, 0), 0.25f, 0.5f), &t0, &t1));
    assert_feq(t0, 0.25f);
    assert_feq(t1, 0.5f);
}

static void test_slab_box_behind(void **state)
{
    (void)state;
    fn_bbox b = box(2, -1, -1, 3, 1, 1);
    float t0, t1;
    assert_false(slab(b, make_ray(fn_v3(0, 0, 0), fn_v3(-1, 0, 0), 0.0f, INFINITY), &t0, &t1));
    assert_false(slab(b, make_ray(fn_v3(5, 0, 0), fn_v3(1, 0.1f, 0.1f), 0.0f, INFINITY), &t0, &t1));
    /* Origin just past the exit face. */
    assert_false(slab(b, make_ray(fn_v3(3.001f, 0, 0), fn_v3(1, 0, 0), 0.0f, INFINITY), &t0, &t1));
    /* With a negative tmin the box behind is inside the interval. */
    assert_true(slab(b, make_ray(fn_v3(5, 0, 0), fn_v3(1, 0, 0), -10.0f, INFINITY), &t0, &t1));
    assert_feq(t0, -3.0f);
}

static void test_slab_box_ahead(void **state)
{
    (void)state;
    float t0, t1;
    /* dir (2, 1, 0.5): slabs x [2, 3], y [1, 4], z [0, 20] -> [2, 3]. */
    fn_bbox b = box(4, 1, 0, 6, 4, 10);
    assert_true(slab(b, make_ray(fn_v3(0, 0, 0), fn_v3(2, 1, 0.5f), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 2.0f);
    assert_exit(t1, 3.0f);
    /* Mirrored: negative direction components. */
    fn_bbox m = box(-6, -4, -10, -4, -1, 0);
    assert_true(slab(m, make_ray(fn_v3(0, 0, 0), fn_v3(-2, -1, -0.5f), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 2.0f);
    assert_exit(t1, 3.0f);
    /* Entry set by y, exit by z. */
    fn_bbox c = box(-10, 3, -10, 10, 10, 5);
    assert_true(slab(c, make_ray(fn_v3(0, 0, 0), fn_v3(1, 1, 1), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 3.0f);
    assert_exit(t1, 5.0f);
    /* Passes beside the box: the slab intervals do not overlap. */
    assert_false(slab(c, make_ray(fn_v3(0, 0, 0), fn_v3(1, 0.2f, 1), 0.0f, INFINITY), &t0, &t1));
    /* NULL outputs are allowed. */
    fn_ray r = make_ray(fn_v3(0, 0, 0), fn_v3(2, 1, 0.5f), 0.0f, INFINITY);
    fn_ray_inv inv = fn_ray_inverse(&r);
    assert_true(fn_bbox_intersect(b, &r, &inv, NULL, NULL));
    assert_true(fn_bbox_intersect(b, &r, &inv, &t0, NULL));
    assert_feq(t0, 2.0f);
}

static void test_slab_parallel(void **state)
{
    (void)state;
    fn_bbox b = box(0, 0, 0, 1, 1, 1);
    float t0, t1;
    /* Along x, inside the y and z slabs. */
    assert_true(slab(b, make_ray(fn_v3(-2, 0.5f, 0.5f), fn_v3(1, 0, 0), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 2.0f);
    assert_exit(t1, 3.0f);
    /* Outside the y slab, above and below; outside z. */
    assert_false(slab(b, make_ray(fn_v3(-2, 1.5f, 0.5f), fn_v3(1, 0, 0), 0.0f, INFINITY), &t0, &t1));
    assert_false(slab(b, make_ray(fn_v3(-2, -0.5f, 0.5f), fn_v3(1, 0, 0), 0.0f, INFINITY), &t0, &t1));
    assert_false(slab(b, make_ray(fn_v3(-2, 0.5f, 1.0001f), fn_v3(1, 0, 0), 0.0f, INFINITY), &t0, &t1));
    /* Two zero components; just outside by one ulp misses. */
    assert_true(slab(b, make_ray(fn_v3(0.25f, 0.75f, 9), fn_v3(0, 0, -4), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 2.0f);
    assert_exit(t1, 2.25f);
    assert_false(slab(b, make_ray(fn_v3(nextafterf(1, 2), 0.75f, 9), fn_v3(0, 0, -4), 0.0f, INFINITY),
                      &t0, &t1));
    assert_false(slab(b, make_ray(fn_v3(0.25f, nextafterf(0, -1), 9), fn_v3(0, 0, -4), 0.0f, INFINITY),
                      &t0, &t1));
    /* A zero direction: the point is inside (the whole [tmin, tmax]) or not. */
    assert_true(slab(b, make_ray(fn_v3(0.5f, 0.5f, 0.5f), fn_v3(0, 0, 0), 0.0f, 7.0f), &t0, &t1));
    assert_feq(t0, 0.0f);
    assert_feq(t1, 7.0f);
    assert_false(slab(b, make_ray(fn_v3(0.5f, 2, 0.5f), fn_v3(0, 0, 0), 0.0f, 7.0f), &t0, &t1));
}

static void test_slab_parallel_on_plane(void **state)
{
    (void)state;
    fn_bbox b = box(0, 0, 0, 1, 1, 1);
    float t0, t1;
    /* Origin exactly on the y = lo and y = hi planes, dir.y = 0: (lo - o) / 0 would be 0 x inf. */
    const float ys[] = {0.0f, 1.0f};
    for (int i = 0; i < 2; ++i) {
        assert_true(slab(b, make_ray(fn_v3(-1, ys[i], 0.5f), fn_v3(2, 0, 0), 0.0f, INFINITY), &t0, &t1));
        assert_false(isnan(t0) || isnan(t1));
        assert_feq(t0, 0.5f);
        assert_exit(t1, 1.0f);
    }
    /* On the x = hi plane with dir.x = 0, both ends of the other slabs. */
    assert_true(slab(b, make_ray(fn_v3(1, 0.5f, -4), fn_v3(0, 0, 2), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 2.0f);
    assert_exit(t1, 2.5f);
    /* On an edge line (two zero components, both on planes). */
    assert_true(slab(b, make_ray(fn_v3(0, 1, 5), fn_v3(0, 0, -1), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 4.0f);
    assert_exit(t1, 5.0f);
    /* A flat box (lo == hi on y) with the ray in its plane. */
    fn_bbox flat = box(0, 2, 0, 1, 2, 1);
    assert_true(slab(flat, make_ray(fn_v3(-1, 2, 0.5f), fn_v3(1, 0, 0), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 1.0f);
    assert_exit(t1, 2.0f);
    /* ...and crossing it. */
    assert_true(slab(flat, make_ray(fn_v3(0.5f, 0, 0.5f), fn_v3(0, 1, 0), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 2.0f);
    assert_exit(t1, 2.0f);
}

static void test_slab_negative_zero(void **state)
{
    (void)state;
    fn_bbox b = box(0, 0, 0, 1, 1, 1);
    float t0, t1;
    fn_ray r = make_ray(fn_v3(-1, 0.5f, 0.5f), fn_v3(1, -0.0f, -0.0f), 0.0f, INFINITY);
    fn_ray_inv inv = fn_ray_inverse(&r);
    assert_true(isinf(inv.inv_dir.y) && inv.inv_dir.y < 0.0f);
    assert_true(slab(b, r, &t0, &t1));
    assert_feq(t0, 1.0f);
    assert_exit(t1, 2.0f);
    /* On the planes with -0 direction components. */
    r.org = fn_v3(-1, 0.0f, 1.0f);
    assert_true(slab(b, r, &t0, &t1));
    assert_false(isnan(t0) || isnan(t1));
    assert_feq(t0, 1.0f);
    r.org = fn_v3(-1, 1.0f, 0.0f);
    assert_true(slab(b, r, &t0, &t1));
    assert_feq(t0, 1.0f);
    /* Outside the slab. */
    r.org = fn_v3(-1, -0.25f, 0.5f);
    assert_false(slab(b, r, &t0, &t1));
    r.org = fn_v3(-1, 0.5f, 1.25f);
    assert_false(slab(b, r, &t0, &t1));
    /* Negative box coordinates with a -0 component. */
    fn_bbox n = box(-3, -2, -1, -2, -1, 0);
    assert_true(slab(n, make_ray(fn_v3(-2.5f, 0.5f, -0.5f), fn_v3(-0.0f, -1, -0.0f), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 1.5f);
    assert_exit(t1, 2.5f);
}

static void test_slab_subnormal_direction(void **state)
{
    (void)state;
    /* |d| < 1 / FLT_MAX makes 1 / d infinite just like d = 0: the ray is parallel to that slab for
     * all practical t, and an origin on a slab plane must not produce 0 x inf. */
    fn_bbox b = box(0, 0, 0, 1, 1, 1);
    const float tiny[] = {FLT_TRUE_MIN, -FLT_TRUE_MIN, 1e-40f, -1e-40f};
    const float xs[] = {0.0f, 0.5f, 1.0f};
    for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 3; ++j) {
            float t0, t1;
            fn_ray r = make_ray(fn_v3(xs[j], 0.5f, 0.5f), fn_v3(tiny[i], 0, 1), 0.0f, 10.0f);
            if (!slab(b, r, &t0, &t1)) {
                fail_msg("dir.x = %g, org.x = %g: missed", (double)tiny[i], (double)xs[j]);
            }
            if (!(t0 == 0.0f && t1 >= 0.5f && t1 < 0.5001f)) {
                fail_msg("dir.x = %g, org.x = %g: interval [%g, %g], expected [0, 0.5]", (double)tiny[i],
                         (double)xs[j], (double)t0, (double)t1);
            }
            /* Outside the x slab: a miss. */
            r.org.x = xs[j] + 2.0f;
            assert_false(slab(b, r, &t0, &t1));
        }
    }
}

static void test_slab_grazing(void **state)
{
    (void)state;
    fn_bbox b = box(0, 0, 0, 1, 1, 1);
    float t0, t1;
    /* Along an edge (y = 1, z = 1), non-parallel in x. */
    assert_true(slab(b, make_ray(fn_v3(-1, 1, 1), fn_v3(1, 0, 0), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 1.0f);
    /* Touching the edge x = 0, y = 1 diagonally. */
    assert_true(slab(b, make_ray(fn_v3(-1, 0, 0.5f), fn_v3(1, 1, 0), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 1.0f);
    assert_exit(t1, 1.0f);
    /* Touching only the corner (0, 0, 0). */
    assert_true(slab(b, make_ray(fn_v3(-1, 1, -1), fn_v3(1, -1, 1), 0.0f, INFINITY), &t0, &t1));
    assert_feq(t0, 1.0f);
    assert_exit(t1, 1.0f);
    /* Passing just beside the corner misses. */
    assert_false(slab(b, make_ray(fn_v3(-1, 0.99f, -1), fn_v3(1, -1, 1), 0.0f, INFINITY), &t0, &t1));
    assert_false(slab(b, make_ray(fn_v3(-1, 0.01f, 0.5f), fn_v3(1, 1, 0), 0.0f, INFINITY), &t0, &t1));
}

static void test_slab_empty_box(void **state)
{
    (void)state;
    fn_bbox e = fn_bbox_empty();
    float t0 = 42.0f, t1 = 42.0f;
    const fn_ray rays[] = {
        {{0, 0, 0}, {1, 0, 0}, 0.0f, INFINITY},
        {{0, 0, 0}, {0, 0, 0}, -INFINITY, INFINITY},
        {{1e30f, -1e30f, 0}, {-1, 1, 0.5f}, -INFINITY, INFINITY},
        {{INFINITY, INFINITY, INFINITY}, {-1, -1, -1}, 0.0f, INFINITY},
        {{0, 0, 0}, {-0.0f, 1, -0.0f}, -INFINITY, INFINITY},
    };
    for (size_t i = 0; i < sizeof rays / sizeof rays[0]; ++i) {
        fn_ray_inv inv = fn_ray_inverse(&rays[i]);
        assert_false(fn_bbox_intersect(e, &rays[i], &inv, &t0, &t1));
    }
    /* Inverted on one axis. */
    fn_ray r = make_ray(fn_v3(0.5f, -1, 0.5f), fn_v3(0, 1, 0), 0.0f, INFINITY);
    fn_ray_inv inv = fn_ray_inverse(&r);
    assert_false(fn_bbox_intersect(box(0, 0, 1, 1, 1, 0), &r, &inv, NULL, NULL));
}

static void test_slab_tmax_cutoff(void **state)
{
    (void)state;
    fn_bbox b = box(2, -1, -1, 3, 1, 1);
    float t0, t1;
    fn_vec3 o = fn_v3(0, 0, 0), d = fn_v3(1, 0, 0);
    assert_false(slab(b, make_ray(o, d, 0.0f, 1.5f), &t0, &t1));
    assert_false(slab(b, make_ray(o, d, 0.0f, nextafterf(2.0f, 0.0f)), &t0, &t1));
    assert_true(slab(b, make_ray(o, d, 0.0f, 2.0f), &t0, &t1)); /* closed interval touches entry */
    assert_true(slab(b, make_ray(o, d, 0.0f, 2.5f), &t0, &t1));
    assert_feq(t0, 2.0f);
    assert_feq(t1, 2.5f);
    /* tmin past the box. */
    assert_false(slab(b, make_ray(o, d, 3.5f, INFINITY), &t0, &t1));
    assert_true(slab(b, make_ray(o, d, 2.5f, INFINITY), &t0, &t1));
    assert_feq(t0, 2.5f);
}

static void test_slab_random_inside_points(void **state)
{
    (void)state;
    /* Rays aimed at random points inside random boxes hit them, with t0 <= t(point) <= t1. */
    fn_rng r = fn_rng_seeded(99, 1);
    for (int i = 0; i < 20000; ++i) {
        fn_vec3 a = fn_v3(200 * fn_rng_float(&r) - 100, 200 * fn_rng_float(&r) - 100, 200 * fn_rng_float(&r) - 100);
        fn_vec3 c = fn_v3(200 * fn_rng_float(&r) - 100, 200 * fn_rng_float(&r) - 100, 200 * fn_rng_float(&r) - 100);
        fn_bbox b = {fn_vmin(a, c), fn_vmax(a, c)};
        fn_vec3 w = fn_v3(fn_rng_float(&r), fn_rng_float(&r), fn_rng_float(&r));
        fn_vec3 p = fn_add(b.lo, fn_mul(w, fn_sub(b.hi, b.lo)));
        fn_vec3 o = fn_v3(1000 * fn_rng_float(&r) - 500, 1000 * fn_rng_float(&r) - 500, 1000 * fn_rng_float(&r) - 500);
        float t0, t1;
        fn_ray ray = make_ray(o, fn_sub(p, o), 0.0f, INFINITY);
        if (!slab(b, ray, &t0, &t1)) {
            fail_msg("ray %d towards a point inside its box missed", i);
        }
        assert_true(t0 <= 1.0f + 1e-5f && t1 >= 1.0f - 1e-5f);
        assert_true(t0 <= t1);
    }
}

static float rand_coord(fn_rng *r)
{
    float m = powf(10.0f, -3.0f + 6.0f * fn_rng_float(r));
    return fn_rng_u32(r) & 1u ? -m : m;
}

static void test_slab_never_culls_hit_triangle(void **state)
{
    (void)state;
    /* A ray that hits a triangle also hits its bounds, flat (axis-aligned) bounds included. */
    fn_rng r = fn_rng_seeded(98, 0);
    int tested = 0, culled = 0;
    for (int i = 0; i < 100000; ++i) {
        fn_vec3 v[3];
        for (int k = 0; k < 3; ++k) {
            v[k] = fn_v3(rand_coord(&r), rand_coord(&r), rand_coord(&r));
        }
        int flat = (int)(fn_rng_u32(&r) % 4u); /* 0..2: flatten that axis; 3: general */
        for (int k = 1; k < 3 && flat < 3; ++k) {
            if (flat == 0) v[k].x = v[0].x;
            if (flat == 1) v[k].y = v[0].y;
            if (flat == 2) v[k].z = v[0].z;
        }
        float b1 = fn_rng_float(&r), b2 = fn_rng_float(&r);
        if (b1 + b2 > 1.0f) {
            b1 = 1.0f - b1;
            b2 = 1.0f - b2;
        }
        fn_vec3 p = fn_add(fn_add(fn_scale(v[0], 1.0f - b1 - b2), fn_scale(v[1], b1)), fn_scale(v[2], b2));
        fn_vec3 o = fn_v3(rand_coord(&r), rand_coord(&r), rand_coord(&r));
        fn_ray ray = make_ray(o, fn_sub(p, o), 0.0f, INFINITY);
        fn_bbox b = fn_bbox_add_point(fn_bbox_add_point(fn_bbox_add_point(fn_bbox_empty(), v[0]), v[1]), v[2]);
        float t0, t1;
        ++tested;
        if (!slab(b, ray, &t0, &t1)) {
            ++culled;
        }
    }
    if (culled) {
        fail_msg("%d of %d rays towards a point of a triangle missed its bounds", culled, tested);
    }
}

/* ---- random numbers ---- */

static void test_hash_and_pcg_reference(void **state)
{
    (void)state;
    /* splitmix64 from state 0: its first two outputs. */
    assert_true(fn_hash64(0) == 0xe220a8397b1dcdafULL);
    assert_true(fn_hash64(0x9e3779b97f4a7c15ULL) == 0x6e789e6aa1b965f4ULL);
    /* pcg32-demo: pcg32_srandom_r(42, 54). */
    fn_rng r = {0u, (54u << 1u) | 1u};
    (void)fn_rng_u32(&r);
    r.state += 42u;
    (void)fn_rng_u32(&r);
    const uint32_t expect[] = {0xa15c02b7u, 0x7b47f409u, 0xba1d3330u, 0x83d2f293u, 0xbfa4784bu, 0xcbed606eu};
    for (int i = 0; i < 6; ++i) {
        assert_int_equal(fn_rng_u32(&r), expect[i]);
    }
}

static void test_rng_float_range(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(7, 3);
    double sum = 0.0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        float f = fn_rng_float(&r);
        assert_true(f >= 0.0f && f < 1.0f);
        double d = fn_rng_double(&r);
        assert_true(d >= 0.0 && d < 1.0);
        sum += f;
    }
    assert_near(sum / n, 0.5, 0.005);

    /* A state whose next output is 0xffffffff: the largest float must still be below 1. */
    uint64_t x = 0; /* top 5 bits 0: no rotation */
    for (int i = 58; i >= 27; --i) {
        uint64_t above = (i + 18 <= 63) ? (x >> (i + 18)) & 1u : 0u;
        x |= (1ULL ^ above) << i;
    }
    fn_rng m = {x, 1u};
    fn_rng m2 = m;
    assert_int_equal(fn_rng_u32(&m2), 0xffffffffu);
    float top = fn_rng_float(&m);
    assert_true(top < 1.0f);
    assert_feq(top, 0x1.fffffep-1f);
    fn_rng z = {0u, 1u};
    assert_feq(fn_rng_float(&z), 0.0f);
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : (x > y);
}

static uint64_t first64(fn_rng r)
{
    uint64_t hi = fn_rng_u32(&r);
    return (hi << 32) | fn_rng_u32(&r);
}

/* Positions at which two streams agree among their first n outputs. */
static int agreements(fn_rng a, fn_rng b, int n)
{
    int same = 0;
    for (int i = 0; i < n; ++i) {
        same += fn_rng_u32(&a) == fn_rng_u32(&b);
    }
    return same;
}

static void test_rng_streams(void **state)
{
    (void)state;
    const uint64_t seed = 20240601u;
    /* Reproducible. */
    fn_rng a = fn_rng_for_sample(seed, 1000, 7), b = fn_rng_for_sample(seed, 1000, 7);
    assert_true(a.state == b.state && a.inc == b.inc);
    for (int i = 0; i < 100; ++i) {
        assert_int_equal(fn_rng_u32(&a), fn_rng_u32(&b));
    }
    /* Neighbours in pixel, sample, seed; and the (p, s+1) / (p+1, s) pair. */
    fn_rng base = fn_rng_for_sample(seed, 1000, 7);
    assert_true(agreements(base, fn_rng_for_sample(seed, 1001, 7), 256) <= 1);
    assert_true(agreements(base, fn_rng_for_sample(seed, 999, 7), 256) <= 1);
    assert_true(agreements(base, fn_rng_for_sample(seed, 1000, 8), 256) <= 1);
    assert_true(agreements(base, fn_rng_for_sample(seed, 1000, 6), 256) <= 1);
    assert_true(agreements(base, fn_rng_for_sample(seed + 1, 1000, 7), 256) <= 1);
    assert_true(agreements(fn_rng_for_sample(seed, 1000, 8), fn_rng_for_sample(seed, 1001, 7), 256) <= 1);
    assert_true(agreements(fn_rng_seeded(5, 0), fn_rng_seeded(5, 1), 256) <= 1);
    assert_true(agreements(fn_rng_seeded(5, 0), fn_rng_seeded(6, 0), 256) <= 1);

    /* A 64 x 64 block of (pixel, sample): every stream starts differently. */
    enum { N = 64 };
    uint64_t *v = malloc(sizeof *v * N * N);
    assert_non_null(v);
    for (int p = 0; p < N; ++p) {
        for (int s = 0; s < N; ++s) {
            v[p * N + s] = first64(fn_rng_for_sample(seed, (uint64_t)p, (uint64_t)s));
        }
    }
    qsort(v, N * N, sizeof *v, cmp_u64);
    int dup = 0;
    for (int i = 1; i < N * N; ++i) {
        dup += v[i] == v[i - 1];
    }
    free(v);
    assert_int_equal(dup, 0);

    /* Stream 0 of pixel p is not stream 1 of pixel p - 1 shifted by one step. */
    fn_rng s0 = fn_rng_for_sample(seed, 10, 0), s1 = fn_rng_for_sample(seed, 9, 1);
    (void)fn_rng_u32(&s1);
    assert_true(agreements(s0, s1, 256) <= 1);
}

/* ---- sampling ---- */

static void test_cosine_hemisphere(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(11, 0);
    const int n = 200000;
    double sz = 0.0, sx = 0.0, sy = 0.0;
    for (int i = 0; i < n; ++i) {
        fn_vec3 w = fn_sample_cosine_hemisphere(fn_rng_float(&r), fn_rng_float(&r));
        assert_true(w.z >= 0.0f);
        assert_near(fn_length(w), 1.0, 2e-6);
        sz += w.z;
        sx += w.x;
        sy += w.y;
    }
    /* E[cos] = 2/3 under the cosine density (uniform would give 1/2). */
    assert_near(sz / n, 2.0 / 3.0, 3e-3);
    assert_near(sx / n, 0.0, 5e-3);
    assert_near(sy / n, 0.0, 5e-3);
    /* Corners of the square. */
    const float us[] = {0.0f, 0x1.fffffep-1f, 0.5f};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            fn_vec3 w = fn_sample_cosine_hemisphere(us[i], us[j]);
            assert_true(w.z >= 0.0f);
            assert_near(fn_length(w), 1.0, 2e-6);
        }
    }
    assert_v3_near(fn_sample_cosine_hemisphere(0.0f, 0.3f), fn_v3(0, 0, 1), 0.0);
    assert_near(fn_pdf_cosine_hemisphere(1.0f), 1.0 / TEST_PI, 1e-7);
    assert_near(fn_pdf_cosine_hemisphere(0.5f), 0.5 / TEST_PI, 1e-7);
    assert_feq(fn_pdf_cosine_hemisphere(-0.5f), 0.0f);
}

static void test_uniform_hemisphere_sphere(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(12, 0);
    const int n = 200000;
    double hz = 0.0, sz = 0.0, sz2 = 0.0;
    for (int i = 0; i < n; ++i) {
        fn_vec3 h = fn_sample_uniform_hemisphere(fn_rng_float(&r), fn_rng_float(&r));
        assert_true(h.z >= 0.0f);
        assert_near(fn_length(h), 1.0, 2e-6);
        fn_vec3 s = fn_sample_uniform_sphere(fn_rng_float(&r), fn_rng_float(&r));
        assert_near(fn_length(s), 1.0, 2e-6);
        hz += h.z;
        sz += s.z;
        sz2 += (double)s.z * s.z;
    }
    assert_near(hz / n, 0.5, 3e-3);
    assert_near(sz / n, 0.0, 5e-3);
    assert_near(sz2 / n, 1.0 / 3.0, 3e-3);
}

static void test_uniform_triangle(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(13, 0);
    const int n = 200000;
    double s1 = 0.0, s2 = 0.0;
    int near_v0 = 0;
    for (int i = 0; i < n; ++i) {
        float b1, b2;
        fn_sample_uniform_triangle(fn_rng_float(&r), fn_rng_float(&r), &b1, &b2);
        assert_true(b1 >= 0.0f && b2 >= 0.0f && b1 + b2 <= 1.0f);
        s1 += b1;
        s2 += b2;
        near_v0 += 1.0f - b1 - b2 >= 0.5f; /* the corner triangle at v0: a quarter of the area */
    }
    assert_near(s1 / n, 1.0 / 3.0, 3e-3);
    assert_near(s2 / n, 1.0 / 3.0, 3e-3);
    assert_near((double)near_v0 / n, 0.25, 5e-3);
    const float us[] = {0.0f, 0x1.fffffep-1f, 0.5f};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            float b1, b2;
            fn_sample_uniform_triangle(us[i], us[j], &b1, &b2);
            assert_true(b1 >= 0.0f && b2 >= 0.0f && b1 + b2 <= 1.0f);
        }
    }
}

static void test_local_to_world(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(14, 0);
    for (int i = 0; i < 10000; ++i) {
        fn_vec3 n;
        if (i == 0) {
            n = fn_v3(0, 0, -1);
        } else if (i == 1) {
            n = fn_v3(0, 0, 1);
        } else if (i == 2) {
            n = fn_normalize(fn_v3(1e-6f, -1e-6f, -1));
        } else {
            n = fn_normalize(fn_sample_uniform_sphere(fn_rng_float(&r), fn_rng_float(&r)));
        }
        assert_v3_near(fn_local_to_world(fn_v3(0, 0, 1), n), n, 1e-7);
        fn_vec3 x = fn_local_to_world(fn_v3(1, 0, 0), n), y = fn_local_to_world(fn_v3(0, 1, 0), n);
        assert_near(fn_dot(x, n), 0.0, 4e-6);
        assert_near(fn_dot(y, n), 0.0, 4e-6);
        assert_v3_near(fn_cross(x, y), n, 4e-6);
        /* Cosine samples end up in n's hemisphere with the same cosine. */
        fn_vec3 l = fn_sample_cosine_hemisphere(fn_rng_float(&r), fn_rng_float(&r));
        fn_vec3 w = fn_local_to_world(l, n);
        assert_near(fn_length(w), 1.0, 4e-6);
        assert_near(fn_dot(w, n), l.z, 4e-6);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vec_ops),
        cmocka_unit_test(test_rgb_ops),
        cmocka_unit_test(test_cross_handedness),
        cmocka_unit_test(test_basis_special_normals),
        cmocka_unit_test(test_basis_random_normals),
        cmocka_unit_test(test_bbox_empty_union),
        cmocka_unit_test(test_bbox_area_centre_axis),
        cmocka_unit_test(test_slab_origin_inside),
        cmocka_unit_test(test_slab_box_behind),
        cmocka_unit_test(test_slab_box_ahead),
        cmocka_unit_test(test_slab_parallel),
        cmocka_unit_test(test_slab_parallel_on_plane),
        cmocka_unit_test(test_slab_negative_zero),
        cmocka_unit_test(test_slab_subnormal_direction),
        cmocka_unit_test(test_slab_grazing),
        cmocka_unit_test(test_slab_empty_box),
        cmocka_unit_test(test_slab_tmax_cutoff),
        cmocka_unit_test(test_slab_random_inside_points),
        cmocka_unit_test(test_slab_never_culls_hit_triangle),
        cmocka_unit_test(test_hash_and_pcg_reference),
        cmocka_unit_test(test_rng_float_range),
        cmocka_unit_test(test_rng_streams),
        cmocka_unit_test(test_cosine_hemisphere),
        cmocka_unit_test(test_uniform_hemisphere_sphere),
        cmocka_unit_test(test_uniform_triangle),
        cmocka_unit_test(test_local_to_world),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
