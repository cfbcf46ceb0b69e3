#include "file_hash.h"

#include <openssl/evp.h>
#include <stdio.h>

bool fn_sha256_hex(const void *data, size_t size, char out[65])
{
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    if (!EVP_Digest(data, size, digest, &len, EVP_sha256(), NULL) || len != 32) {
        out[0] = '\0';
        return false;
    }
    for (unsigned int i = 0; i < len; ++i) {
        snprintf(out + 2 * i, 3, "%02x", digest[i]);
    }
    return true;
}
