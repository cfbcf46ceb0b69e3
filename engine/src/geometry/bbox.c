/* Axis-aligned boxes and the slab test. */
#include <float.h>
#include <math.h>

#include "fn_ray.h"
#include "float_error.h"

fn_bbox fn_bbox_empty(void)
{
    return (fn_bbox){fn_v3(INFINITY, INFINITY, INFINITY), fn_v3(-INFINITY, -INFINITY, -INFINITY)};
}

fn_bbox fn_bbox_union(fn_bbox a, fn_bbox b) { return (fn_bbox){fn_vmin(a.lo, b.lo), fn_vmax(a.hi, b.hi)}; }

fn_bbox fn_bbox_add_point(fn_bbox a, fn_vec3 p) { return (fn_bbox){fn_vmin(a.lo, p), fn_vmax(a.hi, p)}; }

bool fn_bbox_is_empty(fn_bbox a) { return !(a.lo.x <= a.hi.x && a.lo.y <= a.hi.y && a.lo.z <= a.hi.z); }

float fn_bbox_area(fn_bbox a)
{
    if (fn_bbox_is_empty(a)) {
        return 0.0f;
    }
    fn_vec3 d = fn_sub(a.hi, a.lo);
    return 2.0f * (d.x * d.y + d.y * d.z + d.z * d.x);
}

fn_vec3 fn_bbox_centre(fn_bbox a) { return fn_scale(fn_add(a.lo, a.hi), 0.5f); }

int fn_bbox_longest_axis(fn_bbox a)
{
    fn_vec3 d = fn_sub(a.hi, a.lo);
    if (d.x >= d.y && d.x >= d.z) {
        return 0;
    }
    return d.y >= d.z ? 1 : 2;
}

fn_ray_inv fn_ray_inverse(const fn_ray *ray)
{
    /* 1 / 0 = inf is intended; fn_bbox_intersect never multiplies it by 0. */
    return (fn_ray_inv){fn_v3(1.0f / ray->dir.x, 1.0f / ray->dir.y, 1.0f / ray->dir.z)};
}

bool fn_bbox_intersect(fn_bbox box, const fn_ray *ray, const fn_ray_inv *inv, float *t0, float *t1)
{
    if (fn_bbox_is_empty(box)) {
        return false;
    }
    float t_near = ray->tmin, t_far = ray->tmax;
    const float widen = 1.0f + 2.0f * fn_gamma(3);
    for (int axis = 0; axis < 3; ++axis) {
        float o = fn_vget(ray->org, axis), id = fn_vget(inv->inv_dir, axis);
        float lo = fn_vget(box.lo, axis), hi = fn_vget(box.hi, axis);
        if (isinf(id)) {
            /* Parallel to this slab: inside it for every t, or never. */
            if (o < lo || o > hi) {
                return false;
            }
            continue;
        }
        float ta = (lo - o) * id, tb = (hi - o) * id;
        if (ta > tb) {
            float tmp = ta;
            ta = tb;
            tb = tmp;
        }
        tb *= widen;
        t_near = ta > t_near ? ta : t_near;
        t_far = tb < t_far ? tb : t_far;
        if (t_near > t_far) {
            return false;
        }
    }
    if (t0) {
        *t0 = t_near;
    }
    if (t1) {
        *t1 = t_far;
    }
    return true;
}
