/*
 * Consistent Overhead Byte Stuffing (Cheshire and Baker, IEEE/ACM Trans.
 * Networking 7(2), 1999): removes every 0x00 from a block so that 0x00 can
 * delimit frames on a byte stream. Overhead: one byte per started 254 bytes.
 */
#ifndef ADCS_COBS_H
#define ADCS_COBS_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Largest encoding of n input bytes (without a delimiter). */
#define ADCS_COBS_MAX_ENCODED(n) ((n) + (n) / 254u + 1u)

/*
 * Encode len bytes of in into out (cap bytes). Writes no delimiter.
 * in and out must not overlap. Returns ADCS_OK and sets *out_len, or
 * ADCS_ERR_ARG (NULL pointer), ADCS_ERR_NOSPACE (cap too small; out holds
 * garbage up to cap).
 */
int adcs_cobs_encode(const uint8_t *in, size_t len, uint8_t *out, size_t cap, size_t *out_len);

/*
 * Decode len COBS bytes (no delimiter) of in into out (cap bytes). out may be
 * the same buffer as in: decoding never writes ahead of where it reads.
 * Returns ADCS_OK and sets *out_len; ADCS_ERR_COBS when a zero byte appears
 * or a code points past the end; ADCS_ERR_NOSPACE when cap is too small;
 * ADCS_ERR_ARG for NULL pointers or len == 0.
 */
int adcs_cobs_decode(const uint8_t *in, size_t len, uint8_t *out, size_t cap, size_t *out_len);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_COBS_H */
