/* Fuzz target: reading an EXR through the OpenImageIO bridge (fn_oiio_read and fn_oiio_read_attr),
 * the path that reads renders and references back. */
#include <stdlib.h>
#include <string.h>

#include "fuzz_support.h"
#include "image/oiio_bridge.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[512], err[512];
    if (!fuzz_write("image.exr", data, size, path, sizeof path)) {
        return 0;
    }
    int w = 0, h = 0, nch = 0;
    char **names = NULL;
    float *pixels = NULL;
    /* 4 MiB of pixels: larger declared images are refused before allocation (bigger buffers would
     * only slow the fuzzer down clearing memory) */
    if (fn_oiio_read_limited(path, 4u << 20, &w, &h, &nch, &names, &pixels, err, sizeof err) == FN_OIIO_OK) {
        /* every pixel value must be readable memory of the size reported */
        volatile float sink = 0.0f;
        for (size_t i = 0; i < (size_t)w * (size_t)h * (size_t)nch; i += 97) {
            sink += pixels[i];
        }
        for (int c = 0; c < nch; c++) {
            sink += (float)strlen(names[c]);
        }
        (void)sink;
        /* furnace reads the header attributes of images it reads (compare); images larger than the
         * cap would only slow the fuzzer down in OpenEXR's chunk buffers */
        char *value = NULL;
        if (fn_oiio_read_attr(path, "furnace:spp", &value, err, sizeof err) == FN_OIIO_OK) {
            (void)strlen(value);
        }
        free(value);
    }
    fn_oiio_free_image(names, nch, pixels);
    return 0;
}
