/* The table each curve kind fills in; curve.c looks kinds up by name. */
#ifndef FN_CURVE_KIND_H
#define FN_CURVE_KIND_H

#include "fn_curve.h"

/* Double-precision points inside the curve code. */
typedef struct fn_d3 {
    double x, y, z;
} fn_d3;

static inline fn_d3 fn_d3_of(fn_vec3 v) { return (fn_d3){v.x, v.y, v.z}; }
static inline fn_vec3 fn_d3_to_vec3(fn_d3 v) { return fn_v3((float)v.x, (float)v.y, (float)v.z); }

struct fn_curve {
    fn_context *ctx;
    const struct fn_curve_kind *kind;
    fn_d3 *points;
    uint32_t npoints;
    uint32_t degree;
    double *knots; /* bspline, nurbs */
    uint32_t nknots;
    double *weights; /* nurbs */
};

typedef struct fn_curve_kind {
    const char *name;
    /* checks the description's kind-specific fields and fills the curve's degree and knots */
    fn_status (*init)(fn_context *ctx, const fn_curve_desc *desc, fn_curve *curve);
    void (*domain)(const fn_curve *curve, double *t0, double *t1);
    /* position and, when d is not NULL, first derivative at t inside the domain */
    fn_d3 (*eval)(const fn_curve *curve, double t, fn_d3 *d);
} fn_curve_kind;

extern const fn_curve_kind fn_curve_kind_bezier;
extern const fn_curve_kind fn_curve_kind_piecewise_bezier;
extern const fn_curve_kind fn_curve_kind_bspline;
extern const fn_curve_kind fn_curve_kind_nurbs;

/* de Boor in homogeneous coordinates (w = 1 for a plain B-spline): the point and derivative of
 * sum N_i(t) (w_i P_i, w_i), projected. Shared by bspline.c and nurbs.c. */
fn_d3 fn_deboor_rational(const fn_curve *curve, double t, fn_d3 *d);
/* Knot checks and defaults shared by bspline.c and nurbs.c. */
fn_status fn_bspline_init_knots(fn_context *ctx, const fn_curve_desc *desc, fn_curve *curve);

#endif
