// oiio_bridge.cpp: the extern "C" layer over OpenImageIO (see oiio_bridge.h). No exception may
// cross into C, so every entry point catches everything.
#include "oiio_bridge.h"

#include <OpenImageIO/imageio.h>

#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <string>

namespace {

void set_error(char *err, size_t errlen, const std::string &message)
{
    if (!err || errlen == 0) {
        return;
    }
    std::string text = message.empty() ? std::string("unknown OpenImageIO error") : message;
    // OIIO messages often end in a newline; ours are embedded in one-line messages.
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) {
        text.pop_back();
    }
    size_t n = text.size() < errlen - 1 ? text.size() : errlen - 1;
    std::memcpy(err, text.data(), n);
    err[n] = '\0';
}

char *copy_string(const std::string &s)
{
    char *copy = static_cast<char *>(std::malloc(s.size() + 1));
    if (!copy) {
        throw std::bad_alloc();
    }
    std::memcpy(copy, s.c_str(), s.size() + 1);
    return copy;
}

struct free_deleter {
    void operator()(void *p) const { std::free(p); }
};

int write_image(const char *path, const char *format, int width, int height, int nchannels,
                const char *const *channel_names, const float *pixels,
                const char *const *attr_names, const char *const *attr_values, int nattrs,
                char *err, size_t errlen)
{
    if (!path || !format || width <= 0 || height <= 0 || nchannels <= 0 || !channel_names ||
        !pixels || nattrs < 0 || (nattrs > 0 && (!attr_names || !attr_values))) {
        set_error(err, errlen, "fn_oiio_write: invalid arguments");
        return FN_OIIO_ERROR;
    }
    bool exr = std::strcmp(format, "openexr") == 0;
    if (!exr && std::strcmp(format, "png") != 0) {
        set_error(err, errlen, std::string("unsupported image format \"") + format + "\"");
        return FN_OIIO_ERROR;
    }
    auto out = OIIO::ImageOutput::create(format);
    if (!out) {
        set_error(err, errlen, OIIO::geterror());
        return FN_OIIO_ERROR;
    }
    OIIO::ImageSpec spec(width, height, nchannels, exr ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
    // The constructor invents names and calls channel 3 alpha; the caller's names decide.
    spec.alpha_channel = -1;
    for (int c = 0; c < nchannels; c++) {
        spec.channelnames[c] = channel_names[c];
        if (spec.channelnames[c] == "A") {
            spec.alpha_channel = c;
        }
    }
    for (int i = 0; i < nattrs; i++) {
        spec.attribute(attr_names[i], OIIO::string_view(attr_values[i]));
    }
    if (exr) {
        // Set last so a caller's attribute cannot make the file lossy.
        spec.attribute("compression", "zip");
    }
    if (!out->open(path, spec)) {
        set_error(err, errlen, out->geterror());
        return FN_OIIO_ERROR;
    }
    if (!out->write_image(OIIO::TypeDesc::FLOAT, pixels)) {
        set_error(err, errlen, out->geterror());
        out->close();
        return FN_OIIO_ERROR;
    }
    if (!out->close()) {
        set_error(err, errlen, out->geterror());
        return FN_OIIO_ERROR;
    }
    return FN_OIIO_OK;
}

int read_image(const char *path, int *width, int *height, int *nchannels, char ***names_out,
               float **pixels_out, char *err, size_t errlen)
{
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        set_error(err, errlen, OIIO::geterror());
        return FN_OIIO_ERROR;
    }
    const OIIO::ImageSpec &spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth != 1) {
        set_error(err, errlen, "not a 2D image with at least one channel");
        return FN_OIIO_ERROR;
    }
    size_t w = static_cast<size_t>(spec.width);
    size_t h = static_cast<size_t>(spec.height);
    size_t nch = static_cast<size_t>(spec.nchannels);
    if (w > SIZE_MAX / h || w * h > SIZE_MAX / nch / sizeof(float)) {
        set_error(err, errlen, "image too large");
        return FN_OIIO_ERROR;
    }
    std::unique_ptr<float, free_deleter> pixels(static_cast<float *>(std::malloc(w * h * nch * sizeof(float))));
    if (!pixels) {
        throw std::bad_alloc();
    }
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.get())) {
        set_error(err, errlen, in->geterror());
        return FN_OIIO_ERROR;
    }
    std::unique_ptr<char *, free_deleter> names(static_cast<char **>(std::calloc(nch, sizeof(char *))));
    if (!names) {
        throw std::bad_alloc();
    }
    try {
        for (size_t c = 0; c < nch; c++) {
            names.get()[c] = copy_string(spec.channelnames[c]);
        }
    } catch (...) {
        for (size_t c = 0; c < nch; c++) {
            std::free(names.get()[c]);
        }
        throw;
    }
    in->close();
    *width = spec.width;
    *height = spec.height;
    *nchannels = spec.nchannels;
    *names_out = names.release();
    *pixels_out = pixels.release();
    return FN_OIIO_OK;
}

int read_attr(const char *path, const char *name, char **value_out, char *err, size_t errlen)
{
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        set_error(err, errlen, OIIO::geterror());
        return FN_OIIO_ERROR;
    }
    const OIIO::ParamValue *p = in->spec().find_attribute(name);
    if (!p) {
        set_error(err, errlen, std::string("no attribute \"") + name + "\"");
        return FN_OIIO_NOT_FOUND;
    }
    // get_string() would quote a string value; take it verbatim instead.
    std::string value = (p->type() == OIIO::TypeString) ? p->get<OIIO::ustring>().string() : p->get_string();
    *value_out = copy_string(value);
    return FN_OIIO_OK;
}

// Runs f, turning any exception into FN_OIIO_ERROR with its message.
template <typename F> int guarded(char *err, size_t errlen, F f)
{
    try {
        return f();
    } catch (const std::exception &e) {
        set_error(err, errlen, e.what());
    } catch (...) {
        set_error(err, errlen, "unknown C++ exception in OpenImageIO");
    }
    return FN_OIIO_ERROR;
}

} // namespace

extern "C" int fn_oiio_write(const char *path, const char *format, int width, int height,
                             int nchannels, const char *const *channel_names, const float *pixels,
                             const char *const *attr_names, const char *const *attr_values,
                             int nattrs, char *err, size_t errlen)
{
    return guarded(err, errlen, [&] {
        return write_image(path, format, width, height, nchannels, channel_names, pixels,
                           attr_names, attr_values, nattrs, err, errlen);
    });
}

extern "C" int fn_oiio_read(const char *path, int *width, int *height, int *nchannels,
                            char ***channel_names_out, float **pixels_out, char *err, size_t errlen)
{
    if (!path || !width || !height || !nchannels || !channel_names_out || !pixels_out) {
        set_error(err, errlen, "fn_oiio_read: invalid arguments");
        return FN_OIIO_ERROR;
    }
    *width = *height = *nchannels = 0;
    *channel_names_out = nullptr;
    *pixels_out = nullptr;
    return guarded(err, errlen, [&] {
        return read_image(path, width, height, nchannels, channel_names_out, pixels_out, err, errlen);
    });
}

extern "C" void fn_oiio_free_image(char **channel_names, int nchannels, float *pixels)
{
    if (channel_names) {
        for (int c = 0; c < nchannels; c++) {
            std::free(channel_names[c]);
        }
        std::free(channel_names);
    }
    std::free(pixels);
}

extern "C" int fn_oiio_read_attr(const char *path, const char *name, char **value_out, char *err,
                                 size_t errlen)
{
    if (!path || !name || !value_out) {
        set_error(err, errlen, "fn_oiio_read_attr: invalid arguments");
        return FN_OIIO_ERROR;
    }
    *value_out = nullptr;
    return guarded(err, errlen, [&] { return read_attr(path, name, value_out, err, errlen); });
}
