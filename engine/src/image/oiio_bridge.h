/* oiio_bridge.h: the C face of the only C++ in furnace, a thin layer over OpenImageIO.
 * Plain C types only. Every function catches all C++ exceptions; on failure it returns
 * FN_OIIO_ERROR and puts a message (OIIO's text, NUL-terminated, truncated) into err. */
#ifndef FN_OIIO_BRIDGE_H
#define FN_OIIO_BRIDGE_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

enum {
    FN_OIIO_OK = 0,
    FN_OIIO_ERROR = -1,
    FN_OIIO_NOT_FOUND = 1 /* fn_oiio_read_attr: the header has no such attribute */
};

/* Writes one image. format is "openexr" (32-bit float, zip compression) or "png" (8-bit: the
 * float values are expected in [0, 1], already encoded, and are scaled by 255 and rounded).
 * pixels are interleaved, nchannels per pixel, row 0 at the top. Each attr_names[i] is written
 * to the header as a string attribute with value attr_values[i]. The format is given explicitly,
 * so path's extension does not matter. */
int fn_oiio_write(const char *path, const char *format, int width, int height, int nchannels,
                  const char *const *channel_names, const float *pixels,
                  const char *const *attr_names, const char *const *attr_values, int nattrs,
                  char *err, size_t errlen);

/* Reads the first subimage of any format OIIO knows, converted to float, interleaved, row 0 at
 * the top. On success the caller owns *channel_names_out (nchannels strings) and *pixels_out
 * and frees them with fn_oiio_free_image; on failure the outputs are NULL/0. */
int fn_oiio_read(const char *path, int *width, int *height, int *nchannels,
                 char ***channel_names_out, float **pixels_out, char *err, size_t errlen);
/* As fn_oiio_read, but refuses (before allocating) an image whose float pixels would take more than
 * max_bytes: a small file can declare a huge image. */
int fn_oiio_read_limited(const char *path, size_t max_bytes, int *width, int *height, int *nchannels,
                         char ***channel_names_out, float **pixels_out, char *err, size_t errlen);
void fn_oiio_free_image(char **channel_names, int nchannels, float *pixels); /* accepts NULL */

/* Reads one header attribute of the first subimage as a string (non-string attributes are
 * formatted by OIIO). On FN_OIIO_OK *value_out is a malloc'd string the caller free()s;
 * otherwise it is NULL. Returns FN_OIIO_NOT_FOUND when the header lacks the attribute. */
int fn_oiio_read_attr(const char *path, const char *name, char **value_out, char *err,
                      size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
