/* The GGX microfacet models (conductor, rough-dielectric) and their shared distribution (ggx.h).
 *
 * Distribution: D integrates to 1 over the projected hemisphere, the visible-normal density to 1
 * over h, G1 lies in [0, 1], the height-correlated G1(wo) G1(wi) <= G2 <= min(G1(wo), G1(wi)) and the
 * uncorrelated G2 = G1(wo) G1(wi).
 *
 * Each model, at incoming angles 0, 30, 60, 85 degrees (the dielectric from outside and from inside)
 * and roughness 0.1, 0.4, 0.9, with 1e6 samples:
 *   - chi-square of sample() against pdf() over the whole sphere, 64 (cos theta) x 128 (phi) bins of
 *     equal solid angle around n, with the refused samples as one more cell (against the pdf's
 *     missing mass), Sidak-corrected over all the chi-square tests of this file. Expected counts come
 *     from ADAPTIVE Simpson integration of the pdf over each bin (not chi2.h's 4 x 4 midpoint grid,
 *     whose error on a lobe of alpha = 0.01, narrower than a bin, would reject correct code); the
 *     statistic, pooling and p-value are chi2.h's;
 *   - per sample: weight = eval |cos| / pdf (relative 1e-3; samples with pdf < 1e-6 or grazing,
 *     |cos theta_i| < 1e-3, are skipped and counted), weights finite and non-negative; the sample's
 *     pdf field = pdf() and pdf() > 0 where a sample landed, but for 1e-5 of the samples (rounding
 *     at the critical angle and at grazing microfacets, see assert_run_passes);
 *   - energy: E[weight] <= 1 + 3 standard errors. For the dielectric the transmitted weights are
 *     multiplied by etap^2 first: the model is the radiance BSDF whose f_t carries 1 / etap^2 (see
 *     rough_dielectric.c), so only R + T with that factor undone is the scattered fraction of energy.
 *     At low roughness the loss of single scattering is small: > 0.95 for the conductor at normal
 *     incidence, > 0.9 for the dielectric.
 * The conductor runs with both maskings; the dielectric as Cycles 3.4 computes it (the default: F at
 * the shading normal, uncorrelated masking) and as pbrt-v4 does (F at the microfacet, correlated).
 * Also: the conductor is reciprocal, the microfacet dielectric obeys f(wo, wi) / eta_o^2 = f(wi, wo) /
 * eta_i^2 (the default is not reciprocal: F(wo.n) is not F(wi.n)), the two placements differ by F
 * alone, and the parameters validate and default.
 *
 * Each statistical check is shown to reject an injected bug (test-only copies of the model tables):
 *   - pdf() returning twice the density                       -> chi-square (both models);
 *   - sampling h from D(h) cos instead of the visible normals, the pdf still claiming visible
 *     normals                                                  -> chi-square (both models);
 *   - pdf(wi, wo) instead of pdf(wo, wi) (not symmetric)       -> chi-square (both models);
 *   - eval without the G2 term                                 -> the weight check (both models). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#ifndef M_PI /* not in strict C17 with _POSIX_C_SOURCE; chi2.h uses it too */
#define M_PI 3.14159265358979323846
#endif

#include "chi2.h"
#include "fn_material.h"
#include "fn_rng.h"
#include "fn_sampling.h"
#include "materials/ggx.h"
#include "materials/material_model.h"

#define N_SAMPLES 1000000u
/* Quadrature tolerances: relative per subinterval (above the pdf's single-precision noise of about
 * 1e-7), and absolute per unit length of the subinterval, so that a bin's error is at most about
 * 1e-7 x its cos theta range of 0.03 = 3e-9 of probability, 3e-3 expected samples. The depth limits:
 * the outer integral (over cos theta) must resolve the transmitted lobe of alpha = 0.01 at a pole,
 * 1e-5 wide in cos theta; the inner one (over phi) is capped lower because the GGX pdf jumps where
 * the microfacet normal reaches the horizon (D(h) -> alpha^2 / pi there, not 0) - for transmission
 * the circle cos theta_i = -cos theta_o / ior - and on that circle rounding decides the side at
 * every phi, which no tolerance can satisfy. */
#define QUAD_REL_TOL 1e-6
#define QUAD_INNER_TOL 1e-7
#define QUAD_OUTER_TOL 1e-7
#define QUAD_INNER_DEPTH 12
#define QUAD_OUTER_DEPTH 20
#define COS_BINS 64
#define PHI_BINS 128
#define WEIGHT_TOLERANCE 1e-3
#define MIN_PDF 1e-6
/* Below this |cos theta_i| the frame change alone (1e-7 absolute on cos theta) moves G2 and the
 * cosine by more than the tolerance; such weights are below 1e-3 and are counted, not checked. */
#define MIN_COS 1e-3f
#define N_ANGLES 4
#define N_ROUGHNESS 3
/* the chi-square tests that must pass: angles x roughness x (conductor x 2 maskings, dielectric x 2
 * sides x 2 models) */
#define N_CHI2_TESTS (N_ANGLES * N_ROUGHNESS * 6)

static const double angles_deg[N_ANGLES] = {0.0, 30.0, 60.0, 85.0};
static const float roughnesses[N_ROUGHNESS] = {0.1f, 0.4f, 0.9f};

/* ---------------------------------------------------------------------------------------------- */
/* Adaptive Simpson quadrature (double precision), nested for two dimensions. */

typedef double (*integrand_fn)(const void *ctx, double x);

static double simpson_step(integrand_fn f, const void *ctx, double a, double b, double fa, double fm, double fb,
                           double whole, double tol, int depth)
{
    double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
    double flm = f(ctx, lm), frm = f(ctx, rm);
    double left = (m - a) / 6.0 * (fa + 4.0 * flm + fm), right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
    double delta = left + right - whole;
    if (depth <= 0 || fabs(delta) <= 15.0 * fmax(tol * (b - a), QUAD_REL_TOL * fabs(left + right))) {
        return left + right + delta / 15.0;
    }
    return simpson_step(f, ctx, a, m, fa, flm, fm, left, tol, depth - 1) +
           simpson_step(f, ctx, m, b, fm, frm, fb, right, tol, depth - 1);
}

/* Two pieces at least, each refined until it agrees with its halves; tol is per unit length. The
 * integrand's values at a and b are taken at a + nudge_a and b - nudge_b: where a bin ends on the
 * horizon the pdf jumps and single-precision rounding decides the side, and a wrong endpoint value
 * would never agree with its halves. */
static double integrate(integrand_fn f, const void *ctx, double a, double b, double nudge_a, double nudge_b,
                        double tol, int depth)
{
    double total = 0.0, h = 0.5 * (b - a);
    double fa = f(ctx, a + nudge_a), fb = f(ctx, b - nudge_b), fmid = f(ctx, a + h);
    for (int k = 0; k < 2; ++k) {
        double x0 = a + k * h, x1 = x0 + h, xm = x0 + 0.5 * h;
        double f0 = k == 0 ? fa : fmid, fm = f(ctx, xm), f1 = k == 0 ? fmid : fb;
        double whole = h / 6.0 * (f0 + 4.0 * fm + f1);
        total += simpson_step(f, ctx, x0, x1, f0, fm, f1, whole, tol, depth);
    }
    return total;
}

/* A density over directions around n, integrated over (cos theta, phi) rectangles (equal-area). */
typedef double (*direction_density_fn)(const void *ctx, fn_vec3 w);

typedef struct sphere_integrand {
    direction_density_fn density;
    const void *ctx;
    fn_vec3 t, b, n;
    double z;            /* the cos theta of the inner integral */
    double phi0, phi1;   /* the inner range */
} sphere_integrand;

static fn_vec3 direction_at(const sphere_integrand *s, double z, double phi)
{
    double r = sqrt(fmax(0.0, 1.0 - z * z)), x = r * cos(phi), y = r * sin(phi);
    return fn_v3((float)(s->t.x * x + s->b.x * y + s->n.x * z), (float)(s->t.y * x + s->b.y * y + s->n.y * z),
                 (float)(s->t.z * x + s->b.z * y + s->n.z * z));
}

static double inner_phi(const void *ctx, double phi)
{
    const sphere_integrand *s = ctx;
    return s->density(s->ctx, direction_at(s, s->z, phi));
}

static double outer_z(const void *ctx, double z)
{
    sphere_integrand s = *(const sphere_integrand *)ctx;
    s.z = z;
    return integrate(inner_phi, &s, s.phi0, s.phi1, 0.0, 0.0, QUAD_INNER_TOL, QUAD_INNER_DEPTH);
}

static double integrate_rect(direction_density_fn density, const void *ctx, fn_vec3 n, double z0, double z1,
                             double phi0, double phi1)
{
    sphere_integrand s = {density, ctx, {0, 0, 0}, {0, 0, 0}, n, 0.0, phi0, phi1};
    fn_basis(n, &s.t, &s.b);
    /* 1e-5 off the horizon: well clear of the 1e-7 rounding of cos theta in the frame changes, and
     * far from the poles, where the transmitted lobe of alpha = 0.01 is only 1e-5 wide in cos theta */
    return integrate(outer_z, &s, z0, z1, z0 == 0.0 ? 1e-5 : 0.0, z1 == 0.0 ? 1e-5 : 0.0, QUAD_OUTER_TOL,
                     QUAD_OUTER_DEPTH);
}

/* ---------------------------------------------------------------------------------------------- */
/* One configuration of a model, and what sampling it 1e6 times found. */

typedef struct bsdf_case {
    const fn_bsdf_model *model;
    fn_material mat;
    fn_shading sh;
    fn_vec3 wo;
    bool dielectric; /* undo etap^2 on transmitted weights in the energy sum */
} bsdf_case;

/* The roughness of a conductor or a rough dielectric (or of a copy of either's table). */
static float roughness_of(const fn_material *m)
{
    return strcmp(m->model->name, "conductor") == 0 ? m->params.conductor.roughness
                                                    : m->params.rough_dielectric.roughness;
}

typedef struct run_result {
    chi2_result chi2;
    uint64_t refused;
    uint64_t weight_checked, weight_bad, low_pdf_skipped, grazing_skipped;
    uint64_t pdf_field_bad, zero_pdf_samples, bad_weights;
    double max_weight_error;
    double energy, energy_se;        /* E[weight], etap^2 undone for the dielectric */
    double reflected, transmitted;   /* its two parts */
} run_result;

static const fn_vec3 tilted_normal = {0.3f, -0.5f, 0.81240384f}; /* unit, off the axes */

/* The variants: height_correlated masking (both models); microfacet_fresnel, for the dielectric, F at
 * the microfacet normal rather than the shading one. */
static bsdf_case make_variant_case(const fn_bsdf_model *model, float roughness, double theta_deg, bool inside,
                                   bool microfacet_fresnel, bool height_correlated)
{
    bsdf_case c;
    memset(&c, 0, sizeof c);
    c.model = model;
    c.dielectric = strstr(model->name, "dielectric") != NULL;
    fn_material_desc d = {.model = model->name};
    if (c.dielectric) {
        d.rough_dielectric.roughness = roughness;
        d.rough_dielectric.microfacet_fresnel = microfacet_fresnel;
        d.rough_dielectric.height_correlated = height_correlated;
    } else {
        d.conductor.height_correlated = height_correlated;
        d.conductor.roughness = roughness;
    }
    char err[128] = "";
    const char *bad = model->validate(&d, err, sizeof err);
    if (bad) {
        fail_msg("validate: %s %s", bad, err);
    }
    c.mat = fn_model_material(model, &d);
    c.sh.p = fn_v3(0.0f, 0.0f, 0.0f);
    c.sh.n = fn_normalize(tilted_normal);
    double th = theta_deg * M_PI / 180.0, phi = 1.1;
    fn_vec3 local = fn_v3((float)(sin(th) * cos(phi)), (float)(sin(th) * sin(phi)),
                          (float)(inside ? -cos(th) : cos(th)));
    c.wo = fn_normalize(fn_local_to_world(local, c.sh.n));
    return c;
}

static bsdf_case make_case(const fn_bsdf_model *model, float roughness, double theta_deg, bool inside)
{
    return make_variant_case(model, roughness, theta_deg, inside, false, false);
}

static double case_pdf(const void *ctx, fn_vec3 w)
{
    const bsdf_case *c = ctx;
    return c->model->pdf(&c->mat, &c->sh, c->wo, w);
}

/* etap^2 for a transmitted direction (1 for a reflected one). */
static double eta_squared(const bsdf_case *c, fn_vec3 wi)
{
    float co = fn_dot(c->wo, c->sh.n), ci = fn_dot(wi, c->sh.n);
    if (!c->dielectric || co * ci > 0.0f) {
        return 1.0;
    }
    double ior = c->mat.params.rough_dielectric.ior, etap = co > 0.0f ? ior : 1.0 / ior;
    return etap * etap;
}

static run_result run_case(const bsdf_case *c, uint64_t seed)
{
    run_result r;
    memset(&r, 0, sizeof r);
    const int nb = COS_BINS * PHI_BINS;
    double *observed = calloc((size_t)nb, sizeof(double));
    double *pairs = calloc(2 * ((size_t)nb + 1), sizeof(double));
    assert_non_null(observed);
    assert_non_null(pairs);
    fn_vec3 n = c->sh.n, t, b;
    fn_basis(n, &t, &b);
    fn_rng rng = fn_rng_seeded(seed, 0x66787);
    double sum = 0.0, sum2 = 0.0, sum_r = 0.0, sum_t = 0.0;
    for (uint32_t i = 0; i < N_SAMPLES; ++i) {
        float uc = fn_rng_float(&rng), u1 = fn_rng_float(&rng), u2 = fn_rng_float(&rng);
        fn_bsdf_sample s;
        if (!c->model->sample(&c->mat, &c->sh, c->wo, uc, u1, u2, &s)) {
            r.refused++;
            continue;
        }
        double len = fn_length(s.wi);
        if (!fn_vec3_is_finite(s.wi) || fabs(len - 1.0) > 1e-3) {
            r.chi2.outside++;
            continue;
        }
        /* the histogram */
        double z = fn_dot(s.wi, n), phi = atan2(fn_dot(s.wi, b), fn_dot(s.wi, t));
        phi = phi < 0.0 ? phi + 2.0 * M_PI : phi;
        int iz = (int)((z + 1.0) * 0.5 * COS_BINS), ip = (int)(phi / (2.0 * M_PI) * PHI_BINS);
        iz = iz < 0 ? 0 : (iz >= COS_BINS ? COS_BINS - 1 : iz);
        ip = ip < 0 ? 0 : (ip >= PHI_BINS ? PHI_BINS - 1 : ip);
        observed[iz * PHI_BINS + ip] += 1.0;
        /* the weight against eval and pdf */
        float w = s.weight.r;
        if (!isfinite(w) || w < 0.0f || !isfinite(s.pdf) || s.pdf < 0.0f) {
            r.bad_weights++;
            continue;
        }
        float pdf = c->model->pdf(&c->mat, &c->sh, c->wo, s.wi);
        if (!(pdf > 0.0f)) {
            r.zero_pdf_samples++;
        }
        if (pdf < MIN_PDF || s.pdf < MIN_PDF) {
            r.low_pdf_skipped++;
        } else if (fabsf(fn_dot(s.wi, n)) < MIN_COS) {
            r.grazing_skipped++;
        } else {
            fn_rgb f = c->model->eval(&c->mat, &c->sh, c->wo, s.wi);
            double expected = (double)f.r * fabs((double)fn_dot(s.wi, n)) / pdf;
            double err = fabs(w - expected) / fmax(expected, 1e-12);
            r.weight_checked++;
            r.max_weight_error = fmax(r.max_weight_error, err);
            if (!(err <= WEIGHT_TOLERANCE)) {
                r.weight_bad++;
            }
            if (!(fabs(s.pdf - pdf) <= WEIGHT_TOLERANCE * pdf)) {
                r.pdf_field_bad++;
            }
        }
        /* energy, refused samples counting 0 */
        double e2 = eta_squared(c, s.wi), we = w * e2;
        sum += we;
        sum2 += we * we;
        if (e2 == 1.0 && fn_dot(s.wi, n) * fn_dot(c->wo, n) > 0.0f) {
            sum_r += we;
        } else {
            sum_t += we;
        }
    }
    r.energy = sum / N_SAMPLES;
    r.energy_se = sqrt(fmax(0.0, sum2 / N_SAMPLES - r.energy * r.energy) / N_SAMPLES);
    r.reflected = sum_r / N_SAMPLES;
    r.transmitted = sum_t / N_SAMPLES;

    /* expected counts, then chi2.h's statistic: bins below 5 pooled, refused samples one more cell */
    double dz = 2.0 / COS_BINS, dphi = 2.0 * M_PI / PHI_BINS;
    for (int iz = 0; iz < COS_BINS; ++iz) {
        for (int ip = 0; ip < PHI_BINS; ++ip) {
            double p = integrate_rect(case_pdf, c, n, -1.0 + iz * dz, -1.0 + (iz + 1) * dz, ip * dphi,
                                      (ip + 1) * dphi);
            int k = iz * PHI_BINS + ip;
            r.chi2.pdf_integral += p;
            pairs[2 * k] = p * N_SAMPLES;
            pairs[2 * k + 1] = observed[k];
            if (pairs[2 * k] == 0.0 && observed[k] > 0.0) {
                r.chi2.in_zero_pdf += (uint64_t)observed[k];
            }
        }
    }
    pairs[2 * nb] = fmax(0.0, (1.0 - r.chi2.pdf_integral) * N_SAMPLES);
    pairs[2 * nb + 1] = (double)r.refused;
    chi2_statistic(&r.chi2, pairs, nb + 1);
    free(observed);
    free(pairs);
    return r;
}

static double chi2_alpha(void) { return chi2_sidak(0.01, N_CHI2_TESTS); }

static void print_run(const char *what, const bsdf_case *c, double theta, bool inside, const run_result *r)
{
    print_message("%-22s r %.1f theta %4.1f%s: chi2 %8.1f dof %5d p %.3g | pdf int %.5f refused %llu | weight "
                  "max err %.1e bad %llu skipped %llu+%llu pdf-field %llu zero-pdf %llu | E %.5f +- %.5f (R %.4f "
                  "T %.4f)\n",
                  what, (double)roughness_of(&c->mat), theta, inside ? " in " : " out", r->chi2.chi2, r->chi2.dof,
                  r->chi2.p_value, r->chi2.pdf_integral, (unsigned long long)r->refused, r->max_weight_error,
                  (unsigned long long)r->weight_bad, (unsigned long long)r->low_pdf_skipped,
                  (unsigned long long)r->grazing_skipped, (unsigned long long)r->pdf_field_bad,
                  (unsigned long long)r->zero_pdf_samples, r->energy, r->energy_se, r->reflected, r->transmitted);
}

/* Every check that a correct model must pass. */
static void assert_run_passes(const char *what, const run_result *r)
{
    assert_true(chi2_passes(&r->chi2, chi2_alpha(), what));
    assert_int_equal(r->bad_weights, 0);
    assert_int_equal(r->weight_bad, 0);
    /* The sample's pdf field comes from the sampled microfacet normal, pdf() from the one recomputed
     * from wi; at the critical angle F has an infinite slope and the rounding between the two moves
     * it by more than 1e-3 (about one sample in 1e6 does). Likewise a recomputed normal can fall
     * just behind a direction that grazes it. Both are allowed at 1e-5 of the samples. */
    assert_true(r->pdf_field_bad <= N_SAMPLES / 100000);
    assert_true(r->zero_pdf_samples <= N_SAMPLES / 100000);
    assert_true(r->weight_checked > N_SAMPLES / 2);
    assert_true(r->energy <= 1.0 + 3.0 * r->energy_se);
}

/* ---------------------------------------------------------------------------------------------- */
/* The distribution. */

typedef struct d_ctx {
    float alpha;
    fn_vec3 wo; /* for the visible-normal density */
} d_ctx;

static double projected_d(const void *ctx, fn_vec3 h)
{
    const d_ctx *d = ctx;
    return h.z > 0.0f ? (double)fn_ggx_d(h, d->alpha) * h.z : 0.0;
}

static double visible_d(const void *ctx, fn_vec3 h)
{
    const d_ctx *d = ctx;
    return fn_ggx_pdf_visible(d->wo, h, d->alpha);
}

static void test_d_normalised(void **state)
{
    (void)state;
    const float alphas[] = {0.05f, 0.3f, 1.0f};
    const fn_vec3 z = {0.0f, 0.0f, 1.0f};
    for (int i = 0; i < 3; ++i) {
        d_ctx d = {alphas[i], z};
        double integral = integrate_rect(projected_d, &d, z, 0.0, 1.0, 0.0, 2.0 * M_PI);
        print_message("alpha %.2f: int D(h) (n.h) dh = %.7f\n", (double)alphas[i], integral);
        assert_true(fabs(integral - 1.0) < 1e-4);
        /* the visible normals of any wo form a density over h */
        for (int k = 0; k < N_ANGLES; ++k) {
            double th = angles_deg[k] * M_PI / 180.0;
            d.wo = fn_v3((float)sin(th), 0.0f, (float)cos(th));
            double v = integrate_rect(visible_d, &d, z, 0.0, 1.0, 0.0, 2.0 * M_PI);
            assert_true(fabs(v - 1.0) < 1e-4);
        }
    }
    assert_float_equal(fn_ggx_alpha(0.5f), 0.25f, 1e-7f);
    assert_float_equal(fn_ggx_alpha(0.001f), FN_GGX_MIN_ALPHA, 0.0f);
}

static void test_masking_bounds(void **state)
{
    (void)state;
    const float alphas[] = {FN_GGX_MIN_ALPHA, 0.01f, 0.16f, 0.81f, 1.0f};
    for (int a = 0; a < 5; ++a) {
        for (int i = 0; i <= 90; i += 5) {
            for (int j = 0; j <= 90; j += 5) {
                double ti = (i == 90 ? 89.99 : i) * M_PI / 180.0, tj = (j == 90 ? 89.99 : j) * M_PI / 180.0;
                fn_vec3 wo = fn_v3((float)sin(ti), 0.0f, (float)cos(ti));
                fn_vec3 wi = fn_v3((float)(-sin(tj) * 0.6), (float)(sin(tj) * 0.8), (float)cos(tj));
                float g1o = fn_ggx_g1(wo, alphas[a]), g1i = fn_ggx_g1(wi, alphas[a]);
                float g2 = fn_ggx_g2(wo, wi, alphas[a], true);
                assert_true(g1o >= 0.0f && g1o <= 1.0f);
                assert_true(g1i >= 0.0f && g1i <= 1.0f);
                assert_true(g2 <= fminf(g1o, g1i) * (1.0f + 1e-6f));
                assert_true(g2 >= g1o * g1i * (1.0f - 1e-6f)); /* correlation only helps */
                assert_float_equal(fn_ggx_g2(wo, wi, alphas[a], false), g1o * g1i, 1e-6f);
                /* Lambda is symmetric in the side */
                assert_float_equal(fn_ggx_g1(fn_v3(wo.x, wo.y, -wo.z), alphas[a]), g1o, 0.0f);
            }
        }
        assert_float_equal(fn_ggx_g1(fn_v3(1.0f, 0.0f, 0.0f), alphas[a]), 0.0f, 0.0f);
        assert_float_equal(fn_ggx_g1(fn_v3(0.0f, 0.0f, 1.0f), alphas[a]), 1.0f, 0.0f);
    }
}

static void test_fresnel(void **state)
{
    (void)state;
    /* normal incidence ((eta - 1) / (eta + 1))^2 = 0.04 from either side */
    assert_float_equal(fn_ggx_fresnel_dielectric(1.0f, 1.5f), 0.04f, 1e-6f);
    assert_float_equal(fn_ggx_fresnel_dielectric(-1.0f, 1.5f), 0.04f, 1e-6f);
    /* Brewster's angle atan(1.5): the parallel part vanishes; the perpendicular one is 0.1479 */
    float cb = cosf(atanf(1.5f));
    assert_float_equal(fn_ggx_fresnel_dielectric(cb, 1.5f), 0.5f * 0.14793f, 1e-4f);
    /* total internal reflection beyond asin(1 / 1.5) inside */
    assert_float_equal(fn_ggx_fresnel_dielectric(-cosf(asinf(1.0f / 1.5f) + 0.01f), 1.5f), 1.0f, 0.0f);
    assert_float_equal(fn_ggx_fresnel_dielectric(0.0f, 1.5f), 1.0f, 1e-6f);
}

/* ---------------------------------------------------------------------------------------------- */
/* The models over the grid of configurations. */

static void test_conductor_statistics(void **state)
{
    (void)state;
    for (int hc = 0; hc < 2; ++hc) {
        const char *what = hc ? "conductor correlated" : "conductor";
        for (int ir = 0; ir < N_ROUGHNESS; ++ir) {
            for (int ia = 0; ia < N_ANGLES; ++ia) {
                bsdf_case c = make_variant_case(&fn_model_conductor, roughnesses[ir], angles_deg[ia], false, false,
                                                hc == 1);
                run_result r = run_case(&c, 1000u + (uint64_t)(hc * 100 + ir * N_ANGLES + ia));
                print_run(what, &c, angles_deg[ia], false, &r);
                assert_run_passes(what, &r);
                if (ir == 0 && ia == 0) {
                    assert_true(r.energy > 0.95); /* single scattering loses little at low roughness */
                }
            }
        }
    }
}

static void test_rough_dielectric_statistics(void **state)
{
    (void)state;
    for (int micro = 0; micro < 2; ++micro) { /* Cycles 3.4's model, then pbrt-v4's */
        const char *what = micro ? "rough-dielectric pbrt" : "rough-dielectric";
        for (int side = 0; side < 2; ++side) {
            for (int ir = 0; ir < N_ROUGHNESS; ++ir) {
                for (int ia = 0; ia < N_ANGLES; ++ia) {
                    bsdf_case c = make_variant_case(&fn_model_rough_dielectric, roughnesses[ir], angles_deg[ia],
                                                    side == 1, micro == 1, micro == 1);
                    run_result r = run_case(&c, 2000u + (uint64_t)(micro * 1000 + side * 100 + ir * N_ANGLES + ia));
                    print_run(what, &c, angles_deg[ia], side == 1, &r);
                    assert_run_passes(what, &r);
                    if (ir == 0) {
                        assert_true(r.energy > 0.9);
                    }
                }
            }
        }
    }
}

/* Random pairs of directions, on either side of a tilted normal. */
static void random_pair(fn_rng *rng, fn_vec3 *wo, fn_vec3 *wi)
{
    *wo = fn_sample_uniform_sphere(fn_rng_float(rng), fn_rng_float(rng));
    *wi = fn_sample_uniform_sphere(fn_rng_float(rng), fn_rng_float(rng));
}

static void test_conductor_reciprocity(void **state)
{
    (void)state;
    fn_rng rng = fn_rng_seeded(7, 1);
    for (int ir = 0; ir < N_ROUGHNESS; ++ir) {
        bsdf_case c = make_case(&fn_model_conductor, roughnesses[ir], 0.0, false);
        int nonzero = 0;
        for (int i = 0; i < 100000; ++i) {
            fn_vec3 wo, wi;
            random_pair(&rng, &wo, &wi);
            float a = c.model->eval(&c.mat, &c.sh, wo, wi).r, b = c.model->eval(&c.mat, &c.sh, wi, wo).r;
            assert_true(fabsf(a - b) <= 1e-5f * fmaxf(a, b));
            bool same = fn_dot(wo, c.sh.n) * fn_dot(wi, c.sh.n) > 0.0f;
            assert_true(same || a == 0.0f); /* no transmission */
            nonzero += a > 0.0f;
        }
        assert_true(nonzero > 40000);
    }
}

static void test_rough_dielectric_reciprocity(void **state)
{
    (void)state;
    /* radiance BSDFs obey f(wo, wi) / eta_o^2 = f(wi, wo) / eta_i^2 (Veach 1997, 5.2.2); this checks
     * the 1 / etap^2 factor of f_t and the half vector's symmetry. Skipped: transmission pairs whose
     * outside direction grazes the microfacet (|cos| < 0.03): the inside direction is then at the
     * critical angle, where 1 - F computed from it is ill-conditioned in single precision (cos_t^2
     * = 1 - (1 - c^2) ior^2 cancels). */
    fn_rng rng = fn_rng_seeded(7, 2);
    for (int ir = 0; ir < N_ROUGHNESS; ++ir) {
        bsdf_case c = make_variant_case(&fn_model_rough_dielectric, roughnesses[ir], 0.0, false, true, true);
        int transmitted = 0, skipped = 0;
        for (int i = 0; i < 100000; ++i) {
            fn_vec3 wo, wi;
            random_pair(&rng, &wo, &wi);
            bool o_out = fn_dot(wo, c.sh.n) > 0.0f, i_out = fn_dot(wi, c.sh.n) > 0.0f;
            double ior = c.mat.params.rough_dielectric.ior, eta_o = o_out ? 1.0 : ior, eta_i = i_out ? 1.0 : ior;
            if (o_out != i_out) {
                fn_vec3 h = fn_normalize(fn_add(fn_scale(wo, (float)eta_o), fn_scale(wi, (float)eta_i)));
                if (fabsf(fn_dot(h, o_out ? wo : wi)) < 0.03f) {
                    skipped++;
                    continue;
                }
            }
            double a = c.model->eval(&c.mat, &c.sh, wo, wi).r / (eta_o * eta_o);
            double b = c.model->eval(&c.mat, &c.sh, wi, wo).r / (eta_i * eta_i);
            assert_true(fabs(a - b) <= 1e-3 * fmax(a, b) + 1e-7);
            transmitted += o_out != i_out && a > 0.0;
        }
        print_message("rough-dielectric reciprocity r %.1f: %d transmission pairs checked, %d skipped\n",
                      (double)roughnesses[ir], transmitted, skipped);
        assert_true(transmitted > 5000);
        assert_true(skipped < 2000);
    }
}

/* The two Fresnel placements differ only in F: for every pair, with h the microfacet normal that
 * scatters wo into wi and F_n = F(wo.n), F_h = F(wo.h), the shading normal's model times the
 * microfacet's F part equals the microfacet's model times the shading normal's, in f and in pdf:
 *     reflection    f_n F_h = f_h F_n,    transmission    f_n (1 - F_h) = f_h (1 - F_n). */
static void test_rough_dielectric_fresnel_split(void **state)
{
    (void)state;
    fn_rng rng = fn_rng_seeded(7, 3);
    for (int ir = 0; ir < N_ROUGHNESS; ++ir) {
        bsdf_case n = make_case(&fn_model_rough_dielectric, roughnesses[ir], 0.0, false);
        bsdf_case h = make_variant_case(&fn_model_rough_dielectric, roughnesses[ir], 0.0, false, true, false);
        double ior = n.mat.params.rough_dielectric.ior;
        int reflected = 0, transmitted = 0, differ = 0, skipped = 0;
        for (int i = 0; i < 100000; ++i) {
            fn_vec3 wo, wi;
            random_pair(&rng, &wo, &wi);
            bool o_out = fn_dot(wo, n.sh.n) > 0.0f, i_out = fn_dot(wi, n.sh.n) > 0.0f;
            double eta_o = o_out ? 1.0 : ior, eta_i = i_out ? 1.0 : ior;
            fn_vec3 m = fn_normalize(fn_add(fn_scale(wo, (float)eta_o), fn_scale(wi, (float)eta_i)));
            m = fn_dot(m, n.sh.n) < 0.0f ? fn_neg(m) : m;
            if (o_out != i_out && fabsf(fn_dot(m, o_out ? wo : wi)) < 0.03f) {
                skipped++; /* the inside direction at the critical angle: F(wo.h) is ill-conditioned */
                continue;
            }
            double f_shading = fn_ggx_fresnel_dielectric(fn_dot(wo, n.sh.n), (float)ior);
            double f_micro = fn_ggx_fresnel_dielectric(fn_dot(wo, m), (float)ior);
            bool reflect = o_out == i_out;
            double part_n = reflect ? f_shading : 1.0 - f_shading, part_h = reflect ? f_micro : 1.0 - f_micro;
            double en = n.model->eval(&n.mat, &n.sh, wo, wi).r, eh = h.model->eval(&h.mat, &h.sh, wo, wi).r;
            double pn = n.model->pdf(&n.mat, &n.sh, wo, wi), ph = h.model->pdf(&h.mat, &h.sh, wo, wi);
            assert_true(fabs(en * part_h - eh * part_n) <= 1e-3 * fmax(en * part_h, eh * part_n) + 1e-7);
            assert_true(fabs(pn * part_h - ph * part_n) <= 1e-3 * fmax(pn * part_h, ph * part_n) + 1e-7);
            reflected += reflect && en > 0.0;
            transmitted += !reflect && en > 0.0;
            differ += fabs(en - eh) > 1e-3 * fmax(en, eh);
        }
        print_message("rough-dielectric Fresnel split r %.1f: %d reflected and %d transmitted pairs, %d differ, "
                      "%d skipped\n", (double)roughnesses[ir], reflected, transmitted, differ, skipped);
        assert_true(reflected > 5000 && transmitted > 5000 && differ > 10000 && skipped < 2000);
    }
}

static void test_parameters(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_material *m = NULL;
    fn_material_desc d = {.model = "conductor"};
    assert_int_equal(fn_material_create(ctx, &d, &m), FN_OK);
    assert_float_equal(m->params.conductor.roughness, 0.3f, 0.0f);
    assert_float_equal(m->params.conductor.specular.g, 1.0f, 0.0f);
    assert_false(m->params.conductor.height_correlated);
    fn_material_release(m);
    d.conductor.specular = fn_rgb3(1.0f, 0.5f, 0.25f);
    d.conductor.roughness = 0.5f;
    assert_int_equal(fn_material_create(ctx, &d, &m), FN_OK);
    /* the tint scales every channel of f and of the weight */
    fn_shading sh = {.p = {0, 0, 0}, .n = {0, 0, 1}};
    fn_vec3 wo = fn_normalize(fn_v3(0.3f, 0.1f, 0.9f)), wi = fn_normalize(fn_v3(-0.2f, -0.1f, 0.8f));
    fn_rgb f = fn_material_eval(m, &sh, wo, wi);
    assert_float_equal(f.g, 0.5f * f.r, 1e-6f * f.r);
    fn_bsdf_sample s;
    assert_true(fn_material_sample(m, &sh, wo, 0.5f, 0.3f, 0.6f, &s));
    assert_float_equal(s.weight.b, 0.25f * s.weight.r, 1e-6f * s.weight.r);
    assert_false(s.delta);
    assert_false(fn_material_is_specular(m));
    fn_material_release(m);
    /* a bad value is refused, naming the model and the parameter, and nothing is made */
    fn_material_error error;
    const float bad_roughness[] = {-0.1f, 1.5f, NAN};
    for (int i = 0; i < 3; ++i) {
        fn_material_desc e = {.model = "conductor", .conductor = {.roughness = bad_roughness[i]}};
        assert_false(fn_material_validate(&e, &error));
        assert_string_equal(error.field, "roughness");
        assert_int_equal(fn_material_create(ctx, &e, &m), FN_ERROR_INPUT);
        assert_null(m);
        assert_non_null(strstr(fn_context_error(ctx), "conductor roughness "));
        e = (fn_material_desc){.model = "rough-dielectric", .rough_dielectric = {.roughness = bad_roughness[i]}};
        assert_false(fn_material_validate(&e, &error));
        assert_string_equal(error.field, "roughness");
        assert_int_equal(fn_material_create(ctx, &e, &m), FN_ERROR_INPUT);
        assert_non_null(strstr(fn_context_error(ctx), "rough-dielectric roughness "));
    }
    fn_material_desc e = {.model = "conductor", .conductor = {.specular = fn_rgb3(1.2f, 0.0f, 0.0f)}};
    assert_false(fn_material_validate(&e, &error));
    assert_string_equal(error.field, "specular");
    assert_string_equal(error.reason, "(1.2, 0, 0) must lie in [0, 1]");
    assert_int_equal(fn_material_create(ctx, &e, &m), FN_ERROR_INPUT);
    fn_material_desc g = {.model = "rough-dielectric"};
    assert_int_equal(fn_material_create(ctx, &g, &m), FN_OK);
    assert_float_equal(m->params.rough_dielectric.ior, 1.5f, 0.0f);
    assert_float_equal(m->params.rough_dielectric.roughness, 0.3f, 0.0f);
    assert_false(m->params.rough_dielectric.microfacet_fresnel); /* Cycles 3.4's placement */
    assert_false(m->params.rough_dielectric.height_correlated);  /* and masking */
    fn_material_release(m);
    const float bad_ior[] = {-1.5f, 1.0f, INFINITY, NAN};
    for (int i = 0; i < 4; ++i) {
        g.rough_dielectric.ior = bad_ior[i];
        assert_false(fn_material_validate(&g, &error));
        assert_string_equal(error.field, "ior");
        assert_int_equal(fn_material_create(ctx, &g, &m), FN_ERROR_INPUT);
    }
    fn_context_release(ctx);
}

/* ---------------------------------------------------------------------------------------------- */
/* Injected bugs: copies of the tables with one function wrong. */

static float pdf_twice_conductor(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    return 2.0f * fn_model_conductor.pdf(m, sh, wo, wi);
}

static float pdf_twice_dielectric(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    return 2.0f * fn_model_rough_dielectric.pdf(m, sh, wo, wi);
}

static float pdf_swapped_conductor(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    return fn_model_conductor.pdf(m, sh, wi, wo);
}

static float pdf_swapped_dielectric(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    return fn_model_rough_dielectric.pdf(m, sh, wi, wo);
}

static float g2_world(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    fn_ggx_frame f = fn_ggx_frame_of(sh->n);
    bool correlated = strcmp(m->model->name, "conductor") == 0 ? m->params.conductor.height_correlated
                                                                : m->params.rough_dielectric.height_correlated;
    return fn_ggx_g2(fn_ggx_to_local(&f, wo), fn_ggx_to_local(&f, wi), fn_ggx_alpha(roughness_of(m)), correlated);
}

static fn_rgb eval_no_g_conductor(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    fn_rgb f = fn_model_conductor.eval(m, sh, wo, wi);
    float g = g2_world(m, sh, wo, wi);
    return g > 0.0f ? fn_rgb_scale(f, 1.0f / g) : f;
}

static fn_rgb eval_no_g_dielectric(const fn_material *m, const fn_shading *sh, fn_vec3 wo, fn_vec3 wi)
{
    fn_rgb f = fn_model_rough_dielectric.eval(m, sh, wo, wi);
    float g = g2_world(m, sh, wo, wi);
    return g > 0.0f ? fn_rgb_scale(f, 1.0f / g) : f;
}

/* h from D(h) cos theta_h (tan^2 theta = alpha^2 u1 / (1 - u1)) rather than from the visible normals. */
static fn_vec3 sample_d_cos(float alpha, float u1, float u2)
{
    float tan2 = alpha * alpha * u1 / (1.0f - u1), phi = 2.0f * FN_PI * u2;
    float cos_t = 1.0f / sqrtf(1.0f + tan2), sin_t = sqrtf(fmaxf(0.0f, 1.0f - cos_t * cos_t));
    return fn_v3(sin_t * cosf(phi), sin_t * sinf(phi), cos_t);
}

/* Fills s from a local wi, with the weight from eval and pdf (so that only the density is wrong). */
static bool finish_sample(const fn_bsdf_model *real, const fn_material *m, const fn_shading *sh, fn_vec3 wo,
                          const fn_ggx_frame *f, fn_vec3 li, fn_bsdf_sample *s)
{
    s->wi = fn_normalize(fn_ggx_to_world(f, li));
    s->pdf = real->pdf(m, sh, wo, s->wi);
    if (!(s->pdf > 0.0f)) {
        return false;
    }
    s->weight = fn_rgb_scale(real->eval(m, sh, wo, s->wi), fabsf(fn_dot(s->wi, sh->n)) / s->pdf);
    s->delta = false;
    return true;
}

static bool sample_d_conductor(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1, float u2,
                               fn_bsdf_sample *s)
{
    (void)uc;
    fn_ggx_frame f = fn_ggx_frame_of(sh->n);
    fn_vec3 lo = fn_ggx_to_local(&f, wo);
    float side = lo.z < 0.0f ? -1.0f : 1.0f;
    lo.z *= side;
    fn_vec3 h = sample_d_cos(fn_ggx_alpha(m->params.conductor.roughness), u1, u2);
    float c = fn_dot(lo, h);
    if (!(c > 0.0f)) {
        return false; /* a back-facing microfacet */
    }
    fn_vec3 li = fn_sub(fn_scale(h, 2.0f * c), lo);
    if (!(li.z > 0.0f)) {
        return false;
    }
    li.z *= side;
    return finish_sample(&fn_model_conductor, m, sh, wo, &f, li, s);
}

static bool sample_d_dielectric(const fn_material *m, const fn_shading *sh, fn_vec3 wo, float uc, float u1,
                                float u2, fn_bsdf_sample *s)
{
    fn_ggx_frame f = fn_ggx_frame_of(sh->n);
    fn_vec3 lo = fn_ggx_to_local(&f, wo);
    const fn_material_rough_dielectric *p = &m->params.rough_dielectric;
    fn_vec3 h = sample_d_cos(fn_ggx_alpha(p->roughness), u1, u2);
    float c = fn_dot(lo, h);
    if (!(c * lo.z > 0.0f)) {
        return false; /* a microfacet facing away from wo */
    }
    fn_vec3 li;
    if (uc < fn_ggx_fresnel_dielectric(p->microfacet_fresnel ? c : lo.z, p->ior)) {
        li = fn_sub(fn_scale(h, 2.0f * c), lo);
    } else {
        float etap = c > 0.0f ? p->ior : 1.0f / p->ior;
        fn_vec3 nn = c > 0.0f ? h : fn_neg(h);
        float ac = fabsf(c), sin2_t = (1.0f - ac * ac) / (etap * etap);
        if (sin2_t >= 1.0f) {
            return false;
        }
        li = fn_add(fn_scale(lo, -1.0f / etap), fn_scale(nn, ac / etap - sqrtf(1.0f - sin2_t)));
    }
    return finish_sample(&fn_model_rough_dielectric, m, sh, wo, &f, li, s);
}

typedef struct bug {
    const char *name;
    fn_bsdf_model table;
    bool weight_check; /* caught by the weight check rather than by chi-square */
} bug;

static void run_bug(const bug *bg, float roughness, double theta)
{
    bsdf_case c = make_case(&bg->table, roughness, theta, false);
    run_result r = run_case(&c, 3000u);
    print_run(bg->name, &c, theta, false, &r);
    if (bg->weight_check) {
        print_message("  weight check: %llu of %llu samples off by more than %.0e\n",
                      (unsigned long long)r.weight_bad, (unsigned long long)r.weight_checked, WEIGHT_TOLERANCE);
        assert_true(r.weight_bad > r.weight_checked / 10);
    } else {
        assert_true(r.chi2.p_value < chi2_alpha());
    }
}

static void test_injected_bugs_are_caught(void **state)
{
    (void)state;
    const fn_bsdf_model *cd = &fn_model_conductor, *dl = &fn_model_rough_dielectric;
    /* the real table with one function replaced */
    fn_bsdf_model pdf2_cd = *cd, pdf2_dl = *dl, sample_d_cd = *cd, sample_d_dl = *dl;
    fn_bsdf_model swapped_cd = *cd, swapped_dl = *dl, no_g_cd = *cd, no_g_dl = *dl;
    pdf2_cd.pdf = pdf_twice_conductor, pdf2_dl.pdf = pdf_twice_dielectric;
    sample_d_cd.sample = sample_d_conductor, sample_d_dl.sample = sample_d_dielectric;
    swapped_cd.pdf = pdf_swapped_conductor, swapped_dl.pdf = pdf_swapped_dielectric;
    no_g_cd.eval = eval_no_g_conductor, no_g_dl.eval = eval_no_g_dielectric;
    const bug bugs[] = {
        {.name = "conductor-pdf-x2", .table = pdf2_cd},
        {.name = "dielectric-pdf-x2", .table = pdf2_dl},
        {.name = "conductor-sample-D", .table = sample_d_cd},
        {.name = "dielectric-sample-D", .table = sample_d_dl},
        {.name = "conductor-pdf-swapped", .table = swapped_cd},
        {.name = "dielectric-pdf-swapped", .table = swapped_dl},
        {.name = "conductor-eval-no-G", .table = no_g_cd, .weight_check = true},
        {.name = "dielectric-eval-no-G", .table = no_g_dl, .weight_check = true},
    };
    /* at 60 degrees, where visible and plain normals differ (at normal incidence they coincide) */
    for (size_t i = 0; i < sizeof bugs / sizeof bugs[0]; ++i) {
        run_bug(&bugs[i], 0.9f, 60.0);
    }
    run_bug(&bugs[4], 0.4f, 30.0);
    run_bug(&bugs[5], 0.4f, 30.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_d_normalised),
        cmocka_unit_test(test_masking_bounds),
        cmocka_unit_test(test_fresnel),
        cmocka_unit_test(test_parameters),
        cmocka_unit_test(test_conductor_reciprocity),
        cmocka_unit_test(test_rough_dielectric_reciprocity),
        cmocka_unit_test(test_rough_dielectric_fresnel_split),
        cmocka_unit_test(test_conductor_statistics),
        cmocka_unit_test(test_rough_dielectric_statistics),
        cmocka_unit_test(test_injected_bugs_are_caught),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
