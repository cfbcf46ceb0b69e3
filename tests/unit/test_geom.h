/* Shared helpers of the geometry tests (curves, patches, meshes). */
#ifndef FN_TEST_GEOM_H
#define FN_TEST_GEOM_H

#include <math.h>
#include "fn_context.h"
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

#endif
