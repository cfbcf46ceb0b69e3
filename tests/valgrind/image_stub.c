/* A stand-in for the OpenImageIO bridge (oiio_bridge.h), linked only into furnace-memcheck, the
 * furnace command that Valgrind runs. Debian 12's OpenImageIO loads libjxl and with it libhwy,
 * whose start-up code executes RDTSCP, an instruction Valgrind 3.19 cannot decode (SIGILL before
 * main). Defining every bridge symbol here keeps oiio_bridge.o, and with --as-needed OpenImageIO,
 * out of the binary. Images are written as a small raw float file through the same atomic path,
 * so everything but OIIO itself runs under Memcheck; OIIO's side is covered by the ASan build. */
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image/oiio_bridge.h"

static void set_error(char *err, size_t errlen, const char *message)
{
    if (err && errlen > 0) {
        snprintf(err, errlen, "%s", message);
    }
}

int fn_oiio_write(const char *path, const char *format, int width, int height, int nchannels,
                  const char *const *channel_names, const float *pixels, const char *const *attr_names,
                  const char *const *attr_values, int nattrs, char *err, size_t errlen)
{
    FILE *f = fopen(path, "wb");
    if (!f) {
        set_error(err, errlen, "cannot open");
        return FN_OIIO_ERROR;
    }
    /* a text header naming everything a real writer would use, then the pixels */
    fprintf(f, "furnace-memcheck %s %d %d %d\n", format, width, height, nchannels);
    for (int c = 0; c < nchannels; c++) {
        fprintf(f, "channel %s\n", channel_names[c]);
    }
    for (int a = 0; a < nattrs; a++) {
        fprintf(f, "%s=%s\n", attr_names[a], attr_values[a]);
    }
    size_t n = (size_t)width * (size_t)height * (size_t)nchannels;
    bool ok = fwrite(pixels, sizeof(float), n, f) == n;
    ok = fclose(f) == 0 && ok;
    if (!ok) {
        set_error(err, errlen, "write failed");
    }
    return ok ? FN_OIIO_OK : FN_OIIO_ERROR;
}

int fn_oiio_read_limited(const char *path, size_t max_bytes, int *width, int *height, int *nchannels,
                         char ***channel_names_out, float **pixels_out, char *err, size_t errlen)
{
    (void)path;
    (void)max_bytes;
    *width = *height = *nchannels = 0;
    *channel_names_out = NULL;
    *pixels_out = NULL;
    set_error(err, errlen, "furnace-memcheck reads no images");
    return FN_OIIO_ERROR;
}

int fn_oiio_read(const char *path, int *width, int *height, int *nchannels, char ***channel_names_out,
                 float **pixels_out, char *err, size_t errlen)
{
    return fn_oiio_read_limited(path, 0, width, height, nchannels, channel_names_out, pixels_out, err, errlen);
}

void fn_oiio_free_image(char **channel_names, int nchannels, float *pixels)
{
    if (channel_names) {
        for (int c = 0; c < nchannels; c++) {
            free(channel_names[c]);
        }
        free(channel_names);
    }
    free(pixels);
}

int fn_oiio_read_attr(const char *path, const char *name, char **value_out, char *err, size_t errlen)
{
    (void)path;
    (void)name;
    *value_out = NULL;
    set_error(err, errlen, "furnace-memcheck reads no images");
    return FN_OIIO_ERROR;
}
