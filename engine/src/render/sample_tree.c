/* The sample tree: block decomposition of a range and the reduction of block films. */
#include "fn_sample_tree.h"

#include <inttypes.h>
#include <stdlib.h>

#include "render/sample_tree.h"

size_t fn_sample_blocks(uint64_t first, uint64_t count, fn_sample_block *out)
{
    size_t n = 0;
    uint64_t end = first + count; /* callers keep ranges inside 64 bits */
    while (first < end) {
        uint32_t level = 0;
        /* grow while the block stays aligned and inside the range */
        while (level < 63 && (first & ((UINT64_C(1) << (level + 1)) - 1)) == 0 &&
               end - first >= (UINT64_C(1) << (level + 1))) {
            level++;
        }
        out[n++] = (fn_sample_block){first, level};
        first += UINT64_C(1) << level;
    }
    return n;
}

typedef struct held_block {
    fn_sample_block block;
    fn_film *film;
} held_block;

struct fn_film_reducer {
    uint32_t width, height;
    uint64_t end;
    size_t depth;
    held_block stack[FN_SAMPLE_BLOCKS_MAX + 1];
};

fn_status fn_film_reducer_create(fn_context *ctx, uint32_t width, uint32_t height, uint64_t first,
                                 fn_film_reducer **out)
{
    *out = calloc(1, sizeof **out);
    if (!*out) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "film reducer: out of memory");
    }
    (*out)->width = width;
    (*out)->height = height;
    (*out)->end = first;
    return FN_OK;
}

void fn_film_reducer_release(fn_film_reducer *r)
{
    if (!r) {
        return;
    }
    for (size_t i = 0; i < r->depth; i++) {
        fn_film_release(r->stack[i].film);
    }
    free(r);
}

uint64_t fn_film_reducer_end(const fn_film_reducer *r) { return r->end; }

fn_status fn_film_reducer_push(fn_context *ctx, fn_film_reducer *r, fn_sample_block block, fn_film *film)
{
    if (block.level > 62 || (block.first & ((UINT64_C(1) << block.level) - 1)) != 0) {
        fn_film_release(film);
        return fn_fail(ctx, FN_ERROR_INPUT, "film reducer: block at %" PRIu64 " of level %u is not aligned",
                       block.first, block.level);
    }
    if (block.first != r->end) {
        fn_film_release(film);
        return fn_fail(ctx, FN_ERROR_INPUT,
                       "film reducer: block starts at sample %" PRIu64 " but the previous one ended at %" PRIu64,
                       block.first, r->end);
    }
    if (fn_film_width(film) != r->width || fn_film_height(film) != r->height) {
        fn_status st = fn_fail(ctx, FN_ERROR_INPUT, "film reducer: a %ux%u film for a %ux%u image",
                               fn_film_width(film), fn_film_height(film), r->width, r->height);
        fn_film_release(film);
        return st;
    }
    if (r->depth == FN_SAMPLE_BLOCKS_MAX + 1) {
        fn_film_release(film); /* cannot happen for blocks of a 64-bit range; kept as a guard */
        return fn_fail(ctx, FN_ERROR_INTERNAL, "film reducer: too many blocks");
    }
    r->end = block.first + (UINT64_C(1) << block.level);
    /* Carry like a binary counter: the new block merges into its left sibling, and so on up. */
    while (r->depth > 0 && fn_tree_siblings(r->stack[r->depth - 1].block.first,
                                            r->stack[r->depth - 1].block.level, block.level)) {
        held_block *left = &r->stack[r->depth - 1];
        fn_status st = fn_film_add_film(ctx, left->film, film); /* left + right */
        fn_film_release(film);
        if (st != FN_OK) {
            return st;
        }
        film = left->film;
        block = (fn_sample_block){left->block.first, left->block.level + 1};
        r->depth--;
    }
    r->stack[r->depth++] = (held_block){block, film};
    return FN_OK;
}

fn_status fn_film_reducer_finish(fn_context *ctx, fn_film_reducer *r, fn_film *into)
{
    if (r->depth == 0) {
        return FN_OK;
    }
    /* right to left: acc = b[k-1]; acc = b[i] + acc, as render.c folds each pixel's stack */
    fn_film *acc = r->stack[r->depth - 1].film;
    for (size_t i = r->depth - 1; i-- > 0;) {
        fn_film *left = r->stack[i].film;
        fn_status st = fn_film_add_film(ctx, left, acc);
        if (st != FN_OK) {
            return st;
        }
        fn_film_release(acc);
        r->stack[i + 1].film = NULL;
        r->depth = i + 1;
        acc = left;
    }
    fn_status st = fn_film_add_film(ctx, into, acc);
    fn_film_release(acc);
    r->depth = 0;
    return st;
}
