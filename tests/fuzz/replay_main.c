/* A main() for the fuzz targets in builds without libFuzzer: runs LLVMFuzzerTestOneInput once on
 * each file named on the command line (the regression inputs and the seed corpus), so every build,
 * the sanitizer build above all, replays them. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int main(int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        FILE *f = fopen(argv[i], "rb");
        if (!f) {
            fprintf(stderr, "replay: cannot open %s\n", argv[i]);
            return 1;
        }
        uint8_t *data = NULL;
        size_t size = 0, cap = 0, got;
        do {
            if (size + 65536 > cap) {
                cap = cap ? 2 * cap : 65536;
                uint8_t *p = realloc(data, cap);
                if (!p) {
                    fprintf(stderr, "replay: out of memory for %s\n", argv[i]);
                    free(data);
                    fclose(f);
                    return 1;
                }
                data = p;
            }
            got = fread(data + size, 1, 65536, f);
            size += got;
        } while (got == 65536);
        fclose(f);
        LLVMFuzzerTestOneInput(data, size);
        free(data);
    }
    printf("replayed %d inputs\n", argc - 1);
    return 0;
}
