/* Procedural benchmark scenes: the tessellated sphere, the triangle soup, the teapot in a stadium
 * and the Cornell box. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fn_procedural.h"
#include "fn_rng.h"

static const char *const names[] = {"sphere", "soup", "stadium", "cornell", NULL};

const char *const *fn_procedural_names(void) { return names; }

/* A latitude-longitude sphere: fans at the poles and quads between, 2 S (R - 1) triangles for
 * R rings and S = 2 R segments. */
static uint32_t sphere_rings_for(uint32_t triangles)
{
    uint32_t rings = (uint32_t)floor(sqrt((double)triangles / 4.0));
    return rings < 2 ? 2 : rings;
}

static uint32_t sphere_count(uint32_t rings) { return 2u * (2u * rings) * (rings - 1u); }

static void make_sphere(fn_triangle *out, uint32_t rings, fn_vec3 centre, float radius)
{
    uint32_t segs = 2 * rings, k = 0;
    const double pi = 3.14159265358979323846;
    for (uint32_t i = 0; i < rings; ++i) {
        double th0 = pi * i / rings, th1 = pi * (i + 1) / rings;
        for (uint32_t j = 0; j < segs; ++j) {
            double ph0 = 2.0 * pi * j / segs, ph1 = 2.0 * pi * (j + 1) / segs;
#define SPH(th, ph)                                                                                        \
    fn_add(centre, fn_v3((float)(radius * sin(th) * cos(ph)), (float)(radius * cos(th)),                    \
                         (float)(radius * sin(th) * sin(ph))))
            fn_vec3 a = SPH(th0, ph0), b = SPH(th0, ph1), c = SPH(th1, ph1), d = SPH(th1, ph0);
#undef SPH
            /* outward normals: counter-clockwise seen from outside */
            if (i == 0) {
                out[k++] = (fn_triangle){a, c, d};
            } else if (i == rings - 1) {
                out[k++] = (fn_triangle){a, b, d};
            } else {
                out[k++] = (fn_triangle){a, b, c};
                out[k++] = (fn_triangle){a, c, d};
            }
        }
    }
}

/* An axis-aligned box as 12 inward-facing triangles. */
static void make_box(fn_triangle *out, fn_vec3 lo, fn_vec3 hi)
{
    fn_vec3 c[8];
    for (int i = 0; i < 8; ++i) {
        c[i] = fn_v3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
    }
    static const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (int f = 0; f < 6; ++f) {
        const int *q = faces[f];
        out[2 * f] = (fn_triangle){c[q[0]], c[q[2]], c[q[1]]};
        out[2 * f + 1] = (fn_triangle){c[q[0]], c[q[3]], c[q[2]]};
    }
}

static void make_cornell(fn_triangle *out)
{
    /* Cornell's measured data (mm); quads split (v0, v1, v2), (v0, v2, v3) as the scene loader does. */
    static const float quads[][4][3] = {
        {{552.8f, 0, 0}, {0, 0, 0}, {0, 0, 559.2f}, {549.6f, 0, 559.2f}},
        {{556, 548.8f, 0}, {556, 548.8f, 559.2f}, {0, 548.8f, 559.2f}, {0, 548.8f, 0}},
        {{549.6f, 0, 559.2f}, {0, 0, 559.2f}, {0, 548.8f, 559.2f}, {556, 548.8f, 559.2f}},
        {{0, 0, 559.2f}, {0, 0, 0}, {0, 548.8f, 0}, {0, 548.8f, 559.2f}},
        {{552.8f, 0, 0}, {549.6f, 0, 559.2f}, {556, 548.8f, 559.2f}, {556, 548.8f, 0}},
        {{343, 548.7f, 227}, {343, 548.7f, 332}, {213, 548.7f, 332}, {213, 548.7f, 227}},
        {{130, 165, 65}, {82, 165, 225}, {240, 165, 272}, {290, 165, 114}},
        {{290, 0, 114}, {290, 165, 114}, {240, 165, 272}, {240, 0, 272}},
        {{130, 0, 65}, {130, 165, 65}, {290, 165, 114}, {290, 0, 114}},
        {{82, 0, 225}, {82, 165, 225}, {130, 165, 65}, {130, 0, 65}},
        {{240, 0, 272}, {240, 165, 272}, {82, 165, 225}, {82, 0, 225}},
        {{423, 330, 247}, {265, 330, 296}, {314, 330, 456}, {472, 330, 406}},
        {{423, 0, 247}, {423, 330, 247}, {472, 330, 406}, {472, 0, 406}},
        {{472, 0, 406}, {472, 330, 406}, {314, 330, 456}, {314, 0, 456}},
        {{314, 0, 456}, {314, 330, 456}, {265, 330, 296}, {265, 0, 296}},
        {{265, 0, 296}, {265, 330, 296}, {423, 330, 247}, {423, 0, 247}},
    };
    for (size_t q = 0; q < sizeof quads / sizeof quads[0]; ++q) {
        fn_vec3 v[4];
        for (int i = 0; i < 4; ++i) {
            v[i] = fn_v3(quads[q][i][0], quads[q][i][1], quads[q][i][2]);
        }
        out[2 * q] = (fn_triangle){v[0], v[1], v[2]};
        out[2 * q + 1] = (fn_triangle){v[0], v[2], v[3]};
    }
}

fn_status fn_procedural_make(fn_context *ctx, const char *name, uint32_t triangles, uint64_t seed,
                             fn_procedural *out)
{
    memset(out, 0, sizeof *out);
    out->up = fn_v3(0.0f, 1.0f, 0.0f);
    uint32_t n;
    if (strcmp(name, "sphere") == 0 || strcmp(name, "stadium") == 0) {
        uint32_t rings = sphere_rings_for(triangles);
        n = sphere_count(rings) + (name[1] == 't' ? 12u : 0u);
    } else if (strcmp(name, "soup") == 0) {
        n = triangles > 0 ? triangles : 1;
    } else if (strcmp(name, "cornell") == 0) {
        n = 32;
    } else {
        return fn_fail(ctx, FN_ERROR_UNKNOWN_NAME, "unknown procedural scene '%s' (known: sphere, soup, stadium, cornell)",
                       name);
    }
    out->triangles = malloc((size_t)n * sizeof *out->triangles);
    if (!out->triangles) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "out of memory making %u triangles for '%s'", n, name);
    }
    out->ntriangles = n;
    if (strcmp(name, "sphere") == 0) {
        make_sphere(out->triangles, sphere_rings_for(triangles), fn_v3(0, 0, 0), 1.0f);
        out->eye = fn_v3(0.0f, 0.5f, -3.0f);
        out->target = fn_v3(0, 0, 0);
        out->vfov_degrees = 45.0f;
        out->light = fn_v3(2.0f, 3.0f, -2.0f);
    } else if (strcmp(name, "stadium") == 0) {
        make_sphere(out->triangles, sphere_rings_for(triangles), fn_v3(0, 0, 0), 0.01f);
        make_box(out->triangles + (n - 12), fn_v3(-100.0f, -0.01f, -100.0f), fn_v3(100.0f, 49.99f, 100.0f));
        /* The camera frames the small dense object; the stadium fills the rest. */
        out->eye = fn_v3(0.0f, 0.01f, -0.05f);
        out->target = fn_v3(0, 0, 0);
        out->vfov_degrees = 30.0f;
        out->light = fn_v3(10.0f, 40.0f, -10.0f);
    } else if (strcmp(name, "soup") == 0) {
        fn_rng r = fn_rng_seeded(seed, 0x50a9);
        for (uint32_t i = 0; i < n; ++i) {
            fn_vec3 c = fn_v3(fn_rng_float(&r), fn_rng_float(&r), fn_rng_float(&r));
            fn_vec3 v[3];
            for (int k = 0; k < 3; ++k) {
                v[k] = fn_add(c, fn_v3(0.01f * (fn_rng_float(&r) - 0.5f), 0.01f * (fn_rng_float(&r) - 0.5f),
                                       0.01f * (fn_rng_float(&r) - 0.5f)));
            }
            out->triangles[i] = (fn_triangle){v[0], v[1], v[2]};
        }
        out->eye = fn_v3(0.5f, 0.5f, -1.2f);
        out->target = fn_v3(0.5f, 0.5f, 0.5f);
        out->vfov_degrees = 45.0f;
        out->light = fn_v3(0.5f, 2.0f, -0.5f);
    } else {
        make_cornell(out->triangles);
        out->eye = fn_v3(278, 273, -800);
        out->target = fn_v3(278, 273, 0);
        out->vfov_degrees = 39.3077f;
        out->light = fn_v3(278, 548, 279.5f);
    }
    return FN_OK;
}

void fn_procedural_release(fn_procedural *p)
{
    if (p) {
        free(p->triangles);
        p->triangles = NULL;
        p->ntriangles = 0;
    }
}
