// Tests of host_sim/src/env/atmosphere.cpp: Harris-Priester against Orekit 13.1.9
// (tools/golden/gen_harris_priester.py), hand-computed table and bulge cases,
// limits, WGS84 heights.
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "adcs_sim/env/atmosphere.hpp"
#include "forces_test_util.hpp"

// cmocka last: its fail() macro would clash with the C++ standard headers.
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using adcs::sim::HarrisPriester;
using Eigen::Vector3d;

namespace
{

constexpr double kDeg = 0.017453292519943295;

Vector3d col3(const forces_test::Csv &csv, const std::vector<double> &row, const char *prefix,
              const char *suffix)
{
    const std::string p(prefix);
    const std::string s(suffix);
    return {row[csv.col(p + "x" + s)], row[csv.col(p + "y" + s)], row[csv.col(p + "z" + s)]};
}

void test_orekit_golden(void **state)
{
    (void)state;
    const auto csv = forces_test::read_csv("tests/golden/sim/harris_priester.csv");
    assert_true(csv.rows.size() >= 50);
    double worst = 0.0;
    double worst_gcrf = 0.0;
    double worst_radial = 0.0;
    double worst_geodetic = 0.0;
    int zeros = 0;
    for (const auto &row : csv.rows) {
        const HarrisPriester hp(row[csv.col("n")]);
        const Vector3d r_e = col3(csv, row, "", "_itrf_m");
        const Vector3d s_e = col3(csv, row, "sun_", "_itrf_m");
        const Vector3d r_n = col3(csv, row, "", "_gcrf_m");
        const Vector3d s_n = col3(csv, row, "sun_", "_gcrf_m");
        const double h = row[csv.col("h_orekit_m")];
        const double rho_ref = row[csv.col("rho_kg_m3")];
        // Orekit evaluates the bulge in its Earth frame (ITRF): the same inputs here.
        const double rho = hp.density_kg_m3(h, r_e, s_e);
        if (rho_ref == 0.0) {
            assert_true(rho == 0.0);
            ++zeros;
        } else {
            worst = std::fmax(worst, std::fabs(rho - rho_ref) / rho_ref);
            // The M&G form (bulge in GCRF) differs by the pole offset of GCRF vs ITRF.
            worst_gcrf =
                std::fmax(worst_gcrf, std::fabs(hp.density_kg_m3(h, r_n, s_n) - rho_ref) / rho_ref);
        }
        worst_radial =
            std::fmax(worst_radial, std::fabs(adcs::sim::wgs84_radial_height_m(r_e) - h));
        worst_geodetic =
            std::fmax(worst_geodetic, std::fabs(adcs::sim::wgs84_geodetic_height_m(r_e) -
                                                row[csv.col("h_geodetic_m")]));
    }
    std::printf("harris-priester vs Orekit: %zu points (%d above 1000 km), max rel. error %.3e "
                "(ITRF inputs), %.3e (bulge in GCRF); heights: radial %.3e m, geodetic %.3e m\n",
                csv.rows.size(), zeros, worst, worst_gcrf, worst_radial, worst_geodetic);
    assert_true(zeros > 0);
    assert_true(worst < 1e-6);
    assert_true(worst_radial < 1e-6);
    assert_true(worst_geodetic < 1e-6);
}

void test_hand_values(void **state)
{
    (void)state;
    const HarrisPriester hp(4.0);
    const Vector3d sun(1.496e11, 0.0, 0.0);
    const double r = 6778137.0;
    // Apex: right ascension of the Sun + 30 deg, same declination (0).
    const Vector3d apex(r * std::cos(30 * kDeg), r * std::sin(30 * kDeg), 0.0);
    const Vector3d antapex = -apex;
    assert_true(std::fabs(hp.density_kg_m3(400e3, apex, sun) - 7.492e-12) < 1e-14 * 7.492e-12);
    assert_true(std::fabs(hp.density_kg_m3(400e3, antapex, sun) - 2.249e-12) < 1e-26);
    // psi = 90 deg at 410 km: cos^4(45 deg) = 1/4 and geometric means of the nodes.
    const Vector3d side(r * std::cos(120 * kDeg), r * std::sin(120 * kDeg), 0.0);
    const double rmin = std::sqrt(2.249e-12 * 1.558e-12);
    const double rmax = std::sqrt(7.492e-12 * 5.684e-12);
    const double hand = rmin + 0.25 * (rmax - rmin);
    assert_true(std::fabs(hp.density_kg_m3(410e3, side, sun) - hand) < 1e-14 * hand);
    // n = 2 at the same point: cos^2(45 deg) = 1/2.
    const HarrisPriester hp2(2.0);
    const double hand2 = rmin + 0.5 * (rmax - rmin);
    assert_true(std::fabs(hp2.density_kg_m3(410e3, side, sun) - hand2) < 1e-14 * hand2);
    // The bulge is evaluated from directions only: scaling the vectors changes nothing.
    assert_true(hp.density_kg_m3(410e3, 3.0 * side, 0.5 * sun) ==
                hp.density_kg_m3(410e3, side, sun));
    // Sun out of the equator: apex at the Sun's declination.
    const Vector3d sun_dec(std::cos(20 * kDeg), 0.0, std::sin(20 * kDeg));
    const Vector3d apex_dec(std::cos(20 * kDeg) * std::cos(30 * kDeg),
                            std::cos(20 * kDeg) * std::sin(30 * kDeg), std::sin(20 * kDeg));
    assert_true(std::fabs(hp.density_kg_m3(500e3, apex_dec, sun_dec) - 2.042e-12) <
                1e-14 * 2.042e-12);
}

void test_limits(void **state)
{
    (void)state;
    const HarrisPriester hp;
    assert_true(hp.cos_exponent() == 4.0);
    const Vector3d sun(1.0, 0.0, 0.0);
    const Vector3d r(0.0, 7e6, 0.0);
    assert_true(hp.density_kg_m3(1000e3 + 1e-6, r, sun) == 0.0);
    assert_true(hp.density_kg_m3(5000e3, r, sun) == 0.0);
    assert_true(hp.density_kg_m3(1000e3, r, sun) > 1.15e-15);
    // 100 km: min = max, no bulge.
    assert_true(std::fabs(hp.density_kg_m3(100e3, r, sun) - 4.974e-7) < 1e-21);
    bool threw = false;
    try {
        (void)hp.density_kg_m3(99999.0, r, sun);
    } catch (const std::domain_error &e) {
        threw = std::string(e.what()).find("below the table's lowest height") != std::string::npos;
    }
    assert_true(threw);
    // Continuity at every table node.
    const double nodes[] = {120e3, 300e3, 500e3, 800e3, 960e3};
    for (double h : nodes) {
        const double a = hp.density_kg_m3(h - 1e-4, r, sun);
        const double b = hp.density_kg_m3(h + 1e-4, r, sun);
        assert_true(std::fabs(a - b) < 1e-7 * a);
    }
    // Monotonic decrease with height at a fixed direction.
    double prev = hp.density_kg_m3(100e3, r, sun);
    for (double h = 105e3; h <= 1000e3; h += 5e3) {
        const double rho = hp.density_kg_m3(h, r, sun);
        assert_true(rho < prev);
        prev = rho;
    }
}

void test_errors(void **state)
{
    (void)state;
    auto throws_arg = [](auto &&f) {
        try {
            f();
        } catch (const std::invalid_argument &) {
            return true;
        }
        return false;
    };
    assert_true(throws_arg([] { HarrisPriester hp(0.5); }));
    assert_true(throws_arg([] { HarrisPriester hp(NAN); }));
    const HarrisPriester hp;
    const Vector3d sun(1.0, 0.0, 0.0);
    assert_true(throws_arg([&] { (void)hp.density_kg_m3(400e3, Vector3d::Zero(), sun); }));
    assert_true(throws_arg([&] { (void)hp.density_kg_m3(400e3, sun, Vector3d::Zero()); }));
    assert_true(throws_arg([&] { (void)hp.density_kg_m3(NAN, sun, sun); }));
    assert_true(throws_arg([] { (void)adcs::sim::wgs84_geodetic_height_m(Vector3d(1.0, 0, 0)); }));
    assert_true(throws_arg([] { (void)adcs::sim::wgs84_radial_height_m(Vector3d(NAN, 0, 0)); }));
}

void test_heights(void **state)
{
    (void)state;
    const double a = adcs::sim::kWgs84A_m;
    const double b = a * (1.0 - adcs::sim::kWgs84F);
    // Equator and poles: both heights are exact.
    assert_true(std::fabs(adcs::sim::wgs84_geodetic_height_m(Vector3d(a + 500e3, 0, 0)) - 500e3) <
                1e-8);
    assert_true(std::fabs(adcs::sim::wgs84_geodetic_height_m(Vector3d(0, 0, b + 500e3)) - 500e3) <
                1e-8);
    assert_true(std::fabs(adcs::sim::wgs84_geodetic_height_m(Vector3d(0, 0, -b - 700e3)) - 700e3) <
                1e-8);
    assert_true(std::fabs(adcs::sim::wgs84_radial_height_m(Vector3d(0, 0, b + 500e3)) - 500e3) <
                1e-8);
    // A point built from geodetic coordinates (lat 45 deg, h 500 km) comes back.
    const double lat = 45 * kDeg;
    const double e2 = adcs::sim::kWgs84F * (2.0 - adcs::sim::kWgs84F);
    const double n = a / std::sqrt(1.0 - e2 * std::sin(lat) * std::sin(lat));
    const Vector3d p((n + 500e3) * std::cos(lat), 0.0, (n * (1.0 - e2) + 500e3) * std::sin(lat));
    assert_true(std::fabs(adcs::sim::wgs84_geodetic_height_m(p) - 500e3) < 1e-8);
    // The radial height there is larger by a few metres (see atmosphere.hpp).
    const double d = adcs::sim::wgs84_radial_height_m(p) - 500e3;
    assert_true(d > 0.0 && d < 10.0);
    // The GCRF/ITRF convenience overload uses the geodetic height.
    const HarrisPriester hp;
    const Vector3d sun(1.0, 0.0, 0.0);
    assert_true(hp.density_kg_m3(p, p, sun) ==
                hp.density_kg_m3(adcs::sim::wgs84_geodetic_height_m(p), p, sun));
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_orekit_golden), cmocka_unit_test(test_hand_values),
        cmocka_unit_test(test_limits),        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_heights),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
