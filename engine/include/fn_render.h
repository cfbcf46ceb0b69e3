/* fn_render.h: the renderer. Tiles are spread over OpenMP threads; every sample draws from its own
 * random stream (fn_rng_for_sample), and each pixel's samples are summed in sample order, so the
 * image is bit-identical for any thread count. */
#ifndef FN_RENDER_H
#define FN_RENDER_H

#include <stdint.h>
#include "fn_accel.h"
#include "fn_context.h"
#include "fn_film.h"
#include "fn_integrator.h"
#include "fn_scene.h"

/* Called from one thread as tiles finish: fraction done, seconds elapsed, rays traced so far. */
typedef void (*fn_progress_fn)(void *user, double fraction, double seconds, uint64_t rays);

typedef struct fn_render_settings {
    const fn_camera *camera; /* NULL: the scene's; its size must equal the film's */
    uint32_t spp;
    uint64_t first_sample; /* sample indices [first_sample, first_sample + spp) are rendered */
    uint64_t seed;
    int threads; /* 0: OpenMP's default */
    fn_progress_fn progress;
    void *progress_user;
} fn_render_settings;

typedef struct fn_render_stats {
    double seconds;
    uint64_t rays;
    uint64_t samples;   /* samples added to the film */
    uint64_t nonfinite; /* samples that came out NaN or infinite and were left out */
    uint64_t nonfinite_pixels; /* pixels with at least one such sample */
    uint32_t nonfinite_x, nonfinite_y; /* the first of them in row-major order (when nonfinite > 0) */
} fn_render_stats;

/* Renders into the film, adding settings->spp samples to every pixel. */
fn_status fn_render(fn_context *ctx, const fn_scene *scene, const fn_accel *accel,
                    const fn_integrator *integ, const fn_render_settings *settings, fn_film *film,
                    fn_render_stats *stats);

#endif
