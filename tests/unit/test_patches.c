/* Unit tests: tensor-product Bezier patches and the Utah teapot's tessellation. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fn_curve.h"
#include "fn_geometry.h"
#include "fn_patch.h"
#include "test_geom.h"

static fn_patches *teapot(void)
{
    fn_patches *s = NULL;
    if (fn_patches_read(ctx, FN_SCENES_DIR "/teapot.bpt", &s) != FN_OK) {
        fail_msg("teapot: %s", fn_context_error(ctx));
    }
    return s;
}

static void test_corners_interpolate(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(20, 0);
    const uint32_t degrees[][2] = {{3, 3}, {2, 5}, {1, 1}, {4, 2}};
    for (size_t k = 0; k < 4; ++k) {
        uint32_t du = degrees[k][0], dv = degrees[k][1], w = du + 1;
        fn_vec3 p[81];
        for (uint32_t i = 0; i < (du + 1) * (dv + 1); ++i) {
            p[i] = rand_point(&r, 3.0f);
        }
        assert_v3_near(fn_patch_evaluate(p, du, dv, 0, 0).p, p[0], 1e-6);
        assert_v3_near(fn_patch_evaluate(p, du, dv, 1, 0).p, p[du], 1e-5);
        assert_v3_near(fn_patch_evaluate(p, du, dv, 0, 1).p, p[dv * w], 1e-5);
        assert_v3_near(fn_patch_evaluate(p, du, dv, 1, 1).p, p[dv * w + du], 1e-5);
        /* the edges are the Bezier curves of the boundary rows and columns */
        fn_vec3 col[9];
        for (uint32_t i = 0; i <= dv; ++i) {
            col[i] = p[i * w + du];
        }
        for (int j = 0; j <= 10; ++j) {
            assert_v3_near(fn_patch_evaluate(p, du, dv, j / 10.0, 0).p, fn_bezier_decasteljau(p, du, j / 10.0), 1e-5);
            assert_v3_near(fn_patch_evaluate(p, du, dv, 1, j / 10.0).p, fn_bezier_decasteljau(col, dv, j / 10.0),
                           1e-5);
        }
    }
}

/* Separable de Casteljau equals the tensor-product Bernstein sum. */
static void test_equals_bernstein_sum(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(21, 0);
    fn_vec3 p[16];
    for (int i = 0; i < 16; ++i) {
        p[i] = rand_point(&r, 2.0f);
    }
    for (int k = 0; k < 100; ++k) {
        double u = fn_rng_double(&r), v = fn_rng_double(&r);
        fn_vec3 s = fn_v3(0, 0, 0);
        for (uint32_t i = 0; i < 4; ++i) {
            for (uint32_t j = 0; j < 4; ++j) {
                s = fn_add(s, fn_scale(p[i * 4 + j], (float)(fn_bernstein(3, i, v) * fn_bernstein(3, j, u))));
            }
        }
        assert_v3_near(fn_patch_evaluate(p, 3, 3, u, v).p, s, 1e-5);
    }
}

/* Partial derivatives and the normal against central differences of the surface. */
static void test_normals_match_differences(void **state)
{
    (void)state;
    fn_rng r = fn_rng_seeded(22, 0);
    fn_patches *tp = teapot();
    for (uint32_t pi = 0; pi < fn_patches_count(tp); ++pi) {
        uint32_t du, dv;
        const fn_vec3 *p = fn_patches_get(tp, pi, &du, &dv);
        for (int k = 0; k < 20; ++k) {
            double u = 0.05 + 0.9 * fn_rng_double(&r), v = 0.05 + 0.9 * fn_rng_double(&r), h = 1e-3;
            fn_patch_point pp = fn_patch_evaluate(p, du, dv, u, v);
            fn_vec3 fu = fn_scale(fn_sub(fn_patch_evaluate(p, du, dv, u + h, v).p, fn_patch_evaluate(p, du, dv, u - h, v).p),
                                  (float)(0.5 / h));
            fn_vec3 fv = fn_scale(fn_sub(fn_patch_evaluate(p, du, dv, u, v + h).p, fn_patch_evaluate(p, du, dv, u, v - h).p),
                                  (float)(0.5 / h));
            assert_v3_near(pp.dpdu, fu, 2e-3);
            assert_v3_near(pp.dpdv, fv, 2e-3);
            fn_vec3 fn_ = fn_normalize(fn_cross(fu, fv));
            assert_true(fn_dot(pp.n, fn_) > 0.9999f);
            assert_near(fn_length(pp.n), 1.0, 1e-6);
        }
    }
    fn_patches_release(tp);
}

/* At the teapot's poles dP/du vanishes; the normal there is the limit of the normals nearby. */
static void test_pole_normals_are_limits(void **state)
{
    (void)state;
    fn_patches *tp = teapot();
    int poles = 0;
    for (uint32_t pi = 0; pi < fn_patches_count(tp); ++pi) {
        uint32_t du, dv;
        const fn_vec3 *p = fn_patches_get(tp, pi, &du, &dv);
        fn_patch_point a = fn_patch_evaluate(p, du, dv, 0.3, 0.0);
        if (fn_length(a.dpdu) > 1e-6f) {
            continue;
        }
        poles++;
        for (int k = 0; k <= 10; ++k) {
            double u = k / 10.0;
            fn_patch_point at = fn_patch_evaluate(p, du, dv, u, 0.0), near = fn_patch_evaluate(p, du, dv, u, 1e-4);
            assert_near(fn_length(at.n), 1.0, 1e-6);
            assert_true(fn_dot(at.n, near.n) > 0.9999f);
        }
    }
    assert_int_equal(poles, 8); /* four lid-top and four bottom patches */
    fn_patches_release(tp);
}

static void test_teapot_tessellation_counts(void **state)
{
    (void)state;
    fn_patches *tp = teapot();
    assert_int_equal(fn_patches_count(tp), 32);
    const uint32_t rates[] = {1, 4, 8, 13};
    for (size_t k = 0; k < 4; ++k) {
        uint32_t n = rates[k];
        fn_mesh *m = NULL;
        assert_int_equal(fn_patches_tessellate(tp, n, &m), FN_OK);
        assert_int_equal(m->nfaces, 2 * n * n * 32);
        assert_true(fn_mesh_is_triangles(m));
        assert_int_equal(m->nvertices, (n + 1) * (n + 1) * 32);
        assert_non_null(m->normals);
        /* the quads beside the 8 collapsed rows have a zero-area half: n each, and no others */
        uint32_t zero = 0;
        for (uint32_t f = 0; f < m->nfaces; ++f) {
            const uint32_t *t = fn_mesh_face(m, f);
            fn_triangle tri = {m->positions[t[0]], m->positions[t[1]], m->positions[t[2]]};
            zero += !(fn_triangle_area(&tri) > 0.0f);
        }
        if (n > 1) { /* at n = 1 some coarse quads' corners are collinear as well */
            assert_int_equal(zero, 8 * n);
        }
        fn_mesh_release(m);
    }
    fn_mesh *m = NULL;
    assert_int_not_equal(fn_patches_tessellate(tp, 0, &m), FN_OK);
    assert_null(m);
    fn_patches_release(tp);
}

/* Windings follow the normals, the surface faces outwards (positive signed volume), and the
 * volume converges with the rate. */
static void test_teapot_orientation_and_volume(void **state)
{
    (void)state;
    fn_patches *tp = teapot();
    double vol[3];
    const uint32_t rates[] = {8, 16, 32};
    for (int k = 0; k < 3; ++k) {
        fn_mesh *m = NULL;
        assert_int_equal(fn_patches_tessellate(tp, rates[k], &m), FN_OK);
        double v = 0.0;
        uint32_t checked = 0;
        for (uint32_t f = 0; f < m->nfaces; ++f) {
            const uint32_t *t = fn_mesh_face(m, f);
            fn_vec3 a = m->positions[t[0]], b = m->positions[t[1]], c = m->positions[t[2]];
            fn_vec3 n = fn_cross(fn_sub(b, a), fn_sub(c, a));
            v += fn_dot(a, fn_cross(b, c)) / 6.0;
            if (fn_length(n) > 1e-6f) {
                fn_vec3 sum = fn_add(fn_add(m->normals[t[0]], m->normals[t[1]]), m->normals[t[2]]);
                assert_true(fn_dot(fn_normalize(n), fn_normalize(sum)) > 0.5f);
                checked++;
            }
        }
        assert_true(checked > m->nfaces * 9 / 10);
        vol[k] = v;
        fn_mesh_release(m);
    }
    assert_true(vol[0] > 0.0);
    assert_true(fabs(vol[2] - vol[1]) < 0.3 * fabs(vol[1] - vol[0]) + 1e-6);
    fn_patches_release(tp);
}

/* Neighbouring teapot patches share their boundary curves, so the tessellation has no cracks there. */
static void test_teapot_shared_boundaries(void **state)
{
    (void)state;
    fn_patches *tp = teapot();
    uint32_t du, dv;
    const fn_vec3 *p0 = fn_patches_get(tp, 0, &du, &dv), *p1 = fn_patches_get(tp, 1, &du, &dv);
    for (int k = 0; k <= 16; ++k) {
        double v = k / 16.0;
        assert_v3_near(fn_patch_evaluate(p0, 3, 3, 1.0, v).p, fn_patch_evaluate(p1, 3, 3, 0.0, v).p, 1e-6);
    }
    fn_patches_release(tp);
}

static void expect_read_error(const char *text, const char *fragment)
{
    char path[512];
    snprintf(path, sizeof path, "%s/bad-patches.bpt", FN_TEST_TMP_DIR);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    fn_patches *s = NULL;
    assert_int_equal(fn_patches_read(ctx, path, &s), FN_ERROR_INPUT);
    assert_null(s);
    if (!strstr(fn_context_error(ctx), fragment)) {
        fail_msg("message '%s' lacks '%s'", fn_context_error(ctx), fragment);
    }
    remove(path);
}

static void test_read_errors(void **state)
{
    (void)state;
    expect_read_error("# one bilinear patch, one point short\n1\n1 1\n0 0 0\n1 0 0\n0 1 0\n",
                      "bad-patches.bpt:6: unexpected end of file, expected a coordinate");
    expect_read_error("1\n1 9\n", "bad-patches.bpt:2: a degree 9 is not an integer in [1, 8]");
    expect_read_error("1\n1 1\n0 0 0 1 0 0 0 1 0 1 1 x\n", "bad-patches.bpt:3: 'x' is not a finite number");
    expect_read_error("1\n1 1\n0 0 0 1 0 0 0 1 0 1 1 0\n7\n", "bad-patches.bpt:4: text after the 1 patches");
    fn_patches *s = NULL;
    assert_int_equal(fn_patches_read(ctx, "/nonexistent/teapot.bpt", &s), FN_ERROR_IO);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_corners_interpolate),
        cmocka_unit_test(test_equals_bernstein_sum),
        cmocka_unit_test(test_normals_match_differences),
        cmocka_unit_test(test_pole_normals_are_limits),
        cmocka_unit_test(test_teapot_tessellation_counts),
        cmocka_unit_test(test_teapot_orientation_and_volume),
        cmocka_unit_test(test_teapot_shared_boundaries),
        cmocka_unit_test(test_read_errors),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
