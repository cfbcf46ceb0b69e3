/* Emissive rectangle (two emissive triangles of one material that form a rectangle): a direction
 * uniform in the solid angle the rectangle subtends, by the area-preserving parametrisation of
 * spherical rectangles of Urena, Fajardo and King ("An Area-Preserving Parametrization for
 * Spherical Rectangles", EGSR 2013), which is how Cycles samples its rectangular area lights. The
 * pdf 1 / S is constant over the rectangle, so receivers close to the light (where sampling by area
 * has a pdf that varies as d^2 / cos across it) get much less noise. The set-up is in double: S is
 * a difference of angles near 2 pi. Where S is tiny (a far or edge-on light) the two strategies
 * agree and sampling by area, which has no such cancellation, is used instead; sample and pdf make
 * the same choice from the receiver alone. */
#include <math.h>

#include "light_impl.h"
#include "geometry/float_error.h"
#include "fn_mutant.h"

/* Below this solid angle (sr), sample by area. */
#define MIN_SOLID_ANGLE 1e-6
#define TWO_PI 6.283185307179586476925

typedef struct spherical_rect {
    double x0, x1, y0, y1, z0; /* the rectangle in the local frame at the receiver */
    double b0, b1, k, solid_angle;
} spherical_rect;

typedef struct dvec3 {
    double x, y, z;
} dvec3;

static dvec3 dv(fn_vec3 v) { return (dvec3){v.x, v.y, v.z}; }
static double ddot(dvec3 a, dvec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static dvec3 dcross(dvec3 a, dvec3 b) { return (dvec3){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
static dvec3 dunit(dvec3 a)
{
    double l = sqrt(ddot(a, a));
    return (dvec3){a.x / l, a.y / l, a.z / l};
}

/* The rectangle seen from ref, in the local frame at ref (x, y along the edges, z0 <= 0 the distance
 * to its plane): false when its solid angle is below MIN_SOLID_ANGLE. */
static bool spherical_rect_of(const fn_light *light, fn_vec3 ref, spherical_rect *q)
{
    dvec3 eu = dv(light->rect_u), ev = dv(light->rect_v);
    double lx = sqrt(ddot(eu, eu)), ly = sqrt(ddot(ev, ev));
    dvec3 x = {eu.x / lx, eu.y / lx, eu.z / lx}, y = {ev.x / ly, ev.y / ly, ev.z / ly};
    dvec3 c = dv(light->rect_corner), o = dv(ref);
    dvec3 d = {c.x - o.x, c.y - o.y, c.z - o.z};
    q->z0 = -fabs(ddot(d, dcross(x, y)));
    q->x0 = ddot(d, x);
    q->y0 = ddot(d, y);
    q->x1 = q->x0 + lx;
    q->y1 = q->y0 + ly;
    if (!(q->z0 < 0.0)) {
        return false;
    }
    dvec3 v00 = {q->x0, q->y0, q->z0}, v01 = {q->x0, q->y1, q->z0}, v10 = {q->x1, q->y0, q->z0},
          v11 = {q->x1, q->y1, q->z0};
    dvec3 n0 = dunit(dcross(v00, v10)), n1 = dunit(dcross(v10, v11)), n2 = dunit(dcross(v11, v01)),
          n3 = dunit(dcross(v01, v00));
    double g0 = acos(fmax(-1.0, fmin(1.0, -ddot(n0, n1)))), g1 = acos(fmax(-1.0, fmin(1.0, -ddot(n1, n2))));
    double g2 = acos(fmax(-1.0, fmin(1.0, -ddot(n2, n3)))), g3 = acos(fmax(-1.0, fmin(1.0, -ddot(n3, n0))));
    q->b0 = n0.z;
    q->b1 = n2.z;
    q->k = TWO_PI - g2 - g3;
    q->solid_angle = g0 + g1 - q->k;
    return q->solid_angle >= MIN_SOLID_ANGLE && isfinite(q->solid_angle);
}

/* The point of the rectangle at (u, v) of the parametrisation, as edge fractions (s, t). */
static void spherical_rect_point(const spherical_rect *q, double u, double v, double *s, double *t)
{
    double au = u * q->solid_angle + q->k;
    double fu = (cos(au) * q->b0 - q->b1) / sin(au);
    double cu = copysign(1.0, fu) / sqrt(fu * fu + q->b0 * q->b0);
    cu = fmax(-1.0, fmin(1.0, cu));
    double xu = -(cu * q->z0) / sqrt(fmax(1e-300, 1.0 - cu * cu));
    xu = fmax(q->x0, fmin(q->x1, isfinite(xu) ? xu : q->x1));
    double dist = sqrt(xu * xu + q->z0 * q->z0);
    double h0 = q->y0 / sqrt(dist * dist + q->y0 * q->y0), h1 = q->y1 / sqrt(dist * dist + q->y1 * q->y1);
    double hv = h0 + v * (h1 - h0), hv2 = hv * hv;
    double yv = hv2 < 1.0 - 1e-12 ? hv * dist / sqrt(1.0 - hv2) : q->y1;
    if (FN_MUTANT(rect_y_uniform)) { /* the second coordinate uniform along the edge, not in h */
        yv = q->y0 + v * (q->y1 - q->y0);
    }
    yv = fmax(q->y0, fmin(q->y1, yv));
    *s = (xu - q->x0) / (q->x1 - q->x0);
    *t = (yv - q->y0) / (q->y1 - q->y0);
}

static float rect_area(const fn_light *light) { return fn_length(fn_cross(light->rect_u, light->rect_v)); }

static fn_rgb rect_power(const fn_light *light) { return fn_rgb_scale(fn_material_exitance(light->material), rect_area(light)); }

static float area_pdf(const fn_light *light, fn_vec3 ref, fn_vec3 p, fn_vec3 n, fn_vec3 wi)
{
    fn_vec3 d = fn_sub(p, ref);
    float cos_l = fabsf(fn_dot(n, wi));
    return cos_l > 0.0f ? fn_dot(d, d) / (cos_l * rect_area(light)) : 0.0f;
}

static float rect_pdf(const fn_light *light, fn_vec3 ref, fn_vec3 p, fn_vec3 n, fn_vec3 wi)
{
    spherical_rect q;
    if (spherical_rect_of(light, ref, &q)) {
        return (float)(1.0 / q.solid_angle);
    }
    return area_pdf(light, ref, p, n, wi);
}

static bool rect_sample(const fn_light *light, fn_vec3 ref, float u1, float u2, fn_light_sample *ls)
{
    spherical_rect q;
    bool by_solid_angle = spherical_rect_of(light, ref, &q);
    double s = u1, t = u2;
    if (by_solid_angle) {
        spherical_rect_point(&q, u1, u2, &s, &t);
    }
    fn_vec3 a = light->rect_corner, b = fn_scale(light->rect_u, (float)s), c = fn_scale(light->rect_v, (float)t);
    ls->p = fn_add(fn_add(a, b), c);
    ls->p_error = fn_scale(fn_add(fn_add(fn_vabs(a), fn_vabs(b)), fn_vabs(c)), fn_gamma(4));
    ls->n = fn_triangle_normal(light->triangle);
    if (!fn_light_area_towards(light, ref, ls)) {
        return false;
    }
    ls->pdf = by_solid_angle ? (float)(1.0 / q.solid_angle) : area_pdf(light, ref, ls->p, ls->n, ls->wi);
    return ls->pdf > 0.0f && isfinite(ls->pdf) && !fn_rgb_is_black(ls->li);
}

/* Whether triangles t1 = (a, b, c) and t2 = (a, c, d), as a quad is split, form a rectangle: the
 * shared diagonal exactly, perpendicular edges and c = b + d - a to float rounding. */
bool fn_light_rectangle_of(const fn_triangle *t1, const fn_triangle *t2, fn_vec3 *corner, fn_vec3 *u, fn_vec3 *v)
{
    fn_vec3 a = t1->v0, b = t1->v1, c = t1->v2, d = t2->v2;
    if (!(t2->v0.x == a.x && t2->v0.y == a.y && t2->v0.z == a.z && t2->v1.x == c.x && t2->v1.y == c.y &&
          t2->v1.z == c.z)) {
        return false;
    }
    fn_vec3 eu = fn_sub(b, a), ev = fn_sub(d, a);
    float lu = fn_length(eu), lv = fn_length(ev);
    if (!(lu > 0.0f && lv > 0.0f) || !isfinite(lu * lv)) {
        return false;
    }
    float scale = fmaxf(fmaxf(fabsf(a.x), fabsf(a.y)), fabsf(a.z)) + lu + lv;
    fn_vec3 off = fn_sub(c, fn_add(b, ev));
    if (!(fabsf(fn_dot(eu, ev)) <= 1e-5f * lu * lv) || !(fn_length(off) <= 1e-5f * scale)) {
        return false;
    }
    *corner = a;
    *u = eu;
    *v = ev;
    return true;
}

const fn_light_ops fn_light_area_rectangle_ops = {
    .name = "area-rectangle", .power = rect_power, .sample = rect_sample, .pdf = rect_pdf};
