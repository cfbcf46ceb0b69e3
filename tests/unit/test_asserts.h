/* Assertions on floating-point values shared by the unit tests (include after cmocka.h). */
#ifndef FN_TEST_ASSERTS_H
#define FN_TEST_ASSERTS_H

#include <math.h>
#include "fn_vec.h"

#define assert_near(a, b, tol)                                                                     \
    do {                                                                                           \
        double a_ = (a), b_ = (b), t_ = (tol);                                                     \
        if (!(fabs(a_ - b_) <= t_)) {                                                              \
            fail_msg("%s = %.9g, expected %s = %.9g (tolerance %.3g)", #a, a_, #b, b_, t_);        \
        }                                                                                          \
    } while (0)

#define assert_feq(a, b)                                                                           \
    do {                                                                                           \
        float a_ = (a), b_ = (b);                                                                  \
        if (!(a_ == b_)) {                                                                         \
            fail_msg("%s = %.9g, expected exactly %s = %.9g", #a, (double)a_, #b, (double)b_);     \
        }                                                                                          \
    } while (0)

#define assert_v3_near(a, b, tol)                                                                  \
    do {                                                                                           \
        fn_vec3 va_ = (a), vb_ = (b);                                                              \
        assert_near(va_.x, vb_.x, tol);                                                            \
        assert_near(va_.y, vb_.y, tol);                                                            \
        assert_near(va_.z, vb_.z, tol);                                                            \
    } while (0)

/* cmocka 1.1 compares floats only in single precision. */
#define assert_close(a, b, eps)                                                                    \
    do {                                                                                           \
        double a_ = (a), b_ = (b);                                                                 \
        if (!(fabs(a_ - b_) <= (eps))) {                                                           \
            fail_msg("%s = %.17g, expected %.17g", #a, a_, b_);                                   \
        }                                                                                          \
    } while (0)

#endif
