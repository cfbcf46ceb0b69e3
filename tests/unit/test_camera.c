/* Unit tests: the pinhole camera's validation, basis and primary rays. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <float.h>
#include <math.h>
#include <string.h>

#include "fn_camera.h"
#include "fn_context.h"
#include "test_asserts.h"

#define TEST_PI 3.14159265358979323846
#define CORNELL_FOV 39.3077f

static const fn_vec3 cb_eye = {278, 273, -800}, cb_target = {278, 273, 0}, cb_up = {0, 1, 0};

static int setup_ctx(void **state)
{
    *state = fn_context_create();
    return *state ? 0 : -1;
}

static int teardown_ctx(void **state)
{
    fn_context_release(*state);
    return 0;
}

static void init_ok(fn_context *ctx, fn_camera *cam, fn_vec3 eye, fn_vec3 target, fn_vec3 up, float fov,
                    uint32_t w, uint32_t h)
{
    fn_status st = fn_camera_init(ctx, cam, eye, target, up, fov, w, h);
    if (st != FN_OK) {
        fail_msg("fn_camera_init failed: %s", fn_context_error(ctx));
    }
}

/* Length in double, so that only the camera's rounding is measured. */
static double len_d(fn_vec3 a) { return sqrt((double)a.x * a.x + (double)a.y * a.y + (double)a.z * a.z); }

/* Angle in degrees between two directions, in double. */
static double angle_deg(fn_vec3 a, fn_vec3 b)
{
    double cx = (double)a.y * b.z - (double)a.z * b.y, cy = (double)a.z * b.x - (double)a.x * b.z,
           cz = (double)a.x * b.y - (double)a.y * b.x;
    double d = (double)a.x * b.x + (double)a.y * b.y + (double)a.z * b.z;
    return atan2(sqrt(cx * cx + cy * cy + cz * cz), d) * 180.0 / TEST_PI;
}

/* ---- validation ---- */

typedef struct bad_case {
    const char *what;
    fn_vec3 eye, target, up;
    float fov;
    uint32_t w, h;
} bad_case;

static void test_init_rejects(void **state)
{
    fn_context *ctx = *state;
    const fn_vec3 E = cb_eye, T = cb_target, U = cb_up;
    const bad_case cases[] = {
        {"eye == target", E, E, U, 40, 256, 256},
        {"eye == target (origin)", {0, 0, 0}, {0, 0, 0}, U, 40, 256, 256},
        {"zero up", E, T, {0, 0, 0}, 40, 256, 256},
        {"negative zero up", E, T, {-0.0f, 0, -0.0f}, 40, 256, 256},
        {"up parallel to view", E, T, {0, 0, 1}, 40, 256, 256},
        {"up anti-parallel to view", E, T, {0, 0, -3}, 40, 256, 256},
        {"up parallel, oblique view", {0, 0, 0}, {1, 2, 3}, {2, 4, 6}, 40, 256, 256},
        {"up 1e-12 rad off the view", E, T, {0, 1e-12f, 1}, 40, 256, 256},
        {"fov 0", E, T, U, 0.0f, 256, 256},
        {"fov -0", E, T, U, -0.0f, 256, 256},
        {"fov negative", E, T, U, -30.0f, 256, 256},
        {"fov 180", E, T, U, 180.0f, 256, 256},
        {"fov > 180", E, T, U, 270.0f, 256, 256},
        {"fov NaN", E, T, U, NAN, 256, 256},
        {"fov +inf", E, T, U, INFINITY, 256, 256},
        {"fov -inf", E, T, U, -INFINITY, 256, 256},
        {"zero width", E, T, U, 40, 0, 256},
        {"zero height", E, T, U, 40, 256, 0},
        {"zero size", E, T, U, 40, 0, 0},
        {"eye NaN", {NAN, 273, -800}, T, U, 40, 256, 256},
        {"eye inf", {278, INFINITY, -800}, T, U, 40, 256, 256},
        {"target NaN", E, {278, 273, NAN}, U, 40, 256, 256},
        {"target -inf", E, {-INFINITY, 273, 0}, U, 40, 256, 256},
        {"up NaN", E, T, {0, NAN, 0}, 40, 256, 256},
        {"up inf", E, T, {0, INFINITY, 0}, 40, 256, 256},
        {"up inf on the view axis", E, T, {0, 1, INFINITY}, 40, 256, 256},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        const bad_case *c = &cases[i];
        fn_context_clear_error(ctx);
        fn_camera cam;
        memset(&cam, 0, sizeof cam);
        fn_status st = fn_camera_init(ctx, &cam, c->eye, c->target, c->up, c->fov, c->w, c->h);
        if (st != FN_ERROR_INPUT) {
            fail_msg("case '%s': status %d, expected FN_ERROR_INPUT", c->what, (int)st);
        }
        if (fn_context_status(ctx) != FN_ERROR_INPUT) {
            fail_msg("case '%s': context status %d", c->what, (int)fn_context_status(ctx));
        }
        const char *msg = fn_context_error(ctx);
        if (msg == NULL || msg[0] == '\0') {
            fail_msg("case '%s': empty error message", c->what);
        }
    }
}

static void test_init_accepts(void **state)
{
    fn_context *ctx = *state;
    fn_camera cam;
    fn_context_clear_error(ctx);
    init_ok(ctx, &cam, cb_eye, cb_target, cb_up, CORNELL_FOV, 256, 256);
    assert_int_equal(fn_context_status(ctx), FN_OK);
    /* Extremes of the open range, tiny images, up nearly (0.57 degrees) off the view. */
    init_ok(ctx, &cam, cb_eye, cb_target, cb_up, 0.01f, 1, 1);
    init_ok(ctx, &cam, cb_eye, cb_target, cb_up, 179.9f, 1, 10000);
    init_ok(ctx, &cam, cb_eye, cb_target, fn_v3(0, 0.01f, 1), 60, 64, 64);
    assert_v3_near(cam.right, fn_v3(-1, 0, 0), 1e-6);
    assert_v3_near(cam.true_up, fn_v3(0, 1, 0), 1e-6);
    /* The inputs are kept as given. */
    init_ok(ctx, &cam, cb_eye, cb_target, fn_v3(0, 5, 0), CORNELL_FOV, 320, 240);
    assert_v3_near(cam.eye, cb_eye, 0.0);
    assert_v3_near(cam.target, cb_target, 0.0);
    assert_v3_near(cam.up, fn_v3(0, 5, 0), 0.0);
    assert_feq(cam.vfov_degrees, CORNELL_FOV);
    assert_int_equal(cam.width, 320);
    assert_int_equal(cam.height, 240);
}

static void test_init_extreme_magnitudes(void **state)
{
    /* Finite, non-degenerate inputs whose squared lengths overflow or underflow a float. */
    fn_context *ctx = *state;
    const struct {
        const char *what;
        fn_vec3 target, up;
    } cases[] = {
        {"view length 1e20", {0, 0, 1e20f}, {0, 1, 0}},
        {"view length 1e-22", {0, 0, 1e-22f}, {0, 1, 0}},
        {"up length 1e20", {0, 0, 5}, {0, 1e20f, 0}},
        {"up length 1e-24", {0, 0, 5}, {0, 1e-24f, 0}},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        fn_camera cam;
        fn_context_clear_error(ctx);
        fn_status st = fn_camera_init(ctx, &cam, fn_v3(0, 0, 0), cases[i].target, cases[i].up, 40, 64, 64);
        if (st != FN_OK) {
            fail_msg("case '%s' rejected: %s", cases[i].what, fn_context_error(ctx));
        }
        if (!(fabs(len_d(cam.forward) - 1.0) < 1e-6 && fabs(len_d(cam.true_up) - 1.0) < 1e-6)) {
            fail_msg("case '%s': |forward| = %.9g, |true_up| = %.9g", cases[i].what, len_d(cam.forward),
                     len_d(cam.true_up));
        }
        assert_v3_near(cam.right, fn_v3(-1, 0, 0), 1e-6);
    }
}

/* ---- basis ---- */

static void test_cornell_basis(void **state)
{
    fn_context *ctx = *state;
    fn_camera cam;
    init_ok(ctx, &cam, cb_eye, cb_target, cb_up, CORNELL_FOV, 256, 256);
    assert_v3_near(cam.forward, fn_v3(0, 0, 1), 1e-7);
    assert_v3_near(cam.right, fn_v3(-1, 0, 0), 1e-7); /* forward x up */
    assert_v3_near(cam.true_up, fn_v3(0, 1, 0), 1e-7);
    assert_near(cam.tan_half_vfov, tan(CORNELL_FOV * TEST_PI / 360.0), 1e-7);
    /* A scaled, slanted up gives the same basis. */
    fn_camera c2;
    init_ok(ctx, &c2, cb_eye, cb_target, fn_v3(0, 3, -2), CORNELL_FOV, 256, 256);
    assert_v3_near(c2.right, cam.right, 1e-7);
    assert_v3_near(c2.true_up, cam.true_up, 1e-7);
}

static void test_oblique_basis(void **state)
{
    fn_context *ctx = *state;
    fn_camera cam;
    fn_vec3 eye = fn_v3(1, 2, 3), target = fn_v3(4, -2, 8), up = fn_v3(0.2f, 1, -0.1f);
    init_ok(ctx, &cam, eye, target, up, 50, 100, 80);
    fn_vec3 f = fn_normalize(fn_sub(target, eye));
    assert_v3_near(cam.forward, f, 1e-6);
    assert_v3_near(cam.right, fn_normalize(fn_cross(f, up)), 1e-6);
    assert_near(len_d(cam.right), 1.0, 1e-6);
    assert_near(len_d(cam.true_up), 1.0, 1e-6);
    assert_near(fn_dot(cam.right, cam.forward), 0.0, 1e-6);
    assert_near(fn_dot(cam.true_up, cam.forward), 0.0, 1e-6);
    assert_near(fn_dot(cam.true_up, cam.right), 0.0, 1e-6);
    assert_true(fn_dot(cam.true_up, up) > 0.0f);
    /* right x true_up = -forward: (right, up, -forward) is right-handed like x, y, z. */
    assert_v3_near(fn_cross(cam.right, cam.true_up), fn_neg(cam.forward), 1e-6);
    /* The image centre looks at the target. */
    fn_ray r = fn_camera_ray(&cam, 50, 40);
    assert_v3_near(r.dir, f, 1e-6);
    assert_v3_near(r.org, eye, 0.0);
}

/* ---- rays ---- */

static void test_cornell_rays(void **state)
{
    fn_context *ctx = *state;
    fn_camera cam;
    init_ok(ctx, &cam, cb_eye, cb_target, cb_up, CORNELL_FOV, 256, 256);
    const double half = CORNELL_FOV / 2.0, tan_half = tan(half * TEST_PI / 180.0);

    fn_ray c = fn_camera_ray(&cam, 128, 128);
    assert_v3_near(c.org, cb_eye, 0.0);
    assert_feq(c.tmin, 0.0f);
    assert_true(isinf(c.tmax) && c.tmax > 0);
    assert_feq(c.dir.x, 0.0f);
    assert_feq(c.dir.y, 0.0f);
    assert_near(c.dir.z, 1.0, 1e-7);

    /* Top-left corner: +x (right is -x) and +y, at tan(half) on both axes of a square image. */
    fn_ray tl = fn_camera_ray(&cam, 0, 0);
    assert_true(tl.dir.x > 0.0f && tl.dir.y > 0.0f && tl.dir.z > 0.0f);
    assert_near(tl.dir.x / tl.dir.z, tan_half, 4 * FLT_EPSILON * tan_half);
    assert_near(tl.dir.y / tl.dir.z, tan_half, 4 * FLT_EPSILON * tan_half);
    /* Bottom-right is its mirror image. */
    fn_ray br = fn_camera_ray(&cam, 256, 256);
    assert_true(br.dir.x < 0.0f && br.dir.y < 0.0f);
    assert_near(br.dir.x, -tl.dir.x, 1e-7);
    assert_near(br.dir.y, -tl.dir.y, 1e-7);
    /* Top-right and bottom-left. */
    fn_ray tr = fn_camera_ray(&cam, 256, 0), bl = fn_camera_ray(&cam, 0, 256);
    assert_true(tr.dir.x < 0.0f && tr.dir.y > 0.0f);
    assert_true(bl.dir.x > 0.0f && bl.dir.y < 0.0f);

    /* Edge midpoints make the half-fov angle with forward. */
    fn_ray top = fn_camera_ray(&cam, 128, 0), bottom = fn_camera_ray(&cam, 128, 256);
    fn_ray left = fn_camera_ray(&cam, 0, 128), right = fn_camera_ray(&cam, 256, 128);
    assert_feq(top.dir.x, 0.0f);
    assert_true(top.dir.y > 0.0f && bottom.dir.y < 0.0f);
    assert_true(left.dir.x > 0.0f && right.dir.x < 0.0f);
    assert_feq(left.dir.y, 0.0f);
    const double tol_deg = 1e-4;
    assert_near(angle_deg(top.dir, cam.forward), half, tol_deg);
    assert_near(angle_deg(bottom.dir, cam.forward), half, tol_deg);
    assert_near(angle_deg(left.dir, cam.forward), half, tol_deg);
    assert_near(angle_deg(right.dir, cam.forward), half, tol_deg);
    assert_near(angle_deg(top.dir, bottom.dir), CORNELL_FOV, 2 * tol_deg);
    assert_near(top.dir.y / top.dir.z, tan_half, 4 * FLT_EPSILON * tan_half);
    /* A quarter of the way down: tan is half of tan(half fov) (linear in the image plane). */
    fn_ray q = fn_camera_ray(&cam, 128, 64);
    assert_near(q.dir.y / q.dir.z, tan_half / 2, 4 * FLT_EPSILON * tan_half);
}

static void test_pixel_centres_symmetric_unit(void **state)
{
    fn_context *ctx = *state;
    fn_camera cam;
    init_ok(ctx, &cam, cb_eye, cb_target, cb_up, CORNELL_FOV, 256, 256);
    for (int j = 0; j < 256; ++j) {
        for (int i = 0; i < 256; ++i) {
            fn_vec3 d = fn_camera_ray(&cam, i + 0.5f, j + 0.5f).dir;
            fn_vec3 mx = fn_camera_ray(&cam, (255 - i) + 0.5f, j + 0.5f).dir;
            fn_vec3 my = fn_camera_ray(&cam, i + 0.5f, (255 - j) + 0.5f).dir;
            if (!(fabs(len_d(d) - 1.0) <= 2.5 * FLT_EPSILON)) {
                fail_msg("pixel (%d, %d): |dir| = %.9g", i, j, len_d(d));
            }
            if (!(d.x == -mx.x && d.y == mx.y && d.z == mx.z && d.x == my.x && d.y == -my.y && d.z == my.z)) {
                fail_msg("pixel (%d, %d) is not the mirror image of its partners", i, j);
            }
            /* Left half looks towards +x, top half towards +y. */
            if (!((i < 128) == (d.x > 0.0f) && (j < 128) == (d.y > 0.0f))) {
                fail_msg("pixel (%d, %d): direction (%g, %g, %g) has the wrong signs", i, j, (double)d.x,
                         (double)d.y, (double)d.z);
            }
        }
    }
}

static void test_non_square(void **state)
{
    fn_context *ctx = *state;
    const double half = CORNELL_FOV / 2.0, tan_half = tan(half * TEST_PI / 180.0);
    fn_camera cam;
    /* 320 x 240: the vertical fov is kept; the horizontal tangent grows by 4/3. */
    init_ok(ctx, &cam, cb_eye, cb_target, cb_up, CORNELL_FOV, 320, 240);
    fn_ray top = fn_camera_ray(&cam, 160, 0), left = fn_camera_ray(&cam, 0, 120);
    fn_ray centre = fn_camera_ray(&cam, 160, 120), corner = fn_camera_ray(&cam, 320, 240);
    assert_near(angle_deg(top.dir, cam.forward), half, 1e-4);
    assert_near(top.dir.y / top.dir.z, tan_half, 4 * FLT_EPSILON * tan_half);
    assert_near(left.dir.x / left.dir.z, tan_half * 4.0 / 3.0, 4 * FLT_EPSILON * tan_half);
    assert_near(angle_deg(left.dir, cam.forward), atan(tan_half * 4.0 / 3.0) * 180.0 / TEST_PI, 1e-4);
    assert_true(angle_deg(left.dir, cam.forward) > half + 5.0);
    assert_v3_near(centre.dir, fn_v3(0, 0, 1), 1e-7);
    assert_near(corner.dir.x / corner.dir.z, -tan_half * 4.0 / 3.0, 4 * FLT_EPSILON * tan_half);
    assert_near(corner.dir.y / corner.dir.z, -tan_half, 4 * FLT_EPSILON * tan_half);
    assert_near(len_d(corner.dir), 1.0, 2.5 * FLT_EPSILON);
    /* Pixel centres still mirror each other (to rounding: 320 is not a power of two). */
    for (int i = 0; i < 320; i += 7) {
        fn_vec3 a = fn_camera_ray(&cam, i + 0.5f, 3.5f).dir, b = fn_camera_ray(&cam, (319 - i) + 0.5f, 3.5f).dir;
        assert_near(a.x, -b.x, 2e-7);
        assert_near(a.y, b.y, 2e-7);
        assert_near(len_d(a), 1.0, 2.5 * FLT_EPSILON);
    }
    /* Portrait 240 x 320: same vertical fov, horizontal narrower by 3/4. */
    init_ok(ctx, &cam, cb_eye, cb_target, cb_up, CORNELL_FOV, 240, 320);
    top = fn_camera_ray(&cam, 120, 0);
    left = fn_camera_ray(&cam, 0, 160);
    assert_near(angle_deg(top.dir, cam.forward), half, 1e-4);
    assert_near(left.dir.x / left.dir.z, tan_half * 0.75, 4 * FLT_EPSILON * tan_half);
}

static void test_wide_and_narrow_fov(void **state)
{
    fn_context *ctx = *state;
    const float fovs[] = {1.0f, 90.0f, 150.0f};
    for (int k = 0; k < 3; ++k) {
        fn_camera cam;
        init_ok(ctx, &cam, fn_v3(0, 0, 0), fn_v3(0, 0, -1), fn_v3(0, 1, 0), fovs[k], 64, 64);
        /* Looking down -z: right = (-z) x y = +x. */
        assert_v3_near(cam.right, fn_v3(1, 0, 0), 1e-7);
        fn_ray top = fn_camera_ray(&cam, 32, 0), left = fn_camera_ray(&cam, 0, 32);
        assert_near(angle_deg(top.dir, cam.forward), fovs[k] / 2.0, 1e-4);
        assert_near(angle_deg(left.dir, cam.forward), fovs[k] / 2.0, 1e-4);
        assert_true(top.dir.y > 0.0f && left.dir.x < 0.0f);
        assert_near(len_d(top.dir), 1.0, 2.5 * FLT_EPSILON);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_init_rejects, setup_ctx, teardown_ctx),
        cmocka_unit_test_setup_teardown(test_init_accepts, setup_ctx, teardown_ctx),
        cmocka_unit_test_setup_teardown(test_init_extreme_magnitudes, setup_ctx, teardown_ctx),
        cmocka_unit_test_setup_teardown(test_cornell_basis, setup_ctx, teardown_ctx),
        cmocka_unit_test_setup_teardown(test_oblique_basis, setup_ctx, teardown_ctx),
        cmocka_unit_test_setup_teardown(test_cornell_rays, setup_ctx, teardown_ctx),
        cmocka_unit_test_setup_teardown(test_pixel_centres_symmetric_unit, setup_ctx, teardown_ctx),
        cmocka_unit_test_setup_teardown(test_non_square, setup_ctx, teardown_ctx),
        cmocka_unit_test_setup_teardown(test_wide_and_narrow_fov, setup_ctx, teardown_ctx),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
