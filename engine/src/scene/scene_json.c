/* The JSON scene loader (format 1, docs/scene-format.md). Every error names the file and the line
 * and column (for malformed JSON) or the field path (for everything else). */
#include <errno.h>
#include <jansson.h>
#include <libgen.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fn_hash.h"
#include "fn_json.h"
#include "scene_impl.h"
#include "scene_json_shapes.h"

#define FN_SCENE_FORMAT 1
#define FN_SCENE_MAX_BYTES (256u << 20)

typedef struct loader {
    fn_context *ctx;
    fn_json_reader rd; /* names the scene file in every message */
    fn_scene *scene;
    const char *file;
    char dir[4096];
    json_t *material_names; /* name -> material id */
} loader;

static fn_status bad(loader *ld, const char *field, const char *fmt, const char *detail)
{
    return fn_json_fail(&ld->rd, field, NULL, "%s%s", fmt, detail ? detail : "");
}

static fn_status get_vec3(loader *ld, json_t *obj, const char *field, const char *key, fn_vec3 *out)
{
    double t[3];
    fn_status st = fn_json_triple(&ld->rd, obj, field, key, true, t);
    if (st == FN_OK) {
        *out = fn_v3((float)t[0], (float)t[1], (float)t[2]);
    }
    return st;
}

static fn_status get_rgb(loader *ld, json_t *obj, const char *field, const char *key, bool required, fn_rgb *out)
{
    double t[3] = {NAN, NAN, NAN};
    fn_status st = fn_json_triple(&ld->rd, obj, field, key, required, t);
    if (st == FN_OK && !isnan(t[0])) {
        *out = fn_rgb3((float)t[0], (float)t[1], (float)t[2]);
    }
    return st;
}

static fn_status parse_camera(loader *ld, json_t *root)
{
    static const char *const keys[] = {"eye", "target", "up", "fov", "width", "height", NULL};
    json_t *cam = NULL;
    fn_status st = fn_json_object(&ld->rd, root, "", "camera", true, &cam);
    if (st == FN_OK) st = fn_json_check_keys(&ld->rd, cam, "camera", keys);
    fn_vec3 eye, target, up = fn_v3(0.0f, 1.0f, 0.0f);
    double fov = 0.0;
    uint64_t width = 256, height = 256;
    if (st == FN_OK) st = get_vec3(ld, cam, "camera", "eye", &eye);
    if (st == FN_OK) st = get_vec3(ld, cam, "camera", "target", &target);
    if (st == FN_OK && json_object_get(cam, "up")) st = get_vec3(ld, cam, "camera", "up", &up);
    if (st == FN_OK) st = fn_json_number(&ld->rd, cam, "camera", "fov", true, &fov);
    if (st == FN_OK) st = fn_json_count(&ld->rd, cam, "camera", "width", false, 1, 65536, &width);
    if (st == FN_OK) st = fn_json_count(&ld->rd, cam, "camera", "height", false, 1, 65536, &height);
    if (st != FN_OK) {
        return st;
    }
    fn_camera c;
    if (fn_camera_init(ld->ctx, &c, eye, target, up, (float)fov, (uint32_t)width, (uint32_t)height) != FN_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", fn_context_error(ld->ctx));
        return fn_fail(ld->ctx, FN_ERROR_INPUT, "%s: %s", ld->file, msg);
    }
    fn_scene_set_camera(ld->scene, &c);
    return FN_OK;
}

/* A texture given in place of a colour: {"type": "checker", "scale": s, "colors": [a, b]} or
 * {"type": "image", "file": "path relative to the scene"}. The scene owns it. */
static fn_status parse_texture(loader *ld, json_t *t, const char *field, const fn_texture **out)
{
    const fn_json_reader *rd = &ld->rd;
    const char *type = NULL;
    fn_status st = fn_json_string(rd, t, field, "type", true, &type);
    if (st != FN_OK) {
        return st;
    }
    fn_texture_desc desc = {0};
    char path[8192], sub[700];
    if (strcmp(type, "checker") == 0) {
        static const char *const keys[] = {"type", "scale", "colors", NULL};
        st = fn_json_check_keys(rd, t, field, keys);
        double scale = 1.0;
        if (st == FN_OK) st = fn_json_positive(rd, t, field, "scale", false, &scale);
        json_t *colors = json_object_get(t, "colors");
        fn_json_path(sub, sizeof sub, field, "colors");
        if (st == FN_OK && (!json_is_array(colors) || json_array_size(colors) != 2)) {
            st = bad(ld, sub, colors ? "expected an array of 2 colours" : "missing", NULL);
        }
        for (size_t i = 0; st == FN_OK && i < 2; ++i) {
            double c[3];
            char el[720];
            snprintf(el, sizeof el, "%s[%zu]", sub, i);
            st = fn_json_triple(rd, json_array_get(colors, i), el, NULL, true, c);
            desc.colors[i] = fn_rgb3((float)c[0], (float)c[1], (float)c[2]);
        }
        desc.kind = FN_TEXTURE_CHECKER;
        desc.scale = (float)scale;
    } else if (strcmp(type, "image") == 0) {
        static const char *const keys[] = {"type", "file", NULL};
        st = fn_json_check_keys(rd, t, field, keys);
        const char *file = NULL;
        if (st == FN_OK) st = fn_json_string(rd, t, field, "file", true, &file);
        if (st == FN_OK) {
            snprintf(path, sizeof path, "%s%s%s", file[0] == '/' ? "" : ld->dir, file[0] == '/' ? "" : "/", file);
        }
        desc.kind = FN_TEXTURE_IMAGE;
        desc.file = path;
    } else {
        return fn_json_fail(rd, field, "type", "unknown texture type (known: checker, image): %s", type);
    }
    if (st != FN_OK) {
        return st;
    }
    fn_texture *tex;
    if (fn_texture_create(ld->ctx, &desc, &tex) != FN_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", fn_context_error(ld->ctx));
        return fn_fail(ld->ctx, FN_ERROR_INPUT, "%s: %s: %s", ld->file, field, msg);
    }
    *out = tex;
    return fn_scene_add_texture(ld->scene, tex);
}

/* The keys each material type takes (docs/scene-format.md): each is the member of that name in the
 * model's parameters (fn_material.h), so a message about a member names the key too. */
typedef enum material_key_kind {
    KEY_RGB,
    KEY_ALBEDO, /* a colour, or a texture in its place */
    KEY_POSITIVE,
    KEY_BOOL,
} material_key_kind;

typedef struct material_key {
    const char *name;
    material_key_kind kind;
    bool required;
    size_t offset;         /* of the member in fn_material_desc */
    size_t texture_offset; /* KEY_ALBEDO: of the texture that may stand in for it */
} material_key;

#define MATERIAL_KEY(model, member, key_kind, is_required)                                                      \
    {.name = #member, .kind = key_kind, .required = is_required, .offset = offsetof(fn_material_desc, model.member)}
#define ALBEDO_KEY(model)                                                                                       \
    {.name = "albedo", .kind = KEY_ALBEDO, .required = true, .offset = offsetof(fn_material_desc, model.albedo), \
     .texture_offset = offsetof(fn_material_desc, model.albedo_texture)}
#define MATERIAL_MAX_KEYS 4

static const struct material_type {
    const char *type;
    material_key keys[MATERIAL_MAX_KEYS + 1]; /* up to the first without a name */
} material_types[] = {
    {"diffuse",
     {ALBEDO_KEY(diffuse), MATERIAL_KEY(diffuse, emission, KEY_RGB, false),
      MATERIAL_KEY(diffuse, two_sided, KEY_BOOL, false)}},
    {"emission", {MATERIAL_KEY(emission, radiance, KEY_RGB, true), MATERIAL_KEY(emission, two_sided, KEY_BOOL, false)}},
    {"mirror", {MATERIAL_KEY(mirror, specular, KEY_RGB, false)}},
    {"dielectric", {MATERIAL_KEY(dielectric, ior, KEY_POSITIVE, false)}},
    {"phong",
     {ALBEDO_KEY(phong), MATERIAL_KEY(phong, specular, KEY_RGB, true),
      MATERIAL_KEY(phong, exponent, KEY_POSITIVE, false)}},
    {"conductor",
     {MATERIAL_KEY(conductor, specular, KEY_RGB, false), MATERIAL_KEY(conductor, roughness, KEY_POSITIVE, false),
      MATERIAL_KEY(conductor, height_correlated, KEY_BOOL, false)}},
    {"rough-dielectric",
     {MATERIAL_KEY(rough_dielectric, ior, KEY_POSITIVE, false),
      MATERIAL_KEY(rough_dielectric, roughness, KEY_POSITIVE, false),
      MATERIAL_KEY(rough_dielectric, microfacet_fresnel, KEY_BOOL, false),
      MATERIAL_KEY(rough_dielectric, height_correlated, KEY_BOOL, false)}},
};

/* The registry's entry for the type and the loader's keys for it; NULL, with the message, when the
 * registry does not know the type. */
static const struct material_type *material_type_named(loader *ld, const char *field, const char *type,
                                                       fn_status *st)
{
    bool registered = false;
    char known[512] = "";
    for (size_t i = 0; fn_material_registered(i); ++i) {
        registered = registered || strcmp(type, fn_material_registered(i)) == 0;
        size_t len = strlen(known);
        snprintf(known + len, sizeof known - len, "%s%s", i ? ", " : "", fn_material_registered(i));
    }
    for (size_t i = 0; registered && i < sizeof material_types / sizeof material_types[0]; ++i) {
        if (strcmp(type, material_types[i].type) == 0) {
            return &material_types[i];
        }
    }
    char msg[640] = "the scene format has no keys for material type: "; /* an engine bug: tests catch it */
    if (!registered) {
        snprintf(msg, sizeof msg, "unknown material type (known: %s): ", known);
    }
    *st = bad(ld, field, msg, type);
    return NULL;
}

/* Reads one key's value into its member of desc; path names the material ("materials.NAME"). */
static fn_status parse_material_key(loader *ld, json_t *m, const material_key *k, const char *path,
                                    fn_material_desc *desc)
{
    char *member = (char *)desc + k->offset;
    json_t *value = json_object_get(m, k->name);
    char field[600];
    snprintf(field, sizeof field, "%s.%s", path, k->name);
    switch (k->kind) {
    case KEY_ALBEDO:
        if (json_is_object(value)) {
            return parse_texture(ld, value, field, (const fn_texture **)((char *)desc + k->texture_offset));
        }
        return get_rgb(ld, m, path, k->name, true, (fn_rgb *)member);
    case KEY_RGB:
        return get_rgb(ld, m, path, k->name, true, (fn_rgb *)member);
    case KEY_BOOL:
        return fn_json_bool(&ld->rd, m, path, k->name, false, (bool *)member);
    case KEY_POSITIVE: {
        double number = 0.0;
        fn_status st = fn_json_number(&ld->rd, m, path, k->name, true, &number);
        if (st == FN_OK && !(number > 0.0)) {
            st = bad(ld, field, "must be positive", NULL);
        }
        *(float *)member = (float)number;
        return st;
    }
    }
    return FN_OK;
}

static fn_status parse_material(loader *ld, const char *name, json_t *m)
{
    char field[512];
    snprintf(field, sizeof field, "materials.%s", name);
    if (!json_is_object(m)) {
        return bad(ld, field, "expected an object", NULL);
    }
    const char *type = NULL;
    char sub[600];
    snprintf(sub, sizeof sub, "%s.type", field);
    fn_status st = fn_json_string(&ld->rd, m, field, "type", true, &type);
    if (st != FN_OK) {
        return st;
    }
    const struct material_type *mt = material_type_named(ld, sub, type, &st);
    if (!mt) {
        return st;
    }
    const char *allowed[MATERIAL_MAX_KEYS + 2] = {"type"};
    for (size_t i = 0; mt->keys[i].name; ++i) {
        allowed[i + 1] = mt->keys[i].name;
    }
    st = fn_json_check_keys(&ld->rd, m, field, allowed);
    /* required keys first, so a missing one is named */
    for (const material_key *k = mt->keys; st == FN_OK && k->name; ++k) {
        if (k->required && !json_object_get(m, k->name)) {
            snprintf(sub, sizeof sub, "%s.%s", field, k->name);
            st = bad(ld, sub, "missing", NULL);
        }
    }
    fn_material_desc desc = {.model = type};
    const char *key;
    json_t *value;
    json_object_foreach(m, key, value) {
        for (const material_key *k = mt->keys; st == FN_OK && k->name; ++k) {
            if (strcmp(key, k->name) == 0) {
                st = parse_material_key(ld, m, k, field, &desc);
            }
        }
    }
    if (st != FN_OK) {
        return st;
    }
    fn_material_error error;
    if (!fn_material_validate(&desc, &error)) {
        snprintf(sub, sizeof sub, "%s.%s", field, error.field);
        return bad(ld, sub, error.reason, NULL);
    }
    fn_material *mat;
    if (fn_material_create(ld->ctx, &desc, &mat) != FN_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", fn_context_error(ld->ctx));
        return fn_fail(ld->ctx, FN_ERROR_INPUT, "%s: %s: %s", ld->file, field, msg);
    }
    uint32_t id;
    st = fn_scene_add_material(ld->scene, mat, &id);
    if (st == FN_OK && json_object_set_new(ld->material_names, name, json_integer(id)) != 0) {
        st = fn_fail(ld->ctx, FN_ERROR_MEMORY, "out of memory");
    }
    return st;
}

static fn_status parse_materials(loader *ld, json_t *root)
{
    json_t *mats = NULL;
    fn_status st = fn_json_object(&ld->rd, root, "", "materials", true, &mats);
    const char *name;
    json_t *m;
    json_object_foreach(mats, name, m) {
        if (st == FN_OK) {
            st = parse_material(ld, name, m);
        }
    }
    return st;
}

static fn_status add_triangle_checked(loader *ld, const char *field, fn_vec3 a, fn_vec3 b, fn_vec3 c,
                                      uint32_t mat)
{
    fn_triangle tri = {a, b, c};
    if (!(fn_triangle_area(&tri) > 0.0f)) {
        return bad(ld, field, "degenerate (zero-area) triangle", NULL);
    }
    return fn_scene_add_triangle(ld->scene, &tri, mat);
}

static fn_status parse_polygon(loader *ld, json_t *shape, const char *field, size_t nverts, uint32_t mat)
{
    char sub[600];
    fn_json_path(sub, sizeof sub, field, "vertices");
    json_t *v = json_object_get(shape, "vertices");
    fn_status st = v ? FN_OK : bad(ld, sub, "missing", NULL);
    if (st == FN_OK && (!json_is_array(v) || json_array_size(v) != nverts)) {
        st = bad(ld, sub, nverts == 3 ? "expected an array of 3 points" : "expected an array of 4 points", NULL);
    }
    fn_vec3 p[4];
    for (size_t i = 0; st == FN_OK && i < nverts; ++i) {
        char el[640];
        snprintf(el, sizeof el, "%s[%zu]", sub, i);
        st = get_vec3(ld, json_array_get(v, i), el, NULL, &p[i]);
    }
    if (st != FN_OK) {
        return st;
    }
    st = add_triangle_checked(ld, field, p[0], p[1], p[2], mat);
    if (st == FN_OK && nverts == 4) {
        /* The quad v0 v1 v2 v3 splits along v0-v2; both halves keep its winding, and its
         * texture coordinates run (0, 0), (1, 0), (1, 1), (0, 1) around it. */
        static const float first[6] = {0, 0, 1, 0, 1, 1}, second[6] = {0, 0, 1, 1, 0, 1};
        uint32_t n = ld->scene->ntriangles;
        st = fn_scene_set_triangle_uv(ld->scene, n - 1, first);
        if (st == FN_OK) st = add_triangle_checked(ld, field, p[0], p[2], p[3], mat);
        if (st == FN_OK) st = fn_scene_set_triangle_uv(ld->scene, n, second);
    }
    return st;
}

/* Every shape type the loader takes, here or in scene_json_shapes.c (a test checks the docs name
 * each; a type left out of the list is refused before it is looked for). */
static const char *const shape_types[] = {"mesh",  "triangle", "quad", "sphere", "curve", "bezier-patches",
                                          "point-cloud", "torus", "heart", "sdf", "level-set", "csg"};

const char *fn_scene_shape_type_registered(size_t index)
{
    return index < sizeof shape_types / sizeof shape_types[0] ? shape_types[index] : NULL;
}

static fn_status check_shape_type(loader *ld, const char *field, const char *type)
{
    char known[256] = "";
    for (size_t i = 0; fn_scene_shape_type_registered(i); ++i) {
        if (strcmp(type, shape_types[i]) == 0) return FN_OK;
        size_t len = strlen(known);
        snprintf(known + len, sizeof known - len, "%s%s", i ? ", " : "", shape_types[i]);
    }
    return fn_json_fail(&ld->rd, field, "type", "unknown shape type (known: %s): %s", known, type);
}

static fn_status parse_shape(loader *ld, size_t index, json_t *shape)
{
    char field[64], sub[600];
    snprintf(field, sizeof field, "shapes[%zu]", index);
    if (!json_is_object(shape)) {
        return bad(ld, field, "expected an object", NULL);
    }
    const char *type = NULL, *matname = NULL;
    fn_status st = fn_json_string(&ld->rd, shape, field, "type", true, &type);
    if (st == FN_OK) st = check_shape_type(ld, field, type);
    if (st == FN_OK) st = fn_json_string(&ld->rd, shape, field, "material", true, &matname);
    if (st != FN_OK) {
        return st;
    }
    json_t *id = json_object_get(ld->material_names, matname);
    if (!id) {
        return fn_json_fail(&ld->rd, field, "material", "no material of that name: %s", matname);
    }
    uint32_t mat = (uint32_t)json_integer_value(id);
    bool handled = false;
    const fn_shape_source src = {ld->ctx, &ld->rd, ld->scene, ld->file, ld->dir};
    st = fn_scene_json_extra_shape(&src, type, shape, field, mat, &handled);
    if (handled || st != FN_OK) {
        return st;
    }
    if (strcmp(type, "triangle") == 0 || strcmp(type, "quad") == 0) {
        static const char *const keys[] = {"type", "material", "vertices", "name", NULL};
        st = fn_json_check_keys(&ld->rd, shape, field, keys);
        return st == FN_OK ? parse_polygon(ld, shape, field, type[0] == 't' ? 3 : 4, mat) : st;
    }
    if (strcmp(type, "sphere") == 0) {
        static const char *const keys[] = {"type", "material", "centre", "radius", "name", NULL};
        st = fn_json_check_keys(&ld->rd, shape, field, keys);
        fn_sphere s;
        double r = 0.0;
        if (st == FN_OK) st = get_vec3(ld, shape, field, "centre", &s.centre);
        if (st == FN_OK) st = fn_json_positive(&ld->rd, shape, field, "radius", true, &r);
        if (st != FN_OK) {
            return st;
        }
        s.radius = (float)r;
        return fn_scene_add_sphere(ld->scene, &s, mat);
    }
    if (strcmp(type, "mesh") == 0) {
        static const char *const keys[] = {"type", "material", "file", "name", NULL};
        st = fn_json_check_keys(&ld->rd, shape, field, keys);
        const char *file = NULL;
        if (st == FN_OK) st = fn_json_string(&ld->rd, shape, field, "file", true, &file);
        if (st != FN_OK) {
            return st;
        }
        char path[8192];
        if (file[0] == '/') {
            snprintf(path, sizeof path, "%s", file);
        } else {
            snprintf(path, sizeof path, "%s/%s", ld->dir, file);
        }
        char label[4200];
        snprintf(label, sizeof label, "%s: %s", ld->file, fn_json_path(sub, sizeof sub, field, "file"));
        return fn_scene_add_mesh_file(ld->scene, path, label, mat);
    }
    return fn_fail(ld->ctx, FN_ERROR_INTERNAL, "%s: %s: shape type %s is listed but not handled", ld->file, field, type);
}

static fn_status parse_shapes(loader *ld, json_t *root)
{
    json_t *shapes = NULL;
    fn_status st = fn_json_array(&ld->rd, root, "", "shapes", true, &shapes);
    for (size_t i = 0; st == FN_OK && i < json_array_size(shapes); ++i) {
        st = parse_shape(ld, i, json_array_get(shapes, i));
    }
    return st;
}

static fn_status parse_light(loader *ld, size_t index, json_t *light)
{
    char field[64], sub[600];
    snprintf(field, sizeof field, "lights[%zu]", index);
    if (!json_is_object(light)) {
        return bad(ld, field, "expected an object", NULL);
    }
    const char *type = NULL;
    snprintf(sub, sizeof sub, "%s.type", field);
    fn_status st = fn_json_string(&ld->rd, light, field, "type", true, &type);
    if (st != FN_OK) {
        return st;
    }
    fn_light_desc d = {0};
    if (strcmp(type, "point") == 0 || strcmp(type, "spot") == 0) {
        static const char *const point_keys[] = {"type", "position", "intensity", "name", NULL};
        static const char *const spot_keys[] = {"type",      "position",   "intensity", "direction",
                                                "spot_size", "spot_blend", "name",      NULL};
        d.kind = type[0] == 'p' ? FN_LIGHT_POINT : FN_LIGHT_SPOT;
        st = fn_json_check_keys(&ld->rd, light, field, d.kind == FN_LIGHT_POINT ? point_keys : spot_keys);
        if (st == FN_OK) st = get_vec3(ld, light, field, "position", &d.position);
        if (st == FN_OK) st = get_rgb(ld, light, field, "intensity", true, &d.intensity);
        if (st == FN_OK && d.kind == FN_LIGHT_SPOT) {
            double size = 45.0, blend = 0.15; /* Blender's defaults */
            st = get_vec3(ld, light, field, "direction", &d.direction);
            if (st == FN_OK) st = fn_json_number(&ld->rd, light, field, "spot_size", false, &size);
            if (st == FN_OK) st = fn_json_number(&ld->rd, light, field, "spot_blend", false, &blend);
            d.spot_size = (float)size;
            d.spot_blend = (float)blend;
        }
    } else if (strcmp(type, "environment") == 0) {
        static const char *const keys[] = {"type", "radiance", "name", NULL};
        d.kind = FN_LIGHT_ENVIRONMENT;
        st = fn_json_check_keys(&ld->rd, light, field, keys);
        if (st == FN_OK) st = get_rgb(ld, light, field, "radiance", true, &d.radiance);
    } else {
        return bad(ld, sub, "unknown light type (known: point, spot, environment; area lights are emissive "
                            "materials): ",
                   type);
    }
    if (st == FN_OK && fn_scene_add_light(ld->scene, &d) != FN_OK) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", fn_context_error(ld->ctx));
        return fn_fail(ld->ctx, FN_ERROR_INPUT, "%s: %s: %s", ld->file, field, msg);
    }
    return st;
}

static fn_status parse_lights(loader *ld, json_t *root)
{
    json_t *lights = NULL;
    fn_status st = fn_json_array(&ld->rd, root, "", "lights", false, &lights);
    for (size_t i = 0; st == FN_OK && i < json_array_size(lights); ++i) {
        st = parse_light(ld, i, json_array_get(lights, i));
    }
    return st;
}

static fn_status parse_render(loader *ld, json_t *root)
{
    static const char *const keys[] = {"spp",     "max_depth", "seed", "integrator", "accelerator",
                                       "sampler", "replicas",  NULL};
    const fn_json_reader *rd = &ld->rd;
    json_t *r = NULL;
    fn_status st = fn_json_object(rd, root, "", "render", false, &r);
    if (st != FN_OK || !r) {
        return st;
    }
    fn_scene_settings *s = fn_scene_settings_of(ld->scene);
    uint64_t spp = s->spp, depth = s->max_depth, seed = s->seed, replicas = s->replicas;
    st = fn_json_check_keys(rd, r, "render", keys);
    if (st == FN_OK) st = fn_json_count(rd, r, "render", "spp", false, 1, UINT32_MAX, &spp);
    if (st == FN_OK) st = fn_json_count(rd, r, "render", "max_depth", false, 0, 100000, &depth);
    if (st == FN_OK) st = fn_json_count(rd, r, "render", "seed", false, 0, INT64_MAX, &seed);
    if (st == FN_OK) st = fn_json_name(rd, r, "render", "integrator", false, s->integrator, sizeof s->integrator);
    if (st == FN_OK) st = fn_json_name(rd, r, "render", "accelerator", false, s->accelerator, sizeof s->accelerator);
    if (st == FN_OK) st = fn_json_name(rd, r, "render", "sampler", false, s->sampler, sizeof s->sampler);
    if (st == FN_OK) st = fn_json_count(rd, r, "render", "replicas", false, 1, 1024, &replicas);
    s->replicas = (uint32_t)replicas;
    s->spp = (uint32_t)spp;
    s->max_depth = (uint32_t)depth;
    s->seed = seed;
    return st;
}

static fn_status parse_root(loader *ld, json_t *root)
{
    static const char *const keys[] = {"format", "description", "camera", "materials", "shapes", "lights", "render", NULL};
    if (!json_is_object(root)) {
        return bad(ld, "(top level)", "expected an object", NULL);
    }
    fn_status st = fn_json_check_keys(&ld->rd, root, "", keys);
    uint64_t format = 0;
    if (st == FN_OK) st = fn_json_count(&ld->rd, root, "", "format", true, 0, UINT32_MAX, &format);
    if (st == FN_OK && format != FN_SCENE_FORMAT) {
        return fn_fail(ld->ctx, FN_ERROR_INPUT, "%s: format: version %llu is not supported (this furnace reads %d)",
                       ld->file, (unsigned long long)format, FN_SCENE_FORMAT);
    }
    if (st == FN_OK) st = parse_camera(ld, root);
    if (st == FN_OK) st = parse_materials(ld, root);
    if (st == FN_OK) st = parse_shapes(ld, root);
    if (st == FN_OK) st = parse_lights(ld, root);
    if (st == FN_OK) st = parse_render(ld, root);
    return st;
}

/* Reads a whole file; *size excludes the terminating NUL that is appended. */
static fn_status read_file(fn_context *ctx, const char *path, char **data, size_t *size)
{
    *data = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) {
        return fn_fail(ctx, FN_ERROR_IO, "%s: cannot open scene: %s", path, strerror(errno));
    }
    char *buf = NULL;
    size_t len = 0, cap = 0;
    fn_status st = FN_OK;
    for (;;) {
        if (len + 65536 + 1 > cap) {
            cap = cap ? cap * 2 : 131072;
            char *p = cap > FN_SCENE_MAX_BYTES ? NULL : realloc(buf, cap);
            if (!p) {
                st = fn_fail(ctx, FN_ERROR_INPUT, "%s: scene file is larger than %u MiB", path,
                             FN_SCENE_MAX_BYTES >> 20);
                break;
            }
            buf = p;
        }
        size_t got = fread(buf + len, 1, 65536, f);
        len += got;
        if (got < 65536) {
            if (ferror(f)) {
                st = fn_fail(ctx, FN_ERROR_IO, "%s: cannot read scene: %s", path, strerror(errno));
            }
            break;
        }
    }
    fclose(f);
    if (st != FN_OK) {
        free(buf);
        return st;
    }
    buf[len] = '\0';
    *data = buf;
    *size = len;
    return FN_OK;
}

fn_status fn_scene_load(fn_context *ctx, const char *path, fn_scene **out)
{
    *out = NULL;
    char *text = NULL;
    size_t size = 0;
    fn_status st = read_file(ctx, path, &text, &size);
    if (st != FN_OK) {
        return st;
    }
    char hash[65];
    if (!fn_sha256_hex(text, size, hash)) {
        free(text);
        return fn_fail(ctx, FN_ERROR_INTERNAL, "%s: cannot hash the scene file", path);
    }
    loader ld = {ctx, {ctx, path}, NULL, path, "", json_object()};
    json_t *root = NULL;
    st = fn_json_parse(&ld.rd, text, size, &root);
    free(text);
    if (st != FN_OK) {
        json_decref(ld.material_names);
        return st;
    }
    char *copy = strdup(path);
    if (!ld.material_names || !copy) {
        free(copy);
        json_decref(ld.material_names);
        json_decref(root);
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory");
    }
    snprintf(ld.dir, sizeof ld.dir, "%s", dirname(copy));
    free(copy);
    st = fn_scene_create(ctx, &ld.scene);
    if (st == FN_OK) st = fn_scene_set_source(ld.scene, path, hash);
    if (st == FN_OK) st = parse_root(&ld, root);
    if (st == FN_OK) st = fn_scene_commit(ld.scene);
    json_decref(ld.material_names);
    json_decref(root);
    if (st != FN_OK) {
        fn_scene_release(ld.scene);
        return st;
    }
    *out = ld.scene;
    return FN_OK;
}
