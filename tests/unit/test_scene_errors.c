/* Scene loading: every kind of bad input fails with a message naming the file and the line,
 * field or value; good scenes load with the expected contents. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <string.h>

#include "fn_scene.h"

typedef struct bad_case {
    const char *file;
    fn_status status;
    const char *message; /* must appear in the error, right after the file name */
    const char *detail;  /* must appear too, anywhere (NULL: nothing more) */
} bad_case;

static const bad_case bad_cases[] = {
    {"bad-malformed.json", FN_ERROR_INPUT, ":6:9: malformed JSON", NULL},
    {"bad-wrong-type.json", FN_ERROR_INPUT, ": camera.fov: expected a number", NULL},
    {"bad-unknown-key.json", FN_ERROR_INPUT, ": shapes[0].colour: unknown key", NULL},
    {"bad-missing-mesh.json", FN_ERROR_IO, ": shapes[0].file: cannot open mesh", NULL},
    {"bad-unreadable-mesh.json", FN_ERROR_INPUT, ": shapes[0].file: mesh '", "garbage.ply': PLY vertex 0: property 'x' is missing or not a number"},
    {"bad-mesh-no-triangles.json", FN_ERROR_INPUT, ": shapes[0].file: mesh", "lines-only.obj' has no triangles"},
    {"bad-mesh-nan.json", FN_ERROR_INPUT, ": shapes[0].file: mesh",
     "nan-vertex.obj': vertex 0 of mesh 0 is not finite"},
    {"bad-mesh-inf.json", FN_ERROR_INPUT, ": shapes[0].file: mesh",
     "inf-vertex.ply': vertex 1 of mesh 0 is not finite"},
    {"bad-json-overflow.json", FN_ERROR_INPUT, ":1:44: malformed JSON: real number overflow", NULL},
    {"bad-camera-eye-target.json", FN_ERROR_INPUT, ": camera: eye and target are the same point", NULL},
    {"bad-camera-up-parallel.json", FN_ERROR_INPUT, ": camera: up is parallel to the view direction", NULL},
    {"bad-spp-zero.json", FN_ERROR_INPUT, ": render.spp: 0 is outside [1, ", NULL},
    {"bad-spp-negative.json", FN_ERROR_INPUT, ": render.spp: -4 is outside [1, ", NULL},
    {"bad-size-zero.json", FN_ERROR_INPUT, ": camera.width: 0 is outside [1, 65536]", NULL},
    {"bad-size-negative.json", FN_ERROR_INPUT, ": camera.height: -8 is outside [1, 65536]", NULL},
    {"bad-unknown-material.json", FN_ERROR_INPUT, ": shapes[0].material: no material of that name: gold", NULL},
    {"bad-format-version.json", FN_ERROR_INPUT, ": format: version 7 is not supported", NULL},
    {"bad-albedo-range.json", FN_ERROR_INPUT, ": materials.white.albedo: (0.5, 1.5, 0.5) must lie in [0, 1]", NULL},
    {"bad-degenerate-inline.json", FN_ERROR_INPUT, ": shapes[0]: degenerate (zero-area) triangle", NULL},
    {"bad-csg-open-mesh.json", FN_ERROR_INPUT, ": shapes[1].a: mesh solid: the mesh is not closed (4 boundary",
     NULL},
};

static void test_bad_scenes_fail_with_named_messages(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; ++i) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", FN_TEST_DATA_DIR, bad_cases[i].file);
        fn_context *ctx = fn_context_create();
        fn_scene *scene = (fn_scene *)0x1;
        fn_status st = fn_scene_load(ctx, path, &scene);
        const char *msg = fn_context_error(ctx);
        char want[1200];
        snprintf(want, sizeof want, "%s%s", path, bad_cases[i].message);
        const char *detail = bad_cases[i].detail;
        if (st != bad_cases[i].status || scene != NULL || strstr(msg, want) == NULL ||
            (detail && strstr(msg, detail) == NULL)) {
            print_error("%s: status %d (want %d), message '%s', wanted '%s' and '%s'\n", bad_cases[i].file, st,
                        bad_cases[i].status, msg, want, detail ? detail : "");
            fail();
        }
        fn_context_release(ctx);
    }
}

typedef struct warnings {
    int count;
    char last[1024];
} warnings;

static void collect(void *user, const char *message)
{
    warnings *w = user;
    w->count++;
    snprintf(w->last, sizeof w->last, "%s", message);
}

static void test_degenerate_mesh_triangles_dropped_with_count(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    warnings w = {0, ""};
    fn_context_set_warning_sink(ctx, collect, &w);
    fn_scene *scene;
    assert_int_equal(fn_scene_load(ctx, FN_TEST_DATA_DIR "/good-small.json", &scene), FN_OK);
    assert_int_equal(w.count, 1);
    assert_non_null(strstr(w.last, "dropped 2 degenerate (zero-area) triangles of 4"));
    assert_non_null(strstr(w.last, "good-small.json: shapes[1].file"));
    /* one inline triangle, then the two good mesh triangles in file order */
    assert_int_equal(fn_scene_prims(scene)->ntriangles, 3);
    assert_int_equal(fn_scene_settings_get(scene)->spp, 2);
    assert_int_equal(fn_scene_emitter_count(scene), 1);
    fn_scene_release(scene);
    fn_context_release(ctx);
}

static void test_cornell_box_loads(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_scene *scene;
    assert_int_equal(fn_scene_load(ctx, FN_SCENES_DIR "/cornell-box.json", &scene), FN_OK);
    const fn_prims *p = fn_scene_prims(scene);
    /* six quads (two triangles each) and two blocks of five quads */
    assert_int_equal(p->ntriangles, 6 * 2 + 2 * 5 * 2);
    assert_int_equal(p->nspheres, 0);
    /* the light: 130 x 105 mm, two triangles */
    assert_int_equal(fn_scene_emitter_count(scene), 2);
    assert_float_equal(fn_scene_emitter_area(scene), 130.0f * 105.0f, 1e-2f);
    const fn_camera *cam = fn_scene_camera(scene);
    assert_int_equal(cam->width, 256);
    assert_float_equal(cam->vfov_degrees, 39.3077f, 1e-5f);
    assert_int_equal(strlen(fn_scene_hash(scene)), 64);
    /* the light faces down */
    fn_light_sample ls;
    const fn_light_set *lights = fn_scene_lights(scene);
    assert_true(fn_light_set_sample(lights, fn_v3(278, 100, 279), 0.3f, 0.5f, 0.5f, &ls));
    assert_int_equal(fn_light_set_count(lights), 1); /* the quad light: its two triangles as one */
    assert_float_equal(ls.n.y, -1.0f, 1e-6f);
    assert_float_equal(ls.p.y, 548.7f, 1e-3f);
    fn_scene_release(scene);
    fn_context_release(ctx);
}

static void test_release_accepts_null(void **state)
{
    (void)state;
    fn_scene_release(NULL);
    fn_context_release(NULL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_scenes_fail_with_named_messages),
        cmocka_unit_test(test_degenerate_mesh_triangles_dropped_with_count),
        cmocka_unit_test(test_cornell_box_loads),
        cmocka_unit_test(test_release_accepts_null),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
