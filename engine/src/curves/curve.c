/* The curve object: kinds looked up by name, evaluation, and tubes for rendering curves. */
#include <stdlib.h>
#include <string.h>

#include "curve_kind.h"

static const fn_curve_kind *const kinds[] = {&fn_curve_kind_bezier, &fn_curve_kind_piecewise_bezier,
                                             &fn_curve_kind_bspline, &fn_curve_kind_nurbs};

fn_status fn_curve_create(fn_context *ctx, const fn_curve_desc *desc, fn_curve **out)
{
    *out = NULL;
    const fn_curve_kind *kind = NULL;
    for (size_t i = 0; i < sizeof kinds / sizeof kinds[0]; ++i) {
        if (desc->kind && strcmp(desc->kind, kinds[i]->name) == 0) {
            kind = kinds[i];
        }
    }
    if (!kind) {
        return fn_fail(ctx, FN_ERROR_UNKNOWN_NAME,
                       "unknown curve kind '%s' (known: bezier, piecewise-bezier, bspline, nurbs)",
                       desc->kind ? desc->kind : "(none)");
    }
    if (desc->npoints < 2 || !desc->points) {
        return fn_fail(ctx, FN_ERROR_INPUT, "%s curve: needs at least 2 control points", kind->name);
    }
    for (uint32_t i = 0; i < desc->npoints; ++i) {
        if (!fn_vec3_is_finite(desc->points[i])) {
            return fn_fail(ctx, FN_ERROR_INPUT, "%s curve: control point %u is not finite", kind->name, i);
        }
    }
    fn_curve *c = calloc(1, sizeof *c);
    if (!c || !(c->points = malloc(desc->npoints * sizeof *c->points))) {
        free(c);
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory");
    }
    c->ctx = ctx;
    c->kind = kind;
    c->npoints = desc->npoints;
    for (uint32_t i = 0; i < desc->npoints; ++i) {
        c->points[i] = fn_d3_of(desc->points[i]);
    }
    fn_status st = kind->init(ctx, desc, c);
    if (st != FN_OK) {
        fn_curve_release(c);
        return st;
    }
    *out = c;
    return FN_OK;
}

void fn_curve_release(fn_curve *c)
{
    if (c) {
        free(c->points);
        free(c->knots);
        free(c->weights);
        free(c);
    }
}

void fn_curve_domain(const fn_curve *c, double *t0, double *t1) { c->kind->domain(c, t0, t1); }

static double clamp_domain(const fn_curve *c, double t)
{
    double t0, t1;
    c->kind->domain(c, &t0, &t1);
    return t < t0 ? t0 : (t > t1 ? t1 : t);
}

fn_vec3 fn_curve_eval(const fn_curve *c, double t)
{
    return fn_d3_to_vec3(c->kind->eval(c, clamp_domain(c, t), NULL));
}

fn_vec3 fn_curve_derivative(const fn_curve *c, double t)
{
    fn_d3 d;
    c->kind->eval(c, clamp_domain(c, t), &d);
    return fn_d3_to_vec3(d);
}

/* Tubes. */

static fn_d3 dsub(fn_d3 a, fn_d3 b) { return (fn_d3){a.x - b.x, a.y - b.y, a.z - b.z}; }
static fn_d3 dadd_scaled(fn_d3 a, fn_d3 b, double s) { return (fn_d3){a.x + b.x * s, a.y + b.y * s, a.z + b.z * s}; }
static double ddot(fn_d3 a, fn_d3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static fn_d3 dcross(fn_d3 a, fn_d3 b)
{
    return (fn_d3){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
static fn_d3 dnormalize(fn_d3 a)
{
    double l = sqrt(ddot(a, a));
    return l > 0.0 ? (fn_d3){a.x / l, a.y / l, a.z / l} : a;
}

fn_status fn_curve_tube(const fn_curve *c, float radius, uint32_t segments, uint32_t sides, fn_mesh **out)
{
    *out = NULL;
    fn_context *ctx = c->ctx;
    if (!(radius > 0.0f) || !isfinite(radius)) {
        return fn_fail(ctx, FN_ERROR_INPUT, "curve tube: radius %g must be positive and finite", (double)radius);
    }
    if (segments < 1 || segments > (1u << 20) || sides < 3 || sides > 4096) {
        return fn_fail(ctx, FN_ERROR_INPUT, "curve tube: %u segments (need [1, 2^20]) and %u sides (need [3, 4096])",
                       segments, sides);
    }
    fn_d3 *x = malloc((segments + 1) * sizeof *x), *tan = malloc((segments + 1) * sizeof *tan);
    fn_mesh *m = NULL;
    fn_status st = (x && tan) ? fn_mesh_create(ctx, &m) : fn_fail(ctx, FN_ERROR_MEMORY, "out of memory");
    if (st == FN_OK) {
        double t0, t1;
        c->kind->domain(c, &t0, &t1);
        for (uint32_t i = 0; i <= segments; ++i) {
            double t = i == segments ? t1 : t0 + (t1 - t0) * (double)i / (double)segments;
            x[i] = c->kind->eval(c, t, &tan[i]);
        }
        for (uint32_t i = 0; i <= segments; ++i) {
            if (!(ddot(tan[i], tan[i]) > 0.0)) { /* a cusp: take the chord instead */
                tan[i] = i < segments ? dsub(x[i + 1], x[i]) : dsub(x[i], x[i - 1]);
            }
            tan[i] = dnormalize(tan[i]);
        }
        /* any unit vector normal to the first tangent starts the frame */
        fn_d3 a = fabs(tan[0].x) < 0.9 ? (fn_d3){1, 0, 0} : (fn_d3){0, 1, 0};
        fn_d3 r = dnormalize(dcross(dcross(tan[0], a), tan[0]));
        for (uint32_t i = 0; i <= segments && st == FN_OK; ++i) {
            if (i > 0) { /* double reflection carries r from x[i-1] to x[i] without twist */
                fn_d3 v1 = dsub(x[i], x[i - 1]);
                double c1 = ddot(v1, v1);
                fn_d3 rl = r, tl = tan[i - 1];
                if (c1 > 0.0) {
                    rl = dadd_scaled(r, v1, -2.0 / c1 * ddot(v1, r));
                    tl = dadd_scaled(tan[i - 1], v1, -2.0 / c1 * ddot(v1, tan[i - 1]));
                }
                fn_d3 v2 = dsub(tan[i], tl);
                double c2 = ddot(v2, v2);
                r = c2 > 0.0 ? dadd_scaled(rl, v2, -2.0 / c2 * ddot(v2, rl)) : rl;
                r = dnormalize(dadd_scaled(r, tan[i], -ddot(r, tan[i])));
            }
            fn_d3 s = dcross(tan[i], r);
            for (uint32_t j = 0; j < sides && st == FN_OK; ++j) {
                double th = 2.0 * 3.14159265358979323846 * (double)j / (double)sides;
                fn_d3 dir = dadd_scaled((fn_d3){r.x * cos(th), r.y * cos(th), r.z * cos(th)}, s, sin(th));
                st = fn_mesh_add_vertex(m, fn_d3_to_vec3(dadd_scaled(x[i], dir, radius)), NULL);
            }
        }
        uint32_t c0 = 0, c1 = 0;
        if (st == FN_OK) st = fn_mesh_add_vertex(m, fn_d3_to_vec3(x[0]), &c0);
        if (st == FN_OK) st = fn_mesh_add_vertex(m, fn_d3_to_vec3(x[segments]), &c1);
        for (uint32_t i = 0; i < segments && st == FN_OK; ++i) {
            for (uint32_t j = 0; j < sides && st == FN_OK; ++j) {
                uint32_t jn = (j + 1) % sides;
                /* counter-clockwise seen from outside: around the tangent first, then along it */
                uint32_t q[4] = {i * sides + j, i * sides + jn, (i + 1) * sides + jn, (i + 1) * sides + j};
                st = fn_mesh_add_face(m, q, 4);
            }
        }
        for (uint32_t j = 0; j < sides && st == FN_OK; ++j) {
            uint32_t jn = (j + 1) % sides;
            uint32_t start[3] = {c0, jn, j};
            uint32_t end[3] = {c1, segments * sides + j, segments * sides + jn};
            st = fn_mesh_add_face(m, start, 3);
            if (st == FN_OK) st = fn_mesh_add_face(m, end, 3);
        }
    }
    free(x);
    free(tan);
    if (st != FN_OK) {
        fn_mesh_release(m);
        return st;
    }
    *out = m;
    return FN_OK;
}
