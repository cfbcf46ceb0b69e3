/* The sample tree (fn_sample_tree.h): the block decomposition of a range, and the reduction of
 * block films into exactly the documented pairwise sum. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <string.h>

#include "fn_sample_tree.h"
#include "fn_rng.h"

/* Blocks cover the range in order, each aligned, and none could be merged with its neighbour
 * (maximal): checked for every range in [0, 70) and for ranges at the top of 64 bits. */
static void check_blocks(uint64_t first, uint64_t count)
{
    fn_sample_block b[FN_SAMPLE_BLOCKS_MAX];
    size_t n = fn_sample_blocks(first, count, b);
    uint64_t at = first;
    for (size_t i = 0; i < n; ++i) {
        assert_int_equal(b[i].first, at);
        assert_int_equal(b[i].first & ((UINT64_C(1) << b[i].level) - 1), 0);
        at += UINT64_C(1) << b[i].level;
        /* maximal: the parent block is not inside the range */
        uint64_t parent = b[i].first & ~((UINT64_C(1) << (b[i].level + 1)) - 1);
        if (b[i].level < 63) {
            assert_true(parent < first || first + count - parent < (UINT64_C(2) << b[i].level));
        }
    }
    assert_int_equal(at, first + count);
    assert_true(n <= 2 * 64);
}

static void test_blocks(void **state)
{
    (void)state;
    for (uint64_t a = 0; a < 70; ++a) {
        for (uint64_t c = 0; a + c < 70; ++c) {
            check_blocks(a, c);
        }
    }
    check_blocks(1, UINT64_MAX - 2);
    check_blocks(UINT64_C(1) << 40, (UINT64_C(1) << 40) + 12345);
    fn_sample_block b[FN_SAMPLE_BLOCKS_MAX];
    assert_int_equal(fn_sample_blocks(0, 256, b), 1); /* a power of two is one block */
    assert_int_equal(b[0].level, 8);
    assert_int_equal(fn_sample_blocks(0, 7, b), 3); /* [0,4) [4,6) [6,7) */
}

/* One leaf per sample into a 1x1 film per block, reduced: the pixel must be the documented sum
 * for [0, 7), ((x0 + x1) + (x2 + x3)) + ((x4 + x5) + x6), not the sequential sum (with these
 * values they differ, so the test sees the association). */
static void test_reduction_is_the_tree_sum(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    double x[7];
    fn_rng rng = fn_rng_seeded(7, 0);
    for (int i = 0; i < 7; ++i) {
        x[i] = fn_rng_double(&rng) * (i % 2 ? 1e-3 : 1e3);
    }
    double tree = ((x[0] + x[1]) + (x[2] + x[3])) + ((x[4] + x[5]) + x[6]);
    double seq = x[0];
    for (int i = 1; i < 7; ++i) {
        seq += x[i];
    }
    assert_true(tree != seq);
    fn_film_reducer *r;
    assert_int_equal(fn_film_reducer_create(ctx, 1, 1, 0, &r), FN_OK);
    for (uint64_t i = 0; i < 7; ++i) {
        fn_film *leaf;
        assert_int_equal(fn_film_create(ctx, 1, 1, &leaf), FN_OK);
        double s[3] = {x[i], 0.0, 0.0}, q[3] = {x[i] * x[i], 0.0, 0.0};
        fn_film_add_pixel(leaf, 0, 0, s, q, 1);
        assert_int_equal(fn_film_reducer_push(ctx, r, (fn_sample_block){i, 0}, leaf), FN_OK);
    }
    assert_int_equal(fn_film_reducer_end(r), 7);
    fn_film *out;
    assert_int_equal(fn_film_create(ctx, 1, 1, &out), FN_OK);
    assert_int_equal(fn_film_reducer_finish(ctx, r, out), FN_OK);
    assert_memory_equal(&fn_film_sums(out, 0, 0)[0], &tree, sizeof tree);
    assert_int_equal(fn_film_count(out, 0, 0), 7);
    fn_film_release(out);
    fn_film_reducer_release(r);
    fn_context_release(ctx);
}

static void test_reducer_refuses_bad_blocks(void **state)
{
    (void)state;
    fn_context *ctx = fn_context_create();
    fn_film_reducer *r;
    fn_film *f;
    assert_int_equal(fn_film_reducer_create(ctx, 2, 2, 0, &r), FN_OK);
    assert_int_equal(fn_film_create(ctx, 2, 2, &f), FN_OK);
    assert_int_equal(fn_film_reducer_push(ctx, r, (fn_sample_block){4, 2}, f), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "block starts at sample 4 but the previous one ended at 0"));
    assert_int_equal(fn_film_create(ctx, 2, 2, &f), FN_OK);
    assert_int_equal(fn_film_reducer_push(ctx, r, (fn_sample_block){2, 2}, f), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "not aligned"));
    assert_int_equal(fn_film_create(ctx, 3, 2, &f), FN_OK);
    assert_int_equal(fn_film_reducer_push(ctx, r, (fn_sample_block){0, 1}, f), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "a 3x2 film for a 2x2 image"));
    /* films held at release are freed (ASan's leak check sees it) */
    assert_int_equal(fn_film_create(ctx, 2, 2, &f), FN_OK);
    assert_int_equal(fn_film_reducer_push(ctx, r, (fn_sample_block){0, 0}, f), FN_OK);
    fn_film_reducer_release(r);
    fn_film_reducer_release(NULL);
    fn_context_release(ctx);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_blocks),
        cmocka_unit_test(test_reduction_is_the_tree_sum),
        cmocka_unit_test(test_reducer_refuses_bad_blocks),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
