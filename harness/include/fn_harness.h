/* fn_harness.h: the verification and benchmark harness. A suite file (docs/suites.md) lists cases;
 * running it measures convergence, variance and speed for each, writes the run folder (results.json,
 * images, plots, index.html) and records the run in the SQLite history. The report can be rewritten
 * later from the stored results alone. */
#ifndef FN_HARNESS_H
#define FN_HARNESS_H

#include <stdbool.h>
#include <stddef.h>
#include "fn_context.h"

typedef struct fn_suite_options {
    const char *out_dir;      /* the run folder; created if missing */
    const char *history_path; /* SQLite database; NULL: none is written or read */
    int threads;              /* 0: all */
    bool progress;            /* "case k of n" lines with the time left, on stderr */
    bool resume;              /* keep the cases an earlier run left complete in out_dir (same definition) */
    const char *workers;      /* NULL, or who ran the cases ("2 MPI ranks: ..."), for the report */
} fn_suite_options;

/* Runs every case of the suite. *all_passed tells whether every case met its thresholds (a failed
 * case is a result, not an error: the status is FN_OK). */
fn_status fn_suite_run(fn_context *ctx, const char *suite_path, const fn_suite_options *options,
                       bool *all_passed);

/* The same run taken apart, so that its cases can run in other processes and hosts (furnace suite
 * over MPI, docs/distributed.md): a session per process; fn_suite_run_case anywhere, in any order,
 * writing the case's images and result file (out_dir/cases/NNN/result.json, last) into out_dir;
 * where the run is written, fn_suite_add_result for every case and then fn_suite_finish (benchmark,
 * results.json, history, report). Results travel as JSON text. A session is used by one thread at a
 * time. */
typedef struct fn_suite_session fn_suite_session;
/* Loads the suite, creates out_dir and removes a results.json and index.html left there. */
fn_status fn_suite_session_create(fn_context *ctx, const char *suite_path, const fn_suite_options *options,
                                  fn_suite_session **out);
void fn_suite_session_release(fn_suite_session *session); /* accepts NULL */
size_t fn_suite_case_count(const fn_suite_session *session);
const char *fn_suite_case_name(const fn_suite_session *session, size_t index);
/* Relative cost for scheduling: pixels x samples rendered (steps, thread scaling, a reference made
 * in the run). */
double fn_suite_case_cost(const fn_suite_session *session, size_t index);
/* Runs one case; host (NULL: this machine's name) and rank are recorded with its wall time.
 * *result_json is malloc'ed (free() it). An error names the case. */
fn_status fn_suite_run_case(fn_context *ctx, fn_suite_session *session, size_t index, const char *host, int rank,
                            char **result_json);
/* Whether out_dir holds a complete result of this very case (the key in its result file: a hash of
 * the case's definition, its scene and reference files and the build); if so *result_json is it,
 * marked resumed (malloc'ed). */
bool fn_suite_case_done(fn_context *ctx, const fn_suite_session *session, size_t index, char **result_json);
fn_status fn_suite_add_result(fn_context *ctx, fn_suite_session *session, size_t index, const char *result_json);
/* Needs every case's result; writes the run. */
fn_status fn_suite_finish(fn_context *ctx, fn_suite_session *session, bool *all_passed);

/* (Re)writes run_dir/index.html and its plots from run_dir/results.json (and the history, if given). */
fn_status fn_report_write(fn_context *ctx, const char *run_dir, const char *history_path);

#endif
