/* Unit tests: half-edge connectivity, Loop and Catmull-Clark subdivision (counts, known limit
 * positions, creases, boundaries), QEM simplification (counts, error bound, volume and bounds) and
 * Taubin smoothing. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fn_halfedge.h"
#include "fn_mesh_process.h"
#include "fn_patch.h"
#include "test_geom.h"

static fn_mesh *new_mesh(const float (*v)[3], uint32_t nv, const uint32_t *idx, const uint32_t *sizes, uint32_t nf)
{
    fn_mesh *m = NULL;
    assert_int_equal(fn_mesh_create(ctx, &m), FN_OK);
    for (uint32_t i = 0; i < nv; ++i) {
        assert_int_equal(fn_mesh_add_vertex(m, fn_v3(v[i][0], v[i][1], v[i][2]), NULL), FN_OK);
    }
    for (uint32_t f = 0, k = 0; f < nf; k += sizes[f], ++f) {
        assert_int_equal(fn_mesh_add_face(m, idx + k, sizes[f]), FN_OK);
    }
    return m;
}

static const float cube_v[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                   {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
static const uint32_t cube_quads[24] = {0, 3, 2, 1, 4, 5, 6, 7, 0, 1, 5, 4, 2, 3, 7, 6, 1, 2, 6, 5, 0, 4, 7, 3};

static fn_mesh *cube(void)
{
    const uint32_t sizes[6] = {4, 4, 4, 4, 4, 4};
    return new_mesh(cube_v, 8, cube_quads, sizes, 6);
}

static fn_mesh *cube_triangles(void)
{
    uint32_t idx[36], sizes[12];
    for (int f = 0; f < 6; ++f) {
        const uint32_t *q = cube_quads + 4 * f;
        uint32_t t[6] = {q[0], q[1], q[2], q[0], q[2], q[3]};
        memcpy(idx + 6 * f, t, sizeof t);
        sizes[2 * f] = sizes[2 * f + 1] = 3;
    }
    return new_mesh(cube_v, 8, idx, sizes, 12);
}

static fn_mesh *tetrahedron(void)
{
    static const float v[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
    static const uint32_t idx[12] = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
    const uint32_t sizes[4] = {3, 3, 3, 3};
    return new_mesh(v, 4, idx, sizes, 4);
}

/* An n x n grid of quads in the z = 0 plane over [0, 1]^2. */
static fn_mesh *grid(uint32_t n, bool triangles)
{
    fn_mesh *m = NULL;
    assert_int_equal(fn_mesh_create(ctx, &m), FN_OK);
    for (uint32_t i = 0; i <= n; ++i) {
        for (uint32_t j = 0; j <= n; ++j) {
            assert_int_equal(fn_mesh_add_vertex(m, fn_v3((float)j / n, (float)i / n, 0.0f), NULL), FN_OK);
        }
    }
    for (uint32_t i = 0; i < n; ++i) {
        for (uint32_t j = 0; j < n; ++j) {
            uint32_t a = i * (n + 1) + j, b = a + 1, c = a + n + 2, d = a + n + 1;
            if (triangles) {
                uint32_t t0[3] = {a, b, c}, t1[3] = {a, c, d};
                assert_int_equal(fn_mesh_add_face(m, t0, 3), FN_OK);
                assert_int_equal(fn_mesh_add_face(m, t1, 3), FN_OK);
            } else {
                uint32_t q[4] = {a, b, c, d};
                assert_int_equal(fn_mesh_add_face(m, q, 4), FN_OK);
            }
        }
    }
    return m;
}

static fn_mesh *run(const char *op, const fn_mesh *in, fn_mesh_op_params p, fn_mesh_op_stats *stats)
{
    fn_mesh *out = NULL;
    if (fn_mesh_process(op, in, &p, &out, stats) != FN_OK) {
        fail_msg("%s: %s", op, fn_context_error(ctx));
    }
    return out;
}

static fn_mesh_topology topology(const fn_mesh *m)
{
    fn_halfedge *he = NULL;
    assert_int_equal(fn_halfedge_build(m, &he), FN_OK);
    fn_mesh_topology t = *fn_halfedge_topology(he);
    fn_halfedge_release(he);
    return t;
}

static double volume(const fn_mesh *m)
{
    double v = 0.0;
    for (uint32_t f = 0; f < m->nfaces; ++f) {
        const uint32_t *x = fn_mesh_face(m, f);
        for (uint32_t k = 1; k + 1 < fn_mesh_face_size(m, f); ++k) {
            fn_vec3 a = m->positions[x[0]], b = m->positions[x[k]], c = m->positions[x[k + 1]];
            v += ((double)a.x * ((double)b.y * c.z - (double)b.z * c.y) - (double)a.y * ((double)b.x * c.z - (double)b.z * c.x) +
                  (double)a.z * ((double)b.x * c.y - (double)b.y * c.x)) / 6.0;
        }
    }
    return v;
}

static void test_topology_counts(void **state)
{
    (void)state;
    fn_mesh *c = cube(), *t = tetrahedron(), *g = grid(5, false);
    fn_mesh_topology tc = topology(c), tt = topology(t), tg = topology(g);
    assert_int_equal(tc.vertices, 8);
    assert_int_equal(tc.edges, 12);
    assert_int_equal(tc.faces, 6);
    assert_int_equal(tc.euler, 2);
    assert_true(tc.closed);
    assert_int_equal(tt.edges, 6);
    assert_true(tt.closed);
    assert_int_equal(tg.boundary_edges, 20);
    assert_int_equal(tg.euler, 1);
    assert_true(tg.manifold);
    assert_false(tg.closed);
    fn_mesh_release(c);
    fn_mesh_release(t);
    fn_mesh_release(g);
}

static void test_manifold_problems_found(void **state)
{
    (void)state;
    /* a bow tie: two triangles sharing only a vertex */
    static const float v[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    static const uint32_t bow[6] = {0, 1, 2, 0, 3, 4};
    /* three triangles on one edge */
    static const uint32_t fin[9] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    /* two triangles running the same way along their shared edge */
    static const uint32_t flip[6] = {0, 1, 2, 0, 1, 4};
    const uint32_t sizes[3] = {3, 3, 3};
    fn_mesh *a = new_mesh(v, 5, bow, sizes, 2), *b = new_mesh(v, 5, fin, sizes, 3), *c = new_mesh(v, 5, flip, sizes, 2);
    fn_mesh_topology ta = topology(a), tb = topology(b), tc = topology(c);
    assert_int_equal(ta.nonmanifold_vertices, 1);
    assert_false(ta.manifold);
    assert_int_equal(tb.nonmanifold_edges, 1);
    assert_false(tb.manifold);
    assert_int_equal(tc.inconsistent_edges, 1);
    assert_false(tc.manifold);
    assert_int_equal(fn_mesh_require_manifold(b, "fin"), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "fin: not a manifold mesh: edge 0-1 has 3 faces"));
    fn_mesh *out = NULL;
    assert_int_equal(fn_mesh_process("loop", a, NULL, &out, NULL), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "non-manifold vertex"));
    fn_mesh *q = cube();
    assert_int_equal(fn_mesh_process("loop", q, NULL, &out, NULL), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "needs a triangle mesh: face 0 has 4 vertices"));
    assert_int_equal(fn_mesh_process("butterfly", q, NULL, &out, NULL), FN_ERROR_UNKNOWN_NAME);
    assert_null(out);
    fn_mesh_release(a);
    fn_mesh_release(b);
    fn_mesh_release(c);
    fn_mesh_release(q);
}

static void test_weld_teapot(void **state)
{
    (void)state;
    fn_patches *tp = NULL;
    assert_int_equal(fn_patches_read(ctx, FN_SCENES_DIR "/teapot.bpt", &tp), FN_OK);
    fn_mesh *m = NULL, *w = NULL;
    assert_int_equal(fn_patches_tessellate(tp, 6, &m), FN_OK);
    assert_int_equal(fn_mesh_weld(m, &w), FN_OK);
    /* the 8 * 6 zero-area triangles at the poles go, shared patch borders join */
    assert_int_equal(w->nfaces, m->nfaces - 8 * 6);
    assert_true(w->nvertices < m->nvertices * 9 / 10);
    /* consistently oriented, every edge on one or two faces; but the handle's lower end touches the
     * body in a single point, (-2, 0, 0.9), which the vertex check finds */
    fn_mesh_topology tw = topology(w);
    assert_int_equal(tw.nonmanifold_edges, 0);
    assert_int_equal(tw.inconsistent_edges, 0);
    assert_int_equal(tw.degenerate_faces, 0);
    assert_int_equal(tw.nonmanifold_vertices, 1);
    assert_int_equal(fn_mesh_require_manifold(w, "teapot"), FN_ERROR_INPUT);
    assert_non_null(strstr(fn_context_error(ctx), "separate fans"));
    fn_mesh_release(m);
    fn_mesh_release(w);
    fn_patches_release(tp);
}

/* The Loop limit position of vertex v: (1 - n chi) v + chi sum, chi = 1 / (3 / (8 beta) + n). */
static fn_vec3 loop_limit(const fn_mesh *m, uint32_t v)
{
    fn_halfedge *he = NULL;
    assert_int_equal(fn_halfedge_build(m, &he), FN_OK);
    double s[3] = {0, 0, 0};
    uint32_t n = 0;
    for (uint32_t e = 0; e < fn_halfedge_topology(he)->edges; ++e) {
        uint32_t h = fn_halfedge_edge_half(he, e), a = fn_halfedge_origin(he, h), b = fn_halfedge_target(he, h);
        if (a == v || b == v) {
            fn_vec3 o = m->positions[a == v ? b : a];
            s[0] += o.x;
            s[1] += o.y;
            s[2] += o.z;
            n++;
        }
    }
    fn_halfedge_release(he);
    double beta = n == 3 ? 3.0 / 16.0 : 3.0 / (8.0 * n), chi = 1.0 / (3.0 / (8.0 * beta) + n);
    fn_vec3 p = m->positions[v];
    return fn_v3((float)((1 - n * chi) * p.x + chi * s[0]), (float)((1 - n * chi) * p.y + chi * s[1]),
                 (float)((1 - n * chi) * p.z + chi * s[2]));
}

static void test_loop_counts_and_tetrahedron_limit(void **state)
{
    (void)state;
    fn_mesh *t = tetrahedron();
    /* the regular tetrahedron's vertex v has the limit v / 5: (1 - 3/5) v + 1/5 (-v) */
    assert_v3_near(loop_limit(t, 0), fn_v3(0.2f, 0.2f, 0.2f), 1e-7);
    fn_mesh *cur = t;
    uint32_t V = 4, E = 6, F = 4;
    for (uint32_t level = 1; level <= 6; ++level) {
        fn_mesh *next = run("loop", cur, (fn_mesh_op_params){.levels = 1}, NULL);
        if (cur != t) {
            fn_mesh_release(cur);
        }
        cur = next;
        uint32_t V1 = V + E, E1 = 2 * E + 3 * F, F1 = 4 * F;
        V = V1, E = E1, F = F1;
        fn_mesh_topology tp = topology(cur);
        assert_int_equal(tp.vertices, V);
        assert_int_equal(tp.edges, E);
        assert_int_equal(tp.faces, F);
        assert_true(tp.closed);
        assert_int_equal(tp.euler, 2);
        /* old vertices keep their indices, and their limit points do not move */
        for (uint32_t v = 0; v < 4 && level <= 4; ++v) {
            assert_v3_near(loop_limit(cur, v), fn_scale(t->positions[v], 0.2f), 2e-6);
        }
    }
    /* and the vertices converge to them */
    assert_v3_near(cur->positions[0], fn_v3(0.2f, 0.2f, 0.2f), 0.02);
    fn_mesh_release(cur);
    /* several levels at once equal one at a time */
    fn_mesh *three = run("loop", t, (fn_mesh_op_params){.levels = 3}, NULL);
    assert_int_equal(three->nfaces, 4 * 64);
    fn_mesh_release(three);
    fn_mesh_release(t);
}

/* The Catmull-Clark limit of vertex v of an all-quad mesh: (n^2 v + 4 sum e + sum f) / (n (n + 5)). */
static fn_vec3 cc_limit(const fn_mesh *m, uint32_t v)
{
    double s[3] = {0, 0, 0};
    uint32_t n = 0;
    for (uint32_t f = 0; f < m->nfaces; ++f) {
        const uint32_t *q = fn_mesh_face(m, f);
        for (int k = 0; k < 4; ++k) {
            if (q[k] != v) {
                continue;
            }
            fn_vec3 e = m->positions[q[(k + 1) % 4]], d = m->positions[q[(k + 2) % 4]];
            s[0] += 4.0 * e.x + d.x;
            s[1] += 4.0 * e.y + d.y;
            s[2] += 4.0 * e.z + d.z;
            n++;
        }
    }
    fn_vec3 p = m->positions[v];
    double w = 1.0 / (n * (n + 5.0));
    return fn_v3((float)((n * n * p.x + s[0]) * w), (float)((n * n * p.y + s[1]) * w), (float)((n * n * p.z + s[2]) * w));
}

static uint32_t extraordinary(const fn_mesh *m)
{
    uint32_t *valence = calloc(m->nvertices, sizeof *valence), count = 0;
    for (uint32_t i = 0; i < m->nindices; ++i) {
        valence[m->indices[i]]++;
    }
    for (uint32_t v = 0; v < m->nvertices; ++v) {
        count += valence[v] != 4;
    }
    free(valence);
    return count;
}

static void test_catmull_clark_cube_and_tetrahedron(void **state)
{
    (void)state;
    fn_mesh *c = cube();
    /* the cube's corner (1, 1, 1): (9 + 4 * 1 - 1) / 24 = 1/2 */
    assert_v3_near(cc_limit(c, 6), fn_v3(0.5f, 0.5f, 0.5f), 1e-7);
    fn_mesh *cur = c;
    uint32_t V = 8, E = 12, F = 6, corners = 6 * 4;
    for (uint32_t level = 1; level <= 5; ++level) {
        fn_mesh *next = run("catmull-clark", cur, (fn_mesh_op_params){0}, NULL);
        if (cur != c) {
            fn_mesh_release(cur);
        }
        cur = next;
        uint32_t V1 = V + E + F, E1 = 2 * E + corners, F1 = corners;
        V = V1, E = E1, F = F1, corners = 4 * F1;
        fn_mesh_topology tp = topology(cur);
        assert_int_equal(tp.vertices, V);
        assert_int_equal(tp.edges, E);
        assert_int_equal(tp.faces, F);
        assert_true(tp.closed);
        for (uint32_t f = 0; f < cur->nfaces; ++f) {
            assert_int_equal(fn_mesh_face_size(cur, f), 4);
        }
        assert_int_equal(extraordinary(cur), 8);
        for (uint32_t v = 0; v < 8 && level <= 3; ++v) {
            assert_v3_near(cc_limit(cur, v), fn_scale(c->positions[v], 0.5f), 2e-6);
        }
    }
    assert_v3_near(cur->positions[6], fn_v3(0.5f, 0.5f, 0.5f), 0.01);
    fn_mesh_release(cur);
    /* a tetrahedron: after one step all quads, 4 old vertices and 4 face points of valence 3 */
    fn_mesh *t = tetrahedron(), *t1 = run("catmull-clark", t, (fn_mesh_op_params){0}, NULL);
    assert_int_equal(t1->nfaces, 12);
    assert_int_equal(t1->nvertices, 4 + 6 + 4);
    assert_int_equal(extraordinary(t1), 8);
    fn_mesh_release(t1);
    fn_mesh_release(t);
    fn_mesh_release(c);
}

/* With every cube edge a crease, both schemes reproduce the cube exactly (corners fixed, creases
 * subdivided as straight lines, faces flat). */
static void test_creases_keep_the_cube(void **state)
{
    (void)state;
    fn_mesh *q = cube(), *t = cube_triangles();
    fn_mesh *a = run("catmull-clark", q, (fn_mesh_op_params){.levels = 3, .crease_angle = 60}, NULL);
    fn_mesh *b = run("loop", t, (fn_mesh_op_params){.levels = 3, .crease_angle = 60}, NULL);
    fn_mesh *smooth = run("loop", t, (fn_mesh_op_params){.levels = 3}, NULL);
    assert_near(volume(a), 8.0, 1e-4);
    assert_near(volume(b), 8.0, 1e-4);
    assert_true(volume(smooth) < 6.0); /* without creases the cube rounds off */
    const fn_mesh *ms[2] = {a, b};
    for (int k = 0; k < 2; ++k) {
        for (uint32_t v = 0; v < ms[k]->nvertices; ++v) {
            assert_near(fn_max_component(fn_vabs(ms[k]->positions[v])), 1.0, 1e-6);
        }
        assert_true(topology(ms[k]).closed);
    }
    fn_mesh_release(a);
    fn_mesh_release(b);
    fn_mesh_release(smooth);
    fn_mesh_release(q);
    fn_mesh_release(t);
}

/* Boundaries: a flat grid stays flat and inside its square; boundary vertices follow the boundary
 * rule (the cubic B-spline of the boundary polygon), so the straight sides stay straight. */
static void test_boundaries(void **state)
{
    (void)state;
    fn_mesh *g = grid(4, true), *gq = grid(4, false);
    fn_mesh *a = run("loop", g, (fn_mesh_op_params){.levels = 2}, NULL);
    fn_mesh *b = run("catmull-clark", gq, (fn_mesh_op_params){.levels = 2}, NULL);
    const fn_mesh *ms[2] = {a, b};
    for (int k = 0; k < 2; ++k) {
        fn_mesh_topology tp = topology(ms[k]);
        assert_true(tp.manifold);
        assert_int_equal(tp.euler, 1);
        assert_int_equal(tp.boundary_edges, 4 * 4 * 4);
        for (uint32_t v = 0; v < ms[k]->nvertices; ++v) {
            fn_vec3 p = ms[k]->positions[v];
            assert_near(p.z, 0.0, 0.0);
            assert_true(p.x >= -1e-6f && p.x <= 1.0f + 1e-6f && p.y >= -1e-6f && p.y <= 1.0f + 1e-6f);
        }
    }
    /* the vertex in the middle of the bottom side (0.5, 0) stays there */
    assert_v3_near(a->positions[2], fn_v3(0.5f, 0.0f, 0.0f), 1e-6);
    assert_v3_near(b->positions[2], fn_v3(0.5f, 0.0f, 0.0f), 1e-6);
    fn_mesh_release(a);
    fn_mesh_release(b);
    fn_mesh_release(g);
    fn_mesh_release(gq);
}

static double plane_distance2(const fn_mesh *m, const uint32_t *t, fn_vec3 p)
{
    fn_vec3 a = m->positions[t[0]], b = m->positions[t[1]], c = m->positions[t[2]];
    double nx = ((double)b.y - a.y) * ((double)c.z - a.z) - ((double)b.z - a.z) * ((double)c.y - a.y);
    double ny = ((double)b.z - a.z) * ((double)c.x - a.x) - ((double)b.x - a.x) * ((double)c.z - a.z);
    double nz = ((double)b.x - a.x) * ((double)c.y - a.y) - ((double)b.y - a.y) * ((double)c.x - a.x);
    double len = sqrt(nx * nx + ny * ny + nz * nz);
    double d = (nx * ((double)p.x - a.x) + ny * ((double)p.y - a.y) + nz * ((double)p.z - a.z)) / len;
    return d * d;
}

static void test_qem_targets(void **state)
{
    (void)state;
    fn_mesh *s = icosphere(4); /* 5120 triangles */
    double v0 = volume(s);
    const uint32_t targets[3] = {2560, 640, 160};
    for (int k = 0; k < 3; ++k) {
        fn_mesh_op_stats st;
        fn_mesh *r = run("qem", s, (fn_mesh_op_params){.target_faces = targets[k]}, &st);
        assert_true(r->nfaces <= targets[k] && r->nfaces + 2 >= targets[k]);
        fn_mesh_topology tp = topology(r);
        assert_true(tp.closed);
        assert_int_equal(tp.euler, 2);
        /* volume within 3 % and every vertex within 3 % of the unit sphere */
        assert_near(volume(r) / v0, 1.0, 0.03);
        for (uint32_t v = 0; v < r->nvertices; ++v) {
            assert_near(fn_length(r->positions[v]), 1.0, 0.03);
        }
        print_message("qem: 5120 -> %u triangles, max quadric error %.3g (%u collapses, %u refused for topology, "
                      "%u for flips)\n", r->nfaces, st.max_error, st.collapses, st.rejected_topology, st.rejected_flip);
        fn_mesh_release(r);
    }
    fn_mesh_release(s);
}

/* With an error bound, no vertex ends farther (squared) than the bound from any original plane it
 * was responsible for: each plane's quadric is part of its final vertex's quadric, a sum of squares. */
static void test_qem_error_bound(void **state)
{
    (void)state;
    fn_mesh *s = icosphere(3);
    fn_rng rng = fn_rng_seeded(30, 0);
    for (uint32_t v = 0; v < s->nvertices; ++v) { /* some roughness, so that errors differ */
        s->positions[v] = fn_scale(s->positions[v], 1.0f + 0.01f * fn_rng_float(&rng));
    }
    const double bounds[3] = {3e-4, 1e-3, 1e-2};
    uint32_t last_faces = UINT32_MAX;
    uint32_t *map = malloc(s->nvertices * sizeof *map);
    for (int k = 0; k < 3; ++k) {
        fn_mesh_op_stats st;
        fn_mesh *r = run("qem", s, (fn_mesh_op_params){.max_error = bounds[k], .vertex_map = map}, &st);
        assert_true(st.max_error <= bounds[k]);
        assert_true(st.collapses > 0);
        assert_true(r->nfaces < last_faces); /* a looser bound simplifies more */
        last_faces = r->nfaces;
        double worst = 0.0;
        for (uint32_t f = 0; f < s->nfaces; ++f) {
            const uint32_t *t = fn_mesh_face(s, f);
            for (int c = 0; c < 3; ++c) {
                assert_true(map[t[c]] < r->nvertices);
                worst = fmax(worst, plane_distance2(s, t, r->positions[map[t[c]]]));
            }
        }
        assert_true(worst <= bounds[k] * (1.0 + 1e-3) + 1e-12);
        assert_true(topology(r).closed);
        fn_mesh_release(r);
    }
    free(map);
    fn_mesh_release(s);
}

/* An open mesh keeps its boundary in place (boundary planes in the quadrics). */
static void test_qem_open_mesh(void **state)
{
    (void)state;
    fn_mesh *g = grid(16, true);
    fn_mesh *r = run("qem", g, (fn_mesh_op_params){.target_faces = 64}, NULL);
    assert_true(r->nfaces <= 64);
    fn_mesh_topology tp = topology(r);
    assert_true(tp.manifold);
    assert_int_equal(tp.euler, 1);
    double area = 0.0;
    for (uint32_t f = 0; f < r->nfaces; ++f) {
        const uint32_t *t = fn_mesh_face(r, f);
        fn_vec3 n = fn_cross(fn_sub(r->positions[t[1]], r->positions[t[0]]), fn_sub(r->positions[t[2]], r->positions[t[0]]));
        assert_true(n.z > 0.0f); /* nothing flipped */
        area += 0.5 * n.z;
    }
    assert_near(area, 1.0, 1e-5); /* the square is still covered exactly */
    fn_mesh_release(r);
    fn_mesh_release(g);
}

static void test_taubin_smoothing(void **state)
{
    (void)state;
    fn_mesh *s = icosphere(3);
    fn_rng rng = fn_rng_seeded(31, 0);
    for (uint32_t v = 0; v < s->nvertices; ++v) {
        s->positions[v] = fn_scale(s->positions[v], 1.0f + 0.1f * (fn_rng_float(&rng) - 0.5f));
    }
    double mean0 = 0, var0 = 0, mean1 = 0, var1 = 0;
    fn_mesh *r = run("taubin", s, (fn_mesh_op_params){.iterations = 10}, NULL);
    assert_int_equal(r->nfaces, s->nfaces);
    assert_int_equal(r->nvertices, s->nvertices);
    for (uint32_t v = 0; v < s->nvertices; ++v) {
        double a = fn_length(s->positions[v]), b = fn_length(r->positions[v]);
        mean0 += a;
        var0 += a * a;
        mean1 += b;
        var1 += b * b;
    }
    mean0 /= s->nvertices;
    mean1 /= s->nvertices;
    var0 = var0 / s->nvertices - mean0 * mean0;
    var1 = var1 / s->nvertices - mean1 * mean1;
    assert_true(sqrt(var1) < sqrt(var0) / 2.0); /* the noise is filtered */
    assert_near(mean1, mean0, 0.02 * mean0);     /* without shrinking */
    assert_near(volume(r) / volume(s), 1.0, 0.05);
    fn_mesh *out = NULL;
    fn_mesh_op_params bad = {.lambda = 0.5, .mu = 0.1};
    assert_int_equal(fn_mesh_process("taubin", s, &bad, &out, NULL), FN_ERROR_INPUT);
    fn_mesh_release(r);
    fn_mesh_release(s);
}

/* OBJ and PLY written by us and read back through Assimp give the same mesh. */
static void test_write_read(void **state)
{
    (void)state;
    fn_mesh *c = cube();
    const char *ext[2] = {"obj", "ply"};
    for (int k = 0; k < 2; ++k) {
        char path[512];
        snprintf(path, sizeof path, "%s/cube-out.%s", FN_TEST_TMP_DIR, ext[k]);
        assert_int_equal(fn_mesh_write(c, path), FN_OK);
        fn_mesh *back = NULL;
        assert_int_equal(fn_mesh_read(ctx, path, &back), FN_OK);
        assert_int_equal(back->nfaces, 6);
        assert_int_equal(fn_mesh_triangle_count(back), 12);
        fn_mesh_topology tp = topology(back);
        assert_true(tp.closed);
        assert_near(volume(back), 8.0, 1e-6);
        fn_mesh_release(back);
        remove(path);
    }
    assert_int_equal(fn_mesh_write(c, "/tmp/x.stl"), FN_ERROR_INPUT);
    fn_mesh_release(c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_topology_counts),
        cmocka_unit_test(test_manifold_problems_found),
        cmocka_unit_test(test_weld_teapot),
        cmocka_unit_test(test_loop_counts_and_tetrahedron_limit),
        cmocka_unit_test(test_catmull_clark_cube_and_tetrahedron),
        cmocka_unit_test(test_creases_keep_the_cube),
        cmocka_unit_test(test_boundaries),
        cmocka_unit_test(test_qem_targets),
        cmocka_unit_test(test_qem_error_bound),
        cmocka_unit_test(test_qem_open_mesh),
        cmocka_unit_test(test_taubin_smoothing),
        cmocka_unit_test(test_write_read),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
