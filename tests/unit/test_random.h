/* Random points and directions for the accelerator tests (fixed seeds come from the callers). */
#ifndef FN_TEST_RANDOM_H
#define FN_TEST_RANDOM_H

#include "fn_rng.h"
#include "fn_vec.h"

/* Uniform in the cube [-scale, scale]^3. */
static inline fn_vec3 random_point(fn_rng *r, float scale)
{
    return fn_v3(scale * (2.0f * fn_rng_float(r) - 1.0f), scale * (2.0f * fn_rng_float(r) - 1.0f),
                 scale * (2.0f * fn_rng_float(r) - 1.0f));
}

/* Uniform on the unit sphere, by rejection from the cube. */
static inline fn_vec3 random_direction(fn_rng *r)
{
    for (;;) {
        fn_vec3 d = random_point(r, 1.0f);
        float l = fn_length(d);
        if (l > 1e-3f && l <= 1.0f) {
            return fn_scale(d, 1.0f / l);
        }
    }
}

#endif
