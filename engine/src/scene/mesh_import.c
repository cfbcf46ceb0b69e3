/* Mesh import through Assimp's C API. */
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "mesh_import.h"
#include "scene_impl.h"

static fn_vec3 to_vec3(struct aiVector3D v) { return fn_v3(v.x, v.y, v.z); }

#define PLY_HEADER_MAX 65536

/* Bytes of one PLY scalar type, 0 for an unknown name. */
static unsigned ply_type_size(const char *t)
{
    static const struct { const char *name; unsigned size; } types[] = {
        {"char", 1},  {"uchar", 1},  {"int8", 1},   {"uint8", 1},  {"short", 2},   {"ushort", 2},
        {"int16", 2}, {"uint16", 2}, {"int", 4},    {"uint", 4},   {"int32", 4},   {"uint32", 4},
        {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
        if (strcmp(t, types[i].name) == 0) {
            return types[i].size;
        }
    }
    return 0;
}

/* A PLY header states its element counts, and Assimp reserves and loops over them before it finds
 * the data missing: a 200-byte file claiming 1e8 vertices costs minutes and gigabytes. So the
 * header is checked first: every line a PLY statement, and the counts against the bytes after the
 * header, which must hold at least the smallest body they need (binary: each scalar property and
 * each list's count; ASCII: one character and one separator per value). */
static fn_status check_ply_counts(fn_context *ctx, const char *path, const char *label, FILE *f)
{
    char *head = malloc(PLY_HEADER_MAX + 1);
    if (!head) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "%s: mesh '%s': out of memory", label, path);
    }
    size_t got = fread(head, 1, PLY_HEADER_MAX, f);
    head[got] = '\0';
    fn_status st = FN_OK;
    struct stat sb;
    /* the line "end_header" exactly: Assimp also loops on "end_headerx" */
    char *end = head;
    while ((end = strstr(end, "\nend_header")) && !(end[11] == '\n' || (end[11] == '\r' && end[12] == '\n'))) {
        end += 11;
    }
    end = end ? end + 1 : NULL;
    /* Assimp takes a file for PLY by its extension or by its first three bytes. */
    size_t plen = strlen(path);
    bool ply_name = plen >= 4 && strcasecmp(path + plen - 4, ".ply") == 0;
    if (!(ply_name || (got >= 3 && memcmp(head, "ply", 3) == 0)) || fstat(fileno(f), &sb) != 0) {
        free(head);
        return FN_OK;
    }
    if (!end) {
        /* Assimp's PLY reader loops for minutes (forever?) looking for it. */
        free(head);
        return fn_fail(ctx, FN_ERROR_INPUT, "%s: mesh '%s': PLY header without an end_header line in its first %d bytes",
                       label, path, PLY_HEADER_MAX);
    }
    char *body = strchr(end, '\n');
    uint64_t header_bytes = body ? (uint64_t)(body + 1 - head) : (uint64_t)got;
    uint64_t body_bytes = (uint64_t)sb.st_size > header_bytes ? (uint64_t)sb.st_size - header_bytes : 0;
    *end = '\0';
    bool ascii = strstr(head, "format ascii") != NULL;
    /* need = sum over elements of count x minimum bytes per element, saturating */
    double need = 0.0, count = 0.0, per_element = 0.0;
    char element[64] = "", worst[64] = "";
    double worst_count = 0.0;
    int lineno = 0;
    /* Every header line must be a PLY statement: Assimp loops for minutes on some that are not
     * (a line "ele+ent face 1" before a broken body, found by fuzzing). This refuses non-standard
     * lines Assimp would skip, such as Blender 2.47's "Created by ..."; the message names the line. */
    for (char *line = head, *next; st == FN_OK && line && *line; line = next) {
        next = strchr(line, '\n');
        if (next) {
            *next++ = '\0';
        }
        lineno++;
        size_t len = strlen(line);
        if (len > 0 && line[len - 1] == '\r') {
            line[len - 1] = '\0';
        }
        char word[32] = "", a[32] = "", b[32] = "", c[32] = "", d[32] = "";
        int n = sscanf(line, "%31s %31s %31s %31s %31s", word, a, b, c, d);
        bool ok;
        if (lineno == 1) {
            ok = strcmp(line, "ply") == 0;
        } else if (n <= 0 || strcmp(word, "comment") == 0 || strcmp(word, "obj_info") == 0) {
            ok = true;
        } else if (strcmp(word, "format") == 0) {
            ok = n == 3 && (strcmp(a, "ascii") == 0 || strcmp(a, "binary_little_endian") == 0 ||
                            strcmp(a, "binary_big_endian") == 0);
        } else if (strcmp(word, "element") == 0) {
            ok = n == 3 && strspn(b, "0123456789") == strlen(b);
            need += count * per_element;
            snprintf(element, sizeof element, "%s", a);
            count = ok ? strtod(b, NULL) : 0.0;
            per_element = 0.0;
            if (count > worst_count) {
                worst_count = count;
                snprintf(worst, sizeof worst, "%s", element);
            }
        } else if (strcmp(word, "property") == 0) {
            bool list = strcmp(a, "list") == 0;
            ok = element[0] && (list ? n == 5 && ply_type_size(b) && ply_type_size(c) : n == 3 && ply_type_size(a));
            per_element += ascii ? 2.0 : (double)ply_type_size(list ? b : a);
        } else {
            ok = false;
        }
        if (!ok) {
            st = fn_fail(ctx, FN_ERROR_INPUT, "%s: mesh '%s': PLY header line %d is not a PLY statement: '%.80s'",
                         label, path, lineno, line);
        }
    }
    need += count * per_element;
    if (ascii && need > 0.0) {
        need -= 1.0; /* the last value needs no separator */
    }
    if (st == FN_OK && need > (double)body_bytes) {
        st = fn_fail(ctx, FN_ERROR_INPUT,
                     "%s: mesh '%s': the PLY header declares %.0f %s elements (and others) needing at least "
                     "%.0f bytes, but only %llu bytes follow the header",
                     label, path, worst_count, worst, need, (unsigned long long)body_bytes);
    }
    free(head);
    return st;
}

/* A mesh that is the scene file itself would have Assimp parse JSON as geometry (and a format
 * that reads JSON could come back to the scene): refuse it by identity, not by name. */
static fn_status check_not_scene(fn_scene *scene, const char *path, const char *label, FILE *f)
{
    const char *scene_path = fn_scene_path(scene);
    struct stat mesh_st, scene_st;
    if (scene_path && scene_path[0] && fstat(fileno(f), &mesh_st) == 0 && stat(scene_path, &scene_st) == 0 &&
        mesh_st.st_dev == scene_st.st_dev && mesh_st.st_ino == scene_st.st_ino) {
        return fn_fail(scene->ctx, FN_ERROR_INPUT, "%s: mesh '%s' is the scene file itself", label, path);
    }
    return FN_OK;
}

fn_status fn_mesh_import(fn_scene *scene, const char *path, const char *label, uint32_t material)
{
    fn_context *ctx = scene->ctx;
    /* Assimp's own message for a missing file is vague; ask the system first. */
    FILE *f = fopen(path, "rb");
    if (!f) {
        return fn_fail(ctx, FN_ERROR_IO, "%s: cannot open mesh '%s': %s", label, path, strerror(errno));
    }
    fn_status checked = check_not_scene(scene, path, label, f);
    if (checked == FN_OK) {
        checked = check_ply_counts(ctx, path, label, f);
    }
    fclose(f);
    if (checked != FN_OK) {
        return checked;
    }

    /* Import with validation only, check what post-processing trusts, then post-process:
     * Triangulate crashed on a face naming vertex 2^32 - 1 (validation catches it) and aborts on a
     * mesh whose primitive types claim polygons it does not have; and aiApplyPostProcessing
     * crashes when a step fails, as on a mesh without triangles (all found by fuzzing). No
     * aiProcess_FindDegenerates or fix-ups: we check and count degenerates ourselves.
     * PreTransformVertices applies node transforms, so every mesh lands in scene space. */
    const struct aiScene *ai = aiImportFile(path, aiProcess_ValidateDataStructure);
    if (!ai) {
        return fn_fail(ctx, FN_ERROR_INPUT, "%s: cannot read mesh '%s': %s", label, path, aiGetErrorString());
    }
    uint64_t polygons = 0;
    for (unsigned mi = 0; mi < ai->mNumMeshes; ++mi) {
        const struct aiMesh *mesh = ai->mMeshes[mi];
        bool larger = false;
        for (unsigned fi = 0; fi < mesh->mNumFaces; ++fi) {
            polygons += mesh->mFaces[fi].mNumIndices >= 3;
            larger = larger || mesh->mFaces[fi].mNumIndices > 3;
        }
        if ((mesh->mPrimitiveTypes & aiPrimitiveType_POLYGON) && !larger) {
            aiReleaseImport(ai);
            return fn_fail(ctx, FN_ERROR_INPUT, "%s: mesh '%s': mesh %u claims polygons but has none", label, path,
                           mi);
        }
    }
    if (polygons == 0) {
        aiReleaseImport(ai);
        return fn_fail(ctx, FN_ERROR_INPUT, "%s: mesh '%s' has no triangles", label, path);
    }
    ai = aiApplyPostProcessing(ai, aiProcess_Triangulate | aiProcess_PreTransformVertices);
    if (!ai) { /* Assimp has released the scene */
        return fn_fail(ctx, FN_ERROR_INPUT, "%s: cannot read mesh '%s': %s", label, path, aiGetErrorString());
    }
    uint64_t kept = 0, degenerate = 0;
    fn_status status = FN_OK;
    for (unsigned mi = 0; mi < ai->mNumMeshes && status == FN_OK; ++mi) {
        const struct aiMesh *mesh = ai->mMeshes[mi];
        for (unsigned vi = 0; vi < mesh->mNumVertices; ++vi) {
            if (!fn_vec3_is_finite(to_vec3(mesh->mVertices[vi]))) {
                status = fn_fail(ctx, FN_ERROR_INPUT, "%s: mesh '%s': vertex %u of mesh %u is not finite (%g, %g, %g)",
                                 label, path, vi, mi, (double)mesh->mVertices[vi].x, (double)mesh->mVertices[vi].y,
                                 (double)mesh->mVertices[vi].z);
                break;
            }
        }
        for (unsigned fi = 0; fi < mesh->mNumFaces && status == FN_OK; ++fi) {
            const struct aiFace *face = &mesh->mFaces[fi];
            if (face->mNumIndices != 3) {
                continue; /* points and lines: nothing to render */
            }
            if (face->mIndices[0] >= mesh->mNumVertices || face->mIndices[1] >= mesh->mNumVertices ||
                face->mIndices[2] >= mesh->mNumVertices) {
                status = fn_fail(ctx, FN_ERROR_INPUT, "%s: mesh '%s': face %u refers to a missing vertex", label,
                                 path, fi);
                break;
            }
            fn_triangle tri = {to_vec3(mesh->mVertices[face->mIndices[0]]),
                               to_vec3(mesh->mVertices[face->mIndices[1]]),
                               to_vec3(mesh->mVertices[face->mIndices[2]])};
            if (!(fn_triangle_area(&tri) > 0.0f)) {
                degenerate++;
                continue;
            }
            status = fn_scene_add_triangle(scene, &tri, material);
            if (status == FN_OK && mesh->mTextureCoords[0]) {
                const struct aiVector3D *tc = mesh->mTextureCoords[0];
                float uv[6];
                for (int k = 0; k < 3; ++k) {
                    uv[2 * k] = tc[face->mIndices[k]].x;
                    uv[2 * k + 1] = tc[face->mIndices[k]].y;
                }
                status = fn_scene_set_triangle_uv(scene, scene->ntriangles - 1, uv);
            }
            kept++;
        }
    }
    aiReleaseImport(ai);
    if (status != FN_OK) {
        return status;
    }
    if (degenerate > 0) {
        fn_warn(ctx, "%s: mesh '%s': dropped %llu degenerate (zero-area) triangles of %llu", label, path,
                (unsigned long long)degenerate, (unsigned long long)(degenerate + kept));
    }
    if (kept == 0) {
        return fn_fail(ctx, FN_ERROR_INPUT, "%s: mesh '%s' has no triangles%s", label, path,
                       degenerate ? " (all were degenerate)" : "");
    }
    return FN_OK;
}
