/* Half-edge connectivity: twins found by sorting the directed edges by their vertex pair, fans
 * around each vertex walked through the twins. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fn_halfedge.h"

struct fn_halfedge {
    uint32_t nhalf, nedges;
    uint32_t *origin, *face, *next, *prev, *twin, *edge;
    uint32_t *edge_half, *edge_faces;
    fn_mesh_topology topo;
    /* the first problem found, for messages */
    char problem[256];
};

typedef struct directed {
    uint32_t lo, hi, h;
} directed;

static int cmp_directed(const void *a, const void *b)
{
    const directed *x = a, *y = b;
    if (x->lo != y->lo) return x->lo < y->lo ? -1 : 1;
    if (x->hi != y->hi) return x->hi < y->hi ? -1 : 1;
    return x->h < y->h ? -1 : (x->h > y->h);
}

void fn_halfedge_release(fn_halfedge *he)
{
    if (he) {
        free(he->origin);
        free(he->face);
        free(he->next);
        free(he->prev);
        free(he->twin);
        free(he->edge);
        free(he->edge_half);
        free(he->edge_faces);
        free(he);
    }
}

static void note(fn_halfedge *he, const char *msg)
{
    if (!he->problem[0]) {
        snprintf(he->problem, sizeof he->problem, "%s", msg);
    }
}

/* Counts the fans of faces around each vertex (more than one: a non-manifold vertex). */
static fn_status count_fans(const fn_mesh *m, fn_halfedge *he)
{
    uint32_t nv = m->nvertices, nh = he->nhalf;
    uint32_t *start = calloc((size_t)nv + 1, sizeof *start), *out = malloc(((size_t)nh + 1) * sizeof *out);
    uint8_t *seen = calloc((size_t)nh + 1, 1);
    if (!start || !out || !seen) {
        free(start);
        free(out);
        free(seen);
        return fn_fail(m->ctx, FN_ERROR_MEMORY, "out of memory");
    }
    for (uint32_t h = 0; h < nh; ++h) {
        start[he->origin[h] + 1]++;
    }
    for (uint32_t v = 0; v < nv; ++v) {
        start[v + 1] += start[v];
    }
    uint32_t *fill = calloc((size_t)nv + 1, sizeof *fill);
    if (!fill) {
        free(start);
        free(out);
        free(seen);
        return fn_fail(m->ctx, FN_ERROR_MEMORY, "out of memory");
    }
    for (uint32_t h = 0; h < nh; ++h) {
        out[start[he->origin[h]] + fill[he->origin[h]]++] = h;
    }
    for (uint32_t v = 0; v < nv; ++v) {
        uint32_t fans = 0;
        if (start[v] == start[v + 1]) {
            he->topo.isolated_vertices++;
            continue;
        }
        he->topo.vertices++;
        for (uint32_t k = start[v]; k < start[v + 1]; ++k) {
            uint32_t h0 = out[k];
            if (seen[h0]) {
                continue;
            }
            fans++;
            /* both ways round: twin(prev(h)) and next(twin(h)) leave v as well */
            for (uint32_t h = h0; h != FN_HALFEDGE_NONE && !seen[h];) {
                seen[h] = 1;
                uint32_t t = he->twin[he->prev[h]];
                h = t;
            }
            for (uint32_t t = he->twin[h0]; t != FN_HALFEDGE_NONE;) {
                uint32_t h = he->next[t];
                if (seen[h]) {
                    break;
                }
                seen[h] = 1;
                t = he->twin[h];
            }
        }
        if (fans > 1) {
            he->topo.nonmanifold_vertices++;
            char msg[128];
            snprintf(msg, sizeof msg, "vertex %u joins %u separate fans of faces (a non-manifold vertex)", v, fans);
            note(he, msg);
        }
    }
    free(start);
    free(out);
    free(seen);
    free(fill);
    return FN_OK;
}

fn_status fn_halfedge_build(const fn_mesh *m, fn_halfedge **out)
{
    *out = NULL;
    fn_halfedge *he = calloc(1, sizeof *he);
    uint32_t nh = m->nindices;
    directed *d = malloc(((size_t)nh + 1) * sizeof *d);
    if (he) {
        he->nhalf = nh;
        size_t sz = ((size_t)nh + 1) * sizeof(uint32_t);
        he->origin = malloc(sz);
        he->face = malloc(sz);
        he->next = malloc(sz);
        he->prev = malloc(sz);
        he->twin = malloc(sz);
        he->edge = malloc(sz);
        he->edge_half = malloc(sz);
        he->edge_faces = malloc(sz);
    }
    if (!he || !d || !he->origin || !he->face || !he->next || !he->prev || !he->twin || !he->edge ||
        !he->edge_half || !he->edge_faces) {
        free(d);
        fn_halfedge_release(he);
        return fn_fail(m->ctx, FN_ERROR_MEMORY, "out of memory for the half-edges of %u faces", m->nfaces);
    }
    he->topo.faces = m->nfaces;
    for (uint32_t f = 0; f < m->nfaces; ++f) {
        uint32_t s = m->face_start[f], n = fn_mesh_face_size(m, f);
        bool repeated = false;
        for (uint32_t k = 0; k < n; ++k) {
            uint32_t h = s + k;
            he->origin[h] = m->indices[h];
            he->face[h] = f;
            he->next[h] = s + (k + 1) % n;
            he->prev[h] = s + (k + n - 1) % n;
            he->twin[h] = FN_HALFEDGE_NONE;
            uint32_t a = m->indices[h], b = m->indices[s + (k + 1) % n];
            repeated = repeated || a == b;
            for (uint32_t j = k + 1; j < n; ++j) {
                repeated = repeated || m->indices[s + j] == a;
            }
            d[h] = (directed){a < b ? a : b, a < b ? b : a, h};
        }
        if (repeated) {
            he->topo.degenerate_faces++;
            char msg[96];
            snprintf(msg, sizeof msg, "face %u uses a vertex twice", f);
            note(he, msg);
        }
    }
    qsort(d, nh, sizeof *d, cmp_directed);
    for (uint32_t i = 0; i < nh;) {
        uint32_t j = i;
        while (j < nh && d[j].lo == d[i].lo && d[j].hi == d[i].hi) {
            j++;
        }
        uint32_t e = he->nedges++, n = j - i;
        he->edge_half[e] = d[i].h;
        he->edge_faces[e] = n;
        for (uint32_t k = i; k < j; ++k) {
            he->edge[d[k].h] = e;
        }
        char msg[160];
        if (n == 1) {
            he->topo.boundary_edges++;
        } else if (n == 2) {
            uint32_t a = d[i].h, b = d[i + 1].h;
            if (he->origin[a] == he->origin[b]) {
                he->topo.inconsistent_edges++;
                snprintf(msg, sizeof msg, "faces %u and %u run the same way along edge %u-%u (inconsistent orientation)",
                         he->face[a], he->face[b], d[i].lo, d[i].hi);
                note(he, msg);
            } else {
                he->twin[a] = b;
                he->twin[b] = a;
            }
        } else {
            he->topo.nonmanifold_edges++;
            snprintf(msg, sizeof msg, "edge %u-%u has %u faces (a non-manifold edge)", d[i].lo, d[i].hi, n);
            note(he, msg);
        }
        i = j;
    }
    free(d);
    he->topo.edges = he->nedges;
    fn_status st = count_fans(m, he);
    if (st != FN_OK) {
        fn_halfedge_release(he);
        return st;
    }
    fn_mesh_topology *t = &he->topo;
    t->euler = (int64_t)t->vertices - (int64_t)t->edges + (int64_t)t->faces;
    t->manifold = !t->nonmanifold_edges && !t->inconsistent_edges && !t->nonmanifold_vertices && !t->degenerate_faces;
    t->closed = t->manifold && t->boundary_edges == 0;
    *out = he;
    return FN_OK;
}

const fn_mesh_topology *fn_halfedge_topology(const fn_halfedge *he) { return &he->topo; }
uint32_t fn_halfedge_twin(const fn_halfedge *he, uint32_t h) { return he->twin[h]; }
uint32_t fn_halfedge_next(const fn_halfedge *he, uint32_t h) { return he->next[h]; }
uint32_t fn_halfedge_prev(const fn_halfedge *he, uint32_t h) { return he->prev[h]; }
uint32_t fn_halfedge_face(const fn_halfedge *he, uint32_t h) { return he->face[h]; }
uint32_t fn_halfedge_origin(const fn_halfedge *he, uint32_t h) { return he->origin[h]; }
uint32_t fn_halfedge_target(const fn_halfedge *he, uint32_t h) { return he->origin[he->next[h]]; }
uint32_t fn_halfedge_edge(const fn_halfedge *he, uint32_t h) { return he->edge[h]; }
uint32_t fn_halfedge_edge_half(const fn_halfedge *he, uint32_t e) { return he->edge_half[e]; }
uint32_t fn_halfedge_edge_faces(const fn_halfedge *he, uint32_t e) { return he->edge_faces[e]; }

fn_status fn_mesh_require_manifold(const fn_mesh *m, const char *what)
{
    fn_halfedge *he = NULL;
    fn_status st = fn_halfedge_build(m, &he);
    if (st != FN_OK) {
        return st;
    }
    if (!he->topo.manifold) {
        st = fn_fail(m->ctx, FN_ERROR_INPUT, "%s: not a manifold mesh: %s", what, he->problem);
    }
    fn_halfedge_release(he);
    return st;
}

typedef struct keyed {
    fn_vec3 p;
    uint32_t v;
} keyed;

static int cmp_keyed(const void *a, const void *b)
{
    const keyed *x = a, *y = b;
    if (x->p.x != y->p.x) return x->p.x < y->p.x ? -1 : 1;
    if (x->p.y != y->p.y) return x->p.y < y->p.y ? -1 : 1;
    if (x->p.z != y->p.z) return x->p.z < y->p.z ? -1 : 1;
    return x->v < y->v ? -1 : (x->v > y->v);
}

fn_status fn_mesh_weld(const fn_mesh *m, fn_mesh **out)
{
    *out = NULL;
    uint32_t nv = m->nvertices;
    keyed *k = malloc(((size_t)nv + 1) * sizeof *k);
    uint32_t *rep = malloc(((size_t)nv + 1) * sizeof *rep), *newid = malloc(((size_t)nv + 1) * sizeof *newid);
    uint32_t *idx = malloc(((size_t)m->nindices + 1) * sizeof *idx);
    fn_mesh *w = NULL;
    fn_status st = (k && rep && newid && idx) ? fn_mesh_create(m->ctx, &w) : fn_fail(m->ctx, FN_ERROR_MEMORY, "out of memory");
    if (st == FN_OK) {
        for (uint32_t v = 0; v < nv; ++v) {
            k[v] = (keyed){m->positions[v], v};
        }
        qsort(k, nv, sizeof *k, cmp_keyed);
        for (uint32_t i = 0; i < nv; ++i) {
            bool same = i > 0 && k[i].p.x == k[i - 1].p.x && k[i].p.y == k[i - 1].p.y && k[i].p.z == k[i - 1].p.z;
            rep[k[i].v] = same ? rep[k[i - 1].v] : k[i].v;
            newid[k[i].v] = FN_HALFEDGE_NONE;
        }
        /* new vertices in order of first use by a face, so the output does not depend on sorting */
        for (uint32_t f = 0; f < m->nfaces && st == FN_OK; ++f) {
            uint32_t n = fn_mesh_face_size(m, f), c = 0;
            const uint32_t *fv = fn_mesh_face(m, f);
            bool repeated = false;
            for (uint32_t i = 0; i < n; ++i) {
                uint32_t r = rep[fv[i]];
                for (uint32_t j = 0; j < c; ++j) {
                    repeated = repeated || idx[j] == r;
                }
                idx[c++] = r;
            }
            if (repeated) {
                continue;
            }
            for (uint32_t i = 0; i < c && st == FN_OK; ++i) {
                if (newid[idx[i]] == FN_HALFEDGE_NONE) {
                    st = fn_mesh_add_vertex(w, m->positions[idx[i]], &newid[idx[i]]);
                    if (st == FN_OK && m->normals) st = fn_mesh_set_normal(w, newid[idx[i]], m->normals[idx[i]]);
                }
                idx[i] = newid[idx[i]];
            }
            if (st == FN_OK) st = fn_mesh_add_face(w, idx, c);
        }
    }
    free(k);
    free(rep);
    free(newid);
    free(idx);
    if (st != FN_OK) {
        fn_mesh_release(w);
        return st;
    }
    *out = w;
    return FN_OK;
}
