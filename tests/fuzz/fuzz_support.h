/* Shared by the fuzz targets: a private temporary folder, and a file in it that holds the input.
 * The library reads files (scenes, meshes, images by path), so each input is written to a file and
 * the real path-based entry point is called. A fuzz process runs one input at a time; the folder is
 * made once per process and kept in a static, which is fine for a test driver. */
#ifndef FN_FUZZ_SUPPORT_H
#define FN_FUZZ_SUPPORT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char fuzz_dir_path[256];

/* Removes the folder and the files the targets write into it, when the process exits. */
static void fuzz_dir_remove(void)
{
    static const char *const names[] = {"cube.obj", "scene.json", "mesh.obj", "mesh.ply", "image.exr"};
    char path[512];
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        snprintf(path, sizeof path, "%s/%s", fuzz_dir_path, names[i]);
        unlink(path);
    }
    rmdir(fuzz_dir_path);
}

/* The per-process folder, made on first use ("" if it cannot be made, so the caller skips). */
static inline const char *fuzz_dir(void)
{
    if (!fuzz_dir_path[0]) {
        const char *base = getenv("TMPDIR");
        snprintf(fuzz_dir_path, sizeof fuzz_dir_path, "%s/furnace-fuzz-XXXXXX", base && base[0] ? base : "/tmp");
        if (mkdtemp(fuzz_dir_path)) {
            atexit(fuzz_dir_remove);
        } else {
            fuzz_dir_path[0] = '\0';
        }
    }
    return fuzz_dir_path;
}

/* Writes data to DIR/name; returns the path in buf, or NULL on failure. */
static inline const char *fuzz_write(const char *name, const uint8_t *data, size_t size, char *buf, size_t cap)
{
    const char *dir = fuzz_dir();
    if (!dir[0]) {
        return NULL;
    }
    snprintf(buf, cap, "%s/%s", dir, name);
    FILE *f = fopen(buf, "wb");
    if (!f) {
        return NULL;
    }
    size_t put = size ? fwrite(data, 1, size, f) : 0;
    bool ok = fclose(f) == 0 && put == size;
    return ok ? buf : NULL;
}

static inline void fuzz_ignore_warning(void *user, const char *message)
{
    (void)user;
    (void)message;
}

#endif
