/* Shared helpers of the geometry tests (curves, patches, meshes). */
#ifndef FN_TEST_GEOM_H
#define FN_TEST_GEOM_H

#include <math.h>
#include "fn_rng.h"
#include "fn_vec.h"

#define assert_near(a, b, tol)                                                                     \
    do {                                                                                           \
        double a_ = (a), b_ = (b), t_ = (tol);                                                     \
        if (!(fabs(a_ - b_) <= t_)) {                                                              \
            fail_msg("%s = %.9g, expected %s = %.9g (tolerance %.3g)", #a, a_, #b, b_, t_);        \
        }                                                                                          \
    } while (0)

#define assert_v3_near(a, b, tol)                                                                  \
    do {                                                                                           \
        fn_vec3 va_ = (a), vb_ = (b);                                                              \
        assert_near(va_.x, vb_.x, tol);                                                            \
        assert_near(va_.y, vb_.y, tol);                                                            \
        assert_near(va_.z, vb_.z, tol);                                                            \
    } while (0)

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

#endif
