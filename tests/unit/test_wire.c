/* The little-endian cursor helpers, including the signed types no message uses yet. */
#include <string.h>

#include "adcs/wire.h"
#include "test_support.h"

static void signed_round_trip_at_the_limits(void **state)
{
    uint8_t buf[32];
    adcs_writer_t w;
    adcs_reader_t r;
    (void)state;
    adcs_writer_init(&w, buf, sizeof buf);
    adcs_put_i8(&w, INT8_MIN);
    adcs_put_i8(&w, -1);
    adcs_put_i16(&w, INT16_MIN);
    adcs_put_i16(&w, INT16_MAX);
    adcs_put_i32(&w, INT32_MIN);
    adcs_put_i32(&w, -123456789);
    adcs_put_i64(&w, INT64_MIN);
    assert_false(w.overflow);
    assert_int_equal(w.pos, 1 + 1 + 2 + 2 + 4 + 4 + 8);
    assert_int_equal(buf[0], 0x80);
    assert_int_equal(buf[1], 0xFF);
    assert_int_equal(buf[2], 0x00);
    assert_int_equal(buf[3], 0x80);
    adcs_reader_init(&r, buf, w.pos);
    assert_int_equal(adcs_get_i8(&r), INT8_MIN);
    assert_int_equal(adcs_get_i8(&r), -1);
    assert_int_equal(adcs_get_i16(&r), INT16_MIN);
    assert_int_equal(adcs_get_i16(&r), INT16_MAX);
    assert_int_equal(adcs_get_i32(&r), INT32_MIN);
    assert_int_equal(adcs_get_i32(&r), -123456789);
    assert_true(adcs_get_i64(&r) == INT64_MIN);
    assert_false(r.overflow);
}

static void overflow_latches_and_writes_nothing(void **state)
{
    uint8_t buf[8];
    adcs_writer_t w;
    adcs_reader_t r;
    (void)state;
    memset(buf, 0xEE, sizeof buf);
    adcs_writer_init(&w, buf, 3);
    adcs_put_u16(&w, 0x1234);
    adcs_put_u16(&w, 0x5678); /* does not fit */
    adcs_put_u8(&w, 0x9A);    /* would fit, but the cursor has latched */
    assert_true(w.overflow);
    assert_int_equal(w.pos, 2);
    assert_int_equal(buf[2], 0xEE);
    adcs_reader_init(&r, buf, 3);
    assert_int_equal(adcs_get_u16(&r), 0x1234);
    assert_int_equal(adcs_get_u32(&r), 0);
    assert_true(r.overflow);
    assert_int_equal(adcs_get_u8(&r), 0);
}

static void float_bits(void **state)
{
    (void)state;
    assert_int_equal(adcs_f32_bits(1.0f), 0x3F800000u);
    assert_true(adcs_f32_from_bits(0xC0200000u) == -2.5f);
    assert_true(adcs_f32_bits_nonfinite(0x7F800000u));  /* +Inf */
    assert_true(adcs_f32_bits_nonfinite(0xFFC00000u));  /* -NaN */
    assert_false(adcs_f32_bits_nonfinite(0x7F7FFFFFu)); /* FLT_MAX */
    assert_false(adcs_f32_bits_nonfinite(0x00000001u)); /* smallest subnormal */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(signed_round_trip_at_the_limits),
        cmocka_unit_test(overflow_latches_and_writes_nothing),
        cmocka_unit_test(float_bits),
    };
    return cmocka_run_group_tests_name("wire", tests, NULL, NULL);
}
