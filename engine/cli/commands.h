/* The furnace command's subcommands. Each returns the process exit code:
 * 0 success, 1 runtime or input error, 2 usage error. */
#ifndef FN_COMMANDS_H
#define FN_COMMANDS_H

#include <stdio.h>

enum { EXIT_OK = 0, EXIT_RUNTIME = 1, EXIT_USAGE = 2 };

int cmd_render(int argc, char **argv);
void cmd_render_usage(FILE *out);
int cmd_bench(int argc, char **argv);
void cmd_bench_usage(FILE *out);
int cmd_trace(int argc, char **argv);
void cmd_trace_usage(FILE *out);

#endif
