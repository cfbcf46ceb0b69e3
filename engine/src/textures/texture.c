/* Textures: creation by kind, lookup and release. */
#include <stdlib.h>

#include "texture_kind.h"

fn_status fn_texture_create(fn_context *ctx, const fn_texture_desc *desc, fn_texture **out)
{
    *out = NULL;
    const fn_texture_kind_ops *ops = desc->kind == FN_TEXTURE_CHECKER ? &fn_texture_checker_ops
                                     : desc->kind == FN_TEXTURE_IMAGE ? &fn_texture_image_ops
                                                                      : NULL;
    if (!ops) {
        return fn_fail(ctx, FN_ERROR_INPUT, "unknown texture kind %d", (int)desc->kind);
    }
    fn_texture *tex = calloc(1, sizeof *tex);
    if (!tex) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory creating a texture");
    }
    tex->ops = ops;
    fn_status st = ops->init(ctx, tex, desc);
    if (st != FN_OK) {
        fn_texture_release(tex);
        return st;
    }
    *out = tex;
    return FN_OK;
}

void fn_texture_release(fn_texture *tex)
{
    if (tex) {
        free(tex->texels);
        free(tex);
    }
}

fn_rgb fn_texture_eval(const fn_texture *tex, const fn_texture_point *at) { return tex->ops->eval(tex, at); }

fn_rgb fn_texture_max(const fn_texture *tex) { return tex->max; }
