/*
 * Frames of the ADCS packet protocol (docs/protocol.md): header, payload and
 * CRC-32C, COBS-encoded and ended by one 0x00. adcs_frame_* work on one frame
 * at a time (datagram transports, CAN after reassembly); adcs_rx_t cuts frames
 * out of a byte stream (UART, pty, TCP) and resynchronises after garbage.
 * Everything is statically sized; nothing allocates.
 */
#ifndef ADCS_FRAME_H
#define ADCS_FRAME_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "adcs/cobs.h"
#include "adcs/messages.h"

#ifdef __cplusplus
extern "C" {
#endif

#define ADCS_FRAME_HEADER_SIZE 9u
#define ADCS_FRAME_CRC_SIZE 4u
/* Largest raw frame (header + largest payload + CRC). */
#define ADCS_FRAME_MAX_RAW (ADCS_FRAME_HEADER_SIZE + ADCS_MSG_MAX_PAYLOAD + ADCS_FRAME_CRC_SIZE)
/* Largest encoded frame including its 0x00 delimiter: the buffer a sender needs. */
#define ADCS_FRAME_MAX_ENCODED (ADCS_COBS_MAX_ENCODED(ADCS_FRAME_MAX_RAW) + 1u)

#if ADCS_FRAME_MAX_RAW > 254u
#error "raw frames must fit one COBS block (docs/protocol.md); shrink the largest message"
#endif

typedef struct {
    uint8_t version;      /* frame format version */
    uint32_t schema_hash; /* sender's ADCS_SCHEMA_HASH */
    uint8_t msg_id;       /* ADCS_MSG_* */
    uint16_t seq;         /* sender's sequence number */
    uint8_t length;       /* payload bytes */
} adcs_frame_header_t;

/* A decoded frame: its header and its message. */
typedef struct {
    adcs_frame_header_t hdr;
    adcs_msg_t msg;
} adcs_frame_t;

/* Why a frame was rejected; one counter each in adcs_rx_stats_t. Values are
 * never reused. */
typedef enum {
    ADCS_REJECT_OVERSIZE = 0,   /* longer than ADCS_FRAME_MAX_ENCODED before a delimiter */
    ADCS_REJECT_COBS = 1,       /* broken COBS structure */
    ADCS_REJECT_TRUNCATED = 2,  /* shorter than the header, CRC and length field require */
    ADCS_REJECT_CRC = 3,        /* CRC mismatch */
    ADCS_REJECT_VERSION = 4,    /* frame format version mismatch */
    ADCS_REJECT_HASH = 5,       /* schema hash mismatch */
    ADCS_REJECT_UNKNOWN_ID = 6, /* message id not in this schema */
    ADCS_REJECT_LENGTH = 7,     /* trailing bytes, or a payload size the id cannot have */
    ADCS_REJECT_VALUE = 8,      /* a field out of range, undefined enum/flag, bad bool, NaN */
    ADCS_REJECT_COUNT = 9       /* number of reasons (not a reason) */
} adcs_reject_t;

/* Short name of a reject reason ("crc"), or "?" when out of range. */
const char *adcs_reject_name(int reason);

/* The reject reason a status code from this module stands for. */
adcs_reject_t adcs_reject_from_status(int status);

/*
 * Build a frame from an explicit header (hdr->length is ignored and set from
 * len) and payload. For tests and tools that must produce frames of another
 * version or schema; flight code uses adcs_frame_encode_msg. Returns ADCS_OK
 * and *out_len (including the delimiter), ADCS_ERR_ARG, ADCS_ERR_LENGTH
 * (len > ADCS_MSG_MAX_PAYLOAD) or ADCS_ERR_NOSPACE.
 */
int adcs_frame_encode_raw(const adcs_frame_header_t *hdr, const uint8_t *payload, size_t len,
                          uint8_t *out, size_t cap, size_t *out_len);

/*
 * Encode msg into a complete frame with this build's version and schema hash
 * and the given sequence number. out needs at most ADCS_FRAME_MAX_ENCODED
 * bytes. Returns ADCS_OK and *out_len, or the message encoder's error.
 */
int adcs_frame_encode_msg(const adcs_msg_t *msg, uint16_t seq, uint8_t *out, size_t cap,
                          size_t *out_len);

/*
 * Check and decode one COBS-encoded frame of len bytes (a trailing 0x00 is
 * allowed and ignored). buf is overwritten (COBS is decoded in place). On
 * success fills *out and returns ADCS_OK; otherwise returns the status of the
 * first failed check (docs/protocol.md, "Receiving") and, if reason is not
 * NULL, sets *reason. *out is zeroed on failure.
 */
int adcs_frame_decode(uint8_t *buf, size_t len, adcs_frame_t *out, adcs_reject_t *reason);

/* Counters of one receiver. frames_ok plus every rejected[] equals the number
 * of non-empty frames delimited so far. */
typedef struct {
    uint32_t frames_ok;                   /* frames accepted */
    uint32_t rejected[ADCS_REJECT_COUNT]; /* frames rejected, by adcs_reject_t */
    uint32_t seq_gaps;                    /* accepted frames whose seq was not last + 1 */
    uint32_t bytes;                       /* bytes pushed, delimiters included */
} adcs_rx_stats_t;

/* Stream receiver. Zero-initialising it (or adcs_rx_init) gives a ready one. */
typedef struct {
    uint8_t buf[ADCS_FRAME_MAX_ENCODED]; /* bytes of the frame being received */
    size_t len;                          /* bytes in buf */
    bool overflowed;                     /* this frame outgrew buf; drop it at the delimiter */
    bool have_seq;                       /* last_seq is valid */
    uint16_t last_seq;                   /* seq of the last accepted frame */
    adcs_rx_stats_t stats;
} adcs_rx_t;

void adcs_rx_init(adcs_rx_t *rx);

/*
 * Push one byte. Returns 1 when it completed a valid frame (then *out holds
 * it), 0 when no frame ended (or an empty one did), or a negative status when
 * it ended a frame that was rejected and counted.
 */
int adcs_rx_push(adcs_rx_t *rx, uint8_t byte, adcs_frame_t *out);

/*
 * Push bytes until a frame ends or data runs out. Returns the number of bytes
 * consumed; *result is set as adcs_rx_push's return for the last byte (0 if
 * no frame ended). Call again with the rest of the data.
 */
size_t adcs_rx_feed(adcs_rx_t *rx, const uint8_t *data, size_t len, adcs_frame_t *out, int *result);

/* Sum of all reject counters. */
uint32_t adcs_rx_total_rejected(const adcs_rx_stats_t *stats);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_FRAME_H */
