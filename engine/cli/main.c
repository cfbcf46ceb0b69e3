/* furnace: the command-line driver. */
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "fn_context.h"

static void usage(FILE *out)
{
    fprintf(out,
            "usage: furnace <command> [options]\n"
            "\n"
            "commands:\n"
            "  render SCENE.json   render a scene to a float EXR (and optionally a PNG)\n"
            "  bench               compare accelerators on shared ray sets\n"
            "  trace SCENE.json    trace rays from a text file through an accelerator, write the hits\n"
            "\n"
            "options:\n"
            "  --help              show this help (furnace <command> --help for a command's)\n"
            "  --version           show the version\n"
            "\n"
            "exit codes: 0 success, 1 runtime or input error, 2 usage error\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        usage(stderr);
        return EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0 || strcmp(cmd, "help") == 0) {
        if (argc > 2 && strcmp(argv[2], "render") == 0) {
            cmd_render_usage(stdout);
        } else if (argc > 2 && strcmp(argv[2], "bench") == 0) {
            cmd_bench_usage(stdout);
        } else if (argc > 2 && strcmp(argv[2], "trace") == 0) {
            cmd_trace_usage(stdout);
        } else {
            usage(stdout);
        }
        return EXIT_OK;
    }
    if (strcmp(cmd, "--version") == 0) {
        printf("furnace %s\n", fn_version());
        return EXIT_OK;
    }
    if (strcmp(cmd, "render") == 0) {
        return cmd_render(argc - 1, argv + 1);
    }
    if (strcmp(cmd, "bench") == 0) {
        return cmd_bench(argc - 1, argv + 1);
    }
    if (strcmp(cmd, "trace") == 0) {
        return cmd_trace(argc - 1, argv + 1);
    }
    fprintf(stderr, "furnace: unknown command '%s'\n", cmd);
    usage(stderr);
    return EXIT_USAGE;
}
