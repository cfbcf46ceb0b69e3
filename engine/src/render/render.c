/* The renderer: 16 x 16 tiles over OpenMP threads, per-sample random streams, per-pixel sums in
 * sample order. */
#include <math.h>
#include <omp.h>
#include <time.h>

#include "fn_render.h"

#define TILE 16

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static bool rgb_is_finite(fn_rgb c) { return isfinite(c.r) && isfinite(c.g) && isfinite(c.b); }

fn_status fn_render(fn_context *ctx, const fn_scene *scene, const fn_accel *accel, const fn_integrator *integ,
                    const fn_render_settings *settings, fn_film *film, fn_render_stats *stats)
{
    const fn_camera *cam = settings->camera ? settings->camera : fn_scene_camera(scene);
    uint32_t width = fn_film_width(film), height = fn_film_height(film);
    if (cam->width != width || cam->height != height) {
        return fn_fail(ctx, FN_ERROR_INPUT, "camera is %ux%u but the film is %ux%u", cam->width, cam->height,
                       width, height);
    }
    if (settings->spp == 0) {
        return fn_fail(ctx, FN_ERROR_INPUT, "spp must be positive");
    }
    if (settings->threads < 0) {
        return fn_fail(ctx, FN_ERROR_INPUT, "threads must be positive (or 0 for all)");
    }
    uint32_t tiles_x = (width + TILE - 1) / TILE, tiles_y = (height + TILE - 1) / TILE;
    int64_t ntiles = (int64_t)tiles_x * tiles_y;
    int threads = settings->threads > 0 ? settings->threads : omp_get_max_threads();
    uint64_t rays = 0, samples = 0, nonfinite = 0, nonfinite_pixels = 0, first_nonfinite = UINT64_MAX;
    int64_t tiles_done = 0;
    double start = now_seconds(), last_report = start;

#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) reduction(+ : samples, nonfinite, nonfinite_pixels) \
    reduction(min : first_nonfinite)
    for (int64_t tile = 0; tile < ntiles; ++tile) {
        uint32_t x0 = (uint32_t)(tile % tiles_x) * TILE, y0 = (uint32_t)(tile / tiles_x) * TILE;
        uint32_t x1 = x0 + TILE < width ? x0 + TILE : width, y1 = y0 + TILE < height ? y0 + TILE : height;
        fn_path_counters counters = {0};
        for (uint32_t y = y0; y < y1; ++y) {
            for (uint32_t x = x0; x < x1; ++x) {
                uint64_t pixel = (uint64_t)y * width + x, pixel_nonfinite = 0;
                for (uint64_t s = settings->first_sample; s < settings->first_sample + settings->spp; ++s) {
                    fn_rng rng = fn_rng_for_sample(settings->seed, pixel, s);
                    float jx = fn_rng_float(&rng), jy = fn_rng_float(&rng);
                    fn_ray ray = fn_camera_ray(cam, (float)x + jx, (float)y + jy);
                    fn_rgb value = fn_integrator_radiance(integ, scene, accel, &ray, &rng, &counters);
                    /* Never clamp; but a NaN or infinity would poison the pixel, so it is counted
                     * and left out. */
                    if (rgb_is_finite(value)) {
                        fn_film_add_sample(film, x, y, value);
                        samples++;
                    } else {
                        pixel_nonfinite++;
                    }
                }
                if (pixel_nonfinite > 0) {
                    nonfinite += pixel_nonfinite;
                    nonfinite_pixels++;
                    first_nonfinite = pixel < first_nonfinite ? pixel : first_nonfinite;
                }
            }
        }
        int64_t done;
#pragma omp atomic
        rays += counters.rays;
#pragma omp atomic capture
        done = ++tiles_done;
        if (settings->progress && omp_get_thread_num() == 0) {
            double t = now_seconds();
            if (t - last_report >= 0.25 || done == ntiles) {
                uint64_t rays_now;
#pragma omp atomic read
                rays_now = rays;
                last_report = t;
                settings->progress(settings->progress_user, (double)done / (double)ntiles, t - start, rays_now);
            }
        }
    }
    if (stats) {
        stats->seconds = now_seconds() - start;
        stats->rays = rays;
        stats->samples = samples;
        stats->nonfinite = nonfinite;
        stats->nonfinite_pixels = nonfinite_pixels;
        stats->nonfinite_x = nonfinite ? (uint32_t)(first_nonfinite % width) : 0;
        stats->nonfinite_y = nonfinite ? (uint32_t)(first_nonfinite / width) : 0;
    }
    return FN_OK;
}
