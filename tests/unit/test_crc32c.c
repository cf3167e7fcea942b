/* CRC-32C against published check values and a bit-by-bit reference. */
#include <string.h>

#include "adcs/crc32c.h"
#include "test_support.h"

/* Bitwise reference, straight from the parameter set (reflected 0x82F63B78). */
static uint32_t crc32c_bitwise(const uint8_t *d, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= d[i];
        for (k = 0; k < 8; k++) {
            c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
        }
    }
    return c ^ 0xFFFFFFFFu;
}

static void check_value(void **state)
{
    (void)state;
    /* CRC-32/ISCSI check value from the catalogue of parametrised CRCs. */
    assert_int_equal(adcs_crc32c((const uint8_t *)"123456789", 9), 0xE3069283u);
    assert_int_equal(ADCS_CRC32C_CHECK, 0xE3069283u);
}

static void rfc3720_vectors(void **state)
{
    /* RFC 3720 (iSCSI), appendix B.4, CRC examples over 32-byte blocks. */
    uint8_t b[32];
    int i;
    (void)state;
    memset(b, 0, sizeof b);
    assert_int_equal(adcs_crc32c(b, 32), 0x8A9136AAu);
    memset(b, 0xFF, sizeof b);
    assert_int_equal(adcs_crc32c(b, 32), 0x62A8AB43u);
    for (i = 0; i < 32; i++) {
        b[i] = (uint8_t)i;
    }
    assert_int_equal(adcs_crc32c(b, 32), 0x46DD794Eu);
    for (i = 0; i < 32; i++) {
        b[i] = (uint8_t)(31 - i);
    }
    assert_int_equal(adcs_crc32c(b, 32), 0x113FDB5Cu);
}

static void empty_input(void **state)
{
    (void)state;
    assert_int_equal(adcs_crc32c(NULL, 0), 0u);
}

static void matches_bitwise_reference(void **state)
{
    uint8_t buf[300];
    test_rng_t r;
    int trial;
    (void)state;
    test_rng_seed(&r, 1);
    for (trial = 0; trial < 500; trial++) {
        size_t n = test_rng_below(&r, sizeof buf + 1u);
        size_t i;
        for (i = 0; i < n; i++) {
            buf[i] = (uint8_t)test_rng_next(&r);
        }
        assert_int_equal(adcs_crc32c(buf, n), crc32c_bitwise(buf, n));
    }
}

static void incremental_equals_one_shot(void **state)
{
    const uint8_t *msg = (const uint8_t *)"The quick brown fox jumps over the lazy dog";
    size_t n = strlen((const char *)msg);
    size_t cut;
    (void)state;
    for (cut = 0; cut <= n; cut++) {
        uint32_t reg = adcs_crc32c_update(ADCS_CRC32C_INIT, msg, cut);
        reg = adcs_crc32c_update(reg, msg + cut, n - cut);
        assert_int_equal(adcs_crc32c_final(reg), adcs_crc32c(msg, n));
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(check_value),
        cmocka_unit_test(rfc3720_vectors),
        cmocka_unit_test(empty_input),
        cmocka_unit_test(matches_bitwise_reference),
        cmocka_unit_test(incremental_equals_one_shot),
    };
    return cmocka_run_group_tests_name("crc32c", tests, NULL, NULL);
}
