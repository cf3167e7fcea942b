#include "adcs/cobs.h"

#include "adcs/status.h"

int adcs_cobs_encode(const uint8_t *in, size_t len, uint8_t *out, size_t cap, size_t *out_len)
{
    size_t code_pos = 0; /* where the current block's code byte goes */
    size_t o = 1;        /* next output position */
    uint8_t code = 1;    /* 1 + bytes in the current block */
    size_t i;

    if ((in == NULL && len != 0u) || out == NULL || out_len == NULL) {
        return ADCS_ERR_ARG;
    }
    if (cap < 1u) {
        return ADCS_ERR_NOSPACE;
    }
    for (i = 0; i < len; i++) {
        if (in[i] == 0u) {
            out[code_pos] = code;
            code_pos = o;
            if (o >= cap) {
                return ADCS_ERR_NOSPACE;
            }
            o++;
            code = 1;
        } else {
            if (o >= cap) {
                return ADCS_ERR_NOSPACE;
            }
            out[o++] = in[i];
            code++;
            if (code == 0xFFu) {
                /* Full block of 254 non-zero bytes: close it without an implied zero,
                 * and open the next one only if input remains. */
                out[code_pos] = code;
                code = 1;
                if (i + 1u < len) {
                    code_pos = o;
                    if (o >= cap) {
                        return ADCS_ERR_NOSPACE;
                    }
                    o++;
                } else {
                    *out_len = o;
                    return ADCS_OK;
                }
            }
        }
    }
    out[code_pos] = code;
    *out_len = o;
    return ADCS_OK;
}

int adcs_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap, size_t *out_len)
{
    size_t i = 0;
    size_t o = 0;

    if (in == NULL || out == NULL || out_len == NULL || len == 0u) {
        return ADCS_ERR_ARG;
    }
    while (i < len) {
        uint8_t code = in[i];
        size_t n;
        size_t k;
        if (code == 0u) {
            return ADCS_ERR_COBS;
        }
        n = (size_t)code - 1u;
        if (n > len - i - 1u) {
            return ADCS_ERR_COBS;
        }
        i++;
        if (n > cap - o) {
            return ADCS_ERR_NOSPACE;
        }
        for (k = 0; k < n; k++) {
            if (in[i] == 0u) {
                return ADCS_ERR_COBS;
            }
            out[o++] = in[i++];
        }
        /* A block shorter than 254 bytes implies a zero, except at the very end. */
        if (code != 0xFFu && i < len) {
            if (o >= cap) {
                return ADCS_ERR_NOSPACE;
            }
            out[o++] = 0u;
        }
    }
    *out_len = o;
    return ADCS_OK;
}
