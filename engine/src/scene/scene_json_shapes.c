/* Scene shapes built by the geometry modules: curves as tubes (more follow). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fn_curve.h"
#include "fn_mesh.h"
#include "scene_json_shapes.h"

static fn_status bad(const fn_shape_source *src, const char *field, const char *what, const char *detail)
{
    return fn_fail(src->ctx, FN_ERROR_INPUT, "%s: %s: %s%s", src->file, field, what, detail ? detail : "");
}

static fn_status check_keys(const fn_shape_source *src, json_t *obj, const char *field, const char *const *allowed)
{
    const char *key;
    json_t *value;
    json_object_foreach(obj, key, value) {
        bool known = false;
        for (const char *const *a = allowed; *a; ++a) {
            known = known || strcmp(key, *a) == 0;
        }
        if (!known) {
            char buf[700];
            snprintf(buf, sizeof buf, "%s.%s", field, key);
            return bad(src, buf, "unknown key", NULL);
        }
    }
    return FN_OK;
}

static fn_status get_number(const fn_shape_source *src, json_t *obj, const char *field, const char *key,
                            bool required, double *out)
{
    char sub[700];
    snprintf(sub, sizeof sub, "%s.%s", field, key);
    json_t *v = json_object_get(obj, key);
    if (!v) {
        return required ? bad(src, sub, "missing", NULL) : FN_OK;
    }
    if (!json_is_number(v)) {
        return bad(src, sub, "expected a number", NULL);
    }
    double d = json_number_value(v);
    if (!isfinite(d) || fabs(d) > 3.0e38) {
        return bad(src, sub, "number is not a finite single-precision value", NULL);
    }
    *out = d;
    return FN_OK;
}

static fn_status get_positive(const fn_shape_source *src, json_t *obj, const char *field, const char *key,
                              bool required, double *out)
{
    fn_status st = get_number(src, obj, field, key, required, out);
    if (st == FN_OK && !(*out > 0.0)) {
        char sub[700];
        snprintf(sub, sizeof sub, "%s.%s", field, key);
        return bad(src, sub, "must be positive", NULL);
    }
    return st;
}

static fn_status get_count(const fn_shape_source *src, json_t *obj, const char *field, const char *key,
                           uint32_t min, uint32_t max, uint32_t *out)
{
    char sub[700];
    snprintf(sub, sizeof sub, "%s.%s", field, key);
    json_t *v = json_object_get(obj, key);
    if (!v) {
        return FN_OK;
    }
    if (!json_is_integer(v)) {
        return bad(src, sub, "expected an integer", NULL);
    }
    json_int_t i = json_integer_value(v);
    if (i < (json_int_t)min || i > (json_int_t)max) {
        char buf[128];
        snprintf(buf, sizeof buf, "%lld is outside [%u, %u]", (long long)i, min, max);
        return bad(src, sub, buf, NULL);
    }
    *out = (uint32_t)i;
    return FN_OK;
}

static fn_status get_bool(const fn_shape_source *src, json_t *obj, const char *field, const char *key, bool *out)
{
    json_t *v = json_object_get(obj, key);
    if (!v) {
        return FN_OK;
    }
    if (!json_is_boolean(v)) {
        char sub[700];
        snprintf(sub, sizeof sub, "%s.%s", field, key);
        return bad(src, sub, "expected true or false", NULL);
    }
    *out = json_is_true(v);
    return FN_OK;
}

/* An array of numbers (malloc'd into *out, *n entries); absent leaves *out NULL. */
static fn_status get_numbers(const fn_shape_source *src, json_t *obj, const char *field, const char *key,
                             double **out, uint32_t *n)
{
    *out = NULL;
    *n = 0;
    json_t *v = json_object_get(obj, key);
    if (!v) {
        return FN_OK;
    }
    char sub[700];
    snprintf(sub, sizeof sub, "%s.%s", field, key);
    if (!json_is_array(v) || json_array_size(v) == 0 || json_array_size(v) > (1u << 24)) {
        return bad(src, sub, "expected a non-empty array of numbers", NULL);
    }
    double *a = malloc(json_array_size(v) * sizeof *a);
    if (!a) {
        return fn_fail(src->ctx, FN_ERROR_MEMORY, "out of memory");
    }
    for (size_t i = 0; i < json_array_size(v); ++i) {
        json_t *e = json_array_get(v, i);
        double d = json_is_number(e) ? json_number_value(e) : NAN;
        if (!isfinite(d) || fabs(d) > 3.0e38) {
            free(a);
            char el[760];
            snprintf(el, sizeof el, "%s[%zu]", sub, i);
            return bad(src, el, "expected a finite number", NULL);
        }
        a[i] = d;
    }
    *out = a;
    *n = (uint32_t)json_array_size(v);
    return FN_OK;
}

/* An array of points (malloc'd). */
static fn_status get_points(const fn_shape_source *src, json_t *obj, const char *field, const char *key,
                            fn_vec3 **out, uint32_t *n)
{
    *out = NULL;
    *n = 0;
    char sub[700];
    snprintf(sub, sizeof sub, "%s.%s", field, key);
    json_t *v = json_object_get(obj, key);
    if (!v) {
        return bad(src, sub, "missing", NULL);
    }
    if (!json_is_array(v) || json_array_size(v) == 0 || json_array_size(v) > (1u << 24)) {
        return bad(src, sub, "expected a non-empty array of points", NULL);
    }
    fn_vec3 *p = malloc(json_array_size(v) * sizeof *p);
    if (!p) {
        return fn_fail(src->ctx, FN_ERROR_MEMORY, "out of memory");
    }
    for (size_t i = 0; i < json_array_size(v); ++i) {
        json_t *e = json_array_get(v, i);
        float c[3];
        bool ok = json_is_array(e) && json_array_size(e) == 3;
        for (size_t k = 0; ok && k < 3; ++k) {
            json_t *x = json_array_get(e, k);
            double d = json_is_number(x) ? json_number_value(x) : NAN;
            ok = isfinite(d) && fabs(d) <= 3.0e38;
            c[k] = (float)d;
        }
        if (!ok) {
            free(p);
            char el[760];
            snprintf(el, sizeof el, "%s[%zu]", sub, i);
            return bad(src, el, "expected an array of 3 finite numbers", NULL);
        }
        p[i] = fn_v3(c[0], c[1], c[2]);
    }
    *out = p;
    *n = (uint32_t)json_array_size(v);
    return FN_OK;
}

/* Adds a mesh's triangles, failing when none is usable. */
static fn_status add_mesh(const fn_shape_source *src, const char *field, const fn_mesh *m, uint32_t material)
{
    uint64_t dropped = 0;
    fn_status st = fn_mesh_add_to_scene(m, src->scene, material, &dropped);
    if (st != FN_OK) {
        return st;
    }
    uint64_t total = fn_mesh_triangle_count(m);
    if (dropped == total) {
        return bad(src, field, "produced no triangle of non-zero area", NULL);
    }
    if (dropped > 0) {
        fn_warn(src->ctx, "%s: %s: dropped %llu degenerate (zero-area) triangles of %llu", src->file, field,
                (unsigned long long)dropped, (unsigned long long)total);
    }
    return FN_OK;
}

/* Re-reports a library failure with the scene file and field in front. */
static fn_status with_field(const fn_shape_source *src, const char *field, fn_status st)
{
    if (st == FN_OK) {
        return st;
    }
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", fn_context_error(src->ctx));
    return fn_fail(src->ctx, st == FN_ERROR_UNKNOWN_NAME ? FN_ERROR_INPUT : st, "%s: %s: %s", src->file, field, msg);
}

static fn_status parse_curve(const fn_shape_source *src, json_t *shape, const char *field, uint32_t material)
{
    static const char *const keys[] = {"type", "material", "name", "kind", "points", "degree", "knots", "clamped",
                                       "weights", "radius", "segments", "sides", NULL};
    fn_status st = check_keys(src, shape, field, keys);
    if (st != FN_OK) {
        return st;
    }
    json_t *kind = json_object_get(shape, "kind");
    char sub[700];
    snprintf(sub, sizeof sub, "%s.kind", field);
    if (!kind || !json_is_string(kind)) {
        return bad(src, sub, kind ? "expected a string" : "missing", NULL);
    }
    fn_curve_desc desc = {.kind = json_string_value(kind), .degree = 3};
    uint32_t segments = 64, sides = 8, nknots = 0, nweights = 0;
    double radius = 0.0, *knots = NULL, *weights = NULL;
    fn_vec3 *points = NULL;
    st = get_points(src, shape, field, "points", &points, &desc.npoints);
    if (st == FN_OK) st = get_count(src, shape, field, "degree", 1, FN_BEZIER_MAX_DEGREE, &desc.degree);
    if (st == FN_OK && strcmp(desc.kind, "bezier") == 0 && !json_object_get(shape, "degree")) {
        desc.degree = 0; /* the number of points decides */
    }
    if (st == FN_OK) st = get_bool(src, shape, field, "clamped", &desc.clamped);
    if (st == FN_OK) st = get_numbers(src, shape, field, "knots", &knots, &nknots);
    if (st == FN_OK) st = get_numbers(src, shape, field, "weights", &weights, &nweights);
    if (st == FN_OK) st = get_positive(src, shape, field, "radius", true, &radius);
    if (st == FN_OK) st = get_count(src, shape, field, "segments", 1, 1u << 16, &segments);
    if (st == FN_OK) st = get_count(src, shape, field, "sides", 3, 256, &sides);
    if (st == FN_OK && knots && nknots != desc.npoints + desc.degree + 1) {
        snprintf(sub, sizeof sub, "%s.knots", field);
        char buf[96];
        snprintf(buf, sizeof buf, "%u", desc.npoints + desc.degree + 1);
        st = bad(src, sub, "the count must be points + degree + 1 = ", buf);
    }
    if (st == FN_OK && weights && nweights != desc.npoints) {
        snprintf(sub, sizeof sub, "%s.weights", field);
        st = bad(src, sub, "needs one weight per point", NULL);
    }
    desc.points = points;
    desc.knots = knots;
    desc.weights = weights;
    fn_curve *curve = NULL;
    fn_mesh *tube = NULL;
    if (st == FN_OK) st = with_field(src, field, fn_curve_create(src->ctx, &desc, &curve));
    if (st == FN_OK) st = with_field(src, field, fn_curve_tube(curve, (float)radius, segments, sides, &tube));
    if (st == FN_OK) st = add_mesh(src, field, tube, material);
    fn_mesh_release(tube);
    fn_curve_release(curve);
    free(points);
    free(knots);
    free(weights);
    return st;
}

fn_status fn_scene_json_extra_shape(const fn_shape_source *src, const char *type, json_t *shape, const char *field,
                                    uint32_t material, bool *handled)
{
    *handled = true;
    if (strcmp(type, "curve") == 0) {
        return parse_curve(src, shape, field, material);
    }
    *handled = false;
    return FN_OK;
}
