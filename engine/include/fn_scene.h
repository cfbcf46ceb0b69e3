/* fn_scene.h: a scene: camera, materials, primitives and render settings. Built either by the JSON
 * loader (format in docs/scene-format.md) or by calls; fn_scene_commit validates it and prepares the
 * light distribution. Primitives keep scene order: triangle i of the scene is primitive i. */
#ifndef FN_SCENE_H
#define FN_SCENE_H

#include <stdint.h>
#include "fn_camera.h"
#include "fn_context.h"
#include "fn_geometry.h"
#include "fn_material.h"

typedef struct fn_scene fn_scene;

/* Render settings a scene file may carry; the command line overrides them. */
typedef struct fn_scene_settings {
    uint32_t spp;
    uint32_t max_depth;
    uint64_t seed;
    char integrator[32];
    char accelerator[32];
} fn_scene_settings;

fn_status fn_scene_create(fn_context *ctx, fn_scene **out);
/* Reads a scene file; mesh paths are relative to it. Every failure names the file and the line,
 * field or value. */
fn_status fn_scene_load(fn_context *ctx, const char *path, fn_scene **out);
void fn_scene_release(fn_scene *scene); /* accepts NULL */

/* Takes ownership of the material, also on failure. */
fn_status fn_scene_add_material(fn_scene *scene, fn_material *m, uint32_t *id);
fn_status fn_scene_add_triangle(fn_scene *scene, const fn_triangle *tri, uint32_t material);
fn_status fn_scene_add_sphere(fn_scene *scene, const fn_sphere *s, uint32_t material);
/* Adds an implicit solid (fn_implicit.h) as a primitive after all spheres; takes ownership, also on
 * failure. Its material must not emit: surfaces are not sampled as lights. */
typedef struct fn_implicit fn_implicit;
fn_status fn_scene_add_implicit(fn_scene *scene, fn_implicit *solid, uint32_t material);
void fn_scene_set_camera(fn_scene *scene, const fn_camera *cam);
fn_scene_settings *fn_scene_settings_of(fn_scene *scene);

/* Validates (a camera is set, materials exist, something to render) and builds the emitter
 * distribution. No changes after commit. */
fn_status fn_scene_commit(fn_scene *scene);

const fn_prims *fn_scene_prims(const fn_scene *scene);
const fn_camera *fn_scene_camera(const fn_scene *scene);
const fn_scene_settings *fn_scene_settings_get(const fn_scene *scene);
const fn_material *fn_scene_prim_material(const fn_scene *scene, uint32_t prim);
/* SHA-256 of the scene file (hex), or "" for a scene built by calls. */
const char *fn_scene_hash(const fn_scene *scene);
const char *fn_scene_path(const fn_scene *scene);

/* Emitters for next-event estimation: emissive primitives sampled uniformly by area. */
typedef struct fn_light_sample {
    fn_vec3 p, n;   /* the point and its unit geometric normal */
    fn_vec3 p_error; /* bound on the rounding error of p */
    uint32_t prim;
    float pdf_area; /* with respect to area over all emitters: 1 / total emissive area */
} fn_light_sample;

uint32_t fn_scene_emitter_count(const fn_scene *scene);
float fn_scene_emitter_area(const fn_scene *scene);
/* Picks an emitter by area with u0 and a point on it with (u1, u2). False when there are none. */
bool fn_scene_sample_emitter(const fn_scene *scene, float u0, float u1, float u2, fn_light_sample *ls);

#endif
