/* The Blender exporter: a self-contained Python script (the scene as data, then the builder in
 * blender_builder.py) that rebuilds the scene and renders it with Cycles. Conversions in
 * docs/references.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "export_impl.h"
#include "fn_mutant.h"

static bool positive_rgb(json_t *rgb)
{
    double v[3];
    if (!json_is_array(rgb)) {
        return false;
    }
    hn_export_vec3(rgb, v);
    return fmax(v[0], fmax(v[1], v[2])) > 0.0;
}

static bool inside_sphere(const double p[3], const double c[3], double r)
{
    double d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    return d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < r * r;
}

/* Whether a ray can start inside the sphere: the camera, a light or another shape is in it. Cycles
 * 3.4's exact point spheres cannot be hit from inside, so those become meshes. */
static bool sphere_seen_from_inside(json_t *root, json_t *sphere)
{
    double c[3], p[3], r = json_number_value(json_object_get(sphere, "radius"));
    hn_export_vec3(json_object_get(sphere, "centre"), c);
    hn_export_vec3(json_object_get(json_object_get(root, "camera"), "eye"), p);
    if (inside_sphere(p, c, r)) {
        return true;
    }
    size_t k, i;
    json_t *x, *v;
    json_array_foreach(json_object_get(root, "lights"), k, x) {
        json_t *pos = json_object_get(x, "position");
        if (pos) {
            hn_export_vec3(pos, p);
            if (inside_sphere(p, c, r)) {
                return true;
            }
        }
    }
    json_array_foreach(json_object_get(root, "shapes"), k, x) {
        if (x == sphere) {
            continue;
        }
        json_t *centre = json_object_get(x, "centre");
        if (centre) {
            hn_export_vec3(centre, p);
            if (inside_sphere(p, c, r)) {
                return true;
            }
        }
        json_array_foreach(json_object_get(x, "vertices"), i, v) {
            hn_export_vec3(v, p);
            if (inside_sphere(p, c, r)) {
                return true;
            }
        }
    }
    return false;
}

/* Refuses what Cycles cannot express; marks the quads that become area lights. */
static fn_status check_and_mark(fn_context *ctx, const export_scene *es, double environment[3])
{
    json_t *materials = json_object_get(es->root, "materials");
    const char *name;
    json_t *m;
    json_object_foreach(materials, name, m) {
        const char *type = json_string_value(json_object_get(m, "type"));
        if (strcmp(type, "phong") == 0) {
            return fn_fail(ctx, FN_ERROR_INPUT,
                           "%s: materials.%s: Blinn-Phong (phong) has no Cycles equivalent; the Blender exporter "
                           "cannot express it", es->path, name);
        }
        if ((strcmp(type, "conductor") == 0 || strcmp(type, "rough-dielectric") == 0) &&
            json_is_true(json_object_get(m, "height_correlated"))) {
            return fn_fail(ctx, FN_ERROR_INPUT,
                           "%s: materials.%s.height_correlated: Cycles 3.4's GGX masking is uncorrelated, G1(wo) "
                           "G1(wi); the Blender exporter cannot express height-correlated masking",
                           es->path, name);
        }
        if (strcmp(type, "rough-dielectric") == 0 && json_is_true(json_object_get(m, "microfacet_fresnel"))) {
            return fn_fail(ctx, FN_ERROR_INPUT,
                           "%s: materials.%s.microfacet_fresnel: Cycles 3.4's Glass BSDF takes the Fresnel term at "
                           "the shading normal, not at each microfacet; the Blender exporter cannot express it",
                           es->path, name);
        }
    }
    size_t k;
    json_t *shape;
    json_array_foreach(json_object_get(es->root, "shapes"), k, shape) {
        json_t *mat = json_object_get(materials, json_string_value(json_object_get(shape, "material")));
        double v0[3], a[3], b[3];
        if (strcmp(json_string_value(json_object_get(shape, "type")), "sphere") == 0 &&
            sphere_seen_from_inside(es->root, shape)) {
            json_object_set_new(shape, "seen_from_inside", json_true());
        }
        /* Cycles 3.4's light sampling of emissive meshes is biased low (shared notes): a one-sided
         * rectangular emitter becomes an area light. */
        if (strcmp(json_string_value(json_object_get(shape, "type")), "quad") == 0 &&
            strcmp(json_string_value(json_object_get(mat, "type")), "emission") == 0 &&
            !json_is_true(json_object_get(mat, "two_sided")) && positive_rgb(json_object_get(mat, "radiance")) &&
            hn_export_quad_rectangle(json_object_get(shape, "quad_vertices"), v0, a, b)) {
            json_object_set_new(shape, "area_light", json_true());
            json_object_set(shape, "vertices", json_object_get(shape, "quad_vertices"));
        }
    }
    environment[0] = environment[1] = environment[2] = 0.0;
    json_array_foreach(json_object_get(es->root, "lights"), k, shape) {
        const char *type = json_string_value(json_object_get(shape, "type"));
        if (strcmp(type, "environment") == 0) {
            double r[3];
            hn_export_vec3(json_object_get(shape, "radiance"), r);
            for (int i = 0; i < 3; i++) {
                environment[i] += r[i];
            }
        } else if (strcmp(type, "point") != 0 && strcmp(type, "spot") != 0) {
            return fn_fail(ctx, FN_ERROR_INPUT, "%s: lights[%zu]: the Blender exporter cannot express a '%s' light",
                           es->path, k, type);
        }
    }
    return FN_OK;
}

/* Cycles' units, worked out here (not in the builder) so that unit tests pin them and mutants can
 * break them (docs/references.md; measured in the shared notes):
 *   a point or spot light of power P radiates I = P / (4 pi) W/sr, so P = 4 pi I;
 *   an area light of power P has radiance L = P / (4 A) (not P / (pi A)), so P = 4 A L;
 *   an emission shader gives radiance Strength x Color: Strength = the largest channel;
 *   the camera's angle is the vertical field of view in radians (sensor_fit VERTICAL).
 * Light and emission colours are the value over its largest channel, as Cycles takes them. */
#define CYCLES_PI 3.14159265358979323846

/* {"<strength_key>": s x peak, "color": rgb / peak}, peak the largest channel (0: black). */
static json_t *split_colour(json_t *rgb, const char *strength_key, double s)
{
    double c[3];
    hn_export_vec3(rgb, c);
    double peak = fmax(c[0], fmax(c[1], c[2]));
    json_t *colour = peak > 0.0 ? json_pack("[f,f,f]", c[0] / peak, c[1] / peak, c[2] / peak)
                                : json_pack("[f,f,f]", 0.0, 0.0, 0.0);
    return json_pack("{s:f, s:o}", strength_key, s * peak, "color", colour);
}

static double length3(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

static void add_cycles_values(const export_scene *es)
{
    json_t *root = es->root, *cam = json_object_get(root, "camera");
    double fov = json_number_value(json_object_get(cam, "fov"));
    double angle = fov * (CYCLES_PI / 180.0);
    if (FN_MUTANT(export_cycles_half_fov)) angle *= 0.5;
    json_object_set_new(cam, "cycles", json_pack("{s:f}", "angle", angle));
    size_t k;
    json_t *l;
    json_array_foreach(json_object_get(root, "lights"), k, l) {
        if (json_object_get(l, "intensity")) {
            double watts_per_watt_sr = FN_MUTANT(export_point_power_as_intensity) ? 1.0 : 4.0 * CYCLES_PI;
            json_object_set_new(l, "cycles", split_colour(json_object_get(l, "intensity"), "energy", watts_per_watt_sr));
        }
    }
    json_t *materials = json_object_get(root, "materials");
    json_array_foreach(json_object_get(root, "shapes"), k, l) {
        if (!json_is_true(json_object_get(l, "area_light"))) {
            continue;
        }
        double v0[3], a[3], b[3];
        hn_export_quad_rectangle(json_object_get(l, "quad_vertices"), v0, a, b);
        double la = length3(a), lb = length3(b);
        json_t *m = json_object_get(materials, json_string_value(json_object_get(l, "material")));
        json_t *light = split_colour(json_object_get(m, "radiance"), "energy", 1.0);
        double peak = json_number_value(json_object_get(light, "energy"));
        double energy = FN_MUTANT(export_area_pi) ? peak * CYCLES_PI * la * lb : peak * 4.0 * la * lb;
        json_object_set_new(light, "energy", json_real(energy));
        json_object_set_new(light, "size", json_real(la));
        json_object_set_new(light, "size_y", json_real(lb));
        json_object_set_new(l, "cycles", light);
    }
    const char *name;
    json_t *m;
    json_object_foreach(materials, name, m) {
        json_t *e = json_object_get(m, json_object_get(m, "radiance") ? "radiance" : "emission");
        if (e) {
            json_object_set_new(m, "cycles_emission", split_colour(e, "strength", 1.0));
        }
    }
}

static fn_status write_blender(fn_context *ctx, const export_scene *es, FILE *out)
{
    double env[3] = {0.0, 0.0, 0.0};
    fn_status st = check_and_mark(ctx, es, env);
    if (st != FN_OK) {
        return st;
    }
    add_cycles_values(es);
    char *data = json_dumps(es->root, JSON_COMPACT | JSON_REAL_PRECISION(17) | JSON_SORT_KEYS);
    if (!data) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "export: out of memory");
    }
    fprintf(out,
            "# Blender %s script written by furnace %s (furnace export --to blender) from\n"
            "# %s (scene SHA-256 %s).\n"
            "# Render: blender -b --factory-startup -P THIS.py -- OUT.exr [--spp N] [--seed S] [--threads T]\n"
            "true, false, null = True, False, None\n"
            "SCENE = %s\n"
            "EXPORT = {\"width\": %u, \"height\": %u, \"spp\": %u, \"seed\": %llu, \"threads\": %u,\n"
            "          \"diagonal\": %.17g, \"environment\": [%.17g, %.17g, %.17g], \"scene_sha256\": \"%s\"}\n",
            "3.4", fn_version(), es->path, es->hash, data, es->width, es->height, es->spp,
            (unsigned long long)es->seed, es->threads, es->diagonal, env[0], env[1], env[2], es->hash);
    free(data);
    fputs(hn_blender_builder_py, out);
    return FN_OK;
}

const hn_exporter hn_exporter_blender = {
    .name = "blender",
    .extension = "py",
    .write = write_blender,
};
