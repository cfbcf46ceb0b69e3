/* Unit tests: implicit solids against analytic answers (torus, heart, sphere-traced distance trees,
 * CSG, level sets, the Mandelbulb), inside/outside, normals, and the root finder never missing a
 * crossing that dense sampling finds (nor reporting one off the surface). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "fn_implicit.h"
#include "test_geom.h"

static fn_ray ray(fn_vec3 o, fn_vec3 d) { return (fn_ray){o, d, 0.0f, INFINITY}; }

static void expect_hit_n(const fn_implicit *s, fn_ray r, double t_expect, fn_vec3 n_expect, double tol, double ntol)
{
    float t;
    fn_vec3 n;
    if (!fn_implicit_intersect(s, &r, &t, &n)) {
        fail_msg("expected a hit at t = %g", t_expect);
    }
    assert_near(t, t_expect, tol);
    assert_v3_near(n, n_expect, ntol);
}

static void expect_hit(const fn_implicit *s, fn_ray r, double t_expect, fn_vec3 n_expect, double tol)
{
    expect_hit_n(s, r, t_expect, n_expect, tol, 1e-3);
}

static void expect_miss(const fn_implicit *s, fn_ray r)
{
    float t;
    fn_vec3 n;
    assert_false(fn_implicit_intersect(s, &r, &t, &n));
}

static double torus_f(fn_vec3 p, double R, double r)
{
    double q = sqrt((double)p.x * p.x + (double)p.y * p.y) - R;
    return sqrt(q * q + (double)p.z * p.z) - r; /* the distance to the torus */
}

static void test_torus_analytic(void **state)
{
    (void)state;
    fn_implicit *s = NULL;
    assert_int_equal(fn_implicit_torus(ctx, fn_v3(0, 0, 0), 1.0f, 0.25f, &s), FN_OK);
    expect_hit(s, ray(fn_v3(-5, 0, 0), fn_v3(1, 0, 0)), 3.75, fn_v3(-1, 0, 0), 1e-5);
    expect_hit(s, ray(fn_v3(1, 0, 5), fn_v3(0, 0, -1)), 4.75, fn_v3(0, 0, 1), 1e-5);
    expect_miss(s, ray(fn_v3(0, 0, 5), fn_v3(0, 0, -1))); /* through the hole */
    fn_ray inner = {fn_v3(-5, 0, 0), fn_v3(1, 0, 0), 4.0f, INFINITY};
    expect_hit(s, inner, 4.25, fn_v3(1, 0, 0), 1e-5); /* the inner side faces the hole */
    assert_true(fn_implicit_inside(s, fn_v3(1, 0, 0)));
    assert_false(fn_implicit_inside(s, fn_v3(0, 0, 0)));
    assert_false(fn_implicit_inside(s, fn_v3(1, 0, 0.3f)));
    fn_implicit_release(s);
    assert_int_equal(fn_implicit_torus(ctx, fn_v3(0, 0, 0), 0.2f, 0.25f, &s), FN_ERROR_INPUT);
}

/* A torus of tube radius 0.001: every ray through its core circle hits it. */
static void test_thin_torus_never_missed(void **state)
{
    (void)state;
    fn_implicit *s = NULL;
    const float r = 0.001f;
    assert_int_equal(fn_implicit_torus(ctx, fn_v3(0, 0, 0), 1.0f, r, &s), FN_OK);
    fn_rng g = fn_rng_seeded(50, 0);
    for (int i = 0; i < 300; ++i) {
        float a = 6.2831853f * fn_rng_float(&g);
        fn_vec3 target = fn_v3(cosf(a), sinf(a), 0.0f), o = fn_add(target, fn_scale(rand_dir(&g), 3.0f));
        fn_ray q = ray(o, fn_normalize(fn_sub(target, o)));
        float t;
        fn_vec3 n;
        if (!fn_implicit_intersect(s, &q, &t, &n)) {
            fail_msg("ray %d missed the thin torus", i);
        }
        fn_vec3 p = fn_add(q.org, fn_scale(q.dir, t));
        assert_near(torus_f(p, 1.0, r), 0.0, 5e-6); /* about the float rounding of p */
        assert_true(t <= 3.0f + 1e-5f);
    }
    fn_implicit_release(s);
}

static double heart_f(fn_vec3 p)
{
    double x = p.x, y = p.y, z = p.z, a = x * x + 2.25 * y * y + z * z - 1.0;
    return a * a * a - x * x * z * z * z - 0.1125 * y * y * z * z * z;
}

static void test_heart_analytic(void **state)
{
    (void)state;
    fn_implicit *s = NULL;
    assert_int_equal(fn_implicit_heart(ctx, fn_v3(0, 0, 0), 1.0f, &s), FN_OK);
    expect_hit(s, ray(fn_v3(-5, 0, 0), fn_v3(1, 0, 0)), 4.0, fn_v3(-1, 0, 0), 1e-5);
    expect_hit(s, ray(fn_v3(0, -5, 0), fn_v3(0, 1, 0)), 5.0 - 2.0 / 3.0, fn_v3(0, -1, 0), 1e-5);
    assert_true(fn_implicit_inside(s, fn_v3(0, 0, 0)));
    assert_false(fn_implicit_inside(s, fn_v3(0, 0, 2)));
    /* the stated bounds hold every inside point */
    fn_bbox b = fn_implicit_bounds(s);
    for (int i = 0; i <= 80; ++i)
        for (int j = 0; j <= 80; ++j)
            for (int k = 0; k <= 80; ++k) {
                fn_vec3 p = fn_v3(-2 + i / 20.0f, -2 + j / 20.0f, -2 + k / 20.0f);
                if (heart_f(p) < 0.0) {
                    assert_true(p.x > b.lo.x && p.x < b.hi.x && p.y > b.lo.y && p.y < b.hi.y && p.z > b.lo.z &&
                                p.z < b.hi.z);
                }
            }
    fn_implicit_release(s);
}

/* Random rays: a hit lies on the surface with nothing crossed before it; a miss crosses nothing.
 * "Crossed" is judged by a sign change between 20000 samples along the clipped ray. */
static void check_against_sampling(const fn_implicit *s, double (*f)(fn_vec3), double surface_tol, uint64_t seed)
{
    fn_rng g = fn_rng_seeded(seed, 0);
    fn_bbox b = fn_implicit_bounds(s);
    fn_vec3 c = fn_bbox_centre(b);
    float size = fn_length(fn_sub(b.hi, b.lo));
    int hits = 0;
    for (int i = 0; i < 200; ++i) {
        fn_vec3 o = fn_add(c, fn_scale(rand_dir(&g), size));
        fn_vec3 target = fn_add(c, rand_point(&g, 0.4f * size));
        fn_ray q = ray(o, fn_normalize(fn_sub(target, o)));
        float t;
        fn_vec3 n;
        bool hit = fn_implicit_intersect(s, &q, &t, &n);
        double end = hit ? t : 2.0 * size;
        int steps = 20000;
        double prev = f(q.org);
        bool crossed = false;
        for (int k = 1; k <= steps && !crossed; ++k) {
            double tk = end * k / steps * (hit ? 0.999 : 1.0);
            double v = f(fn_add(q.org, fn_scale(q.dir, (float)tk)));
            crossed = (v < 0.0) != (prev < 0.0);
            prev = v;
        }
        if (crossed) {
            fail_msg("ray %d: the samples cross the surface before t = %g (hit %d)", i, end, hit);
        }
        if (hit) {
            hits++;
            fn_vec3 p = fn_add(q.org, fn_scale(q.dir, t));
            /* on the surface: the value changes sign within surface_tol along the normal */
            double a = f(fn_add(p, fn_scale(n, (float)surface_tol))), bb = f(fn_sub(p, fn_scale(n, (float)surface_tol)));
            assert_true(a >= 0.0 && bb <= 0.0);
        }
    }
    assert_true(hits > 20 && hits < 190); /* both kinds of rays occur */
}

static double torus_fixed(fn_vec3 p) { return torus_f(p, 1.0, 0.3); }

static void test_random_rays_torus_heart(void **state)
{
    (void)state;
    fn_implicit *t = NULL, *h = NULL;
    assert_int_equal(fn_implicit_torus(ctx, fn_v3(0, 0, 0), 1.0f, 0.3f, &t), FN_OK);
    assert_int_equal(fn_implicit_heart(ctx, fn_v3(0, 0, 0), 1.0f, &h), FN_OK);
    check_against_sampling(t, torus_fixed, 1e-4, 51);
    check_against_sampling(h, heart_f, 1e-4, 52);
    fn_implicit_release(t);
    fn_implicit_release(h);
}

static fn_sdf *sphere_sdf(fn_vec3 c, float r)
{
    fn_sdf *s = NULL;
    assert_int_equal(fn_sdf_sphere(ctx, c, r, &s), FN_OK);
    return s;
}

static fn_implicit *traced(fn_sdf *sdf)
{
    fn_implicit *s = NULL;
    assert_int_equal(fn_implicit_sdf(ctx, sdf, &s), FN_OK);
    return s;
}

static void test_sphere_tracing(void **state)
{
    (void)state;
    /* the hit tolerance is 1e-5 of the bounds' diagonal: 2 sqrt(3) 1e-5 here */
    fn_implicit *s = traced(sphere_sdf(fn_v3(0, 0, 0), 1.0f));
    expect_hit(s, ray(fn_v3(-5, 0, 0), fn_v3(1, 0, 0)), 4.0, fn_v3(-1, 0, 0), 4e-5);
    expect_miss(s, ray(fn_v3(-5, 1.01f, 0), fn_v3(1, 0, 0)));
    fn_implicit_release(s);
    fn_sdf *box = NULL;
    assert_int_equal(fn_sdf_box(ctx, fn_v3(0, 0, 0), fn_v3(1, 2, 3), 0.0f, &box), FN_OK);
    s = traced(box);
    expect_hit(s, ray(fn_v3(0.3f, 0.2f, 10), fn_v3(0, 0, -1)), 7.0, fn_v3(0, 0, 1), 2e-4);
    assert_true(fn_implicit_inside(s, fn_v3(0.9f, 1.9f, 2.9f)));
    fn_implicit_release(s);
    /* two spheres 0.2 apart: the plain union lets a ray through the gap, the smooth union not */
    fn_sdf *u = NULL, *su = NULL;
    assert_int_equal(fn_sdf_combine(ctx, "union", 0, sphere_sdf(fn_v3(-1.1f, 0, 0), 1), sphere_sdf(fn_v3(1.1f, 0, 0), 1), &u),
                     FN_OK);
    assert_int_equal(fn_sdf_combine(ctx, "smooth-union", 0.5f, sphere_sdf(fn_v3(-1.1f, 0, 0), 1),
                                    sphere_sdf(fn_v3(1.1f, 0, 0), 1), &su),
                     FN_OK);
    assert_true(fn_sdf_distance(su, fn_v3(0, 0, 0)) <= fmin(fn_sdf_distance(u, fn_v3(0, 0, 0)), 0.1));
    fn_implicit *plain = traced(u), *smooth = traced(su);
    expect_miss(plain, ray(fn_v3(0, 5, 0), fn_v3(0, -1, 0)));
    float t;
    fn_vec3 n;
    fn_ray down = ray(fn_v3(0, 5, 0), fn_v3(0, -1, 0));
    assert_true(fn_implicit_intersect(smooth, &down, &t, &n));
    assert_true(t > 4.0f && t < 5.0f);
    assert_v3_near(n, fn_v3(0, 1, 0), 1e-3);
    fn_implicit_release(plain);
    fn_implicit_release(smooth);
}

static void test_mandelbulb(void **state)
{
    (void)state;
    fn_sdf *m = NULL;
    assert_int_equal(fn_sdf_mandelbulb(ctx, fn_v3(0, 0, 0), 1.0f, 8.0f, 12, &m), FN_OK);
    assert_near(fn_sdf_distance(m, fn_v3(0, 0, 0)), 0.0, 1e-12); /* the origin is in the set */
    assert_true(fn_sdf_distance(m, fn_v3(0, 0, 3)) > 1.0);       /* a lower bound on the distance */
    fn_sdf *copy = NULL;
    assert_int_equal(fn_sdf_mandelbulb(ctx, fn_v3(0, 0, 0), 1.0f, 8.0f, 12, &copy), FN_OK);
    fn_implicit *s = traced(copy);
    fn_rng g = fn_rng_seeded(53, 0);
    for (int i = 0; i < 50; ++i) {
        fn_vec3 o = fn_scale(rand_dir(&g), 3.0f);
        fn_ray q = ray(o, fn_normalize(fn_neg(o)));
        float t;
        fn_vec3 n;
        if (!fn_implicit_intersect(s, &q, &t, &n)) {
            fail_msg("ray %d towards the centre missed the Mandelbulb", i);
        }
        fn_vec3 p = fn_add(q.org, fn_scale(q.dir, t));
        assert_true(fn_length(p) > 0.4f && fn_length(p) < 1.2f);
        assert_true(fabs(fn_sdf_distance(m, p)) < FN_SDF_HIT_TOLERANCE * 2.4 * 1.7321 + 1e-7);
        assert_near(fn_length(n), 1.0, 1e-5); /* a fractal's normals are noisy: only unit length is asked */
    }
    fn_implicit_release(s);
    fn_sdf_release(m);
}

static void test_csg(void **state)
{
    (void)state;
    const char *ops[3] = {"union", "intersection", "difference"};
    fn_implicit *c[3];
    for (int k = 0; k < 3; ++k) {
        assert_int_equal(fn_implicit_csg(ctx, ops[k], traced(sphere_sdf(fn_v3(0, 0, 0), 1)),
                                         traced(sphere_sdf(fn_v3(1, 0, 0), 1)), &c[k]),
                         FN_OK);
    }
    double tol = 1e-4;
    fn_ray from_left = ray(fn_v3(-5, 0, 0), fn_v3(1, 0, 0)), from_right = ray(fn_v3(5, 0, 0), fn_v3(-1, 0, 0));
    expect_hit(c[0], from_left, 4.0, fn_v3(-1, 0, 0), tol);
    expect_hit(c[0], from_right, 3.0, fn_v3(1, 0, 0), tol);
    expect_hit(c[1], from_left, 5.0, fn_v3(-1, 0, 0), tol); /* the lens starts where b does */
    expect_hit(c[1], from_right, 4.0, fn_v3(1, 0, 0), tol);
    expect_hit(c[2], from_left, 4.0, fn_v3(-1, 0, 0), tol);
    expect_hit(c[2], from_right, 5.0, fn_v3(1, 0, 0), tol); /* the bite's wall, its normal turned outwards */
    assert_true(fn_implicit_inside(c[0], fn_v3(1.5f, 0, 0)));
    assert_false(fn_implicit_inside(c[1], fn_v3(-0.5f, 0, 0)));
    assert_true(fn_implicit_inside(c[1], fn_v3(0.5f, 0, 0)));
    assert_true(fn_implicit_inside(c[2], fn_v3(-0.5f, 0, 0)));
    assert_false(fn_implicit_inside(c[2], fn_v3(0.5f, 0, 0)));
    for (int k = 0; k < 3; ++k) {
        fn_implicit_release(c[k]);
    }
    /* mixed kinds: a torus minus a heart */
    fn_implicit *t = NULL, *h = NULL, *d = NULL;
    assert_int_equal(fn_implicit_torus(ctx, fn_v3(0, 0, 0), 1.0f, 0.3f, &t), FN_OK);
    assert_int_equal(fn_implicit_heart(ctx, fn_v3(1, 0, 0), 0.3f, &h), FN_OK);
    assert_int_equal(fn_implicit_csg(ctx, "difference", t, h, &d), FN_OK);
    assert_false(fn_implicit_inside(d, fn_v3(1, 0, 0)));
    assert_true(fn_implicit_inside(d, fn_v3(-1, 0, 0)));
    expect_hit(d, ray(fn_v3(-5, 0, 0), fn_v3(1, 0, 0)), 3.7, fn_v3(-1, 0, 0), 1e-5);
    fn_implicit_release(d);
    fn_implicit *x = NULL;
    assert_int_equal(fn_implicit_csg(ctx, "xor", NULL, NULL, &x), FN_ERROR_UNKNOWN_NAME);
}

static void test_level_set(void **state)
{
    (void)state;
    fn_sdf *sp = sphere_sdf(fn_v3(0, 0, 0), 1.0f);
    fn_bbox box = {fn_v3(-1.5f, -1.5f, -1.5f), fn_v3(1.5f, 1.5f, 1.5f)};
    fn_implicit *s = NULL;
    assert_int_equal(fn_implicit_level_set_from_sdf(ctx, sp, box, 33, &s), FN_OK);
    /* the trilinear interpolant of the distance is within about h^2 / (8 R) of the sphere, exact at
     * nodes; its gradient is a one-sided difference, off by about h / 2 */
    expect_hit_n(s, ray(fn_v3(-5, 0, 0), fn_v3(1, 0, 0)), 4.0, fn_v3(-1, 0, 0), 1e-6, 0.07);
    float t;
    fn_vec3 n;
    fn_ray diag = ray(fn_v3(-5, -5, -5), fn_normalize(fn_v3(1, 1, 1)));
    assert_true(fn_implicit_intersect(s, &diag, &t, &n));
    assert_near(t, 5.0 * sqrt(3.0) - 1.0, 3e-3);
    assert_v3_near(n, fn_normalize(fn_v3(-1, -1, -1)), 0.07);
    assert_true(fn_implicit_inside(s, fn_v3(0.5f, 0.5f, 0)));
    assert_false(fn_implicit_inside(s, fn_v3(1.2f, 0, 0)));
    fn_implicit_release(s);
    /* one negative node in a positive grid: a blob thinner than a cell, still found */
    float v[5 * 5 * 5];
    for (int i = 0; i < 125; ++i) {
        v[i] = 1.0f;
    }
    v[(2 * 5 + 2) * 5 + 2] = -0.01f; /* the node at the centre */
    assert_int_equal(fn_implicit_level_set(ctx, (fn_bbox){fn_v3(-2, -2, -2), fn_v3(2, 2, 2)}, 5, 5, 5, v, &s), FN_OK);
    fn_ray through = ray(fn_v3(-5, 0.001f, 0), fn_v3(1, 0, 0));
    assert_true(fn_implicit_intersect(s, &through, &t, &n));
    assert_near(t, 5.0, 0.02);
    expect_miss(s, ray(fn_v3(-5, 0.1f, 0), fn_v3(1, 0, 0)));
    fn_implicit_release(s);
    assert_int_equal(fn_implicit_level_set_from_sdf(ctx, sp, box, 1, &s), FN_ERROR_INPUT);
    fn_sdf_release(sp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_torus_analytic),
        cmocka_unit_test(test_thin_torus_never_missed),
        cmocka_unit_test(test_heart_analytic),
        cmocka_unit_test(test_random_rays_torus_heart),
        cmocka_unit_test(test_sphere_tracing),
        cmocka_unit_test(test_mandelbulb),
        cmocka_unit_test(test_csg),
        cmocka_unit_test(test_level_set),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
