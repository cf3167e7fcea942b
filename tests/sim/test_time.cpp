// Time scales: UTC -> TAI -> TT offsets, leap seconds, ISO 8601 parsing.
#include <cmath>

#include "adcs_sim/env/time.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

double tai_minus_utc_s(Instant t)
{
    double a1 = 0, a2 = 0, u1 = 0, u2 = 0;
    to_tai_jd(t, a1, a2);
    to_utc_jd(t, u1, u2);
    return ((a1 - u1) + (a2 - u2)) * 86400.0;
}

double tt_minus_tai_s(Instant t)
{
    double a1 = 0, a2 = 0;
    to_tai_jd(t, a1, a2);
    return ((t.tt1 - a1) + (t.tt2 - a2)) * 86400.0;
}

void test_offsets_at_known_dates(void **)
{
    // IERS Bulletin C: TAI-UTC = 37 s since 2017-01-01, 36 s from 2015-07-01.
    assert_true(std::fabs(tai_minus_utc_s(instant_from_iso_utc("2017-01-01T00:00:00Z")) - 37.0) <
                1e-6);
    assert_true(std::fabs(tai_minus_utc_s(instant_from_iso_utc("2027-03-01T12:00:00Z")) - 37.0) <
                1e-6);
    // (2016-12-31 itself has 86401 s: a quasi-JD difference is not TAI-UTC on it.)
    assert_true(std::fabs(tai_minus_utc_s(instant_from_iso_utc("2016-12-30T12:00:00Z")) - 36.0) <
                1e-6);
    assert_true(std::fabs(tai_minus_utc_s(instant_from_iso_utc("2015-06-29T12:00:00Z")) - 35.0) <
                1e-6);
    // TT - TAI = 32.184 s exactly (IAU 1991).
    assert_true(std::fabs(tt_minus_tai_s(instant_from_iso_utc("2027-03-01T12:00:00Z")) - 32.184) <
                1e-6);
    // J2000.0 = 2000-01-01T11:58:55.816 UTC = JD 2451545.0 TT.
    const Instant j2000 = instant_from_iso_utc("2000-01-01T11:58:55.816Z");
    assert_true(std::fabs(((j2000.tt1 - 2451545.0) + j2000.tt2) * 86400.0) < 1e-6);
    assert_true(std::fabs(mjd_utc(instant_from_iso_utc("2020-01-01T00:00:00Z")) - 58849.0) < 1e-9);
}

void test_leap_second_day(void **)
{
    const Instant before = instant_from_iso_utc("2016-12-31T23:59:59Z");
    const Instant leap = instant_from_iso_utc("2016-12-31T23:59:60Z");
    const Instant after = instant_from_iso_utc("2017-01-01T00:00:00Z");
    assert_true(std::fabs(seconds_between(before, leap) - 1.0) < 1e-6);
    assert_true(std::fabs(seconds_between(before, after) - 2.0) < 1e-6);
    assert_true(to_iso_utc(leap) == "2016-12-31T23:59:60.000Z");
    assert_true(to_iso_utc(add_seconds(leap, 0.5)) == "2016-12-31T23:59:60.500Z");
    assert_true(to_iso_utc(add_seconds(leap, 1.0)) == "2017-01-01T00:00:00.000Z");
    // A day without a leap second has no 23:59:60.
    std::string msg = envtest::expect_throw<std::invalid_argument>(
        [] { (void)instant_from_iso_utc("2019-06-30T23:59:60Z"); });
    assert_true(envtest::contains(msg, "2019-06-30T23:59:60Z") &&
                envtest::contains(msg, "leap second"));
}

void test_iso_round_trip(void **)
{
    assert_true(to_iso_utc(instant_from_iso_utc("2027-03-01T12:00:00Z")) ==
                "2027-03-01T12:00:00.000Z");
    assert_true(to_iso_utc(instant_from_iso_utc("2027-03-01T12:34:56.789Z")) ==
                "2027-03-01T12:34:56.789Z");
    assert_true(to_iso_utc(instant_from_iso_utc("2024-02-29T23:59:59.999+00:00")) ==
                "2024-02-29T23:59:59.999Z");
}

void test_iso_errors(void **)
{
    const char *bad[] = {
        "",
        "abc",
        "2027-03-01 12:00:00Z",
        "2027-03-01T12:00:00",
        "2027-03-01T12:00:00+01:00",
        "2027-03-01T12:00:00.Z",
        "2027-3-01T12:00:00Z",
        "2027-13-01T12:00:00Z",
        "2027-02-29T12:00:00Z",
        "2027-03-01T24:00:00Z",
        "2027-03-01T12:60:00Z",
        "2027-03-01T12:00:61Z",
        "1899-12-31T00:00:00Z",
        "2027-03-01T12:00:00Zjunk",
    };
    for (const char *text : bad) {
        std::string msg =
            envtest::expect_throw<std::invalid_argument>([&] { (void)instant_from_iso_utc(text); });
        if (!envtest::contains(msg, std::string("'") + text + "'")) {
            fail_msg("message for '%s' does not name it: %s", text, msg.c_str());
        }
    }
    envtest::expect_throw<std::invalid_argument>([] { (void)instant_from_utc_jd(NAN, 0.0); });
}

// Before UTC existed (1960): read as UT with TAI - UTC = 0, so TT - UTC = 32.184 s.
void test_pre_1960(void **)
{
    const Instant t = instant_from_iso_utc("1950-06-01T00:00:00Z");
    double u1 = 0.0, u2 = 0.0;
    to_utc_jd(t, u1, u2);
    assert_true(std::fabs(seconds_between(instant_from_utc_jd(u1, u2), t)) < 1e-6);
    assert_true(std::fabs(((t.tt1 - u1) + (t.tt2 - u2)) * 86400.0 - 32.184) < 1e-6);
    assert_true(to_iso_utc(t) == "1950-06-01T00:00:00.000Z");
}

void test_decimal_year(void **)
{
    assert_true(std::fabs(decimal_year_utc(instant_from_iso_utc("2027-07-02T12:00:00Z")) - 2027.5) <
                1e-12);
    assert_true(std::fabs(decimal_year_utc(instant_from_iso_utc("2028-01-01T00:00:00Z")) - 2028.0) <
                1e-12);
    // Monotonic through a leap second, reaching 2017.0 at midnight.
    const double a = decimal_year_utc(instant_from_iso_utc("2016-12-31T23:59:59Z"));
    const double b = decimal_year_utc(instant_from_iso_utc("2016-12-31T23:59:60Z"));
    const double c = decimal_year_utc(instant_from_iso_utc("2017-01-01T00:00:00Z"));
    assert_true(a < b && b < c && std::fabs(c - 2017.0) < 1e-12);
    // 2028 is a leap year: day 183.0 of 366 is 2028-07-02T00:00.
    assert_true(std::fabs(decimal_year_utc(instant_from_iso_utc("2028-07-02T00:00:00Z")) -
                          (2028.0 + 183.0 / 366.0)) < 1e-12);
}

void test_arithmetic_precision(void **)
{
    const Instant t0 = instant_from_iso_utc("2026-01-01T00:00:00Z");
    // Ten years, then a microsecond: both survive.
    const Instant t1 = add_seconds(add_seconds(t0, 10.0 * 365.25 * 86400.0), 1e-6);
    assert_true(std::fabs(seconds_between(t0, t1) - (10.0 * 365.25 * 86400.0 + 1e-6)) < 1e-7);
    // A day of 0.1 s steps: from the start instant exact to the ns; summed
    // step by step, the rounding of tt2 (1e-16 d = 10 ps) adds up to a few us
    // per day (the bound documented in time.hpp).
    assert_true(std::fabs(seconds_between(t0, add_seconds(t0, 864000 * 0.1)) - 86400.0) < 1e-9);
    Instant t = t0;
    for (int i = 0; i < 864000; ++i) {
        t = add_seconds(t, 0.1);
    }
    std::printf("864000 accumulated steps of 0.1 s: drift %.3g s\n",
                seconds_between(t0, t) - 86400.0);
    assert_true(std::fabs(seconds_between(t0, t) - 86400.0) < 1e-5);
    assert_true(std::fabs(seconds_between(t1, t0) + seconds_between(t0, t1)) < 1e-9);
    // UT1 with a given UT1-UTC.
    double u1 = 0, u2 = 0, b1 = 0, b2 = 0;
    to_utc_jd(t0, u1, u2);
    to_ut1_jd(t0, 0.3, b1, b2);
    assert_true(std::fabs(((b1 - u1) + (b2 - u2)) * 86400.0 - 0.3) < 1e-6);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_offsets_at_known_dates),
        cmocka_unit_test(test_leap_second_day),
        cmocka_unit_test(test_iso_round_trip),
        cmocka_unit_test(test_iso_errors),
        cmocka_unit_test(test_pre_1960),
        cmocka_unit_test(test_pre_1960),
        cmocka_unit_test(test_decimal_year),
        cmocka_unit_test(test_arithmetic_precision),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
