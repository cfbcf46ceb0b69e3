/* The indexed polygon mesh container. */
#include <stdlib.h>
#include <string.h>

#include "fn_mesh.h"
#include "fn_scene.h"

fn_status fn_mesh_create(fn_context *ctx, fn_mesh **out)
{
    *out = NULL;
    fn_mesh *m = calloc(1, sizeof *m);
    if (!m || !(m->face_start = calloc(1, sizeof *m->face_start))) {
        free(m);
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory");
    }
    m->ctx = ctx;
    m->cap_faces = 0;
    *out = m;
    return FN_OK;
}

void fn_mesh_release(fn_mesh *m)
{
    if (m) {
        free(m->positions);
        free(m->normals);
        free(m->face_start);
        free(m->indices);
        free(m);
    }
}

/* Grows *p (of *cap elements of size sz) to hold at least need. */
static bool grow(void **p, uint32_t *cap, uint64_t need, size_t sz)
{
    if (need <= *cap) {
        return true;
    }
    if (need > UINT32_MAX - 1) {
        return false;
    }
    uint64_t c = *cap ? *cap : 16;
    while (c < need) {
        c *= 2;
    }
    if (c > UINT32_MAX - 1) {
        c = UINT32_MAX - 1;
    }
    void *q = realloc(*p, (size_t)c * sz);
    if (!q) {
        return false;
    }
    *p = q;
    *cap = (uint32_t)c;
    return true;
}

fn_status fn_mesh_add_vertex(fn_mesh *m, fn_vec3 p, uint32_t *id)
{
    uint32_t cap = m->cap_vertices;
    if (!grow((void **)&m->positions, &cap, (uint64_t)m->nvertices + 1, sizeof *m->positions)) {
        return fn_fail(m->ctx, FN_ERROR_MEMORY, "mesh: out of memory for %u vertices", m->nvertices + 1);
    }
    if (m->normals && cap != m->cap_vertices) {
        fn_vec3 *n = realloc(m->normals, (size_t)cap * sizeof *n);
        if (!n) {
            return fn_fail(m->ctx, FN_ERROR_MEMORY, "mesh: out of memory for %u normals", m->nvertices + 1);
        }
        m->normals = n;
    }
    m->cap_vertices = cap;
    if (m->normals) {
        m->normals[m->nvertices] = fn_v3(0.0f, 0.0f, 0.0f);
    }
    m->positions[m->nvertices] = p;
    if (id) {
        *id = m->nvertices;
    }
    m->nvertices++;
    return FN_OK;
}

fn_status fn_mesh_set_normal(fn_mesh *m, uint32_t vertex, fn_vec3 n)
{
    if (vertex >= m->nvertices) {
        return fn_fail(m->ctx, FN_ERROR_INPUT, "mesh: normal for vertex %u of %u", vertex, m->nvertices);
    }
    if (!m->normals) {
        m->normals = calloc(m->cap_vertices, sizeof *m->normals);
        if (!m->normals) {
            return fn_fail(m->ctx, FN_ERROR_MEMORY, "mesh: out of memory for normals");
        }
    }
    m->normals[vertex] = n;
    return FN_OK;
}

fn_status fn_mesh_add_face(fn_mesh *m, const uint32_t *idx, uint32_t n)
{
    if (n < 3) {
        return fn_fail(m->ctx, FN_ERROR_INPUT, "mesh: a face needs at least 3 vertices, not %u", n);
    }
    for (uint32_t i = 0; i < n; ++i) {
        if (idx[i] >= m->nvertices) {
            return fn_fail(m->ctx, FN_ERROR_INPUT, "mesh: face %u refers to vertex %u of %u", m->nfaces, idx[i],
                           m->nvertices);
        }
    }
    if (!grow((void **)&m->face_start, &m->cap_faces, (uint64_t)m->nfaces + 2, sizeof *m->face_start) ||
        !grow((void **)&m->indices, &m->cap_indices, (uint64_t)m->nindices + n, sizeof *m->indices)) {
        return fn_fail(m->ctx, FN_ERROR_MEMORY, "mesh: out of memory for %u faces", m->nfaces + 1);
    }
    memcpy(m->indices + m->nindices, idx, n * sizeof *idx);
    m->nindices += n;
    m->nfaces++;
    m->face_start[m->nfaces] = m->nindices;
    return FN_OK;
}

bool fn_mesh_is_triangles(const fn_mesh *m)
{
    for (uint32_t f = 0; f < m->nfaces; ++f) {
        if (fn_mesh_face_size(m, f) != 3) {
            return false;
        }
    }
    return true;
}

uint64_t fn_mesh_triangle_count(const fn_mesh *m)
{
    uint64_t n = 0;
    for (uint32_t f = 0; f < m->nfaces; ++f) {
        n += fn_mesh_face_size(m, f) - 2;
    }
    return n;
}

fn_status fn_mesh_add_to_scene(const fn_mesh *m, fn_scene *scene, uint32_t material, uint64_t *dropped)
{
    uint64_t skipped = 0;
    for (uint32_t f = 0; f < m->nfaces; ++f) {
        const uint32_t *v = fn_mesh_face(m, f);
        for (uint32_t k = 1; k + 1 < fn_mesh_face_size(m, f); ++k) {
            fn_triangle tri = {m->positions[v[0]], m->positions[v[k]], m->positions[v[k + 1]]};
            if (!(fn_triangle_area(&tri) > 0.0f)) {
                skipped++;
                continue;
            }
            fn_status st = fn_scene_add_triangle(scene, &tri, material);
            if (st != FN_OK) {
                return st;
            }
        }
    }
    if (dropped) {
        *dropped = skipped;
    }
    return FN_OK;
}

fn_status fn_mesh_add_points_to_scene(const fn_mesh *m, fn_scene *scene, float radius, uint32_t material)
{
    if (!(radius > 0.0f) || !isfinite(radius)) {
        return fn_fail(m->ctx, FN_ERROR_INPUT, "point radius %g must be positive and finite", (double)radius);
    }
    for (uint32_t v = 0; v < m->nvertices; ++v) {
        fn_sphere s = {m->positions[v], radius};
        fn_status st = fn_scene_add_sphere(scene, &s, material);
        if (st != FN_OK) {
            return st;
        }
    }
    return FN_OK;
}
