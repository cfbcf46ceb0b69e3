/* fn_compare.h: an image against a reference (definitions in docs/compare.md).
 *
 * Error metrics over all finite pixel-channels, with d = test - ref:
 *   MSE = mean d^2, RMSE = sqrt(MSE), relMSE = mean d^2 / (|ref| + rel_epsilon)^2,
 *   SMAPE = mean |d| / (|test| + |ref| + smape_epsilon), PSNR = 10 log10(peak^2 / MSE) with peak the
 *   largest reference value, max abs error = max |d|.
 * Variance-aware test (as Mitsuba 3's render tests): per pixel-channel z = |d| / sqrt(var_t + var_r)
 * with the variances of the means; it accepts when the two-sided p-value 2 (1 - Phi(z)) (Student's t
 * when the variances' degrees of freedom are given, settings.test_dof) is at least
 * the per-test significance alpha_1 = 1 - (1 - alpha)^(1/N) (Sidak over the N pixel-channels), or
 * when |d| <= abs_tolerance + rel_tolerance |ref| (which decides the pixel-channels where both
 * variances are 0, such as a directly seen emitter, and deterministic references). The images agree
 * when at least min_accept of the pixel-channels accept and no value is NaN or infinite.
 * The same test is repeated on the means of block_size x block_size blocks and of the whole image
 * (variance of a block mean of n pixels = max(sum of the pixels' variances, sum of d^2) / n^2, the
 * second being unbiased for it under the null hypothesis and robust to variances underestimated
 * from few heavy-tailed samples), each level with its own Sidak
 * correction and the same min_accept: a bias of a fraction of the per-pixel noise over a region,
 * invisible pixel by pixel, rejects there. The images agree when every level passes. */
#ifndef HN_COMPARE_H
#define HN_COMPARE_H

#include <stdbool.h>
#include <stdint.h>
#include "fn_context.h"
#include "fn_image.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct hn_compare_settings {
    double alpha;          /* family-wise significance of the z-test (0.01) */
    double min_accept;     /* fraction of pixel-channels that must accept (0.9975) */
    double abs_tolerance;  /* |d| at or below this always accepts (0) */
    double rel_tolerance;  /* ... and so does |d| <= rel_tolerance |ref| (1e-5: float rounding) */
    double rel_epsilon;    /* relMSE's denominator offset (0.01) */
    double smape_epsilon;  /* SMAPE's denominator offset (0.01) */
    uint32_t block_size;   /* side of the blocks of the middle level (16); 0 leaves that level out */
    /* When > 0, the test's variance is max(var_t, ref_variance_scale x var_r): the reference's
     * variance scaled to the test's sample count (reference samples per test pixel / test spp), as
     * Mitsuba 3 does, because a variance estimated from few heavy-tailed samples is often far too
     * small where a rare bright path was not sampled. 0 (default): the test's own variance. */
    double ref_variance_scale;
    /* Degrees of freedom of the test's and the reference's variance estimates: spp - 1 for a
     * per-sample variance, K - 1 for one from K replicas (fn_sampler.h) or runs; 0 (default): many.
     * The pixel level then uses Student's t with the Welch-Satterthwaite degrees of freedom of the
     * sum; the block and image levels pool many pixels and keep the normal. */
    double test_dof, ref_dof;
} hn_compare_settings;

/* One level of the z-test: pixels (block 1), blocks, or the whole image. */
typedef struct hn_compare_level {
    uint32_t block;            /* side of its blocks in pixels (the last ones may be cut by the edge) */
    uint64_t tests;            /* blocks x 3 channels */
    uint64_t accepted;
    double accepted_fraction;
    double alpha_per_test;
    double z_threshold;
    double max_z;              /* largest finite z */
    bool pass;
} hn_compare_level;

enum { HN_COMPARE_LEVELS = 3 };

void hn_compare_settings_default(hn_compare_settings *s);

typedef struct hn_compare_result {
    uint32_t width, height;
    uint64_t pixel_channels;   /* width x height x 3 */
    uint64_t nonfinite_test;   /* pixel-channels whose mean or variance is NaN or infinite */
    uint64_t nonfinite_ref;
    double mse, rmse, rel_mse, smape, psnr; /* psnr is +inf when the images are equal */
    /* The part of rel_mse that the reference's own noise accounts for: the mean of var_ref / (|ref| +
     * rel_epsilon)^2 (0 without its variance). rel_mse minus it estimates the test's relMSE against the
     * truth, which is what comparing renderers through a noisy reference should use. */
    double rel_mse_ref_noise;
    double max_abs_error;
    bool variance_used;        /* at least one image has variance channels */
    double alpha_per_test;     /* alpha_1 */
    double z_threshold;        /* the z at which p = alpha_1 */
    double max_z;              /* largest finite z (0 without variances) */
    uint64_t accepted;         /* pixel-channels that accepted (non-finite ones never do) */
    double accepted_fraction;
    /* levels[0] is the pixel level (the fields above), then blocks and the whole image; nlevels is 3,
     * or 2 without blocks. */
    hn_compare_level levels[HN_COMPARE_LEVELS];
    int nlevels;
    /* The whole-image level per channel: the two image means and the standard deviation of their
     * difference it tested with (sqrt V of the whole image as one block), for the power of the test. */
    double image_mean_test[3], image_mean_ref[3], image_sd[3];
    bool pass;
} hn_compare_result;

/* Compares two images of the same size. Non-finite values do not make it fail (they make the
 * result fail); a size mismatch or invalid settings do (FN_ERROR_INPUT). */
fn_status hn_compare_images(fn_context *ctx, const fn_image *test, const fn_image *ref,
                            const hn_compare_settings *settings, hn_compare_result *result);

/* z of one pixel-channel: |d| / sqrt(var_t + var_r); +inf when d != 0 and both variances are 0, 0 when d = 0. */
double hn_compare_z(double mean_t, double var_t, double mean_r, double var_r);
/* Two-sided p-value of z under the standard normal. */
double hn_compare_p_value(double z);
/* Its inverse: the z whose two-sided p-value is p (z_{1 - p/2}), for p in (0, 1). */
double hn_compare_z_for_p(double p);
/* The same under Student's t with dof degrees of freedom (0 or very many: the normal), and its inverse. */
double hn_compare_t_p_value(double t, double dof);
double hn_compare_t_for_p(double p, double dof);
/* Whether one pixel-channel accepts at the per-test significance alpha1 (the tolerances, then the
 * p-value of its z under the settings' degrees of freedom); *z gets its z. */
bool hn_compare_channel_accepts(const hn_compare_settings *s, double mean_t, double var_t, double mean_r,
                                double var_r, double alpha1, double *z);

/* The degrees of freedom of an EXR's variance channels from its header: K - 1 for K replicas
 * (furnace:replicas) or runs (reference:runs, references/), else spp - 1 (furnace:spp, a per-sample
 * variance), else 0 (unknown: the normal). */
fn_status hn_compare_variance_dof(fn_context *ctx, const char *exr_path, double *dof);

/* False-colour images, 8-bit sRGB PNG, written atomically.
 * Difference: per pixel e = mean over channels of (test - ref) / scale, red for e > 0 (test brighter),
 * blue for e < 0, brightness |e| clamped to 1; scale > 0 is given, or 0 for the largest |e| in the
 * image. Non-finite pixels are green.
 * z-map: per pixel the largest z of its channels: grey z / z_threshold up to the threshold, red
 * above it (a rejecting pixel), green when non-finite. */
fn_status hn_compare_write_diff_png(fn_context *ctx, const fn_image *test, const fn_image *ref, double scale,
                                    const char *path);
fn_status hn_compare_write_zmap_png(fn_context *ctx, const fn_image *test, const fn_image *ref,
                                    const hn_compare_settings *settings, const char *path);

/* The settings and the result as a JSON object (non-finite numbers as null), written atomically;
 * extra is an optional list of nextra string pairs added as top-level fields. */
fn_status hn_compare_write_json(fn_context *ctx, const hn_compare_settings *settings,
                                const hn_compare_result *result, const fn_image_attr *extra, size_t nextra,
                                const char *path);

#ifdef __cplusplus
}
#endif
#endif
