/* furnace compare: a render against a reference, by error metrics and the variance-aware z-test
 * (docs/compare.md). Exit 0 when they agree, 1 when not (or on an error), 2 on a usage error. */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <stdint.h>

#include "commands.h"
#include "hn_compare.h"
#include "fn_image.h"
#include "hn_flip.h"
#include "hn_reference.h"

void cmd_compare_usage(FILE *out)
{
    fprintf(out,
            "usage: furnace compare TEST.exr REF.exr [options]\n"
            "\n"
            "  --json FILE          write the metrics and the verdict as JSON\n"
            "  --diff FILE.png      false-colour difference: red where the test is brighter, blue darker\n"
            "  --diff-scale S       difference that shows at full brightness (default: the largest)\n"
            "  --zmap FILE.png      per-pixel z / threshold in grey, rejecting pixels red, NaN/inf green\n"
            "  --flip FILE.png      the HDR-FLIP error map in the magma colour map\n"
            "  --flip-ldr FILE.png  the LDR-FLIP error map of the 8-bit sRGB display images\n"
            "  --ppd P              FLIP's pixels per degree of visual angle (default 67.02: a 0.7 m wide\n"
            "                       3840-pixel monitor seen from 0.7 m)\n"
            "  --alpha A            family-wise significance of the z-test (default 0.01)\n"
            "  --min-accept F       fraction of pixel-channels that must accept (default 0.9975)\n"
            "  --rel-tol T          |test - ref| <= T |ref| always accepts (default 1e-5)\n"
            "  --abs-tol T          |test - ref| <= T always accepts (default 0)\n"
"  --downsample-ref K   box-average K x K blocks of the reference first (a reference at K times the\n"
            "                       test's size; a box-filtered pixel is the mean of the pixels it covers)\n"
            "  --ref-variance-scale S  use max(test variance, S x reference variance) as the test's variance, with\n"
            "                       S = reference samples per test pixel / test spp (robust to heavy tails)\n"
            "  --block N            side of the blocks of the block level (default 16, 0: none)\n"
            "  --test-dof N         degrees of freedom of the test's variance (default: from its header,\n"
            "                       replicas - 1 or spp - 1; 0: many, the normal)\n"
            "  --ref-dof N          the same for the reference (default: runs - 1, replicas - 1 or spp - 1)\n"
            "  --scene SCENE.json   the scene the reference is of: fail when REF's provenance.json (beside it)\n"
            "                       records another scene hash (a stale reference)\n"
            "  --allow-stale        do not fail when the two EXRs name different scene hashes\n"
            "  --quiet              print nothing but errors\n"
            "\n"
            "Both EXRs hold R, G, B and optionally variance.R/G/B (the variance of each pixel's mean).\n"
            "When both headers carry furnace:scene_sha256 and they differ, the reference is stale and\n"
            "the comparison fails. FLIP (HDR, and LDR of the display images) is reported beside the\n"
            "verdict; it does not change it. Exit code 0: the images agree; 1: they do not, or an error.\n");
}

typedef struct compare_options {
    const char *test, *ref, *json, *diff, *zmap, *scene, *flip, *flip_ldr;
    double diff_scale;
    hn_flip_settings flip_settings;
    uint32_t downsample;
    hn_compare_settings settings;
    bool allow_stale, quiet, test_dof_given, ref_dof_given;
} compare_options;

/* Returns -1 when parsing succeeded, else the exit code. */
static int parse_options(int argc, char **argv, compare_options *o)
{
    enum { OPT_JSON = 256, OPT_DIFF, OPT_DIFF_SCALE, OPT_ZMAP, OPT_ALPHA, OPT_MIN_ACCEPT, OPT_REL_TOL, OPT_ABS_TOL,
           OPT_STALE, OPT_QUIET, OPT_HELP, OPT_BLOCK, OPT_SCENE, OPT_DOWNSAMPLE, OPT_REFVAR, OPT_FLIP, OPT_FLIP_LDR,
           OPT_PPD, OPT_TEST_DOF, OPT_REF_DOF };
    static const struct option longopts[] = {
        {"json", required_argument, NULL, OPT_JSON},         {"diff", required_argument, NULL, OPT_DIFF},
        {"diff-scale", required_argument, NULL, OPT_DIFF_SCALE}, {"zmap", required_argument, NULL, OPT_ZMAP},
        {"alpha", required_argument, NULL, OPT_ALPHA},       {"min-accept", required_argument, NULL, OPT_MIN_ACCEPT},
        {"rel-tol", required_argument, NULL, OPT_REL_TOL},   {"abs-tol", required_argument, NULL, OPT_ABS_TOL},
        {"allow-stale", no_argument, NULL, OPT_STALE},       {"quiet", no_argument, NULL, OPT_QUIET},
        {"downsample-ref", required_argument, NULL, OPT_DOWNSAMPLE},
        {"ref-variance-scale", required_argument, NULL, OPT_REFVAR},
        {"block", required_argument, NULL, OPT_BLOCK},       {"scene", required_argument, NULL, OPT_SCENE},
        {"flip", required_argument, NULL, OPT_FLIP},         {"flip-ldr", required_argument, NULL, OPT_FLIP_LDR},
        {"ppd", required_argument, NULL, OPT_PPD},
        {"test-dof", required_argument, NULL, OPT_TEST_DOF}, {"ref-dof", required_argument, NULL, OPT_REF_DOF},
        {"help", no_argument, NULL, OPT_HELP},               {NULL, 0, NULL, 0}};
    *o = (compare_options){0};
    hn_compare_settings_default(&o->settings);
    hn_flip_settings_default(&o->flip_settings);
    optind = 1;
    opterr = 0;
    int c;
    static const char cmd[] = "compare";
    while ((c = getopt_long(argc, argv, "", longopts, NULL)) != -1) {
        bool ok = true;
        hn_compare_settings *cs = &o->settings;
        switch (c) {
        case OPT_BLOCK: ok = cli_uint_arg(cmd, argv, 0, 65536, &cs->block_size); break;
        case OPT_SCENE: o->scene = optarg; break;
        case OPT_DOWNSAMPLE: ok = cli_uint_arg(cmd, argv, 1, 64, &o->downsample); break;
        case OPT_JSON: o->json = optarg; break;
        case OPT_DIFF: o->diff = optarg; break;
        case OPT_ZMAP: o->zmap = optarg; break;
        case OPT_FLIP: o->flip = optarg; break;
        case OPT_FLIP_LDR: o->flip_ldr = optarg; break;
        case OPT_PPD: ok = cli_positive_arg(cmd, argv, 1000.0, &o->flip_settings.ppd); break;
        case OPT_DIFF_SCALE: ok = cli_real_arg(cmd, argv, 0.0, HUGE_VAL, &o->diff_scale); break;
        case OPT_ALPHA: ok = cli_real_arg(cmd, argv, 0.0, HUGE_VAL, &cs->alpha); break;
        case OPT_MIN_ACCEPT: ok = cli_real_arg(cmd, argv, 0.0, HUGE_VAL, &cs->min_accept); break;
        case OPT_REL_TOL: ok = cli_real_arg(cmd, argv, 0.0, HUGE_VAL, &cs->rel_tolerance); break;
        case OPT_REFVAR: ok = cli_real_arg(cmd, argv, 0.0, HUGE_VAL, &cs->ref_variance_scale); break;
        case OPT_ABS_TOL: ok = cli_real_arg(cmd, argv, 0.0, HUGE_VAL, &cs->abs_tolerance); break;
        case OPT_TEST_DOF: ok = o->test_dof_given = cli_real_arg(cmd, argv, 0.0, 1e12, &cs->test_dof); break;
        case OPT_REF_DOF: ok = o->ref_dof_given = cli_real_arg(cmd, argv, 0.0, 1e12, &cs->ref_dof); break;
        case OPT_STALE: o->allow_stale = true; break;
        case OPT_QUIET: o->quiet = true; break;
        case OPT_HELP: cmd_compare_usage(stdout); return EXIT_OK;
        default: return cli_unknown_option(cmd, argv, optind, cmd_compare_usage);
        }
        if (!ok) {
            return EXIT_USAGE;
        }
    }
    const hn_compare_settings *s = &o->settings;
    if (!(s->alpha > 0.0 && s->alpha < 1.0) || s->min_accept > 1.0) {
        fprintf(stderr, "furnace compare: --alpha must be in (0, 1) and --min-accept in [0, 1]\n");
        return EXIT_USAGE;
    }
    if (optind != argc - 2) {
        fprintf(stderr, "furnace compare: expected a test EXR and a reference EXR\n");
        cmd_compare_usage(stderr);
        return EXIT_USAGE;
    }
    o->test = argv[optind];
    o->ref = argv[optind + 1];
    return -1;
}

/* Both scene hashes, when both headers have one; *stale tells whether they differ. With --scene,
 * the reference's hash comes from provenance.json beside it and must match the scene file. */
static fn_status check_stale(fn_context *ctx, const compare_options *o, bool *stale, char **th, char **rh,
                             char current[65])
{
    *stale = false;
    current[0] = '\0';
    fn_status st = fn_image_read_attr(ctx, o->test, "furnace:scene_sha256", th);
    if (st == FN_OK && o->scene) {
        char prov[4096], recorded[65];
        const char *slash = strrchr(o->ref, '/');
        int dirlen = slash ? (int)(slash - o->ref) : 1;
        snprintf(prov, sizeof prov, "%.*s/provenance.json", dirlen, slash ? o->ref : ".");
        st = hn_reference_check(ctx, prov, o->scene, stale, recorded, current);
        if (st == FN_OK) {
            *rh = strdup(recorded);
            /* the test must be a render of the scene as it is now */
            *stale = *stale || (*th && strcmp(*th, current) != 0);
        }
        return st;
    }
    if (st == FN_OK) {
        st = fn_image_read_attr(ctx, o->ref, "furnace:scene_sha256", rh);
    }
    if (st == FN_OK && *th && *rh) {
        *stale = strcmp(*th, *rh) != 0;
    }
    return st;
}

/* HDR-FLIP and LDR-FLIP of the two images, and their error maps when asked for. */
static fn_status compare_flip(fn_context *ctx, const compare_options *o, const fn_image *test, const fn_image *ref,
                              hn_flip_summary *out)
{
    uint32_t w = fn_image_width(test), h = fn_image_height(test);
    size_t n = (size_t)w * h;
    float *maps = malloc(2 * n * sizeof *maps);
    if (!maps) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory for FLIP's error maps");
    }
    fn_status st = hn_flip_summarize(ctx, fn_image_mean_const(test), fn_image_mean_const(ref), w, h,
                                     &o->flip_settings, maps, maps + n, out);
    if (st == FN_OK && o->flip) {
        st = hn_flip_write_png(ctx, maps, w, h, o->flip);
    }
    if (st == FN_OK && o->flip_ldr) {
        st = hn_flip_write_png(ctx, maps + n, w, h, o->flip_ldr);
    }
    free(maps);
    return st;
}

/* What one comparison found, for the summary. */
typedef struct compare_outcome {
    hn_compare_result r;
    hn_flip_summary flip;
    bool flip_done, stale, pass;
    char *test_hash, *ref_hash;
    char current_hash[65];
} compare_outcome;

static void print_summary(const compare_options *o, const compare_outcome *out)
{
    const hn_compare_result *r = &out->r;
    printf("%s against %s: %ux%u, %" PRIu64 " pixel-channels\n", o->test, o->ref, r->width, r->height,
           r->pixel_channels);
    printf("MSE %.6g  RMSE %.6g  relMSE %.6g  SMAPE %.6g  PSNR %.2f dB  max abs error %.6g\n", r->mse, r->rmse,
           r->rel_mse, r->smape, r->psnr, r->max_abs_error);
    if (r->rel_mse_ref_noise > 0.0) {
        printf("relMSE the reference's own variance accounts for %.6g: the test's against the truth %.6g\n",
               r->rel_mse_ref_noise, r->rel_mse - r->rel_mse_ref_noise);
    }
    if (r->variance_used) {
        printf("z-test at family-wise alpha %.3g per level; pixels under Student's t with the variances' degrees "
               "of freedom (test %.0f, reference %.0f; 0: many, the normal)\n",
               o->settings.alpha, o->settings.test_dof, o->settings.ref_dof);
    } else {
        printf("no variance in either image: tolerance test only (abs %.3g, rel %.3g)\n", o->settings.abs_tolerance,
               o->settings.rel_tolerance);
    }
    for (int l = 0; l < r->nlevels; l++) {
        const hn_compare_level *lv = &r->levels[l];
        char what[64];
        if (l == 0) {
            snprintf(what, sizeof what, "pixels");
        } else if (l == r->nlevels - 1) {
            snprintf(what, sizeof what, "whole image");
        } else {
            snprintf(what, sizeof what, "%ux%u blocks", lv->block, lv->block);
        }
        printf("%-12s accepted %" PRIu64 " of %" PRIu64 " (%.4f %%, need %.2f %%), z threshold %.3f, max z %.3f%s\n",
               what, lv->accepted, lv->tests, 100.0 * lv->accepted_fraction, 100.0 * o->settings.min_accept,
               lv->z_threshold, lv->max_z, lv->pass ? "" : "  FAIL");
    }
    if (out->flip_done) {
        printf("FLIP at %.2f ppd: HDR %.6f (exposures %.4f to %.4f in %d steps), LDR %.6f (8-bit sRGB)\n",
               out->flip.ppd, out->flip.hdr_mean, out->flip.exposures.start, out->flip.exposures.stop,
               out->flip.exposures.count, out->flip.ldr_mean);
    } else {
        printf("FLIP: not computed: it needs finite values\n");
    }
    if (r->nonfinite_test || r->nonfinite_ref) {
        printf("non-finite pixel-channels: %" PRIu64 " in the test, %" PRIu64 " in the reference\n", r->nonfinite_test,
               r->nonfinite_ref);
    }
    if (out->stale) {
        printf("stale reference: the reference is of scene %s, the test of %s%s%s%s\n",
               out->ref_hash ? out->ref_hash : "?", out->test_hash ? out->test_hash : "?",
               o->scene ? ", the scene file is now " : "", o->scene ? out->current_hash : "",
               o->allow_stale ? " (allowed)" : "");
    }
    printf("%s\n", out->pass ? "PASS" : "FAIL");
}

/* The JSON summary and the difference and z-map images, as asked for. */
static fn_status write_outputs(fn_context *ctx, const compare_options *o, const fn_image *test, const fn_image *ref,
                               const compare_outcome *out)
{
    fn_status st = FN_OK;
    if (o->json) {
        fn_image_attr extra[] = {{"test", o->test}, {"reference", o->ref},
                                 {"test_scene_sha256", out->test_hash ? out->test_hash : ""},
                                 {"reference_scene_sha256", out->ref_hash ? out->ref_hash : ""},
                                 {"stale", out->stale ? "yes" : "no"}, {"verdict", out->pass ? "pass" : "fail"}};
        st = hn_compare_write_json(ctx, &o->settings, &out->r, extra, sizeof extra / sizeof extra[0], o->json);
        if (st == FN_OK) st = hn_flip_json_add(ctx, o->json, out->flip_done ? &out->flip : NULL);
    }
    if (st == FN_OK && o->diff) st = hn_compare_write_diff_png(ctx, test, ref, o->diff_scale, o->diff);
    if (st == FN_OK && o->zmap) st = hn_compare_write_zmap_png(ctx, test, ref, &o->settings, o->zmap);
    return st;
}

int cmd_compare(int argc, char **argv)
{
    compare_options o;
    int rc = parse_options(argc, argv, &o);
    if (rc >= 0) {
        return rc;
    }
    fn_context *ctx = fn_context_create();
    if (!ctx) {
        fprintf(stderr, "furnace compare: out of memory\n");
        return EXIT_RUNTIME;
    }
    fn_image *test = NULL, *ref = NULL;
    compare_outcome out = {0};
    fn_status st = fn_image_read_exr(ctx, o.test, &test);
    if (st == FN_OK) st = fn_image_read_exr(ctx, o.ref, &ref);
    if (st == FN_OK && !o.test_dof_given) st = hn_compare_variance_dof(ctx, o.test, &o.settings.test_dof);
    if (st == FN_OK && !o.ref_dof_given) st = hn_compare_variance_dof(ctx, o.ref, &o.settings.ref_dof);
    if (st == FN_OK && o.downsample > 1) {
        fn_image *full = ref;
        st = hn_image_downsample(ctx, full, o.downsample, &ref);
        fn_image_release(full);
    }
    if (st == FN_OK) st = check_stale(ctx, &o, &out.stale, &out.test_hash, &out.ref_hash, out.current_hash);
    if (st == FN_OK) st = hn_compare_images(ctx, test, ref, &o.settings, &out.r);
    out.pass = st == FN_OK && out.r.pass && (!out.stale || o.allow_stale);
    if (st == FN_OK && !out.r.nonfinite_test && !out.r.nonfinite_ref) {
        st = compare_flip(ctx, &o, test, ref, &out.flip);
        out.flip_done = st == FN_OK;
    }
    if (st == FN_OK) st = write_outputs(ctx, &o, test, ref, &out);
    if (st == FN_OK && !o.quiet) {
        print_summary(&o, &out);
    }
    if (st != FN_OK) {
        fprintf(stderr, "furnace compare: %s\n", fn_context_error(ctx));
    }
    free(out.test_hash);
    free(out.ref_hash);
    fn_image_release(test);
    fn_image_release(ref);
    fn_context_release(ctx);
    return out.pass ? EXIT_OK : EXIT_RUNTIME;
}
