/* Lights and textures: exact values. The spot light's attenuation against Cycles 3.4's formula,
 * the checker's parity against POV-Ray's pattern (negative coordinates included), image lookups at
 * texel centres and between them, sRGB decoding, power-proportional light choice (in a scene and in
 * a light set built alone), and the scene file's light, material and texture keys with their
 * errors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fn_implicit.h"
#include "fn_light_set.h"
#include "fn_sampling.h"
#include "fn_scene.h"
#include "fn_texture.h"
#include "image/oiio_bridge.h"
#include "test_support.h"

static void test_spot_attenuation(void **state)
{
    (void)state;
    fn_light_desc spot = {.kind = FN_LIGHT_SPOT, .direction = fn_v3(0, 0, -2), .intensity = fn_rgb3(4, 4, 4),
                          .spot_size = 60.0f, .spot_blend = 0.5f};
    /* on the axis: full intensity (cos = 1, past the fade) */
    assert_float_equal(fn_light_intensity(&spot, fn_v3(0, 0, -1)).r, 4.0f, 1e-6f);
    /* outside the 30-degree half angle: nothing */
    float a = 31.0f * FN_PI / 180.0f;
    assert_float_equal(fn_light_intensity(&spot, fn_v3(sinf(a), 0, -cosf(a))).r, 0.0f, 0.0f);
    /* inside the fade: I c smoothstep((c - cos_half) / ((1 - cos_half) blend)) */
    a = 28.0f * FN_PI / 180.0f;
    float c = cosf(a), cos_half = cosf(30.0f * FN_PI / 180.0f), t = (c - cos_half) / ((1.0f - cos_half) * 0.5f);
    float expected = 4.0f * c * t * t * (3.0f - 2.0f * t);
    assert_float_equal(fn_light_intensity(&spot, fn_v3(sinf(a), 0, -cosf(a))).r, expected, 1e-5f);
    /* past the fade the cosine alone remains */
    a = 5.0f * FN_PI / 180.0f;
    assert_float_equal(fn_light_intensity(&spot, fn_v3(0, sinf(a), -cosf(a))).g, 4.0f * cosf(a), 1e-5f);
    fn_light_desc point = {.kind = FN_LIGHT_POINT, .intensity = fn_rgb3(1, 2, 3)};
    assert_float_equal(fn_light_intensity(&point, fn_v3(0, 1, 0)).b, 3.0f, 0.0f);
}

static void test_checker(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_texture_desc d = {.kind = FN_TEXTURE_CHECKER, .colors = {{1, 1, 1}, {0.1f, 0.2f, 0.3f}}, .scale = 2.0f};
    fn_texture *t;
    assert_int_equal(fn_texture_create(ctx, &d, &t), FN_OK);
    /* POV-Ray: even floor sum -> first colour; cells are [2k, 2k + 2) */
    fn_texture_point at = {fn_v3(0.5f, 0.5f, 0.5f), 0, 0};
    assert_float_equal(fn_texture_eval(t, &at).r, 1.0f, 0.0f);
    at.p = fn_v3(2.5f, 0.5f, 0.5f);
    assert_float_equal(fn_texture_eval(t, &at).r, 0.1f, 0.0f);
    at.p = fn_v3(-0.5f, 0.5f, 0.5f); /* floor(-0.25) = -1: odd */
    assert_float_equal(fn_texture_eval(t, &at).r, 0.1f, 0.0f);
    at.p = fn_v3(-0.5f, -0.5f, 0.5f); /* -1 + -1 = -2: even */
    assert_float_equal(fn_texture_eval(t, &at).r, 1.0f, 0.0f);
    at.p = fn_v3(3e38f, -3e38f, 1e30f); /* huge coordinates: defined, no overflow */
    fn_rgb v = fn_texture_eval(t, &at);
    assert_true(v.r == 1.0f || v.r == 0.1f);
    assert_float_equal(fn_texture_max(t).g, 1.0f, 0.0f);
    fn_texture_release(t);
    d.colors[1] = fn_rgb3(1.5f, 0, 0);
    assert_int_equal(fn_texture_create(ctx, &d, &t), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "colors[1]"));
    d.colors[1] = fn_rgb3(0, 0, 0);
    d.scale = 0.0f;
    assert_int_equal(fn_texture_create(ctx, &d, &t), FN_ERROR_INPUT);
    fn_texture_release(NULL);
    fn_context_release(ctx);
}

static void write_image(const char *path, const char *format, int w, int h, const float *rgb)
{
    static const char *const names[] = {"R", "G", "B"};
    char err[256];
    assert_int_equal(fn_oiio_write(path, format, w, h, 3, names, rgb, NULL, NULL, 0, err, sizeof err), FN_OIIO_OK);
}

static void test_image_texture(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    /* 2 x 2, row 0 at the top: top row red-ish, bottom row green-ish */
    const float pixels[12] = {0.8f, 0, 0, 0.4f, 0, 0, 0, 0.6f, 0, 0, 0.2f, 0};
    const char *exr = FN_TEST_TMP_DIR "/texture-2x2.exr";
    write_image(exr, "openexr", 2, 2, pixels);
    fn_texture_desc d = {.kind = FN_TEXTURE_IMAGE, .file = exr};
    fn_texture *t;
    assert_int_equal(fn_texture_create(ctx, &d, &t), FN_OK);
    /* texel centres: (0.25, 0.75) is the top-left texel (v = 1 is the top) */
    fn_texture_point at = {fn_v3(0, 0, 0), 0.25f, 0.75f};
    assert_float_equal(fn_texture_eval(t, &at).r, 0.8f, 1e-6f);
    at.u = 0.75f, at.v = 0.25f; /* bottom-right */
    assert_float_equal(fn_texture_eval(t, &at).g, 0.2f, 1e-6f);
    at.u = 0.5f, at.v = 0.75f; /* between the two top texels */
    assert_float_equal(fn_texture_eval(t, &at).r, 0.6f, 1e-6f);
    at.u = 1.25f, at.v = -0.25f; /* wraps to (0.25, 0.75) */
    assert_float_equal(fn_texture_eval(t, &at).r, 0.8f, 1e-6f);
    at.u = NAN; /* no undefined behaviour from bad coordinates */
    (void)fn_texture_eval(t, &at);
    fn_texture_release(t);

    /* an sRGB PNG: 8-bit 188 decodes to linear ((188/255 + 0.055) / 1.055)^2.4 */
    const float grey[12] = {188 / 255.0f, 188 / 255.0f, 188 / 255.0f, 188 / 255.0f, 188 / 255.0f, 188 / 255.0f,
                            188 / 255.0f, 188 / 255.0f, 188 / 255.0f, 188 / 255.0f, 188 / 255.0f, 188 / 255.0f};
    const char *png = FN_TEST_TMP_DIR "/texture-2x2.png";
    write_image(png, "png", 2, 2, grey);
    d.file = png;
    assert_int_equal(fn_texture_create(ctx, &d, &t), FN_OK);
    at.u = 0.3f, at.v = 0.6f;
    assert_float_equal(fn_texture_eval(t, &at).b, powf((188 / 255.0f + 0.055f) / 1.055f, 2.4f), 1e-5f);
    fn_texture_release(t);

    /* texels above 1 would create energy: refused, naming the texel */
    const float bright[12] = {2.0f, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    write_image(exr, "openexr", 2, 2, bright);
    d.file = exr;
    assert_int_equal(fn_texture_create(ctx, &d, &t), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "texel (0, 0)"));
    d.file = FN_TEST_TMP_DIR "/no-such-texture.png";
    assert_int_equal(fn_texture_create(ctx, &d, &t), FN_ERROR_IO);
    assert_non_null(strstr(fn_context_error(ctx), "no-such-texture.png"));
    fn_context_release(ctx);
}

static void test_lights_by_power(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_scene *s;
    assert_int_equal(fn_scene_create(ctx, &s), FN_OK);
    fn_material_desc e = {.model = "emission", .emission = {.radiance = fn_rgb3(1, 1, 1)}};
    uint32_t light = test_add_material(s, ctx, e);
    fn_triangle tri = {fn_v3(0, 0, 0), fn_v3(1, 0, 0), fn_v3(0, 1, 0)}; /* area 1/2: power pi / 2 */
    assert_int_equal(fn_scene_add_triangle(s, &tri, light), FN_OK);
    fn_light_desc p = {.kind = FN_LIGHT_POINT, .position = fn_v3(0, 0, 5), .intensity = fn_rgb3(0.375f, 0.375f, 0.375f)};
    assert_int_equal(fn_scene_add_light(s, &p), FN_OK); /* power 4 pi 0.375 = 1.5 pi */
    fn_camera cam;
    assert_int_equal(fn_camera_init(ctx, &cam, fn_v3(0, 0, 3), fn_v3(0, 0, 0), fn_v3(0, 1, 0), 40, 4, 4), FN_OK);
    fn_scene_set_camera(s, &cam);
    assert_int_equal(fn_scene_commit(s), FN_OK);
    const fn_light_set *lights = fn_scene_lights(s);
    assert_int_equal(fn_light_set_count(lights), 2);
    assert_int_equal(fn_light_set_kind(lights, 0), FN_LIGHT_POINT);
    assert_int_equal(fn_light_set_kind(lights, 1), FN_LIGHT_AREA);
    assert_float_equal(fn_light_set_pmf(lights, 0), 0.75f, 1e-6f);
    assert_float_equal(fn_light_set_pmf(lights, 1), 0.25f, 1e-6f);
    /* the point light's sample: I / d^2 along the unit direction, pdf = its pmf */
    fn_light_sample ls;
    assert_true(fn_light_set_sample(lights, fn_v3(0, 0, 1), 0.1f, 0.5f, 0.5f, &ls));
    assert_true(ls.delta);
    assert_float_equal(ls.li.r, 0.375f / 16.0f, 1e-7f);
    assert_float_equal(ls.pdf, 0.75f, 1e-6f);
    assert_float_equal(ls.wi.z, 1.0f, 0.0f);
    assert_true(fn_light_set_sample(lights, fn_v3(0.2f, 0.2f, 1), 0.9f, 0.5f, 0.5f, &ls));
    assert_false(ls.delta);
    assert_int_equal(ls.light, 1);
    fn_scene_release(s);
    fn_context_release(ctx);
}

#define PI 3.14159265358979323846 /* in double, for the expected values */

/* The materials of test_light_set_alone's primitives, one per primitive. */
typedef struct prim_materials {
    const fn_material *const *of;
} prim_materials;

static const fn_material *material_of(const void *user, uint32_t prim)
{
    return ((const prim_materials *)user)->of[prim];
}

/* A light set built without a scene, over primitives and materials given directly: lights numbered
 * declared first, then area lights in primitive order; choices in proportion to power, by the
 * cumulative shares (a zero-power light is never chosen); the pdfs for MIS include the choice. */
static void test_light_set_alone(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_material *white, *lamp, *lamp2;
    fn_material_desc d = {.model = "diffuse", .diffuse = {.albedo = fn_rgb3(0.5f, 0.5f, 0.5f)}};
    fn_material_desc e = {.model = "emission", .emission = {.radiance = fn_rgb3(1, 1, 1)}};
    fn_material_desc e2 = {.model = "emission", .emission = {.radiance = fn_rgb3(2, 2, 2), .two_sided = true}};
    assert_int_equal(fn_material_create(ctx, &d, &white), FN_OK);
    assert_int_equal(fn_material_create(ctx, &e, &lamp), FN_OK);
    assert_int_equal(fn_material_create(ctx, &e2, &lamp2), FN_OK);
    /* prim 0: white triangle; 1: lamp triangle of area 2 (power pi 2); 2: white sphere;
     * 3: two-sided lamp sphere of radius 0.5 (power 2 pi 2 pi = 4 pi^2) */
    fn_triangle tris[2] = {{fn_v3(0, 0, 0), fn_v3(1, 0, 0), fn_v3(0, 1, 0)},
                           {fn_v3(0, 0, 2), fn_v3(2, 0, 2), fn_v3(0, 2, 2)}};
    fn_sphere spheres[2] = {{fn_v3(3, 0, 0), 1.0f}, {fn_v3(-3, 0, 0), 0.5f}};
    const fn_material *of[4] = {white, lamp, white, lamp2};
    prim_materials pm = {of};
    fn_prims prims = {tris, 2, spheres, 2, NULL, 0};

    fn_light_set *set;
    assert_int_equal(fn_light_set_create(ctx, &set), FN_OK);
    fn_light_desc dark = {.kind = FN_LIGHT_POINT, .position = fn_v3(0, 5, 0)}; /* zero power */
    fn_light_desc point = {.kind = FN_LIGHT_POINT, .position = fn_v3(0, 5, 0), .intensity = fn_rgb3(1, 2, 3)};
    assert_int_equal(fn_light_set_add(set, &dark), FN_OK);
    assert_int_equal(fn_light_set_add(set, &point), FN_OK); /* power 4 pi 2 = 8 pi */
    assert_int_equal(fn_light_set_count(set), 0);           /* nothing to sample before commit */
    fn_light_sample ls;
    assert_false(fn_light_set_sample(set, fn_v3(0, 0, 0), 0.5f, 0.5f, 0.5f, &ls));
    assert_int_equal(fn_light_set_commit(set, &prims, material_of, &pm), FN_OK);

    assert_int_equal(fn_light_set_count(set), 4);
    const fn_light_kind kinds[4] = {FN_LIGHT_POINT, FN_LIGHT_POINT, FN_LIGHT_AREA, FN_LIGHT_AREA};
    const double power[4] = {0.0, 8.0 * PI, 2.0 * PI, 4.0 * PI * PI};
    double total = power[0] + power[1] + power[2] + power[3], below = 0.0;
    for (uint32_t i = 0; i < 4; ++i) {
        assert_int_equal(fn_light_set_kind(set, i), kinds[i]);
        assert_float_equal(fn_light_set_pmf(set, i), power[i] / total, 1e-6);
        if (power[i] > 0.0) {
            /* u just inside this light's share of [0, 1) picks it */
            float pmf = -1.0f;
            assert_int_equal(fn_light_set_choose(set, (float)((below + 0.01 * power[i]) / total), &pmf), i);
            assert_float_equal(pmf, power[i] / total, 1e-6);
            assert_int_equal(fn_light_set_choose(set, (float)((below + 0.99 * power[i]) / total), &pmf), i);
        }
        below += power[i];
    }
    float pmf;
    assert_int_equal(fn_light_set_choose(set, 0.0f, &pmf), 1); /* never the dark light */
    assert_float_equal(fn_light_set_desc(set, 1)->intensity.b, 3.0f, 0.0f);
    /* the point light by itself, pdf 1 */
    assert_true(fn_light_set_delta_sample(set, 1, fn_v3(0, 1, 0), &ls));
    assert_true(ls.delta);
    assert_float_equal(ls.pdf, 1.0f, 0.0f);
    assert_float_equal(ls.li.g, 2.0f / 16.0f, 1e-7f);
    assert_false(fn_light_set_delta_sample(set, 2, fn_v3(0, 1, 0), &ls)); /* an area light */
    /* the lamp triangle seen straight on from 1 above its plane: pmf d^2 / (|cos| A) */
    fn_vec3 ref = fn_v3(0.5f, 0.5f, 3.0f), p = fn_v3(0.5f, 0.5f, 2.0f), wi = fn_v3(0, 0, -1);
    assert_float_equal(fn_light_set_pdf_prim(set, ref, 1, p, fn_v3(0, 0, 1), wi), power[2] / total / 2.0, 1e-6);
    assert_float_equal(fn_light_set_pdf_prim(set, ref, 0, p, fn_v3(0, 0, 1), wi), 0.0f, 0.0f); /* no emission */
    assert_float_equal(fn_light_set_pdf_prim(set, ref, 9, p, fn_v3(0, 0, 1), wi), 0.0f, 0.0f); /* no such prim */
    /* the sample of a light carries its index and the choice in its pdf */
    uint32_t area = 2;
    float u = (float)((power[1] + 0.5 * power[2]) / total);
    assert_true(fn_light_set_sample(set, ref, u, 0.3f, 0.3f, &ls));
    assert_int_equal(ls.light, area);
    assert_false(ls.delta);
    /* no environment declared */
    assert_true(fn_rgb_is_black(fn_light_set_environment_radiance(set, fn_v3(0, 1, 0))));
    assert_float_equal(fn_light_set_environment_pdf(set, fn_v3(0, 1, 0)), 0.0f, 0.0f);
    /* committed: no more lights, no second commit */
    assert_int_equal(fn_light_set_add(set, &point), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "after commit"));
    assert_int_equal(fn_light_set_commit(set, &prims, material_of, &pm), FN_ERROR_INPUT);
    fn_light_set_release(set);

    /* an environment: radiance for escaping rays, and its pdf 1 / 4 pi times its share */
    assert_int_equal(fn_light_set_create(ctx, &set), FN_OK);
    fn_light_desc sky = {.kind = FN_LIGHT_ENVIRONMENT, .radiance = fn_rgb3(0.5f, 0.5f, 0.5f)};
    assert_int_equal(fn_light_set_add(set, &sky), FN_OK);
    assert_int_equal(fn_light_set_add(set, &sky), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "at most one environment"));
    assert_int_equal(fn_light_set_commit(set, &prims, material_of, &pm), FN_OK);
    assert_float_equal(fn_light_set_environment_radiance(set, fn_v3(0, 1, 0)).g, 0.5f, 0.0f);
    /* half of the choices, whatever the scene's radius makes its power; the area lights share the
     * other half by power */
    float share = fn_light_set_pmf(set, 0);
    assert_float_equal(share, 0.5f, 1e-6f);
    assert_float_equal(fn_light_set_environment_pdf(set, fn_v3(0, 1, 0)), share / (4.0 * PI), 1e-7);
    double placed = 0.0;
    for (uint32_t i = 1; i < fn_light_set_count(set); ++i) {
        placed += fn_light_set_pmf(set, i);
    }
    assert_float_equal(placed, 0.5, 1e-6);
    fn_light_set_release(set);

    /* analytic surfaces are not sampled, so they must not emit */
    fn_implicit *torus;
    assert_int_equal(fn_implicit_torus(ctx, fn_v3(0, 0, 0), 1.0f, 0.25f, &torus), FN_OK);
    fn_surface surface = fn_implicit_surface(torus);
    fn_prims with_surface = {tris, 2, spheres, 2, &surface, 1};
    const fn_material *of5[5] = {white, lamp, white, lamp2, lamp};
    prim_materials pm5 = {of5};
    assert_int_equal(fn_light_set_create(ctx, &set), FN_OK);
    assert_int_equal(fn_light_set_commit(set, &with_surface, material_of, &pm5), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "implicit surfaces cannot emit"));
    fn_light_set_release(set);
    fn_light_set_release(NULL);
    fn_implicit_release(torus);
    fn_material_release(white);
    fn_material_release(lamp);
    fn_material_release(lamp2);
    fn_context_release(ctx);
}

/* A quad's two triangles are one light when they tile a parallelogram exactly, face the same way
 * and share the material: its points are corner + u1 edge1 + u2 edge2, so a 2D net stays a net on
 * the light, and both triangles report that one light's pdf. Anything else stays two lights. */
static void test_quad_lights(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_material *lamp, *lamp2;
    fn_material_desc e = {.model = "emission", .emission = {.radiance = fn_rgb3(1, 1, 1)}};
    assert_int_equal(fn_material_create(ctx, &e, &lamp), FN_OK);
    assert_int_equal(fn_material_create(ctx, &e, &lamp2), FN_OK);
    /* the quad (0,0,0) (2,0,0) (2,1,0) (0,1,0) in the plane z = 0, facing +z, area 2 */
    fn_vec3 a = fn_v3(0, 0, 0), b = fn_v3(2, 0, 0), c = fn_v3(2, 1, 0), d = fn_v3(0, 1, 0);
    fn_vec3 off = fn_v3(0, 1.0f + 0x1p-23f, 0); /* d moved by one ulp: not a parallelogram */
    fn_triangle tris[10] = {
        {a, b, c}, {a, c, d},   /* 0, 1: a quad, one light */
        {a, b, c}, {a, c, off}, /* 2, 3: almost a quad, two lights */
        {a, b, c}, {a, c, d},   /* 4, 5: a quad in two materials, two lights */
        {a, b, c}, {a, d, c},   /* 6, 7: a quad whose halves face opposite ways, two lights */
        {a, b, c}, {a, b, d},   /* 8, 9: sharing an edge that is not the diagonal, two lights */
    };
    const fn_material *of[10] = {lamp, lamp, lamp, lamp, lamp, lamp2, lamp, lamp, lamp, lamp};
    prim_materials pm = {of};
    fn_prims prims = {tris, 10, NULL, 0, NULL, 0};
    fn_light_set *set;
    assert_int_equal(fn_light_set_create(ctx, &set), FN_OK);
    assert_int_equal(fn_light_set_commit(set, &prims, material_of, &pm), FN_OK);
    assert_int_equal(fn_light_set_count(set), 9);
    /* power in proportion to area: the quad 2, every half 1 */
    assert_float_equal(fn_light_set_pmf(set, 0), 2.0 / 10.0, 1e-6);
    assert_float_equal(fn_light_set_pmf(set, 1), 1.0 / 10.0, 1e-6);
    /* either half of the quad: the whole quad's density d^2 / (|cos| A), A = 2, times its pmf */
    fn_vec3 wi = fn_v3(0, 0, -1);
    for (uint32_t prim = 0; prim < 2; ++prim) {
        fn_vec3 p = prim ? fn_v3(0.5f, 0.75f, 0) : fn_v3(1.5f, 0.25f, 0), ref = fn_add(p, fn_v3(0, 0, 1));
        assert_float_equal(fn_light_set_pdf_prim(set, ref, prim, p, fn_v3(0, 0, 1), wi), 0.2 / 2.0, 1e-6);
    }
    fn_vec3 ref = fn_v3(1.0f, 0.5f, 1.0f);
    /* the quad's point for (u1, u2): the first triangle's corner off the diagonal a-c, that is b,
     * plus u1 (c - b) and u2 (a - b) */
    fn_light_sample ls;
    assert_true(fn_light_set_sample(set, ref, 0.05f, 0.25f, 0.75f, &ls));
    assert_int_equal(ls.light, 0);
    assert_float_equal(ls.p.x, 2.0f - 0.75f * 2.0f, 1e-6f);
    assert_float_equal(ls.p.y, 0.25f, 1e-6f);
    assert_float_equal(ls.p.z, 0.0f, 0.0f);
    assert_float_equal(ls.n.z, 1.0f, 0.0f);
    fn_light_set_release(set);
    fn_material_release(lamp);
    fn_material_release(lamp2);
    fn_context_release(ctx);
}

static const char *load_error(fn_context *ctx, const char *json)
{
    const char *path = FN_TEST_TMP_DIR "/lights-textures.json";
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(json, f);
    fclose(f);
    fn_scene *s = NULL;
    fn_status st = fn_scene_load(ctx, path, &s);
    fn_scene_release(s);
    return st == FN_OK ? NULL : fn_context_error(ctx);
}

#define SCENE_HEAD                                                                                                 \
    "{\"format\": 1, \"camera\": {\"eye\": [0, 0, 5], \"target\": [0, 0, 0], \"fov\": 40},"
#define SHAPES "\"shapes\": [{\"type\": \"sphere\", \"material\": \"m\", \"centre\": [0, 0, 0], \"radius\": 1}]"

static void test_scene_file_keys(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    assert_null(load_error(ctx, SCENE_HEAD "\"materials\": {\"m\": {\"type\": \"diffuse\", \"albedo\": {\"type\": "
                                           "\"checker\", \"scale\": 0.5, \"colors\": [[1, 1, 1], [0, 0, 0]]}}}," SHAPES
                                           ", \"lights\": [{\"type\": \"point\", \"position\": [0, 3, 0], "
                                           "\"intensity\": [10, 10, 10]}, {\"type\": \"spot\", \"position\": [0, 3, 0],"
                                           " \"direction\": [0, -1, 0], \"intensity\": [1, 1, 1]}, {\"type\": "
                                           "\"environment\", \"radiance\": [0.1, 0.2, 0.3]}]}"));
    const char *m = "\"materials\": {\"m\": {\"type\": \"diffuse\", \"albedo\": [0.5, 0.5, 0.5]}},";
    char buf[2048];
    struct {
        const char *lights, *expect;
    } bad[] = {
        {"[{\"type\": \"laser\"}]", "lights[0].type: unknown light type"},
        {"[{\"type\": \"point\", \"position\": [0, 1, 0], \"intensity\": [-1, 0, 0]}]", "lights[0]: light intensity"},
        {"[{\"type\": \"point\", \"intensity\": [1, 1, 1]}]", "lights[0].position: missing"},
        {"[{\"type\": \"spot\", \"position\": [0, 1, 0], \"intensity\": [1, 1, 1], \"direction\": [0, 0, 0]}]",
         "spot light direction"},
        {"[{\"type\": \"spot\", \"position\": [0, 1, 0], \"intensity\": [1, 1, 1], \"direction\": [0, -1, 0], "
         "\"spot_size\": 200}]",
         "spot_size"},
        {"[{\"type\": \"environment\", \"radiance\": [1, 1, 1]}, {\"type\": \"environment\", \"radiance\": [1, 1, "
         "1]}]",
         "lights[1]: a scene has at most one environment"},
        {"[{\"type\": \"point\", \"position\": [0, 1, 0], \"intensity\": [1, 1, 1], \"colour\": 3}]",
         "lights[0].colour: unknown key"},
        {"{}", "lights: expected an array"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        snprintf(buf, sizeof buf, SCENE_HEAD "%s" SHAPES ", \"lights\": %s}", m, bad[i].lights);
        const char *err = load_error(ctx, buf);
        assert_non_null(err);
        if (!strstr(err, bad[i].expect)) {
            fail_msg("case %zu: '%s' does not contain '%s'", i, err, bad[i].expect);
        }
    }
    const char *bad_textures[][2] = {
        {"{\"type\": \"checker\", \"colors\": [[1, 1, 1]]}", "materials.m.albedo.colors: expected an array of 2"},
        {"{\"type\": \"checker\", \"scale\": -1, \"colors\": [[1, 1, 1], [0, 0, 0]]}", "albedo.scale: must be positive"},
        {"{\"type\": \"marble\"}", "albedo.type: unknown texture type"},
        {"{\"type\": \"image\", \"file\": \"missing.png\"}", "materials.m.albedo: "},
    };
    for (size_t i = 0; i < sizeof bad_textures / sizeof bad_textures[0]; ++i) {
        snprintf(buf, sizeof buf, SCENE_HEAD "\"materials\": {\"m\": {\"type\": \"diffuse\", \"albedo\": %s}}," SHAPES "}",
                 bad_textures[i][0]);
        const char *err = load_error(ctx, buf);
        assert_non_null(err);
        if (!strstr(err, bad_textures[i][1])) {
            fail_msg("texture case %zu: '%s' does not contain '%s'", i, err, bad_textures[i][1]);
        }
    }
    fn_context_release(ctx);
}

/* Each material type reads its own keys into its model's parameters; a bad value is refused by the
 * model's check, named by the file and the key's path. */
static void test_material_keys(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    char buf[2048];
    /* every registered model can be read from a scene file, with its required keys */
    const char *const required[][2] = {
        {"diffuse", ", \"albedo\": [0.5, 0.5, 0.5]"},
        {"emission", ", \"radiance\": [1, 1, 1]"},
        {"phong", ", \"albedo\": [0.5, 0.5, 0.5], \"specular\": [0.2, 0.2, 0.2]"},
    };
    const char *names[16] = {NULL};
    for (size_t i = 0; i < 15 && fn_material_registered(i); ++i) {
        names[i] = fn_material_registered(i);
    }
    for (size_t i = 0; names[i]; ++i) {
        const char *keys = "";
        for (size_t k = 0; k < sizeof required / sizeof required[0]; ++k) {
            keys = strcmp(names[i], required[k][0]) == 0 ? required[k][1] : keys;
        }
        snprintf(buf, sizeof buf, SCENE_HEAD "\"materials\": {\"m\": {\"type\": \"%s\"%s}}," SHAPES "}", names[i],
                 keys);
        const char *err = load_error(ctx, buf);
        if (err) {
            fail_msg("material type %s: %s", names[i], err);
        }
    }
    const char *const bad[][2] = {
        {"{\"type\": \"gold\"}",
         "materials.m.type: unknown material type (known: diffuse, emission, mirror, dielectric, phong, conductor, "
         "rough-dielectric): gold"},
        {"{\"type\": \"diffuse\"}", "materials.m.albedo: missing"},
        {"{\"type\": \"diffuse\", \"albedo\": [0.5, 0.5, 0.5], \"ior\": 1.5}", "materials.m.ior: unknown key"},
        {"{\"type\": \"diffuse\", \"albedo\": [0.5, 0.5, 0.5], \"emission\": [-1, 0, 0]}",
         "materials.m.emission: (-1, 0, 0) must be finite and non-negative"},
        {"{\"type\": \"diffuse\", \"albedo\": [0.5, 0.5, 0.5], \"two_sided\": 1}",
         "materials.m.two_sided: expected true or false"},
        {"{\"type\": \"emission\", \"radiance\": [1, 1e39, 1]}",
         "materials.m.radiance: number is not a finite single-precision value"},
        {"{\"type\": \"mirror\", \"specular\": [1.5, 1, 1]}", "materials.m.specular: (1.5, 1, 1) must lie in [0, 1]"},
        {"{\"type\": \"dielectric\", \"ior\": 20}", "materials.m.ior: 20 must lie in (0, 10]"},
        {"{\"type\": \"dielectric\", \"ior\": 0}", "materials.m.ior: must be positive"},
        {"{\"type\": \"phong\", \"albedo\": [0.5, 0.5, 0.5], \"specular\": [0.6, 0.2, 0.2]}",
         "materials.m.specular: (0.6, 0.2, 0.2) plus albedo (0.5, 0.5, 0.5) must not exceed 1"},
        {"{\"type\": \"phong\", \"albedo\": [0.5, 0.5, 0.5], \"specular\": [0.2, 0.2, 0.2], \"exponent\": 0.5}",
         "materials.m.exponent: 0.5 must lie in [1, 100000]"},
        {"{\"type\": \"conductor\", \"roughness\": 2}", "materials.m.roughness: 2 must lie in (0, 1]"},
        {"{\"type\": \"rough-dielectric\", \"ior\": 1}", "materials.m.ior: 1 must be finite, positive and not 1"},
        {"{\"type\": \"rough-dielectric\", \"roughness\": \"high\"}", "materials.m.roughness: expected a number"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        snprintf(buf, sizeof buf, SCENE_HEAD "\"materials\": {\"m\": %s}," SHAPES "}", bad[i][0]);
        const char *err = load_error(ctx, buf);
        assert_non_null(err);
        if (!strstr(err, "lights-textures.json: ") || !strstr(err, bad[i][1])) {
            fail_msg("case %zu: '%s' does not contain '%s'", i, err, bad[i][1]);
        }
    }
    fn_context_release(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_spot_attenuation), cmocka_unit_test(test_checker),
        cmocka_unit_test(test_image_texture),    cmocka_unit_test(test_lights_by_power),
        cmocka_unit_test(test_light_set_alone),  cmocka_unit_test(test_quad_lights),
        cmocka_unit_test(test_scene_file_keys),
        cmocka_unit_test(test_material_keys),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
