/* The library context: error slot and warning sink. */
#include "fn_context.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

#define FN_MESSAGE_MAX 1024

struct fn_context {
    fn_status status;
    char message[FN_MESSAGE_MAX];
    fn_warning_fn warn;
    void *warn_user;
};

static void warn_to_stderr(void *user, const char *message)
{
    (void)user;
    fprintf(stderr, "furnace: warning: %s\n", message);
}

fn_context *fn_context_create(void)
{
    fn_context *ctx = calloc(1, sizeof *ctx);
    if (ctx) {
        ctx->warn = warn_to_stderr;
    }
    return ctx;
}

void fn_context_release(fn_context *ctx) { free(ctx); }

void fn_context_set_warning_sink(fn_context *ctx, fn_warning_fn fn, void *user)
{
    ctx->warn = fn ? fn : warn_to_stderr;
    ctx->warn_user = fn ? user : NULL;
}

const char *fn_context_error(const fn_context *ctx) { return ctx->message; }
fn_status fn_context_status(const fn_context *ctx) { return ctx->status; }

void fn_context_clear_error(fn_context *ctx)
{
    ctx->status = FN_OK;
    ctx->message[0] = '\0';
}

fn_status fn_fail(fn_context *ctx, fn_status status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(ctx->message, sizeof ctx->message, fmt, ap);
    va_end(ap);
    ctx->status = status;
    return status;
}

void fn_warn(fn_context *ctx, const char *fmt, ...)
{
    char buf[FN_MESSAGE_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    ctx->warn(ctx->warn_user, buf);
}

const char *fn_status_name(fn_status status)
{
    switch (status) {
    case FN_OK: return "ok";
    case FN_ERROR_INPUT: return "input error";
    case FN_ERROR_IO: return "i/o error";
    case FN_ERROR_MEMORY: return "out of memory";
    case FN_ERROR_UNKNOWN_NAME: return "unknown name";
    case FN_ERROR_INTERNAL: return "internal error";
    }
    return "unknown status";
}

const char *fn_version(void) { return FN_VERSION_STRING; }
