/*
 * Status codes shared by every ADCS library: 0 on success, a named negative
 * code on failure. Values are never reused; retire a code with a comment.
 */
#ifndef ADCS_STATUS_H
#define ADCS_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    ADCS_OK = 0,
    ADCS_ERR_ARG = -1,        /* a required pointer is NULL or an argument is malformed */
    ADCS_ERR_NOSPACE = -2,    /* the output buffer is too small */
    ADCS_ERR_LENGTH = -3,     /* a payload length does not fit its message id */
    ADCS_ERR_RANGE = -4,      /* a field is outside its schema limits */
    ADCS_ERR_ENUM = -5,       /* an enum value the schema does not define */
    ADCS_ERR_FLAGS = -6,      /* a flag bit the schema does not define is set */
    ADCS_ERR_NONFINITE = -7,  /* NaN or Inf in a field that must be finite */
    ADCS_ERR_UNKNOWN_ID = -8, /* a message id the schema does not define */
    ADCS_ERR_COBS = -9,       /* COBS structure broken */
    ADCS_ERR_CRC = -10,       /* CRC mismatch */
    ADCS_ERR_VERSION = -11,   /* frame format version mismatch */
    ADCS_ERR_HASH = -12,      /* schema hash mismatch */
    ADCS_ERR_TRUNCATED = -13, /* fewer bytes than the header or length field requires */
    ADCS_ERR_OVERSIZE = -14,  /* more bytes than the largest frame */
    ADCS_ERR_BOOL = -15       /* a bool byte other than 0 or 1 */
} adcs_status_t;

/* Short constant name of a status code ("ADCS_ERR_CRC"); never NULL. */
const char *adcs_status_name(int status);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_STATUS_H */
