// Sensor models (sensors.hpp): hand-computed magnetometer, gyro and
// photodiode cases, the inverse of T on the model's output, noise statistics
// (sample mean and variance within bounds, random-walk variance growth),
// saturation and quantisation, GPS outages, every fault kind, reproducibility
// and stream independence, the packet through the codec, bad configurations.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "adcs/messages.h"
#include "adcs/status.h"
#include "adcs_sim/env/albedo.hpp"
#include "adcs_sim/env/ephemeris.hpp"
#include "adcs_sim/sensors/sensors.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// Everything off except what a test turns on: no noise, no quantisation, no
// albedo, no errors.
SensorSuiteConfig quiet()
{
    SensorSuiteConfig c = SensorSuiteConfig::pycubed_default();
    c.mag.noise_nT = 0.0;
    c.mag.lsb_nT = 0.0;
    c.gyro.arw_rad_s_sqrt_hz = 0.0;
    c.gyro.bias_rw_rad_s_sqrt_s = 0.0;
    c.gyro.quantise = false;
    c.diodes.noise_rel = 0.0;
    c.diodes.albedo = false;
    c.gps.sigma_m = 0.0;
    return c;
}

// A truth at run time t_s: identity attitude unless given, field b_N_nT, the
// Sun at exactly 1 AU from the spacecraft along sun_dir_N.
SensorTruth truth_at(double t_s, const Eigen::Vector3d &b_N_nT,
                     const Eigen::Vector3d &sun_dir_N = Eigen::Vector3d(1, 0, 0),
                     const Quat &q = Quat(1, 0, 0, 0))
{
    SensorTruth s;
    s.t = add_seconds(instant_from_iso_utc("2027-03-15T06:00:00Z"), t_s);
    s.t_utc_us = 1800000000000000ull + static_cast<std::uint64_t>(std::llround(t_s * 1e6));
    s.r_N_m = Eigen::Vector3d(6778137.0, 0.0, 0.0);
    s.r_E_m = s.r_N_m;
    s.q_BN = q;
    s.b_N_T = b_N_nT * 1e-9;
    s.sun_N_m = s.r_N_m + kAstronomicalUnit_m * sun_dir_N.normalized();
    return s;
}

struct Stats {
    double mean = 0.0, var = 0.0;
    long n = 0;
};
Stats stats(const std::vector<double> &x)
{
    Stats s;
    s.n = static_cast<long>(x.size());
    for (double v : x) {
        s.mean += v;
    }
    s.mean /= static_cast<double>(s.n);
    for (double v : x) {
        s.var += (v - s.mean) * (v - s.mean);
    }
    s.var /= static_cast<double>(s.n - 1);
    return s;
}

// Mean within 5 standard errors of mu, variance within 5 standard errors of
// sigma^2 (the sample variance of n normals has relative sd sqrt(2/(n-1))).
void check_normal(const char *what, const std::vector<double> &x, double mu, double sigma)
{
    const Stats s = stats(x);
    const double se_mean = sigma / std::sqrt(static_cast<double>(s.n));
    const double rel_var = s.var / (sigma * sigma) - 1.0;
    const double se_var = std::sqrt(2.0 / static_cast<double>(s.n - 1));
    std::printf("%s: n %ld, mean %.6g (expected %.6g, %.2f standard errors), sd %.6g (expected "
                "%.6g, variance off by %.2f standard errors)\n",
                what, s.n, s.mean, mu, (s.mean - mu) / se_mean, std::sqrt(s.var), sigma,
                rel_var / se_var);
    assert_true(std::fabs(s.mean - mu) < 5.0 * se_mean);
    assert_true(std::fabs(rel_var) < 5.0 * se_var);
}

// ---------------------------------------------------------------- magnetometer

void test_mag_hand_computed(void **)
{
    SensorSuiteConfig c = quiet();
    c.mag.a = 1.1;
    c.mag.b = 0.9;
    c.mag.c = 1.05;
    c.mag.rho_rad = 0.1;
    c.mag.phi_rad = -0.05;
    c.mag.lambda_rad = 0.2;
    c.mag.bias_nT = Eigen::Vector3d(100.0, -200.0, 300.0);
    c.mag.coil_bias_nT_per_A << 10.0, 0.0, 0.0, 0.0, 20.0, 5.0, 0.0, 0.0, 30.0;
    SensorSuite s(c, 1);
    SensorTruth t = truth_at(0.0, Eigen::Vector3d(20000.0, -10000.0, 30000.0));
    t.coil_current_A = Eigen::Vector3d(0.1, 0.2, -0.1);
    const adcs_sensor_packet_t p = s.sample(t, 0.1);
    // By hand: Bx' = a Bx; By' = b (sin rho Bx + cos rho By);
    // Bz' = c (sin lam Bx + sin phi cos lam By + cos phi cos lam Bz); + bias + K i.
    const double bx = 20000.0, by = -10000.0, bz = 30000.0;
    const double ex = 1.1 * bx + 100.0 + 10.0 * 0.1;
    const double ey =
        0.9 * (std::sin(0.1) * bx + std::cos(0.1) * by) - 200.0 + 20.0 * 0.2 + 5.0 * -0.1;
    const double ez = 1.05 * (std::sin(0.2) * bx + std::sin(-0.05) * std::cos(0.2) * by +
                              std::cos(-0.05) * std::cos(0.2) * bz) +
                      300.0 + 30.0 * -0.1;
    std::printf("mag hand case: model %.6f %.6f %.6f, by hand %.6f %.6f %.6f nT\n",
                s.last().mag_nT[0], s.last().mag_nT[1], s.last().mag_nT[2], ex, ey, ez);
    // Numbers: 22101 exactly; the others evaluated once with Python's math module.
    assert_true(std::fabs(ex - 22101.0) < 1e-9);
    assert_true(std::fabs(ey - (-7354.535987859326)) < 1e-6);
    assert_true(std::fabs(ez - 35816.89165673146) < 1e-6);
    assert_true(std::fabs(s.last().mag_nT[0] - ex) < 1e-9);
    assert_true(std::fabs(s.last().mag_nT[1] - ey) < 1e-9);
    assert_true(std::fabs(s.last().mag_nT[2] - ez) < 1e-9);
    assert_true(std::fabs(static_cast<double>(p.mag_B_nT[2]) - ez) < 0.01);
    assert_true((p.valid & ADCS_SENSOR_VALID_MAG) != 0u);
    assert_true(p.coil_on);
}

void test_mag_inverse_of_T(void **)
{
    std::mt19937_64 g(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double worst = 0.0;
    for (int k = 0; k < 200; ++k) {
        SensorSuiteConfig c = quiet();
        c.mag.a = 1.0 + 0.1 * u(g);
        c.mag.b = 1.0 + 0.1 * u(g);
        c.mag.c = 1.0 + 0.1 * u(g);
        c.mag.rho_rad = 0.2 * u(g);
        c.mag.phi_rad = 0.2 * u(g);
        c.mag.lambda_rad = 0.2 * u(g);
        c.mag.bias_nT = 5000.0 * Eigen::Vector3d(u(g), u(g), u(g));
        SensorSuite s(c, static_cast<std::uint64_t>(k));
        const Eigen::Vector3d b_N = 50000.0 * Eigen::Vector3d(u(g), u(g), u(g));
        const Quat q = quat_from_axis_angle(Eigen::Vector3d(u(g), u(g), u(g)), 3.0 * u(g));
        s.sample(truth_at(0.0, b_N, Eigen::Vector3d(1, 0, 0), q), 0.1);
        const Eigen::Vector3d b_B = s.last().b_B_nT;
        const Eigen::Vector3d back =
            c.mag.distortion().inverse() * (s.last().mag_nT - c.mag.bias_nT);
        worst = std::max(worst, (back - b_B).norm() / b_B.norm());
    }
    std::printf("mag: T^-1 (m - beta) against the true field, 200 random T: worst relative error "
                "%.3g\n",
                worst);
    assert_true(worst < 1e-13);
}

void test_mag_noise_statistics(void **)
{
    SensorSuiteConfig c = quiet();
    c.mag.noise_nT = 500.0;
    c.mag.bias_nT = Eigen::Vector3d(1000.0, 0.0, -2000.0);
    SensorSuite s(c, 11);
    std::vector<double> x, z;
    for (int k = 0; k < 20000; ++k) {
        s.sample(truth_at(0.1 * k, Eigen::Vector3d(20000.0, 0.0, 0.0)), 0.1);
        x.push_back(s.last().mag_nT[0]);
        z.push_back(s.last().mag_nT[2]);
    }
    check_normal("mag noise x", x, 21000.0, 500.0);
    check_normal("mag noise z", z, -2000.0, 500.0);
}

void test_mag_quantisation_and_saturation(void **)
{
    SensorSuiteConfig c = quiet();
    c.mag.lsb_nT = 300.0;
    SensorSuite s(c, 1);
    adcs_sensor_packet_t p = s.sample(truth_at(0.0, Eigen::Vector3d(20100.0, -449.0, 151.0)), 0.1);
    assert_true(s.last().mag_nT[0] == 20100.0);
    assert_true(s.last().mag_nT[1] == -300.0);
    assert_true(s.last().mag_nT[2] == 300.0);
    assert_true((p.fault & ADCS_SENSOR_FAULT_MAG_SATURATED) == 0u);
    // BMX160 range: +-1300 uT on x and y, +-2500 uT on z.
    p = s.sample(truth_at(0.1, Eigen::Vector3d(2e6, -1.5e6, 2.6e6)), 0.1);
    std::printf("mag saturated: %.1f %.1f %.1f nT\n", s.last().mag_nT[0], s.last().mag_nT[1],
                s.last().mag_nT[2]);
    assert_true(s.last().mag_nT[0] == 1299900.0);
    assert_true(s.last().mag_nT[1] == -1299900.0);
    assert_true(s.last().mag_nT[2] == 2499900.0);
    assert_true((p.fault & ADCS_SENSOR_FAULT_MAG_SATURATED) != 0u);
    p = s.sample(truth_at(0.2, Eigen::Vector3d(1.2e6, 0.0, 2.4e6)), 0.1);
    assert_true((p.fault & ADCS_SENSOR_FAULT_MAG_SATURATED) == 0u);
}

// ---------------------------------------------------------------- gyro

void test_gyro_hand_computed(void **)
{
    SensorSuiteConfig c = quiet();
    c.gyro.scale_error = Eigen::Vector3d(0.01, -0.02, 0.005);
    c.gyro.misalignment << 0.0, 0.001, -0.002, 0.003, 0.0, 0.004, -0.001, 0.002, 0.0;
    c.gyro.bias0_rad_s = Eigen::Vector3d(0.001, -0.002, 0.003);
    SensorSuite s(c, 1);
    SensorTruth t = truth_at(0.0, Eigen::Vector3d(20000, 0, 0));
    t.omega_BN_B_rad_s = Eigen::Vector3d(0.1, -0.2, 0.3);
    s.sample(t, 0.1);
    const double ex = 1.01 * 0.1 + 0.001 * -0.2 - 0.002 * 0.3 + 0.001;
    const double ey = 0.003 * 0.1 + 0.98 * -0.2 + 0.004 * 0.3 - 0.002;
    const double ez = -0.001 * 0.1 + 0.002 * -0.2 + 1.005 * 0.3 + 0.003;
    assert_true(std::fabs(s.last().gyro_rad_s[0] - ex) < 1e-15);
    assert_true(std::fabs(s.last().gyro_rad_s[1] - ey) < 1e-15);
    assert_true(std::fabs(s.last().gyro_rad_s[2] - ez) < 1e-15);
    // Quantisation at the range's LSB: 250 deg/s -> 1/131.2 deg/s.
    c.gyro.quantise = true;
    SensorSuite q(c, 1);
    adcs_sensor_packet_t p = q.sample(t, 0.1);
    const double lsb = kDeg / 131.2;
    for (int i = 0; i < 3; ++i) {
        const double code = q.last().gyro_rad_s[i] / lsb;
        assert_true(std::fabs(code - std::round(code)) < 1e-9);
        assert_true(std::fabs(q.last().gyro_rad_s[i] - s.last().gyro_rad_s[i]) <=
                    0.5 * lsb + 1e-15);
    }
    assert_true((p.fault & ADCS_SENSOR_FAULT_GYRO_SATURATED) == 0u);
    // 300 deg/s exceeds +-250 deg/s: the 16-bit code saturates at 32767.
    t.omega_BN_B_rad_s = Eigen::Vector3d(300.0 * kDeg, 0.0, -300.0 * kDeg);
    c.gyro.scale_error.setZero();
    c.gyro.misalignment.setZero();
    c.gyro.bias0_rad_s.setZero();
    SensorSuite sat(c, 1);
    p = sat.sample(t, 0.1);
    assert_true(std::fabs(sat.last().gyro_rad_s[0] - 32767.0 * lsb) < 1e-15);
    assert_true(std::fabs(sat.last().gyro_rad_s[2] + 32768.0 * lsb) < 1e-15);
    assert_true((p.fault & ADCS_SENSOR_FAULT_GYRO_SATURATED) != 0u);
    // Every BMX160 range: full scale 32768 LSB = range * (sensitivity * range / 32768).
    for (GyroRange r : {GyroRange::dps2000, GyroRange::dps1000, GyroRange::dps500,
                        GyroRange::dps250, GyroRange::dps125}) {
        const double fs = 32768.0 / gyro_lsb_per_dps(r);
        assert_true(std::fabs(fs / gyro_range_dps(r) - 1.0) < 0.002);
    }
}

void test_gyro_white_noise_statistics(void **)
{
    SensorSuiteConfig c = quiet();
    c.gyro.arw_rad_s_sqrt_hz = 0.007 * kDeg;
    SensorSuite s(c, 3);
    const double dt = 0.1;
    std::vector<double> x;
    for (int k = 0; k < 20000; ++k) {
        s.sample(truth_at(dt * k, Eigen::Vector3d(20000, 0, 0)), dt);
        x.push_back(s.last().gyro_rad_s[1]);
    }
    // Rate noise averaged over dt: sigma = ARW / sqrt(dt).
    check_normal("gyro white noise (ARW 0.007 deg/s/rtHz, dt 0.1 s)", x, 0.0,
                 0.007 * kDeg / std::sqrt(dt));
}

void test_gyro_bias_random_walk_growth(void **)
{
    SensorSuiteConfig c = quiet();
    const double sigma = 3e-6;
    c.gyro.bias_rw_rad_s_sqrt_s = sigma;
    const double dt = 0.5;
    const int runs = 400, steps = 801;
    std::vector<std::vector<double>> at(3);
    const int marks[3] = {100, 400, 800};
    for (int r = 0; r < runs; ++r) {
        SensorSuite s(c, 1000 + static_cast<std::uint64_t>(r));
        for (int k = 0; k < steps; ++k) {
            s.sample(truth_at(dt * k, Eigen::Vector3d(20000, 0, 0)), dt);
            for (int m = 0; m < 3; ++m) {
                if (k == marks[m]) {
                    at[static_cast<std::size_t>(m)].push_back(s.last().gyro_bias_B_rad_s[0]);
                }
            }
        }
    }
    // Var(beta(t)) = sigma^2 t for the walk started at zero (t = k dt).
    for (int m = 0; m < 3; ++m) {
        char what[96];
        std::snprintf(what, sizeof what, "gyro bias walk at t = %.0f s over %d runs", marks[m] * dt,
                      runs);
        check_normal(what, at[static_cast<std::size_t>(m)], 0.0, sigma * std::sqrt(marks[m] * dt));
    }
    // Growth: variance at 400 s over variance at 50 s is 8 (within sampling error).
    const double ratio = stats(at[2]).var / stats(at[0]).var;
    std::printf("gyro bias walk: Var(400 s) / Var(50 s) = %.3f (expected 8)\n", ratio);
    assert_true(ratio > 8.0 * 0.6 && ratio < 8.0 / 0.6);
}

void test_gyro_truth_bias(void **)
{
    SensorSuiteConfig c = quiet();
    c.gyro.use_truth_bias = true;
    c.gyro.bias_rw_rad_s_sqrt_s = 1e-3; // ignored: the truth's bias is used
    SensorSuite s(c, 3);
    SensorTruth t = truth_at(0.0, Eigen::Vector3d(20000, 0, 0));
    t.gyro_bias_B_rad_s = Eigen::Vector3d(0.01, 0.02, 0.03);
    s.sample(t, 0.1);
    t = truth_at(0.1, Eigen::Vector3d(20000, 0, 0));
    t.gyro_bias_B_rad_s = Eigen::Vector3d(0.01, 0.02, 0.03);
    s.sample(t, 0.1);
    assert_true((s.last().gyro_rad_s - Eigen::Vector3d(0.01, 0.02, 0.03)).norm() < 1e-15);
}

// ---------------------------------------------------------------- photodiodes

void test_diodes_hand_computed(void **)
{
    SensorSuiteConfig c = quiet();
    std::vector<DiodeConfig> d = PhotodiodeConfig::pycubed_faces();
    d.push_back({30.0 * kDeg, 20.0 * kDeg, 2.0}); // a seventh diode, scale 2 uA
    c.diodes.diodes = d;
    c.diodes.full_scale_uA = 5.0;
    SensorSuite s(c, 1);
    SensorTruth t = truth_at(0.0, Eigen::Vector3d(20000, 0, 0), Eigen::Vector3d(0.6, 0.8, 0.0));
    t.shadow_fraction = 0.5;
    const adcs_sensor_packet_t p = s.sample(t, 0.1);
    // By hand, Sun at 1 AU along (0.6, 0.8, 0), half the disc visible:
    // +X 0.3, -X 0, +Y 0.4, -Y 0, +Z 0, -Z 0; diode 7: 2 * 0.5 * n . s with
    // n = (cos 20 cos 30, cos 20 sin 30, sin 20).
    const double n7 = std::cos(20 * kDeg) * std::cos(30 * kDeg) * 0.6 +
                      std::cos(20 * kDeg) * std::sin(30 * kDeg) * 0.8;
    const double expect[7] = {0.3, 0.0, 0.4, 0.0, 0.0, 0.0, 2.0 * 0.5 * n7};
    std::printf("diodes hand case: model");
    for (int j = 0; j < 7; ++j) {
        std::printf(" %.9f", s.last().diode_uA[static_cast<std::size_t>(j)]);
    }
    std::printf(" (diode 7 by hand %.9f = 0.8642...)\n", expect[6]);
    assert_true(std::fabs(expect[6] - 0.86415566) < 1e-7);
    for (int j = 0; j < 7; ++j) {
        assert_true(std::fabs(s.last().diode_uA[static_cast<std::size_t>(j)] - expect[j]) < 1e-12);
        assert_true(std::fabs(static_cast<double>(p.diode_current_uA[j]) - expect[j]) < 1e-6);
    }
    assert_int_equal(p.n_diodes, 7);
    assert_int_equal(p.diode_valid_mask, 0x7F);
    // A rotated body: q turns B by 90 deg about z (a vector fixed in N appears
    // turned by +90 deg in B, attitude.hpp), so the Sun (0.6, 0.8, 0)_N is
    // (-0.8, 0.6, 0)_B: -X 0.8, +Y 0.6.
    t.q_BN = quat_from_axis_angle(Eigen::Vector3d::UnitZ(), 0.5 * kPi);
    t.shadow_fraction = 1.0;
    s.sample(truth_at(0.1, Eigen::Vector3d(20000, 0, 0), Eigen::Vector3d(0.6, 0.8, 0.0), t.q_BN),
             0.1);
    assert_true(std::fabs(s.last().diode_uA[1] - 0.8) < 1e-12);
    assert_true(std::fabs(s.last().diode_uA[2] - 0.6) < 1e-12);
    assert_true(s.last().diode_uA[0] == 0.0);
    // Distance: at 2 AU the current is a quarter.
    SensorTruth far = truth_at(0.2, Eigen::Vector3d(20000, 0, 0));
    far.sun_N_m = far.r_N_m + 2.0 * kAstronomicalUnit_m * Eigen::Vector3d::UnitX();
    s.sample(far, 0.1);
    assert_true(std::fabs(s.last().diode_uA[0] - 0.25) < 1e-12);
}

void test_diode_normal_convention(void **)
{
    const std::vector<DiodeConfig> f = PhotodiodeConfig::pycubed_faces();
    const Eigen::Vector3d expect[6] = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                       Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY(),
                                       Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
    for (int j = 0; j < 6; ++j) {
        assert_true((f[static_cast<std::size_t>(j)].normal_B() - expect[j]).norm() < 1e-15);
    }
    // Perturbed normals stay unit, elevations within +-90 deg, azimuths within +-180 deg.
    const std::vector<DiodeConfig> p = perturb_diodes(f, 0.05, 3.0 * kDeg, 99);
    for (const DiodeConfig &d : p) {
        assert_true(std::fabs(d.elevation_rad) <= 0.5 * kPi);
        assert_true(std::fabs(d.azimuth_rad) <= kPi);
        assert_true(d.scale_uA > 0.7 && d.scale_uA < 1.3);
    }
    double worst = 0.0;
    for (int j = 0; j < 6; ++j) {
        const double ang = std::acos(
            std::clamp(p[static_cast<std::size_t>(j)].normal_B().dot(expect[j]), -1.0, 1.0));
        worst = std::max(worst, ang);
    }
    assert_true(worst < 15.0 * kDeg);
    assert_true(worst > 0.0);
    // Same seed, same perturbation.
    const std::vector<DiodeConfig> p2 = perturb_diodes(f, 0.05, 3.0 * kDeg, 99);
    for (std::size_t j = 0; j < 6; ++j) {
        assert_true(p[j].azimuth_rad == p2[j].azimuth_rad && p[j].scale_uA == p2[j].scale_uA);
    }
}

void test_diode_albedo_against_sphere(void **)
{
    // Uniform 0.3 Lambertian Earth, Sun straight behind the spacecraft: the
    // -X diode faces nadir, receives no direct sunlight, and reads
    // C E_nadir / E_AM0 (AU/d)^2 with E_nadir the closed form of albedo.hpp.
    SensorSuiteConfig c = quiet();
    c.diodes.albedo = true;
    c.diodes.albedo_update_period_s = 0.0;
    c.diodes.full_scale_uA = 5.0;
    auto grid = std::make_shared<const ReflectivityGrid>(ReflectivityGrid::uniform(0.3));
    SensorSuite s(c, 1, grid);
    SensorTruth t = truth_at(0.0, Eigen::Vector3d(20000, 0, 0));
    t.sun_N_m = Eigen::Vector3d(kAstronomicalUnit_m, 0.0, 0.0); // geocentric, along +x
    s.sample(t, 0.1);
    const double r = t.r_N_m.norm();
    const double e_nadir =
        albedo_uniform_subsolar_nadir_W_m2(0.3, r, kAlbedoEarthRadius_m, kSolarIrradianceAm0_W_m2);
    const double d = kAstronomicalUnit_m - r;
    const double expect = e_nadir / kSolarIrradianceAm0_W_m2 * std::pow(kAstronomicalUnit_m / d, 2);
    std::printf("nadir diode albedo: %.9f uA (closed form %.9f uA, %.3g relative), %d cells, "
                "%.3f W/m^2 on the diode\n",
                s.last().diode_uA[1], expect, s.last().diode_uA[1] / expect - 1.0,
                s.last().albedo_cells, s.last().diode_albedo_W_m2[1]);
    assert_true(std::fabs(s.last().diode_uA[1] / expect - 1.0) < 5e-5);
    // +X faces the Sun and away from the Earth: direct light only (1 AU / d)^2.
    assert_true(std::fabs(s.last().diode_uA[0] - std::pow(kAstronomicalUnit_m / d, 2)) < 1e-12);
    // Side faces see half of the cap each, by symmetry, the same.
    assert_true(std::fabs(s.last().diode_uA[2] - s.last().diode_uA[3]) <
                1e-3 * s.last().diode_uA[2]);
    assert_true(s.last().diode_uA[2] > 0.0);
    // With a 1 s update period and 0.1 s samples the cells are recomputed ten times in 10 s.
    c.diodes.albedo_update_period_s = 1.0;
    SensorSuite slow(c, 1, grid);
    for (int k = 0; k < 100; ++k) {
        slow.sample(truth_at(0.1 * k, Eigen::Vector3d(20000, 0, 0)), 0.1);
    }
    std::printf("albedo updates in 100 samples at 0.1 s with a 1 s period: %ld\n",
                slow.albedo_updates());
    assert_true(slow.albedo_updates() >= 10 && slow.albedo_updates() <= 11);
}

void test_diode_noise_statistics(void **)
{
    SensorSuiteConfig c = quiet();
    c.diodes.noise_rel = 0.01;
    SensorSuite s(c, 17);
    std::vector<double> lit;
    int dark_nonzero = 0;
    for (int k = 0; k < 20000; ++k) {
        s.sample(truth_at(0.1 * k, Eigen::Vector3d(20000, 0, 0), Eigen::Vector3d(0.6, 0.8, 0)),
                 0.1);
        lit.push_back(s.last().diode_uA[0]);
        dark_nonzero += s.last().diode_uA[1] != 0.0 ? 1 : 0;
    }
    check_normal("photodiode noise (lit, 1 %)", lit, 0.6, 0.01);
    assert_int_equal(dark_nonzero, 0); // dark diodes read zero (dark_noise off)
}

// ---------------------------------------------------------------- GPS

void test_gps_noise_and_outages(void **)
{
    SensorSuiteConfig c = quiet();
    c.gps.sigma_m = 10.0;
    SensorSuite s(c, 23);
    std::vector<double> x;
    for (int k = 0; k < 20000; ++k) {
        s.sample(truth_at(1.0 * k, Eigen::Vector3d(20000, 0, 0)), 1.0);
        x.push_back(s.last().gps_r_E_m[0] - 6778137.0);
    }
    check_normal("GPS noise x", x, 0.0, 10.0);

    c.gps.dropout_rate_per_s = 0.01;
    c.gps.dropout_mean_s = 30.0;
    SensorSuite o(c, 29);
    long out = 0, n = 200000, stale_ok = 0;
    Eigen::Vector3d held = Eigen::Vector3d::Zero();
    bool in_outage = false;
    for (long k = 0; k < n; ++k) {
        const adcs_sensor_packet_t p =
            o.sample(truth_at(1.0 * static_cast<double>(k), Eigen::Vector3d(20000, 0, 0)), 1.0);
        const bool outage = o.last().gps_outage;
        if (outage) {
            ++out;
            assert_true((p.valid & ADCS_SENSOR_VALID_GPS) == 0u);
            assert_true((p.fault & ADCS_SENSOR_FAULT_GPS_STALE) != 0u);
            if (in_outage) {
                stale_ok += (o.last().gps_r_E_m == held) ? 1 : 0;
            } else {
                held = o.last().gps_r_E_m;
                ++stale_ok;
            }
        } else {
            assert_true((p.valid & ADCS_SENSOR_VALID_GPS) != 0u);
        }
        in_outage = outage;
    }
    // Alternating renewal process: fraction in outage = rate mean / (1 + rate mean) = 0.2308
    // (discretised at 1 s: outage lengths are whole samples).
    const double frac = static_cast<double>(out) / static_cast<double>(n);
    std::printf("GPS outages: %.4f of the time (renewal theory 0.2308)\n", frac);
    assert_true(std::fabs(frac - 0.2308) < 0.03);
    assert_int_equal(stale_ok, out); // the last fix is held through each outage
}

// ---------------------------------------------------------------- faults

void test_faults(void **)
{
    SensorSuiteConfig c = quiet();
    FaultEvent drop{FaultKind::dropout, 1.0, 0.5, Eigen::Vector3d::Zero(), 0xFF};
    FaultEvent stuck{FaultKind::stuck, 2.0, 0.5, Eigen::Vector3d::Zero(), 0xFF};
    FaultEvent spike{FaultKind::spike, 3.0, 0.15, Eigen::Vector3d(1000, 0, 0), 0xFF};
    FaultEvent nan{FaultKind::nan, 4.0, 0.05, Eigen::Vector3d::Zero(), 0xFF};
    FaultEvent jump{FaultKind::bias_jump, 5.0, 0.0, Eigen::Vector3d(0, 0, 777), 0xFF};
    c.mag.faults.events = {drop, stuck, spike, nan, jump};
    FaultEvent dstuck{FaultKind::stuck, 2.0, 0.5, Eigen::Vector3d::Zero(), 0x01};
    FaultEvent ddrop{FaultKind::dropout, 1.0, 0.5, Eigen::Vector3d::Zero(), 0x04};
    FaultEvent dnan{FaultKind::nan, 4.0, 0.05, Eigen::Vector3d::Zero(), 0x02};
    FaultEvent djump{FaultKind::bias_jump, 5.0, 0.0, Eigen::Vector3d(0.1, 0, 0), 0x01};
    c.diodes.faults.events = {dstuck, ddrop, dnan, djump};
    c.diodes.dark_noise = false;
    SensorSuite s(c, 1);
    auto field = [](double t) { return Eigen::Vector3d(20000.0 + 100.0 * t, 0.0, 0.0); };
    auto sun = [](double t) { return Eigen::Vector3d(std::cos(0.1 * t), 0.3, 0.0); };
    double stuck_x = 0.0, stuck_d = 0.0;
    for (int k = 0; k < 60; ++k) {
        const double t = 0.1 * k;
        const adcs_sensor_packet_t p = s.sample(truth_at(t, field(t), sun(t)), 0.1);
        const SensorRecord &r = s.last();
        const double clean = field(t)[0];
        const bool mag_valid = (p.valid & ADCS_SENSOR_VALID_MAG) != 0u;
        if (t >= 1.0 - 1e-9 && t < 1.5 - 1e-9) {
            assert_false(mag_valid);
            assert_true((p.diode_valid_mask & 0x04) == 0u);
            assert_true(p.diode_current_uA[2] == 0.0f);
        } else {
            assert_true(mag_valid);
        }
        if (k == 19) {
            stuck_x = r.mag_nT[0];
            stuck_d = r.diode_uA[0];
        }
        if (t >= 2.0 - 1e-9 && t < 2.5 - 1e-9) {
            assert_true(r.mag_nT[0] == stuck_x);
            assert_true(r.diode_uA[0] == stuck_d);
        }
        if (t >= 3.0 - 1e-9 && t < 3.15 - 1e-9) {
            assert_true(std::fabs(r.mag_nT[0] - clean - 1000.0) < 1e-6);
        }
        if (t >= 4.0 - 1e-9 && t < 4.05 - 1e-9) {
            assert_true(std::isnan(r.mag_nT[0]) && std::isnan(p.mag_B_nT[1]));
            assert_true(mag_valid); // NaN passes with the valid bit: the firmware must catch it
            assert_true(std::isnan(p.diode_current_uA[1]));
            // The codec passes NaN through.
            std::uint8_t buf[ADCS_SENSOR_PACKET_MAX_SIZE];
            std::size_t len = 0;
            adcs_sensor_packet_t back{};
            assert_int_equal(adcs_sensor_packet_encode(&p, buf, sizeof buf, &len), ADCS_OK);
            assert_int_equal(adcs_sensor_packet_decode(buf, len, &back), ADCS_OK);
            assert_true(std::isnan(back.mag_B_nT[0]));
        }
        if (t >= 5.0 - 1e-9) {
            assert_true(std::fabs(r.mag_nT[2] - 777.0) < 1e-9);
            assert_true(std::fabs(r.mag_bias_nT[2] - 777.0) < 1e-9);
            const double d0 = std::max(0.0, sun(t).normalized()[0]) + 0.1;
            assert_true(std::fabs(r.diode_uA[0] - d0) < 1e-12);
        } else if (!(t >= 4.0 - 1e-9 && t < 4.05 - 1e-9) && !(t >= 3.0 - 1e-9 && t < 3.15 - 1e-9) &&
                   !(t >= 2.0 - 1e-9 && t < 2.5 - 1e-9) && mag_valid) {
            assert_true(std::fabs(r.mag_nT[0] - clean) < 1e-9);
            assert_true(std::fabs(r.mag_nT[2]) < 1e-9);
        }
    }
    // Random spikes: with probability 0.1 per sample, sigma 5000 nT.
    SensorSuiteConfig rc = quiet();
    rc.mag.faults.spike_probability = 0.1;
    rc.mag.faults.spike_sigma = 5000.0;
    SensorSuite rs(rc, 8);
    int spikes = 0;
    for (int k = 0; k < 10000; ++k) {
        rs.sample(truth_at(0.1 * k, Eigen::Vector3d(20000, 0, 0)), 0.1);
        spikes += std::fabs(rs.last().mag_nT[1]) > 0.0 ? 1 : 0;
    }
    std::printf("random magnetometer spikes: %d of 10000 samples (expected 1000 +- 30)\n", spikes);
    assert_true(std::abs(spikes - 1000) < 150);
}

// ---------------------------------------------------------------- reproducibility

std::vector<std::uint8_t> run_bytes(const SensorSuiteConfig &c, std::uint64_t seed)
{
    SensorSuite s(c, seed,
                  std::make_shared<const ReflectivityGrid>(ReflectivityGrid::uniform(0.3)));
    std::vector<std::uint8_t> all;
    for (int k = 0; k < 300; ++k) {
        const double t = 0.1 * k;
        const Quat q = quat_from_axis_angle(Eigen::Vector3d(1, 2, 3), 0.05 * t);
        const adcs_sensor_packet_t p = s.sample(
            truth_at(t, Eigen::Vector3d(20000, -5000, 30000), Eigen::Vector3d(1, 0.2, 0.1), q),
            0.1);
        std::uint8_t buf[ADCS_SENSOR_PACKET_MAX_SIZE];
        std::size_t len = 0;
        assert_int_equal(adcs_sensor_packet_encode(&p, buf, sizeof buf, &len), ADCS_OK);
        all.insert(all.end(), buf, buf + len);
    }
    return all;
}

void test_reproducible_bit_for_bit(void **)
{
    SensorSuiteConfig c = SensorSuiteConfig::pycubed_uncalibrated();
    c.gps.dropout_rate_per_s = 0.05;
    c.mag.faults.spike_probability = 0.05;
    c.mag.faults.spike_sigma = 1000.0;
    const auto a = run_bytes(c, 77);
    const auto b = run_bytes(c, 77);
    const auto d = run_bytes(c, 78);
    assert_true(a == b);
    assert_true(a != d);
    // One stream per sensor: more GPS noise leaves the magnetometer's sequence alone.
    SensorSuiteConfig c2 = quiet();
    c2.mag.noise_nT = 500.0;
    SensorSuiteConfig c3 = c2;
    c3.gps.sigma_m = 50.0;
    c3.diodes.noise_rel = 0.05;
    SensorSuite s2(c2, 5), s3(c3, 5);
    for (int k = 0; k < 100; ++k) {
        s2.sample(truth_at(0.1 * k, Eigen::Vector3d(20000, 0, 0)), 0.1);
        s3.sample(truth_at(0.1 * k, Eigen::Vector3d(20000, 0, 0)), 0.1);
        assert_true(s2.last().mag_nT == s3.last().mag_nT);
    }
}

void test_bad_configuration(void **)
{
    using envtest::contains;
    using envtest::expect_throw;
    auto make = [](SensorSuiteConfig c) { (void)SensorSuite(c, 1); };
    SensorSuiteConfig c = quiet();
    c.mag.a = 0.0;
    assert_true(contains(expect_throw<std::invalid_argument>([&] { make(c); }), "mag.a"));
    c = quiet();
    c.mag.phi_rad = 1.0;
    assert_true(contains(expect_throw<std::invalid_argument>([&] { make(c); }), "45 deg"));
    c = quiet();
    c.diodes.diodes.resize(9);
    assert_true(contains(expect_throw<std::invalid_argument>([&] { make(c); }), "1 to 8"));
    c = quiet();
    c.diodes.diodes.clear();
    assert_true(contains(expect_throw<std::invalid_argument>([&] { make(c); }), "1 to 8"));
    c = quiet();
    c.gyro.misalignment(1, 1) = 0.01;
    assert_true(contains(expect_throw<std::invalid_argument>([&] { make(c); }), "zero diagonal"));
    c = quiet();
    c.mag.noise_nT = -1.0;
    assert_true(contains(expect_throw<std::invalid_argument>([&] { make(c); }), "noise_nT"));
    c = quiet();
    c.gps.dropout_mean_s = 0.0;
    assert_true(contains(expect_throw<std::invalid_argument>([&] { make(c); }), "dropout_mean_s"));
    c = quiet();
    c.mag.faults.spike_probability = 2.0;
    assert_true(
        contains(expect_throw<std::invalid_argument>([&] { make(c); }), "spike_probability"));
    SensorSuite s(quiet(), 1);
    assert_true(contains(expect_throw<std::invalid_argument>(
                             [&] { s.sample(truth_at(0.0, Eigen::Vector3d(1, 0, 0)), 0.0); }),
                         "dt_s"));
    SensorTruth bad = truth_at(0.0, Eigen::Vector3d(1, 0, 0));
    bad.b_N_T[1] = std::nan("");
    assert_true(
        contains(expect_throw<std::invalid_argument>([&] { s.sample(bad, 0.1); }), "non-finite"));
}

void test_default_packet_through_codec(void **)
{
    // The default suite (TOMS albedo or its fallback) over a minute at 10 Hz.
    SensorSuite s(SensorSuiteConfig::pycubed_default(), 1);
    std::printf("default suite albedo: %s\n", s.albedo_source().c_str());
    for (int k = 0; k < 600; ++k) {
        const double t = 0.1 * k;
        const Quat q = quat_from_axis_angle(Eigen::Vector3d(1, -1, 2), 0.1 * t);
        SensorTruth tr =
            truth_at(t, Eigen::Vector3d(20000, -5000, 30000), Eigen::Vector3d(0.3, -0.9, 0.2), q);
        const adcs_sensor_packet_t p = s.sample(tr, 0.1);
        assert_int_equal(adcs_sensor_packet_validate(&p), ADCS_OK);
        assert_int_equal(p.valid, ADCS_SENSOR_VALID_ALL);
        assert_int_equal(p.n_diodes, 6);
    }
    assert_true(s.last().albedo_cells > 0);
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mag_hand_computed),
        cmocka_unit_test(test_mag_inverse_of_T),
        cmocka_unit_test(test_mag_noise_statistics),
        cmocka_unit_test(test_mag_quantisation_and_saturation),
        cmocka_unit_test(test_gyro_hand_computed),
        cmocka_unit_test(test_gyro_white_noise_statistics),
        cmocka_unit_test(test_gyro_bias_random_walk_growth),
        cmocka_unit_test(test_gyro_truth_bias),
        cmocka_unit_test(test_diodes_hand_computed),
        cmocka_unit_test(test_diode_normal_convention),
        cmocka_unit_test(test_diode_albedo_against_sphere),
        cmocka_unit_test(test_diode_noise_statistics),
        cmocka_unit_test(test_gps_noise_and_outages),
        cmocka_unit_test(test_faults),
        cmocka_unit_test(test_reproducible_bit_for_bit),
        cmocka_unit_test(test_bad_configuration),
        cmocka_unit_test(test_default_packet_through_codec),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
