/* Tensor-product Bezier patches: separable de Casteljau, exact normals including the limit at
 * collapsed edges, the patch-file reader and tessellation. */
#define _POSIX_C_SOURCE 200809L /* fmemopen */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "curve_kind.h"
#include "fn_patch.h"

typedef struct patch {
    uint32_t du, dv;
    uint32_t first; /* index of its first point in the set's array */
} patch;

struct fn_patches {
    fn_context *ctx;
    patch *patches;
    uint32_t npatches, cap_patches;
    fn_vec3 *points;
    uint32_t npoints, cap_points;
};

static fn_d3 lerp(fn_d3 a, fn_d3 b, double t)
{
    return (fn_d3){a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t};
}
static fn_d3 sub(fn_d3 a, fn_d3 b) { return (fn_d3){a.x - b.x, a.y - b.y, a.z - b.z}; }
static fn_d3 scale(fn_d3 a, double s) { return (fn_d3){a.x * s, a.y * s, a.z * s}; }
static double dot(fn_d3 a, fn_d3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static fn_d3 cross(fn_d3 a, fn_d3 b)
{
    return (fn_d3){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/* de Casteljau of degree n on w[0..n] (destroyed): the point and the first derivative. */
static fn_d3 casteljau(fn_d3 *w, uint32_t n, double t, fn_d3 *deriv)
{
    for (uint32_t r = 1; r < n; ++r) {
        for (uint32_t i = 0; i + r <= n; ++i) {
            w[i] = lerp(w[i], w[i + 1], t);
        }
    }
    /* the last level's two points span the tangent: C' = n (w1 - w0) */
    *deriv = scale(sub(w[1], w[0]), (double)n);
    return lerp(w[0], w[1], t);
}

/* P, Pu, Pv and the mixed derivative Puv. */
static void evaluate_d(const fn_vec3 *pts, uint32_t du, uint32_t dv, double u, double v, fn_d3 *p, fn_d3 *pu,
                       fn_d3 *pv, fn_d3 *puv)
{
    fn_d3 rows[FN_PATCH_MAX_DEGREE + 1], rows_u[FN_PATCH_MAX_DEGREE + 1], w[FN_PATCH_MAX_DEGREE + 1];
    for (uint32_t r = 0; r <= dv; ++r) { /* the curves along the rows, at u */
        for (uint32_t c = 0; c <= du; ++c) {
            w[c] = fn_d3_of(pts[r * (du + 1) + c]);
        }
        rows[r] = casteljau(w, du, u, &rows_u[r]);
    }
    *p = casteljau(rows, dv, v, pv); /* the moving curve, at v */
    *pu = casteljau(rows_u, dv, v, puv);
}

static double norm2(fn_d3 a) { return dot(a, a); }

fn_patch_point fn_patch_evaluate(const fn_vec3 *pts, uint32_t du, uint32_t dv, double u, double v)
{
    fn_d3 p, pu, pv, puv;
    evaluate_d(pts, du, dv, u, v, &p, &pu, &pv, &puv);
    fn_d3 n = cross(pu, pv);
    /* the patch's size sets what counts as a vanishing derivative */
    double size2 = 0.0;
    for (uint32_t i = 1; i < (du + 1) * (dv + 1); ++i) {
        size2 = fmax(size2, norm2(sub(fn_d3_of(pts[i]), fn_d3_of(pts[0]))));
    }
    double tiny = 1e-20 * size2 * size2;
    if (norm2(n) <= tiny) {
        /* A collapsed edge: Pu(u, v) = (v - v_edge) Puv + O(.^2) near a collapsed row, so the normal's
         * limit is +-(Puv x Pv), signed by the side the interior lies on; likewise for a column. */
        if (norm2(pu) <= norm2(pv)) {
            n = scale(cross(puv, pv), v < 0.5 ? 1.0 : -1.0);
        } else {
            n = scale(cross(pu, puv), u < 0.5 ? 1.0 : -1.0);
        }
    }
    if (norm2(n) <= tiny) {
        /* a corner where both vanish: step a little towards the patch centre */
        double s = 1e-6;
        evaluate_d(pts, du, dv, u + (0.5 - u) * s, v + (0.5 - v) * s, &(fn_d3){0}, &pu, &pv, &puv);
        n = cross(pu, pv);
    }
    double len = sqrt(norm2(n));
    fn_patch_point out = {fn_d3_to_vec3(p), fn_d3_to_vec3(pu), fn_d3_to_vec3(pv), fn_v3(0.0f, 0.0f, 0.0f)};
    if (len > 0.0) {
        out.n = fn_d3_to_vec3(scale(n, 1.0 / len));
    }
    return out;
}

fn_status fn_patches_create(fn_context *ctx, fn_patches **out)
{
    *out = calloc(1, sizeof **out);
    if (!*out) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory");
    }
    (*out)->ctx = ctx;
    return FN_OK;
}

void fn_patches_release(fn_patches *s)
{
    if (s) {
        free(s->patches);
        free(s->points);
        free(s);
    }
}

fn_status fn_patches_add(fn_patches *s, uint32_t du, uint32_t dv, const fn_vec3 *points)
{
    if (du < 1 || dv < 1 || du > FN_PATCH_MAX_DEGREE || dv > FN_PATCH_MAX_DEGREE) {
        return fn_fail(s->ctx, FN_ERROR_INPUT, "patch %u: degrees %u x %u are outside [1, %d]", s->npatches, du, dv,
                       FN_PATCH_MAX_DEGREE);
    }
    uint32_t n = (du + 1) * (dv + 1);
    for (uint32_t i = 0; i < n; ++i) {
        if (!fn_vec3_is_finite(points[i])) {
            return fn_fail(s->ctx, FN_ERROR_INPUT, "patch %u: point %u is not finite", s->npatches, i);
        }
    }
    if (s->npatches == s->cap_patches) {
        uint32_t cap = s->cap_patches ? 2 * s->cap_patches : 32;
        patch *p = realloc(s->patches, cap * sizeof *p);
        if (!p) {
            return fn_fail(s->ctx, FN_ERROR_MEMORY, "out of memory");
        }
        s->patches = p;
        s->cap_patches = cap;
    }
    if (s->npoints + n > s->cap_points) {
        uint32_t cap = s->cap_points ? 2 * s->cap_points : 512;
        while (cap < s->npoints + n) {
            cap *= 2;
        }
        fn_vec3 *p = realloc(s->points, cap * sizeof *p);
        if (!p) {
            return fn_fail(s->ctx, FN_ERROR_MEMORY, "out of memory");
        }
        s->points = p;
        s->cap_points = cap;
    }
    memcpy(s->points + s->npoints, points, n * sizeof *points);
    s->patches[s->npatches++] = (patch){du, dv, s->npoints};
    s->npoints += n;
    return FN_OK;
}

uint32_t fn_patches_count(const fn_patches *s) { return s->npatches; }

const fn_vec3 *fn_patches_get(const fn_patches *s, uint32_t i, uint32_t *du, uint32_t *dv)
{
    *du = s->patches[i].du;
    *dv = s->patches[i].dv;
    return s->points + s->patches[i].first;
}

/* A tokenizer over lines that skips '#' comments and keeps the line number for messages. */
typedef struct reader {
    FILE *f;
    const char *path;
    unsigned line;
    char buf[4096];
    char *pos;
} reader;

static const char *next_token(reader *r)
{
    for (;;) {
        while (r->pos && (*r->pos == ' ' || *r->pos == '\t' || *r->pos == '\r' || *r->pos == '\n')) {
            r->pos++;
        }
        if (r->pos && *r->pos && *r->pos != '#') {
            char *start = r->pos;
            while (*r->pos && *r->pos != ' ' && *r->pos != '\t' && *r->pos != '\r' && *r->pos != '\n') {
                r->pos++;
            }
            if (*r->pos) {
                *r->pos++ = '\0';
            }
            return start;
        }
        if (!fgets(r->buf, sizeof r->buf, r->f)) {
            return NULL;
        }
        r->line++;
        r->pos = r->buf;
    }
}

static fn_status read_number(fn_context *ctx, reader *r, const char *what, double *out)
{
    const char *t = next_token(r);
    if (!t) {
        return fn_fail(ctx, FN_ERROR_INPUT, "%s:%u: unexpected end of file, expected %s", r->path, r->line, what);
    }
    char *end;
    errno = 0;
    double d = strtod(t, &end);
    if (*end || errno || !isfinite(d) || fabs(d) > 3.0e38) {
        return fn_fail(ctx, FN_ERROR_INPUT, "%s:%u: '%s' is not a finite number (%s)", r->path, r->line, t, what);
    }
    *out = d;
    return FN_OK;
}

static fn_status read_count(fn_context *ctx, reader *r, const char *what, uint32_t lo, uint32_t hi, uint32_t *out)
{
    double d;
    fn_status st = read_number(ctx, r, what, &d);
    if (st == FN_OK && (d != floor(d) || d < lo || d > hi)) {
        return fn_fail(ctx, FN_ERROR_INPUT, "%s:%u: %s %g is not an integer in [%u, %u]", r->path, r->line, what, d,
                       lo, hi);
    }
    *out = (uint32_t)d;
    return st;
}

static fn_status read_stream(fn_context *ctx, FILE *f, const char *path, fn_patches **out)
{
    reader r = {f, path, 0, "", NULL};
    fn_patches *s = NULL;
    uint32_t count = 0;
    fn_status st = fn_patches_create(ctx, &s);
    if (st == FN_OK) st = read_count(ctx, &r, "the patch count", 1, 1u << 20, &count);
    fn_vec3 pts[(FN_PATCH_MAX_DEGREE + 1) * (FN_PATCH_MAX_DEGREE + 1)];
    for (uint32_t i = 0; i < count && st == FN_OK; ++i) {
        uint32_t du = 0, dv = 0;
        st = read_count(ctx, &r, "a degree", 1, FN_PATCH_MAX_DEGREE, &du);
        if (st == FN_OK) st = read_count(ctx, &r, "a degree", 1, FN_PATCH_MAX_DEGREE, &dv);
        for (uint32_t k = 0; k < (du + 1) * (dv + 1) && st == FN_OK; ++k) {
            double c[3] = {0, 0, 0};
            for (int a = 0; a < 3 && st == FN_OK; ++a) {
                st = read_number(ctx, &r, "a coordinate", &c[a]);
            }
            pts[k] = fn_v3((float)c[0], (float)c[1], (float)c[2]);
        }
        if (st == FN_OK) st = fn_patches_add(s, du, dv, pts);
    }
    if (st == FN_OK && next_token(&r)) {
        st = fn_fail(ctx, FN_ERROR_INPUT, "%s:%u: text after the %u patches", path, r.line, count);
    }
    if (st != FN_OK) {
        fn_patches_release(s);
        return st;
    }
    *out = s;
    return FN_OK;
}

fn_status fn_patches_read(fn_context *ctx, const char *path, fn_patches **out)
{
    *out = NULL;
    FILE *f = fopen(path, "r");
    if (!f) {
        return fn_fail(ctx, FN_ERROR_IO, "cannot open patch file '%s': %s", path, strerror(errno));
    }
    fn_status st = read_stream(ctx, f, path, out);
    fclose(f);
    return st;
}

fn_status fn_patches_parse(fn_context *ctx, const char *name, const char *text, fn_patches **out)
{
    *out = NULL;
    FILE *f = fmemopen((void *)text, strlen(text), "r");
    if (!f) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "cannot read patch text '%s': %s", name, strerror(errno));
    }
    fn_status st = read_stream(ctx, f, name, out);
    fclose(f);
    return st;
}

fn_status fn_patches_tessellate(const fn_patches *s, uint32_t n, fn_mesh **out)
{
    *out = NULL;
    if (n < 1 || n > 1024) {
        return fn_fail(s->ctx, FN_ERROR_INPUT, "patch tessellation rate %u is outside [1, 1024]", n);
    }
    fn_mesh *m = NULL;
    fn_status st = fn_mesh_create(s->ctx, &m);
    for (uint32_t pi = 0; pi < s->npatches && st == FN_OK; ++pi) {
        const patch *pa = &s->patches[pi];
        uint32_t base = m->nvertices;
        for (uint32_t i = 0; i <= n && st == FN_OK; ++i) {
            for (uint32_t j = 0; j <= n && st == FN_OK; ++j) {
                fn_patch_point pp =
                    fn_patch_evaluate(s->points + pa->first, pa->du, pa->dv, (double)j / n, (double)i / n);
                uint32_t id = 0;
                st = fn_mesh_add_vertex(m, pp.p, &id);
                if (st == FN_OK) st = fn_mesh_set_normal(m, id, pp.n);
            }
        }
        for (uint32_t i = 0; i < n && st == FN_OK; ++i) {
            for (uint32_t j = 0; j < n && st == FN_OK; ++j) {
                uint32_t a = base + i * (n + 1) + j, b = a + 1, d = a + n + 1, c = d + 1;
                /* a -> b is +u and a -> d is +v, so (a, b, c) winds around dP/du x dP/dv */
                uint32_t t0[3] = {a, b, c}, t1[3] = {a, c, d};
                st = fn_mesh_add_face(m, t0, 3);
                if (st == FN_OK) st = fn_mesh_add_face(m, t1, 3);
            }
        }
    }
    if (st != FN_OK) {
        fn_mesh_release(m);
        return st;
    }
    *out = m;
    return FN_OK;
}
