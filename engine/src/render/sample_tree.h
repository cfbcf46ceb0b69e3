/* The one rule of the sample tree, shared by the per-pixel sums in render.c and the per-film
 * reduction in sample_tree.c, so that both perform the same additions. */
#ifndef FN_RENDER_SAMPLE_TREE_H
#define FN_RENDER_SAMPLE_TREE_H

#include <stdbool.h>
#include <stdint.h>

/* Two adjacent blocks of one level are siblings (children of one node) when the left one is a left
 * child: its index at that level is even. */
static inline bool fn_tree_siblings(uint64_t left_first, uint32_t left_level, uint32_t right_level)
{
    return left_level == right_level && left_level < 63 && ((left_first >> left_level) & 1u) == 0;
}

/* A leaf's value: +0.0 for -0.0 (and unchanged otherwise), so no accumulator ever holds -0.0 and
 * adding a block to a new film (all +0.0) stores it bit for bit. */
static inline double fn_tree_leaf(float v) { return (double)v + 0.0; }

#endif
