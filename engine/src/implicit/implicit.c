/* Implicit solids: the common object, ray clipping to the bounds, and the interval root finder
 * used by the algebraic surfaces and level sets. The finder splits the ray's parameter interval
 * while the value's interval extension over the segment's bounding box contains 0, so no part of
 * the surface the ray passes through is skipped however thin it is; at the tolerance a sign change
 * is refined by bisection, and a segment without one counts only when the surface lies within the
 * segment's length of it (|f| <= |grad f| * length): a graze, not a false hit. */
#include <stdlib.h>

#include "implicit_kind.h"

fn_status fn_implicit_make(fn_context *ctx, const fn_implicit_kind *kind, void *data, fn_bbox bounds,
                           fn_implicit **out)
{
    *out = calloc(1, sizeof **out);
    if (!*out) {
        kind->release(data);
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory");
    }
    **out = (fn_implicit){ctx, kind, data, bounds};
    return FN_OK;
}

void fn_implicit_release(fn_implicit *s)
{
    if (s) {
        s->kind->release(s->data);
        free(s);
    }
}

fn_bbox fn_implicit_bounds(const fn_implicit *s) { return s->bounds; }

bool fn_implicit_inside(const fn_implicit *s, fn_vec3 p) { return s->kind->value(s->data, d3v(p)) < 0.0; }

/* The part of (t0, t1) where the ray is inside the box. */
static bool clip(fn_bbox b, fn_d3v o, fn_d3v d, double *t0, double *t1)
{
    double lo[3] = {b.lo.x, b.lo.y, b.lo.z}, hi[3] = {b.hi.x, b.hi.y, b.hi.z};
    double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
    for (int a = 0; a < 3; ++a) {
        if (dd[a] == 0.0) {
            if (oo[a] < lo[a] || oo[a] > hi[a]) {
                return false;
            }
            continue;
        }
        double ta = (lo[a] - oo[a]) / dd[a], tb = (hi[a] - oo[a]) / dd[a];
        if (ta > tb) {
            double x = ta;
            ta = tb;
            tb = x;
        }
        *t0 = fmax(*t0, ta);
        *t1 = fmin(*t1, tb);
    }
    return *t0 <= *t1;
}

typedef struct finder {
    const fn_implicit *s;
    fn_d3v o, d;
    double tol;
} finder;

static double f_at(const finder *f, double t) { return f->s->kind->value(f->s->data, d3v_at(f->o, f->d, t)); }

static double bisect(const finder *f, double a, double b, double fa)
{
    for (int i = 0; i < 100 && b - a > 1e-14 * (fabs(a) + fabs(b)) + 1e-300; ++i) {
        double m = 0.5 * (a + b), fm = f_at(f, m);
        if ((fm < 0.0) == (fa < 0.0)) {
            a = m;
            fa = fm;
        } else {
            b = m;
        }
    }
    return 0.5 * (a + b);
}

static bool search(const finder *f, double a, double b, int depth, double *t)
{
    fn_d3v pa = d3v_at(f->o, f->d, a), pb = d3v_at(f->o, f->d, b);
    fn_dbox box = {{fmin(pa.x, pb.x), fmin(pa.y, pb.y), fmin(pa.z, pb.z)},
                   {fmax(pa.x, pb.x), fmax(pa.y, pb.y), fmax(pa.z, pb.z)}};
    fn_ival r = f->s->kind->range(f->s->data, box);
    if (r.lo > 0.0 || r.hi < 0.0) {
        return false;
    }
    double m = 0.5 * (a + b);
    if (b - a > f->tol && depth < 80) {
        return search(f, a, m, depth + 1, t) || search(f, m, b, depth + 1, t);
    }
    double fa = f_at(f, a), fm = f_at(f, m), fb = f_at(f, b);
    if ((fa < 0.0) != (fm < 0.0)) {
        *t = bisect(f, a, m, fa);
        return true;
    }
    if ((fm < 0.0) != (fb < 0.0)) {
        *t = bisect(f, m, b, fm);
        return true;
    }
    fn_d3v g = f->s->kind->gradient(f->s->data, d3v_at(f->o, f->d, m));
    if (fabs(fm) <= d3v_len(g) * (b - a) * d3v_len(f->d)) {
        *t = m;
        return true;
    }
    return false;
}

bool fn_implicit_intersect(const fn_implicit *s, const fn_ray *ray, float *t, fn_vec3 *normal)
{
    fn_d3v o = d3v(ray->org), d = d3v(ray->dir);
    double t0 = ray->tmin, t1 = ray->tmax;
    /* a margin, so that a surface touching its bounding box is not clipped away by rounding */
    fn_vec3 ext = fn_sub(s->bounds.hi, s->bounds.lo);
    float margin = 1e-4f * fn_max_component(ext);
    fn_bbox b = {fn_sub(s->bounds.lo, fn_v3(margin, margin, margin)), fn_add(s->bounds.hi, fn_v3(margin, margin, margin))};
    if (!clip(b, o, d, &t0, &t1)) {
        return false;
    }
    double th = 0.0;
    fn_d3v n = {0, 0, 0};
    bool hit;
    if (s->kind->intersect) {
        hit = s->kind->intersect(s, o, d, t0, t1, &th, &n);
    } else {
        finder f = {s, o, d, 1e-6 * d3v_len(d3v(ext)) / d3v_len(d)};
        hit = search(&f, t0, t1, 0, &th);
        if (hit) {
            n = s->kind->gradient(s->data, d3v_at(o, d, th));
        }
    }
    /* the float t must stay inside the open interval */
    float tf = (float)th;
    if (!hit || !(tf > ray->tmin) || !(tf < ray->tmax)) {
        return false;
    }
    double len = d3v_len(n);
    if (!(len > 0.0)) { /* a singular point (the heart's cusps): face the ray */
        n = d3v_scale(d, -1.0);
        len = d3v_len(n);
    }
    *t = tf;
    *normal = fn_v3((float)(n.x / len), (float)(n.y / len), (float)(n.z / len));
    return true;
}

/* The primitive-list view. */

static fn_bbox surf_bounds(const void *s) { return ((const fn_implicit *)s)->bounds; }

static bool surf_intersect(const void *s, const fn_ray *ray, float *t)
{
    fn_vec3 n;
    return fn_implicit_intersect(s, ray, t, &n);
}

static fn_vec3 surf_normal(const void *data, fn_vec3 p)
{
    const fn_implicit *s = data;
    fn_d3v g = s->kind->gradient(s->data, d3v(p));
    double len = d3v_len(g);
    return len > 0.0 ? fn_v3((float)(g.x / len), (float)(g.y / len), (float)(g.z / len)) : fn_v3(0.0f, 0.0f, 1.0f);
}

/* Hits lie within the sphere tracer's tolerance or the root finder's, both relative to the bounds;
 * twice the larger, for the offset of new rays. */
static float surf_tolerance(const void *data)
{
    const fn_implicit *s = data;
    return (float)(2.0 * FN_SDF_HIT_TOLERANCE * fn_length(fn_sub(s->bounds.hi, s->bounds.lo)));
}

static const fn_surface_ops surface_ops = {surf_bounds, surf_intersect, surf_normal, surf_tolerance};

fn_surface fn_implicit_surface(const fn_implicit *s) { return (fn_surface){&surface_ops, s}; }
