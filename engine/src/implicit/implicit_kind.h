/* The table each kind of implicit solid fills in, and the interval tools they share. */
#ifndef FN_IMPLICIT_KIND_H
#define FN_IMPLICIT_KIND_H

#include "fn_implicit.h"

typedef struct fn_d3v {
    double x, y, z;
} fn_d3v;

typedef struct fn_ival {
    double lo, hi;
} fn_ival;

typedef struct fn_dbox {
    fn_d3v lo, hi;
} fn_dbox;

static inline fn_d3v d3v(fn_vec3 v) { return (fn_d3v){v.x, v.y, v.z}; }
static inline fn_d3v d3v_add(fn_d3v a, fn_d3v b) { return (fn_d3v){a.x + b.x, a.y + b.y, a.z + b.z}; }
static inline fn_d3v d3v_sub(fn_d3v a, fn_d3v b) { return (fn_d3v){a.x - b.x, a.y - b.y, a.z - b.z}; }
static inline fn_d3v d3v_scale(fn_d3v a, double s) { return (fn_d3v){a.x * s, a.y * s, a.z * s}; }
static inline double d3v_dot(fn_d3v a, fn_d3v b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline double d3v_len(fn_d3v a) { return sqrt(d3v_dot(a, a)); }
static inline fn_d3v d3v_at(fn_d3v o, fn_d3v d, double t) { return (fn_d3v){o.x + t * d.x, o.y + t * d.y, o.z + t * d.z}; }

/* Interval arithmetic (outward rounding is not needed at the tolerances used: the root finder
 * subdivides to widths far above double rounding). */
static inline fn_ival iv(double a, double b) { return (fn_ival){a < b ? a : b, a < b ? b : a}; }
static inline fn_ival iv_add(fn_ival a, fn_ival b) { return (fn_ival){a.lo + b.lo, a.hi + b.hi}; }
static inline fn_ival iv_sub(fn_ival a, fn_ival b) { return (fn_ival){a.lo - b.hi, a.hi - b.lo}; }
static inline fn_ival iv_addc(fn_ival a, double c) { return (fn_ival){a.lo + c, a.hi + c}; }
static inline fn_ival iv_scale(fn_ival a, double s) { return s >= 0 ? (fn_ival){a.lo * s, a.hi * s} : (fn_ival){a.hi * s, a.lo * s}; }
static inline fn_ival iv_mul(fn_ival a, fn_ival b)
{
    double p[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
    fn_ival r = {p[0], p[0]};
    for (int i = 1; i < 4; ++i) {
        r.lo = fmin(r.lo, p[i]);
        r.hi = fmax(r.hi, p[i]);
    }
    return r;
}
static inline fn_ival iv_sqr(fn_ival a)
{
    double l = a.lo * a.lo, h = a.hi * a.hi;
    if (a.lo <= 0.0 && a.hi >= 0.0) {
        return (fn_ival){0.0, fmax(l, h)};
    }
    return (fn_ival){fmin(l, h), fmax(l, h)};
}
static inline fn_ival iv_cube(fn_ival a) { return (fn_ival){a.lo * a.lo * a.lo, a.hi * a.hi * a.hi}; }

typedef struct fn_implicit_kind {
    const char *name;
    double (*value)(const void *data, fn_d3v p);
    fn_d3v (*gradient)(const void *data, fn_d3v p);
    /* a range containing every value over the box, for the interval root finder; NULL when the
     * kind intersects on its own */
    fn_ival (*range)(const void *data, fn_dbox box);
    /* own intersection on (t0, t1) of the ray (o, d); NULL: the interval root finder */
    bool (*intersect)(const fn_implicit *s, fn_d3v o, fn_d3v d, double t0, double t1, double *t, fn_d3v *n);
    void (*release)(void *data);
} fn_implicit_kind;

struct fn_implicit {
    fn_context *ctx;
    const fn_implicit_kind *kind;
    void *data;
    fn_bbox bounds;
};

/* Makes a solid of the kind (takes ownership of data, releasing it on failure). */
fn_status fn_implicit_make(fn_context *ctx, const fn_implicit_kind *kind, void *data, fn_bbox bounds,
                           fn_implicit **out);

extern const fn_implicit_kind fn_implicit_kind_torus, fn_implicit_kind_heart, fn_implicit_kind_sdf,
    fn_implicit_kind_level_set, fn_implicit_kind_csg, fn_implicit_kind_mesh;

#endif
