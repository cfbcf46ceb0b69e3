/* furnace render: scene file to EXR (mean and variance of the mean) and optional PNG. */
#define _GNU_SOURCE
#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "commands.h"
#include "fn_accel.h"
#include "fn_film.h"
#include "fn_integrator.h"
#include "fn_limits.h"
#include "fn_render.h"
#include "fn_scene.h"

void cmd_render_usage(FILE *out)
{
    fprintf(out,
            "usage: furnace render SCENE.json [options]\n"
            "\n"
            "  -o, --output OUT.exr   float EXR with R, G, B and variance.R/G/B (default: SCENE's name .exr)\n"
            "      --png OUT.png      also write an sRGB PNG for viewing\n"
            "      --spp N            samples per pixel\n"
            "      --size WxH         image size in pixels\n"
            "      --accel NAME       accelerator: brute, bvh (the fastest of ours), bvh-median, bvh-sah,\n"
            "                         bvh-wide, kdtree, grid, embree\n"
            "      --integrator NAME  integrator: path\n"
            "      --seed N           random seed\n"
            "      --threads N        threads (default: all)\n"
            "      --max-depth N      bounces after the camera ray\n"
            "      --quiet            no progress or summary\n"
            "      --memory-limit MIB refuse a render whose memory estimate exceeds this (default: physical\n"
            "                         memory)\n"
            "      --inject-fault F   testing only: render with a deliberate error (no-light-cosine,\n"
            "                         no-surface-cosine, no-rr-division, nan-sample) to show that tests catch it\n"
            "\n"
            "Flags override the scene file's settings.\n");
}

typedef struct render_options {
    const char *scene;
    const char *output;
    const char *png;
    const char *accel;
    const char *integrator;
    int64_t spp, seed, threads, max_depth; /* -1: from the scene */
    int64_t width, height;
    int64_t memory_limit_mib; /* 0: physical memory */
    fn_fault fault;
    bool quiet;
} render_options;

/* Parses a decimal integer; false when the text is not one. */
static bool parse_int(const char *text, int64_t *out)
{
    char *end;
    errno = 0;
    long long v = strtoll(text, &end, 10);
    if (errno != 0 || end == text || *end != '\0') {
        return false;
    }
    *out = v;
    return true;
}

static bool parse_size(const char *text, int64_t *w, int64_t *h)
{
    char buf[64];
    const char *x = strchr(text, 'x');
    if (!x || (size_t)(x - text) >= sizeof buf) {
        return false;
    }
    memcpy(buf, text, (size_t)(x - text));
    buf[x - text] = '\0';
    return parse_int(buf, w) && parse_int(x + 1, h);
}

/* Returns -1 when parsing succeeded, else the exit code. */
static int parse_options(int argc, char **argv, render_options *o)
{
    enum { OPT_PNG = 256, OPT_SPP, OPT_SIZE, OPT_ACCEL, OPT_INTEGRATOR, OPT_SEED, OPT_THREADS, OPT_DEPTH,
           OPT_QUIET, OPT_FAULT, OPT_MEMORY, OPT_HELP };
    static const struct option longopts[] = {
        {"output", required_argument, NULL, 'o'},     {"png", required_argument, NULL, OPT_PNG},
        {"spp", required_argument, NULL, OPT_SPP},     {"size", required_argument, NULL, OPT_SIZE},
        {"accel", required_argument, NULL, OPT_ACCEL}, {"integrator", required_argument, NULL, OPT_INTEGRATOR},
        {"seed", required_argument, NULL, OPT_SEED},   {"threads", required_argument, NULL, OPT_THREADS},
        {"max-depth", required_argument, NULL, OPT_DEPTH}, {"quiet", no_argument, NULL, OPT_QUIET},
        {"inject-fault", required_argument, NULL, OPT_FAULT}, {"help", no_argument, NULL, OPT_HELP},
        {"memory-limit", required_argument, NULL, OPT_MEMORY},
        {NULL, 0, NULL, 0}};
    *o = (render_options){.spp = -1, .seed = -1, .threads = -1, .max_depth = -1, .width = -1, .height = -1};
    optind = 1;
    opterr = 0;
    int c;
    while ((c = getopt_long(argc, argv, "o:", longopts, NULL)) != -1) {
        bool ok = true;
        switch (c) {
        case 'o': o->output = optarg; break;
        case OPT_PNG: o->png = optarg; break;
        case OPT_SPP: ok = parse_int(optarg, &o->spp); break;
        case OPT_SIZE: ok = parse_size(optarg, &o->width, &o->height); break;
        case OPT_ACCEL: o->accel = optarg; break;
        case OPT_INTEGRATOR: o->integrator = optarg; break;
        case OPT_SEED: ok = parse_int(optarg, &o->seed) && o->seed >= 0; break;
        case OPT_THREADS: ok = parse_int(optarg, &o->threads); break;
        case OPT_DEPTH: ok = parse_int(optarg, &o->max_depth) && o->max_depth >= 0; break;
        case OPT_QUIET: o->quiet = true; break;
        case OPT_MEMORY:
            ok = parse_int(optarg, &o->memory_limit_mib) && o->memory_limit_mib > 0 &&
                 o->memory_limit_mib < (INT64_C(1) << 40);
            break;
        case OPT_FAULT:
            o->fault = fn_fault_from_name(optarg);
            ok = o->fault != FN_FAULT_COUNT;
            break;
        case OPT_HELP: cmd_render_usage(stdout); return EXIT_OK;
        default:
            fprintf(stderr, "furnace render: unknown option or missing value: %s\n", argv[optind - 1]);
            cmd_render_usage(stderr);
            return EXIT_USAGE;
        }
        if (!ok) {
            fprintf(stderr, "furnace render: invalid value '%s' for %s\n", optarg, argv[optind - 1]);
            return EXIT_USAGE;
        }
    }
    if (optind != argc - 1) {
        fprintf(stderr, "furnace render: expected exactly one scene file\n");
        cmd_render_usage(stderr);
        return EXIT_USAGE;
    }
    o->scene = argv[optind];
    /* Values that parse but cannot be rendered are input errors, not usage errors. */
    if (o->spp == 0 || o->spp < -1 || o->spp > UINT32_MAX) {
        fprintf(stderr, "furnace render: --spp %" PRId64 ": must be a positive number of samples\n", o->spp);
        return EXIT_RUNTIME;
    }
    if (o->width != -1 && (o->width <= 0 || o->height <= 0 || o->width > 65536 || o->height > 65536)) {
        fprintf(stderr, "furnace render: --size %" PRId64 "x%" PRId64 ": width and height must be in [1, 65536]\n",
                o->width, o->height);
        return EXIT_RUNTIME;
    }
    if (o->threads == 0 || o->threads < -1 || o->threads > 4096) {
        fprintf(stderr, "furnace render: --threads %" PRId64 ": must be in [1, 4096]\n", o->threads);
        return EXIT_RUNTIME;
    }
    return -1;
}

static void default_output(const char *scene, char *buf, size_t cap)
{
    const char *base = strrchr(scene, '/');
    base = base ? base + 1 : scene;
    const char *dot = strrchr(base, '.');
    int len = dot ? (int)(dot - base) : (int)strlen(base);
    snprintf(buf, cap, "%.*s.exr", len, base);
}

static void show_progress(void *user, double fraction, double seconds, uint64_t rays)
{
    (void)user;
    double eta = fraction > 0.0 ? seconds * (1.0 - fraction) / fraction : 0.0;
    fprintf(stderr, "\r%5.1f %%  elapsed %6.1f s  ETA %6.1f s  %7.2f Mrays/s ", 100.0 * fraction, seconds, eta,
            seconds > 0.0 ? (double)rays / seconds * 1e-6 : 0.0);
    fflush(stderr);
}

int cmd_render(int argc, char **argv)
{
    render_options o;
    int code = parse_options(argc, argv, &o);
    if (code >= 0) {
        return code;
    }
    fn_context *ctx = fn_context_create();
    if (!ctx) {
        fprintf(stderr, "furnace render: out of memory\n");
        return EXIT_RUNTIME;
    }
    fn_scene *scene = NULL;
    fn_accel *accel = NULL;
    fn_integrator *integ = NULL;
    fn_film *film = NULL;
    fn_status st = fn_scene_load(ctx, o.scene, &scene);
    fn_camera cam;
    fn_scene_settings settings;
    if (st == FN_OK) {
        settings = *fn_scene_settings_get(scene);
        cam = *fn_scene_camera(scene);
        if (o.spp > 0) settings.spp = (uint32_t)o.spp;
        if (o.seed >= 0) settings.seed = (uint64_t)o.seed;
        if (o.max_depth >= 0) settings.max_depth = (uint32_t)o.max_depth;
        if (o.width > 0) {
            st = fn_camera_init(ctx, &cam, cam.eye, cam.target, cam.up, cam.vfov_degrees, (uint32_t)o.width,
                                (uint32_t)o.height);
        }
    }
    const char *accel_name = o.accel ? o.accel : (st == FN_OK ? settings.accelerator : "");
    const char *integ_name = o.integrator ? o.integrator : (st == FN_OK ? settings.integrator : "");
    if (st == FN_OK) {
        /* before the film and the accelerator allocate anything */
        st = fn_check_render_memory(ctx, cam.width, cam.height, fn_prims_count(fn_scene_prims(scene)),
                                    (uint64_t)o.memory_limit_mib << 20);
    }
    if (st == FN_OK) st = fn_accel_create(ctx, accel_name, &accel);
    if (st == FN_OK) st = fn_integrator_create(ctx, integ_name, &integ);
    if (st == FN_OK) st = fn_film_create(ctx, cam.width, cam.height, &film);
    double build_seconds = 0.0;
    if (st == FN_OK) {
        fn_integrator_set_max_depth(integ, settings.max_depth);
        fn_integrator_set_fault(integ, o.fault);
        st = fn_accel_build(accel, fn_scene_prims(scene));
        fn_accel_stats as;
        fn_accel_get_stats(accel, &as);
        build_seconds = as.build_seconds;
    }
    fn_render_stats rs = {0};
    if (st == FN_OK) {
        bool progress = !o.quiet && isatty(STDERR_FILENO);
        fn_render_settings r = {&cam, settings.spp, 0, settings.seed, o.threads > 0 ? (int)o.threads : 0,
                                progress ? show_progress : NULL, NULL};
        st = fn_render(ctx, scene, accel, integ, &r, film, &rs);
        if (progress) {
            fputc('\n', stderr);
        }
    }
    char output[4096];
    if (o.output) {
        snprintf(output, sizeof output, "%s", o.output);
    } else {
        default_output(o.scene, output, sizeof output);
    }
    if (st == FN_OK) {
        char spp[32], seed[32], secs[32], depth[32], nonfinite[32];
        snprintf(spp, sizeof spp, "%u", settings.spp);
        snprintf(seed, sizeof seed, "%" PRIu64, settings.seed);
        snprintf(secs, sizeof secs, "%.6f", rs.seconds);
        snprintf(depth, sizeof depth, "%u", settings.max_depth);
        snprintf(nonfinite, sizeof nonfinite, "%" PRIu64, rs.nonfinite);
        fn_image_attr attrs[] = {
            {"furnace:version", fn_version()},   {"furnace:scene", o.scene},
            {"furnace:scene_sha256", fn_scene_hash(scene)}, {"furnace:spp", spp},
            {"furnace:seed", seed},              {"furnace:integrator", fn_integrator_name(integ)},
            {"furnace:accelerator", fn_accel_name(accel)}, {"furnace:max_depth", depth},
            {"furnace:render_seconds", secs},    {"furnace:fault", fn_fault_name(o.fault)},
            {"furnace:nonfinite_samples", nonfinite},
        };
        st = fn_film_write_exr(ctx, film, output, attrs, sizeof attrs / sizeof attrs[0]);
    }
    if (st == FN_OK && o.png) {
        st = fn_film_write_png(ctx, film, o.png);
    }
    if (st == FN_OK && !o.quiet) {
        double mean[3];
        fn_film_image_mean(film, mean);
        printf("%s: %ux%u, %u spp, %s, %s: build %.3f s, render %.3f s, %.0f samples/s, %.2f Mrays/s\n", o.scene,
               cam.width, cam.height, settings.spp, fn_accel_name(accel), fn_integrator_name(integ), build_seconds,
               rs.seconds, rs.seconds > 0.0 ? (double)rs.samples / rs.seconds : 0.0,
               rs.seconds > 0.0 ? (double)rs.rays / rs.seconds * 1e-6 : 0.0);
        printf("image mean (linear RGB): %.6f %.6f %.6f\n", mean[0], mean[1], mean[2]);
        printf("wrote %s%s%s\n", output, o.png ? " and " : "", o.png ? o.png : "");
    }
    if (st == FN_OK && rs.nonfinite > 0) {
        /* Shown even with --quiet: the image is not what was asked for. */
        fprintf(stderr,
                "furnace render: warning: %" PRIu64 " non-finite (NaN or infinite) samples in %" PRIu64
                " pixels were left out, the first at pixel (%u, %u)\n",
                rs.nonfinite, rs.nonfinite_pixels, rs.nonfinite_x, rs.nonfinite_y);
    }
    if (st != FN_OK) {
        fprintf(stderr, "furnace render: %s\n", fn_context_error(ctx));
    }
    fn_film_release(film);
    fn_integrator_release(integ);
    fn_accel_release(accel);
    fn_scene_release(scene);
    fn_context_release(ctx);
    return st == FN_OK ? EXIT_OK : EXIT_RUNTIME;
}
