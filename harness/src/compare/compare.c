/* Comparing an image with a reference: error metrics, the variance-aware z-test, false-colour
 * images (definitions in fn_compare.h and docs/compare.md). */
#include "hn_compare.h"

#include <jansson.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "fn_atomic_file.h"
#include "fn_mutant.h"

#define COMPARE_ERROR_MAX 512

void hn_compare_settings_default(hn_compare_settings *s)
{
    s->alpha = 0.01;
    s->min_accept = 0.9975;
    s->abs_tolerance = 0.0;
    s->rel_tolerance = 1e-5;
    s->rel_epsilon = 0.01;
    s->smape_epsilon = 0.01;
    s->block_size = 16;
    s->ref_variance_scale = 0.0;
    s->test_dof = 0.0;
    s->ref_dof = 0.0;
}

double hn_compare_p_value(double z)
{
    return erfc(fabs(z) / sqrt(2.0));
}

/* The continued fraction of the regularised incomplete beta function (modified Lentz). */
static double beta_fraction(double a, double b, double x)
{
    const double tiny = 1e-300;
    double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
    d = 1.0 / (fabs(d) < tiny ? tiny : d);
    double h = d;
    for (int m = 1; m <= 500; ++m) {
        for (int odd = 0; odd < 2; ++odd) {
            double num = odd ? -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1.0))
                             : m * (b - m) * x / ((a + 2 * m - 1.0) * (a + 2 * m));
            d = 1.0 + num * d;
            d = 1.0 / (fabs(d) < tiny ? tiny : d);
            c = 1.0 + num / c;
            c = fabs(c) < tiny ? tiny : c;
            h *= d * c;
            if (odd && fabs(d * c - 1.0) < 1e-15) return h;
        }
    }
    return h;
}

/* I_x(a, b); the fraction converges fast for x < (a + 1) / (a + b + 2), the symmetry covers the rest. */
static double incomplete_beta(double a, double b, double x)
{
    if (x <= 0.0) return 0.0;
    if (x >= 1.0) return 1.0;
    double front = exp(lgamma(a + b) - lgamma(a) - lgamma(b) + a * log(x) + b * log1p(-x));
    return x < (a + 1.0) / (a + b + 2.0) ? front * beta_fraction(a, b, x) / a
                                         : 1.0 - front * beta_fraction(b, a, 1.0 - x) / b;
}

/* Beyond this many degrees of freedom Student's t is the normal to far below any alpha used here. */
#define DOF_NORMAL 1e7

double hn_compare_t_p_value(double t, double dof)
{
    if (!(dof > 0.0) || dof >= DOF_NORMAL) {
        return hn_compare_p_value(t);
    }
    if (FN_MUTANT(compare_t_as_normal)) {
        return hn_compare_p_value(t);
    }
    return isinf(t) ? 0.0 : incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t));
}

/* Welch-Satterthwaite: the degrees of freedom of var_t + var_r when each is estimated with its own
 * (0: many). */
static double welch_dof(double var_t, double var_r, const hn_compare_settings *s)
{
    double den = (s->test_dof > 0.0 ? var_t * var_t / s->test_dof : 0.0) +
                 (s->ref_dof > 0.0 ? var_r * var_r / s->ref_dof : 0.0);
    return den > 0.0 ? (var_t + var_r) * (var_t + var_r) / den : 0.0;
}

bool hn_compare_channel_accepts(const hn_compare_settings *s, double mean_t, double var_t, double mean_r,
                                double var_r, double alpha1, double *z)
{
    var_t = fmax(var_t, s->ref_variance_scale * var_r);
    *z = hn_compare_z(mean_t, var_t, mean_r, var_r);
    return fabs(mean_t - mean_r) <= s->abs_tolerance + s->rel_tolerance * fabs(mean_r) ||
           hn_compare_t_p_value(*z, welch_dof(var_t, var_r, s)) >= alpha1;
}

double hn_compare_z(double mean_t, double var_t, double mean_r, double var_r)
{
    double d = fabs(mean_t - mean_r);
    double v = var_t + var_r;
    if (d == 0.0) {
        return 0.0;
    }
    return v > 0.0 ? d / sqrt(v) : INFINITY;
}

double hn_compare_z_for_p(double alpha) { return hn_compare_t_for_p(alpha, 0.0); }

/* By bisection: p falls monotonically in t (up to 1e6 covers 1 degree of freedom at p = 1e-6). */
double hn_compare_t_for_p(double alpha, double dof)
{
    double lo = 0.0, hi = dof > 0.0 && dof < DOF_NORMAL ? 1e7 : 40.0;
    for (int i = 0; i < 200; i++) {
        double mid = 0.5 * (lo + hi);
        if (hn_compare_t_p_value(mid, dof) > alpha) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return 0.5 * (lo + hi);
}

static bool settings_valid(const hn_compare_settings *s)
{
    return s->alpha > 0.0 && s->alpha < 1.0 && s->min_accept >= 0.0 && s->min_accept <= 1.0 &&
           s->abs_tolerance >= 0.0 && s->rel_tolerance >= 0.0 && s->rel_epsilon > 0.0 && s->smape_epsilon > 0.0 &&
           isfinite(s->abs_tolerance) && isfinite(s->rel_tolerance) && isfinite(s->rel_epsilon) &&
           isfinite(s->smape_epsilon) && s->ref_variance_scale >= 0.0 && isfinite(s->ref_variance_scale) &&
           s->test_dof >= 0.0 && isfinite(s->test_dof) && s->ref_dof >= 0.0 && isfinite(s->ref_dof);
}

static float variance_at(const fn_image *im, size_t k)
{
    const float *v = fn_image_variance_const(im);
    return v ? v[k] : 0.0f;
}

/* Per-test significance corrected for n tests (Sidak), computed without cancellation. */
static double sidak(double alpha, double n)
{
    return FN_MUTANT(compare_no_sidak) ? alpha : -expm1(log1p(-alpha) / n);
}

typedef struct channel_verdict {
    bool finite_t, finite_r;
    double z;
    bool accept;
} channel_verdict;

static channel_verdict judge(const fn_image *test, const fn_image *ref, size_t k, const hn_compare_settings *s,
                             double alpha1)
{
    channel_verdict v;
    double mt = fn_image_mean_const(test)[k], mr = fn_image_mean_const(ref)[k];
    double vt = variance_at(test, k), vr = variance_at(ref, k);
    v.finite_t = isfinite(mt) && isfinite(vt) && vt >= 0.0;
    v.finite_r = isfinite(mr) && isfinite(vr) && vr >= 0.0;
    v.z = 0.0;
    v.accept = v.finite_t && v.finite_r && hn_compare_channel_accepts(s, mt, vt, mr, vr, alpha1, &v.z);
    return v;
}

/* The z-test on the means of block x block blocks (pixels with block 1): means averaged, variances
 * summed / n^2. Non-finite pixel-channels are left out here; they fail the comparison anyway. */
static void level_test(const fn_image *test, const fn_image *ref, uint32_t block, const hn_compare_settings *s,
                       hn_compare_level *lv, hn_compare_result *whole)
{
    uint32_t w = fn_image_width(test), h = fn_image_height(test);
    uint32_t bw = (w + block - 1) / block, bh = (h + block - 1) / block;
    memset(lv, 0, sizeof *lv);
    lv->block = block;
    lv->tests = (uint64_t)bw * bh * 3;
    lv->alpha_per_test = sidak(s->alpha, (double)lv->tests);
    lv->z_threshold = hn_compare_z_for_p(lv->alpha_per_test);
    const float *mt = fn_image_mean_const(test), *mr = fn_image_mean_const(ref);
    for (uint32_t by = 0; by < bh; by++) {
        for (uint32_t bx = 0; bx < bw; bx++) {
            for (int c = 0; c < 3; c++) {
                double st = 0.0, sr = 0.0, vt = 0.0, vr = 0.0, sd2 = 0.0, n = 0.0;
                bool finite = true;
                for (uint32_t y = by * block; y < h && y < (by + 1) * block; y++) {
                    for (uint32_t x = bx * block; x < w && x < (bx + 1) * block; x++) {
                        size_t k = ((size_t)y * w + x) * 3 + (size_t)c;
                        double a = mt[k], b = mr[k], va = variance_at(test, k), vb = variance_at(ref, k);
                        if (!(isfinite(a) && isfinite(b) && isfinite(va) && isfinite(vb) && va >= 0.0 && vb >= 0.0)) {
                            finite = false;
                            continue;
                        }
                        st += a, sr += b, vt += fmax(va, s->ref_variance_scale * vb), vr += vb, n += 1.0;
                        sd2 += (a - b) * (a - b);
                    }
                }
                if (!finite && n == 0.0) {
                    continue; /* nothing to test: rejects */
                }
                double ma = st / n, mb = sr / n;
                /* Under the null hypothesis E[d^2] is each pixel's variance, so sum d^2 / n^2 is an
                 * unbiased estimate of the block mean's variance too; the larger of the two keeps
                 * a pixel whose few samples underestimate its variance from deciding. */
                double v = fmax(vt + vr, block > 1 ? sd2 : 0.0) / (FN_MUTANT(compare_block_variance_over_n) ? n : n * n);
                double z = hn_compare_z(ma, v, mb, 0.0);
                if (whole && bw * bh == 1) { /* the whole image: what its power depends on */
                    whole->image_mean_test[c] = ma;
                    whole->image_mean_ref[c] = mb;
                    whole->image_sd[c] = sqrt(v);
                }
                bool accept = finite && (fabs(ma - mb) <= s->abs_tolerance + s->rel_tolerance * fabs(mb) ||
                                         hn_compare_p_value(z) >= lv->alpha_per_test);
                lv->accepted += accept;
                if (isfinite(z) && z > lv->max_z) {
                    lv->max_z = z;
                }
            }
        }
    }
    lv->accepted_fraction = (double)lv->accepted / (double)lv->tests;
    lv->pass = lv->accepted_fraction >= s->min_accept;
}

fn_status hn_compare_images(fn_context *ctx, const fn_image *test, const fn_image *ref,
                            const hn_compare_settings *settings, hn_compare_result *r)
{
    memset(r, 0, sizeof *r);
    if (!settings_valid(settings)) {
        return fn_fail(ctx, FN_ERROR_INPUT,
                       "compare: settings out of range (alpha in (0,1), min_accept in [0,1], tolerances >= 0, "
                       "epsilons > 0)");
    }
    uint32_t w = fn_image_width(test), h = fn_image_height(test);
    if (w != fn_image_width(ref) || h != fn_image_height(ref)) {
        return fn_fail(ctx, FN_ERROR_INPUT, "compare: test image is %ux%u but the reference is %ux%u", w, h,
                       fn_image_width(ref), fn_image_height(ref));
    }
    r->width = w;
    r->height = h;
    r->pixel_channels = (uint64_t)w * h * 3;
    r->variance_used = fn_image_has_variance(test) || fn_image_has_variance(ref);
    r->alpha_per_test = sidak(settings->alpha, (double)r->pixel_channels);
    r->z_threshold = hn_compare_t_for_p(r->alpha_per_test, settings->test_dof);
    const float *mt = fn_image_mean_const(test), *mr = fn_image_mean_const(ref);
    double se = 0.0, rel = 0.0, rel_ref_noise = 0.0, smape = 0.0, peak = 0.0;
    uint64_t nfinite = 0;
    for (size_t k = 0; k < (size_t)r->pixel_channels; k++) {
        channel_verdict v = judge(test, ref, k, settings, r->alpha_per_test);
        r->nonfinite_test += !v.finite_t;
        r->nonfinite_ref += !v.finite_r;
        if (!v.finite_t || !v.finite_r) {
            continue;
        }
        nfinite++;
        r->accepted += v.accept;
        if (isfinite(v.z) && v.z > r->max_z) {
            r->max_z = v.z;
        }
        double t = mt[k], f = mr[k], d = t - f;
        se += d * d;
        double rel_scale = (fabs(f) + settings->rel_epsilon) * (fabs(f) + settings->rel_epsilon);
        rel += d * d / rel_scale;
        rel_ref_noise += variance_at(ref, k) / rel_scale;
        smape += fabs(d) / (fabs(t) + fabs(f) + settings->smape_epsilon);
        if (fabs(d) > r->max_abs_error) {
            r->max_abs_error = fabs(d);
        }
        if (f > peak) {
            peak = f;
        }
    }
    if (nfinite > 0) {
        r->mse = se / (double)nfinite;
        r->rel_mse = rel / (double)nfinite;
        r->rel_mse_ref_noise = rel_ref_noise / (double)nfinite;
        r->smape = smape / (double)nfinite;
    } else {
        r->mse = r->rel_mse = r->rel_mse_ref_noise = r->smape = r->max_abs_error = NAN;
    }
    r->rmse = sqrt(r->mse);
    r->psnr = r->mse == 0.0 ? INFINITY : (peak > 0.0 ? 10.0 * log10(peak * peak / r->mse) : NAN);
    r->accepted_fraction = (double)r->accepted / (double)r->pixel_channels;
    r->pass = r->nonfinite_test == 0 && r->nonfinite_ref == 0;
    r->levels[0] = (hn_compare_level){1, r->pixel_channels, r->accepted, r->accepted_fraction, r->alpha_per_test,
                                      r->z_threshold, r->max_z, r->accepted_fraction >= settings->min_accept};
    r->nlevels = 1;
    if (settings->block_size > 1 && settings->block_size < (w > h ? w : h)) {
        level_test(test, ref, settings->block_size, settings, &r->levels[r->nlevels++], NULL);
    }
    for (int c = 0; c < 3; c++) {
        r->image_mean_test[c] = r->image_mean_ref[c] = r->image_sd[c] = NAN;
    }
    level_test(test, ref, w > h ? w : h, settings, &r->levels[r->nlevels++], r);
    for (int l = 0; l < r->nlevels; l++) {
        r->pass = r->pass && r->levels[l].pass;
    }
    return FN_OK;
}

/* ------------------------------------------------------------------------------ false colour */

/* 8-bit code values k / 255, so the bridge's conversion reproduces k. */
static float code(double v)
{
    v = v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
    return (float)(floor(v * 255.0 + 0.5) / 255.0);
}

static fn_status check_sizes(fn_context *ctx, const fn_image *test, const fn_image *ref, const char *path)
{
    if (!path) {
        return fn_fail(ctx, FN_ERROR_INPUT, "compare: no output path");
    }
    if (fn_image_width(test) != fn_image_width(ref) || fn_image_height(test) != fn_image_height(ref)) {
        return fn_fail(ctx, FN_ERROR_INPUT, "compare: cannot write '%s': the images differ in size", path);
    }
    return FN_OK;
}

static fn_status write_rgb_png(fn_context *ctx, const fn_image *im, const float *pixels, const char *path)
{
    return fn_png_write(ctx, path, fn_image_width(im), fn_image_height(im), pixels);
}

fn_status hn_compare_write_diff_png(fn_context *ctx, const fn_image *test, const fn_image *ref, double scale,
                                    const char *path)
{
    fn_status st = check_sizes(ctx, test, ref, path);
    if (st != FN_OK) {
        return st;
    }
    if (!(scale >= 0.0) || !isfinite(scale)) {
        return fn_fail(ctx, FN_ERROR_INPUT, "compare: difference scale %g must be finite and >= 0", scale);
    }
    size_t n = (size_t)fn_image_width(test) * fn_image_height(test);
    const float *mt = fn_image_mean_const(test), *mr = fn_image_mean_const(ref);
    float *px = malloc(n * 3 * sizeof(float));
    if (!px) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "compare: out of memory for '%s'", path);
    }
    double largest = 0.0;
    for (size_t i = 0; i < n; i++) {
        double e = 0.0;
        for (int c = 0; c < 3; c++) {
            e += (double)mt[3 * i + c] - mr[3 * i + c];
        }
        e /= 3.0;
        if (isfinite(e) && fabs(e) > largest) {
            largest = fabs(e);
        }
    }
    double s = scale > 0.0 ? scale : (largest > 0.0 ? largest : 1.0);
    for (size_t i = 0; i < n; i++) {
        double e = 0.0;
        for (int c = 0; c < 3; c++) {
            e += (double)mt[3 * i + c] - mr[3 * i + c];
        }
        e /= 3.0 * s;
        float *p = &px[3 * i];
        if (!isfinite(e)) {
            p[0] = 0.0f, p[1] = 1.0f, p[2] = 0.0f;
        } else {
            p[0] = code(e > 0.0 ? e : 0.0);
            p[1] = 0.0f;
            p[2] = code(e < 0.0 ? -e : 0.0);
        }
    }
    st = write_rgb_png(ctx, test, px, path);
    free(px);
    return st;
}

fn_status hn_compare_write_zmap_png(fn_context *ctx, const fn_image *test, const fn_image *ref,
                                    const hn_compare_settings *settings, const char *path)
{
    fn_status st = check_sizes(ctx, test, ref, path);
    if (st != FN_OK) {
        return st;
    }
    if (!settings_valid(settings)) {
        return fn_fail(ctx, FN_ERROR_INPUT, "compare: settings out of range");
    }
    size_t n = (size_t)fn_image_width(test) * fn_image_height(test);
    double alpha1 = sidak(settings->alpha, (double)n * 3.0);
    double zt = hn_compare_t_for_p(alpha1, settings->test_dof);
    float *px = malloc(n * 3 * sizeof(float));
    if (!px) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "compare: out of memory for '%s'", path);
    }
    for (size_t i = 0; i < n; i++) {
        bool finite = true, reject = false;
        double zmax = 0.0;
        for (int c = 0; c < 3; c++) {
            channel_verdict v = judge(test, ref, 3 * i + (size_t)c, settings, alpha1);
            finite = finite && v.finite_t && v.finite_r;
            reject = reject || !v.accept;
            /* A channel accepted by the tolerance is never shown above the threshold. */
            zmax = fmax(zmax, v.accept ? fmin(v.z, zt) : v.z);
        }
        float *p = &px[3 * i];
        if (!finite) {
            p[0] = 0.0f, p[1] = 1.0f, p[2] = 0.0f;
        } else if (reject) {
            p[0] = 1.0f, p[1] = 0.0f, p[2] = 0.0f;
        } else {
            p[0] = p[1] = p[2] = code(zmax / zt);
        }
    }
    st = write_rgb_png(ctx, test, px, path);
    free(px);
    return st;
}

static double attr_count(fn_context *ctx, const char *path, const char *name, fn_status *st)
{
    char *text = NULL;
    if (*st == FN_OK) *st = fn_image_read_attr(ctx, path, name, &text);
    char *end = NULL;
    double v = text ? strtod(text, &end) : NAN;
    bool ok = text && end != text && *end == '\0' && v >= 1.0 && isfinite(v);
    free(text);
    return ok ? v : NAN;
}

fn_status hn_compare_variance_dof(fn_context *ctx, const char *exr_path, double *dof)
{
    fn_status st = FN_OK;
    double replicas = attr_count(ctx, exr_path, "furnace:replicas", &st);
    double spp = attr_count(ctx, exr_path, "furnace:spp", &st);
    double runs = attr_count(ctx, exr_path, "reference:runs", &st);
    *dof = replicas > 1.0 ? replicas - 1.0 : runs > 1.0 ? runs - 1.0 : spp > 1.0 ? spp - 1.0 : 0.0;
    return st;
}

/* ------------------------------------------------------------------------------ JSON */

static json_t *number(double v)
{
    return isfinite(v) ? json_real(v) : json_null();
}

static fn_status dump_json(fn_context *ctx, const char *tmp_path, const char *path, void *user)
{
    if (json_dump_file(user, tmp_path, JSON_INDENT(2) | JSON_REAL_PRECISION(10)) != 0) {
        return fn_fail(ctx, FN_ERROR_IO, "cannot write '%s'", path);
    }
    return FN_OK;
}

fn_status hn_compare_write_json(fn_context *ctx, const hn_compare_settings *s, const hn_compare_result *r,
                                const fn_image_attr *extra, size_t nextra, const char *path)
{
    if (!path) {
        return fn_fail(ctx, FN_ERROR_INPUT, "compare: no JSON path");
    }
    json_t *set = json_pack("{s:o,s:o,s:o,s:o,s:o,s:o,s:o,s:o}", "alpha", number(s->alpha), "min_accept",
                            number(s->min_accept), "abs_tolerance", number(s->abs_tolerance), "rel_tolerance",
                            number(s->rel_tolerance), "rel_epsilon", number(s->rel_epsilon), "smape_epsilon",
                            number(s->smape_epsilon), "test_dof", number(s->test_dof), "ref_dof", number(s->ref_dof));
    json_t *root = json_pack(
        "{s:o,s:I,s:I,s:I,s:I,s:I,s:o,s:o,s:o,s:o,s:o,s:o,s:b,s:o,s:o,s:o,s:I,s:o,s:b}", "settings", set, "width",
        (json_int_t)r->width, "height", (json_int_t)r->height, "pixel_channels", (json_int_t)r->pixel_channels,
        "nonfinite_test", (json_int_t)r->nonfinite_test, "nonfinite_ref", (json_int_t)r->nonfinite_ref, "mse",
        number(r->mse), "rmse", number(r->rmse), "rel_mse", number(r->rel_mse), "smape", number(r->smape), "psnr",
        number(r->psnr), "max_abs_error", number(r->max_abs_error), "variance_used", r->variance_used,
        "alpha_per_test", number(r->alpha_per_test), "z_threshold", number(r->z_threshold), "max_z",
        number(r->max_z), "accepted", (json_int_t)r->accepted, "accepted_fraction", number(r->accepted_fraction),
        "pass", r->pass);
    if (!root || json_object_set_new(root, "rel_mse_ref_noise", number(r->rel_mse_ref_noise)) != 0) {
        json_decref(root);
        return fn_fail(ctx, FN_ERROR_MEMORY, "compare: cannot build the JSON for '%s'", path);
    }
    json_t *levels = json_array();
    for (int l = 0; l < r->nlevels; l++) {
        const hn_compare_level *lv = &r->levels[l];
        json_array_append_new(levels, json_pack("{s:I,s:I,s:I,s:o,s:o,s:o,s:o,s:b}", "block", (json_int_t)lv->block,
                                                "tests", (json_int_t)lv->tests, "accepted", (json_int_t)lv->accepted,
                                                "accepted_fraction", number(lv->accepted_fraction),
                                                "alpha_per_test", number(lv->alpha_per_test), "z_threshold",
                                                number(lv->z_threshold), "max_z", number(lv->max_z), "pass",
                                                lv->pass));
    }
    json_object_set_new(root, "levels", levels);
    json_object_set_new(root, "image", json_pack("{s:[o,o,o],s:[o,o,o],s:[o,o,o]}", "mean_test",
                                                 number(r->image_mean_test[0]), number(r->image_mean_test[1]),
                                                 number(r->image_mean_test[2]), "mean_ref",
                                                 number(r->image_mean_ref[0]), number(r->image_mean_ref[1]),
                                                 number(r->image_mean_ref[2]), "sd", number(r->image_sd[0]),
                                                 number(r->image_sd[1]), number(r->image_sd[2])));
    json_object_set_new(json_object_get(root, "settings"), "block_size", json_integer(s->block_size));
    json_object_set_new(json_object_get(root, "settings"), "ref_variance_scale", number(s->ref_variance_scale));
    for (size_t i = 0; i < nextra; i++) {
        if (extra[i].name && extra[i].value) {
            json_object_set_new(root, extra[i].name, json_string(extra[i].value));
        }
    }
    fn_status st = fn_write_atomically(ctx, path, "json", dump_json, root);
    json_decref(root);
    return st;
}
