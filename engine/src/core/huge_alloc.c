/* Large build buffers in transparent huge pages (huge_alloc.h). */
#define _DEFAULT_SOURCE
#include "core/huge_alloc.h"

#include <stdint.h>
#include <stdlib.h>
#include <sys/mman.h>

#define HUGE_PAGE ((size_t)2 << 20)
/* Below this a buffer takes few faults anyway, and rounding it up to a huge page would waste memory. */
#define HUGE_MIN (4 * HUGE_PAGE)

void *fn_huge_alloc(size_t bytes)
{
    if (bytes < HUGE_MIN) {
        return aligned_alloc(64, bytes == 0 ? 64 : (bytes + 63) / 64 * 64);
    }
    if (bytes > SIZE_MAX - HUGE_PAGE) {
        return NULL;
    }
    size_t rounded = (bytes + HUGE_PAGE - 1) / HUGE_PAGE * HUGE_PAGE;
    void *p = aligned_alloc(HUGE_PAGE, rounded);
#ifdef MADV_HUGEPAGE
    if (p) {
        (void)madvise(p, rounded, MADV_HUGEPAGE); /* advice only: without it the pages are small */
    }
#endif
    return p;
}
