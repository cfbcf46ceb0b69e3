/* PLY files checked against their own header before Assimp reads them (see ply_check.h). */
#include "ply_check.h"

#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#define PLY_HEADER_MAX 65536
#define PLY_MAX_ELEMENTS 64
#define PLY_MAX_PROPERTIES 64

typedef struct ply_type {
    const char *name;
    unsigned size;
    bool is_float, is_signed;
} ply_type;

static const ply_type ply_types[] = {
    {"char", 1, false, true},     {"uchar", 1, false, false},  {"int8", 1, false, true},
    {"uint8", 1, false, false},   {"short", 2, false, true},   {"ushort", 2, false, false},
    {"int16", 2, false, true},    {"uint16", 2, false, false}, {"int", 4, false, true},
    {"uint", 4, false, false},    {"int32", 4, false, true},   {"uint32", 4, false, false},
    {"float", 4, true, true},     {"float32", 4, true, true},  {"double", 8, true, true},
    {"float64", 8, true, true}};

static const ply_type *find_type(const char *name)
{
    for (size_t i = 0; i < sizeof ply_types / sizeof ply_types[0]; i++) {
        if (strcmp(name, ply_types[i].name) == 0) {
            return &ply_types[i];
        }
    }
    return NULL;
}

typedef struct ply_property {
    char name[32];
    const ply_type *type;       /* of a scalar, or of a list's items */
    const ply_type *count_type; /* NULL for a scalar */
    bool vertex_index;          /* a face's list of vertex indices */
} ply_property;

typedef struct ply_element {
    char name[32];
    uint64_t count;
    ply_property props[PLY_MAX_PROPERTIES];
    int nprops;
} ply_element;

typedef struct ply_header {
    enum { PLY_ASCII, PLY_LITTLE, PLY_BIG } format;
    ply_element elements[PLY_MAX_ELEMENTS];
    int nelements;
    bool format_seen;
    uint64_t header_bytes, body_bytes;
    uint64_t vertices; /* the count of the element "vertex", for index checks */
} ply_header;

typedef struct ply_check {
    fn_context *ctx;
    const char *path;
    char what[512]; /* "LABEL: mesh 'PATH'", for messages */
} ply_check;

#define PLY_FAIL(c, ...) fn_fail((c)->ctx, FN_ERROR_INPUT, __VA_ARGS__)

/* One header line; lineno counts from 1. */
static fn_status parse_line(const ply_check *c, ply_header *h, char *line, int lineno)
{
    char word[32] = "", a[32] = "", b[32] = "", t[32] = "", d[32] = "";
    int n = sscanf(line, "%31s %31s %31s %31s %31s", word, a, b, t, d);
    bool ok;
    if (lineno == 1) {
        ok = strcmp(line, "ply") == 0;
    } else if (n <= 0 || strcmp(word, "comment") == 0 || strcmp(word, "obj_info") == 0) {
        ok = true;
    } else if (strcmp(word, "format") == 0) {
        /* one format line, before any element: a second one had Assimp free a bad pointer */
        ok = n == 3 && !h->format_seen && h->nelements == 0;
        h->format_seen = true;
        if (strcmp(a, "ascii") == 0) {
            h->format = PLY_ASCII;
        } else if (strcmp(a, "binary_little_endian") == 0) {
            h->format = PLY_LITTLE;
        } else if (strcmp(a, "binary_big_endian") == 0) {
            h->format = PLY_BIG;
        } else {
            ok = false;
        }
    } else if (strcmp(word, "element") == 0) {
        ok = n == 3 && b[0] && strspn(b, "0123456789") == strlen(b) && strlen(b) <= 19;
        if (ok && h->nelements == PLY_MAX_ELEMENTS) {
            return PLY_FAIL(c, "%s: PLY header line %d: more than %d elements", c->what, lineno,
                            PLY_MAX_ELEMENTS);
        }
        if (ok) {
            ply_element *e = &h->elements[h->nelements++];
            snprintf(e->name, sizeof e->name, "%s", a);
            e->count = strtoull(b, NULL, 10);
            if (strcmp(a, "vertex") == 0) {
                h->vertices = e->count;
            }
        }
    } else if (strcmp(word, "property") == 0) {
        bool list = strcmp(a, "list") == 0;
        ply_element *e = h->nelements ? &h->elements[h->nelements - 1] : NULL;
        const ply_type *count_type = list ? find_type(b) : NULL;
        const ply_type *type = list ? find_type(t) : find_type(a);
        ok = e && type && (list ? n == 5 && count_type && !count_type->is_float : n == 3);
        if (ok && e->nprops == PLY_MAX_PROPERTIES) {
            return PLY_FAIL(c, "%s: PLY header line %d: more than %d properties in element '%s'", c->what, lineno, PLY_MAX_PROPERTIES, e->name);
        }
        if (ok) {
            ply_property *p = &e->props[e->nprops++];
            snprintf(p->name, sizeof p->name, "%s", list ? d : b);
            p->type = type;
            p->count_type = count_type;
            p->vertex_index = list && strcmp(e->name, "face") == 0 &&
                              (strcmp(p->name, "vertex_indices") == 0 || strcmp(p->name, "vertex_index") == 0);
        }
    } else {
        ok = false;
    }
    if (!ok) {
        return PLY_FAIL(c, "%s: PLY header line %d is not a PLY statement: '%.80s'", c->what,
                        lineno, line);
    }
    return FN_OK;
}

/* Reads the header. *is_ply is false (and FN_OK) for a file that is not PLY. */
static fn_status read_header(const ply_check *c, FILE *f, ply_header *h, bool *is_ply)
{
    *is_ply = false;
    char *head = malloc(PLY_HEADER_MAX + 1);
    if (!head) {
        return fn_fail(c->ctx, FN_ERROR_MEMORY, "%s: out of memory", c->what);
    }
    size_t got = fread(head, 1, PLY_HEADER_MAX, f);
    head[got] = '\0';
    /* Assimp takes a file for PLY by its extension or by its first three bytes. */
    size_t plen = strlen(c->path);
    bool ply_name = plen >= 4 && strcasecmp(c->path + plen - 4, ".ply") == 0;
    struct stat sb;
    if (!(ply_name || (got >= 3 && memcmp(head, "ply", 3) == 0)) || fstat(fileno(f), &sb) != 0) {
        free(head);
        return FN_OK;
    }
    *is_ply = true;
    /* the line "end_header" exactly: Assimp loops for minutes on "end_headerx" or none at all */
    char *end = head;
    while ((end = strstr(end, "\nend_header")) && !(end[11] == '\n' || (end[11] == '\r' && end[12] == '\n'))) {
        end += 11;
    }
    if (!end) {
        free(head);
        return PLY_FAIL(c, "%s: PLY header without an end_header line in its first %d bytes", c->what, PLY_HEADER_MAX);
    }
    end++;
    char *body = strchr(end, '\n');
    h->header_bytes = (uint64_t)(body + 1 - head);
    h->body_bytes = (uint64_t)sb.st_size > h->header_bytes ? (uint64_t)sb.st_size - h->header_bytes : 0;
    *end = '\0';
    /* Every header line must be a PLY statement: Assimp loops for minutes on some that are not
     * (a line "ele+ent face 1" before a broken body). This refuses non-standard lines Assimp
     * would skip, such as Blender 2.47's "Created by ..."; the message names the line. */
    fn_status st = FN_OK;
    int lineno = 0;
    for (char *line = head, *next; st == FN_OK && line && *line; line = next) {
        next = strchr(line, '\n');
        if (next) {
            *next++ = '\0';
        }
        size_t len = strlen(line);
        if (len > 0 && line[len - 1] == '\r') {
            line[len - 1] = '\0';
        }
        st = parse_line(c, h, line, ++lineno);
    }
    free(head);
    if (st == FN_OK && !h->format_seen) {
        st = PLY_FAIL(c, "%s: PLY header without a format line", c->what);
    }
    return st;
}

/* The smallest body the header allows (binary: each scalar and each list's count; ASCII: one
 * character and a separator per value), against the bytes there are: a 200-byte file claiming
 * 1e8 vertices cost Assimp minutes and gigabytes before it found the data missing. */
static fn_status check_counts(const ply_check *c, const ply_header *h)
{
    double need = 0.0, worst_count = 0.0;
    const char *worst = "";
    for (int i = 0; i < h->nelements; i++) {
        const ply_element *e = &h->elements[i];
        double per_element = 0.0;
        for (int k = 0; k < e->nprops; k++) {
            const ply_property *p = &e->props[k];
            per_element += h->format == PLY_ASCII ? 2.0 : (double)(p->count_type ? p->count_type : p->type)->size;
        }
        need += (double)e->count * per_element;
        if ((double)e->count > worst_count) {
            worst_count = (double)e->count;
            worst = e->name;
        }
    }
    if (h->format == PLY_ASCII && need > 0.0) {
        need -= 1.0; /* the last value needs no separator */
    }
    if (need > (double)h->body_bytes) {
        return PLY_FAIL(c,
                        "%s: the PLY header declares %.0f %s elements (and others) needing at least "
                        "%.0f bytes, but only %llu bytes follow the header",
                        c->what, worst_count, worst, need, (unsigned long long)h->body_bytes);
    }
    return FN_OK;
}

/* Reads one value of type t from the body: binary in the file's byte order, ASCII as one
 * whitespace-separated token that must be a number of that kind. */
static bool read_value(FILE *f, const ply_header *h, const ply_type *t, double *value)
{
    if (h->format != PLY_ASCII) {
        unsigned char b[8];
        if (fread(b, 1, t->size, f) != t->size) {
            return false;
        }
        uint64_t bits = 0;
        for (unsigned i = 0; i < t->size; i++) {
            unsigned k = h->format == PLY_LITTLE ? t->size - 1 - i : i;
            bits = bits << 8 | b[k];
        }
        if (t->is_float) {
            if (t->size == 4) {
                uint32_t u = (uint32_t)bits;
                float x;
                memcpy(&x, &u, sizeof x);
                *value = x;
            } else {
                memcpy(value, &bits, sizeof *value);
            }
        } else if (t->is_signed) {
            unsigned shift = 64 - 8 * t->size;
            *value = (double)((int64_t)(bits << shift) >> shift);
        } else {
            *value = (double)bits;
        }
        return true;
    }
    char token[64];
    if (fscanf(f, "%63s", token) != 1) {
        return false;
    }
    char *rest;
    if (t->is_float) {
        *value = strtod(token, &rest);
    } else {
        *value = (double)strtoll(token, &rest, 10);
        if (!t->is_signed && token[0] == '-') {
            return false;
        }
    }
    return rest != token && *rest == '\0';
}

/* Walks the body with the header's layout: every value present and a number, every list count
 * a non-negative integer that the rest of the file can hold, and every vertex index of a face
 * naming a vertex that exists. Bytes after the last element are allowed. */
static fn_status check_body(const ply_check *c, FILE *f, const ply_header *h)
{
    if (fseek(f, (long)h->header_bytes, SEEK_SET) != 0) {
        return PLY_FAIL(c, "%s: cannot seek to the PLY body", c->what);
    }
    for (int i = 0; i < h->nelements; i++) {
        const ply_element *e = &h->elements[i];
        for (uint64_t n = 0; n < e->count; n++) {
            for (int k = 0; k < e->nprops; k++) {
                const ply_property *p = &e->props[k];
                double count = 1.0;
                if (p->count_type) {
                    long at = ftell(f);
                    if (!read_value(f, h, p->count_type, &count) || count < 0.0 ||
                        count * (h->format == PLY_ASCII ? 2.0 : p->type->size) >
                            (double)(h->header_bytes + h->body_bytes) - (double)at) {
                        return PLY_FAIL(c, "%s: PLY %s %llu: property '%s' has no valid list count",
                                        c->what, e->name, (unsigned long long)n, p->name);
                    }
                }
                for (double j = 0.0; j < count; j += 1.0) {
                    double v;
                    if (!read_value(f, h, p->type, &v)) {
                        return PLY_FAIL(c, "%s: PLY %s %llu: property '%s' is missing or not a number",
                                        c->what, e->name, (unsigned long long)n, p->name);
                    }
                    if (p->vertex_index && !(v >= 0.0 && v < (double)h->vertices && v == (double)(uint64_t)v)) {
                        return PLY_FAIL(c, "%s: PLY face %llu names vertex %.0f of %llu", c->what,
                                        (unsigned long long)n, v, (unsigned long long)h->vertices);
                    }
                }
            }
        }
    }
    return FN_OK;
}

fn_status fn_ply_check(fn_context *ctx, const char *path, const char *label, FILE *f)
{
    ply_check c = {.ctx = ctx, .path = path};
    if (label && label[0]) {
        snprintf(c.what, sizeof c.what, "%s: mesh '%s'", label, path);
    } else {
        snprintf(c.what, sizeof c.what, "mesh '%s'", path);
    }
    ply_header *h = calloc(1, sizeof *h);
    if (!h) {
        return fn_fail(ctx, FN_ERROR_MEMORY, "%s: out of memory", c.what);
    }
    bool is_ply;
    fn_status st = read_header(&c, f, h, &is_ply);
    if (st == FN_OK && is_ply) {
        st = check_counts(&c, h);
    }
    if (st == FN_OK && is_ply) {
        st = check_body(&c, f, h);
    }
    free(h);
    return st;
}
