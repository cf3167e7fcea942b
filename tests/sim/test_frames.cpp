// GCRF -> ITRF against skyfield's itrs frame (tools/golden/gen_frames.py),
// EOP file reading, the X/Y/s cache, velocity transform, WGS84 and NED.
#include <chrono>
#include <cmath>

#include "adcs_sim/env/eop.hpp"
#include "adcs_sim/env/frames.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

constexpr double kMas = M_PI / 180.0 / 3600.0 / 1000.0; // [rad]
const char *kEopFile = "tests/golden/sim/finals2000A_2020_2026.txt";

// Rotation angle of a * b^T [rad].
double angle_between(const Eigen::Matrix3d &a, const Eigen::Matrix3d &b)
{
    const Eigen::Matrix3d d = a * b.transpose();
    const double c = std::fmax(-1.0, std::fmin(1.0, 0.5 * (d.trace() - 1.0)));
    // acos loses resolution near 0: use the skew part instead.
    const double s =
        0.5 * std::sqrt(std::pow(d(2, 1) - d(1, 2), 2) + std::pow(d(0, 2) - d(2, 0), 2) +
                        std::pow(d(1, 0) - d(0, 1), 2));
    return std::atan2(s, c);
}

void compare_golden(bool with_eop, bool use_dxdy, double limit_mas, const char *label)
{
    const EopTable table = EopTable::load(kEopFile);
    const envtest::Csv csv = envtest::read_csv("tests/golden/sim/frames.csv");
    double worst = 0.0;
    int n = 0;
    for (size_t i = 0; i < csv.rows.size(); ++i) {
        if ((csv.str(i, "eop") == "eop") != with_eop) {
            continue;
        }
        const Instant t = instant_from_iso_utc(csv.str(i, "iso_utc"));
        EopValues v = with_eop ? table.at(t) : EopValues{};
        if (!use_dxdy) {
            v.dx_rad = v.dy_rad = 0.0;
        }
        const EarthOrientation eo = earth_orientation(t, v);
        Eigen::Matrix3d ref;
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) {
                ref(r, c) = csv.num(i, "r" + std::to_string(r) + std::to_string(c));
            }
        }
        worst = std::fmax(worst, angle_between(eo.dcm_EN, ref));
        ++n;
    }
    std::printf("GCRF->ITRF vs skyfield itrs, %s: max rotation difference %.3f mas over %d epochs "
                "(%.1f mm at 7000 km)\n",
                label, worst / kMas, n, worst * 7.0e9);
    assert_true(n >= 20);
    assert_true(worst < limit_mas * kMas);
}

void test_golden_zero_eop(void **)
{
    compare_golden(false, false, 1.0, "zero EOP");
}
void test_golden_eop_without_dxdy(void **)
{
    compare_golden(true, false, 1.0, "EOP, dX=dY=0 (as skyfield)");
}
void test_golden_eop_with_dxdy(void **)
{
    compare_golden(true, true, 2.0, "EOP with dX, dY");
}

void test_eop_reading(void **)
{
    const EopTable t = EopTable::load(kEopFile);
    assert_true(t.first_mjd() == 58849.0 && t.last_mjd() == 61111.0);
    // First line of the excerpt (2020-01-01), Bulletin A columns:
    // x 0.076577" y 0.282336" UT1-UTC -0.1771554 s dX 0.489 mas dY 0.146 mas.
    const EopValues v = t.at_mjd_utc(58849.0);
    const double as = kMas * 1000.0;
    assert_true(std::fabs(v.xp_rad - 0.076577 * as) < 1e-15 &&
                std::fabs(v.yp_rad - 0.282336 * as) < 1e-15);
    assert_true(std::fabs(v.ut1_minus_utc_s - -0.1771554) < 1e-12);
    assert_true(std::fabs(v.dx_rad - 0.489 * kMas) < 1e-15 &&
                std::fabs(v.dy_rad - 0.146 * kMas) < 1e-15);
    // Midpoint is the mean of the neighbours.
    const EopValues a = t.at_mjd_utc(59000.0), b = t.at_mjd_utc(59001.0), m = t.at_mjd_utc(59000.5);
    assert_true(std::fabs(m.xp_rad - 0.5 * (a.xp_rad + b.xp_rad)) < 1e-15);
    assert_true(std::fabs(m.ut1_minus_utc_s - 0.5 * (a.ut1_minus_utc_s + b.ut1_minus_utc_s)) <
                1e-12);
    std::string msg =
        envtest::expect_throw<std::out_of_range>([&] { (void)t.at_mjd_utc(58848.9); });
    assert_true(envtest::contains(msg, "58848.9") && envtest::contains(msg, kEopFile));
    envtest::expect_throw<std::out_of_range>(
        [&] { (void)t.at(instant_from_iso_utc("2027-01-01T00:00:00Z")); });
    // Zero table: everything zero, any date.
    const EopTable z = EopTable::zero();
    assert_true(z.is_zero());
    const EopValues zv = z.at(instant_from_iso_utc("2099-01-01T00:00:00Z"));
    assert_true(zv.xp_rad == 0.0 && zv.ut1_minus_utc_s == 0.0 && zv.dx_rad == 0.0);
}

void test_eop_errors(void **)
{
    std::string msg = envtest::expect_throw<std::runtime_error>(
        [] { (void)EopTable::load("tests/golden/sim/none.all"); });
    assert_true(envtest::contains(msg, "tests/golden/sim/none.all"));
    // A real line and one with a broken UT1-UTC field.
    const std::string l1 =
        "20 1 1 58849.00 I  0.076577 0.000029  0.282336 0.000030  I-0.1772554 0.0000116  0.3232 "
        "0.0093  I     "
        "0.270    0.150    -0.034    0.150  0.076572  0.282350 -0.1772520     0.260    -0.040";
    std::string l2 = l1;
    l2.replace(7, 8, "58850.00");
    std::string bad = l2;
    bad.replace(58, 10, "-0.17x2554");
    msg = envtest::expect_throw<std::runtime_error>(
        [&] { (void)EopTable::load(envtest::write_temp("eop_bad.txt", l1 + "\n" + bad + "\n")); });
    assert_true(envtest::contains(msg, "eop_bad.txt:2") && envtest::contains(msg, "UT1-UTC"));
    // A gap of days.
    std::string gap = l1;
    gap.replace(7, 8, "58852.00");
    msg = envtest::expect_throw<std::runtime_error>(
        [&] { (void)EopTable::load(envtest::write_temp("eop_gap.txt", l1 + "\n" + gap + "\n")); });
    assert_true(envtest::contains(msg, "eop_gap.txt:2"));
    // Not a finals line at all.
    msg = envtest::expect_throw<std::runtime_error>(
        [&] { (void)EopTable::load(envtest::write_temp("eop_text.txt", "hello\n")); });
    assert_true(envtest::contains(msg, "eop_text.txt:1"));
    // Placeholder lines (MJD only) end the table; data after them is an error.
    const EopTable ok =
        EopTable::load(envtest::write_temp("eop_tail.txt", l1 + "\n" + l2 + "\n28 1 1 61792.00\n"));
    assert_true(ok.last_mjd() == 58850.0);
    msg = envtest::expect_throw<std::runtime_error>([&] {
        (void)EopTable::load(
            envtest::write_temp("eop_after.txt", l1 + "\n20 1 2 58850.00\n" + l2 + "\n"));
    });
    assert_true(envtest::contains(msg, "eop_after.txt:3"));
}

void test_leap_second_interpolation(void **)
{
    // UT1-UTC jumps by +1 s over the 2016-12-31 leap second; interpolation
    // across that day must not smear the step.
    auto line = [](int mjd, double dut) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "16 1 1 %5d.00 I  0.100000 0.000029  0.300000 0.000030  I%10.7f 0.0000116",
                      mjd, dut);
        return std::string(buf);
    };
    const EopTable t = EopTable::load(envtest::write_temp(
        "eop_leap.txt", line(57753, 0.5900) + "\n" + line(57754, -0.4080) + "\n"));
    const double mid = t.at_mjd_utc(57753.5).ut1_minus_utc_s;
    assert_true(std::fabs(mid - (0.5900 + 0.5 * (-0.4080 + 1.0 - 0.5900))) < 1e-12);
    assert_true(std::fabs(t.at_mjd_utc(57754.0).ut1_minus_utc_s - -0.4080) < 1e-12);
}

void test_cache_matches_full(void **)
{
    const EopTable table = EopTable::load(kEopFile);
    EarthOrientationCache cache(table);
    Instant t = instant_from_iso_utc("2023-05-17T03:00:00Z");
    double worst = 0.0;
    for (int i = 0; i < 400; ++i) {
        t = add_seconds(t, 977.3);
        worst =
            std::fmax(worst, angle_between(cache.at(t).dcm_EN, earth_orientation(t, table).dcm_EN));
    }
    std::printf("EarthOrientationCache (1 h nodes) vs full: max %.3g rad\n", worst);
    assert_true(worst < 1e-10);
    // Across the 2016-12-31 leap second (zero EOP, outside the excerpt).
    const EopTable zero = EopTable::zero();
    EarthOrientationCache zcache(zero);
    Instant z = instant_from_iso_utc("2016-12-31T12:00:00Z");
    double zworst = 0.0;
    for (int i = 0; i < 300; ++i) {
        z = add_seconds(z, 287.9);
        zworst = std::fmax(zworst,
                           angle_between(zcache.at(z).dcm_EN, earth_orientation(z, zero).dcm_EN));
    }
    std::printf("EarthOrientationCache across the 2016 leap second vs full: max %.3g rad\n",
                zworst);
    assert_true(zworst < 1e-10);
    // Cost per call, cached vs full (printed, not asserted: shared machine).
    Instant u = instant_from_iso_utc("2024-01-01T00:00:00Z");
    double sink = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 20000; ++i) {
        u = add_seconds(u, 0.1);
        sink += cache.at(u).dcm_EN(0, 0);
    }
    auto t1 = std::chrono::steady_clock::now();
    for (int i = 0; i < 200; ++i) {
        u = add_seconds(u, 0.1);
        sink += earth_orientation(u, table).dcm_EN(0, 0);
    }
    auto t2 = std::chrono::steady_clock::now();
    std::printf("cost: cached %.2f us/call, full %.1f us/call (%g)\n",
                std::chrono::duration<double, std::micro>(t1 - t0).count() / 20000.0,
                std::chrono::duration<double, std::micro>(t2 - t1).count() / 200.0, sink * 0.0);
    envtest::expect_throw<std::invalid_argument>([&] { EarthOrientationCache bad(table, 0.0); });
}

void test_velocity_transform(void **)
{
    // A point fixed on the Earth has zero ITRF velocity; its GCRF velocity
    // is the finite difference of its GCRF position.
    const EopTable table = EopTable::load(kEopFile);
    const Instant t = instant_from_iso_utc("2021-08-01T06:30:00Z");
    const Eigen::Vector3d r_E = geodetic_to_itrf_m(Geodetic{0.7, -1.2, 400e3});
    const EarthOrientation eo = earth_orientation(t, table);
    Eigen::Vector3d r_N, v_N;
    eo.to_gcrf(r_E, Eigen::Vector3d::Zero(), r_N, v_N);
    const double h = 0.5;
    const Eigen::Vector3d r_p = earth_orientation(add_seconds(t, h), table).position_to_gcrf(r_E);
    const Eigen::Vector3d r_m = earth_orientation(add_seconds(t, -h), table).position_to_gcrf(r_E);
    const Eigen::Vector3d v_fd = (r_p - r_m) / (2.0 * h);
    std::printf("velocity transform vs finite difference: %.3g m/s\n", (v_N - v_fd).norm());
    // The neglected precession-nutation rate (~3e-12 rad/s) is ~2e-5 m/s here.
    assert_true((v_N - v_fd).norm() < 1e-4);
    Eigen::Vector3d r_E2, v_E2;
    eo.to_itrf(r_N, v_N, r_E2, v_E2);
    assert_true((r_E2 - r_E).norm() < 1e-6 && v_E2.norm() < 1e-9);
    assert_true(std::fabs(eo.omega_EN_E_rad_s.norm() - kEarthRotationRate_rad_s) < 1e-18);
    // The rotation is orthonormal with det +1.
    assert_true((eo.dcm_EN * eo.dcm_EN.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-14);
    assert_true(std::fabs(eo.dcm_EN.determinant() - 1.0) < 1e-14);
}

void test_geodetic_round_trip(void **)
{
    uint64_t s = 12345;
    auto uni = [&s](double a, double b) {
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        return a + (b - a) * double((s * 0x2545F4914F6CDD1Dull) >> 11) / 9007199254740992.0;
    };
    double worst = 0.0;
    for (int i = 0; i < 2000; ++i) {
        Geodetic g{uni(-M_PI / 2, M_PI / 2), uni(-M_PI, M_PI), uni(-1000.0, 2.0e6)};
        if (i == 0)
            g.lat_rad = M_PI / 2;
        if (i == 1)
            g.lat_rad = -M_PI / 2;
        const Eigen::Vector3d r = geodetic_to_itrf_m(g);
        const Geodetic back = itrf_to_geodetic(r);
        const Eigen::Vector3d r2 = geodetic_to_itrf_m(back);
        worst = std::fmax(worst, (r2 - r).norm());
        assert_true(std::fabs(back.height_m - g.height_m) < 1e-6);
    }
    std::printf("geodetic round trip: max %.3g m\n", worst);
    assert_true(worst < 1e-6);
    // Known point: equator, prime meridian, h = 0 -> (a, 0, 0).
    const Eigen::Vector3d eq = geodetic_to_itrf_m(Geodetic{0.0, 0.0, 0.0});
    assert_true(std::fabs(eq.x() - 6378137.0) < 1e-6 && std::fabs(eq.y()) < 1e-9);
    const Eigen::Vector3d pole = geodetic_to_itrf_m(Geodetic{M_PI / 2, 0.0, 0.0});
    assert_true(std::fabs(pole.z() - 6356752.314245) < 1e-5);
    envtest::expect_throw<std::invalid_argument>([] {
        (void)geodetic_to_itrf_m(Geodetic{1.6, 0.0, 0.0});
    });
    envtest::expect_throw<std::invalid_argument>([] {
        (void)geodetic_to_itrf_m(Geodetic{NAN, 0.0, 0.0});
    });
    envtest::expect_throw<std::invalid_argument>(
        [] { (void)itrf_to_geodetic(Eigen::Vector3d::Zero()); });
}

void test_ned(void **)
{
    for (double lat : {-1.5, -0.3, 0.0, 0.8, M_PI / 2}) {
        for (double lon : {-3.0, 0.0, 2.0}) {
            const Eigen::Matrix3d m = dcm_ned_from_itrf(lat, lon);
            assert_true((m * m.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-15);
            assert_true(std::fabs(m.determinant() - 1.0) < 1e-15);
            // Down is minus the ellipsoid normal: a point moved up by 1 m
            // moves by -1 along D.
            const Eigen::Vector3d d = geodetic_to_itrf_m(Geodetic{lat, lon, 1.0}) -
                                      geodetic_to_itrf_m(Geodetic{lat, lon, 0.0});
            assert_true((m * d - Eigen::Vector3d(0, 0, -1)).norm() < 1e-8);
            // North: increasing latitude.
            const Eigen::Vector3d n = geodetic_to_itrf_m(Geodetic{lat - 1e-7, lon, 0.0}) -
                                      geodetic_to_itrf_m(Geodetic{lat - 2e-7, lon, 0.0});
            assert_true((m * n).normalized().x() > 0.999999);
        }
    }
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden_zero_eop),
        cmocka_unit_test(test_golden_eop_without_dxdy),
        cmocka_unit_test(test_golden_eop_with_dxdy),
        cmocka_unit_test(test_eop_reading),
        cmocka_unit_test(test_eop_errors),
        cmocka_unit_test(test_leap_second_interpolation),
        cmocka_unit_test(test_cache_matches_full),
        cmocka_unit_test(test_velocity_transform),
        cmocka_unit_test(test_geodetic_round_trip),
        cmocka_unit_test(test_ned),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
