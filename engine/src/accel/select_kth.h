/* Quickselect with Hoare's partition, for the BVH builders' median splits. A macro so that each
 * builder gets a copy specialised to its element type and key (no call per comparison).
 *
 * FN_DEFINE_SELECT_KTH(name, elem_type, ctx_type, key) defines
 *   static void name(ctx_type ctx, elem_type *v, uint32_t lo, uint32_t hi, uint32_t k, int axis)
 * which reorders v[lo..hi) so that v[k] has the k-th smallest key(ctx, &v[i], axis), every element
 * before it a key no larger and every one after it no smaller. */
#ifndef FN_SELECT_KTH_H
#define FN_SELECT_KTH_H

#include <stdint.h>

#define FN_DEFINE_SELECT_KTH(name, elem_type, ctx_type, key)                                       \
    static void name(ctx_type ctx, elem_type *v, uint32_t lo, uint32_t hi, uint32_t k, int axis)   \
    {                                                                                              \
        while (hi - lo > 1) {                                                                      \
            /* the lower middle: Hoare's scheme needs a pivot that is not the last element */      \
            float pivot = key(ctx, &v[lo + (hi - lo - 1) / 2], axis);                              \
            uint32_t i = lo, j = hi - 1;                                                           \
            for (;;) {                                                                             \
                while (key(ctx, &v[i], axis) < pivot) {                                            \
                    i++;                                                                           \
                }                                                                                  \
                while (key(ctx, &v[j], axis) > pivot) {                                            \
                    j--;                                                                           \
                }                                                                                  \
                if (i >= j) {                                                                      \
                    break;                                                                         \
                }                                                                                  \
                elem_type t = v[i];                                                                \
                v[i] = v[j];                                                                       \
                v[j] = t;                                                                          \
                i++;                                                                               \
                j--;                                                                               \
            }                                                                                      \
            /* v[lo..j] <= pivot <= v[j+1..hi) */                                                  \
            if (k <= j) {                                                                          \
                hi = j + 1;                                                                        \
            } else {                                                                               \
                lo = j + 1;                                                                        \
            }                                                                                      \
        }                                                                                          \
    }

#endif
