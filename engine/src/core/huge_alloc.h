/* Large build buffers in transparent huge pages. */
#ifndef FN_HUGE_ALLOC_H
#define FN_HUGE_ALLOC_H

#include <stddef.h>

/* Memory for `bytes`, aligned to 64 bytes, released with free(); NULL when out of memory. Buffers
 * of 8 MiB and more are aligned to 2 MiB and marked for transparent huge pages
 * (madvise MADV_HUGEPAGE), as Embree's allocator marks its own: an accelerator's build writes
 * hundreds of megabytes of fresh memory, and where the kernel gives huge pages only when asked
 * (THP "madvise", Debian's default) each 4 KiB page would otherwise cost a fault on first touch. */
void *fn_huge_alloc(size_t bytes);

#endif
