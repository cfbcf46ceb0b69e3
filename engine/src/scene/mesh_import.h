/* Triangle meshes read through Assimp (OBJ, PLY and whatever else it reads). */
#ifndef FN_MESH_IMPORT_H
#define FN_MESH_IMPORT_H

#include "fn_scene.h"

/* Adds the mesh's triangles to the scene with the given material. `label` names the place in the
 * scene file that asked for it (for messages). Non-finite coordinates and meshes without a single
 * usable triangle are errors; degenerate (zero-area) triangles are dropped with one warning that
 * gives their count. */
fn_status fn_mesh_import(fn_scene *scene, const char *path, const char *label, uint32_t material);

#endif
