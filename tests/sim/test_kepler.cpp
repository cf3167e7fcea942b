// Keplerian elements <-> Cartesian: round trips over a grid of elements,
// the circular / equatorial conventions, Kepler's equation, bad input.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "adcs_sim/dynamics/kepler.hpp"

// cmocka last: its fail() macro clashes with <ios>.
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using adcs::sim::KeplerElements;

namespace
{

constexpr double kMu = 3.986004418e14; // [m^3/s^2]

double angle_diff(double a, double b)
{
    return std::abs(std::remainder(a - b, 2.0 * M_PI));
}

void test_kepler_equation(void **)
{
    for (double e : {0.0, 0.001, 0.3, 0.7, 0.95, 0.999}) {
        for (double m = -10.0; m <= 10.0; m += 0.37) {
            const double ecc = adcs::sim::eccentric_from_mean_anomaly(m, e);
            assert_true(std::abs(ecc - e * std::sin(ecc) - m) < 1e-13 * std::max(1.0, std::abs(m)));
            const double nu = adcs::sim::true_from_eccentric_anomaly(ecc, e);
            assert_true(std::abs(adcs::sim::eccentric_from_true_anomaly(nu, e) - ecc) < 1e-9);
            assert_true(std::abs(adcs::sim::mean_from_true_anomaly(nu, e) - m) < 1e-9);
        }
    }
}

void test_round_trip_grid(void **)
{
    double worst_r = 0.0, worst_v = 0.0;
    int n = 0;
    for (double e : {0.0001, 0.01, 0.2, 0.7}) {
        for (double inc : {0.1, 51.6, 97.8, 179.0}) {
            for (double raan : {0.0, 120.0, 300.0}) {
                for (double argp : {10.0, 200.0}) {
                    for (double nu : {0.0, 90.0, 181.0, 359.0}) {
                        KeplerElements el{7e6 / (1.0 - e),   e,
                                          inc * M_PI / 180,  raan * M_PI / 180,
                                          argp * M_PI / 180, nu * M_PI / 180};
                        Eigen::Vector3d r, v, r2, v2;
                        adcs::sim::cartesian_from_kepler(el, kMu, r, v);
                        const KeplerElements b = adcs::sim::kepler_from_cartesian(r, v, kMu);
                        assert_true(std::abs(b.a_m - el.a_m) < 1e-6 * el.a_m * 1e-3);
                        assert_true(std::abs(b.e - el.e) < 1e-12);
                        assert_true(std::abs(b.i_rad - el.i_rad) < 1e-12);
                        assert_true(angle_diff(b.raan_rad, el.raan_rad) < 1e-10);
                        assert_true(angle_diff(b.argp_rad, el.argp_rad) < 1e-8);
                        assert_true(angle_diff(b.nu_rad, el.nu_rad) < 1e-8);
                        adcs::sim::cartesian_from_kepler(b, kMu, r2, v2);
                        worst_r = std::max(worst_r, (r2 - r).norm());
                        worst_v = std::max(worst_v, (v2 - v).norm());
                        ++n;
                    }
                }
            }
        }
    }
    std::printf("%d round trips: worst |dr| %.3e m, |dv| %.3e m/s\n", n, worst_r, worst_v);
    assert_true(worst_r < 1e-6);
    assert_true(worst_v < 1e-9);
}

// Singular cases: the documented conventions, and the state is reproduced.
void test_singular_conventions(void **)
{
    struct Case {
        double e, i_deg;
        bool circular, equatorial;
    } cases[] = {{0.0, 51.6, true, false},
                 {0.01, 0.0, false, true},
                 {0.0, 0.0, true, true},
                 {0.0, 180.0, true, true},
                 {0.02, 180.0, false, true}};
    for (const Case &c : cases) {
        KeplerElements el{6.9e6, c.e, c.i_deg * M_PI / 180, 0.7, 0.9, 2.0};
        Eigen::Vector3d r, v, r2, v2;
        adcs::sim::cartesian_from_kepler(el, kMu, r, v);
        const KeplerElements b = adcs::sim::kepler_from_cartesian(r, v, kMu);
        if (c.equatorial) {
            assert_true(b.raan_rad == 0.0);
        }
        if (c.circular) {
            assert_true(b.argp_rad == 0.0);
            assert_true(b.e < 1e-14);
        }
        adcs::sim::cartesian_from_kepler(b, kMu, r2, v2);
        std::printf("e=%.2f i=%.0f: raan %.6f argp %.6f nu %.6f |dr| %.2e m\n", c.e, c.i_deg,
                    b.raan_rad, b.argp_rad, b.nu_rad, (r2 - r).norm());
        assert_true((r2 - r).norm() < 1e-6);
        assert_true((v2 - v).norm() < 1e-9);
        // The angle from the reference direction to r (argument of latitude or
        // true longitude) is preserved: argp + nu (+ raan for equatorial
        // prograde) equals the input sum.
        const double sum_in = el.argp_rad + el.nu_rad +
                              (c.equatorial ? (c.i_deg > 90 ? -el.raan_rad : el.raan_rad) : 0.0);
        const double sum_out = b.argp_rad + b.nu_rad;
        assert_true(angle_diff(sum_in, sum_out) < 1e-9);
    }
}

void test_propagate_period(void **)
{
    KeplerElements el{7.0e6, 0.1, 0.9, 0.3, 0.4, 0.5};
    Eigen::Vector3d r0, v0, r, v;
    adcs::sim::cartesian_from_kepler(el, kMu, r0, v0);
    const double period = 2 * M_PI * std::sqrt(el.a_m * el.a_m * el.a_m / kMu);
    adcs::sim::kepler_propagate(r0, v0, kMu, 100 * period, r, v);
    assert_true((r - r0).norm() < 1e-4);
    adcs::sim::kepler_propagate(r0, v0, kMu, -0.5 * period, r, v);
    // Half a period back from nu = 0.5 rad; angular momentum and energy conserved.
    assert_true((r.cross(v) - r0.cross(v0)).norm() < 1e-9 * r0.cross(v0).norm());
}

void test_bad_input(void **)
{
    Eigen::Vector3d r, v;
    int thrown = 0;
    try {
        adcs::sim::cartesian_from_kepler(KeplerElements{7e6, 1.0, 0, 0, 0, 0}, kMu, r, v);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    try {
        adcs::sim::cartesian_from_kepler(KeplerElements{-7e6, 0.1, 0, 0, 0, 0}, kMu, r, v);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    try { // hyperbolic
        adcs::sim::kepler_from_cartesian(Eigen::Vector3d(7e6, 0, 0), Eigen::Vector3d(0, 12e3, 0),
                                         kMu);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    try { // rectilinear
        adcs::sim::kepler_from_cartesian(Eigen::Vector3d(7e6, 0, 0), Eigen::Vector3d(1e3, 0, 0),
                                         kMu);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    try {
        adcs::sim::kepler_from_cartesian(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1e3, 0, 0), kMu);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    assert_int_equal(thrown, 5);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kepler_equation),
        cmocka_unit_test(test_round_trip_grid),
        cmocka_unit_test(test_singular_conventions),
        cmocka_unit_test(test_propagate_period),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
