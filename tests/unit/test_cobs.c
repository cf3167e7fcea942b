/* COBS against the published examples and by round trip. */
#include <string.h>

#include "adcs/cobs.h"
#include "adcs/status.h"
#include "test_support.h"

typedef struct {
    const uint8_t *in;
    size_t in_len;
    const uint8_t *out;
    size_t out_len;
} cobs_case_t;

static void short_examples(void **state)
{
    /* The examples of Cheshire and Baker's paper as tabulated on the COBS
     * Wikipedia page ("Encoding examples"), without the delimiter. */
    static const uint8_t i1[] = {0x00}, o1[] = {0x01, 0x01};
    static const uint8_t i2[] = {0x00, 0x00}, o2[] = {0x01, 0x01, 0x01};
    static const uint8_t i3[] = {0x00, 0x11, 0x00}, o3[] = {0x01, 0x02, 0x11, 0x01};
    static const uint8_t i4[] = {0x11, 0x22, 0x00, 0x33}, o4[] = {0x03, 0x11, 0x22, 0x02, 0x33};
    static const uint8_t i5[] = {0x11, 0x22, 0x33, 0x44}, o5[] = {0x05, 0x11, 0x22, 0x33, 0x44};
    static const uint8_t i6[] = {0x11, 0x00, 0x00, 0x00}, o6[] = {0x02, 0x11, 0x01, 0x01, 0x01};
    const cobs_case_t cases[] = {
        {i1, sizeof i1, o1, sizeof o1}, {i2, sizeof i2, o2, sizeof o2},
        {i3, sizeof i3, o3, sizeof o3}, {i4, sizeof i4, o4, sizeof o4},
        {i5, sizeof i5, o5, sizeof o5}, {i6, sizeof i6, o6, sizeof o6},
    };
    size_t k;
    (void)state;
    for (k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        uint8_t enc[16];
        uint8_t dec[16];
        size_t n = 0;
        assert_int_equal(adcs_cobs_encode(cases[k].in, cases[k].in_len, enc, sizeof enc, &n),
                         ADCS_OK);
        assert_int_equal(n, cases[k].out_len);
        assert_memory_equal(enc, cases[k].out, n);
        assert_int_equal(adcs_cobs_decode(enc, n, dec, sizeof dec, &n), ADCS_OK);
        assert_int_equal(n, cases[k].in_len);
        assert_memory_equal(dec, cases[k].in, n);
    }
}

/* The 254- and 255-byte examples of the same table. */
static void block_boundary_examples(void **state)
{
    uint8_t in[255];
    uint8_t enc[260];
    uint8_t dec[260];
    size_t n = 0;
    size_t i;
    (void)state;

    /* 01 02 .. FE (254 bytes) -> FF 01 .. FE */
    for (i = 0; i < 254; i++) {
        in[i] = (uint8_t)(i + 1);
    }
    assert_int_equal(adcs_cobs_encode(in, 254, enc, sizeof enc, &n), ADCS_OK);
    assert_int_equal(n, 255);
    assert_int_equal(enc[0], 0xFF);
    assert_memory_equal(enc + 1, in, 254);

    /* 00 01 .. FE (255 bytes) -> 01 FF 01 .. FE */
    in[0] = 0;
    for (i = 1; i < 255; i++) {
        in[i] = (uint8_t)i;
    }
    assert_int_equal(adcs_cobs_encode(in, 255, enc, sizeof enc, &n), ADCS_OK);
    assert_int_equal(n, 256);
    assert_int_equal(enc[0], 0x01);
    assert_int_equal(enc[1], 0xFF);
    assert_memory_equal(enc + 2, in + 1, 254);

    /* 01 02 .. FE FF (255 bytes) -> FF 01 .. FE 02 FF */
    for (i = 0; i < 255; i++) {
        in[i] = (uint8_t)(i + 1);
    }
    assert_int_equal(adcs_cobs_encode(in, 255, enc, sizeof enc, &n), ADCS_OK);
    assert_int_equal(n, 257);
    assert_int_equal(enc[0], 0xFF);
    assert_int_equal(enc[255], 0x02);
    assert_int_equal(enc[256], 0xFF);
    assert_int_equal(adcs_cobs_decode(enc, n, dec, sizeof dec, &n), ADCS_OK);
    assert_int_equal(n, 255);
    assert_memory_equal(dec, in, 255);

    /* 02 03 .. FF 00 (255 bytes) -> FF 02 .. FF 01 01 */
    for (i = 0; i < 254; i++) {
        in[i] = (uint8_t)(i + 2);
    }
    in[254] = 0;
    assert_int_equal(adcs_cobs_encode(in, 255, enc, sizeof enc, &n), ADCS_OK);
    assert_int_equal(n, 257);
    assert_int_equal(enc[0], 0xFF);
    assert_int_equal(enc[255], 0x01);
    assert_int_equal(enc[256], 0x01);

    /* 03 04 .. FF 00 01 (255 bytes) -> FE 03 .. FF 02 01 */
    for (i = 0; i < 253; i++) {
        in[i] = (uint8_t)(i + 3);
    }
    in[253] = 0;
    in[254] = 1;
    assert_int_equal(adcs_cobs_encode(in, 255, enc, sizeof enc, &n), ADCS_OK);
    assert_int_equal(n, 256);
    assert_int_equal(enc[0], 0xFE);
    assert_int_equal(enc[254], 0x02);
    assert_int_equal(enc[255], 0x01);
}

static void random_round_trip_in_place(void **state)
{
    uint8_t in[700];
    uint8_t enc[ADCS_COBS_MAX_ENCODED(700u)];
    test_rng_t r;
    int trial;
    (void)state;
    test_rng_seed(&r, 7);
    for (trial = 0; trial < 2000; trial++) {
        size_t n = 1u + test_rng_below(&r, sizeof in);
        size_t e = 0;
        size_t d = 0;
        size_t i;
        uint32_t zero_odds = 1u + test_rng_below(&r, 64);
        for (i = 0; i < n; i++) {
            in[i] = (test_rng_below(&r, zero_odds) == 0u) ? 0u
                                                          : (uint8_t)(1u + test_rng_below(&r, 255));
        }
        assert_int_equal(adcs_cobs_encode(in, n, enc, sizeof enc, &e), ADCS_OK);
        assert_true(e <= ADCS_COBS_MAX_ENCODED(n));
        assert_null(memchr(enc, 0, e));
        assert_int_equal(adcs_cobs_decode(enc, e, enc, e, &d), ADCS_OK);
        assert_int_equal(d, n);
        assert_memory_equal(enc, in, n);
    }
}

static void decode_rejects_malformed(void **state)
{
    static const uint8_t zero_inside[] = {0x03, 0x11, 0x00};
    static const uint8_t code_past_end[] = {0x05, 0x11, 0x22};
    static const uint8_t zero_code[] = {0x00};
    uint8_t out[8];
    size_t n = 0;
    (void)state;
    assert_int_equal(adcs_cobs_decode(zero_inside, sizeof zero_inside, out, sizeof out, &n),
                     ADCS_ERR_COBS);
    assert_int_equal(adcs_cobs_decode(code_past_end, sizeof code_past_end, out, sizeof out, &n),
                     ADCS_ERR_COBS);
    assert_int_equal(adcs_cobs_decode(zero_code, sizeof zero_code, out, sizeof out, &n),
                     ADCS_ERR_COBS);
    assert_int_equal(adcs_cobs_decode(out, 0, out, sizeof out, &n), ADCS_ERR_ARG);
}

static void output_bounds_respected(void **state)
{
    static const uint8_t in[] = {0x11, 0x22, 0x33, 0x44};
    uint8_t out[8];
    size_t n = 0;
    size_t cap;
    (void)state;
    for (cap = 0; cap < 5; cap++) {
        memset(out, 0xAA, sizeof out);
        assert_int_equal(adcs_cobs_encode(in, sizeof in, out, cap, &n), ADCS_ERR_NOSPACE);
        assert_int_equal(out[cap], 0xAA); /* nothing written past cap */
    }
    assert_int_equal(adcs_cobs_encode(in, sizeof in, out, 5, &n), ADCS_OK);
    assert_int_equal(adcs_cobs_decode(out, 5, out + 5, 3, &n), ADCS_ERR_NOSPACE);
    assert_int_equal(adcs_cobs_encode(NULL, 1, out, sizeof out, &n), ADCS_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(short_examples),
        cmocka_unit_test(block_boundary_examples),
        cmocka_unit_test(random_round_trip_in_place),
        cmocka_unit_test(decode_rejects_malformed),
        cmocka_unit_test(output_bounds_respected),
    };
    return cmocka_run_group_tests_name("cobs", tests, NULL, NULL);
}
