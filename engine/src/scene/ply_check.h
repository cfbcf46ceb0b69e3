/* ply_check.h: a PLY file is checked against its own header before Assimp reads it. Assimp's PLY
 * reader hangs, crashes or frees bad pointers on files whose body disagrees with their header
 * (all found by fuzzing), so it only ever sees files that are well formed. */
#ifndef FN_PLY_CHECK_H
#define FN_PLY_CHECK_H

#include <stdio.h>

#include "fn_context.h"

/* FN_OK for a well-formed PLY file and for any file that is not PLY (by its name or its first
 * bytes); else FN_ERROR_INPUT with a message naming label, path and the line, element or value. */
fn_status fn_ply_check(fn_context *ctx, const char *path, const char *label, FILE *f);

#endif
