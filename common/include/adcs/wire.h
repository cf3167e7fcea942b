/*
 * Explicit little-endian serialisation through a bounds-checked cursor.
 *
 * Every multi-byte value is assembled byte by byte, so the wire layout is the
 * same on x86-64, Cortex-M4 and AVR whatever their endianness, alignment rules
 * or struct padding. Floats travel as their IEEE 754 binary32 bit pattern; the
 * bit pattern is moved with memcpy of one scalar, which is the C99-sanctioned
 * way to reinterpret an object (no struct is ever copied to the wire).
 *
 * A cursor that runs out of room latches `overflow`: later puts write nothing
 * and later gets return 0, so a codec can check once at the end. Codecs
 * generated from the schema check the length up front and never rely on it.
 */
#ifndef ADCS_WIRE_H
#define ADCS_WIRE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    uint8_t *buf;  /* output buffer (writer) */
    size_t cap;    /* bytes available in buf */
    size_t pos;    /* bytes written so far */
    bool overflow; /* set when a put did not fit; nothing past cap is written */
} adcs_writer_t;

typedef struct {
    const uint8_t *buf; /* input bytes (reader) */
    size_t len;         /* bytes available */
    size_t pos;         /* bytes consumed so far */
    bool overflow;      /* set when a get asked for more than remained */
} adcs_reader_t;

static inline void adcs_writer_init(adcs_writer_t *w, uint8_t *buf, size_t cap)
{
    w->buf = buf;
    w->cap = cap;
    w->pos = 0;
    w->overflow = false;
}

static inline void adcs_reader_init(adcs_reader_t *r, const uint8_t *buf, size_t len)
{
    r->buf = buf;
    r->len = len;
    r->pos = 0;
    r->overflow = false;
}

/* Reserve n bytes in w; NULL (and overflow latched) if they do not fit. */
static inline uint8_t *adcs_writer_take(adcs_writer_t *w, size_t n)
{
    uint8_t *p;
    if (w->overflow || n > w->cap - w->pos) {
        w->overflow = true;
        return NULL;
    }
    p = w->buf + w->pos;
    w->pos += n;
    return p;
}

/* Consume n bytes of r; NULL (and overflow latched) if fewer remain. */
static inline const uint8_t *adcs_reader_take(adcs_reader_t *r, size_t n)
{
    const uint8_t *p;
    if (r->overflow || n > r->len - r->pos) {
        r->overflow = true;
        return NULL;
    }
    p = r->buf + r->pos;
    r->pos += n;
    return p;
}

static inline void adcs_put_u8(adcs_writer_t *w, uint8_t v)
{
    uint8_t *p = adcs_writer_take(w, 1u);
    if (p != NULL) {
        p[0] = v;
    }
}

static inline void adcs_put_u16(adcs_writer_t *w, uint16_t v)
{
    uint8_t *p = adcs_writer_take(w, 2u);
    if (p != NULL) {
        p[0] = (uint8_t)(v & 0xFFu);
        p[1] = (uint8_t)(v >> 8);
    }
}

static inline void adcs_put_u32(adcs_writer_t *w, uint32_t v)
{
    uint8_t *p = adcs_writer_take(w, 4u);
    if (p != NULL) {
        p[0] = (uint8_t)(v & 0xFFu);
        p[1] = (uint8_t)((v >> 8) & 0xFFu);
        p[2] = (uint8_t)((v >> 16) & 0xFFu);
        p[3] = (uint8_t)(v >> 24);
    }
}

static inline void adcs_put_u64(adcs_writer_t *w, uint64_t v)
{
    adcs_put_u32(w, (uint32_t)(v & 0xFFFFFFFFu));
    adcs_put_u32(w, (uint32_t)(v >> 32));
}

/* Signed to unsigned conversion is defined (modulo 2^N) in C99, 6.3.1.3. */
static inline void adcs_put_i8(adcs_writer_t *w, int8_t v)
{
    adcs_put_u8(w, (uint8_t)v);
}
static inline void adcs_put_i16(adcs_writer_t *w, int16_t v)
{
    adcs_put_u16(w, (uint16_t)v);
}
static inline void adcs_put_i32(adcs_writer_t *w, int32_t v)
{
    adcs_put_u32(w, (uint32_t)v);
}
static inline void adcs_put_i64(adcs_writer_t *w, int64_t v)
{
    adcs_put_u64(w, (uint64_t)v);
}

static inline uint32_t adcs_f32_bits(float v)
{
    uint32_t bits;
    memcpy(&bits, &v, sizeof bits);
    return bits;
}

static inline float adcs_f32_from_bits(uint32_t bits)
{
    float v;
    memcpy(&v, &bits, sizeof v);
    return v;
}

/* True when the binary32 pattern is NaN or +-Inf (exponent all ones). */
static inline bool adcs_f32_bits_nonfinite(uint32_t bits)
{
    return ((bits >> 23) & 0xFFu) == 0xFFu;
}

static inline void adcs_put_f32(adcs_writer_t *w, float v)
{
    adcs_put_u32(w, adcs_f32_bits(v));
}

static inline void adcs_put_bool(adcs_writer_t *w, bool v)
{
    adcs_put_u8(w, v ? 1u : 0u);
}

static inline uint8_t adcs_get_u8(adcs_reader_t *r)
{
    const uint8_t *p = adcs_reader_take(r, 1u);
    return (p != NULL) ? p[0] : 0u;
}

static inline uint16_t adcs_get_u16(adcs_reader_t *r)
{
    const uint8_t *p = adcs_reader_take(r, 2u);
    if (p == NULL) {
        return 0u;
    }
    return (uint16_t)((uint16_t)p[0] | (uint16_t)((uint16_t)p[1] << 8));
}

static inline uint32_t adcs_get_u32(adcs_reader_t *r)
{
    const uint8_t *p = adcs_reader_take(r, 4u);
    if (p == NULL) {
        return 0u;
    }
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static inline uint64_t adcs_get_u64(adcs_reader_t *r)
{
    uint64_t lo = adcs_get_u32(r);
    uint64_t hi = adcs_get_u32(r);
    return lo | (hi << 32);
}

/* C99 (7.18.1.1) makes the exact-width signed types two's complement with no
 * padding, so copying the unsigned pattern reinterprets it exactly; a cast
 * would be implementation-defined for negative values. */
static inline int8_t adcs_get_i8(adcs_reader_t *r)
{
    uint8_t u = adcs_get_u8(r);
    int8_t v;
    memcpy(&v, &u, sizeof v);
    return v;
}

static inline int16_t adcs_get_i16(adcs_reader_t *r)
{
    uint16_t u = adcs_get_u16(r);
    int16_t v;
    memcpy(&v, &u, sizeof v);
    return v;
}

static inline int32_t adcs_get_i32(adcs_reader_t *r)
{
    uint32_t u = adcs_get_u32(r);
    int32_t v;
    memcpy(&v, &u, sizeof v);
    return v;
}

static inline int64_t adcs_get_i64(adcs_reader_t *r)
{
    uint64_t u = adcs_get_u64(r);
    int64_t v;
    memcpy(&v, &u, sizeof v);
    return v;
}

#ifdef __cplusplus
}
#endif

#endif /* ADCS_WIRE_H */
