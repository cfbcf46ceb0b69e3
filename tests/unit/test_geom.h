/* Shared helpers of the geometry tests (curves, patches, meshes). */
#ifndef FN_TEST_GEOM_H
#define FN_TEST_GEOM_H

#include <math.h>
#include "fn_context.h"
#include "fn_mesh.h"
#include "fn_mesh_process.h"
#include "fn_rng.h"
#include "fn_vec.h"
#include "test_asserts.h"

/* A point uniform in [-s, s]^3. */
static inline fn_vec3 rand_point(fn_rng *r, float s)
{
    return fn_v3(s * (2.0f * fn_rng_float(r) - 1.0f), s * (2.0f * fn_rng_float(r) - 1.0f),
                 s * (2.0f * fn_rng_float(r) - 1.0f));
}

/* A unit vector, uniform on the sphere. */
static inline fn_vec3 rand_dir(fn_rng *r)
{
    float z = 2.0f * fn_rng_float(r) - 1.0f, phi = 6.2831853f * fn_rng_float(r), s = sqrtf(fmaxf(0.0f, 1.0f - z * z));
    return fn_v3(s * cosf(phi), s * sinf(phi), z);
}

/* Each geometry test file has one context for its tests, made and released by its group setup. */
static fn_context *ctx;

static inline int setup(void **state)
{
    (void)state;
    ctx = fn_context_create();
    return ctx ? 0 : -1;
}

static inline int teardown(void **state)
{
    (void)state;
    fn_context_release(ctx);
    return 0;
}

/* A geodesic sphere of radius 1: the icosahedron, Loop-subdivided `levels` times, projected. */
static inline fn_mesh *icosphere(uint32_t levels)
{
    const float g = 1.6180339887f;
    const float v[12][3] = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                            {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    static const uint32_t idx[60] = {0, 11, 5, 0, 5, 1, 0, 1, 7, 0, 7, 10, 0, 10, 11, 1, 5, 9, 5, 11, 4, 11, 10, 2,
                                     10, 7, 6, 7, 1, 8, 3, 9, 4, 3, 4, 2, 3, 2, 6, 3, 6, 8, 3, 8, 9, 4, 9, 5,
                                     2, 4, 11, 6, 2, 10, 8, 6, 7, 9, 8, 1};
    fn_mesh *m = NULL;
    assert_int_equal(fn_mesh_create(ctx, &m), FN_OK);
    for (int i = 0; i < 12; ++i) {
        assert_int_equal(fn_mesh_add_vertex(m, fn_v3(v[i][0], v[i][1], v[i][2]), NULL), FN_OK);
    }
    for (int f = 0; f < 20; ++f) {
        assert_int_equal(fn_mesh_add_face(m, idx + 3 * f, 3), FN_OK);
    }
    if (levels > 0) {
        fn_mesh *s = NULL;
        fn_mesh_op_params p = {.levels = levels};
        assert_int_equal(fn_mesh_process("loop", m, &p, &s, NULL), FN_OK);
        fn_mesh_release(m);
        m = s;
    }
    for (uint32_t i = 0; i < m->nvertices; ++i) {
        m->positions[i] = fn_normalize(m->positions[i]);
    }
    return m;
}

#endif
