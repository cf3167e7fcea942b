// Magnetorquers (magnetorquer.hpp): the DRV8830 voltage table, commands to
// currents, steps and per-coil on-times by hand (small dipoles realised by
// pulse width: the mean over the window is the command), supply saturation,
// DUTY and duty cycling, torque, the
// coil field (circular loop on its axis and at the centre of a square loop
// in closed form, both against a direct Biot-Savart sum off the axis, the
// far field against the dipole), and bad configurations.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "adcs_sim/sensors/magnetorquer.hpp"
#include "adcs_sim/sensors/sensors.hpp"
#include "env_test_support.hpp"

using namespace adcs::sim;

namespace
{

constexpr double kPi = 3.14159265358979323846;

// A DIPOLE actuator command of dipole_B_Am2 [A m^2], on for on_time_us [us].
adcs_actuator_command_t dipole_command(float x, float y, float z, std::uint32_t on_time_us)
{
    adcs_actuator_command_t cmd{};
    cmd.mode = ADCS_COIL_MODE_DIPOLE;
    cmd.dipole_B_Am2[0] = x;
    cmd.dipole_B_Am2[1] = y;
    cmd.dipole_B_Am2[2] = z;
    cmd.on_time_us = on_time_us;
    return cmd;
}

void test_drv8830_table(void **)
{
    // TI DRV8830 datasheet (SLVSAB2G) table 1, rows 0x10-0x1F and 0x30-0x3F, and 0x06.
    const struct {
        int vset;
        double volts;
    } rows[] = {{0x06, 0.48}, {0x10, 1.29}, {0x11, 1.37}, {0x12, 1.45}, {0x13, 1.53}, {0x14, 1.61},
                {0x15, 1.69}, {0x16, 1.77}, {0x17, 1.85}, {0x18, 1.93}, {0x19, 2.01}, {0x1A, 2.09},
                {0x1B, 2.17}, {0x1C, 2.25}, {0x1D, 2.33}, {0x1E, 2.41}, {0x1F, 2.49}, {0x30, 3.86},
                {0x31, 3.94}, {0x32, 4.02}, {0x33, 4.10}, {0x34, 4.18}, {0x35, 4.26}, {0x36, 4.34},
                {0x37, 4.42}, {0x38, 4.50}, {0x39, 4.58}, {0x3A, 4.66}, {0x3B, 4.74}, {0x3C, 4.82},
                {0x3D, 4.90}, {0x3E, 4.98}, {0x3F, 5.06}};
    double worst = 0.0;
    for (const auto &r : rows) {
        worst = std::max(worst, std::fabs(drv8830_voltage(r.vset) - r.volts));
    }
    std::printf("DRV8830 VSET -> volts against the datasheet table (2 decimals): worst %.4f V\n",
                worst);
    assert_true(worst <= 0.005 + 1e-12); // the table rounds to 10 mV
    assert_true(drv8830_voltage(0) == 0.0);
    for (int bad : {1, 5, 64, -1}) {
        envtest::expect_throw<std::invalid_argument>([&] { (void)drv8830_voltage(bad); });
    }
    assert_int_equal(drv8830_vset_for(0.2), 0);
    assert_int_equal(drv8830_vset_for(0.3), 6);
    assert_int_equal(drv8830_vset_for(-1.29), 0x10);
    assert_int_equal(drv8830_vset_for(2.0), 25);
    assert_int_equal(drv8830_vset_for(12.0), 0x3F);
}

void test_dipole_command_by_hand(void **)
{
    const MagnetorquerConfig cfg = MagnetorquerConfig::pycubed_default();
    Magnetorquers m(cfg);
    const adcs_actuator_command_t cmd = dipole_command(0.05f, -0.03f, 0.1f, 60000u);
    const CoilDrive &d = m.command(cmd);
    // By hand, coil X: N A = 200 * 0.08 * 0.14 = 2.24 A m^2/A; i = 0.05 / 2.24 =
    // 0.022321 A; V = 30 i = 0.66964 V; step 4 * 1.285 / 64 = 0.0803125 V: the
    // smallest step reaching it is code 9, 0.72281 V, 0.0240938 A; on for
    // 60 ms * 0.022321 / 0.0240938 = 55.586 ms -> 56 ms (1 ms ticks).
    const double step = 4.0 * 1.285 / 64.0;
    assert_int_equal(d.vset[0], 9);
    assert_int_equal(d.direction[0], 1);
    assert_true(std::fabs(d.current_A[0] - 9.0 * step / 30.0) < 1e-12);
    assert_true(std::fabs(d.coil_on_time_s[0] - 0.056) < 1e-12);
    // Y: i = 0.03 / 2.24 = 0.013393 A, V = 0.40179 V, below the smallest step
    // 0x06 (0.48188 V, 0.0160625 A): on for 60 ms * 0.833797 = 50.03 ms -> 50 ms, reversed.
    assert_int_equal(d.vset[1], 6);
    assert_int_equal(d.direction[1], -1);
    assert_true(std::fabs(d.coil_on_time_s[1] - 0.050) < 1e-12);
    // Z: N A = 200 * 0.0064 = 1.28; i = 0.078125 A; V = 2.34375 V -> code 30
    // (2.40938 V, 0.0803125 A), on for 60 ms * 0.972763 = 58.37 ms -> 58 ms.
    assert_int_equal(d.vset[2], 30);
    assert_true(std::fabs(d.coil_on_time_s[2] - 0.058) < 1e-12);
    const Eigen::Vector3d dip = m.dipole_on_B_Am2();
    const Eigen::Vector3d mean = m.mean_dipole_B_Am2(0.06);
    std::printf("dipole command (0.05, -0.03, 0.1) A m^2 in 60 ms -> VSET %d %d %d, on %.3f %.3f "
                "%.3f s -> levels (%.6f, %.6f, %.6f), mean (%.6f, %.6f, %.6f) A m^2\n",
                d.vset[0], d.vset[1], d.vset[2], d.coil_on_time_s[0], d.coil_on_time_s[1],
                d.coil_on_time_s[2], dip[0], dip[1], dip[2], mean[0], mean[1], mean[2]);
    // The means by hand: level x on-time / window.
    const Eigen::Vector3d by_hand(2.24 * 9.0 * step / 30.0 * 0.056 / 0.06,
                                  -2.24 * 6.0 * step / 30.0 * 0.050 / 0.06,
                                  1.28 * 30.0 * step / 30.0 * 0.058 / 0.06);
    assert_true((mean - by_hand).norm() < 1e-14);
    // Each axis within half a 1 ms tick of its level over the 60 ms window.
    for (int k = 0; k < 3; ++k) {
        const double cmd_k = static_cast<double>(cmd.dipole_B_Am2[k]);
        assert_true(std::fabs(mean[k] - cmd_k) <= std::fabs(dip[k]) * 0.0005 / 0.06 + 1e-15);
    }
    // Each coil on from the command to its own on-time, then off.
    assert_true(m.current_A_at(-1e-9).norm() == 0.0);
    assert_true(m.current_A_at(0.0).cwiseAbs().minCoeff() > 0.0);
    assert_true(m.current_A_at(0.0499)[1] != 0.0 && m.current_A_at(0.0501)[1] == 0.0);
    assert_true(m.current_A_at(0.0559)[0] != 0.0 && m.current_A_at(0.0561)[0] == 0.0);
    assert_true(m.current_A_at(0.0579)[2] != 0.0 && m.current_A_at(0.0581)[2] == 0.0);
    assert_true(m.current_A_at(0.06).norm() == 0.0);
    const std::vector<double> sw = m.switch_times_s();
    assert_int_equal(sw.size(), 3);
    assert_true(std::fabs(sw[0] - 0.050) < 1e-12 && std::fabs(sw[1] - 0.056) < 1e-12 &&
                std::fabs(sw[2] - 0.058) < 1e-12);
    // Means over a 100 ms step and over pieces of it.
    assert_true((m.mean_dipole_B_Am2(0.1) - 0.6 * mean).norm() < 1e-15);
    const Eigen::Vector3d piece = m.mean_dipole_B_Am2(0.053, 0.057);
    assert_true(std::fabs(piece[0] - dip[0] * 0.75) < 1e-14); // X on 53..56 ms of 53..57
    assert_true(piece[1] == 0.0);                             // Y off from 50 ms
    assert_true(std::fabs(piece[2] - dip[2]) < 1e-14);        // Z on throughout
    assert_true(m.mean_dipole_B_Am2(0.06, 1.0).norm() == 0.0);
    envtest::expect_throw<std::invalid_argument>([&] { (void)m.mean_dipole_B_Am2(0.05, 0.05); });
    // Torque m x B by hand.
    const Eigen::Vector3d tau =
        Magnetorquers::torque_B_N_m(Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0, 3e-5, 0));
    assert_true((tau - Eigen::Vector3d(0, 0, 3e-6)).norm() < 1e-20);
    m.off();
    assert_true(m.dipole_on_B_Am2().norm() == 0.0);
    assert_true(m.switch_times_s().empty());
}

// Small dipoles (below the smallest step's 0.036 A m^2) in the firmware's
// 800 ms window: the mean over the window is the command within half a 1 ms
// tick of the smallest step, where rounding the voltage gave zero.
void test_small_dipoles_by_pulse_width(void **)
{
    Magnetorquers m(MagnetorquerConfig::pycubed_default());
    const double step = 4.0 * 1.285 / 64.0;
    const double i6 = 6.0 * step / 30.0; // [A] 0.0160625 A at VSET 0x06
    adcs_actuator_command_t cmd = dipole_command(0.01f, -0.003f, 0.0005f, 800000u);
    const CoilDrive &d = m.command(cmd);
    // By hand: X 0.01 / 2.24 = 4.4643 mA of 16.0625 mA: 0.8 s * 0.277932 =
    // 222.35 ms -> 222 ms; Y 0.003 / 2.24 = 1.3393 mA: 0.8 * 0.083380 = 66.70 ms
    // -> 67 ms; Z 0.0005 / 1.28 = 0.39063 mA: 0.8 * 0.024319 = 19.46 ms -> 19 ms.
    for (int k = 0; k < 3; ++k) {
        assert_int_equal(d.vset[static_cast<std::size_t>(k)], 6);
    }
    assert_true(std::fabs(d.coil_on_time_s[0] - 0.222) < 1e-12);
    assert_true(std::fabs(d.coil_on_time_s[1] - 0.067) < 1e-12);
    assert_true(std::fabs(d.coil_on_time_s[2] - 0.019) < 1e-12);
    const Eigen::Vector3d mean = m.mean_dipole_B_Am2(0.8);
    const Eigen::Vector3d by_hand(2.24 * i6 * 0.222 / 0.8, -2.24 * i6 * 0.067 / 0.8,
                                  1.28 * i6 * 0.019 / 0.8);
    std::printf("small command (0.01, -0.003, 0.0005) A m^2 in 800 ms -> on %.3f %.3f %.3f s at "
                "VSET 6 -> mean (%.7f, %.7f, %.7f) A m^2\n",
                d.coil_on_time_s[0], d.coil_on_time_s[1], d.coil_on_time_s[2], mean[0], mean[1],
                mean[2]);
    assert_true((mean - by_hand).norm() < 1e-15);
    // Sweep: every command from 1e-5 to 0.25 A m^2 (both signs) has its mean
    // within half a tick of its level, and its on-time inside the window.
    const double na[3] = {2.24, 2.24, 1.28};
    double worst = 0.0;
    int n = 0;
    for (double c = 1e-5; c < 0.25; c *= 1.07, ++n) {
        for (int sgn : {1, -1}) {
            adcs_actuator_command_t s = cmd;
            for (int k = 0; k < 3; ++k) {
                s.dipole_B_Am2[k] = static_cast<float>(sgn * c * (1.0 - 0.2 * k));
            }
            m.command(s);
            const Eigen::Vector3d mu = m.mean_dipole_B_Am2(0.8);
            for (int k = 0; k < 3; ++k) {
                const double want = static_cast<double>(s.dipole_B_Am2[k]);
                // The level is the smallest step's when the coil is off.
                const double level = std::max(std::fabs(m.dipole_on_B_Am2()[k]), na[k] * i6);
                const double err = std::fabs(mu[k] - want);
                if (std::fabs(want) <= m.max_dipole_Am2()[k]) {
                    assert_true(err <= level * 0.0005 / 0.8 * (1.0 + 1e-9));
                    worst = std::max(worst, err / (level * 0.0005 / 0.8));
                }
                assert_true(m.drive().coil_on_time_s[k] <= 0.8);
            }
            assert_true(m.current_A_at(0.8).norm() == 0.0);
            assert_true(m.current_A_at(0.99).norm() == 0.0);
        }
    }
    std::printf("%d commands x 2 signs x 3 axes, 1e-5 .. 0.25 A m^2: worst |mean - command| = "
                "%.3f of half a tick of the level\n",
                n, worst);
    // Below half a tick (1e-5 A m^2 on X: 0.22 ms of 0.036 A m^2) the coil stays off.
    cmd.dipole_B_Am2[0] = 1e-5f;
    m.command(cmd);
    assert_int_equal(m.drive().vset[0], 0);
    assert_true(m.drive().coil_on_time_s[0] == 0.0);
    // Continuous switching (resolution 0): the mean equals the command.
    MagnetorquerConfig cont = MagnetorquerConfig::pycubed_default();
    cont.pwm_resolution_s = 0.0;
    Magnetorquers mc(cont);
    mc.command(cmd);
    const Eigen::Vector3d mu = mc.mean_dipole_B_Am2(0.8);
    for (int k = 0; k < 3; ++k) {
        const double want = static_cast<double>(cmd.dipole_B_Am2[k]);
        assert_true(std::fabs(mu[k] - want) <= 1e-14 * std::fabs(want));
    }
    // No window, no current.
    cmd.on_time_us = 0;
    m.command(cmd);
    assert_true(m.drive().current_A.norm() == 0.0 && m.switch_times_s().empty());
    MagnetorquerConfig bad = MagnetorquerConfig::pycubed_default();
    bad.pwm_resolution_s = -1e-3;
    assert_true(envtest::contains(
        envtest::expect_throw<std::invalid_argument>([&] { Magnetorquers b(bad); }),
        "pwm_resolution_s"));
}

void test_saturation_and_duty(void **)
{
    MagnetorquerConfig cfg = MagnetorquerConfig::pycubed_default();
    Magnetorquers m(cfg);
    adcs_actuator_command_t cmd = dipole_command(10.0f, 0.0f, 0.0f, 100000u);
    m.command(cmd);
    // Supply 3.7 V less the 1 ohm bridge drop: 3.7 * 30 / 31 = 3.5806 V, i = 0.11935 A.
    const double v_max = 3.7 * 30.0 / 31.0;
    std::printf("saturated X coil: %.4f V, %.5f A, %.5f A m^2\n", m.drive().voltage_V[0],
                m.drive().current_A[0], m.dipole_on_B_Am2()[0]);
    assert_true(std::fabs(m.drive().voltage_V[0] - v_max) < 1e-12);
    assert_true(std::fabs(m.dipole_on_B_Am2()[0] - 2.24 * v_max / 30.0) < 1e-12);
    assert_true(std::fabs(m.max_dipole_Am2()[0] - m.dipole_on_B_Am2()[0]) < 1e-12);
    assert_true(std::fabs(m.max_dipole_Am2()[2] - 1.28 * v_max / 30.0) < 1e-12);
    // Saturated: the largest step, on for the whole window.
    assert_int_equal(m.drive().vset[0], 0x3F);
    assert_true(std::fabs(m.drive().coil_on_time_s[0] - 0.1) < 1e-15);
    assert_true(std::fabs(m.mean_dipole_B_Am2(0.1)[0] - m.max_dipole_Am2()[0]) < 1e-12);
    // Just below the limit, 0.26 A m^2: 0.26 / 2.24 * 30 = 3.4821 V -> code 44
    // (3.53375 V, 0.117792 A), on for 100 ms * 0.985394 = 98.54 ms -> 99 ms.
    cmd.dipole_B_Am2[0] = 0.26f;
    m.command(cmd);
    assert_int_equal(m.drive().vset[0], 44);
    assert_true(std::fabs(m.drive().coil_on_time_s[0] - 0.099) < 1e-12);
    // Current limit below the supply limit.
    cfg.coils[0].max_current_A = 0.05;
    Magnetorquers lim(cfg);
    lim.command(cmd);
    assert_true(std::fabs(lim.drive().current_A[0] - 0.05) < 1e-15);
    assert_true(std::fabs(lim.max_dipole_Am2()[0] - 2.24 * 0.05) < 1e-12);
    // DUTY: 0.4 of 5.06 V = 2.024 V -> code 25 (2.0078 V), within the supply.
    adcs_actuator_command_t duty{};
    duty.mode = ADCS_COIL_MODE_DUTY;
    duty.coil_duty[0] = 0.4f;
    duty.coil_duty[1] = -1.0f;
    duty.coil_duty[2] = 0.0f;
    duty.on_time_us = 1000;
    m.command(duty);
    assert_int_equal(m.drive().vset[0], 25);
    assert_int_equal(m.drive().vset[2], 0);
    // DUTY is literal: the step for the whole window.
    assert_true(std::fabs(m.drive().coil_on_time_s[0] - 0.001) < 1e-15);
    assert_true(std::fabs(m.drive().coil_on_time_s[1] - 0.001) < 1e-15);
    assert_true(m.drive().coil_on_time_s[2] == 0.0);
    assert_true(std::fabs(m.drive().voltage_V[1] + v_max) < 1e-12);
    duty.coil_duty[0] = 1.5f;
    envtest::expect_throw<std::invalid_argument>([&] { m.command(duty); });
    // (An unknown mode cannot be formed in C++ without undefined behaviour, UBSan
    // says; the codec refuses it before it reaches the model.)
    adcs_actuator_command_t off{};
    off.mode = ADCS_COIL_MODE_OFF;
    m.command(off);
    assert_true(m.drive().current_A.norm() == 0.0);
}

// Direct Biot-Savart sum over a polygonal loop of n straight pieces (midpoint rule).
Eigen::Vector3d biot_savart_sum(const std::vector<Eigen::Vector3d> &pts, double current,
                                const Eigen::Vector3d &p)
{
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < pts.size(); ++k) {
        const Eigen::Vector3d a = pts[k], c = pts[(k + 1) % pts.size()];
        const Eigen::Vector3d dl = c - a;
        const Eigen::Vector3d rr = p - 0.5 * (a + c);
        b += kMu0 * current / (4.0 * kPi) * dl.cross(rr) / std::pow(rr.norm(), 3);
    }
    return b;
}

void test_coil_field(void **)
{
    CoilConfig circ;
    circ.shape = CoilShape::circular;
    circ.radius_m = 0.04;
    circ.turns = 100.0;
    circ.axis_B = Eigen::Vector3d(0, 0, 1);
    circ.center_B_m = Eigen::Vector3d(0.01, -0.02, 0.03);
    const double i = 0.2;
    // On the axis: mu0 N I a^2 / (2 (a^2 + z^2)^1.5).
    for (double z : {0.0, 0.02, 0.1, -0.3}) {
        const Eigen::Vector3d b =
            coil_field_B_T(circ, i, circ.center_B_m + Eigen::Vector3d(0, 0, z));
        const double expect = kMu0 * 100.0 * i * 0.0016 / (2.0 * std::pow(0.0016 + z * z, 1.5));
        assert_true(std::fabs(b[2] / expect - 1.0) < 1e-12);
        assert_true(std::hypot(b[0], b[1]) < 1e-15 * expect);
    }
    // Off the axis against the direct sum (20000 pieces, N turns as N I).
    std::vector<Eigen::Vector3d> ring;
    for (int k = 0; k < 20000; ++k) {
        const double a = 2.0 * kPi * k / 20000.0;
        ring.push_back(circ.center_B_m + 0.04 * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0));
    }
    double worst_c = 0.0;
    for (const Eigen::Vector3d &off :
         {Eigen::Vector3d(0.03, 0.0, 0.01), Eigen::Vector3d(0.05, 0.02, -0.02),
          Eigen::Vector3d(-0.1, 0.07, 0.15), Eigen::Vector3d(0.02, 0.0, 0.0)}) {
        const Eigen::Vector3d p = circ.center_B_m + off;
        const Eigen::Vector3d e = coil_field_B_T(circ, i, p);
        const Eigen::Vector3d q = biot_savart_sum(ring, 100.0 * i, p);
        worst_c = std::max(worst_c, (e - q).norm() / q.norm());
    }
    // Square loop: at the centre 2 sqrt(2) mu0 N I / (pi a).
    CoilConfig sq;
    sq.shape = CoilShape::rectangular;
    sq.side_a_m = sq.side_b_m = 0.08;
    sq.turns = 50.0;
    sq.axis_B = Eigen::Vector3d(1, 1, 0).normalized();
    sq.side_a_dir_B = Eigen::Vector3d(0, 0, 1);
    sq.center_B_m = Eigen::Vector3d(0.05, 0.0, 0.0);
    const Eigen::Vector3d bc = coil_field_B_T(sq, i, sq.center_B_m);
    const double expect_sq = 2.0 * std::sqrt(2.0) * kMu0 * 50.0 * i / (kPi * 0.08);
    assert_true(std::fabs(bc.dot(sq.axis_B) / expect_sq - 1.0) < 1e-12);
    assert_true((bc - bc.dot(sq.axis_B) * sq.axis_B).norm() < 1e-12 * expect_sq);
    // Off the axis against the direct sum (5000 pieces per side).
    const Eigen::Vector3d ea = sq.side_a_dir_B, eb = sq.axis_B.cross(ea);
    const Eigen::Vector3d corners[4] = {
        sq.center_B_m + 0.04 * ea + 0.04 * eb, sq.center_B_m - 0.04 * ea + 0.04 * eb,
        sq.center_B_m - 0.04 * ea - 0.04 * eb, sq.center_B_m + 0.04 * ea - 0.04 * eb};
    std::vector<Eigen::Vector3d> poly;
    for (int s = 0; s < 4; ++s) {
        for (int k = 0; k < 5000; ++k) {
            poly.push_back(corners[s] + (corners[(s + 1) % 4] - corners[s]) * (k / 5000.0));
        }
    }
    double worst_r = 0.0;
    for (const Eigen::Vector3d &off :
         {Eigen::Vector3d(0.03, 0.0, 0.01), Eigen::Vector3d(0.0, 0.05, -0.02),
          Eigen::Vector3d(-0.1, 0.07, 0.15)}) {
        const Eigen::Vector3d p = sq.center_B_m + off;
        const Eigen::Vector3d e = coil_field_B_T(sq, i, p);
        const Eigen::Vector3d q = biot_savart_sum(poly, 50.0 * i, p);
        worst_r = std::max(worst_r, (e - q).norm() / q.norm());
    }
    // Far field: the finite loops tend to the dipole (next term ~ (a / r)^2).
    double far_c = 0.0, far_r = 0.0;
    for (const Eigen::Vector3d &dir :
         {Eigen::Vector3d(1, 0.3, 0.2), Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(-0.4, 1, -0.7)}) {
        const Eigen::Vector3d pc = circ.center_B_m + 4.0 * dir.normalized();
        const Eigen::Vector3d ps = sq.center_B_m + 4.0 * dir.normalized();
        far_c = std::max(far_c, (coil_field_B_T(circ, i, pc) -
                                 coil_field_B_T(circ, i, pc, CoilFieldModel::dipole))
                                        .norm() /
                                    coil_field_B_T(circ, i, pc, CoilFieldModel::dipole).norm());
        far_r = std::max(
            far_r,
            (coil_field_B_T(sq, i, ps) - coil_field_B_T(sq, i, ps, CoilFieldModel::dipole)).norm() /
                coil_field_B_T(sq, i, ps, CoilFieldModel::dipole).norm());
    }
    std::printf("coil field: circular loop vs direct Biot-Savart sum %.2e, square loop %.2e; "
                "at 4 m (100 radii) exact vs dipole %.2e (circular), %.2e (square)\n",
                worst_c, worst_r, far_c, far_r);
    assert_true(worst_c < 1e-6);
    assert_true(worst_r < 1e-6);
    assert_true(far_c < 1e-3 && far_r < 1e-3);
    envtest::expect_throw<std::invalid_argument>(
        [&] { (void)coil_field_B_T(circ, i, circ.center_B_m, CoilFieldModel::dipole); });
    envtest::expect_throw<std::invalid_argument>(
        [&] { (void)coil_field_B_T(circ, i, circ.center_B_m + Eigen::Vector3d(0.04, 0, 0)); });
}

void test_field_matrix_feeds_the_magnetometer(void **)
{
    Magnetorquers m(MagnetorquerConfig::pycubed_default());
    const Eigen::Vector3d mag_pos(0.02, -0.01, 0.0); // magnetometer on the board
    const Eigen::Matrix3d k = m.field_matrix_nT_per_A(mag_pos);
    const Eigen::Vector3d cur(0.05, -0.1, 0.08);
    const Eigen::Vector3d direct = m.field_B_T(cur, mag_pos) * 1e9;
    assert_true((k * cur - direct).norm() < 1e-9 * direct.norm());
    std::printf("coil field at the magnetometer: K [nT/A] = [%.0f %.0f %.0f; %.0f %.0f %.0f; "
                "%.0f %.0f %.0f]\n",
                k(0, 0), k(0, 1), k(0, 2), k(1, 0), k(1, 1), k(1, 2), k(2, 0), k(2, 1), k(2, 2));
    // The suite adds K i to the reading.
    SensorSuiteConfig c = SensorSuiteConfig::pycubed_default();
    c.mag.noise_nT = 0.0;
    c.mag.lsb_nT = 0.0;
    c.diodes.albedo = false;
    c.mag.coil_bias_nT_per_A = k;
    SensorSuite s(c, 1);
    SensorTruth t;
    t.t = instant_from_iso_utc("2027-03-15T06:00:00Z");
    t.r_N_m = t.r_E_m = Eigen::Vector3d(6.8e6, 0, 0);
    t.sun_N_m = Eigen::Vector3d(1.5e11, 0, 0);
    t.b_N_T = Eigen::Vector3d(2e-5, 0, 0);
    t.coil_current_A = cur;
    s.sample(t, 0.1);
    assert_true((s.last().mag_nT - Eigen::Vector3d(2e4, 0, 0) - direct).norm() < 1e-6);
}

void test_bad_configuration(void **)
{
    MagnetorquerConfig c = MagnetorquerConfig::pycubed_default();
    c.coils[2].axis_B = Eigen::Vector3d(1, 1, 0);
    assert_true(envtest::contains(
        envtest::expect_throw<std::invalid_argument>([&] { Magnetorquers m(c); }), "coplanar"));
    c = MagnetorquerConfig::pycubed_default();
    c.coils[1].resistance_ohm = 0.0;
    assert_true(envtest::contains(
        envtest::expect_throw<std::invalid_argument>([&] { Magnetorquers m(c); }), "resistance"));
    c = MagnetorquerConfig::pycubed_default();
    c.coils[0].side_a_dir_B = c.coils[0].axis_B;
    assert_true(envtest::contains(
        envtest::expect_throw<std::invalid_argument>([&] { Magnetorquers m(c); }), "parallel"));
    c = MagnetorquerConfig::pycubed_default();
    c.supply_V = -1.0;
    envtest::expect_throw<std::invalid_argument>([&] { Magnetorquers m(c); });
}

} // namespace

int main()
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_drv8830_table),
        cmocka_unit_test(test_dipole_command_by_hand),
        cmocka_unit_test(test_small_dipoles_by_pulse_width),
        cmocka_unit_test(test_saturation_and_duty),
        cmocka_unit_test(test_coil_field),
        cmocka_unit_test(test_field_matrix_feeds_the_magnetometer),
        cmocka_unit_test(test_bad_configuration),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
