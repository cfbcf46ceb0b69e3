/* fn_context.h: the library context. It owns the error slot and the warning sink; every other
 * object is created from one. A context is not thread-safe for error reporting by design: each
 * call that fails overwrites the message, so query it right after the failing call. */
#ifndef FN_CONTEXT_H
#define FN_CONTEXT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum fn_status {
    FN_OK = 0,
    FN_ERROR_INPUT,   /* malformed or impossible input: a scene, a mesh, a setting */
    FN_ERROR_IO,      /* a file could not be read or written */
    FN_ERROR_MEMORY,  /* an allocation failed */
    FN_ERROR_UNKNOWN_NAME, /* no accelerator, integrator or material of that name */
    FN_ERROR_INTERNAL /* a dependency failed in a way input cannot explain */
} fn_status;

typedef struct fn_context fn_context;

/* Receives every warning (for example dropped degenerate triangles). */
typedef void (*fn_warning_fn)(void *user, const char *message);

/* Creates a context; warnings go to stderr until a sink is set. Returns NULL only if out of memory. */
fn_context *fn_context_create(void);
void fn_context_release(fn_context *ctx); /* accepts NULL */

void fn_context_set_warning_sink(fn_context *ctx, fn_warning_fn fn, void *user);

/* The message of the last failure ("" when none). */
const char *fn_context_error(const fn_context *ctx);
fn_status fn_context_status(const fn_context *ctx);

/* Records a failure and returns its status, for one-line error returns. printf-style. */
fn_status fn_fail(fn_context *ctx, fn_status status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
void fn_warn(fn_context *ctx, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void fn_context_clear_error(fn_context *ctx);

const char *fn_status_name(fn_status status);
const char *fn_version(void);

#ifdef __cplusplus
}
#endif
#endif
