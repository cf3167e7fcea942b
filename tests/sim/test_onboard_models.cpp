// The firmware's float32 on-board models (firmware/models) against the
// simulator's full double-precision models, at random instants of the
// on-board validity window (2025-2030) and random LEO positions: IGRF
// (within 5 nT at degree 13), the Sun direction (within 0.05 deg) and the
// GCRF -> ITRF rotation: the requirements of docs/onboard-models.md, "Against
// the simulator's full models".
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "adcs/status.h"
#include "adcs_sim/env/ephemeris.hpp"
#include "adcs_sim/env/frames.hpp"
#include "adcs_sim/env/igrf.hpp"
#include "adcs_sim/env/time.hpp"
#include "models/frames.h"
#include "models/igrf.h"
#include "models/sun.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace adcs::sim;

namespace
{

constexpr int kPoints = 500;
constexpr std::uint64_t kStartUs = 1735689600000000ull; // 2025-01-01T00:00:00Z
constexpr std::uint64_t kEndUs = 1893456000000000ull;   // 2030-01-01T00:00:00Z
constexpr double kRadToArcsec = 180.0 / M_PI * 3600.0;

// The same instant for the simulator: UTC quasi-JD from POSIX microseconds
// (no leap second falls in 2025-2030 as of the IERS bulletins of 2026).
Instant instant_from_posix_us(std::uint64_t t_us)
{
    return instant_from_utc_jd(2440587.5, static_cast<double>(t_us) / 86400e6);
}

std::uint64_t random_time(std::mt19937_64 &rng)
{
    return kStartUs + rng() % (kEndUs - kStartUs);
}

Eigen::Vector3d random_position(std::mt19937_64 &rng)
{
    std::uniform_real_distribution<double> u(-1.0, 1.0), h(300e3, 1000e3);
    Eigen::Vector3d d;
    do {
        d = Eigen::Vector3d(u(rng), u(rng), u(rng));
    } while (d.norm() < 0.1 || d.norm() > 1.0);
    return d.normalized() * (6378137.0 + h(rng));
}

void test_igrf(void **)
{
    const IgrfModel model = IgrfModel::load(IgrfGeneration::igrf14);
    std::mt19937_64 rng(20270301u);
    double worst = 0.0;
    for (int k = 0; k < kPoints; ++k) {
        const std::uint64_t t_us = random_time(rng);
        const Eigen::Vector3d r_E = random_position(rng);
        const Eigen::Vector3d b_sim = igrf_field_itrf_nT(
            model.coefficients(decimal_year_utc(instant_from_posix_us(t_us))), r_E);
        const float r_f[3] = {static_cast<float>(r_E.x()), static_cast<float>(r_E.y()),
                              static_cast<float>(r_E.z())};
        float b_f[3];
        assert_int_equal(adcs_igrf_field_E(t_us, r_f, b_f), ADCS_OK);
        for (int i = 0; i < 3; ++i) {
            worst = std::max(worst, std::fabs(static_cast<double>(b_f[i]) - b_sim[i]));
        }
    }
    std::printf("on-board IGRF (float32, degree %d) vs simulator IGRF-14 (double): max component "
                "error %.4f nT over %d points 2025-2030, 300-1000 km\n",
                ADCS_IGRF_DEGREE, worst, kPoints);
    assert_true(worst <= 5.0);
}

void test_sun(void **)
{
    std::mt19937_64 rng(20270302u);
    double worst = 0.0;
    for (int k = 0; k < kPoints; ++k) {
        const std::uint64_t t_us = random_time(rng);
        adcs_tt_t tt;
        float s_f[3];
        assert_int_equal(adcs_time_tt(t_us, &tt), ADCS_OK);
        assert_int_equal(adcs_sun_N(&tt, s_f), ADCS_OK);
        const Eigen::Vector3d s_sim = sun_position_gcrf_m(instant_from_posix_us(t_us), true);
        const Eigen::Vector3d s_fw(s_f[0], s_f[1], s_f[2]);
        const double ang = std::atan2(s_fw.cross(s_sim).norm(), s_fw.dot(s_sim));
        worst = std::max(worst, ang * 180.0 / M_PI);
    }
    std::printf("on-board Sun vs simulator (ERFA eraEpv00, light time): max direction error "
                "%.5f deg over %d instants 2025-2030\n",
                worst, kPoints);
    assert_true(worst <= 0.05);
}

void test_rotation(void **)
{
    std::mt19937_64 rng(20270303u);
    double worst = 0.0;
    for (int k = 0; k < kPoints; ++k) {
        const std::uint64_t t_us = random_time(rng);
        float d_f[9];
        assert_int_equal(adcs_dcm_EN(t_us, d_f), ADCS_OK);
        Eigen::Matrix3d d_fw;
        for (int i = 0; i < 9; ++i) {
            d_fw(i / 3, i % 3) = static_cast<double>(d_f[i]);
        }
        const Eigen::Matrix3d d_sim =
            earth_orientation(instant_from_posix_us(t_us), EopValues{}).dcm_EN;
        // Small-angle rotation error from the skew part of E = D_fw D_sim^T
        // (acos of the trace is ill-conditioned near 0 and would see the
        // float32 non-orthogonality of D_fw as a rotation).
        const Eigen::Matrix3d e = d_fw * d_sim.transpose();
        const Eigen::Vector3d v(e(2, 1) - e(1, 2), e(0, 2) - e(2, 0), e(1, 0) - e(0, 1));
        worst = std::max(worst, 0.5 * v.norm() * kRadToArcsec);
    }
    std::printf("on-board GCRF->ITRF vs simulator (IAU 2006/2000A, zero EOP): max rotation error "
                "%.3f arcsec over %d instants 2025-2030\n",
                worst, kPoints);
    // float32 rounding of the matrix entries alone is ~0.02 arcsec.
    assert_true(worst <= 1.0);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_igrf),
        cmocka_unit_test(test_sun),
        cmocka_unit_test(test_rotation),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
