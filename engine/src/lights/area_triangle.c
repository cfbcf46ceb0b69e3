/* Emissive triangle: a point uniform by area (the square-root warp), converted to solid angle by
 * d^2 / |cos theta'|. */
#include "light_impl.h"
#include "fn_sampling.h"
#include "geometry/float_error.h"
#include "scene/scene_impl.h"

static fn_rgb triangle_power(const fn_light *light, const fn_scene *scene)
{
    float area = fn_triangle_area(&scene->triangles[light->prim]);
    return fn_rgb_scale(fn_material_exitance(fn_scene_prim_material(scene, light->prim)), area);
}

static float triangle_pdf(const fn_light *light, const fn_scene *scene, fn_vec3 ref, fn_vec3 p, fn_vec3 n,
                          fn_vec3 wi)
{
    fn_vec3 d = fn_sub(p, ref);
    float cos_l = fabsf(fn_dot(n, wi));
    float area = fn_triangle_area(&scene->triangles[light->prim]);
    return cos_l > 0.0f ? fn_dot(d, d) / (cos_l * area) : 0.0f;
}

static bool triangle_sample(const fn_light *light, const fn_scene *scene, fn_vec3 ref, float u1, float u2,
                            fn_light_sample *ls)
{
    const fn_triangle *t = &scene->triangles[light->prim];
    float b1, b2;
    fn_sample_uniform_triangle(u1, u2, &b1, &b2);
    float b0 = 1.0f - b1 - b2;
    fn_vec3 a = fn_scale(t->v0, b0), b = fn_scale(t->v1, b1), c = fn_scale(t->v2, b2);
    ls->p = fn_add(fn_add(a, b), c);
    ls->p_error = fn_scale(fn_add(fn_add(fn_vabs(a), fn_vabs(b)), fn_vabs(c)), fn_gamma(6));
    ls->n = fn_triangle_normal(t);
    fn_vec3 d = fn_sub(ls->p, ref);
    float dist2 = fn_dot(d, d);
    if (!(dist2 > 0.0f)) {
        return false;
    }
    ls->dist = sqrtf(dist2);
    ls->wi = fn_scale(d, 1.0f / ls->dist);
    ls->pdf = triangle_pdf(light, scene, ref, ls->p, ls->n, ls->wi);
    ls->li = fn_material_emitted(fn_scene_prim_material(scene, light->prim), ls->n, fn_neg(ls->wi));
    ls->delta = false;
    return ls->pdf > 0.0f && isfinite(ls->pdf) && !fn_rgb_is_black(ls->li);
}

const fn_light_ops fn_light_area_triangle_ops = {"area-triangle", triangle_power, triangle_sample, triangle_pdf};
