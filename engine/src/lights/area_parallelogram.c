/* Two emissive triangles that tile a parallelogram (a quad's two halves), sampled as one light: the
 * point corner + u1 edge1 + u2 edge2, uniform by area, converted to solid angle by d^2 / |cos theta'|.
 * Sampled as two triangles, a light choice and a square-root warp would scatter a stratified
 * sampler's 2D points over both halves; this way a (0, 2)-net stays a net on the light, which is how
 * Cycles samples its rectangular lights (docs/integrators.md). */
#include "light_impl.h"
#include "fn_mutant.h"
#include "geometry/float_error.h"

static fn_rgb parallelogram_power(const fn_light *light)
{
    return fn_rgb_scale(fn_material_exitance(light->material), light->quad.area);
}

static float parallelogram_pdf(const fn_light *light, fn_vec3 ref, fn_vec3 p, fn_vec3 n, fn_vec3 wi)
{
    /* the mutant takes one half's area for the whole light's */
    float area = FN_MUTANT(parallelogram_half_area) ? 0.5f * light->quad.area : light->quad.area;
    return fn_light_area_pdf(ref, p, n, wi, area);
}

static bool parallelogram_sample(const fn_light *light, fn_vec3 ref, float u1, float u2, fn_light_sample *ls)
{
    const fn_light_quad *q = &light->quad;
    fn_vec3 a = fn_scale(q->edge1, u1), b = fn_scale(q->edge2, u2);
    ls->p = fn_add(fn_add(q->corner, a), b);
    ls->p_error = fn_scale(fn_add(fn_add(fn_vabs(q->corner), fn_vabs(a)), fn_vabs(b)), fn_gamma(4));
    ls->n = q->normal;
    if (!fn_light_area_towards(light, ref, ls)) {
        return false;
    }
    ls->pdf = parallelogram_pdf(light, ref, ls->p, ls->n, ls->wi);
    return ls->pdf > 0.0f && isfinite(ls->pdf) && !fn_rgb_is_black(ls->li);
}

const fn_light_ops fn_light_area_parallelogram_ops = {.name = "area-parallelogram",
                                                      .power = parallelogram_power,
                                                      .sample = parallelogram_sample,
                                                      .pdf = parallelogram_pdf};

static bool same_point(fn_vec3 a, fn_vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

/* Whether a and b are both vertices of t; if so, t's third vertex. */
static bool third_vertex(const fn_triangle *t, fn_vec3 a, fn_vec3 b, fn_vec3 *third)
{
    const fn_vec3 v[3] = {t->v0, t->v1, t->v2};
    for (int k = 0; k < 3; ++k) {
        fn_vec3 p = v[(k + 1) % 3], q = v[(k + 2) % 3];
        bool same = (same_point(p, a) && same_point(q, b)) || (same_point(p, b) && same_point(q, a));
        if (same) {
            *third = v[k];
            return true;
        }
    }
    return false;
}

/* Exactly: float sums are exact in double, so p + q == r + s holds only for a true parallelogram. */
static bool sums_equal(fn_vec3 p, fn_vec3 q, fn_vec3 r, fn_vec3 s)
{
    return (double)p.x + q.x == (double)r.x + s.x && (double)p.y + q.y == (double)r.y + s.y &&
           (double)p.z + q.z == (double)r.z + s.z;
}

bool fn_light_quad_from_triangles(const fn_triangle *t, const fn_triangle *u, fn_light_quad *quad)
{
    const fn_vec3 v[3] = {t->v0, t->v1, t->v2};
    for (int k = 0; k < 3; ++k) {
        /* the shared edge must be the diagonal: t's vertex k and u's third vertex on either side */
        fn_vec3 r = v[k], p = v[(k + 1) % 3], q = v[(k + 2) % 3], s;
        if (!third_vertex(u, p, q, &s) || !sums_equal(p, q, r, s)) {
            continue;
        }
        fn_vec3 nt = fn_triangle_normal(t), nu = fn_triangle_normal(u);
        float area = fn_triangle_area(t) + fn_triangle_area(u);
        /* both halves facing the same way, neither degenerate */
        if (!(fn_dot(nt, nu) > 0.0f) || !(area > 0.0f) || !isfinite(area)) {
            return false;
        }
        *quad = (fn_light_quad){.corner = r, .edge1 = fn_sub(p, r), .edge2 = fn_sub(q, r), .normal = nt, .area = area};
        return true;
    }
    return false;
}
