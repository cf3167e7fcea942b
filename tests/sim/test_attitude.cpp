// Attitude: the quaternion convention (tested once, here), kinematics sign,
// Euler's equation, torques, the gyro-bias walk, and the Must-show
// torque-free rigid body (angular momentum in N and energy conserved).
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "adcs_sim/dynamics/attitude.hpp"
#include "adcs_sim/dynamics/integrators.hpp"
#include "math/att_math.h"

// cmocka last: its fail() macro clashes with <ios>.
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
extern "C" {
#include <cmocka.h>
}

using namespace adcs::sim;

namespace
{

Eigen::Matrix3d skew(const Eigen::Vector3d &v)
{
    Eigen::Matrix3d s;
    s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return s;
}

// The one test of the convention: q_BN takes N into B, Hamilton product,
// composition order, dcm against the q (x) v (x) q* sandwich, and the
// firmware's float32 implementation (firmware/math/att_math.h) against
// this one, so flight code and simulator cannot drift apart.
void test_convention(void **)
{
    // R(q) turns vectors by +90 deg about z: as q_BN, B is N turned by -90 deg
    // about z_N, so the N x axis is seen at +y in B.
    const Quat q = quat_from_axis_angle(Eigen::Vector3d::UnitZ(), M_PI / 2);
    const Eigen::Vector3d xb = quat_rotate(q, Eigen::Vector3d::UnitX());
    assert_true((xb - Eigen::Vector3d(0, 1, 0)).norm() < 1e-15);
    // Hamilton: i (x) j = k.
    const Quat k = quat_multiply(Quat(0, 1, 0, 0), Quat(0, 0, 1, 0));
    assert_true((k - Quat(0, 0, 0, 1)).norm() < 1e-15);
    // dcm equals the sandwich q (x) [0, v] (x) q^*, for a random attitude.
    const Quat r = quat_normalize(Quat(0.3, -0.5, 0.7, 0.2));
    const Eigen::Vector3d v(0.4, -1.2, 2.5);
    Quat vq;
    vq << 0.0, v;
    const Quat s = quat_multiply(quat_multiply(r, vq), quat_conjugate(r));
    assert_true((s.tail<3>() - dcm_from_quat(r) * v).norm() < 1e-14);
    // Composition: q_CN = q_CB (x) q_BN gives R_CN = R_CB R_BN.
    const Quat q_cb = quat_normalize(Quat(0.9, 0.1, -0.3, 0.2));
    const Quat q_cn = quat_multiply(q_cb, r);
    assert_true((dcm_from_quat(q_cn) - dcm_from_quat(q_cb) * dcm_from_quat(r)).norm() < 1e-14);
    // The firmware's float32 quaternion product and rotation matrix agree.
    float rf[4], cf[4], pf[4], df[9];
    for (int i = 0; i < 4; ++i) {
        rf[i] = static_cast<float>(r(i));
        cf[i] = static_cast<float>(q_cb(i));
    }
    att_quat_mul(cf, rf, pf);
    att_quat_to_dcm(rf, df);
    for (int i = 0; i < 4; ++i) {
        assert_true(std::fabs(static_cast<double>(pf[i]) - q_cn(i)) < 1e-6);
    }
    const Eigen::Matrix3d dr = dcm_from_quat(r);
    for (int i = 0; i < 9; ++i) {
        assert_true(std::fabs(static_cast<double>(df[i]) - dr(i / 3, i % 3)) < 1e-6);
    }
    // dcm round trip over all Shepperd branches.
    for (const Quat &t :
         {Quat(1, 0, 0, 0), Quat(0, 1, 0, 0), Quat(0, 0, 1, 0), Quat(0, 0, 0, 1),
          Quat(0.1, 0.9, -0.3, 0.2), Quat(0.1, -0.2, 0.9, 0.3), Quat(0.1, 0.2, 0.3, -0.9)}) {
        const Quat u = quat_normalize(t);
        assert_true(quat_angle_between(quat_from_dcm(dcm_from_quat(u)), u) < 1e-14);
    }
    bool thrown = false;
    try {
        quat_from_dcm(2.0 * Eigen::Matrix3d::Identity());
    } catch (const std::invalid_argument &) {
        thrown = true;
    }
    assert_true(thrown);
    thrown = false;
    try {
        quat_normalize(Quat::Zero());
    } catch (const std::invalid_argument &) {
        thrown = true;
    }
    assert_true(thrown);
}

// The kinematics sign: with q' = -1/2 [0, w] (x) q, the DCM obeys
// dcm' = -[w x] dcm (finite difference); a constant body rate about z_B for
// time T turns B by |w| T about z, i.e. q_BN = axis-angle(z, -|w| T); and the
// firmware's gyro propagation (mekf_propagate.c: q <- dq(w dt) (x) q with
// att_err_quat) turns the same way.
void test_kinematics_sign(void **)
{
    const Quat q = quat_normalize(Quat(0.6, 0.2, -0.4, 0.3));
    const Eigen::Vector3d w(0.3, -0.2, 0.5);
    const double h = 1e-6;
    const Quat qp = q + h * quat_derivative(q, w), qm = q - h * quat_derivative(q, w);
    const Eigen::Matrix3d ddcm = (dcm_from_quat(qp) - dcm_from_quat(qm)) / (2 * h);
    assert_true((ddcm + skew(w) * dcm_from_quat(q)).norm() < 1e-8);
    // Spin about z_B from identity at 0.1 rad/s for 10 s: q = axis-angle(z, -1 rad).
    auto f = [](double, const Quat &x) { return quat_derivative(x, Eigen::Vector3d(0, 0, 0.1)); };
    const Quat q1 = rk4_integrate(f, 0.0, quat_identity(), 10.0, 0.01);
    assert_true(quat_angle_between(q1, quat_from_axis_angle(Eigen::Vector3d::UnitZ(), -1.0)) <
                1e-10);
    // The firmware's discrete step for the same rate over 0.5 s.
    auto g = [&w](double, const Quat &x) { return quat_derivative(x, w); };
    const Quat q2 = rk4_integrate(g, 0.0, q, 0.5, 0.001);
    float wdt[3], dq[4], qf[4], q2f[4];
    for (int i = 0; i < 3; ++i) {
        wdt[i] = static_cast<float>(w(i) * 0.5);
    }
    for (int i = 0; i < 4; ++i) {
        qf[i] = static_cast<float>(q(i));
    }
    att_err_quat(wdt, dq);
    att_quat_mul(dq, qf, q2f);
    Quat q2fw;
    q2fw << q2f[0], q2f[1], q2f[2], q2f[3];
    assert_true(quat_angle_between(q2, q2fw) < 1e-6);
}

void test_torques(void **)
{
    // m x B: a dipole along x in a field along y torques about +z.
    const Eigen::Vector3d t =
        magnetic_torque(Eigen::Vector3d(0.2, 0, 0), Eigen::Vector3d(0, 3e-5, 0));
    assert_true((t - Eigen::Vector3d(0, 0, 6e-6)).norm() < 1e-20);
    // Gravity gradient: zero when r_B is along a principal axis; for a
    // body with Jx < Jz and r_B in the x-z plane at 45 deg the torque about y
    // is 3 mu/r^3 (Jz - Jx) sin cos (restoring the minimum-inertia axis to
    // the local vertical).
    Eigen::Matrix3d j = Eigen::Vector3d(0.01, 0.03, 0.04).asDiagonal();
    const double mu = 3.986004418e14, rr = 6.8e6;
    assert_true(gravity_gradient_torque(mu, Eigen::Vector3d(rr, 0, 0), j).norm() < 1e-20);
    const Eigen::Vector3d rb = rr * Eigen::Vector3d(std::sqrt(0.5), 0, std::sqrt(0.5));
    const Eigen::Vector3d gg = gravity_gradient_torque(mu, rb, j);
    const double expected =
        3 * mu / (rr * rr * rr) * (0.01 - 0.04) * 0.5; // r x J r, y component: z*Jx*x - x*Jz*z
    assert_true(std::abs(gg.y() - expected) < 1e-12 * std::abs(expected));
    assert_true(std::abs(gg.x()) < 1e-20 && std::abs(gg.z()) < 1e-20);
    bool thrown = false;
    try {
        gravity_gradient_torque(mu, Eigen::Vector3d::Zero(), j);
    } catch (const std::invalid_argument &) {
        thrown = true;
    }
    assert_true(thrown);
    // Euler's equation: torque-free spin about a principal axis is steady.
    const Eigen::Vector3d w(0, 0, 0.3);
    assert_true(omega_derivative(j, j.inverse(), w, Eigen::Vector3d::Zero()).norm() < 1e-18);
    // ... and J w' = tau - w x J w for a general case.
    Eigen::Matrix3d jf;
    jf << 0.035, 0.001, -0.002, 0.001, 0.04, 0.0015, -0.002, 0.0015, 0.01;
    const Eigen::Vector3d w2(0.1, -0.2, 0.3), tau(1e-6, 2e-6, -3e-6);
    const Eigen::Vector3d wd = omega_derivative(jf, jf.inverse(), w2, tau);
    assert_true((jf * wd - (tau - w2.cross(jf * w2))).norm() < 1e-18);
}

void test_gyro_walk(void **)
{
    // sigma = 0: deterministic, bias unchanged.
    GyroBiasWalk still(0.0, 1);
    const Eigen::Vector3d b0(1e-4, -2e-4, 3e-5);
    assert_true((still.step(b0, 10.0) - b0).norm() == 0.0);
    // Same seed, same sequence; different seed, different sequence.
    GyroBiasWalk a(1e-5, 42), b(1e-5, 42), c(1e-5, 43);
    Eigen::Vector3d xa = b0, xb = b0, xc = b0;
    for (int k = 0; k < 100; ++k) {
        xa = a.step(xa, 0.1);
        xb = b.step(xb, 0.1);
        xc = c.step(xc, 0.1);
    }
    assert_true((xa - xb).norm() == 0.0);
    assert_true((xa - xc).norm() > 0.0);
    // Statistics: variance of the increment over T is sigma^2 T per axis.
    GyroBiasWalk w(2e-5, 7);
    const int n = 20000;
    const double dt = 0.5;
    double sum = 0, sum2 = 0;
    for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d d = w.step(Eigen::Vector3d::Zero(), dt);
        for (int i = 0; i < 3; ++i) {
            sum += d(i);
            sum2 += d(i) * d(i);
        }
    }
    const double var = sum2 / (3.0 * n), expected = 4e-10 * dt;
    std::printf("gyro walk: increment variance %.4e (expected %.4e), mean %.3e\n", var, expected,
                sum / (3.0 * n));
    assert_true(std::abs(var / expected - 1.0) < 0.03); // 60000 samples: 1-sigma 0.6 %
    bool thrown = false;
    try {
        GyroBiasWalk bad(-1.0, 0);
    } catch (const std::invalid_argument &) {
        thrown = true;
    }
    assert_true(thrown);
}

// Must show: torque-free rigid body, H_N = R(q)^T J w conserved to 1e-10
// relative over 1e4 s; energy too. RK4 with quaternion normalisation.
void test_torque_free(void **)
{
    Eigen::Matrix3d j;
    j << 0.035, 0.001, -0.002, 0.001, 0.04, 0.0015, -0.002, 0.0015,
        0.01; // [kg m^2], a 3U-like full tensor
    const Eigen::Matrix3d j_inv = j.inverse();
    using Vec7 = Eigen::Matrix<double, 7, 1>;
    auto f = [&](double, const Vec7 &x) {
        Vec7 d;
        d.head<4>() = quat_derivative(x.head<4>(), x.tail<3>());
        d.tail<3>() = omega_derivative(j, j_inv, x.tail<3>(), Eigen::Vector3d::Zero());
        return d;
    };
    // The requirement is met at dt = 0.02 s; 0.1 s and 0.05 s are printed
    // for the record (RK4's drift scales as dt^4).
    for (double dt : {0.1, 0.05, 0.02}) {
        Vec7 x;
        x << quat_normalize(Quat(0.8, 0.1, -0.3, 0.5)), 0.05, -0.1, 0.2; // tumbling, ~13 deg/s
        const Eigen::Vector3d h0 = angular_momentum_N(x.head<4>(), j, x.tail<3>());
        const double e0 = rotational_energy(j, x.tail<3>());
        const double t_end = 1e4;
        const long steps = static_cast<long>(t_end / dt + 0.5);
        double worst_h = 0.0, worst_e = 0.0;
        for (long k = 0; k < steps; ++k) {
            x = rk4_step(f, k * dt, x, dt);
            x.head<4>() = quat_normalize(x.head<4>());
            if (k % 50 == 49) {
                const Eigen::Vector3d h = angular_momentum_N(x.head<4>(), j, x.tail<3>());
                worst_h = std::max(worst_h, (h - h0).norm() / h0.norm());
                worst_e = std::max(worst_e, std::abs(rotational_energy(j, x.tail<3>()) - e0) / e0);
            }
        }
        std::printf("torque-free, RK4 dt = %.3f s, %.0f s: max relative drift |dH_N|/|H| = %.3e, "
                    "|dE|/E = %.3e\n",
                    dt, t_end, worst_h, worst_e);
        if (dt == 0.02) {
            assert_true(worst_h < 1e-10);
            assert_true(worst_e < 1e-10);
        }
    }
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_convention),  cmocka_unit_test(test_kinematics_sign),
        cmocka_unit_test(test_torques),     cmocka_unit_test(test_gyro_walk),
        cmocka_unit_test(test_torque_free),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
