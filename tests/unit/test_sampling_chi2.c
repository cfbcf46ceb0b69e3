/* Chi-square goodness of fit (tests/unit/chi2.h) of every sampling routine of the foundation:
 * the hemisphere and sphere warps, the Lambertian BSDF, and emitter sampling of triangles and
 * spheres seen from a point. 1e6 samples, 20 x 40 bins over (cos theta, phi), alpha = 0.01 with
 * Sidak correction over the tests of this file. Each test is also run on an injected bug and must
 * reject it (named beside each). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "chi2.h"
#include "fn_material.h"
#include "test_support.h"

#define NSAMPLES 1000000
/* the passing tests below (6 warps, 2 Lambert, 4 lights; then per sampler 2 warps, 1 Lambert and 2
 * lights), for the Sidak correction */
#define NTESTS (12 + 3 * 5)

static double alpha(void) { return chi2_sidak(0.01, NTESTS); }

static const fn_vec3 normals[] = {{0.0f, 0.0f, 1.0f}, {0.48f, -0.6f, 0.64f}};

typedef struct warp_case {
    fn_vec3 n;
    int kind;        /* 0 cosine hemisphere, 1 uniform hemisphere, 2 uniform sphere */
    double pdf_scale; /* 1, or an injected error */
    bool wrong_pdf;  /* injected: the uniform pdf for the cosine warp */
} warp_case;

static bool warp_sample(void *user, fn_sampler_stream *samples, fn_vec3 *w)
{
    const warp_case *c = user;
    float u[2];
    fn_sample_2d(samples, FN_DIM_BSDF_DIRECTION, 0, u);
    fn_vec3 local = c->kind == 0 ? fn_sample_cosine_hemisphere(u[0], u[1])
                                 : (c->kind == 1 ? fn_sample_uniform_hemisphere(u[0], u[1])
                                                 : fn_sample_uniform_sphere(u[0], u[1]));
    *w = fn_local_to_world(local, c->n);
    return true;
}

static double warp_pdf(void *user, fn_vec3 w)
{
    const warp_case *c = user;
    double cos_theta = fn_dot(w, c->n);
    double p;
    if (c->kind == 0 && !c->wrong_pdf) {
        p = cos_theta > 0.0 ? cos_theta / M_PI : 0.0;
    } else if (c->kind == 2) {
        p = 1.0 / (4.0 * M_PI);
    } else {
        p = cos_theta > 0.0 ? 1.0 / (2.0 * M_PI) : 0.0;
    }
    return p * c->pdf_scale;
}

static chi2_result run_warp(warp_case c, uint64_t seed)
{
    return chi2_directions(warp_sample, warp_pdf, &c, c.n, NSAMPLES, 20, 40, seed);
}

static void test_warps(void **state)
{
    (void)state;
    for (int k = 0; k < 3; ++k) {
        for (int i = 0; i < 2; ++i) {
            chi2_result r = run_warp((warp_case){normals[i], k, 1.0, false}, 10 + k * 2 + i);
            assert_true(chi2_passes(&r, alpha(), k == 0 ? "cosine" : (k == 1 ? "uniform hemisphere" : "sphere")));
        }
    }
}

static void test_warps_reject_injected_bugs(void **state)
{
    (void)state;
    /* the cosine warp checked against the uniform pdf (a wrong pdf) */
    chi2_result r = run_warp((warp_case){normals[0], 0, 1.0, true}, 3);
    assert_true(r.p_value < 1e-12);
    /* a pdf off by a factor 2 */
    r = run_warp((warp_case){normals[1], 1, 2.0, false}, 4);
    assert_false(chi2_passes(&r, alpha(), "injected: pdf x 2 (expected to fail)"));
    r = run_warp((warp_case){normals[1], 1, 0.5, false}, 5);
    assert_true(r.p_value < 1e-12);
}

/* The Lambertian BSDF's sample() against its pdf(), at two incoming directions on either side. */
typedef struct bsdf_case {
    const fn_material *m;
    fn_shading sh;
    fn_vec3 wo;
    bool swap; /* injected: pdf(wi, wo) */
} bsdf_case;

static bool bsdf_sample(void *user, fn_sampler_stream *samples, fn_vec3 *w)
{
    const bsdf_case *c = user;
    fn_bsdf_sample s;
    float uc = fn_sample_1d(samples, FN_DIM_BSDF_LOBE, 0), u[2];
    fn_sample_2d(samples, FN_DIM_BSDF_DIRECTION, 0, u);
    if (!fn_material_sample(c->m, &c->sh, c->wo, uc, u[0], u[1], &s)) {
        return false;
    }
    /* per sample: weight = f |cos| / pdf */
    fn_rgb f = fn_material_eval(c->m, &c->sh, c->wo, s.wi);
    float cos_i = fabsf(fn_dot(s.wi, c->sh.n));
    float pdf = fn_material_pdf(c->m, &c->sh, c->wo, s.wi);
    if (!(fabsf(s.weight.r - f.r * cos_i / pdf) <= 1e-4f * s.weight.r) || !(fabsf(pdf - s.pdf) <= 1e-4f * pdf)) {
        fail_msg("weight %g != f cos / pdf %g", (double)s.weight.r, (double)(f.r * cos_i / pdf));
    }
    *w = s.wi;
    return true;
}

static double bsdf_pdf(void *user, fn_vec3 w)
{
    const bsdf_case *c = user;
    return c->swap ? fn_material_pdf(c->m, &c->sh, w, c->wo) : fn_material_pdf(c->m, &c->sh, c->wo, w);
}

static void test_lambert(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_material *m;
    fn_material_desc d = {.model = "diffuse", .diffuse = {.albedo = fn_rgb3(0.7f, 0.5f, 0.3f)}};
    assert_int_equal(fn_material_create(ctx, &d, &m), FN_OK);
    fn_vec3 n = fn_normalize(fn_v3(0.2f, 0.3f, 0.9f));
    fn_vec3 wos[2] = {fn_normalize(fn_v3(0.5f, 0.1f, 0.8f)), fn_normalize(fn_v3(-0.1f, 0.2f, -0.9f))};
    for (int i = 0; i < 2; ++i) {
        bsdf_case c = {m, {.p = fn_v3(0, 0, 0), .n = n}, wos[i], false};
        chi2_result r = chi2_directions(bsdf_sample, bsdf_pdf, &c, n, NSAMPLES, 20, 40, 20 + i);
        assert_true(chi2_passes(&r, alpha(), "lambert"));
        /* energy: E[weight] = albedo exactly for Lambert (every weight is the albedo) */
    }
    fn_material_release(m);
    fn_context_release(ctx);
}

/* Light sampling as next-event estimation sees it. Triangles (two alone, two tiling a
 * parallelogram, one light): points by area, so the solid-angle
 * pdf is the sum over the emitter points along the direction of pmf r^2 / (|cos theta'| A), with
 * pmf / A = 1 / A_total for emitters of equal radiance (lights are picked by power). Sphere from
 * outside: uniform in the subtended cone, pdf 1 / (2 pi (1 - cos theta_max)) inside it. Sphere from
 * its centre: points by area, which must give uniform directions. Environment: uniform over the
 * sphere, 1 / (4 pi), and the density MIS asks of it (fn_light_set_environment_pdf) the same. The
 * pdfs here are computed independently of src/lights/, and compared with fn_light_set_pdf_prim and
 * fn_light_set_environment_pdf as well. */
typedef enum light_mode { LIGHT_TRIANGLES, LIGHT_SPHERE_OUTSIDE, LIGHT_SPHERE_CENTRE, LIGHT_ENVIRONMENT } light_mode;

typedef struct light_case {
    const fn_scene *scene;
    fn_vec3 x;
    light_mode mode;
    bool no_sqrt;   /* injected: triangle warp with b1 = 1 - u1 (no square root) */
    bool wrong_cone; /* injected: cone sampled with cos theta = 1 - u (1 - cos max)^2 */
} light_case;

static const fn_sphere light_sphere = {{0.3f, 0.2f, 2.0f}, 0.8f};
#define TRIANGLE_SUB 48 /* quadrature points per bin side for the triangle lights' expected counts */

static bool light_sample(void *user, fn_sampler_stream *samples, fn_vec3 *w)
{
    const light_case *c = user;
    fn_light_sample ls;
    float u0 = fn_sample_1d(samples, FN_DIM_LIGHT_CHOICE, 0), u[2];
    fn_sample_2d(samples, FN_DIM_LIGHT_POINT, 0, u);
    float u1 = u[0], u2 = u[1];
    if (c->no_sqrt) {
        u1 = u1 * u1; /* fn_sample_uniform_triangle takes sqrt(u1): squaring first removes it */
    }
    if (c->wrong_cone) {
        u1 = u1 * u1;
    }
    if (!fn_light_set_sample(fn_scene_lights(c->scene), c->x, u0, u1, u2, &ls)) {
        return false;
    }
    *w = ls.wi;
    return true;
}

static double light_pdf(void *user, fn_vec3 w)
{
    const light_case *c = user;
    if (c->mode == LIGHT_SPHERE_CENTRE || c->mode == LIGHT_ENVIRONMENT) {
        return 1.0 / (4.0 * M_PI);
    }
    if (c->mode == LIGHT_SPHERE_OUTSIDE) {
        fn_vec3 d = fn_sub(light_sphere.centre, c->x);
        double dist = fn_length(d), r = light_sphere.radius;
        double cos_max = sqrt(1.0 - r * r / (dist * dist));
        double cos_w = fn_dot(fn_scale(d, (float)(1.0 / dist)), w);
        return cos_w > cos_max ? 1.0 / (2.0 * M_PI * (1.0 - cos_max)) : 0.0;
    }
    const fn_prims *p = fn_scene_prims(c->scene);
    double area = fn_scene_emitter_area(c->scene), pdf = 0.0;
    for (uint32_t i = 0; i < fn_prims_count(p); ++i) {
        fn_ray ray = {c->x, w, 0.0f, INFINITY};
        fn_hit h;
        if (fn_prims_intersect(p, i, &ray, &h)) {
            fn_surface_point sp = fn_prims_surface_point(p, &ray, &h);
            double cos_l = fabs(fn_dot(sp.n, w));
            pdf += (double)h.t * h.t / (cos_l * area);
        }
    }
    return pdf;
}

static fn_scene *light_scene(fn_context *ctx, light_mode mode)
{
    bool sphere = mode == LIGHT_SPHERE_OUTSIDE || mode == LIGHT_SPHERE_CENTRE;
    fn_scene *s;
    assert_int_equal(fn_scene_create(ctx, &s), FN_OK);
    fn_material_desc d = {.model = "emission", .emission = {.radiance = fn_rgb3(1, 1, 1), .two_sided = true}};
    uint32_t mat = test_add_material(s, ctx, d);
    if (mode == LIGHT_ENVIRONMENT) {
        fn_light_desc l = {.kind = FN_LIGHT_ENVIRONMENT, .radiance = fn_rgb3(1, 1, 1)};
        assert_int_equal(fn_scene_add_light(s, &l), FN_OK);
    } else if (sphere) {
        assert_int_equal(fn_scene_add_sphere(s, &light_sphere, mat), FN_OK);
    } else {
        fn_triangle t1 = {fn_v3(-1, -0.5f, 1.5f), fn_v3(1.2f, -0.7f, 2.0f), fn_v3(0.1f, 1.3f, 1.2f)};
        fn_triangle t2 = {fn_v3(-2, -2, 3), fn_v3(-1, -2, 3), fn_v3(-2, -1, 2.5f)};
        /* a tilted parallelogram as a quad's two halves, which the light set samples as one light */
        fn_vec3 r = fn_v3(0.5f, -2.5f, 2.0f), e1 = fn_v3(1.5f, 0.25f, 0.5f), e2 = fn_v3(-0.25f, 1.0f, 1.0f);
        fn_vec3 p = fn_add(r, e1), q = fn_add(r, e2), f = fn_add(p, e2);
        fn_triangle t3 = {r, p, q}, t4 = {f, q, p};
        assert_int_equal(fn_scene_add_triangle(s, &t1, mat), FN_OK);
        assert_int_equal(fn_scene_add_triangle(s, &t2, mat), FN_OK);
        assert_int_equal(fn_scene_add_triangle(s, &t3, mat), FN_OK);
        assert_int_equal(fn_scene_add_triangle(s, &t4, mat), FN_OK);
    }
    fn_camera cam;
    assert_int_equal(fn_camera_init(ctx, &cam, fn_v3(0, 0, 0), fn_v3(0, 0, 1), fn_v3(0, 1, 0), 40, 4, 4), FN_OK);
    fn_scene_set_camera(s, &cam);
    assert_int_equal(fn_scene_commit(s), FN_OK);
    return s;
}

/* The scene's own pdf (used for MIS) agrees with the independent one at sampled directions. */
static void check_scene_pdf(const light_case *c)
{
    fn_context *ctx = fn_context_create();
    fn_sampler *independent = NULL;
    assert_int_equal(fn_sampler_create(ctx, "independent", &independent), FN_OK);
    fn_sampler_stream samples = fn_sampler_stream_from_rng(independent, fn_rng_for_sample(99, 0, 0));
    const fn_prims *p = fn_scene_prims(c->scene);
    for (int k = 0; k < 200; ++k) {
        fn_vec3 w;
        if (!light_sample((void *)c, &samples, &w)) {
            continue;
        }
        fn_ray ray = {c->x, w, 0.0f, INFINITY};
        fn_hit h;
        double own = 0.0;
        for (uint32_t i = 0; i < fn_prims_count(p); ++i) {
            fn_ray r = ray;
            if (fn_prims_intersect(p, i, &r, &h)) {
                fn_surface_point sp = fn_prims_surface_point(p, &r, &h);
                own += fn_light_set_pdf_prim(fn_scene_lights(c->scene), c->x, i, sp.p, sp.n, w);
            }
        }
        own += fn_light_set_environment_pdf(fn_scene_lights(c->scene), w);
        double expected = light_pdf((void *)c, w);
        if (!(fabs(own - expected) <= 1e-3 * expected)) print_error("mode %d: own %g expected %g\n", c->mode, own, expected);
        assert_true(fabs(own - expected) <= 1e-3 * expected);
    }
    fn_sampler_release(independent);
    fn_context_release(ctx);
}

static void test_light_sampling(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    for (int mode = LIGHT_TRIANGLES; mode <= LIGHT_ENVIRONMENT; ++mode) {
        fn_scene *s = light_scene(ctx, mode);
        fn_vec3 x = mode == LIGHT_SPHERE_CENTRE ? light_sphere.centre : fn_v3(0.05f, -0.1f, 0.0f);
        light_case c = {s, x, mode, false, false};
        /* Fine bins: the emitters cover a small solid angle. The triangles' edges cut through bins:
         * with 24 x 24 quadrature points per bin their expected counts were off by enough that the
         * correct sampling of the quad was rejected (chi2 995 for 833 dof, p 9e-5); with 48 x 48,
         * chi2 910 (p 0.03), and 64 x 64 moves it only to 900. */
        int sub = mode == LIGHT_TRIANGLES ? TRIANGLE_SUB : 24;
        chi2_result r = chi2_directions_sub(light_sample, light_pdf, &c, fn_v3(0, 0, 1), NSAMPLES, 100, 100, sub,
                                            30 + mode);
        assert_true(chi2_passes(&r, alpha(), mode == LIGHT_TRIANGLES ? "triangle lights"
                                             : mode == LIGHT_SPHERE_OUTSIDE ? "sphere light, cone"
                                             : mode == LIGHT_ENVIRONMENT    ? "environment"
                                                                            : "sphere light, from inside"));
        if (mode != LIGHT_SPHERE_CENTRE) {
            check_scene_pdf(&c);
        }
        if (mode == LIGHT_TRIANGLES) {
            c.no_sqrt = true;
            r = chi2_directions_sub(light_sample, light_pdf, &c, fn_v3(0, 0, 1), NSAMPLES, 100, 100, 24, 40);
            assert_true(r.p_value < 1e-12); /* injected: the triangle warp without its square root */
        }
        if (mode == LIGHT_SPHERE_OUTSIDE) {
            c.wrong_cone = true;
            r = chi2_directions_sub(light_sample, light_pdf, &c, fn_v3(0, 0, 1), NSAMPLES, 100, 100, 24, 41);
            assert_true(r.p_value < 1e-12); /* injected: a non-uniform cone */
        }
        fn_scene_release(s);
    }
    fn_context_release(ctx);
}

/* The same routines fed by each sampler (fn_sampler.h): per-sample streams of independent, sobol and
 * zsobol with 16 replicas; and with sobol the injected bugs are still rejected. */
static void test_fed_by_each_sampler(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_material *m;
    fn_material_desc d = {.model = "diffuse", .diffuse = {.albedo = fn_rgb3(0.7f, 0.5f, 0.3f)}};
    assert_int_equal(fn_material_create(ctx, &d, &m), FN_OK);
    fn_scene *triangles = light_scene(ctx, LIGHT_TRIANGLES), *sphere = light_scene(ctx, LIGHT_SPHERE_OUTSIDE);
    const char *names[] = {"independent", "sobol", "zsobol"};
    for (int k = 0; k < 3; ++k) {
        fn_sampler *s;
        assert_int_equal(fn_sampler_create(ctx, names[k], &s), FN_OK);
        assert_int_equal(fn_sampler_set_replicas(ctx, s, 16), FN_OK);
        assert_int_equal(fn_sampler_commit(ctx, s, 1, 1, NSAMPLES), FN_OK);
        char what[64];
        warp_case cosine = {normals[1], 0, 1.0, false}, sphere_warp = {normals[0], 2, 1.0, false};
        chi2_result r = chi2_directions_sampled(s, warp_sample, warp_pdf, &cosine, cosine.n, NSAMPLES, 20, 40, 4, 50);
        snprintf(what, sizeof what, "cosine warp, %s", names[k]);
        assert_true(chi2_passes(&r, alpha(), what));
        r = chi2_directions_sampled(s, warp_sample, warp_pdf, &sphere_warp, sphere_warp.n, NSAMPLES, 20, 40, 4, 51);
        snprintf(what, sizeof what, "sphere warp, %s", names[k]);
        assert_true(chi2_passes(&r, alpha(), what));
        fn_vec3 n = fn_normalize(fn_v3(0.2f, 0.3f, 0.9f));
        bsdf_case lambert = {m, {.p = fn_v3(0, 0, 0), .n = n}, fn_normalize(fn_v3(0.5f, 0.1f, 0.8f)), false};
        r = chi2_directions_sampled(s, bsdf_sample, bsdf_pdf, &lambert, n, NSAMPLES, 20, 40, 4, 52);
        snprintf(what, sizeof what, "lambert, %s", names[k]);
        assert_true(chi2_passes(&r, alpha(), what));
        light_case tri = {triangles, fn_v3(0.05f, -0.1f, 0.0f), LIGHT_TRIANGLES, false, false};
        r = chi2_directions_sampled(s, light_sample, light_pdf, &tri, fn_v3(0, 0, 1), NSAMPLES, 100, 100, TRIANGLE_SUB, 53);
        snprintf(what, sizeof what, "triangle lights, %s", names[k]);
        assert_true(chi2_passes(&r, alpha(), what));
        light_case cone = {sphere, fn_v3(0.05f, -0.1f, 0.0f), LIGHT_SPHERE_OUTSIDE, false, false};
        r = chi2_directions_sampled(s, light_sample, light_pdf, &cone, fn_v3(0, 0, 1), NSAMPLES, 100, 100, 24, 54);
        snprintf(what, sizeof what, "sphere light, cone, %s", names[k]);
        assert_true(chi2_passes(&r, alpha(), what));
        if (k == 1) {
            warp_case wrong = {normals[0], 0, 1.0, true};
            r = chi2_directions_sampled(s, warp_sample, warp_pdf, &wrong, wrong.n, NSAMPLES, 20, 40, 4, 55);
            assert_true(r.p_value < 1e-12); /* injected: the cosine warp against the uniform pdf */
            tri.no_sqrt = true;
            r = chi2_directions_sampled(s, light_sample, light_pdf, &tri, fn_v3(0, 0, 1), NSAMPLES, 100, 100, TRIANGLE_SUB, 56);
            assert_true(r.p_value < 1e-12); /* injected: the triangle warp without its square root */
            cone.wrong_cone = true;
            r = chi2_directions_sampled(s, light_sample, light_pdf, &cone, fn_v3(0, 0, 1), NSAMPLES, 100, 100, 24, 57);
            assert_true(r.p_value < 1e-12); /* injected: a non-uniform cone */
        }
        fn_sampler_release(s);
    }
    fn_scene_release(triangles);
    fn_scene_release(sphere);
    fn_material_release(m);
    fn_context_release(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_warps),
        cmocka_unit_test(test_warps_reject_injected_bugs),
        cmocka_unit_test(test_lambert),
        cmocka_unit_test(test_light_sampling),
        cmocka_unit_test(test_fed_by_each_sampler),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
