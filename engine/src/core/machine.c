/* Machine facts (fn_machine.h). */
#include "fn_machine.h"

#include <stdio.h>
#include <string.h>

void fn_cpu_model(char *out, size_t cap)
{
    if (cap == 0) {
        return;
    }
    snprintf(out, cap, "unknown");
    FILE *f = fopen("/proc/cpuinfo", "r");
    if (!f) {
        return;
    }
    char line[512];
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "model name", 10) == 0) {
            const char *colon = strchr(line, ':');
            if (colon) {
                snprintf(out, cap, "%s", colon[1] == ' ' ? colon + 2 : colon + 1);
                out[strcspn(out, "\r\n")] = '\0';
            }
            break;
        }
    }
    fclose(f);
}
