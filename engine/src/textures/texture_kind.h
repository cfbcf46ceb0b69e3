/* The table of functions each texture kind provides (one kind per file in this folder). */
#ifndef FN_TEXTURE_KIND_H
#define FN_TEXTURE_KIND_H

#include "fn_texture.h"

struct fn_texture {
    const struct fn_texture_kind_ops *ops;
    fn_rgb colors[2];
    float scale;
    /* image */
    int width, height;
    float *texels; /* linear RGB, row 0 at the bottom (v = 0) */
    fn_rgb max;
};

typedef struct fn_texture_kind_ops {
    const char *name;
    fn_status (*init)(fn_context *ctx, fn_texture *tex, const fn_texture_desc *desc);
    fn_rgb (*eval)(const fn_texture *tex, const fn_texture_point *at);
} fn_texture_kind_ops;

extern const fn_texture_kind_ops fn_texture_checker_ops;
extern const fn_texture_kind_ops fn_texture_image_ops;

#endif
