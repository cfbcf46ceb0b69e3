/* fn_harness.h: the verification and benchmark harness. A suite file (docs/suites.md) lists cases;
 * running it measures convergence, variance and speed for each, writes the run folder (results.json,
 * images, plots, index.html) and records the run in the SQLite history. The report can be rewritten
 * later from the stored results alone. */
#ifndef FN_HARNESS_H
#define FN_HARNESS_H

#include <stdbool.h>
#include "fn_context.h"

typedef struct fn_suite_options {
    const char *out_dir;      /* the run folder; created if missing */
    const char *history_path; /* SQLite database; NULL: none is written or read */
    int threads;              /* 0: all */
    bool progress;            /* "case k of n" lines with the time left, on stderr */
} fn_suite_options;

/* Runs every case of the suite. *all_passed tells whether every case met its thresholds (a failed
 * case is a result, not an error: the status is FN_OK). */
fn_status fn_suite_run(fn_context *ctx, const char *suite_path, const fn_suite_options *options,
                       bool *all_passed);

/* (Re)writes run_dir/index.html and its plots from run_dir/results.json (and the history, if given). */
fn_status fn_report_write(fn_context *ctx, const char *run_dir, const char *history_path);

#endif
