/* What the kinds of light share: the intensity of point and spot lights, and the last step of an
 * area light's sample and the pdf of sampling one by area. */
#include "light_impl.h"

fn_rgb fn_light_intensity(const fn_light_desc *light, fn_vec3 w)
{
    switch (light->kind) {
    case FN_LIGHT_POINT:
        return fn_light_point_intensity(light, w);
    case FN_LIGHT_SPOT:
        return fn_light_spot_intensity(light, w);
    default:
        return fn_rgb3(0.0f, 0.0f, 0.0f);
    }
}

float fn_light_area_pdf(fn_vec3 ref, fn_vec3 p, fn_vec3 n, fn_vec3 wi, float area)
{
    fn_vec3 d = fn_sub(p, ref);
    float cos_l = fabsf(fn_dot(n, wi));
    return cos_l > 0.0f ? fn_dot(d, d) / (cos_l * area) : 0.0f;
}

bool fn_light_area_towards(const fn_light *light, fn_vec3 ref, fn_light_sample *ls)
{
    fn_vec3 d = fn_sub(ls->p, ref);
    float dist2 = fn_dot(d, d);
    if (!(dist2 > 0.0f)) {
        return false;
    }
    ls->dist = sqrtf(dist2);
    ls->wi = fn_scale(d, 1.0f / ls->dist);
    ls->li = fn_material_emitted(light->material, ls->n, fn_neg(ls->wi));
    ls->delta = false;
    return true;
}
