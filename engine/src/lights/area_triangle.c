/* Emissive triangle: a point uniform by area (the square-root warp), converted to solid angle by
 * d^2 / |cos theta'|. */
#include "light_impl.h"
#include "fn_sampling.h"
#include "geometry/float_error.h"

static fn_rgb triangle_power(const fn_light *light)
{
    float area = fn_triangle_area(light->triangle);
    return fn_rgb_scale(fn_material_exitance(light->material), area);
}

static float triangle_pdf(const fn_light *light, fn_vec3 ref, fn_vec3 p, fn_vec3 n, fn_vec3 wi)
{
    return fn_light_area_pdf(ref, p, n, wi, fn_triangle_area(light->triangle));
}

static bool triangle_sample(const fn_light *light, fn_vec3 ref, float u1, float u2, fn_light_sample *ls)
{
    const fn_triangle *t = light->triangle;
    float b1, b2;
    fn_sample_uniform_triangle(u1, u2, &b1, &b2);
    float b0 = 1.0f - b1 - b2;
    fn_vec3 a = fn_scale(t->v0, b0), b = fn_scale(t->v1, b1), c = fn_scale(t->v2, b2);
    ls->p = fn_add(fn_add(a, b), c);
    ls->p_error = fn_scale(fn_add(fn_add(fn_vabs(a), fn_vabs(b)), fn_vabs(c)), fn_gamma(6));
    ls->n = fn_triangle_normal(t);
    if (!fn_light_area_towards(light, ref, ls)) {
        return false;
    }
    ls->pdf = triangle_pdf(light, ref, ls->p, ls->n, ls->wi);
    return ls->pdf > 0.0f && isfinite(ls->pdf) && !fn_rgb_is_black(ls->li);
}

const fn_light_ops fn_light_area_triangle_ops = {
    .name = "area-triangle", .power = triangle_power, .sample = triangle_sample, .pdf = triangle_pdf};
