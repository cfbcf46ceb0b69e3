/* The table of mesh operations and helpers they share. */
#ifndef FN_MESH_OP_H
#define FN_MESH_OP_H

#include "fn_halfedge.h"
#include "fn_mesh_process.h"

typedef struct fn_mesh_op {
    const char *name;
    fn_status (*run)(const fn_mesh *in, const fn_mesh_op_params *params, fn_mesh **out, fn_mesh_op_stats *stats);
} fn_mesh_op;

extern const fn_mesh_op fn_mesh_op_loop;
extern const fn_mesh_op fn_mesh_op_catmull_clark;
extern const fn_mesh_op fn_mesh_op_qem;
extern const fn_mesh_op fn_mesh_op_taubin;

typedef struct fn_dvec {
    double x, y, z;
} fn_dvec;

static inline fn_dvec fn_dv(fn_vec3 v) { return (fn_dvec){v.x, v.y, v.z}; }
static inline fn_vec3 fn_dv_f(fn_dvec v) { return fn_v3((float)v.x, (float)v.y, (float)v.z); }
static inline fn_dvec fn_dv_add(fn_dvec a, fn_dvec b) { return (fn_dvec){a.x + b.x, a.y + b.y, a.z + b.z}; }
static inline fn_dvec fn_dv_sub(fn_dvec a, fn_dvec b) { return (fn_dvec){a.x - b.x, a.y - b.y, a.z - b.z}; }
static inline fn_dvec fn_dv_scale(fn_dvec a, double s) { return (fn_dvec){a.x * s, a.y * s, a.z * s}; }
static inline double fn_dv_dot(fn_dvec a, fn_dvec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline fn_dvec fn_dv_cross(fn_dvec a, fn_dvec b)
{
    return (fn_dvec){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/* Builds the half-edges and fails unless the mesh is a manifold (and all triangles, if asked);
 * with allow_pinches, vertices where separate fans touch (the teapot's handle on its body) pass. */
fn_status fn_mesh_op_connect(const fn_mesh *m, const char *op, bool triangles_only, bool allow_pinches,
                             fn_halfedge **out);

/* Per edge: true for boundary edges and for creases sharper than crease_angle degrees (malloc'd). */
fn_status fn_mesh_op_sharp_edges(const fn_mesh *m, const fn_halfedge *he, double crease_angle, bool **out);

/* A copy of the connectivity with new positions (for operations that keep it). */
fn_status fn_mesh_op_with_positions(const fn_mesh *m, const fn_dvec *pos, fn_mesh **out);

/* One subdivision step of a scheme, from in to a new *out, with its crease angle. */
typedef fn_status (*fn_mesh_op_step)(const fn_mesh *in, double crease_angle, fn_mesh **out);

/* Runs step p->levels times (at least once), each on the last one's result. */
fn_status fn_mesh_op_repeat(const fn_mesh *in, const fn_mesh_op_params *p, fn_mesh_op_step step, fn_mesh **out);

#endif
