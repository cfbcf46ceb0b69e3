/* Image comparison: metrics on images whose answer is known, the z-test's acceptance rate under the
 * null hypothesis and its rejection of a shifted image, non-finite values, EXR round trips and the
 * false-colour outputs. All random images come from fixed seeds. */
#define _POSIX_C_SOURCE 200809L

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "hn_compare.h"
#include "fn_image.h"
#include "hn_reference.h"
#include "fn_rng.h"
#include "image/oiio_bridge.h"
#include "test_asserts.h"
#include "test_context.h"

static fn_image *constant_image(fn_context *ctx, uint32_t w, uint32_t h, float value, float variance,
                                bool has_variance)
{
    fn_image *im = NULL;
    assert_int_equal(fn_image_create(ctx, w, h, has_variance, &im), FN_OK);
    for (size_t k = 0; k < (size_t)w * h * 3; k++) {
        fn_image_mean(im)[k] = value;
        if (has_variance) {
            fn_image_variance(im)[k] = variance;
        }
    }
    return im;
}

static double gaussian(fn_rng *r)
{
    double u1 = 1.0 - fn_rng_double(r), u2 = fn_rng_double(r);
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

/* A noisy estimate of `truth`: each pixel-channel is truth + shift + N(0, sigma^2) and claims
 * variance sigma^2, varying sigma across the image so the test is not one of equal variances. */
static fn_image *noisy_image(fn_context *ctx, uint32_t w, uint32_t h, double truth, double shift, uint64_t seed)
{
    fn_image *im = NULL;
    assert_int_equal(fn_image_create(ctx, w, h, true, &im), FN_OK);
    fn_rng r = fn_rng_seeded(seed, 7);
    for (size_t k = 0; k < (size_t)w * h * 3; k++) {
        double sigma = 0.01 * truth * (1.0 + (double)(k % 5));
        fn_image_mean(im)[k] = (float)(truth + shift * sigma + sigma * gaussian(&r));
        fn_image_variance(im)[k] = (float)(sigma * sigma);
    }
    return im;
}

/* Student's t against closed forms (1 and 2 degrees of freedom) and tables (10 and 30). */
static void test_student_t(void **state)
{
    (void)state;
    assert_close(hn_compare_t_p_value(1.0, 1.0), 0.5, 1e-12);
    assert_close(hn_compare_t_p_value(3.0, 1.0), 1.0 - 2.0 / 3.14159265358979323846 * atan(3.0), 1e-12);
    assert_close(hn_compare_t_p_value(1.0, 2.0), 1.0 - 1.0 / sqrt(3.0), 1e-12);
    assert_close(hn_compare_t_p_value(40.0, 2.0), 1.0 - 40.0 / sqrt(1602.0), 1e-12);
    assert_close(hn_compare_t_p_value(2.228138852, 10.0), 0.05, 1e-8);
    assert_close(hn_compare_t_p_value(2.749995652, 30.0), 0.01, 1e-8);
    assert_close(hn_compare_t_for_p(0.05, 10.0), 2.228138852, 1e-7);
    assert_close(hn_compare_t_p_value(0.0, 5.0), 1.0, 1e-15);
    /* far tails, as the Sidak-corrected alpha of a large image asks: the inverse round-trips */
    double t = hn_compare_t_for_p(5e-8, 15.0);
    assert_close(hn_compare_t_p_value(t, 15.0) / 5e-8, 1.0, 1e-6);
    assert_true(t > hn_compare_z_for_p(5e-8) + 2.0);
    /* many degrees of freedom: the normal; 0: the normal by definition */
    assert_close(hn_compare_t_p_value(4.0, 1e6) / hn_compare_p_value(4.0), 1.0, 1e-4);
    assert_true(hn_compare_t_p_value(4.0, 0.0) == hn_compare_p_value(4.0));
}

/* K replicas per pixel: the mean of their means, the variance of that mean from their spread (K - 1
 * degrees of freedom). Under the null hypothesis z is then Student's t with K - 1 degrees of
 * freedom; the normal's threshold rejects far more often than alpha (with K = 4, P(|t_3| > 4.94) is
 * about 0.016 against alpha_1 = 8e-7), so the pixel level must use the t to keep its false alarms. */
static void test_replica_variance_needs_t(void **state)
{
    fn_context *ctx = *state;
    const uint32_t w = 64, h = 64, k = 4;
    fn_image *test = NULL, *ref = constant_image(ctx, w, h, 1.0f, 0.0f, true);
    assert_int_equal(fn_image_create(ctx, w, h, true, &test), FN_OK);
    fn_rng r = fn_rng_seeded(11, 3);
    for (size_t i = 0; i < (size_t)w * h * 3; i++) {
        double sum = 0.0, sum2 = 0.0;
        for (uint32_t j = 0; j < k; j++) {
            double x = 1.0 + 0.1 * gaussian(&r);
            sum += x, sum2 += x * x;
        }
        double mean = sum / k, var = (sum2 - k * mean * mean) / (k - 1);
        fn_image_mean(test)[i] = (float)mean;
        fn_image_variance(test)[i] = (float)(var / k);
    }
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    s.rel_tolerance = 0.0;
    hn_compare_result normal, student;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &normal), FN_OK);
    s.test_dof = k - 1;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &student), FN_OK);
    assert_false(normal.levels[0].pass);
    assert_true(normal.accepted_fraction < 0.995);
    assert_true(student.levels[0].pass);
    assert_true(student.accepted_fraction > 0.9995);
    assert_true(student.z_threshold > 130.0 && student.z_threshold < 150.0); /* t_3 at alpha_1 = 8.2e-7 is about 139 */
    fn_image_release(test);
    fn_image_release(ref);
}

static void test_identical_images_pass(void **state)
{
    fn_context *ctx = *state;
    fn_image *a = constant_image(ctx, 8, 4, 0.25f, 1e-4f, true);
    fn_image *b = constant_image(ctx, 8, 4, 0.25f, 1e-4f, true);
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    hn_compare_result r;
    assert_int_equal(hn_compare_images(ctx, a, b, &s, &r), FN_OK);
    assert_true(r.pass);
    assert_int_equal(r.pixel_channels, 96);
    assert_int_equal(r.accepted, 96);
    assert_close(r.mse, 0.0, 0.0);
    assert_true(isinf(r.psnr) && r.psnr > 0);
    assert_close(r.max_z, 0.0, 0.0);
    fn_image_release(a);
    fn_image_release(b);
}

/* test = ref + 0.1 exactly (in float): every metric has a closed form. */
static void test_metrics_of_a_constant_offset(void **state)
{
    fn_context *ctx = *state;
    fn_image *test = constant_image(ctx, 4, 4, 0.75f, 0.0f, false);
    fn_image *ref = constant_image(ctx, 4, 4, 0.5f, 0.0f, false);
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    hn_compare_result r;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_close(r.mse, 0.0625, 1e-15);
    assert_close(r.rmse, 0.25, 1e-15);
    assert_close(r.rel_mse, 0.0625 / (0.51 * 0.51), 1e-12);
    assert_close(r.smape, 0.25 / (1.25 + 0.01), 1e-12);
    assert_close(r.psnr, 10.0 * log10(0.25 / 0.0625), 1e-12);
    assert_close(r.max_abs_error, 0.25, 0.0);
    assert_false(r.variance_used);
    /* Without variance only the tolerance can accept: an error of 50 % must fail... */
    assert_int_equal(r.accepted, 0);
    assert_false(r.pass);
    /* ...and pass once the tolerance allows it. */
    s.rel_tolerance = 0.5;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_true(r.pass);
    fn_image_release(test);
    fn_image_release(ref);
}

static void test_z_threshold_and_sidak(void **state)
{
    fn_context *ctx = *state;
    fn_image *a = constant_image(ctx, 1, 1, 1.0f, 1.0f, true);
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    /* One pixel has three channels: alpha_1 = 1 - 0.95^(1/3). */
    s.alpha = 0.05;
    hn_compare_result r;
    assert_int_equal(hn_compare_images(ctx, a, a, &s, &r), FN_OK);
    double alpha1 = 1.0 - pow(0.95, 1.0 / 3.0);
    assert_close(r.alpha_per_test, alpha1, 1e-15);
    assert_close(hn_compare_p_value(r.z_threshold), alpha1, 1e-12);
    /* The textbook value: two-sided 5 % at z = 1.959964. */
    assert_close(hn_compare_p_value(1.959963984540054), 0.05, 1e-12);
    assert_close(hn_compare_z(1.5, 0.5, 0.5, 0.5), 1.0, 1e-15);
    assert_true(isinf(hn_compare_z(1.0, 0.0, 0.0, 0.0)));
    assert_close(hn_compare_z(1.0, 0.0, 1.0, 0.0), 0.0, 0.0);
    fn_image_release(a);
}

/* Two independent unbiased estimates of the same truth: under the null hypothesis each
 * pixel-channel rejects with probability alpha_1, so at 128x128 (49152 tests, alpha 0.01) the
 * expected number of rejections is 0.01; the pass line (99.75 %) is far away. */
static void test_unbiased_noise_passes(void **state)
{
    fn_context *ctx = *state;
    fn_image *test = noisy_image(ctx, 128, 128, 0.3, 0.0, 11);
    fn_image *ref = noisy_image(ctx, 128, 128, 0.3, 0.0, 12);
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    hn_compare_result r;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_true(r.pass);
    assert_true(r.variance_used);
    assert_true(r.accepted_fraction >= 0.9999);
    assert_true(r.max_z < r.z_threshold + 0.5);
    /* relMSE of pure noise: mean of 2 sigma^2 / (0.31)^2 with sigma = 0.003 k, k = 1..5. */
    double expect = 2.0 * 0.003 * 0.003 * (1 + 4 + 9 + 16 + 25) / 5.0 / (0.31 * 0.31);
    assert_close(r.rel_mse, expect, 0.05 * expect);
    /* Half of it is the reference's noise, read from its variance channels. */
    assert_close(r.rel_mse_ref_noise, 0.5 * expect, 0.05 * expect);
    fn_image_release(test);
    fn_image_release(ref);
}

/* The same with the test biased by 6 of its standard deviations: z about 6 / sqrt 2 = 4.2 against a
 * threshold of 4.9, so about a quarter of the pixel-channels reject: this must fail. */
static void test_biased_image_fails(void **state)
{
    fn_context *ctx = *state;
    fn_image *test = noisy_image(ctx, 128, 128, 0.3, 6.0, 11);
    fn_image *ref = noisy_image(ctx, 128, 128, 0.3, 0.0, 12);
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    hn_compare_result r;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_false(r.pass);
    assert_true(r.accepted_fraction < 0.9);
    /* A laxer pass line lets the pixel level pass (the threshold is settable); the block and image
     * means still reject the bias. */
    s.min_accept = 0.5;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_true(r.levels[0].pass);
    assert_int_equal(r.nlevels, 3);
    assert_false(r.levels[1].pass);
    assert_false(r.levels[2].pass);
    assert_false(r.pass);
    fn_image_release(test);
    fn_image_release(ref);
}

/* A bias of half a standard deviation per pixel-channel is invisible pixel by pixel but not in the
 * means of 16 x 16 blocks (z about 0.5 x 16 / sqrt 2 = 5.7 against a threshold of 4.0). */
static void test_small_bias_fails_at_block_level(void **state)
{
    fn_context *ctx = *state;
    fn_image *test = noisy_image(ctx, 128, 128, 0.3, 0.5, 11);
    fn_image *ref = noisy_image(ctx, 128, 128, 0.3, 0.0, 12);
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    hn_compare_result r;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_true(r.levels[0].pass);
    assert_int_equal(r.levels[1].block, 16);
    assert_true(r.levels[1].accepted_fraction < 0.5);
    assert_false(r.levels[2].pass);
    assert_false(r.pass);
    /* The whole-image level's numbers, by hand: sigma = 0.003 (1 + k mod 5), mean sigma 0.009 and
     * mean sigma^2 = 9e-6 x 11; the means differ by 0.5 mean sigma = 0.0045, and the variance of
     * the difference of the means is the larger of sum (var_t + var_r) / n^2 = 2 x 9.9e-5 / 16384
     * and sum d^2 / n^2 = (2 + 0.25) x 9.9e-5 / 16384 (the bias adds to d^2): sd 1.166e-4. */
    for (int c = 0; c < 3; c++) {
        assert_close(r.image_mean_ref[c], 0.3, 5e-4);
        assert_close(r.image_mean_test[c] - r.image_mean_ref[c], 0.0045, 5e-4);
        assert_close(r.image_sd[c], 1.166e-4, 0.05 * 1.166e-4);
    }
    /* Without the block level the image level alone still rejects it. */
    s.block_size = 0;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_int_equal(r.nlevels, 2);
    assert_false(r.pass);
    fn_image_release(test);
    fn_image_release(ref);
}

/* The test's variance from the reference's: an image claiming a tiny variance is judged with the
 * reference's variance scaled to its sample count instead. */
static void test_reference_variance_scale(void **state)
{
    fn_context *ctx = *state;
    fn_image *test = constant_image(ctx, 4, 4, 1.0f, 1e-8f, true);
    fn_image *ref = constant_image(ctx, 4, 4, 1.01f, 1e-6f, true);
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    hn_compare_result r;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_close(r.max_z, 0.01 / sqrt(1.01e-6), 1e-3);
    assert_false(r.levels[0].pass);
    s.ref_variance_scale = 100.0; /* test variance 1e-4: z = 0.01 / sqrt(1.01e-4) = 0.995 */
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_close(r.max_z, 0.01 / sqrt(1.01e-4), 1e-4);
    assert_true(r.levels[0].pass);
    fn_image_release(test);
    fn_image_release(ref);
}

static void test_nonfinite_values_fail(void **state)
{
    fn_context *ctx = *state;
    fn_image *test = noisy_image(ctx, 64, 64, 0.3, 0.0, 11);
    fn_image *ref = noisy_image(ctx, 64, 64, 0.3, 0.0, 12);
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    hn_compare_result r;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_true(r.pass);
    fn_image_mean(test)[100] = NAN;
    fn_image_variance(test)[7] = INFINITY;
    fn_image_mean(ref)[5] = -INFINITY;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    assert_int_equal(r.nonfinite_test, 2);
    assert_int_equal(r.nonfinite_ref, 1);
    /* 3 of 12288 pixel-channels would be within 99.75 %, but any NaN or inf fails. */
    assert_true(r.accepted_fraction > s.min_accept);
    assert_false(r.pass);
    assert_true(isfinite(r.mse));
    fn_image_release(test);
    fn_image_release(ref);
}

/* Zero variance on both sides (a directly seen emitter): equal values accept, a real difference
 * rejects. */
static void test_zero_variance_uses_the_tolerance(void **state)
{
    fn_context *ctx = *state;
    fn_image *a = constant_image(ctx, 2, 2, 17.0f, 0.0f, true);
    fn_image *b = constant_image(ctx, 2, 2, 17.0f, 0.0f, true);
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    hn_compare_result r;
    fn_image_mean(b)[0] = nextafterf(17.0f, 18.0f); /* one float ulp: 7e-8 relative */
    assert_int_equal(hn_compare_images(ctx, a, b, &s, &r), FN_OK);
    assert_int_equal(r.accepted, 12);
    fn_image_mean(b)[0] = 17.17f;
    assert_int_equal(hn_compare_images(ctx, a, b, &s, &r), FN_OK);
    assert_int_equal(r.accepted, 11);
    fn_image_release(a);
    fn_image_release(b);
}

static void test_bad_input(void **state)
{
    fn_context *ctx = *state;
    fn_image *a = constant_image(ctx, 4, 4, 1.0f, 0.0f, false);
    fn_image *b = constant_image(ctx, 4, 3, 1.0f, 0.0f, false);
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    hn_compare_result r;
    assert_int_equal(hn_compare_images(ctx, a, b, &s, &r), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "4x4"));
    s.alpha = 0.0;
    assert_int_equal(hn_compare_images(ctx, a, a, &s, &r), FN_ERROR_INPUT);
    fn_image_release(a);
    fn_image_release(b);
    fn_image_release(NULL);
}

static void temp_path(char *out, size_t len, const char *name)
{
    snprintf(out, len, "%s/test_compare-%s", FN_TEST_TMP_DIR, name);
    remove(out);
}

static void test_exr_round_trip(void **state)
{
    fn_context *ctx = *state;
    fn_image *a = noisy_image(ctx, 5, 3, 0.5, 0.0, 3);
    char path[1024];
    temp_path(path, sizeof path, "round.exr");
    fn_image_attr attrs[] = {{"furnace:scene_sha256", "abc123"}};
    assert_int_equal(fn_image_write_exr(ctx, a, path, attrs, 1), FN_OK);
    fn_image *b = NULL;
    assert_int_equal(fn_image_read_exr(ctx, path, &b), FN_OK);
    assert_int_equal(fn_image_width(b), 5);
    assert_int_equal(fn_image_height(b), 3);
    assert_true(fn_image_has_variance(b));
    assert_memory_equal(fn_image_mean(a), fn_image_mean(b), 45 * sizeof(float));
    assert_memory_equal(fn_image_variance(a), fn_image_variance(b), 45 * sizeof(float));
    char *value = NULL;
    assert_int_equal(fn_image_read_attr(ctx, path, "furnace:scene_sha256", &value), FN_OK);
    assert_string_equal(value, "abc123");
    free(value);
    assert_int_equal(fn_image_read_attr(ctx, path, "furnace:nothing", &value), FN_OK);
    assert_null(value);
    fn_image_release(a);
    fn_image_release(b);
}

static void test_exr_channel_errors(void **state)
{
    fn_context *ctx = *state;
    char path[1024];
    float px[4] = {1, 2, 3, 4};
    char err[256];
    fn_image *im = NULL;
    static const char *const partial[4] = {"R", "G", "B", "variance.R"};
    temp_path(path, sizeof path, "partial.exr");
    assert_int_equal(fn_oiio_write(path, "openexr", 1, 1, 4, partial, px, NULL, NULL, 0, err, sizeof err), FN_OIIO_OK);
    assert_int_equal(fn_image_read_exr(ctx, path, &im), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "1 of the 3"));
    assert_null(im);
    static const char *const no_blue[3] = {"R", "G", "Y"};
    temp_path(path, sizeof path, "noblue.exr");
    assert_int_equal(fn_oiio_write(path, "openexr", 1, 1, 3, no_blue, px, NULL, NULL, 0, err, sizeof err), FN_OIIO_OK);
    assert_int_equal(fn_image_read_exr(ctx, path, &im), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "'B'"));
    assert_int_equal(fn_image_read_exr(ctx, "/nonexistent/x.exr", &im), FN_ERROR_IO);
    assert_non_null(strstr(fn_context_error(ctx), "/nonexistent/x.exr"));
}

static void test_image_from_film(void **state)
{
    fn_context *ctx = *state;
    fn_film *film = NULL;
    assert_int_equal(fn_film_create(ctx, 2, 1, &film), FN_OK);
    fn_film_add_sample(film, 1, 0, fn_rgb3(1.0f, 2.0f, 3.0f));
    fn_film_add_sample(film, 1, 0, fn_rgb3(3.0f, 2.0f, 5.0f));
    fn_image *im = NULL;
    assert_int_equal(fn_image_from_film(ctx, film, &im), FN_OK);
    const float *m = fn_image_mean(im), *v = fn_image_variance(im);
    assert_close(m[3], 2.0, 0.0);
    assert_close(m[5], 4.0, 0.0);
    /* samples 1 and 3: sample variance 2, of the mean 1 */
    assert_close(v[3], 1.0, 1e-7);
    assert_close(v[4], 0.0, 0.0);
    fn_image_release(im);
    fn_film_release(film);
}

/* Runs 1, 2, 3, 6 of a pixel-channel: mean 3, sample variance 14 / 3, of the mean 14 / 12. */
static void test_combine_and_downsample(void **state)
{
    fn_context *ctx = *state;
    const float values[4] = {1, 2, 3, 6};
    fn_image *runs[4];
    for (int r = 0; r < 4; r++) {
        runs[r] = constant_image(ctx, 4, 2, values[r], 0.0f, false);
    }
    fn_image *mean = NULL, *down = NULL;
    assert_int_equal(hn_reference_combine(ctx, (const fn_image *const *)runs, 4, &mean), FN_OK);
    assert_close(fn_image_mean(mean)[5], 3.0, 1e-6);
    assert_close(fn_image_variance(mean)[5], 14.0 / 12.0, 1e-6);
    assert_int_equal(hn_reference_combine(ctx, (const fn_image *const *)runs, 1, &down), FN_ERROR_INPUT);
    /* 2 x 2 blocks: means averaged, variances / 4 (four independent pixels) */
    fn_image_mean(mean)[0] = 7.0f; /* pixel (0, 0), red */
    assert_int_equal(hn_image_downsample(ctx, mean, 2, &down), FN_OK);
    assert_int_equal(fn_image_width(down), 2);
    assert_int_equal(fn_image_height(down), 1);
    assert_close(fn_image_mean(down)[0], (7.0 + 3 * 3.0) / 4.0, 1e-6);
    assert_close(fn_image_mean(down)[3], 3.0, 1e-6);
    assert_close(fn_image_variance(down)[4], 14.0 / 12.0 / 4.0, 1e-6);
    fn_image_release(down);
    assert_int_equal(hn_image_downsample(ctx, mean, 3, &down), FN_ERROR_INPUT);
    assert_null(down);
    fn_image_release(mean);
    for (int r = 0; r < 4; r++) {
        fn_image_release(runs[r]);
    }
}

static void read_png(const char *path, float **px)
{
    int w, h, nch;
    char **names;
    char err[256];
    assert_int_equal(fn_oiio_read(path, &w, &h, &nch, &names, px, err, sizeof err), FN_OIIO_OK);
    assert_int_equal(nch, 3);
    fn_oiio_free_image(names, nch, NULL);
}

static void test_false_colour_images(void **state)
{
    fn_context *ctx = *state;
    fn_image *test = constant_image(ctx, 3, 1, 0.5f, 0.01f, true);
    fn_image *ref = constant_image(ctx, 3, 1, 0.5f, 0.01f, true);
    for (int c = 0; c < 3; c++) {
        fn_image_mean(test)[c] = 0.6f;      /* pixel 0 brighter: red, z = 0.1 / sqrt(0.02) = 0.7 */
        fn_image_mean(test)[6 + c] = 5.0f;  /* pixel 2 far off: rejects */
    }
    fn_image_mean(test)[3] = NAN; /* pixel 1 non-finite: green */
    hn_compare_settings s;
    hn_compare_settings_default(&s);
    char diff[1024], zmap[1024], json[1024];
    temp_path(diff, sizeof diff, "diff.png");
    temp_path(zmap, sizeof zmap, "zmap.png");
    temp_path(json, sizeof json, "result.json");
    assert_int_equal(hn_compare_write_diff_png(ctx, test, ref, 0.1, diff), FN_OK);
    assert_int_equal(hn_compare_write_zmap_png(ctx, test, ref, &s, zmap), FN_OK);
    float *px = NULL;
    read_png(diff, &px);
    assert_close(px[0], 1.0, 1e-6);
    assert_close(px[2], 0.0, 0.0);
    assert_close(px[4], 1.0, 0.0);
    free(px);
    read_png(zmap, &px);
    assert_true(px[0] > 0.0f && px[0] < 1.0f && px[0] == px[1]);
    assert_close(px[4], 1.0, 0.0);
    assert_close(px[6], 1.0, 0.0);
    assert_close(px[7], 0.0, 0.0);
    free(px);
    hn_compare_result r;
    assert_int_equal(hn_compare_images(ctx, test, ref, &s, &r), FN_OK);
    fn_image_attr extra[] = {{"test", "t.exr"}};
    assert_int_equal(hn_compare_write_json(ctx, &s, &r, extra, 1, json), FN_OK);
    struct stat st;
    assert_int_equal(stat(json, &st), 0);
    assert_true(st.st_size > 100);
    fn_image_release(test);
    fn_image_release(ref);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_identical_images_pass, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_metrics_of_a_constant_offset, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_z_threshold_and_sidak, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_unbiased_noise_passes, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_biased_image_fails, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_small_bias_fails_at_block_level, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_reference_variance_scale, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_nonfinite_values_fail, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_zero_variance_uses_the_tolerance, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_bad_input, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_exr_round_trip, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_exr_channel_errors, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_image_from_film, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_false_colour_images, setup_context, teardown_context),
        cmocka_unit_test_setup_teardown(test_combine_and_downsample, setup_context, teardown_context),
        cmocka_unit_test(test_student_t),
        cmocka_unit_test_setup_teardown(test_replica_variance_needs_t, setup_context, teardown_context),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
