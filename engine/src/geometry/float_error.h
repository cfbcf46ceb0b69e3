/* Rounding-error bounds for floating-point geometry (Higham's gamma_n; pbrt-v4 chapter 6.8). */
#ifndef FN_FLOAT_ERROR_H
#define FN_FLOAT_ERROR_H

#include <float.h>

static inline float fn_gamma(int n)
{
    const float eps = FLT_EPSILON * 0.5f; /* unit roundoff */
    return ((float)n * eps) / (1.0f - (float)n * eps);
}

#endif
