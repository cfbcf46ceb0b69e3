/* PLY files are checked against their own header before Assimp reads them (ply_check.h): well-formed
 * ASCII and binary files of either byte order pass, and each kind of disagreement is refused with a
 * message naming it. Each refused file below is one Assimp hangs on, crashes on or reads wrongly. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdbool.h>
#include <stdio.h>
#include <string.h>

#include "scene/ply_check.h"

static const char ascii_head[] = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                 "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                 "end_header\n";

/* Writes bytes to a file in the test folder and checks it; returns the status and the message. */
static fn_status check_bytes(const char *name, const void *bytes, size_t n, char *message, size_t len)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", FN_TEST_TMP_DIR, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(bytes, 1, n, f), n);
    fclose(f);
    f = fopen(path, "rb");
    assert_non_null(f);
    fn_context *ctx = fn_context_create();
    fn_status st = fn_ply_check(ctx, path, "shapes[0].file", f);
    fclose(f);
    snprintf(message, len, "%s", st == FN_OK ? "" : fn_context_error(ctx));
    fn_context_release(ctx);
    return st;
}

static fn_status check_ascii(const char *body, char *message, size_t len)
{
    char text[4096];
    snprintf(text, sizeof text, "%s%s", ascii_head, body);
    return check_bytes("check.ply", text, strlen(text), message, len);
}

static void test_ascii(void **state)
{
    (void)state;
    char m[1024];
    assert_int_equal(check_ascii("0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", m, sizeof m), FN_OK);
    assert_int_equal(check_ascii("0 0 0 1 0 0 0 1 0 3 0 1 2", m, sizeof m), FN_OK); /* lines do not matter */
    assert_int_equal(check_ascii("0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", m, sizeof m), FN_ERROR_INPUT);
    assert_non_null(strstr(m, "shapes[0].file: mesh '"));
    assert_non_null(strstr(m, "PLY face 0 names vertex 3 of 3"));
    assert_int_equal(check_ascii("0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", m, sizeof m), FN_ERROR_INPUT);
    assert_non_null(strstr(m, "PLY face 0 names vertex -1 of 3"));
    assert_int_equal(check_ascii("0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n", m, sizeof m), FN_ERROR_INPUT);
    assert_non_null(strstr(m, "PLY vertex 1: property 'y' is missing or not a number"));
    assert_int_equal(check_ascii("0 0 0\n1 0 0\n0 1 0\n200 0 1 2 0 1 2 0 1 2 0 1 2\n", m, sizeof m), FN_ERROR_INPUT);
    assert_non_null(strstr(m, "PLY face 0: property 'vertex_indices' has no valid list count"));
    assert_int_equal(check_ascii("0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n", m, sizeof m), FN_ERROR_INPUT);
    assert_non_null(strstr(m, "has no valid list count"));
    assert_int_equal(check_ascii("0 0 0\n1 0 0\n0 1 0\n3 0 1\n", m, sizeof m), FN_ERROR_INPUT);
    assert_non_null(strstr(m, "PLY face 0: property 'vertex_indices' is missing or not a number"));
}

static void test_header(void **state)
{
    (void)state;
    char m[1024];
    const char two_formats[] = "ply\nformat binary_little_endian 1.0\nformat ascii 1.0\nelement vertex 0\nend_header\n";
    assert_int_equal(check_bytes("two.ply", two_formats, strlen(two_formats), m, sizeof m), FN_ERROR_INPUT);
    assert_non_null(strstr(m, "PLY header line 3 is not a PLY statement: 'format ascii 1.0'"));
    const char no_format[] = "ply\nelement vertex 0\nend_header\n";
    assert_int_equal(check_bytes("none.ply", no_format, strlen(no_format), m, sizeof m), FN_ERROR_INPUT);
    assert_non_null(strstr(m, "PLY header without a format line"));
    /* not PLY by name or content: left to Assimp */
    const char obj[] = "v 0 0 0\n";
    assert_int_equal(check_bytes("mesh.obj", obj, strlen(obj), m, sizeof m), FN_OK);
}

/* A binary file: 3 float vertices and one face of uchar count and int indices, in either order. */
static size_t binary_triangle(unsigned char *out, bool big, int last_index, unsigned char count)
{
    const char *head = big ? "ply\nformat binary_big_endian 1.0\n" : "ply\nformat binary_little_endian 1.0\n";
    size_t n = (size_t)sprintf((char *)out, "%selement vertex 3\nproperty float x\nproperty float y\n"
                                            "property float z\nelement face 1\n"
                                            "property list uchar int vertex_indices\nend_header\n", head);
    const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    for (int i = 0; i < 9; i++) {
        uint32_t u;
        memcpy(&u, &v[i], 4);
        for (int b = 0; b < 4; b++) {
            out[n++] = (unsigned char)(u >> (big ? 24 - 8 * b : 8 * b));
        }
    }
    out[n++] = count;
    const int idx[3] = {0, 1, last_index};
    for (int i = 0; i < 3; i++) {
        uint32_t u = (uint32_t)idx[i];
        for (int b = 0; b < 4; b++) {
            out[n++] = (unsigned char)(u >> (big ? 24 - 8 * b : 8 * b));
        }
    }
    return n;
}

static void test_binary(void **state)
{
    (void)state;
    char m[1024];
    unsigned char bytes[1024];
    for (int big = 0; big < 2; big++) {
        size_t n = binary_triangle(bytes, big, 2, 3);
        assert_int_equal(check_bytes("bin.ply", bytes, n, m, sizeof m), FN_OK);
        /* cut short: the rest of the file cannot hold the face's three indices */
        assert_int_equal(check_bytes("bin.ply", bytes, n - 2, m, sizeof m), FN_ERROR_INPUT);
        assert_non_null(strstr(m, "PLY face 0: property 'vertex_indices' has no valid list count"));
        n = binary_triangle(bytes, big, 7, 3);
        assert_int_equal(check_bytes("bin.ply", bytes, n, m, sizeof m), FN_ERROR_INPUT);
        assert_non_null(strstr(m, "PLY face 0 names vertex 7 of 3"));
        /* a count of 200 the file cannot hold */
        n = binary_triangle(bytes, big, 2, 200);
        assert_int_equal(check_bytes("bin.ply", bytes, n, m, sizeof m), FN_ERROR_INPUT);
        assert_non_null(strstr(m, "has no valid list count"));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ascii),
        cmocka_unit_test(test_header),
        cmocka_unit_test(test_binary),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
