/* Unit tests: closed triangle meshes as CSG solids (fn_implicit_mesh). Analytic entry points and
 * outward normals (both the hit's and the surface view's, which the renderer shades with) of a mesh
 * cube minus a sphere and of a mesh sphere intersected with a slab; open and inward meshes refused;
 * CSG of a mesh cube, and of two mesh boxes, agreeing ray by ray with the same solids as exact
 * distance functions.
 * Injected bugs these catch (tried): the mesh's inside test always false (the sphere's inner wall
 * in the cube is lost, the insides fail); the value not vanishing on the surface (offset by 1:
 * the surface-view normals turn wrong). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "fn_implicit.h"
#include "fn_mesh.h"
#include "fn_mesh_process.h"
#include "test_geom.h"

static fn_ray ray(fn_vec3 o, fn_vec3 d) { return (fn_ray){o, fn_normalize(d), 0.0f, INFINITY}; }

/* The hit's t and normal, and the normal the surface view gives at the hit point. */
static void expect_hit(const fn_implicit *s, fn_ray r, double t_expect, fn_vec3 n_expect, double tol, double ncos)
{
    float t;
    fn_vec3 n;
    if (!fn_implicit_intersect(s, &r, &t, &n)) {
        fail_msg("expected a hit at t = %g", t_expect);
    }
    assert_near(t, t_expect, tol);
    n_expect = fn_normalize(n_expect);
    if (!(fn_dot(n, n_expect) >= ncos)) {
        fail_msg("normal (%g, %g, %g), expected (%g, %g, %g)", n.x, n.y, n.z, n_expect.x, n_expect.y, n_expect.z);
    }
    fn_surface view = fn_implicit_surface(s);
    fn_vec3 ns = view.ops->normal(view.data, fn_add(r.org, fn_scale(r.dir, t)));
    if (!(fn_dot(ns, n_expect) >= ncos)) {
        fail_msg("surface-view normal (%g, %g, %g), expected (%g, %g, %g)", ns.x, ns.y, ns.z, n_expect.x, n_expect.y,
                 n_expect.z);
    }
}

static void expect_miss(const fn_implicit *s, fn_ray r)
{
    float t;
    fn_vec3 n;
    assert_false(fn_implicit_intersect(s, &r, &t, &n));
}

static fn_mesh *box_mesh(fn_vec3 lo, fn_vec3 hi, bool open_top, bool inward)
{
    static const uint32_t quads[24] = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 2, 3, 7, 6, 1, 2, 6, 5, 0, 4, 7, 3};
    fn_mesh *m = NULL;
    assert_int_equal(fn_mesh_create(ctx, &m), FN_OK);
    for (int i = 0; i < 8; ++i) {
        fn_vec3 p = fn_v3((i == 1 || i == 2 || i == 5 || i == 6) ? hi.x : lo.x, (i == 2 || i == 3 || i == 6 || i == 7) ? hi.y : lo.y,
                          i >= 4 ? hi.z : lo.z);
        assert_int_equal(fn_mesh_add_vertex(m, p, NULL), FN_OK);
    }
    for (int f = 0; f < 6; ++f) {
        if (open_top && f == 1) {
            continue;
        }
        uint32_t q[4];
        for (int k = 0; k < 4; ++k) {
            q[k] = quads[4 * f + (inward ? 3 - k : k)];
        }
        assert_int_equal(fn_mesh_add_face(m, q, 4), FN_OK);
    }
    return m;
}

static fn_implicit *mesh_solid(const fn_mesh *m)
{
    fn_implicit *s = NULL;
    if (fn_implicit_mesh(ctx, m, &s) != FN_OK) {
        fail_msg("%s", fn_context_error(ctx));
    }
    return s;
}

static fn_implicit *box_solid(fn_vec3 lo, fn_vec3 hi)
{
    fn_mesh *m = box_mesh(lo, hi, false, false);
    fn_implicit *s = mesh_solid(m);
    fn_mesh_release(m);
    return s;
}

static fn_implicit *sdf_solid(fn_sdf *sdf)
{
    fn_implicit *s = NULL;
    assert_int_equal(fn_implicit_sdf(ctx, sdf, &s), FN_OK);
    return s;
}

static fn_implicit *sdf_sphere(fn_vec3 c, float r)
{
    fn_sdf *t = NULL;
    assert_int_equal(fn_sdf_sphere(ctx, c, r, &t), FN_OK);
    return sdf_solid(t);
}

static fn_implicit *sdf_box(fn_vec3 lo, fn_vec3 hi)
{
    fn_sdf *t = NULL;
    assert_int_equal(fn_sdf_box(ctx, fn_scale(fn_add(lo, hi), 0.5f), fn_scale(fn_sub(hi, lo), 0.5f), 0.0f, &t), FN_OK);
    return sdf_solid(t);
}

static fn_implicit *csg(const char *op, fn_implicit *a, fn_implicit *b)
{
    fn_implicit *s = NULL;
    assert_int_equal(fn_implicit_csg(ctx, op, a, b, &s), FN_OK);
    return s;
}

static void test_cube_minus_sphere(void **state)
{
    (void)state;
    /* [-1, 1]^3 minus the sphere of radius 1.2: eight corner pieces, hollowed by the sphere */
    fn_implicit *s = csg("difference", box_solid(fn_v3(-1, -1, -1), fn_v3(1, 1, 1)), sdf_sphere(fn_v3(0, 0, 0), 1.2f));
    const double tol = 1e-4, ncos = 0.9999; /* sphere tracing: 1e-5 of the sphere's 4.2 diagonal */
    expect_hit(s, ray(fn_v3(-5, 0.9f, 0.9f), fn_v3(1, 0, 0)), 4.0, fn_v3(-1, 0, 0), tol, ncos);
    expect_hit(s, ray(fn_v3(0.9f, -0.95f, 5), fn_v3(0, 0, -1)), 4.0, fn_v3(0, 0, 1), tol, ncos);
    expect_hit(s, ray(fn_v3(0.92f, 5, -0.93f), fn_v3(0, -1, 0)), 4.0, fn_v3(0, 1, 0), tol, ncos);
    /* the cube's face at x = -1 lies inside the sphere here, and the sphere outside the cube */
    expect_miss(s, ray(fn_v3(-5, 0, 0), fn_v3(1, 0, 0)));
    expect_miss(s, ray(fn_v3(0.3f, -0.2f, 5), fn_v3(0, 0, -1)));
    /* at y = z = 0.7 the ray enters the cube, leaves it into the sphere's hollow, and enters again */
    fn_ray r = ray(fn_v3(-5, 0.7f, 0.7f), fn_v3(1, 0, 0));
    expect_hit(s, r, 4.0, fn_v3(-1, 0, 0), tol, ncos);
    double x = sqrt(1.44 - 2.0 * 0.7f * 0.7f);
    r.tmin = 4.01f;
    expect_hit(s, r, 5.0 - x, fn_v3((float)x, -0.7f, -0.7f), tol, ncos); /* the hollow's wall faces its centre */
    r.tmin = (float)(5.0 - x) + 0.01f;
    expect_hit(s, r, 5.0 + x, fn_v3((float)-x, -0.7f, -0.7f), tol, ncos);
    r.tmin = (float)(5.0 + x) + 0.01f;
    expect_hit(s, r, 6.0, fn_v3(1, 0, 0), tol, ncos);
    assert_true(fn_implicit_inside(s, fn_v3(0.95f, 0.95f, 0.95f)));
    assert_true(fn_implicit_inside(s, fn_v3(-0.9f, 0.8f, -0.85f)));
    assert_false(fn_implicit_inside(s, fn_v3(0, 0, 0)));
    assert_false(fn_implicit_inside(s, fn_v3(0.5f, 0.5f, 0.5f)));
    assert_false(fn_implicit_inside(s, fn_v3(1.2f, 1.1f, 1.1f)));
    fn_implicit_release(s);
}

static void test_mesh_sphere_and_slab(void **state)
{
    (void)state;
    /* 5120 triangles, edges about 0.066: the polyhedron lies within 1e-3 of the sphere inside it,
     * and its face normals within 3 degrees of the sphere's */
    fn_mesh *ico = icosphere(4);
    fn_implicit *s = csg("intersection", mesh_solid(ico), sdf_box(fn_v3(-0.5f, -2, -2), fn_v3(0.5f, 2, 2)));
    fn_mesh_release(ico);
    const double exact = 1e-4, exact_cos = 0.9999, poly = 2e-3, poly_cos = 0.998;
    expect_hit(s, ray(fn_v3(-5, 0, 0), fn_v3(1, 0, 0)), 4.5, fn_v3(-1, 0, 0), exact, exact_cos);
    expect_hit(s, ray(fn_v3(5, 0.6f, -0.1f), fn_v3(-1, 0, 0)), 4.5, fn_v3(1, 0, 0), exact, exact_cos);
    expect_hit(s, ray(fn_v3(0, 0, -5), fn_v3(0, 0, 1)), 4.0, fn_v3(0, 0, -1), poly, poly_cos);
    expect_hit(s, ray(fn_v3(0, -5, 0), fn_v3(0, 1, 0)), 4.0, fn_v3(0, -1, 0), poly, poly_cos);
    double z = sqrt(1.0 - 0.09);
    expect_hit(s, ray(fn_v3(0.3f, 0, 5), fn_v3(0, 0, -1)), 5.0 - z, fn_v3(0.3f, 0, (float)z), poly, poly_cos);
    /* outside the slab the sphere is cut away */
    expect_miss(s, ray(fn_v3(0.7f, 0, 5), fn_v3(0, 0, -1)));
    expect_miss(s, ray(fn_v3(-5, 1.05f, 0), fn_v3(1, 0, 0)));
    assert_true(fn_implicit_inside(s, fn_v3(0, 0, 0)));
    assert_true(fn_implicit_inside(s, fn_v3(0.4f, 0.3f, -0.7f)));
    assert_false(fn_implicit_inside(s, fn_v3(0.7f, 0, 0)));
    assert_false(fn_implicit_inside(s, fn_v3(0, 0, 1.01f)));
    fn_implicit_release(s);
}

static void test_open_and_inward_meshes_refused(void **state)
{
    (void)state;
    fn_implicit *s = (fn_implicit *)0x1;
    fn_mesh *open = box_mesh(fn_v3(-1, -1, -1), fn_v3(1, 1, 1), true, false);
    assert_int_equal(fn_implicit_mesh(ctx, open, &s), FN_ERROR_INPUT);
    assert_null(s);
    assert_non_null(strstr(fn_context_error(ctx), "not closed (4 boundary"));
    fn_mesh_release(open);
    fn_mesh *inward = box_mesh(fn_v3(-1, -1, -1), fn_v3(1, 1, 1), false, true);
    assert_int_equal(fn_implicit_mesh(ctx, inward, &s), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "wind inward"));
    fn_mesh_release(inward);
}

/* The same CSG with mesh operands and with exact distance functions, on rays from all around
 * aimed into the solid: the same hits (t within the sphere tracer's tolerance) and normals. */
static void agree(fn_implicit *with_mesh, fn_implicit *exact, uint64_t seed, uint32_t nrays)
{
    fn_rng rng = fn_rng_seeded(seed, 7);
    uint32_t hits = 0;
    for (uint32_t i = 0; i < nrays; ++i) {
        fn_vec3 o = fn_scale(fn_normalize(rand_point(&rng, 1.0f)), 4.0f), aim = rand_point(&rng, 1.3f);
        fn_ray r = ray(o, fn_sub(aim, o));
        float ta, tb;
        fn_vec3 na, nb;
        bool ha = fn_implicit_intersect(with_mesh, &r, &ta, &na), hb = fn_implicit_intersect(exact, &r, &tb, &nb);
        if (ha != hb) {
            fail_msg("ray %u: mesh CSG %s, exact CSG %s", i, ha ? "hits" : "misses", hb ? "hits" : "misses");
        }
        if (ha) {
            ++hits;
            /* sphere tracing stops within its tolerance (about 3.5e-5 here) of the surface, so the
             * distance along the normal is what must agree; along the ray that grows at grazing
             * angles */
            double off_surface = fabs(ta - tb) * fabs(fn_dot(na, r.dir));
            if (!(off_surface <= 1e-4 && fabs(ta - tb) <= 0.05 && fn_dot(na, nb) >= 0.9999f)) {
                fail_msg("ray %u: t %.7g vs %.7g, normal (%g, %g, %g) vs (%g, %g, %g)", i, ta, tb, na.x, na.y, na.z,
                         nb.x, nb.y, nb.z);
            }
        }
    }
    assert_true(hits > nrays / 4 && hits < nrays); /* both outcomes exercised */
    fn_implicit_release(with_mesh);
    fn_implicit_release(exact);
}

static void test_mesh_csg_agrees_with_exact(void **state)
{
    (void)state;
    fn_vec3 lo = fn_v3(-1, -1, -1), hi = fn_v3(1, 1, 1);
    agree(csg("difference", box_solid(lo, hi), sdf_sphere(fn_v3(0.3f, 0.2f, 0.1f), 1.15f)),
          csg("difference", sdf_box(lo, hi), sdf_sphere(fn_v3(0.3f, 0.2f, 0.1f), 1.15f)), 1, 1500);
    /* two meshes: a box minus a box through one corner, and unions of the two */
    fn_vec3 lo2 = fn_v3(0.2f, -0.3f, 0.1f), hi2 = fn_v3(1.4f, 1.3f, 1.2f);
    agree(csg("difference", box_solid(lo, hi), box_solid(lo2, hi2)),
          csg("difference", sdf_box(lo, hi), sdf_box(lo2, hi2)), 2, 1000);
    agree(csg("union", box_solid(lo, hi), box_solid(lo2, hi2)), csg("union", sdf_box(lo, hi), sdf_box(lo2, hi2)), 3,
          500);
    agree(csg("intersection", box_solid(lo, hi), sdf_sphere(fn_v3(0, 0, 0), 1.3f)),
          csg("intersection", sdf_box(lo, hi), sdf_sphere(fn_v3(0, 0, 0), 1.3f)), 4, 500);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cube_minus_sphere),
        cmocka_unit_test(test_mesh_sphere_and_slab),
        cmocka_unit_test(test_open_and_inward_meshes_refused),
        cmocka_unit_test(test_mesh_csg_agrees_with_exact),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
