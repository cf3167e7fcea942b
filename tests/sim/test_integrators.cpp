// Integrators: RK4 convergence order, DP54 against closed-form solutions,
// dense output, step-size underflow, and the Must-show two-body check
// "< 1 mm after 10 orbits" against the analytic Kepler propagator.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "adcs_sim/dynamics/integrators.hpp"
#include "adcs_sim/dynamics/kepler.hpp"

// cmocka last: its fail() macro clashes with <ios>.
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using adcs::sim::AdaptiveOptions;
using adcs::sim::DormandPrince54;
using Vec2 = Eigen::Matrix<double, 2, 1>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

namespace
{

constexpr double kMuEarth = 3.986004418e14; // [m^3/s^2] IERS 2010 / EGM2008 GM

// Harmonic oscillator x'' = -x: x = cos t, v = -sin t.
Vec2 oscillator(double, const Vec2 &x)
{
    return Vec2(x(1), -x(0));
}

Vec6 two_body(double, const Vec6 &x)
{
    const Eigen::Vector3d r = x.head<3>();
    const double rn = r.norm();
    Vec6 d;
    d.head<3>() = x.tail<3>();
    d.tail<3>() = -kMuEarth / (rn * rn * rn) * r;
    return d;
}

void test_rk4_order(void **)
{
    const Vec2 x0(1.0, 0.0);
    const double t1 = 10.0;
    double err_prev = 0.0;
    for (int k = 0; k < 4; ++k) {
        const double h = 0.2 / std::pow(2.0, k);
        const Vec2 x = adcs::sim::rk4_integrate(oscillator, 0.0, x0, t1, h);
        const double err = (x - Vec2(std::cos(t1), -std::sin(t1))).norm();
        if (k > 0) {
            const double ratio = err_prev / err;
            std::printf("rk4 h=%.4f err=%.3e ratio=%.3f\n", h, err, ratio);
            assert_true(ratio > 15.0 && ratio < 17.0);
        }
        err_prev = err;
    }
}

void test_rk4_bad_step(void **)
{
    bool thrown = false;
    try {
        adcs::sim::rk4_integrate(oscillator, 0.0, Vec2(1.0, 0.0), 1.0, 0.0);
    } catch (const std::invalid_argument &) {
        thrown = true;
    }
    assert_true(thrown);
}

// y' = -2 t y^2 has y = 1 / (1 + t^2); a nonlinear problem with a known solution.
void test_dp54_known_solution(void **)
{
    using Vec1 = Eigen::Matrix<double, 1, 1>;
    auto f = [](double t, const Vec1 &y) { return Vec1(-2.0 * t * y(0) * y(0)); };
    for (double tol : {1e-6, 1e-9, 1e-12}) {
        AdaptiveOptions o;
        o.abs_tol = tol;
        o.rel_tol = tol;
        DormandPrince54<Vec1> dp(o);
        const Vec1 y = dp.integrate(f, 0.0, Vec1(1.0), 5.0);
        const double err = std::abs(y(0) - 1.0 / 26.0);
        std::printf("dp54 tol=%.0e err=%.3e steps=%ld rejected=%ld evals=%ld\n", tol, err,
                    dp.stats().accepted, dp.stats().rejected, dp.stats().evaluations);
        assert_true(err < 20.0 * tol);
        // FSAL: 6 evaluations per attempted step, plus the first and the starting-step guess.
        assert_int_equal(dp.stats().evaluations,
                         6 * (dp.stats().accepted + dp.stats().rejected) + 2);
    }
    // Backwards in time recovers the start. Backwards the problem amplifies
    // errors: dy(0)/dy(5) = y(0)^2 / y(5)^2 = 676, so local errors of 1e-13
    // become ~1e-10 at t = 0.
    AdaptiveOptions o;
    o.abs_tol = o.rel_tol = 1e-12;
    DormandPrince54<Vec1> dp(o);
    const Vec1 y = dp.integrate(f, 5.0, Vec1(1.0 / 26.0), 0.0);
    std::printf("dp54 backwards: err=%.3e\n", std::abs(y(0) - 1.0));
    assert_true(std::abs(y(0) - 1.0) < 1e-9);
}

void test_dp54_dense_output(void **)
{
    AdaptiveOptions o;
    o.abs_tol = o.rel_tol = 1e-10;
    DormandPrince54<Vec2> dp(o);
    dp.reset(oscillator, 0.0, Vec2(1.0, 0.0));
    double worst = 0.0;
    int checked = 0;
    while (dp.time() < 20.0) {
        const double t0 = dp.time();
        const double t1 = dp.step_to_limit(oscillator, 20.0);
        for (int j = 1; j < 10; ++j) {
            const double t = t0 + (t1 - t0) * j / 10.0;
            const Vec2 x = dp.interpolate(t);
            worst = std::max(worst, (x - Vec2(std::cos(t), -std::sin(t))).norm());
            ++checked;
        }
    }
    std::printf("dense output: %d points, worst error %.3e\n", checked, worst);
    // Interpolation error is of the order of the local error (tolerance).
    assert_true(worst < 1e-8);
    bool thrown = false;
    try {
        dp.interpolate(25.0);
    } catch (const std::logic_error &) {
        thrown = true;
    }
    assert_true(thrown);
}

void test_dp54_underflow(void **)
{
    // y' = 1/(1 - t) - singular at t = 1: the step size must collapse and throw.
    using Vec1 = Eigen::Matrix<double, 1, 1>;
    auto f = [](double, const Vec1 &y) { return Vec1(y(0) * y(0)); }; // y = 1/(1 - t)
    AdaptiveOptions o;
    o.abs_tol = o.rel_tol = 1e-10;
    o.min_step = 1e-9;
    DormandPrince54<Vec1> dp(o);
    bool thrown = false;
    try {
        dp.integrate(f, 0.0, Vec1(1.0), 2.0);
    } catch (const std::runtime_error &e) {
        thrown = std::string(e.what()).find("underflow") != std::string::npos;
        std::printf("expected: %s\n", e.what());
    }
    assert_true(thrown);
}

void test_dp54_bad_options(void **)
{
    AdaptiveOptions o;
    o.abs_tol = 0.0;
    o.rel_tol = 0.0;
    bool thrown = false;
    try {
        DormandPrince54<Vec2> dp(o);
    } catch (const std::invalid_argument &) {
        thrown = true;
    }
    assert_true(thrown);
    // A step budget that cannot reach the end throws instead of looping.
    AdaptiveOptions few;
    few.abs_tol = few.rel_tol = 1e-12;
    few.max_steps = 5;
    DormandPrince54<Vec2> dp(few);
    thrown = false;
    try {
        dp.integrate(oscillator, 0.0, Vec2(1.0, 0.0), 100.0);
    } catch (const std::runtime_error &e) {
        thrown = std::string(e.what()).find("more than 5 steps") != std::string::npos;
    }
    assert_true(thrown);
}

// Must show: "Two-body: < 1 mm after 10 orbits" (DP54, tight tolerances,
// against the analytic Kepler propagator).
void test_two_body_ten_orbits(void **)
{
    adcs::sim::KeplerElements el;
    el.a_m = 6378137.0 + 420e3;
    el.e = 0.001;
    el.i_rad = 51.6 * M_PI / 180.0;
    el.raan_rad = 0.3;
    el.argp_rad = 1.1;
    el.nu_rad = 0.2;
    Eigen::Vector3d r0, v0;
    adcs::sim::cartesian_from_kepler(el, kMuEarth, r0, v0);
    const double period = 2.0 * M_PI * std::sqrt(el.a_m * el.a_m * el.a_m / kMuEarth);
    const double t1 = 10.0 * period;
    Vec6 x0;
    x0 << r0, v0;
    AdaptiveOptions o;
    o.abs_tol = 1e-9;
    o.rel_tol = 1e-13;
    DormandPrince54<Vec6> dp(o);
    const Vec6 x = dp.integrate(two_body, 0.0, x0, t1);
    Eigen::Vector3d r_ref, v_ref;
    adcs::sim::kepler_propagate(r0, v0, kMuEarth, t1, r_ref, v_ref);
    const double dr = (x.head<3>() - r_ref).norm();
    const double dv = (x.tail<3>() - v_ref).norm();
    std::printf(
        "two-body 10 orbits (%.1f s): |dr| = %.3e m, |dv| = %.3e m/s, %ld steps, %ld rejected\n",
        t1, dr, dv, dp.stats().accepted, dp.stats().rejected);
    assert_true(dr < 1e-3);
}

// DOP853: known solution at three tolerances, and the two-body 10-orbit
// check, against Kepler, with far fewer steps than DP54.
void test_dop853(void **)
{
    using Vec1 = Eigen::Matrix<double, 1, 1>;
    auto f = [](double t, const Vec1 &y) { return Vec1(-2.0 * t * y(0) * y(0)); };
    for (double tol : {1e-6, 1e-9, 1e-12}) {
        AdaptiveOptions o;
        o.abs_tol = tol;
        o.rel_tol = tol;
        adcs::sim::DormandPrince853<Vec1> dp(o);
        const Vec1 y = dp.integrate(f, 0.0, Vec1(1.0), 5.0);
        const double err = std::abs(y(0) - 1.0 / 26.0);
        std::printf("dop853 tol=%.0e err=%.3e steps=%ld rejected=%ld evals=%ld\n", tol, err,
                    dp.stats().accepted, dp.stats().rejected, dp.stats().evaluations);
        assert_true(err < 20.0 * tol);
    }
    adcs::sim::KeplerElements el;
    el.a_m = 6378137.0 + 420e3;
    el.e = 0.001;
    el.i_rad = 51.6 * M_PI / 180.0;
    el.raan_rad = 0.3;
    el.argp_rad = 1.1;
    el.nu_rad = 0.2;
    Eigen::Vector3d r0, v0;
    adcs::sim::cartesian_from_kepler(el, kMuEarth, r0, v0);
    const double t1 = 10.0 * 2.0 * M_PI * std::sqrt(el.a_m * el.a_m * el.a_m / kMuEarth);
    Vec6 x0;
    x0 << r0, v0;
    AdaptiveOptions o;
    o.abs_tol = 1e-9;
    o.rel_tol = 1e-13;
    adcs::sim::DormandPrince853<Vec6> dp(o);
    const Vec6 x = dp.integrate(two_body, 0.0, x0, t1);
    Eigen::Vector3d r_ref, v_ref;
    adcs::sim::kepler_propagate(r0, v0, kMuEarth, t1, r_ref, v_ref);
    const double dr = (x.head<3>() - r_ref).norm();
    std::printf("dop853 two-body 10 orbits: |dr| = %.3e m, %ld steps, %ld evaluations\n", dr,
                dp.stats().accepted, dp.stats().evaluations);
    assert_true(dr < 1e-3);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rk4_order),           cmocka_unit_test(test_rk4_bad_step),
        cmocka_unit_test(test_dp54_known_solution), cmocka_unit_test(test_dp54_dense_output),
        cmocka_unit_test(test_dp54_underflow),      cmocka_unit_test(test_dp54_bad_options),
        cmocka_unit_test(test_two_body_ten_orbits), cmocka_unit_test(test_dop853),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
