/* SHA-256 of a buffer as lower-case hex (OpenSSL), for the provenance of renders. */
#ifndef FN_FILE_HASH_H
#define FN_FILE_HASH_H

#include <stddef.h>
#include <stdbool.h>

bool fn_sha256_hex(const void *data, size_t size, char out[65]);

#endif
