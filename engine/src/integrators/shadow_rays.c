/* The shadow-ray test shared by path, direct and the point-light integrators. */
#include "shadow_rays.h"

bool fn_light_sample_unoccluded(const fn_accel *accel, const fn_surface_point *sp, const fn_light_sample *ls,
                                fn_path_counters *counters)
{
    fn_vec3 from = fn_offset_origin(sp, ls->wi);
    fn_ray shadow;
    if (isinf(ls->dist)) {
        shadow = (fn_ray){from, ls->wi, 0.0f, INFINITY};
    } else {
        fn_surface_point light_sp = {ls->p, ls->n, ls->p_error};
        fn_vec3 to = ls->delta ? ls->p : fn_offset_origin(&light_sp, fn_neg(ls->wi));
        shadow = (fn_ray){from, fn_sub(to, from), 0.0f, 1.0f - FN_SHADOW_EPSILON};
    }
    counters->rays++;
    return !fn_accel_any_hit(accel, &shadow);
}
