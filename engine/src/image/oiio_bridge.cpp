// oiio_bridge.cpp: the extern "C" layer over OpenImageIO (see oiio_bridge.h). No exception may
// cross into C, so every entry point catches everything.
#include "oiio_bridge.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <strings.h>
#include <vector>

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

// OpenEXR 3.1 reads most attribute values by their type, not by the size the file states: a chlist
// is read up to its empty name, a preview by its own width and height, a box2i as 16 bytes. Where
// that disagrees with the stated size, OpenEXR goes on reading the header from another place than
// our walk does (a 1.3 KB file then had OpenEXR allocate a 1.6 GB opaque attribute). So a value
// of one of those types must fill its stated size exactly. f is at the value and is left there.
bool value_fits_type(FILE *f, const std::string &name, const std::string &type, uint32_t size, std::string &why)
{
    static const struct { const char *type; uint32_t size; } fixed[] = {
        {"box2i", 16}, {"box2f", 16}, {"v2i", 8}, {"v2f", 8}, {"v2d", 16}, {"v3i", 12}, {"v3f", 12},
        {"v3d", 24}, {"int", 4}, {"float", 4}, {"double", 8}, {"rational", 8}, {"timecode", 8},
        {"keycode", 28}, {"chromaticities", 32}, {"m33f", 36}, {"m33d", 72}, {"m44f", 64}, {"m44d", 128},
        {"compression", 1}, {"lineOrder", 1}, {"envmap", 1}, {"deepImageState", 1}, {"tiledesc", 9}};
    for (const auto &t : fixed) {
        if (type == t.type) {
            if (size != t.size) {
                why = "EXR header attribute '" + name + "' of type " + type + " has " + std::to_string(size) +
                      " bytes, not " + std::to_string(t.size);
                return false;
            }
            return true;
        }
    }
    if (type != "chlist" && type != "preview" && type != "stringvector") {
        return true; // read by the stated size
    }
    long start = std::ftell(f);
    std::vector<unsigned char> v(size);
    if (std::fread(v.data(), 1, size, f) != size || std::fseek(f, start, SEEK_SET) != 0) {
        why = "EXR header attribute '" + name + "' is cut off";
        return false;
    }
    auto u32 = [&](size_t k) {
        return v[k] | (v[k + 1] << 8) | (v[k + 2] << 16) | (static_cast<uint32_t>(v[k + 3]) << 24);
    };
    size_t used = 0;
    bool ok = true;
    if (type == "chlist") { // entries of name, 0, and 16 bytes; an empty name ends the list
        while (ok && used < size && v[used] != 0) {
            while (used < size && v[used] != 0) {
                used++;
            }
            used += 17;
            ok = used <= size;
        }
        ok = ok && used + 1 == size;
    } else if (type == "preview") { // width, height, then 4 bytes per pixel
        ok = size >= 8 && static_cast<uint64_t>(u32(0)) * u32(4) * 4 == size - 8;
    } else { // stringvector: strings of a 32-bit length and their bytes
        while (ok && used < size) {
            ok = used + 4 <= size && u32(used) <= size - used - 4;
            used += ok ? 4 + u32(used) : 0;
        }
    }
    if (!ok) {
        why = "EXR header attribute '" + name + "' of type " + type + " does not fill its " +
              std::to_string(size) + " bytes";
    }
    return ok;
}

// OpenEXR allocates each header attribute at the size the file states before it reads the value,
// so a 1 KB file can make it allocate and clear gigabytes (found by fuzzing). Before OIIO opens a
// file that starts with the EXR magic number, walk its headers (name, type, 32-bit size, value;
// an empty name ends a header; a multi-part file ends with an empty header) and require every
// size to fit in what is left of the file. Other files go to OIIO unchecked.
bool exr_headers_fit(const char *path, size_t max_bytes, std::string &why)
{
    std::unique_ptr<FILE, int (*)(FILE *)> f(std::fopen(path, "rb"), std::fclose);
    if (!f) {
        return true; // OIIO reports the missing file
    }
    unsigned char magic[8];
    if (std::fread(magic, 1, 8, f.get()) != 8 || magic[0] != 0x76 || magic[1] != 0x2f || magic[2] != 0x31 ||
        magic[3] != 0x01) {
        return true;
    }
    if (std::fseek(f.get(), 0, SEEK_END) != 0) {
        return true;
    }
    long end = std::ftell(f.get());
    std::fseek(f.get(), 8, SEEK_SET);
    bool multipart = (magic[5] & 0x10) != 0, tiled = (magic[5] & 0x02) != 0;
    // A scanline image's chunk offset table (8 bytes per chunk) follows the header; OpenEXR
    // allocates and fills it from the dataWindow the header states (a 1.3 KB file took 48 s).
    int64_t height = 0, width = 0, tile_width = 0, tile_height = 0;
    int lines_per_chunk = 1;
    // OpenEXR fills a missing attribute with its default (a 64 x 64 data window), which our walk
    // would not see: the first header must have every attribute the format requires.
    struct { const char *name, *type; bool seen; } required[] = {
        {"channels", "chlist", false},        {"compression", "compression", false},
        {"dataWindow", "box2i", false},       {"displayWindow", "box2i", false},
        {"lineOrder", "lineOrder", false},    {"pixelAspectRatio", "float", false},
        {"screenWindowCenter", "v2f", false}, {"screenWindowWidth", "float", false},
        {"tiles", "tiledesc", !tiled}};
    for (int header = 0;; header++) {
        for (int attr = 0;; attr++) {
            std::string name, type;
            int c;
            while ((c = std::fgetc(f.get())) > 0 && name.size() < 256) {
                name.push_back(static_cast<char>(c));
            }
            if (c == EOF) {
                why = "EXR header ends early";
                return false;
            }
            if (name.empty()) {
                if (attr == 0 && header > 0) {
                    return true; // the empty header that ends a multi-part file
                }
                break;
            }
            while ((c = std::fgetc(f.get())) > 0 && type.size() < 256) {
                type.push_back(static_cast<char>(c));
            }
            unsigned char b[4];
            if (c != 0 || std::fread(b, 1, 4, f.get()) != 4) {
                why = "EXR header attribute '" + name + "' is cut off";
                return false;
            }
            uint32_t size = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
            long left = end - std::ftell(f.get());
            if (size > 0x7fffffffu || static_cast<long>(size) > left) {
                why = "EXR header attribute '" + name + "' claims " + std::to_string(size) + " bytes but only " +
                      std::to_string(left) + " are left in the file";
                return false;
            }
            if (!value_fits_type(f.get(), name, type, size, why)) {
                return false;
            }
            if (header == 0) {
                for (auto &r : required) {
                    r.seen = r.seen || (name == r.name && type == r.type);
                }
            }
            if (header == 0 && ((name == "dataWindow" && type == "box2i" && size == 16) ||
                                (name == "compression" && type == "compression" && size == 1) ||
                                (name == "tiles" && type == "tiledesc" && size == 9))) {
                unsigned char v[16];
                if (std::fread(v, 1, size, f.get()) != size) {
                    why = "EXR header attribute '" + name + "' is cut off";
                    return false;
                }
                auto u32 = [&](int k) {
                    return v[4 * k] | (v[4 * k + 1] << 8) | (v[4 * k + 2] << 16) |
                           (static_cast<uint32_t>(v[4 * k + 3]) << 24);
                };
                if (size == 9) {
                    tile_width = u32(0);
                    tile_height = u32(1);
                } else if (size == 1) {
                    // NONE, RLE, ZIPS: 1 line; ZIP, PXR24: 16; PIZ, B44, B44A, DWAA: 32; DWAB: 256
                    static const int lines[] = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
                    lines_per_chunk = v[0] < 10 ? lines[v[0]] : 1;
                } else {
                    auto i32 = [&](int k) { return static_cast<int32_t>(u32(k)); };
                    width = static_cast<int64_t>(i32(2)) - i32(0) + 1;
                    height = static_cast<int64_t>(i32(3)) - i32(1) + 1;
                }
                continue;
            }
            std::fseek(f.get(), static_cast<long>(size), SEEK_CUR);
        }
        if (header == 0) {
            for (const auto &r : required) {
                if (!r.seen) {
                    why = std::string("EXR header has no attribute '") + r.name + "' of type " + r.type;
                    return false;
                }
            }
        }
        if (!multipart) {
            if (width <= 0 || height <= 0) {
                return true; // OIIO reports the bad data window
            }
            // OpenEXR allocates and clears a buffer of whole chunks (up to 256 lines) at open,
            // so a 1.2 KB file of 7602180 x 5 pixels took over 10 s under ASan: the image, or its
            // first chunk when that is larger, in one float channel must fit the read's limit.
            double pixels = static_cast<double>(width) * static_cast<double>(std::max<int64_t>(height, lines_per_chunk));
            if (pixels * sizeof(float) > static_cast<double>(max_bytes)) {
                why = "EXR image of " + std::to_string(width) + " x " + std::to_string(height) +
                      " pixels needs more than the limit of " + std::to_string(max_bytes) + " bytes";
                return false;
            }
            long left = end - std::ftell(f.get());
            int64_t chunks = (height + lines_per_chunk - 1) / lines_per_chunk;
            if (tiled) {
                // OpenEXR allocates a buffer of one whole tile per thread before reading any: a
                // 1.3 KB file declaring 4 x 50331652 tiles asked for 2.4 GB. A tile larger than
                // both the image and 256 x 256 pixels has no use.
                double tile_pixels = static_cast<double>(tile_width) * static_cast<double>(tile_height);
                if (tile_width <= 0 || tile_height <= 0 ||
                    tile_pixels > std::max(static_cast<double>(width) * static_cast<double>(height), 65536.0)) {
                    why = "EXR header declares tiles of " + std::to_string(tile_width) + " x " +
                          std::to_string(tile_height) + " pixels for an image of " + std::to_string(width) +
                          " x " + std::to_string(height);
                    return false;
                }
                // the first level's tiles alone; mipmap and ripmap levels add more
                chunks = ((width + tile_width - 1) / tile_width) * ((height + tile_height - 1) / tile_height);
            }
            if (chunks > left / 8) {
                why = "EXR header declares " + std::to_string(width) + " x " + std::to_string(height) +
                      " pixels in " + std::to_string(chunks) + " chunks, but the file has only " +
                      std::to_string(left) + " bytes for their offsets";
                return false;
            }
            return true;
        }
    }
}

// Whether a file with one of the extensions we read starts with that format's magic number:
// OIIO's create() hands a file its reader rejects to every other reader it has (an empty .exr
// reached the DICOM reader, seconds under ASan). Other extensions are not checked.
bool magic_matches_extension(const char *path, std::string &why)
{
    static const struct { const char *ext, *format, *magic; size_t len; } formats[] = {
        {".exr", "OpenEXR", "\x76\x2f\x31\x01", 4}, {".png", "PNG", "\x89PNG", 4},
        {".jpg", "JPEG", "\xff\xd8\xff", 3},         {".jpeg", "JPEG", "\xff\xd8\xff", 3},
        {".hdr", "Radiance HDR", "#?", 2}};
    std::string name(path);
    for (const auto &f : formats) {
        size_t n = std::strlen(f.ext);
        if (name.size() < n || strcasecmp(name.c_str() + name.size() - n, f.ext) != 0) {
            continue;
        }
        std::unique_ptr<FILE, int (*)(FILE *)> file(std::fopen(path, "rb"), std::fclose);
        if (!file) {
            return true; // OIIO reports the missing file
        }
        unsigned char head[8] = {0};
        size_t got = std::fread(head, 1, f.len, file.get());
        if (got != f.len || std::memcmp(head, f.magic, f.len) != 0) {
            why = std::string(f.format) + " file expected by its name, but it is " + (got == 0 ? "empty" : "not one");
            return false;
        }
        return true;
    }
    return true;
}

// Opens with the reader the extension names only: ImageInput::open would hand a file that reader
// rejects to every other format OIIO has (HEIF, TIFF, ...), which is slow and widens what a
// broken file reaches. Without a known extension, OIIO guesses from the content.
std::unique_ptr<OIIO::ImageInput> open_input(const char *path)
{
    std::string why;
    if (!magic_matches_extension(path, why)) {
        throw std::runtime_error(why);
    }
    auto in = OIIO::ImageInput::create(path, false);
    if (!in) {
        return OIIO::ImageInput::open(path);
    }
    OIIO::ImageSpec spec;
    if (!in->open(path, spec)) {
        std::string message = in->geterror();
        throw std::runtime_error(message.empty() ? std::string("cannot open ") + path : message);
    }
    return in;
}

int read_image(const char *path, size_t max_bytes, int *width, int *height, int *nchannels, char ***names_out,
               float **pixels_out, char *err, size_t errlen)
{
    std::string why;
    if (!exr_headers_fit(path, max_bytes, why)) {
        set_error(err, errlen, why);
        return FN_OIIO_ERROR;
    }
    auto in = open_input(path);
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
    if (w * h * nch * sizeof(float) > max_bytes) {
        set_error(err, errlen, std::to_string(w) + "x" + std::to_string(h) + " pixels of " + std::to_string(nch) +
                                   " channels need " + std::to_string(w * h * nch * sizeof(float)) +
                                   " bytes as float, more than the limit of " + std::to_string(max_bytes));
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
    std::string why;
    if (!exr_headers_fit(path, SIZE_MAX, why)) {
        set_error(err, errlen, why);
        return FN_OIIO_ERROR;
    }
    auto in = open_input(path);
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

extern "C" int fn_oiio_read_limited(const char *path, size_t max_bytes, int *width, int *height, int *nchannels,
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
        return read_image(path, max_bytes, width, height, nchannels, channel_names_out, pixels_out, err, errlen);
    });
}

extern "C" int fn_oiio_read(const char *path, int *width, int *height, int *nchannels,
                            char ***channel_names_out, float **pixels_out, char *err, size_t errlen)
{
    return fn_oiio_read_limited(path, SIZE_MAX, width, height, nchannels, channel_names_out, pixels_out, err,
                                errlen);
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
