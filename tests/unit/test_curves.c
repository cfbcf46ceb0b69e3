/* Unit tests: the textbook properties of Bezier curves, piecewise curves, B-splines and NURBS. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "fn_curve.h"
#include "test_geom.h"

static double dist(fn_vec3 a, fn_vec3 b) { return fn_length(fn_sub(a, b)); }

static void test_endpoints_interpolated(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(1, 0);
    for (uint32_t n = 1; n <= 12; ++n) {
        fn_vec3 b[13];
        for (uint32_t i = 0; i <= n; ++i) {
            b[i] = rand_point(&r, 10.0f);
        }
        assert_v3_near(fn_bezier_decasteljau(b, n, 0.0), b[0], 0.0);
        assert_v3_near(fn_bezier_decasteljau(b, n, 1.0), b[n], 1e-5);
        assert_v3_near(fn_bezier_bernstein(b, n, 0.0), b[0], 0.0);
        assert_v3_near(fn_bezier_bernstein(b, n, 1.0), b[n], 0.0);
    }
}

static void test_cubic_end_tangents(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(2, 0);
    for (int k = 0; k < 50; ++k) {
        fn_vec3 b[4];
        for (int i = 0; i < 4; ++i) {
            b[i] = rand_point(&r, 5.0f);
        }
        assert_v3_near(fn_bezier_derivative(b, 3, 1, 0.0), fn_scale(fn_sub(b[1], b[0]), 3.0f), 1e-5);
        assert_v3_near(fn_bezier_derivative(b, 3, 1, 1.0), fn_scale(fn_sub(b[3], b[2]), 3.0f), 1e-5);
        /* second derivative at 0: 6 (b2 - 2 b1 + b0); third is constant 6 (b3 - 3 b2 + 3 b1 - b0) */
        fn_vec3 d2 = fn_scale(fn_add(fn_sub(b[2], fn_scale(b[1], 2.0f)), b[0]), 6.0f);
        assert_v3_near(fn_bezier_derivative(b, 3, 2, 0.0), d2, 1e-4);
        fn_vec3 d3 = fn_scale(fn_sub(fn_add(fn_sub(b[3], fn_scale(b[2], 3.0f)), fn_scale(b[1], 3.0f)), b[0]), 6.0f);
        assert_v3_near(fn_bezier_derivative(b, 3, 3, 0.37), d3, 1e-4);
        assert_v3_near(fn_bezier_derivative(b, 3, 4, 0.37), fn_v3(0, 0, 0), 0.0);
    }
}

/* The derivative against a central difference of the curve itself, for several degrees. */
static void test_derivative_matches_difference(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(3, 0);
    for (uint32_t n = 1; n <= 8; ++n) {
        fn_vec3 b[9];
        for (uint32_t i = 0; i <= n; ++i) {
            b[i] = rand_point(&r, 1.0f);
        }
        for (int k = 0; k < 10; ++k) {
            double t = 0.05 + 0.9 * fn_rng_double(&r), h = 1e-3;
            fn_vec3 fd = fn_scale(fn_sub(fn_bezier_decasteljau(b, n, t + h), fn_bezier_decasteljau(b, n, t - h)),
                                  (float)(0.5 / h));
            assert_v3_near(fn_bezier_derivative(b, n, 1, t), fd, 2e-3 * n * n);
        }
    }
}

static void test_bernstein_equals_decasteljau(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(4, 0);
    for (uint32_t n = 1; n <= 20; ++n) {
        fn_vec3 b[21];
        for (uint32_t i = 0; i <= n; ++i) {
            b[i] = rand_point(&r, 1.0f);
        }
        for (int k = 0; k < 20; ++k) {
            double t = fn_rng_double(&r);
            assert_v3_near(fn_bezier_bernstein(b, n, t), fn_bezier_decasteljau(b, n, t), 1e-6);
            double sum = 0.0;
            for (uint32_t i = 0; i <= n; ++i) {
                double w = fn_bernstein(n, i, t);
                assert_true(w >= 0.0);
                sum += w;
            }
            assert_near(sum, 1.0, 1e-12);
        }
    }
    assert_near(fn_bernstein(3, 1, 0.5), 3.0 / 8.0, 1e-15);
    assert_near(fn_bernstein(3, 4, 0.5), 0.0, 0.0);
}

static fn_vec3 affine(const float m[12], fn_vec3 p)
{
    return fn_v3(m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3], m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                 m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]);
}

static void test_affine_invariance(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(5, 0);
    for (int k = 0; k < 20; ++k) {
        float m[12];
        for (int i = 0; i < 12; ++i) {
            m[i] = 4.0f * fn_rng_float(&r) - 2.0f;
        }
        uint32_t n = 1 + k % 7;
        fn_vec3 b[8], mb[8];
        for (uint32_t i = 0; i <= n; ++i) {
            b[i] = rand_point(&r, 3.0f);
            mb[i] = affine(m, b[i]);
        }
        for (int j = 0; j < 10; ++j) {
            double t = fn_rng_double(&r);
            assert_v3_near(fn_bezier_decasteljau(mb, n, t), affine(m, fn_bezier_decasteljau(b, n, t)), 1e-4);
        }
    }
}

/* Every curve point is in the hull: no direction's support value is exceeded. */
static void test_convex_hull(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(6, 0);
    for (int k = 0; k < 20; ++k) {
        uint32_t n = 2 + k % 9;
        fn_vec3 b[11];
        for (uint32_t i = 0; i <= n; ++i) {
            b[i] = rand_point(&r, 2.0f);
        }
        for (int j = 0; j < 200; ++j) {
            fn_vec3 d = rand_dir(&r);
            double support = -INFINITY;
            for (uint32_t i = 0; i <= n; ++i) {
                support = fmax(support, fn_dot(d, b[i]));
            }
            fn_vec3 p = fn_bezier_decasteljau(b, n, fn_rng_double(&r));
            assert_true(fn_dot(d, p) <= support + 1e-5);
        }
    }
}

static void test_split(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(7, 0);
    fn_vec3 b[6], left[6], right[6];
    for (int i = 0; i < 6; ++i) {
        b[i] = rand_point(&r, 1.0f);
    }
    double s = 0.3;
    fn_bezier_split(b, 5, s, left, right);
    for (int k = 0; k <= 10; ++k) {
        double u = k / 10.0;
        assert_v3_near(fn_bezier_decasteljau(left, 5, u), fn_bezier_decasteljau(b, 5, s * u), 1e-5);
        assert_v3_near(fn_bezier_decasteljau(right, 5, u), fn_bezier_decasteljau(b, 5, s + (1 - s) * u), 1e-5);
    }
}

static fn_curve *make(const char *kind, const fn_vec3 *p, uint32_t n, uint32_t degree, const double *knots,
                      const double *weights, bool clamped)
{
    fn_curve_desc d = {.kind = kind, .points = p, .npoints = n, .degree = degree, .knots = knots,
                       .weights = weights, .clamped = clamped};
    fn_curve *c = NULL;
    if (fn_curve_create(ctx, &d, &c) != FN_OK) {
        fail_msg("curve: %s", fn_context_error(ctx));
    }
    return c;
}

/* Joins are C0 by construction and, after fn_bezier_make_c1, C1: the one-sided derivatives agree. */
static void test_piecewise_joins(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(8, 0);
    enum { SEG = 4, DEG = 3, N = SEG * DEG + 1 };
    fn_vec3 p[N];
    for (int i = 0; i < N; ++i) {
        p[i] = rand_point(&r, 1.0f);
    }
    fn_curve *c0 = make("piecewise-bezier", p, N, DEG, NULL, NULL, false);
    double t0, t1;
    fn_curve_domain(c0, &t0, &t1);
    assert_near(t1, SEG, 0.0);
    double h = 1e-7;
    bool any_kink = false;
    for (int s = 1; s < SEG; ++s) {
        assert_v3_near(fn_curve_eval(c0, s - h), fn_curve_eval(c0, s + h), 1e-5);
        any_kink = any_kink || dist(fn_curve_derivative(c0, s - h), fn_curve_derivative(c0, s + h)) > 0.1;
    }
    assert_true(any_kink); /* random points are not C1: the test below can fail */
    fn_bezier_make_c1(p, DEG, SEG);
    fn_curve *c1 = make("piecewise-bezier", p, N, DEG, NULL, NULL, false);
    for (int s = 1; s < SEG; ++s) {
        assert_v3_near(fn_curve_eval(c1, s - h), fn_curve_eval(c1, s + h), 1e-5);
        assert_v3_near(fn_curve_derivative(c1, s - h), fn_curve_derivative(c1, s + h), 1e-4);
    }
    fn_curve_release(c0);
    fn_curve_release(c1);
}

static void check_partition_of_unity(const double *knots, uint32_t nknots, uint32_t p)
{
    uint32_t n = nknots - p - 1;
    double t0 = knots[p], t1 = knots[n];
    for (int k = 0; k <= 200; ++k) {
        double t = t0 + (t1 - t0) * k / 200.0, sum = 0.0;
        for (uint32_t i = 0; i < n; ++i) {
            double v = fn_bspline_basis(knots, nknots, p, i, t);
            assert_true(v >= -1e-15);
            sum += v;
        }
        assert_near(sum, 1.0, 1e-12);
    }
}

static void test_bspline_partition_of_unity(void **state)
{
    (void)state;
    double uniform[12];
    for (int i = 0; i < 12; ++i) {
        uniform[i] = i;
    }
    check_partition_of_unity(uniform, 12, 3);
    check_partition_of_unity(uniform, 12, 2);
    double nonuniform[] = {0, 0, 0, 0.5, 0.7, 0.7, 2.0, 3.5, 3.5, 3.5};
    check_partition_of_unity(nonuniform, 10, 2);
    double clamped[] = {0, 0, 0, 0, 1, 3, 3, 4, 4, 4, 4};
    check_partition_of_unity(clamped, 11, 3);
}

static void test_bspline_deboor_equals_basis_sum(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(9, 0);
    double knots[] = {0, 0.2, 0.5, 0.5, 1.1, 1.3, 2.0, 2.2, 3.0, 3.1};
    enum { P = 3, N = 6 };
    fn_vec3 pts[N];
    for (int i = 0; i < N; ++i) {
        pts[i] = rand_point(&r, 2.0f);
    }
    fn_curve *c = make("bspline", pts, N, P, knots, NULL, false);
    double t0, t1;
    fn_curve_domain(c, &t0, &t1);
    assert_near(t0, knots[P], 0.0);
    assert_near(t1, knots[N], 0.0);
    for (int k = 0; k <= 100; ++k) {
        double t = t0 + (t1 - t0) * k / 100.0;
        fn_vec3 s = fn_v3(0, 0, 0);
        for (uint32_t i = 0; i < N; ++i) {
            s = fn_add(s, fn_scale(pts[i], (float)fn_bspline_basis(knots, 10, P, i, t)));
        }
        assert_v3_near(fn_curve_eval(c, t), s, 1e-5);
        if (k > 0 && k < 100) {
            double h = 1e-5;
            fn_vec3 fd = fn_scale(fn_sub(fn_curve_eval(c, t + h), fn_curve_eval(c, t - h)), (float)(0.5 / h));
            assert_v3_near(fn_curve_derivative(c, t), fd, 0.05);
        }
    }
    fn_curve_release(c);
}

/* The uniform cubic B-spline at a knot is (P0 + 4 P1 + P2) / 6. */
static void test_uniform_cubic_at_knots(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(10, 0);
    fn_vec3 p[7];
    for (int i = 0; i < 7; ++i) {
        p[i] = rand_point(&r, 1.0f);
    }
    fn_curve *c = make("bspline", p, 7, 3, NULL, NULL, false);
    for (int j = 0; j + 2 < 7; ++j) {
        fn_vec3 expect = fn_scale(fn_add(fn_add(p[j], fn_scale(p[j + 1], 4.0f)), p[j + 2]), 1.0f / 6.0f);
        assert_v3_near(fn_curve_eval(c, 3.0 + j), expect, 1e-6);
    }
    fn_curve_release(c);
}

/* A clamped B-spline with degree + 1 points is the Bezier curve of those points. */
static void test_clamped_bspline_is_bezier(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(11, 0);
    for (uint32_t p = 1; p <= 6; ++p) {
        fn_vec3 b[7];
        for (uint32_t i = 0; i <= p; ++i) {
            b[i] = rand_point(&r, 1.0f);
        }
        fn_curve *c = make("bspline", b, p + 1, p, NULL, NULL, true);
        for (int k = 0; k <= 20; ++k) {
            assert_v3_near(fn_curve_eval(c, k / 20.0), fn_bezier_decasteljau(b, p, k / 20.0), 1e-5);
            assert_v3_near(fn_curve_derivative(c, k / 20.0), fn_bezier_derivative(b, p, 1, k / 20.0), 1e-4);
        }
        fn_curve_release(c);
    }
}

/* The nine-point quadratic NURBS circle: exact radius, tangent perpendicular to the radius. */
static void test_nurbs_exact_circle(void **state)
{
    (void)state;
    const double w = sqrt(0.5);
    fn_vec3 p[9] = {{1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {-1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {0, -1, 0}, {1, -1, 0},
                    {1, 0, 0}};
    double weights[9] = {1, w, 1, w, 1, w, 1, w, 1};
    double knots[12] = {0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1};
    fn_curve *c = make("nurbs", p, 9, 2, knots, weights, false);
    double max_err = 0.0;
    for (int k = 0; k <= 1000; ++k) {
        double t = k / 1000.0;
        fn_vec3 x = fn_curve_eval(c, t), d = fn_curve_derivative(c, t);
        max_err = fmax(max_err, fabs(fn_length(x) - 1.0));
        assert_near(x.z, 0.0, 0.0);
        assert_near(fn_dot(x, d) / fn_length(d), 0.0, 1e-5);
    }
    assert_true(max_err < 1e-6);
    /* the same points as a plain B-spline are not on the circle, so the weights matter */
    fn_curve *plain = make("bspline", p, 9, 2, knots, NULL, false);
    assert_true(fabs(fn_length(fn_curve_eval(plain, 0.125)) - 1.0) > 0.01);
    /* NURBS with unit weights is that B-spline */
    fn_curve *unit = make("nurbs", p, 9, 2, knots, NULL, false);
    for (int k = 0; k <= 50; ++k) {
        assert_v3_near(fn_curve_eval(unit, k / 50.0), fn_curve_eval(plain, k / 50.0), 1e-6);
    }
    fn_curve_release(unit);
    fn_curve_release(plain);
    fn_curve_release(c);
}

static void expect_error(fn_curve_desc d, const char *fragment)
{
    fn_curve *c = NULL;
    assert_int_not_equal(fn_curve_create(ctx, &d, &c), FN_OK);
    assert_null(c);
    if (!strstr(fn_context_error(ctx), fragment)) {
        fail_msg("message '%s' lacks '%s'", fn_context_error(ctx), fragment);
    }
}

static void test_bad_descriptions(void **state)
{
    (void)state;
    fn_vec3 p[5] = {{0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {3, 0, 0}, {4, 0, 0}};
    double dec[] = {0, 0, 0, 0, 2, 1, 3, 3, 3};
    double neg[] = {1, 1, -1, 1, 1};
    expect_error((fn_curve_desc){.kind = "spline", .points = p, .npoints = 5}, "unknown curve kind");
    expect_error((fn_curve_desc){.kind = "bezier", .points = p, .npoints = 5, .degree = 3}, "needs 4 points");
    expect_error((fn_curve_desc){.kind = "piecewise-bezier", .points = p, .npoints = 5, .degree = 3},
                 "segments * 3 + 1");
    expect_error((fn_curve_desc){.kind = "bspline", .points = p, .npoints = 5, .degree = 3, .knots = dec},
                 "knot 5 (1) is less than knot 4");
    expect_error((fn_curve_desc){.kind = "nurbs", .points = p, .npoints = 5, .degree = 2, .weights = neg},
                 "weight 2");
    expect_error((fn_curve_desc){.kind = "bspline", .points = p, .npoints = 3, .degree = 3}, "at least 4 points");
}

/* A tube around a helix: counts, radius, and every edge shared by two faces in opposite directions. */
static void test_tube(void **state)
{
    (void)state;
    fn_vec3 p[7];
    for (int i = 0; i < 7; ++i) {
        p[i] = fn_v3(cosf(i * 1.1f), sinf(i * 1.1f), 0.3f * i);
    }
    fn_curve *c = make("bspline", p, 7, 3, NULL, NULL, true);
    fn_mesh *m = NULL;
    const uint32_t seg = 40, sides = 7;
    assert_int_equal(fn_curve_tube(c, 0.05f, seg, sides, &m), FN_OK);
    assert_int_equal(m->nvertices, (seg + 1) * sides + 2);
    assert_int_equal(m->nfaces, seg * sides + 2 * sides);
    for (uint32_t i = 0; i <= seg; ++i) {
        fn_vec3 x = fn_curve_eval(c, 4.0 * i / seg);
        for (uint32_t j = 0; j < sides; ++j) {
            assert_near(dist(m->positions[i * sides + j], x), 0.05, 1e-5);
        }
    }
    /* directed edges: each appears once and its reverse once */
    uint32_t nv = m->nvertices;
    uint8_t *seen = calloc((size_t)nv * nv, 1);
    for (uint32_t f = 0; f < m->nfaces; ++f) {
        uint32_t k = fn_mesh_face_size(m, f);
        for (uint32_t e = 0; e < k; ++e) {
            uint32_t a = fn_mesh_face(m, f)[e], b = fn_mesh_face(m, f)[(e + 1) % k];
            assert_int_equal(seen[(size_t)a * nv + b], 0);
            seen[(size_t)a * nv + b] = 1;
        }
    }
    for (uint32_t a = 0; a < nv; ++a) {
        for (uint32_t b = 0; b < nv; ++b) {
            assert_int_equal(seen[(size_t)a * nv + b], seen[(size_t)b * nv + a]);
        }
    }
    free(seen);
    /* outward: the first quad's normal points away from the curve */
    const uint32_t *q = fn_mesh_face(m, 0);
    fn_vec3 n = fn_cross(fn_sub(m->positions[q[1]], m->positions[q[0]]), fn_sub(m->positions[q[3]], m->positions[q[0]]));
    assert_true(fn_dot(n, fn_sub(m->positions[q[0]], fn_curve_eval(c, 0.0))) > 0.0f);
    fn_mesh_release(m);
    assert_int_not_equal(fn_curve_tube(c, -1.0f, seg, sides, &m), FN_OK);
    assert_non_null(strstr(fn_context_error(ctx), "radius"));
    fn_curve_release(c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_endpoints_interpolated),
        cmocka_unit_test(test_cubic_end_tangents),
        cmocka_unit_test(test_derivative_matches_difference),
        cmocka_unit_test(test_bernstein_equals_decasteljau),
        cmocka_unit_test(test_affine_invariance),
        cmocka_unit_test(test_convex_hull),
        cmocka_unit_test(test_split),
        cmocka_unit_test(test_piecewise_joins),
        cmocka_unit_test(test_bspline_partition_of_unity),
        cmocka_unit_test(test_bspline_deboor_equals_basis_sum),
        cmocka_unit_test(test_uniform_cubic_at_knots),
        cmocka_unit_test(test_clamped_bspline_is_bezier),
        cmocka_unit_test(test_nurbs_exact_circle),
        cmocka_unit_test(test_bad_descriptions),
        cmocka_unit_test(test_tube),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
