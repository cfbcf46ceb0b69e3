/* Unit tests of the mirror, dielectric and Blinn-Phong models.
 *
 * Delta lobes (mirror, glass) are checked directly: exact directions, Snell's law, the Fresnel
 * reflectance against closed-form values and an independent formula, the lobe-choice frequency.
 * Blinn-Phong gets the statistical battery of /work/shared/notes/verification.md: chi-square of
 * sample() against pdf(), per-sample weight = eval |cos| / pdf, and energy.
 *
 * Every statistical check is also run on a test-only wrapper model with an injected bug and must
 * reject it; each wrapper's comment names the bug and the check that catches it. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fn_context.h"
#include "fn_rng.h"
#include "chi2.h"
#include "fn_sampling.h"
#include "materials/material_model.h"

#define TEST_PI 3.14159265358979323846

/* ---- shared set-up ---- */

/* A normal off every axis, so that the frame construction is exercised too. */
static fn_shading tilted_shading(void)
{
    fn_shading sh = {.p = fn_v3(0.0f, 0.0f, 0.0f), .n = fn_normalize(fn_v3(0.3f, -0.5f, 0.8f))};
    return sh;
}

/* The direction at (cos theta, phi) in the frame of n; cos theta < 0 is below the surface. */
static fn_vec3 dir_at(fn_vec3 n, double cos_theta, double phi)
{
    double sin_theta = sqrt(fmax(0.0, 1.0 - cos_theta * cos_theta));
    fn_vec3 local = fn_v3((float)(sin_theta * cos(phi)), (float)(sin_theta * sin(phi)), (float)cos_theta);
    return fn_normalize(fn_local_to_world(local, n));
}

/* A material of the model as fn_material_create makes it (defaults filled); the test fails when the
 * model refuses the description. */
static fn_material make_material(const fn_bsdf_model *model, fn_material_desc d)
{
    char err[256] = "";
    const char *bad = model->validate(&d, err, sizeof err);
    if (bad) {
        fail_msg("validate: %s %s", bad, err);
    }
    return fn_model_material(model, &d);
}

static bool same_side(fn_vec3 n, fn_vec3 a, fn_vec3 b) { return fn_dot(n, a) * fn_dot(n, b) > 0.0f; }

/* ---- the chi-square p-value: the regularised upper incomplete gamma Q(a, x) of chi2.h ---- */

static double chi2_p_value(double chi2, int dof) { return chi2_gamma_q(0.5 * dof, 0.5 * chi2); }

static void test_chi2_p_value(void **state)
{
    (void)state;
    /* dof 2 is the exponential distribution: p = exp(-chi2 / 2). */
    assert_true(fabs(chi2_p_value(3.0, 2) - exp(-1.5)) < 1e-12);
    assert_true(fabs(chi2_p_value(40.0, 2) - exp(-20.0)) < 1e-20);
    /* Table values: the 1 % critical points for dof 10 and 100, the median for dof 1. */
    assert_true(fabs(chi2_p_value(23.2093, 10) - 0.01) < 1e-5);
    assert_true(fabs(chi2_p_value(135.807, 100) - 0.01) < 1e-5);
    assert_true(fabs(chi2_p_value(0.454936, 1) - 0.5) < 1e-5);
    /* Large dof (a few thousand bins), both branches: chi2 = dof is near the median. */
    double p = chi2_p_value(4999.0, 4999);
    assert_true(p > 0.49 && p < 0.51);
}

/* ---- chi-square of sample() against pdf() ----
 * Not the shared tests/unit/chi2.h: its fixed midpoint grid per bin cannot resolve a cos^500 lobe
 * at the pole (it rejects a correct Phong e = 500 at normal incidence, p = 3e-103 even with 16 x 16
 * points a bin), so the expected counts here come from adaptive Simpson integration. */

/* Bins over (phi, cos theta) in the frame of n, so each has the same solid angle. The number of cos
 * rows is even so that the horizon is a bin edge: a reflection model's pdf then is smooth inside
 * every bin (easy to integrate) and exactly 0 in every bin on the wrong side. */
#define CHI2_COS_BINS 50
#define CHI2_PHI_BINS 100
#define CHI2_BINS (CHI2_COS_BINS * CHI2_PHI_BINS)
#define CHI2_SAMPLES 1000000
#define CHI2_MIN_EXPECTED 5.0
/* The chi-square runs in this file that must accept (12 for Phong, 1 for the symmetric swap);
 * Sidak's correction keeps the chance of any false rejection at 1 %. */
#define CHI2_TESTS 13

static double chi2_alpha(void) { return chi2_sidak(0.01, CHI2_TESTS); }

typedef struct bsdf_chi2_result {
    double chi2, p, pdf_integral;
    int dof;
    long lost;          /* sample() returned false */
    char failure[256];  /* a hard failure (domain, weight, pdf = 0 where sampled), or "" */
} bsdf_chi2_result;

typedef struct pdf_integrand {
    const fn_bsdf_model *model;
    const fn_material *m;
    const fn_shading *sh;
    fn_vec3 wo, t, b; /* t, b, sh->n: the binning frame */
    double u;         /* cos theta, for the inner integral over phi */
    double phi0, phi1;
} pdf_integrand;

typedef double (*integrand_fn)(const void *ctx, double x);

/* A piece is accepted when Simpson's error estimate is below a relative tolerance of its value (or
 * a tiny absolute floor). Relative, not absolute: the pdf is evaluated at float directions, so a
 * sharp lobe (cos^500) carries rounding noise of about 1e-5 relative that an absolute tolerance
 * would chase to the maximum depth everywhere. 1e-6 is far below the statistical error of any bin
 * (1 / sqrt(expected count) >= 1e-3 here). */
#define SIMPSON_REL 1e-6
#define SIMPSON_ABS 1e-13
#define SIMPSON_DEPTH 10

static double simpson_refine(integrand_fn f, const void *ctx, double a, double b, double fa, double fm, double fb,
                             double whole, int depth)
{
    double m = 0.5 * (a + b);
    double flm = f(ctx, 0.5 * (a + m)), frm = f(ctx, 0.5 * (m + b));
    double left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
    double right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
    double delta = left + right - whole;
    if (depth <= 0 || fabs(delta) <= 15.0 * fmax(SIMPSON_ABS, SIMPSON_REL * fabs(left + right))) {
        return left + right + delta / 15.0;
    }
    return simpson_refine(f, ctx, a, m, fa, flm, fm, left, depth - 1) +
           simpson_refine(f, ctx, m, b, fm, frm, fb, right, depth - 1);
}

/* Adaptive Simpson; starts from 4 pieces so that a narrow lobe lying between the first three points
 * is still seen. */
static double integrate(integrand_fn f, const void *ctx, double a, double b)
{
    double sum = 0.0, h = (b - a) / 4.0;
    for (int i = 0; i < 4; ++i) {
        double x0 = a + i * h, x1 = i == 3 ? b : x0 + h, xm = 0.5 * (x0 + x1);
        double f0 = f(ctx, x0), fm = f(ctx, xm), f1 = f(ctx, x1);
        double whole = (x1 - x0) / 6.0 * (f0 + 4.0 * fm + f1);
        sum += simpson_refine(f, ctx, x0, x1, f0, fm, f1, whole, SIMPSON_DEPTH);
    }
    return sum;
}

static double pdf_at_phi(const void *ctx, double phi)
{
    const pdf_integrand *g = ctx;
    double s = sqrt(fmax(0.0, 1.0 - g->u * g->u)), x = s * cos(phi), y = s * sin(phi);
    fn_vec3 n = g->sh->n;
    fn_vec3 wi = fn_v3((float)(g->t.x * x + g->b.x * y + n.x * g->u), (float)(g->t.y * x + g->b.y * y + n.y * g->u),
                       (float)(g->t.z * x + g->b.z * y + n.z * g->u));
    return g->model->pdf(g->m, g->sh, g->wo, wi);
}

static double pdf_over_phi(const void *ctx, double u)
{
    pdf_integrand g = *(const pdf_integrand *)ctx;
    g.u = u;
    return integrate(pdf_at_phi, &g, g.phi0, g.phi1);
}

typedef struct chi2_cell {
    double expected, observed;
} chi2_cell;

static int by_expected(const void *a, const void *b)
{
    double ea = ((const chi2_cell *)a)->expected, eb = ((const chi2_cell *)b)->expected;
    return (ea > eb) - (ea < eb);
}

static bool chi2_fail(bsdf_chi2_result *r, const char *why, long i)
{
    snprintf(r->failure, sizeof r->failure, "sample %ld: %s", i, why);
    return false;
}

/* Draws CHI2_SAMPLES samples at wo and compares their histogram with the integral of pdf() over each
 * bin. Returns whether the model passes: no hard failure and p >= the Sidak-corrected alpha. */
static bool chi2_test(const fn_bsdf_model *model, const fn_material *m, const fn_shading *sh, fn_vec3 wo,
                      uint64_t seed, bsdf_chi2_result *r)
{
    memset(r, 0, sizeof *r);
    const double bin_cos = 2.0 / CHI2_COS_BINS, bin_phi = 2.0 * TEST_PI / CHI2_PHI_BINS;
    fn_vec3 n = sh->n, t, b;
    fn_basis(n, &t, &b);
    chi2_cell *cells = calloc(CHI2_BINS + 1, sizeof *cells); /* + the refused samples */
    assert_non_null(cells);
    bool ok = true;
    fn_rng rng = fn_rng_seeded(seed, 7);
    for (long i = 0; i < CHI2_SAMPLES && ok; ++i) {
        float uc = fn_rng_float(&rng), u1 = fn_rng_float(&rng), u2 = fn_rng_float(&rng);
        fn_bsdf_sample s;
        if (!model->sample(m, sh, wo, uc, u1, u2, &s)) {
            r->lost++;
            continue;
        }
        fn_vec3 wi = s.wi;
        if (s.delta) {
            ok = chi2_fail(r, "a delta sample from a non-delta model", i);
        } else if (!fn_vec3_is_finite(wi) || fabsf(fn_length(wi) - 1.0f) > 1e-4f) {
            ok = chi2_fail(r, "wi is not a unit direction", i); /* left the domain */
        } else if (!(s.weight.r >= 0.0f && s.weight.g >= 0.0f && s.weight.b >= 0.0f) ||
                   !isfinite(fn_rgb_max(s.weight))) {
            ok = chi2_fail(r, "negative or non-finite weight", i);
        } else if (!(model->pdf(m, sh, wo, wi) > 0.0f)) {
            ok = chi2_fail(r, "sampled where pdf() is 0", i);
        }
        /* The same float dot product the models use, so the horizon bin edge agrees with them. */
        double z = fn_dot(n, wi);
        double phi = atan2((double)fn_dot(b, wi), (double)fn_dot(t, wi));
        if (phi < 0.0) {
            phi += 2.0 * TEST_PI;
        }
        int ci = (int)floor((z + 1.0) / bin_cos), pi = (int)floor(phi / bin_phi);
        ci = ci < 0 ? 0 : (ci >= CHI2_COS_BINS ? CHI2_COS_BINS - 1 : ci);
        pi = pi < 0 ? 0 : (pi >= CHI2_PHI_BINS ? CHI2_PHI_BINS - 1 : pi);
        cells[ci * CHI2_PHI_BINS + pi].observed += 1.0;
    }
    pdf_integrand g = {model, m, sh, wo, t, b, 0.0, 0.0, 0.0};
    for (int ci = 0; ci < CHI2_COS_BINS && ok; ++ci) {
        for (int pi = 0; pi < CHI2_PHI_BINS; ++pi) {
            g.phi0 = pi * bin_phi;
            g.phi1 = (pi + 1) * bin_phi;
            double u0 = -1.0 + ci * bin_cos, u1 = ci == CHI2_COS_BINS - 1 ? 1.0 : u0 + bin_cos;
            double mass = integrate(pdf_over_phi, &g, u0, u1);
            chi2_cell *c = &cells[ci * CHI2_PHI_BINS + pi];
            c->expected = mass * CHI2_SAMPLES;
            r->pdf_integral += mass;
            if (c->expected == 0.0 && c->observed > 0.0) {
                ok = chi2_fail(r, "samples in a bin where pdf() is 0", -1);
            }
        }
    }
    if (ok && r->pdf_integral > 1.01) {
        snprintf(r->failure, sizeof r->failure, "pdf integrates to %.4f > 1.01", r->pdf_integral);
        ok = false;
    }
    /* The refused samples are one more cell, against the mass the pdf misses: a sampler that loses
     * samples the pdf claims (or the reverse) fails even if the shape of the lobe is right. */
    cells[CHI2_BINS].expected = fmax(0.0, 1.0 - r->pdf_integral) * CHI2_SAMPLES;
    cells[CHI2_BINS].observed = (double)r->lost;
    /* Pool the least likely cells until the pool expects at least CHI2_MIN_EXPECTED (Mitsuba 3). */
    qsort(cells, CHI2_BINS + 1, sizeof *cells, by_expected);
    double pool_e = 0.0, pool_o = 0.0;
    int i = 0;
    while (i <= CHI2_BINS && (cells[i].expected < CHI2_MIN_EXPECTED || pool_e < CHI2_MIN_EXPECTED)) {
        pool_e += cells[i].expected;
        pool_o += cells[i].observed;
        ++i;
    }
    int used = 0;
    if (pool_e > 0.0) {
        r->chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        used++;
    }
    for (; i <= CHI2_BINS; ++i) {
        double d = cells[i].observed - cells[i].expected;
        r->chi2 += d * d / cells[i].expected;
        used++;
    }
    free(cells);
    r->dof = used - 1;
    r->p = r->dof > 0 ? chi2_p_value(r->chi2, r->dof) : 0.0;
    return ok && r->p >= chi2_alpha();
}

static void print_chi2(const char *what, const bsdf_chi2_result *r)
{
    print_message("  chi2 %-40s chi2 = %9.1f dof = %4d p = %.3g  pdf integral = %.5f lost = %ld %s\n", what,
                  r->chi2, r->dof, r->p, r->pdf_integral, r->lost, r->failure);
}

/* ---- per-sample weight and energy ---- */

/* Every sample's weight equals eval |cos| / pdf and its pdf equals pdf() (relative 1e-4). */
static bool check_weights(const fn_bsdf_model *model, const fn_material *m, const fn_shading *sh, fn_vec3 wo,
                          uint64_t seed, char *why, size_t whylen)
{
    fn_rng rng = fn_rng_seeded(seed, 11);
    for (int i = 0; i < 100000; ++i) {
        float uc = fn_rng_float(&rng), u1 = fn_rng_float(&rng), u2 = fn_rng_float(&rng);
        fn_bsdf_sample s;
        if (!model->sample(m, sh, wo, uc, u1, u2, &s)) {
            continue;
        }
        float pdf = model->pdf(m, sh, wo, s.wi);
        fn_rgb f = model->eval(m, sh, wo, s.wi);
        float cos_i = fabsf(fn_dot(sh->n, s.wi));
        float want[3] = {f.r * cos_i / pdf, f.g * cos_i / pdf, f.b * cos_i / pdf};
        float got[3] = {s.weight.r, s.weight.g, s.weight.b};
        if (!(fabsf(s.pdf - pdf) <= 1e-4f * pdf)) {
            snprintf(why, whylen, "sample %d: pdf %g, pdf() %g", i, (double)s.pdf, (double)pdf);
            return false;
        }
        for (int c = 0; c < 3; ++c) {
            if (!(fabsf(got[c] - want[c]) <= 1e-4f * fmaxf(want[c], 1e-6f))) {
                snprintf(why, whylen, "sample %d: weight %g, eval |cos| / pdf %g", i, (double)got[c],
                         (double)want[c]);
                return false;
            }
        }
    }
    return true;
}

typedef struct energy {
    double mean[3], se[3]; /* E[weight] per channel and its standard error */
} energy;

static energy energy_at(const fn_bsdf_model *model, const fn_material *m, const fn_shading *sh, fn_vec3 wo, int n,
                        uint64_t seed)
{
    double sum[3] = {0}, sum2[3] = {0};
    fn_rng rng = fn_rng_seeded(seed, 13);
    for (int i = 0; i < n; ++i) {
        float uc = fn_rng_float(&rng), u1 = fn_rng_float(&rng), u2 = fn_rng_float(&rng);
        fn_bsdf_sample s;
        if (!model->sample(m, sh, wo, uc, u1, u2, &s)) {
            continue; /* a lost sample carries no energy */
        }
        double w[3] = {s.weight.r, s.weight.g, s.weight.b};
        for (int c = 0; c < 3; ++c) {
            sum[c] += w[c];
            sum2[c] += w[c] * w[c];
        }
    }
    energy e;
    for (int c = 0; c < 3; ++c) {
        e.mean[c] = sum[c] / n;
        e.se[c] = sqrt(fmax(0.0, sum2[c] / n - e.mean[c] * e.mean[c]) / n);
    }
    return e;
}

/* No channel exceeds `bound` by more than 3 standard errors. */
static bool energy_at_most(energy e, const double bound[3])
{
    for (int c = 0; c < 3; ++c) {
        if (!(e.mean[c] <= bound[c] + 3.0 * e.se[c])) {
            return false;
        }
    }
    return true;
}

/* ---- mirror ---- */

static void test_mirror_direction_and_weight(void **state)
{
    (void)state;
    fn_shading sh = tilted_shading();
    fn_rgb tint = fn_rgb3(0.9f, 0.5f, 0.1f);
    fn_material m = make_material(&fn_model_mirror, (fn_material_desc){.mirror = {.specular = tint}});
    assert_true(fn_model_mirror.specular);
    const double cosines[] = {1.0, 0.8, 0.3, 0.01, -0.01, -0.6, -1.0};
    for (size_t k = 0; k < sizeof cosines / sizeof cosines[0]; ++k) {
        fn_vec3 wo = dir_at(sh.n, cosines[k], 0.7 + k);
        fn_bsdf_sample s;
        assert_true(fn_model_mirror.sample(&m, &sh, wo, 0.5f, 0.3f, 0.9f, &s));
        /* wi = 2 (wo.n) n - wo, in double: same side, same angle, coplanar with wo and n. */
        double d = (double)wo.x * sh.n.x + (double)wo.y * sh.n.y + (double)wo.z * sh.n.z;
        double want[3] = {2.0 * d * sh.n.x - wo.x, 2.0 * d * sh.n.y - wo.y, 2.0 * d * sh.n.z - wo.z};
        assert_true(fabs(s.wi.x - want[0]) < 1e-6 && fabs(s.wi.y - want[1]) < 1e-6 && fabs(s.wi.z - want[2]) < 1e-6);
        assert_true(fabsf(fn_dot(sh.n, s.wi) - fn_dot(sh.n, wo)) < 1e-6f);
        assert_true(fabsf(fn_length(s.wi) - 1.0f) < 1e-6f);
        assert_true(s.delta);
        assert_true(s.pdf == 1.0f);
        assert_true(s.weight.r == tint.r && s.weight.g == tint.g && s.weight.b == tint.b);
        /* A delta lobe has no density: eval and pdf are 0 even in the mirror direction. */
        assert_true(fn_rgb_is_black(fn_model_mirror.eval(&m, &sh, wo, s.wi)));
        assert_true(fn_model_mirror.pdf(&m, &sh, wo, s.wi) == 0.0f);
        assert_true(fn_model_mirror.pdf(&m, &sh, wo, sh.n) == 0.0f);
    }
    /* wo in the tangent plane (exactly: an axis-aligned normal) reflects nothing. */
    fn_shading flat = {.p = fn_v3(0.0f, 0.0f, 0.0f), .n = fn_v3(0.0f, 0.0f, 1.0f)};
    fn_bsdf_sample s;
    assert_false(fn_model_mirror.sample(&m, &flat, fn_v3(0.6f, 0.8f, 0.0f), 0.5f, 0.5f, 0.5f, &s));
}

static void test_mirror_validate(void **state)
{
    (void)state;
    fn_material m = make_material(&fn_model_mirror, (fn_material_desc){.model = "mirror"});
    fn_rgb c = m.params.mirror.specular;
    assert_true(c.r == 1.0f && c.g == 1.0f && c.b == 1.0f); /* default: lossless */
    /* A white mirror is lossless: every weight is 1. */
    fn_shading sh = tilted_shading();
    energy e = energy_at(&fn_model_mirror, &m, &sh, dir_at(sh.n, 0.4, 1.0), 1000, 1);
    assert_true(e.mean[0] == 1.0 && e.mean[1] == 1.0 && e.mean[2] == 1.0);
    const fn_rgb bad[] = {fn_rgb3(1.2f, 0.5f, 0.5f), fn_rgb3(0.5f, -0.1f, 0.5f), fn_rgb3(0.5f, 0.5f, NAN)};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        fn_material_desc x = {.mirror = {.specular = bad[i]}};
        char err[256] = "";
        const char *field = fn_model_mirror.validate(&x, err, sizeof err);
        assert_non_null(field);
        assert_string_equal(field, "specular");
        assert_non_null(strstr(err, "must lie in [0, 1]"));
    }
}

/* ---- dielectric ---- */

/* The reflectance a dielectric model reports at wo: uc = 0 picks reflection whenever F > 0, and its
 * pdf is F; when F = 0 transmission is picked with pdf 1 - F. */
static double sampled_fresnel(const fn_bsdf_model *model, const fn_material *m, const fn_shading *sh, fn_vec3 wo)
{
    fn_bsdf_sample s;
    if (!model->sample(m, sh, wo, 0.0f, 0.5f, 0.5f, &s)) {
        return NAN;
    }
    return same_side(sh->n, wo, s.wi) ? s.pdf : 1.0 - s.pdf;
}

/* Fresnel reflectance in double from Fresnel's sine and tangent laws, an independent form of the
 * equations the model implements: Rs = sin^2(ti - tt) / sin^2(ti + tt),
 * Rp = tan^2(ti - tt) / tan^2(ti + tt). cos_o > 0: from outside (index 1) into ior. */
static double reference_fresnel(double cos_o, double ior)
{
    double n1 = cos_o > 0.0 ? 1.0 : ior, n2 = cos_o > 0.0 ? ior : 1.0;
    double ci = fmin(1.0, fabs(cos_o)), si = sqrt(fmax(0.0, 1.0 - ci * ci));
    double st = n1 / n2 * si;
    if (st >= 1.0) {
        return 1.0;
    }
    if (si < 1e-7) {
        double r = (n1 - n2) / (n1 + n2);
        return r * r;
    }
    double ti = acos(ci), tt = asin(st);
    double rs = sin(ti - tt) / sin(ti + tt), rp = tan(ti - tt) / tan(ti + tt);
    return 0.5 * (rs * rs + rp * rp);
}

static bool fail_why(char *why, size_t whylen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

static bool fail_why(char *why, size_t whylen, const char *fmt, ...)
{
    va_list args;
    va_start(args, fmt);
    vsnprintf(why, whylen, fmt, args);
    va_end(args);
    return false;
}

/* The Fresnel battery for glass of index ior (> 1) as the model reports it. */
static bool check_fresnel(const fn_bsdf_model *model, float ior, char *why, size_t whylen)
{
    fn_shading sh = tilted_shading();
    fn_material m = make_material(&fn_model_dielectric, (fn_material_desc){.dielectric = {.ior = ior}});
    double eta = ior;
    /* Normal incidence, from either side: ((eta - 1) / (eta + 1))^2, 0.04 for 1.5. */
    double f0 = ((eta - 1.0) / (eta + 1.0)) * ((eta - 1.0) / (eta + 1.0));
    for (int side = 1; side >= -1; side -= 2) {
        double f = sampled_fresnel(model, &m, &sh, fn_scale(sh.n, (float)side));
        if (!(fabs(f - f0) < 1e-6)) {
            return fail_why(why, whylen, "normal incidence (side %d): F = %.7f, expected %.7f", side, f, f0);
        }
    }
    /* Brewster's angle, tan theta_B = n2 / n1: Rp = 0, so F = Rs / 2 with (theta_i + theta_t = 90 deg)
     * Rs = ((eta^2 - 1) / (eta^2 + 1))^2, the same from either side. */
    double rs = (eta * eta - 1.0) / (eta * eta + 1.0);
    rs *= rs;
    const double brewster_cos[2] = {1.0 / sqrt(1.0 + eta * eta), -eta / sqrt(1.0 + eta * eta)};
    for (int k = 0; k < 2; ++k) {
        double f = sampled_fresnel(model, &m, &sh, dir_at(sh.n, brewster_cos[k], 0.4));
        double rp = 2.0 * f - rs;
        if (!(fabs(rp) < 4e-6)) {
            return fail_why(why, whylen, "Brewster (cos %.4f): F = %.7f, so Rp = %.3g, not 0", brewster_cos[k], f, rp);
        }
    }
    /* Grazing incidence from outside: F -> 1. */
    double fg = sampled_fresnel(model, &m, &sh, dir_at(sh.n, 1e-4, 2.0));
    if (!(fg > 0.999 && fg <= 1.0)) {
        return fail_why(why, whylen, "grazing: F = %.7f, expected about 1", fg);
    }
    /* A sweep on both sides against the sine and tangent laws; beyond the critical angle from inside,
     * total internal reflection: F = 1 exactly. */
    double cos_critical = sqrt(1.0 - 1.0 / (eta * eta));
    const double sweep[] = {0.95, 0.8, 0.6, 0.4, 0.2, 0.05, -0.98, -0.9, -0.8, -cos_critical - 0.02,
                            -cos_critical + 0.02, -0.5, -0.2, -0.01};
    for (size_t k = 0; k < sizeof sweep / sizeof sweep[0]; ++k) {
        double f = sampled_fresnel(model, &m, &sh, dir_at(sh.n, sweep[k], 1.0 + k));
        double want = reference_fresnel(sweep[k], eta);
        bool tir = sweep[k] < 0.0 && -sweep[k] < cos_critical;
        if (tir ? f != 1.0 : !(fabs(f - want) < 1e-5)) {
            return fail_why(why, whylen, "cos_o %.4f: F = %.7f, expected %.7f", sweep[k], f, want);
        }
    }
    return true;
}

/* Refraction obeys Snell's law (n_o sin_o = n_i sin_i to 1e-5), goes to the other side, stays in the
 * plane of wo and n, and weighs 1 / eta^2 with pdf 1 - F; reflection is the mirror direction. */
static bool check_refraction(const fn_bsdf_model *model, float ior, char *why, size_t whylen)
{
    fn_shading sh = tilted_shading();
    fn_material m = make_material(&fn_model_dielectric, (fn_material_desc){.dielectric = {.ior = ior}});
    double cos_critical = sqrt(1.0 - 1.0 / ((double)ior * ior));
    const double cosines[] = {1.0, 0.9, 0.5, 0.1, -1.0, -0.95, -cos_critical - 0.01};
    for (size_t k = 0; k < sizeof cosines / sizeof cosines[0]; ++k) {
        fn_vec3 wo = dir_at(sh.n, cosines[k], 0.3 + k);
        double n_o = cosines[k] > 0.0 ? 1.0 : ior, n_i = cosines[k] > 0.0 ? ior : 1.0;
        fn_bsdf_sample s;
        if (!model->sample(&m, &sh, wo, 0.9999f, 0.5f, 0.5f, &s) || same_side(sh.n, wo, s.wi) || !s.delta) {
            return fail_why(why, whylen, "cos_o %.3f: no refraction", cosines[k]);
        }
        double sin_o = fn_length(fn_cross(sh.n, wo)), sin_i = fn_length(fn_cross(sh.n, s.wi));
        if (!(fabs(n_o * sin_o - n_i * sin_i) < 1e-5)) {
            return fail_why(why, whylen, "cos_o %.3f: n sin = %.7f before, %.7f after", cosines[k], n_o * sin_o,
                            n_i * sin_i);
        }
        /* Coplanar, and the tangential part keeps its direction (wi continues through the surface). */
        fn_vec3 tan_o = fn_sub(wo, fn_scale(sh.n, fn_dot(sh.n, wo)));
        fn_vec3 tan_i = fn_sub(s.wi, fn_scale(sh.n, fn_dot(sh.n, s.wi)));
        if (!(fabsf(fn_dot(s.wi, fn_cross(sh.n, wo))) < 1e-6f) || fn_dot(tan_o, tan_i) > 1e-7f ||
            !(fabsf(fn_length(s.wi) - 1.0f) < 1e-6f)) {
            return fail_why(why, whylen, "cos_o %.3f: wi off the plane of incidence or not unit", cosines[k]);
        }
        double f = reference_fresnel(cosines[k], ior), w = (n_o * n_o) / (n_i * n_i);
        if (!(fabs(s.pdf - (1.0 - f)) < 1e-5) || !(fabs(s.weight.r - w) < 1e-6 * w) || s.weight.g != s.weight.r ||
            s.weight.b != s.weight.r) {
            return fail_why(why, whylen, "cos_o %.3f: transmission pdf %.6f, weight %.6f", cosines[k], s.pdf,
                            s.weight.r);
        }
        /* Reflection, uc = 0: the mirror direction, weight 1, pdf F. */
        if (!model->sample(&m, &sh, wo, 0.0f, 0.5f, 0.5f, &s) || !same_side(sh.n, wo, s.wi) ||
            !(fabsf(fn_dot(sh.n, s.wi) - fn_dot(sh.n, wo)) < 1e-6f) ||
            !(fn_length(fn_add(tan_o, fn_sub(s.wi, fn_scale(sh.n, fn_dot(sh.n, s.wi))))) < 1e-6f) ||
            s.weight.r != 1.0f || !(fabs(s.pdf - f) < 1e-5)) {
            return fail_why(why, whylen, "cos_o %.3f: reflection pdf %.6f weight %.6f", cosines[k], s.pdf,
                            s.weight.r);
        }
    }
    return true;
}

/* Over many uniform uc the reflection frequency is F within 3 sigma; with the eta^2 of the
 * transmitted weight undone, the weights average to 1 (a lossless interface). */
static bool check_lobe_choice(const fn_bsdf_model *model, float ior, char *why, size_t whylen)
{
    fn_shading sh = tilted_shading();
    fn_material m = make_material(&fn_model_dielectric, (fn_material_desc){.dielectric = {.ior = ior}});
    const double cosines[] = {0.95, 0.5, 0.15, -0.97, -0.85, -0.5};
    const int n = 200000;
    for (size_t k = 0; k < sizeof cosines / sizeof cosines[0]; ++k) {
        fn_vec3 wo = dir_at(sh.n, cosines[k], 2.0 + k);
        double f = reference_fresnel(cosines[k], ior);
        double eta = cosines[k] > 0.0 ? ior : 1.0 / ior;
        fn_rng rng = fn_rng_seeded(17, k);
        long reflected = 0;
        double undone = 0.0, raw = 0.0;
        for (int i = 0; i < n; ++i) {
            fn_bsdf_sample s;
            if (!model->sample(&m, &sh, wo, fn_rng_float(&rng), 0.5f, 0.5f, &s)) {
                return fail_why(why, whylen, "cos_o %.3f: sample failed", cosines[k]);
            }
            bool refl = same_side(sh.n, wo, s.wi);
            reflected += refl;
            raw += s.weight.r;
            undone += refl ? s.weight.r : s.weight.r * eta * eta;
        }
        double freq = (double)reflected / n, sigma = sqrt(f * (1.0 - f) / n);
        if (!(fabs(freq - f) <= 3.0 * sigma + 1e-12)) {
            return fail_why(why, whylen, "cos_o %.3f: reflected %.5f of the samples, F = %.5f", cosines[k], freq, f);
        }
        /* Every undone weight is 1, so the mean is 1 up to float rounding (the standard error is 0). */
        if (!(fabs(undone / n - 1.0) < 1e-5)) {
            return fail_why(why, whylen, "cos_o %.3f: E[weight, eta^2 undone] = %.6f (raw %.6f)", cosines[k],
                            undone / n, raw / n);
        }
        if (k == 0 || k == 3) {
            print_message("  dielectric ior %.2f cos_o %+.2f: reflected %.5f (F %.5f, sigma %.1e), "
                          "E[weight] raw %.5f (F + (1 - F) / eta^2 = %.5f), eta^2 undone %.6f\n",
                          (double)ior, cosines[k], freq, f, sigma, raw / n, f + (1.0 - f) / (eta * eta), undone / n);
        }
    }
    return true;
}

/* Injected bug: eta inverted (wo's side mistaken), i.e. the model run with 1 / ior. Normal incidence
 * cannot see it (((1/eta - 1) / (1/eta + 1))^2 = ((eta - 1) / (eta + 1))^2); Brewster's angle, the
 * sweep, Snell's law and the lobe-choice frequency must. */
static bool inverted_eta_sample(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1,
                                float u2, fn_bsdf_sample *s)
{
    fn_material wrong = *m;
    wrong.params.dielectric.ior = 1.0f / m->params.dielectric.ior;
    return fn_model_dielectric.sample(&wrong, sh, wo, uc, u1, u2, s);
}

static const fn_bsdf_model inverted_eta_model = {
    .name = "dielectric-inverted-eta", .sample = inverted_eta_sample, .specular = true, .transmits = true};

static void test_dielectric_fresnel(void **state)
{
    (void)state;
    char why[256] = "";
    assert_true(fn_model_dielectric.specular);
    const float iors[] = {1.5f, 1.33f, 2.4f};
    for (size_t i = 0; i < sizeof iors / sizeof iors[0]; ++i) {
        if (!check_fresnel(&fn_model_dielectric, iors[i], why, sizeof why)) {
            fail_msg("ior %g: %s", (double)iors[i], why);
        }
    }
    /* The closed forms, for 1.5: F(0) = 0.04, Brewster Rs / 2 = 0.0739645. */
    fn_shading sh = tilted_shading();
    fn_material m = make_material(&fn_model_dielectric, (fn_material_desc){.dielectric = {.ior = 0.0f}});
    assert_true(m.params.dielectric.ior == 1.5f); /* the default */
    assert_true(fabs(sampled_fresnel(&fn_model_dielectric, &m, &sh, sh.n) - 0.04) < 1e-7);
    double fb = sampled_fresnel(&fn_model_dielectric, &m, &sh, dir_at(sh.n, 1.0 / sqrt(1.0 + 2.25), 0.0));
    assert_true(fabs(fb - 0.5 * (1.25 / 3.25) * (1.25 / 3.25)) < 2e-6);
    print_message("  dielectric 1.5: F(normal) = %.7f, F(Brewster) = %.7f (Rs / 2 = %.7f)\n",
                  sampled_fresnel(&fn_model_dielectric, &m, &sh, sh.n), fb, 0.5 * (1.25 / 3.25) * (1.25 / 3.25));
    /* Total internal reflection from inside beyond the critical angle: always reflected, pdf 1. */
    fn_rng rng = fn_rng_seeded(3, 0);
    fn_vec3 wo = dir_at(sh.n, -0.6, 0.5); /* cos 0.6 < cos_critical 0.745 */
    for (int i = 0; i < 1000; ++i) {
        fn_bsdf_sample s;
        assert_true(fn_model_dielectric.sample(&m, &sh, wo, fn_rng_float(&rng), 0.5f, 0.5f, &s));
        assert_true(same_side(sh.n, wo, s.wi) && s.pdf == 1.0f && s.weight.r == 1.0f && s.delta);
    }
    /* Injected bug: eta inverted must fail the Fresnel checks. */
    assert_false(check_fresnel(&inverted_eta_model, 1.5f, why, sizeof why));
    print_message("  injected eta inversion rejected by the Fresnel checks: %s\n", why);
}

static void test_dielectric_refraction(void **state)
{
    (void)state;
    char why[256] = "";
    const float iors[] = {1.5f, 1.33f, 2.4f};
    for (size_t i = 0; i < sizeof iors / sizeof iors[0]; ++i) {
        if (!check_refraction(&fn_model_dielectric, iors[i], why, sizeof why)) {
            fail_msg("ior %g: %s", (double)iors[i], why);
        }
        if (!check_lobe_choice(&fn_model_dielectric, iors[i], why, sizeof why)) {
            fail_msg("ior %g: %s", (double)iors[i], why);
        }
    }
    /* ior 1: an invisible interface, straight through with weight 1. */
    fn_shading sh = tilted_shading();
    fn_material m = make_material(&fn_model_dielectric, (fn_material_desc){.dielectric = {.ior = 1.0f}});
    fn_vec3 wo = dir_at(sh.n, 0.3, 1.0);
    fn_bsdf_sample s;
    assert_true(fn_model_dielectric.sample(&m, &sh, wo, 0.0f, 0.5f, 0.5f, &s));
    assert_true(s.pdf == 1.0f && s.weight.r == 1.0f);
    assert_true(fn_length(fn_add(s.wi, wo)) < 1e-6f);
    assert_true(fn_rgb_is_black(fn_model_dielectric.eval(&m, &sh, wo, s.wi)));
    assert_true(fn_model_dielectric.pdf(&m, &sh, wo, s.wi) == 0.0f);
    /* Injected bug: eta inverted must fail Snell's law and the lobe-choice frequency. */
    assert_false(check_refraction(&inverted_eta_model, 1.5f, why, sizeof why));
    print_message("  injected eta inversion rejected by the refraction check: %s\n", why);
    assert_false(check_lobe_choice(&inverted_eta_model, 1.5f, why, sizeof why));
    print_message("  injected eta inversion rejected by the lobe-choice check: %s\n", why);
}

static void test_dielectric_validate(void **state)
{
    (void)state;
    const float good[] = {0.5f, 1.0f, 1.5f, 10.0f};
    for (size_t i = 0; i < sizeof good / sizeof good[0]; ++i) {
        fn_material_desc d = {.dielectric = {.ior = good[i]}};
        char err[256] = "";
        assert_null(fn_model_dielectric.validate(&d, err, sizeof err));
        assert_true(fn_model_material(&fn_model_dielectric, &d).params.dielectric.ior == good[i]);
    }
    const float bad[] = {-1.5f, 10.5f, NAN, INFINITY};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        fn_material_desc d = {.dielectric = {.ior = bad[i]}};
        char err[256] = "";
        const char *field = fn_model_dielectric.validate(&d, err, sizeof err);
        assert_non_null(field);
        assert_string_equal(field, "ior");
        assert_non_null(strstr(err, "must lie in (0, 10]"));
    }
}

/* ---- Blinn-Phong ---- */

static const double phong_exponents[3] = {1.0, 20.0, 500.0};
static const double phong_cosines[4] = {1.0, 0.7, 0.3, -0.5}; /* the last one from below: two-sided */

static fn_material phong(fn_rgb albedo, fn_rgb specular, float exponent)
{
    return make_material(&fn_model_phong,
                         (fn_material_desc){.phong = {.albedo = albedo, .specular = specular, .exponent = exponent}});
}

/* Injected bug: pdf() twice too large. Caught by chi-square (and the pdf integral). */
static float pdf_doubled(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    return 2.0f * fn_model_phong.pdf(m, sh, wo, wi);
}

/* Injected bug, for a specular-only material (so pdf() is the half-vector lobe alone): the density
 * of h used as the density of wi, dropping the Jacobian 1 / (4 wo.h). Caught by chi-square. */
static float pdf_no_jacobian(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    fn_vec3 h = fn_normalize(fn_add(wo, wi));
    return fn_model_phong.pdf(m, sh, wo, wi) * 4.0f * fabsf(fn_dot(wo, h));
}

/* Injected bug: wi and wo swapped in pdf() (pbrt-v4 PR 215). The half-vector lobe is symmetric in
 * them (h is, and wo.h = wi.h), so with specular only the swap is harmless and chi-square must
 * accept it; the diffuse part cos(theta_i) / pi becomes cos(theta_o) / pi, which chi-square must
 * reject for an oblique wo. */
static float pdf_swapped(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    return fn_model_phong.pdf(m, sh, wi, wo);
}

/* Injected bug: the weight drops the cosine (f / pdf). Caught by the per-sample weight check. */
static bool sample_no_cosine(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1, float u2,
                             fn_bsdf_sample *s)
{
    if (!fn_model_phong.sample(m, sh, wo, uc, u1, u2, s)) {
        return false;
    }
    s->weight = fn_rgb_scale(s->weight, 1.0f / fabsf(fn_dot(sh->n, s->wi)));
    return true;
}

/* Injected bug: a normalisation 5 % too large in both eval and the weight (consistent, so the weight
 * check passes; Akenine-Moller's (e + 8) / (8 pi) errs the same way by up to 7.5 %). Caught by the
 * energy check. */
static fn_rgb eval_too_bright(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    return fn_rgb_scale(fn_model_phong.eval(m, sh, wo, wi), 1.05f);
}

static bool sample_too_bright(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1, float u2,
                              fn_bsdf_sample *s)
{
    if (!fn_model_phong.sample(m, sh, wo, uc, u1, u2, s)) {
        return false;
    }
    s->weight = fn_rgb_scale(s->weight, 1.05f);
    return true;
}

static void test_phong_chi2(void **state)
{
    (void)state;
    fn_shading sh = tilted_shading();
    assert_false(fn_model_phong.specular);
    for (int e = 0; e < 3; ++e) {
        fn_material m = phong(fn_rgb3(0.5f, 0.3f, 0.2f), fn_rgb3(0.3f, 0.4f, 0.2f), (float)phong_exponents[e]);
        for (int k = 0; k < 4; ++k) {
            fn_vec3 wo = dir_at(sh.n, phong_cosines[k], 0.9);
            bsdf_chi2_result r;
            bool ok = chi2_test(&fn_model_phong, &m, &sh, wo, 100 + 4 * e + k, &r);
            char what[64];
            snprintf(what, sizeof what, "phong e = %g, cos_o = %+.1f", phong_exponents[e], phong_cosines[k]);
            print_chi2(what, &r);
            if (!ok) {
                fail_msg("%s: p = %.3g < %.3g %s", what, r.p, chi2_alpha(), r.failure);
            }
        }
    }
}

static void test_phong_chi2_rejects_injected_bugs(void **state)
{
    (void)state;
    fn_shading sh = tilted_shading();
    fn_material mixed = phong(fn_rgb3(0.5f, 0.3f, 0.2f), fn_rgb3(0.3f, 0.4f, 0.2f), 20.0f);
    fn_material glossy = phong(fn_rgb3(0, 0, 0), fn_rgb3(0.8f, 0.8f, 0.8f), 20.0f);
    fn_vec3 oblique = dir_at(sh.n, 0.3, 0.9);
    bsdf_chi2_result r;

    fn_bsdf_model doubled = fn_model_phong;
    doubled.pdf = pdf_doubled;
    assert_false(chi2_test(&doubled, &mixed, &sh, dir_at(sh.n, 0.7, 0.9), 200, &r));
    print_chi2("injected: pdf x 2 (must reject)", &r);
    assert_true(r.p < chi2_alpha()); /* chi-square itself rejects, not only the integral check */

    fn_bsdf_model no_jacobian = fn_model_phong;
    no_jacobian.pdf = pdf_no_jacobian;
    assert_false(chi2_test(&no_jacobian, &glossy, &sh, oblique, 201, &r));
    print_chi2("injected: no 1/(4 wo.h) Jacobian (must reject)", &r);
    assert_true(r.p < chi2_alpha());

    fn_bsdf_model swapped = fn_model_phong;
    swapped.pdf = pdf_swapped;
    bool symmetric_ok = chi2_test(&swapped, &glossy, &sh, oblique, 202, &r);
    print_chi2("wi/wo swapped, specular only (symmetric)", &r);
    if (!symmetric_ok) {
        fail_msg("the half-vector pdf should be symmetric in wi and wo: %s p = %.3g", r.failure, r.p);
    }
    assert_false(chi2_test(&swapped, &mixed, &sh, oblique, 203, &r));
    print_chi2("injected: wi/wo swapped with diffuse (must reject)", &r);
    assert_true(r.p < chi2_alpha());
}

static void test_phong_weights(void **state)
{
    (void)state;
    fn_shading sh = tilted_shading();
    char why[256] = "";
    for (int e = 0; e < 3; ++e) {
        fn_material m = phong(fn_rgb3(0.5f, 0.3f, 0.2f), fn_rgb3(0.3f, 0.4f, 0.2f), (float)phong_exponents[e]);
        for (int k = 0; k < 4; ++k) {
            if (!check_weights(&fn_model_phong, &m, &sh, dir_at(sh.n, phong_cosines[k], 0.9), 300 + k, why,
                               sizeof why)) {
                fail_msg("e = %g cos_o = %g: %s", phong_exponents[e], phong_cosines[k], why);
            }
        }
    }
    fn_material m = phong(fn_rgb3(0.5f, 0.3f, 0.2f), fn_rgb3(0.3f, 0.4f, 0.2f), 20.0f);
    fn_bsdf_model no_cosine = fn_model_phong;
    no_cosine.sample = sample_no_cosine;
    assert_false(check_weights(&no_cosine, &m, &sh, dir_at(sh.n, 0.7, 0.9), 310, why, sizeof why));
    print_message("  injected: weight without the cosine rejected: %s\n", why);
}

static void test_phong_energy(void **state)
{
    (void)state;
    fn_shading sh = tilted_shading();
    const int n = 400000;
    const double one[3] = {1.0, 1.0, 1.0};
    /* albedo + specular = 1 in every channel, split differently per channel. */
    fn_rgb kd = fn_rgb3(0.4f, 0.0f, 0.9f), ks = fn_rgb3(0.6f, 1.0f, 0.1f);
    for (int e = 0; e < 3; ++e) {
        fn_material m = phong(kd, ks, (float)phong_exponents[e]);
        for (int k = 0; k < 4; ++k) {
            energy en = energy_at(&fn_model_phong, &m, &sh, dir_at(sh.n, phong_cosines[k], 0.9), n, 400 + 4 * e + k);
            print_message("  phong e = %5g cos_o = %+.1f: E[weight] = (%.5f, %.5f, %.5f) +- (%.5f, %.5f, %.5f)\n",
                          phong_exponents[e], phong_cosines[k], en.mean[0], en.mean[1], en.mean[2], en.se[0],
                          en.se[1], en.se[2]);
            if (!energy_at_most(en, one)) {
                fail_msg("e = %g cos_o = %g: E[weight] (%g, %g, %g) exceeds 1", phong_exponents[e],
                         phong_cosines[k], en.mean[0], en.mean[1], en.mean[2]);
            }
            /* At normal incidence the exact normalisation makes the lobe's albedo its colour, for
             * every exponent: E[weight] = albedo + specular = 1. */
            if (k == 0) {
                for (int c = 0; c < 3; ++c) {
                    if (!(fabs(en.mean[c] - 1.0) <= 3.0 * en.se[c] + 1e-4)) {
                        fail_msg("e = %g normal incidence channel %d: E[weight] = %.5f, expected 1 +- %.5f",
                                 phong_exponents[e], c, en.mean[c], 3.0 * en.se[c]);
                    }
                }
            }
        }
    }
    /* Injected bug: 5 % too bright must exceed 1 at normal incidence. */
    fn_bsdf_model bright = fn_model_phong;
    bright.eval = eval_too_bright;
    bright.sample = sample_too_bright;
    fn_material m = phong(kd, ks, 20.0f);
    energy en = energy_at(&bright, &m, &sh, sh.n, n, 450);
    assert_false(energy_at_most(en, one));
    print_message("  injected: 5 %% too bright rejected, E[weight] = (%.5f, %.5f, %.5f)\n", en.mean[0], en.mean[1],
                  en.mean[2]);
    /* ...and the weight check cannot see that bug (eval and weight agree), hence the energy check. */
    char why[256] = "";
    assert_true(check_weights(&bright, &m, &sh, sh.n, 451, why, sizeof why));
}

static void test_phong_validate(void **state)
{
    (void)state;
    fn_material m = phong(fn_rgb3(0.3f, 0.3f, 0.3f), fn_rgb3(0.7f, 0.7f, 0.7f), 0.0f);
    assert_true(m.params.phong.exponent == 32.0f); /* the default */
    struct {
        fn_rgb albedo, specular;
        float exponent;
        const char *field, *word;
    } bad[] = {
        {{0.5f, 0.5f, 0.5f}, {0.6f, 0.4f, 0.4f}, 10.0f, "specular", "exceed 1"}, /* creates energy */
        {{1.2f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, 10.0f, "albedo", "(1.2, 0, 0) must lie in [0, 1]"},
        {{0.2f, 0.2f, 0.2f}, {0.2f, -0.1f, 0.2f}, 10.0f, "specular", "[0, 1]"},
        {{0.2f, 0.2f, NAN}, {0.2f, 0.2f, 0.2f}, 10.0f, "albedo", "[0, 1]"},
        {{0.2f, 0.2f, 0.2f}, {0.2f, 0.2f, 0.2f}, 0.5f, "exponent", "0.5 must lie in [1, 100000]"},
        {{0.2f, 0.2f, 0.2f}, {0.2f, 0.2f, 0.2f}, 2e5f, "exponent", "must lie in [1, 100000]"},
        {{0.2f, 0.2f, 0.2f}, {0.2f, 0.2f, 0.2f}, NAN, "exponent", "must lie in [1, 100000]"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        fn_material_desc x = {
            .phong = {.albedo = bad[i].albedo, .specular = bad[i].specular, .exponent = bad[i].exponent}};
        char err[256] = "";
        const char *field = fn_model_phong.validate(&x, err, sizeof err);
        if (!field || strcmp(field, bad[i].field) != 0 || !strstr(err, bad[i].word)) {
            fail_msg("case %zu: field '%s', message '%s'; wanted '%s' and '%s'", i, field ? field : "(none)", err,
                     bad[i].field, bad[i].word);
        }
    }
    /* A material that reflects nothing samples nothing, and its pdf is 0. */
    fn_shading sh = tilted_shading();
    fn_material black = phong(fn_rgb3(0, 0, 0), fn_rgb3(0, 0, 0), 10.0f);
    fn_bsdf_sample s;
    assert_false(fn_model_phong.sample(&black, &sh, sh.n, 0.5f, 0.5f, 0.5f, &s));
    assert_true(fn_model_phong.pdf(&black, &sh, sh.n, sh.n) == 0.0f);
    /* Two-sided: wo below reflects below, and nothing crosses the surface. */
    fn_material m2 = phong(fn_rgb3(0.5f, 0.5f, 0.5f), fn_rgb3(0.5f, 0.5f, 0.5f), 10.0f);
    fn_vec3 below = dir_at(sh.n, -0.8, 0.2), above = dir_at(sh.n, 0.8, 0.2);
    assert_true(fn_rgb_is_black(fn_model_phong.eval(&m2, &sh, below, above)));
    assert_true(fn_model_phong.pdf(&m2, &sh, below, above) == 0.0f);
    assert_true(fn_model_phong.eval(&m2, &sh, below, dir_at(sh.n, -0.6, 2.0)).r > 0.0f);
}

/* ---- the registry: the models are reachable by name through fn_material_create ---- */

static void test_registry(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    assert_non_null(ctx);
    fn_material *m = NULL;
    fn_material_desc mirror = {.model = "mirror"};
    assert_int_equal(fn_material_create(ctx, &mirror, &m), FN_OK);
    assert_string_equal(fn_material_model(m), "mirror");
    assert_true(fn_material_is_specular(m));
    fn_material_release(m);

    fn_material_desc glass = {.model = "dielectric", .dielectric = {.ior = 1.33f}};
    assert_int_equal(fn_material_create(ctx, &glass, &m), FN_OK);
    assert_true(fn_material_is_specular(m));
    fn_material_release(m);
    glass.dielectric.ior = 20.0f;
    assert_int_equal(fn_material_create(ctx, &glass, &m), FN_ERROR_INPUT);
    assert_null(m);
    assert_string_equal(fn_context_error(ctx), "dielectric ior 20 must lie in (0, 10]");

    /* Phong's diffuse colour must reach the model (material.c keeps albedo for it). */
    fn_material_desc gloss = {.model = "phong",
                              .phong = {.albedo = fn_rgb3(0.5f, 0.5f, 0.5f), .specular = fn_rgb3(0.25f, 0.25f, 0.25f)}};
    assert_int_equal(fn_material_create(ctx, &gloss, &m), FN_OK);
    assert_false(fn_material_is_specular(m));
    fn_shading sh = tilted_shading();
    fn_vec3 wo = dir_at(sh.n, 0.7, 0.0), wi = dir_at(sh.n, 0.2, 2.5); /* far from the gloss lobe */
    fn_rgb f = fn_material_eval(m, &sh, wo, wi);
    assert_true(f.r >= 0.499f * (float)(1.0 / TEST_PI)); /* 0 when albedo is dropped */
    fn_material_release(m);
    gloss.phong.specular = fn_rgb3(0.75f, 0.5f, 0.5f); /* 0.5 + 0.75 > 1 */
    assert_int_equal(fn_material_create(ctx, &gloss, &m), FN_ERROR_INPUT);

    /* Every name the registry lists makes its model, with every parameter at its default. */
    const char *names[16] = {NULL};
    for (size_t i = 0; i < 15 && fn_material_registered(i); ++i) {
        names[i] = fn_material_registered(i);
    }
    size_t count = 0;
    for (; names[count]; ++count) {
        fn_material_desc d = {.model = names[count]};
        assert_int_equal(fn_material_create(ctx, &d, &m), FN_OK);
        assert_string_equal(fn_material_model(m), names[count]);
        fn_material_release(m);
    }
    assert_int_equal(count, 7);
    /* An unknown model: its own status, and the message lists the known ones. */
    fn_material_desc gold = {.model = "gold"};
    fn_material_error error;
    assert_false(fn_material_validate(&gold, &error));
    assert_string_equal(error.field, "model");
    assert_non_null(strstr(error.reason, "'gold' is not a material model (known: diffuse, emission, mirror"));
    assert_int_equal(fn_material_create(ctx, &gold, &m), FN_ERROR_UNKNOWN_NAME);
    assert_non_null(strstr(fn_context_error(ctx), "unknown material type 'gold' (known: diffuse, emission"));
    fn_material_release(NULL);
    fn_context_release(ctx);
}

/* Which samples are diffuse (the path tracer's roulette follows only those): every sample of
 * "diffuse", phong's from its diffuse lobe and not from its gloss, none of mirror, glass, metal or
 * frosted glass, whatever a model wrote there before. */
static void test_diffuse_samples(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_shading sh = tilted_shading();
    fn_vec3 wo = dir_at(sh.n, 0.7, 0.0);
    const struct {
        fn_material_desc desc;
        float uc;
        bool diffuse;
    } cases[] = {
        {{.model = "diffuse"}, 0.5f, true},
        {{.model = "phong", .phong = {.albedo = fn_rgb3(0.5f, 0.5f, 0.5f), .specular = fn_rgb3(0.25f, 0.25f, 0.25f)}},
         0.99f, true}, /* uc above the gloss's share: the diffuse lobe */
        {{.model = "phong", .phong = {.albedo = fn_rgb3(0.5f, 0.5f, 0.5f), .specular = fn_rgb3(0.25f, 0.25f, 0.25f)}},
         0.01f, false},
        {{.model = "mirror"}, 0.5f, false},
        {{.model = "dielectric", .dielectric = {.ior = 1.5f}}, 0.99f, false},
        {{.model = "conductor"}, 0.5f, false},
        {{.model = "rough-dielectric"}, 0.99f, false},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        fn_material *m = NULL;
        assert_int_equal(fn_material_create(ctx, &cases[i].desc, &m), FN_OK);
        fn_bsdf_sample bs = {.diffuse = !cases[i].diffuse}; /* the wrong answer beforehand */
        int found = 0;
        for (int k = 0; k < 16 && !found; ++k) { /* a few directions, in case one is lost */
            found = fn_material_sample(m, &sh, wo, cases[i].uc, 0.1f + 0.05f * (float)k, 0.3f, &bs);
        }
        assert_true(found);
        if (bs.diffuse != cases[i].diffuse) {
            fail_msg("%s (uc %.2f): diffuse %d", cases[i].desc.model, (double)cases[i].uc, bs.diffuse);
        }
        fn_material_release(m);
    }
    fn_context_release(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_chi2_p_value),
        cmocka_unit_test(test_mirror_direction_and_weight),
        cmocka_unit_test(test_mirror_validate),
        cmocka_unit_test(test_dielectric_fresnel),
        cmocka_unit_test(test_dielectric_refraction),
        cmocka_unit_test(test_dielectric_validate),
        cmocka_unit_test(test_phong_chi2),
        cmocka_unit_test(test_phong_chi2_rejects_injected_bugs),
        cmocka_unit_test(test_phong_weights),
        cmocka_unit_test(test_phong_energy),
        cmocka_unit_test(test_phong_validate),
        cmocka_unit_test(test_registry),
        cmocka_unit_test(test_diffuse_samples),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
