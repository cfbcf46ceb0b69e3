/* Emissive sphere: from outside, a direction uniform in the cone the sphere subtends (pdf
 * 1 / (2 pi (1 - cos theta_max))), and the point where it meets the sphere found from the angles
 * rather than by a ray, so that grazing directions still land on the sphere (pbrt-v4, 6.2.4).
 * From inside, a point uniform by area converted to solid angle. */
#include "light_impl.h"
#include "fn_sampling.h"
#include "geometry/float_error.h"
#include "scene/scene_impl.h"

static fn_rgb sphere_power(const fn_light *light, const fn_scene *scene)
{
    float r = scene->spheres[light->prim - scene->ntriangles].radius;
    return fn_rgb_scale(fn_material_exitance(fn_scene_prim_material(scene, light->prim)), 4.0f * FN_PI * r * r);
}

/* 1 - cos theta_max of the cone seen from a point at squared distance dist2 from the centre, or a
 * negative value when the point is inside or on the sphere. A receiver on the sphere itself (the
 * inside of a furnace) can round to just outside, where the cone would be a hemisphere facing the
 * wrong way; area sampling is valid from anywhere, so within a margin of the surface it is used. */
static float one_minus_cos_max(float r, float dist2)
{
    float sin2 = r * r / dist2;
    if (!(sin2 < 1.0f - 1e-3f)) {
        return -1.0f;
    }
    /* written as sin^2 / (1 + cos) to keep small cones exact */
    return sin2 / (1.0f + sqrtf(1.0f - sin2));
}

static float sphere_pdf(const fn_light *light, const fn_scene *scene, fn_vec3 ref, fn_vec3 p, fn_vec3 n,
                        fn_vec3 wi)
{
    const fn_sphere *s = &scene->spheres[light->prim - scene->ntriangles];
    fn_vec3 dc = fn_sub(s->centre, ref);
    float omc = one_minus_cos_max(s->radius, fn_dot(dc, dc));
    if (omc > 0.0f) {
        return 1.0f / (2.0f * FN_PI * omc);
    }
    fn_vec3 d = fn_sub(p, ref);
    float cos_l = fabsf(fn_dot(n, wi));
    return cos_l > 0.0f ? fn_dot(d, d) / (cos_l * 4.0f * FN_PI * s->radius * s->radius) : 0.0f;
}

static bool sphere_sample(const fn_light *light, const fn_scene *scene, fn_vec3 ref, float u1, float u2,
                          fn_light_sample *ls)
{
    const fn_sphere *s = &scene->spheres[light->prim - scene->ntriangles];
    fn_vec3 dc = fn_sub(s->centre, ref);
    float dist2_c = fn_dot(dc, dc);
    float omc = one_minus_cos_max(s->radius, dist2_c);
    if (omc > 0.0f) {
        float dist_c = sqrtf(dist2_c);
        float sin2_max = s->radius * s->radius / dist2_c, sin_max = sqrtf(sin2_max);
        float one_minus_cos = u1 * omc, cos_t = 1.0f - one_minus_cos;
        float sin2_t = one_minus_cos * (2.0f - one_minus_cos);
        /* angle alpha at the centre between the axis back to ref and the sampled point */
        float cos_a = sin2_t / sin_max + cos_t * sqrtf(fmaxf(0.0f, 1.0f - sin2_t / sin2_max));
        float sin_a = sqrtf(fmaxf(0.0f, 1.0f - cos_a * cos_a));
        float phi = 2.0f * FN_PI * u2;
        fn_vec3 axis = fn_scale(dc, 1.0f / dist_c);
        fn_vec3 local = fn_v3(sin_a * cosf(phi), sin_a * sinf(phi), cos_a);
        ls->n = fn_normalize(fn_local_to_world(local, fn_neg(axis)));
        ls->pdf = 1.0f / (2.0f * FN_PI * omc);
    } else {
        ls->n = fn_sample_uniform_sphere(u1, u2);
    }
    ls->p = fn_add(s->centre, fn_scale(ls->n, s->radius));
    ls->p_error = fn_scale(fn_add(fn_vabs(ls->p), fn_vabs(s->centre)), fn_gamma(5));
    fn_vec3 d = fn_sub(ls->p, ref);
    float dist2 = fn_dot(d, d);
    if (!(dist2 > 0.0f)) {
        return false;
    }
    ls->dist = sqrtf(dist2);
    ls->wi = fn_scale(d, 1.0f / ls->dist);
    if (!(omc > 0.0f)) {
        ls->pdf = sphere_pdf(light, scene, ref, ls->p, ls->n, ls->wi);
    }
    ls->li = fn_material_emitted(fn_scene_prim_material(scene, light->prim), ls->n, fn_neg(ls->wi));
    ls->delta = false;
    return ls->pdf > 0.0f && isfinite(ls->pdf) && !fn_rgb_is_black(ls->li);
}

const fn_light_ops fn_light_area_sphere_ops = {"area-sphere", sphere_power, sphere_sample, sphere_pdf};
