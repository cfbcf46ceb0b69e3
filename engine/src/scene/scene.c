/* The scene: primitives in scene order, materials, camera, settings and the emitter distribution. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fn_sampling.h"
#include "geometry/float_error.h"
#include "scene_impl.h"

fn_status fn_scene_create(fn_context *ctx, fn_scene **out)
{
    *out = NULL;
    fn_scene *s = calloc(1, sizeof *s);
    if (!s) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory creating a scene");
    }
    s->ctx = ctx;
    s->settings.spp = 16;
    s->settings.max_depth = 64;
    s->settings.seed = 0;
    strcpy(s->settings.integrator, "path");
    strcpy(s->settings.accelerator, "bvh");
    *out = s;
    return FN_OK;
}

void fn_scene_release(fn_scene *s)
{
    if (!s) {
        return;
    }
    for (uint32_t i = 0; i < s->nmaterials; ++i) {
        fn_material_release(s->materials[i]);
    }
    free(s->materials);
    free(s->triangles);
    free(s->triangle_material);
    free(s->spheres);
    free(s->sphere_material);
    for (uint32_t i = 0; i < s->nsurfaces; ++i) {
        fn_implicit_release(s->implicits[i]);
    }
    free(s->implicits);
    free(s->surfaces);
    free(s->surface_material);
    free(s->emitters);
    free(s->emitter_cdf);
    free(s->path);
    free(s);
}

/* Grows an array of elements of the given size to hold one more; false if out of memory. */
static bool grow(void **array, uint32_t *cap, uint32_t count, size_t elem)
{
    if (count < *cap) {
        return true;
    }
    if (*cap > UINT32_MAX / 2) {
        return false;
    }
    uint32_t new_cap = *cap ? *cap * 2 : 64;
    void *p = realloc(*array, (size_t)new_cap * elem);
    if (!p) {
        return false;
    }
    *array = p;
    *cap = new_cap;
    return true;
}

fn_status fn_scene_add_material(fn_scene *s, fn_material *m, uint32_t *id)
{
    if (!grow((void **)&s->materials, &s->cap_materials, s->nmaterials, sizeof *s->materials)) {
        fn_material_release(m);
        return fn_fail(s->ctx, FN_ERROR_MEMORY, "out of memory adding a material");
    }
    s->materials[s->nmaterials] = m;
    *id = s->nmaterials++;
    return FN_OK;
}

fn_status fn_scene_add_triangle(fn_scene *s, const fn_triangle *tri, uint32_t material)
{
    if (material >= s->nmaterials) {
        return fn_fail(s->ctx, FN_ERROR_INPUT, "triangle refers to material %u of %u", material, s->nmaterials);
    }
    uint32_t cap = s->cap_triangles;
    if (!grow((void **)&s->triangles, &cap, s->ntriangles, sizeof *s->triangles) ||
        !grow((void **)&s->triangle_material, &s->cap_triangles, s->ntriangles, sizeof *s->triangle_material)) {
        return fn_fail(s->ctx, FN_ERROR_MEMORY, "out of memory adding triangle %u", s->ntriangles);
    }
    s->triangles[s->ntriangles] = *tri;
    s->triangle_material[s->ntriangles] = material;
    s->ntriangles++;
    return FN_OK;
}

fn_status fn_scene_add_sphere(fn_scene *s, const fn_sphere *sp, uint32_t material)
{
    if (material >= s->nmaterials) {
        return fn_fail(s->ctx, FN_ERROR_INPUT, "sphere refers to material %u of %u", material, s->nmaterials);
    }
    uint32_t cap = s->cap_spheres;
    if (!grow((void **)&s->spheres, &cap, s->nspheres, sizeof *s->spheres) ||
        !grow((void **)&s->sphere_material, &s->cap_spheres, s->nspheres, sizeof *s->sphere_material)) {
        return fn_fail(s->ctx, FN_ERROR_MEMORY, "out of memory adding sphere %u", s->nspheres);
    }
    s->spheres[s->nspheres] = *sp;
    s->sphere_material[s->nspheres] = material;
    s->nspheres++;
    return FN_OK;
}

fn_status fn_scene_add_implicit(fn_scene *s, fn_implicit *solid, uint32_t material)
{
    if (material >= s->nmaterials) {
        fn_implicit_release(solid);
        return fn_fail(s->ctx, FN_ERROR_INPUT, "implicit surface refers to material %u of %u", material, s->nmaterials);
    }
    if (fn_material_is_emissive(s->materials[material])) {
        fn_implicit_release(solid);
        return fn_fail(s->ctx, FN_ERROR_INPUT, "implicit surfaces cannot emit (they are not sampled as lights)");
    }
    uint32_t cap = s->cap_surfaces, cap2 = s->cap_surfaces;
    if (!grow((void **)&s->implicits, &cap, s->nsurfaces, sizeof *s->implicits) ||
        !grow((void **)&s->surfaces, &cap2, s->nsurfaces, sizeof *s->surfaces) ||
        !grow((void **)&s->surface_material, &s->cap_surfaces, s->nsurfaces, sizeof *s->surface_material)) {
        fn_implicit_release(solid);
        return fn_fail(s->ctx, FN_ERROR_MEMORY, "out of memory adding surface %u", s->nsurfaces);
    }
    s->implicits[s->nsurfaces] = solid;
    s->surfaces[s->nsurfaces] = fn_implicit_surface(solid);
    s->surface_material[s->nsurfaces] = material;
    s->nsurfaces++;
    return FN_OK;
}

void fn_scene_set_camera(fn_scene *s, const fn_camera *cam)
{
    s->camera = *cam;
    s->has_camera = true;
}

fn_scene_settings *fn_scene_settings_of(fn_scene *s) { return &s->settings; }
const fn_scene_settings *fn_scene_settings_get(const fn_scene *s) { return &s->settings; }
const fn_prims *fn_scene_prims(const fn_scene *s) { return &s->prims; }
const fn_camera *fn_scene_camera(const fn_scene *s) { return &s->camera; }
const char *fn_scene_hash(const fn_scene *s) { return s->hash; }
const char *fn_scene_path(const fn_scene *s) { return s->path ? s->path : ""; }

fn_status fn_scene_set_source(fn_scene *s, const char *path, const char *hash)
{
    free(s->path);
    s->path = strdup(path);
    if (!s->path) {
        return fn_fail(s->ctx, FN_ERROR_MEMORY, "out of memory");
    }
    snprintf(s->hash, sizeof s->hash, "%s", hash);
    return FN_OK;
}

const fn_material *fn_scene_prim_material(const fn_scene *s, uint32_t prim)
{
    uint32_t id = prim < s->ntriangles ? s->triangle_material[prim]
                  : (prim - s->ntriangles < s->nspheres ? s->sphere_material[prim - s->ntriangles]
                                                        : s->surface_material[prim - s->ntriangles - s->nspheres]);
    return s->materials[id];
}

static double prim_area(const fn_scene *s, uint32_t prim)
{
    if (prim < s->ntriangles) {
        return fn_triangle_area(&s->triangles[prim]);
    }
    double r = s->spheres[prim - s->ntriangles].radius;
    return 4.0 * 3.14159265358979323846 * r * r;
}

fn_status fn_scene_commit(fn_scene *s)
{
    if (s->committed) {
        return fn_fail(s->ctx, FN_ERROR_INPUT, "scene is already committed");
    }
    if (!s->has_camera) {
        return fn_fail(s->ctx, FN_ERROR_INPUT, "scene has no camera");
    }
    s->prims = (fn_prims){s->triangles, s->ntriangles, s->spheres, s->nspheres, s->surfaces, s->nsurfaces};
    uint32_t n = fn_prims_count(&s->prims);
    uint32_t count = 0;
    for (uint32_t i = 0; i < n; ++i) {
        count += fn_material_is_emissive(fn_scene_prim_material(s, i));
    }
    if (count > 0) {
        s->emitters = malloc(count * sizeof *s->emitters);
        s->emitter_cdf = malloc(count * sizeof *s->emitter_cdf);
        if (!s->emitters || !s->emitter_cdf) {
            return fn_fail(s->ctx, FN_ERROR_MEMORY, "out of memory listing %u emitters", count);
        }
        double total = 0.0;
        for (uint32_t i = 0, k = 0; i < n; ++i) {
            if (fn_material_is_emissive(fn_scene_prim_material(s, i))) {
                total += prim_area(s, i);
                s->emitters[k] = i;
                s->emitter_cdf[k] = total;
                k++;
            }
        }
        for (uint32_t k = 0; k < count; ++k) {
            s->emitter_cdf[k] /= total;
        }
        s->emitter_cdf[count - 1] = 1.0;
        s->nemitters = count;
        s->emitter_area = (float)total;
    }
    s->committed = true;
    return FN_OK;
}

uint32_t fn_scene_emitter_count(const fn_scene *s) { return s->nemitters; }
float fn_scene_emitter_area(const fn_scene *s) { return s->emitter_area; }

bool fn_scene_sample_emitter(const fn_scene *s, float u0, float u1, float u2, fn_light_sample *ls)
{
    if (s->nemitters == 0) {
        return false;
    }
    /* First cdf entry >= u0; by area, so every point of every emitter has density 1 / total area. */
    uint32_t lo = 0, hi = s->nemitters - 1;
    while (lo < hi) {
        uint32_t mid = lo + (hi - lo) / 2;
        if (s->emitter_cdf[mid] < (double)u0) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    uint32_t prim = s->emitters[lo];
    if (prim < s->ntriangles) {
        const fn_triangle *t = &s->triangles[prim];
        float b1, b2;
        fn_sample_uniform_triangle(u1, u2, &b1, &b2);
        float b0 = 1.0f - b1 - b2;
        fn_vec3 a = fn_scale(t->v0, b0), b = fn_scale(t->v1, b1), c = fn_scale(t->v2, b2);
        ls->p = fn_add(fn_add(a, b), c);
        ls->p_error = fn_scale(fn_add(fn_add(fn_vabs(a), fn_vabs(b)), fn_vabs(c)), fn_gamma(6));
        ls->n = fn_triangle_normal(t);
    } else {
        const fn_sphere *sp = &s->spheres[prim - s->ntriangles];
        ls->n = fn_sample_uniform_sphere(u1, u2);
        ls->p = fn_add(sp->centre, fn_scale(ls->n, sp->radius));
        ls->p_error = fn_scale(fn_add(fn_vabs(ls->p), fn_vabs(sp->centre)), fn_gamma(5));
    }
    ls->prim = prim;
    ls->pdf_area = 1.0f / s->emitter_area;
    return true;
}
