/* Scenes with analytic answers, rendered through every integrator that should get them right
 * (with the bvh), and through every accelerator (with the default path tracer; test_render shows
 * that our own accelerators give identical bits, so the cross product adds nothing):
 *
 *   point-in-sphere  camera and a point light of intensity pi at the centre of a closed sphere of
 *                    radius 1, albedo 0.5: direct radiance rho I / (pi R^2) = 0.5, and with every
 *                    bounce L = 0.5 / (1 - rho) = 1. Not for path-uniform*, which cannot hit a point.
 *   environment      a diffuse plane of albedo rho under a constant environment L, seen from above:
 *                    each point sees only sky, so L_o = rho L exactly.
 *   polygon          a diffuse patch lit by a square emitter, direct light only (max depth 1):
 *                    irradiance by Lambert's closed form for a polygon,
 *                    E = L/2 sum_i acos(u_i . u_i+1) n . normalize(u_i x u_i+1),
 *                    averaged over the same camera rays on a 16 x 16 grid per pixel.
 *   two squares      the same patch under two square emitters of different power, so choosing a
 *                    light by power and dividing by its probability must agree (direct light only).
 *   rough metal      a white GGX conductor plane under a constant sky, seen obliquely, direct light
 *                    only: L_o = L times the directional albedo of the BSDF for each camera ray's wo,
 *                    integral of D G2 / (4 cos_o) over the hemisphere, by a midpoint quadrature of
 *                    Walter et al.'s D and Smith's uncorrelated G1(wo) G1(wi) (the conductor's
 *                    default, as Cycles 3.4) written out here, not the engine's; the
 *                    height-correlated G2 is 2.2 % brighter in this view and fails (z -5.2).
 *   phong lobe       the same with a white Blinn-Phong lobe (exponent 8, no diffuse part) seen from
 *                    straight above: its normalisation (Giesen 2009) makes the directional albedo 1
 *                    at normal incidence; the answer is the quadrature of c(e) cos^e(theta_h) cos_i
 *                    over the hemisphere for each camera ray.
 *   spot light       a diffuse plane under a spot light pointing down, faded in over its whole cone
 *                    (blend 1, Cycles' smoothstep of the cosine), direct light only: at each point
 *                    E = I cos_axis s((cos_axis - cos_half) / (1 - cos_half)) cos_surface / d^2.
 *   sphere light     a diffuse plane under an emissive sphere wholly above its horizon, direct light
 *                    only: the sphere irradiates like a point at its centre, E = pi L r^2 cos / D^2,
 *                    so L_o = rho L r^2 h / D^3 (h the centre's height, D its distance). The sphere
 *                    subtends a wide cone, so the MIS weights of BSDF samples that hit it matter.
 *
 * Tolerance: |image mean - answer| <= 3.89 standard errors of the mean (two-sided alpha = 1e-4 per
 * check), the error from the per-pixel variances of the means, plus a relative 1e-5 for float
 * rounding, which matters only where the estimator has no variance (direct light from a point).
 *
 * The same with the Sobol' samplers (test_samplers; 16 replicas, so each pixel's variance has 15
 * degrees of freedom and the image's, summed over 64 pixels, about 960: the normal critical value
 * stays right for the image mean).
 *
 * Fails on the mutants no_light_cosine (polygon scene, path-nee), no_rr_division
 * (point-in-sphere), light_choice_uniform (two squares), sphere_cone_pdf_half (sphere light,
 * path and path-mis), ggx_g2_drops_wi and ggx_alpha_linear (rough metal), phong_pdf_exponent
 * (phong lobe) and spot_fade_linear (spot light), among others (tests/mutants, ci/mutants.sh);
 * test_wrong_intensity_rejected shows that it rejects the intensity read as power (I / 4 pi). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fn_render.h"
#include "fn_sampling.h"
#include "test_support.h"

#define Z_CRITICAL 3.89
#define SIZE 8

typedef struct measured {
    double mean, std_error;
} measured;

/* sampler_name NULL: fn_render's default (independent, one replica). */
static measured render_mean_with(fn_context *ctx, const char *sampler_name, fn_scene *scene, const char *accel_name,
                                 const char *integ_name, uint32_t max_depth, uint32_t spp)
{
    fn_accel *accel;
    fn_integrator *integ;
    fn_film *film;
    fn_sampler *sampler = NULL;
    assert_int_equal(fn_accel_create(ctx, accel_name, &accel), FN_OK);
    assert_int_equal(fn_accel_build(accel, fn_scene_prims(scene)), FN_OK);
    assert_int_equal(fn_integrator_create(ctx, integ_name, &integ), FN_OK);
    fn_integrator_set_max_depth(integ, max_depth);
    assert_int_equal(fn_integrator_prepare(ctx, integ, scene, accel), FN_OK);
    const fn_camera *cam = fn_scene_camera(scene);
    if (sampler_name) {
        assert_int_equal(fn_sampler_create(ctx, sampler_name, &sampler), FN_OK);
        assert_int_equal(fn_sampler_commit(ctx, sampler, cam->width, cam->height, spp), FN_OK);
    }
    uint32_t replicas = sampler ? fn_sampler_replicas(sampler) : 1;
    assert_int_equal(fn_film_create_replicas(ctx, cam->width, cam->height, replicas, &film), FN_OK);
    fn_render_settings rs = {.spp = spp, .seed = 7, .sampler = sampler};
    fn_render_stats stats;
    assert_int_equal(fn_render(ctx, scene, accel, integ, &rs, film, &stats), FN_OK);
    assert_int_equal(stats.nonfinite, 0);
    double sum = 0.0, var = 0.0;
    uint32_t n = cam->width * cam->height;
    for (uint32_t y = 0; y < cam->height; ++y) {
        for (uint32_t x = 0; x < cam->width; ++x) {
            fn_rgb m = fn_film_mean(film, x, y), v = fn_film_variance_of_mean(film, x, y);
            sum += m.g;
            var += v.g;
        }
    }
    fn_film_release(film);
    fn_sampler_release(sampler);
    fn_integrator_release(integ);
    fn_accel_release(accel);
    return (measured){sum / n, sqrt(var) / n};
}

static measured render_mean(fn_context *ctx, fn_scene *scene, const char *accel_name, const char *integ_name,
                            uint32_t max_depth, uint32_t spp)
{
    return render_mean_with(ctx, NULL, scene, accel_name, integ_name, max_depth, spp);
}

static bool agrees(measured m, double expected, const char *what)
{
    /* plus a relative 1e-5 for the float rounding of estimators with (almost) no variance */
    double tol = Z_CRITICAL * m.std_error + 1e-5 * fabs(expected);
    bool ok = fabs(m.mean - expected) <= tol;
    print_message("%-40s mean %.6f expected %.6f (z %.2f)%s\n", what, m.mean, expected,
                  m.std_error > 0.0 ? (m.mean - expected) / m.std_error : 0.0, ok ? "" : "  <- REJECTED");
    return ok;
}

static void set_camera(fn_context *ctx, fn_scene *s, fn_vec3 eye, fn_vec3 target, fn_vec3 up, float fov)
{
    fn_camera cam;
    assert_int_equal(fn_camera_init(ctx, &cam, eye, target, up, fov, SIZE, SIZE), FN_OK);
    fn_scene_set_camera(s, &cam);
}

static fn_scene *point_in_sphere(fn_context *ctx, float intensity)
{
    fn_scene *s;
    assert_int_equal(fn_scene_create(ctx, &s), FN_OK);
    fn_material_desc d = {.model = "diffuse", .diffuse = {.albedo = fn_rgb3(0.5f, 0.5f, 0.5f)}};
    uint32_t mat = test_add_material(s, ctx, d);
    fn_sphere sp = {fn_v3(0, 0, 0), 1.0f};
    assert_int_equal(fn_scene_add_sphere(s, &sp, mat), FN_OK);
    fn_light_desc l = {.kind = FN_LIGHT_POINT, .position = fn_v3(0, 0, 0),
                       .intensity = fn_rgb3(intensity, intensity, intensity)};
    assert_int_equal(fn_scene_add_light(s, &l), FN_OK);
    set_camera(ctx, s, fn_v3(0, 0, 0), fn_v3(0, 0, 1), fn_v3(0, 1, 0), 90.0f);
    assert_int_equal(fn_scene_commit(s), FN_OK);
    return s;
}

static void add_quad(fn_scene *s, fn_vec3 a, fn_vec3 b, fn_vec3 c, fn_vec3 d, uint32_t mat)
{
    fn_triangle t1 = {a, b, c}, t2 = {a, c, d};
    assert_int_equal(fn_scene_add_triangle(s, &t1, mat), FN_OK);
    assert_int_equal(fn_scene_add_triangle(s, &t2, mat), FN_OK);
}

#define ENV_ALBEDO 0.6f
#define ENV_RADIANCE 0.75f

/* A new scene holding the square y = 0, |x|, |z| <= half, of material d, normal +y
 * (counter-clockwise seen from above): the receiver of the scenes below. */
static fn_scene *scene_with_plane(fn_context *ctx, fn_material_desc d, float half)
{
    fn_scene *s;
    assert_int_equal(fn_scene_create(ctx, &s), FN_OK);
    uint32_t mat = test_add_material(s, ctx, d);
    add_quad(s, fn_v3(-half, 0, -half), fn_v3(-half, 0, half), fn_v3(half, 0, half), fn_v3(half, 0, -half), mat);
    return s;
}

static fn_material_desc diffuse_grey(double albedo)
{
    float a = (float)albedo;
    return (fn_material_desc){.model = "diffuse", .diffuse = {.albedo = fn_rgb3(a, a, a)}};
}

/* The plane of material d under a constant sky of the given radiance, seen from eye looking at the
 * origin. */
static fn_scene *plane_under_sky(fn_context *ctx, fn_material_desc d, float radiance, fn_vec3 eye, fn_vec3 up, float fov)
{
    fn_scene *s = scene_with_plane(ctx, d, 10.0f);
    fn_light_desc l = {.kind = FN_LIGHT_ENVIRONMENT, .radiance = fn_rgb3(radiance, radiance, radiance)};
    assert_int_equal(fn_scene_add_light(s, &l), FN_OK);
    set_camera(ctx, s, eye, fn_v3(0, 0, 0), up, fov);
    assert_int_equal(fn_scene_commit(s), FN_OK);
    return s;
}

static fn_scene *plane_under_environment(fn_context *ctx)
{
    return plane_under_sky(ctx, diffuse_grey(ENV_ALBEDO), ENV_RADIANCE, fn_v3(0, 3, 0), fn_v3(0, 0, 1), 40.0f);
}

#define POLY_ALBEDO 0.8f

/* A square emitter in a plane y = const, emitting downwards. */
typedef struct square_light {
    fn_vec3 corner[4];
    float radiance;
} square_light;

static square_light square_at(float x0, float x1, float z0, float z1, float y, float radiance)
{
    /* counter-clockwise seen from below */
    return (square_light){{{x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1}}, radiance};
}

/* The square of the polygon scene, and the brighter, smaller, higher one the two-square scene adds
 * (power 3.6 against 2, so choosing by power picks it 64 % of the time, not half). */
static square_light polygon_light(int k)
{
    return k == 0 ? square_at(-0.5f, 0.5f, -0.5f, 0.5f, 1.0f, 2.0f) : square_at(1.9f, 2.5f, -0.3f, 0.3f, 1.5f, 10.0f);
}

static fn_scene *patch_under_squares(fn_context *ctx, int nlights)
{
    fn_scene *s = scene_with_plane(ctx, diffuse_grey(POLY_ALBEDO), 3.0f);
    for (int k = 0; k < nlights; ++k) {
        square_light l = polygon_light(k);
        fn_material_desc e = {.model = "emission", .emission = {.radiance = fn_rgb3(l.radiance, l.radiance, l.radiance)}};
        add_quad(s, l.corner[0], l.corner[1], l.corner[2], l.corner[3], test_add_material(s, ctx, e));
    }
    /* looking down past the first light's edge at the receiver between x = 0.6 and 1.6 */
    set_camera(ctx, s, fn_v3(1.1f, 0.9f, 0.0f), fn_v3(1.1f, 0.0f, 0.0f), fn_v3(0, 0, 1), 40.0f);
    assert_int_equal(fn_scene_commit(s), FN_OK);
    return s;
}

/* Lambert's formula for the irradiance at x (normal n) from a polygon of radiance L. */
static double polygon_irradiance(fn_vec3 x, fn_vec3 n, const fn_vec3 *poly, int count, double radiance)
{
    double sum = 0.0;
    for (int i = 0; i < count; ++i) {
        fn_vec3 a = fn_normalize(fn_sub(poly[i], x)), b = fn_normalize(fn_sub(poly[(i + 1) % count], x));
        double angle = acos(fmax(-1.0, fmin(1.0, (double)fn_dot(a, b))));
        sum += angle * fn_dot(n, fn_normalize(fn_cross(a, b)));
    }
    return 0.5 * radiance * fabs(sum);
}

#define SPHERE_ALBEDO 0.7f
#define SPHERE_RADIANCE 3.0f
static const fn_sphere emitter_sphere = {{0.0f, 2.0f, 0.0f}, 1.0f};

static fn_scene *plane_under_sphere(fn_context *ctx)
{
    fn_scene *s = scene_with_plane(ctx, diffuse_grey(SPHERE_ALBEDO), 10.0f);
    fn_material_desc e = {.model = "emission",
                          .emission = {.radiance = fn_rgb3(SPHERE_RADIANCE, SPHERE_RADIANCE, SPHERE_RADIANCE)}};
    assert_int_equal(fn_scene_add_sphere(s, &emitter_sphere, test_add_material(s, ctx, e)), FN_OK);
    /* below the sphere's bottom (y = 1), looking down at the receiver around x = 1.5 */
    set_camera(ctx, s, fn_v3(1.5f, 0.9f, 0.0f), fn_v3(1.5f, 0.0f, 0.0f), fn_v3(0, 0, 1), 40.0f);
    assert_int_equal(fn_scene_commit(s), FN_OK);
    return s;
}

#define METAL_ROUGHNESS 0.7f /* alpha = roughness^2 = 0.49 */

static fn_scene *metal_under_sky(fn_context *ctx)
{
    fn_material_desc d = {.model = "conductor", .conductor = {.specular = fn_rgb3(1, 1, 1), .roughness = METAL_ROUGHNESS}};
    /* 60 degrees from the normal, a narrow view of the plane around the origin */
    return plane_under_sky(ctx, d, 1.0f, fn_v3(0, 1.0f, 1.7320508f), fn_v3(0, 1, 0), 2.0f);
}

static double ggx_lambda(double cos_t, double alpha)
{
    double tan2 = (1.0 - cos_t * cos_t) / (cos_t * cos_t);
    return 0.5 * (-1.0 + sqrt(1.0 + alpha * alpha * tan2));
}

/* f(wo, wi) |cos_i| of a white lobe, given cos_o, cos_i and cos_h = n.h. */
typedef double (*lobe_fn)(double cos_o, double cos_i, double cos_h, double param);

/* The directional albedo for cos_o = n.wo: the integral of the lobe over the upper hemisphere,
 * midpoint rule over (cos_i, phi) with wo = (sin_o, 0, cos_o), wi = (sin_i cos phi, sin_i sin phi,
 * cos_i) and h = (wo + wi) / |wo + wi|. */
static double directional_albedo(double cos_o, lobe_fn lobe, double param)
{
    const int nc = 400, np = 400;
    const double pi = 3.14159265358979323846;
    double sin_o = sqrt(1.0 - cos_o * cos_o), sum = 0.0;
    for (int i = 0; i < nc; ++i) {
        double ci = (i + 0.5) / nc, si = sqrt(1.0 - ci * ci);
        for (int j = 0; j < np; ++j) {
            double phi = 2.0 * pi * (j + 0.5) / np;
            double hx = sin_o + si * cos(phi), hy = si * sin(phi), hz = cos_o + ci;
            sum += lobe(cos_o, ci, hz / sqrt(hx * hx + hy * hy + hz * hz), param);
        }
    }
    return sum * 2.0 * pi / ((double)nc * np);
}

/* The white GGX conductor: D(h) G2(wo, wi) / (4 cos_o cos_i) times cos_i. */
static double ggx_lobe(double cos_o, double cos_i, double cos_h, double alpha)
{
    double a2 = alpha * alpha, t = (a2 - 1.0) * cos_h * cos_h + 1.0;
    double dist = a2 / (3.14159265358979323846 * t * t);
    double g2 = 1.0 / ((1.0 + ggx_lambda(cos_o, alpha)) * (1.0 + ggx_lambda(cos_i, alpha))); /* uncorrelated */
    return dist * g2 / (4.0 * cos_o);
}

#define PHONG_EXPONENT 8.0

static fn_scene *phong_under_sky(fn_context *ctx)
{
    fn_material_desc d = {.model = "phong",
                          .phong = {.albedo = fn_rgb3(0, 0, 0), .specular = fn_rgb3(1, 1, 1), .exponent = (float)PHONG_EXPONENT}};
    return plane_under_sky(ctx, d, 1.0f, fn_v3(0, 2, 0), fn_v3(0, 0, 1), 2.0f);
}

/* The white Blinn-Phong lobe c(e) cos^e(theta_h) times cos_i, with
 * c(e) = (e + 2)(e + 4) / (8 pi (2^(-e/2) + e)). */
static double phong_lobe(double cos_o, double cos_i, double cos_h, double e)
{
    (void)cos_o;
    double c = (e + 2.0) * (e + 4.0) / (8.0 * 3.14159265358979323846 * (pow(2.0, -0.5 * e) + e));
    return c * pow(cos_h, e) * cos_i;
}

/* The radiance the plane y = 0 sends towards the camera from p, with cos_o = n.wo. */
typedef double (*plane_radiance_fn)(fn_vec3 p, double cos_o, const void *user);

/* The exact image mean of a scene whose camera sees nothing but the plane y = 0: the radiance at
 * the points the camera's rays reach, on a grid x grid lattice per pixel. */
static double plane_image_mean(const fn_scene *s, uint32_t grid, plane_radiance_fn radiance, const void *user)
{
    const fn_camera *cam = fn_scene_camera(s);
    double sum = 0.0;
    for (uint32_t y = 0; y < cam->height * grid; ++y) {
        for (uint32_t x = 0; x < cam->width * grid; ++x) {
            fn_ray r = fn_camera_ray(cam, (x + 0.5f) / (float)grid, (y + 0.5f) / (float)grid);
            float t = -r.org.y / r.dir.y;
            fn_vec3 p = fn_add(r.org, fn_scale(r.dir, t));
            sum += radiance(p, -r.dir.y / sqrt((double)fn_dot(r.dir, r.dir)), user);
        }
    }
    return sum / ((double)cam->width * cam->height * grid * grid);
}

/* The lobes' albedo varies little across a pixel in these narrow views: a 2 x 2 lattice serves. */
static double metal_radiance(fn_vec3 p, double cos_o, const void *user)
{
    (void)p, (void)user;
    return directional_albedo(cos_o, ggx_lobe, (double)METAL_ROUGHNESS * METAL_ROUGHNESS);
}

static double phong_radiance(fn_vec3 p, double cos_o, const void *user)
{
    (void)p, (void)user;
    return directional_albedo(cos_o, phong_lobe, PHONG_EXPONENT);
}

#define SPOT_ALBEDO 0.6
#define SPOT_INTENSITY 5.0f
#define SPOT_HEIGHT 1.0f

static fn_scene *plane_under_spot(fn_context *ctx)
{
    fn_scene *s = scene_with_plane(ctx, diffuse_grey(SPOT_ALBEDO), 10.0f);
    fn_light_desc l = {.kind = FN_LIGHT_SPOT, .position = fn_v3(0, SPOT_HEIGHT, 0), .direction = fn_v3(0, -1, 0),
                       .intensity = fn_rgb3(SPOT_INTENSITY, SPOT_INTENSITY, SPOT_INTENSITY), .spot_size = 90.0f,
                       .spot_blend = 1.0f};
    assert_int_equal(fn_scene_add_light(s, &l), FN_OK);
    /* looking down at x from about 0 to 1: the cone's centre to its edge on the plane */
    set_camera(ctx, s, fn_v3(0.5f, 0.9f, 0.0f), fn_v3(0.5f, 0.0f, 0.0f), fn_v3(0, 0, 1), 60.0f);
    assert_int_equal(fn_scene_commit(s), FN_OK);
    return s;
}

/* rho / pi E under the spot. */
static double spot_radiance(fn_vec3 p, double cos_o, const void *user)
{
    (void)cos_o, (void)user;
    double cos_half = cos(45.0 * 3.14159265358979323846 / 180.0);
    double d2 = (double)p.x * p.x + (double)p.z * p.z + SPOT_HEIGHT * SPOT_HEIGHT, c = SPOT_HEIGHT / sqrt(d2);
    if (!(c > cos_half)) {
        return 0.0;
    }
    double f = (c - cos_half) / (1.0 - cos_half), smooth = f * f * (3.0 - 2.0 * f);
    return SPOT_ALBEDO / 3.14159265358979323846 * SPOT_INTENSITY * c * smooth * c / d2;
}

/* rho / pi E under the first *(const int *)user squares, by Lambert's formula. */
static double squares_radiance(fn_vec3 p, double cos_o, const void *user)
{
    (void)cos_o;
    double sum = 0.0;
    for (int k = 0; k < *(const int *)user; ++k) {
        square_light l = polygon_light(k);
        sum += POLY_ALBEDO / 3.14159265358979323846 * polygon_irradiance(p, fn_v3(0, 1, 0), l.corner, 4, l.radiance);
    }
    return sum;
}

/* rho L r^2 h / D^3 under the emissive sphere. */
static double sphere_radiance(fn_vec3 p, double cos_o, const void *user)
{
    (void)cos_o, (void)user;
    fn_vec3 c = fn_sub(emitter_sphere.centre, p);
    double dist = sqrt((double)fn_dot(c, c)), rad = emitter_sphere.radius;
    return SPHERE_ALBEDO * SPHERE_RADIANCE * rad * rad * c.y / (dist * dist * dist);
}

static double squares_answer(const fn_scene *s, int nlights) { return plane_image_mean(s, 16, squares_radiance, &nlights); }

static void test_integrators(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    static const char *const all[] = {"path", "path-mis", "path-nee", "path-uniform-rr", "path-uniform", NULL};
    fn_scene *sphere = point_in_sphere(ctx, FN_PI);
    fn_scene *env = plane_under_environment(ctx);
    fn_scene *poly = patch_under_squares(ctx, 1);
    fn_scene *two = patch_under_squares(ctx, 2);
    fn_scene *ball = plane_under_sphere(ctx);
    fn_scene *metal = metal_under_sky(ctx), *phong = phong_under_sky(ctx), *spot = plane_under_spot(ctx);
    double poly_expected = squares_answer(poly, 1), two_expected = squares_answer(two, 2);
    double ball_expected = plane_image_mean(ball, 16, sphere_radiance, NULL);
    double metal_expected = plane_image_mean(metal, 2, metal_radiance, NULL);
    double phong_expected = plane_image_mean(phong, 2, phong_radiance, NULL);
    double spot_expected = plane_image_mean(spot, 16, spot_radiance, NULL);
    char what[128];
    for (const char *const *name = all; *name; ++name) {
        bool finds_points = strncmp(*name, "path-uniform", 12) != 0;
        if (finds_points) {
            snprintf(what, sizeof what, "spot light, %s", *name);
            assert_true(agrees(render_mean(ctx, spot, "bvh", *name, 1, 16), spot_expected, what));
            snprintf(what, sizeof what, "point-in-sphere, %s", *name);
            assert_true(agrees(render_mean(ctx, sphere, "bvh", *name, 64, 32), 1.0, what));
            snprintf(what, sizeof what, "point-in-sphere direct, %s", *name);
            assert_true(agrees(render_mean(ctx, sphere, "bvh", *name, 1, 4), 0.5, what));
        }
        snprintf(what, sizeof what, "environment, %s", *name);
        assert_true(agrees(render_mean(ctx, env, "bvh", *name, 64, 64), ENV_ALBEDO * ENV_RADIANCE,
                           what));
        snprintf(what, sizeof what, "polygon, %s", *name);
        assert_true(agrees(render_mean(ctx, poly, "bvh", *name, 1, 256), poly_expected, what));
        snprintf(what, sizeof what, "two squares, %s", *name);
        assert_true(agrees(render_mean(ctx, two, "bvh", *name, 1, 256), two_expected, what));
        snprintf(what, sizeof what, "sphere light, %s", *name);
        assert_true(agrees(render_mean(ctx, ball, "bvh", *name, 1, 256), ball_expected, what));
        snprintf(what, sizeof what, "rough metal, %s", *name);
        assert_true(agrees(render_mean(ctx, metal, "bvh", *name, 1, 256), metal_expected, what));
        snprintf(what, sizeof what, "phong lobe, %s", *name);
        assert_true(agrees(render_mean(ctx, phong, "bvh", *name, 1, 256), phong_expected, what));
    }
    fn_scene_release(sphere);
    fn_scene_release(env);
    fn_scene_release(poly);
    fn_scene_release(two);
    fn_scene_release(ball);
    fn_scene_release(metal);
    fn_scene_release(phong);
    fn_scene_release(spot);
    fn_context_release(ctx);
}

static void test_accelerators(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_scene *sphere = point_in_sphere(ctx, FN_PI);
    fn_scene *env = plane_under_environment(ctx);
    fn_scene *poly = patch_under_squares(ctx, 1);
    double poly_expected = squares_answer(poly, 1);
    char what[128];
    for (size_t k = 0; fn_accel_registered(k); ++k) {
        const char *name = fn_accel_registered(k);
        snprintf(what, sizeof what, "point-in-sphere, %s", name);
        assert_true(agrees(render_mean(ctx, sphere, name, "path", 64, 16), 1.0, what));
        snprintf(what, sizeof what, "environment, %s", name);
        assert_true(agrees(render_mean(ctx, env, name, "path", 64, 16), ENV_ALBEDO * ENV_RADIANCE,
                           what));
        snprintf(what, sizeof what, "polygon, %s", name);
        assert_true(agrees(render_mean(ctx, poly, name, "path", 1, 64), poly_expected, what));
    }
    fn_scene_release(sphere);
    fn_scene_release(env);
    fn_scene_release(poly);
    fn_context_release(ctx);
}

static void test_samplers(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_scene *sphere = point_in_sphere(ctx, FN_PI);
    fn_scene *env = plane_under_environment(ctx);
    fn_scene *poly = patch_under_squares(ctx, 1);
    double poly_expected = squares_answer(poly, 1);
    static const char *const samplers[] = {"sobol", "zsobol"};
    static const char *const integrators[] = {"path", "path-nee", "path-uniform"};
    char what[128];
    for (int s = 0; s < 2; ++s) {
        for (int i = 0; i < 3; ++i) {
            if (i < 2) {
                snprintf(what, sizeof what, "point-in-sphere, %s, %s", integrators[i], samplers[s]);
                assert_true(agrees(render_mean_with(ctx, samplers[s], sphere, "bvh", integrators[i], 64,
                                                    32),
                                   1.0, what));
            }
            snprintf(what, sizeof what, "environment, %s, %s", integrators[i], samplers[s]);
            assert_true(agrees(render_mean_with(ctx, samplers[s], env, "bvh", integrators[i], 64, 64),
                               ENV_ALBEDO * ENV_RADIANCE, what));
            snprintf(what, sizeof what, "polygon, %s, %s", integrators[i], samplers[s]);
            assert_true(agrees(render_mean_with(ctx, samplers[s], poly, "bvh", integrators[i], 1, 256),
                               poly_expected, what));
        }
    }
    fn_scene_release(sphere);
    fn_scene_release(env);
    fn_scene_release(poly);
    fn_context_release(ctx);
}

/* The check has the power to reject a plausible wrong answer: the intensity read as power (I / 4 pi). */
static void test_wrong_intensity_rejected(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_scene *sphere = point_in_sphere(ctx, FN_PI / (4.0f * FN_PI));
    assert_false(agrees(render_mean(ctx, sphere, "bvh", "path", 64, 32), 1.0, "intensity read as power, point-in-sphere"));
    fn_scene_release(sphere);
    fn_context_release(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_integrators),
        cmocka_unit_test(test_accelerators),
        cmocka_unit_test(test_samplers),
        cmocka_unit_test(test_wrong_intensity_rejected),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
