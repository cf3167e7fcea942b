// The propagator: two-body against Kepler, J2 invariants and nodal
// regression, dense output, and the coupled truth propagation (torque-free,
// magnetic and gravity-gradient torques, a piecewise-constant dipole within
// a step, bias walk).
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <vector>

#include "adcs_sim/dynamics/kepler.hpp"
#include "adcs_sim/dynamics/propagator.hpp"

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

constexpr double kGm = 3.986004415e14;  // [m^3/s^2] EIGEN-6S
constexpr double kRe = 6378136.46;      // [m] EIGEN-6S
constexpr double kJ2 = 1.0826261738e-3; // [-] -sqrt(5) C20 of EIGEN-6S (approx.)
const Instant kEpoch{2461192.5, 0.0};   // 2026-06-01 00:00 TT (near enough for the stand-in)

OrbitVector iss_like(double raan_deg = 30.0)
{
    KeplerElements el{6378137.0 + 420e3,     0.0005,          51.6 * M_PI / 180,
                      raan_deg * M_PI / 180, 40 * M_PI / 180, 10 * M_PI / 180};
    Eigen::Vector3d r, v;
    cartesian_from_kepler(el, kGm, r, v);
    OrbitVector x;
    x << r, v;
    return x;
}

std::shared_ptr<OrbitEnvironment> stand_in()
{
    return std::make_shared<UniformRotationEnvironment>(kEpoch, 1.234);
}

void test_two_body_one_day(void **)
{
    OrbitDynamics dyn(kEpoch, stand_in());
    dyn.add(std::make_unique<PointMassGravity>(kGm));
    const OrbitVector x0 = iss_like();
    OrbitPropagator prop(dyn, x0);
    const OrbitVector x = prop.propagate_to(86400.0);
    Eigen::Vector3d r, v;
    kepler_propagate(x0.head<3>(), x0.tail<3>(), kGm, 86400.0, r, v);
    const double dr = (x.head<3>() - r).norm();
    std::printf("two-body one day, default tolerances: |dr| = %.3e m, %ld steps, %ld evaluations\n",
                dr, prop.stats().accepted, dyn.evaluations());
    // DP54 at 1e-12 relative: ~1 cm of along-track error per day.
    assert_true(dr < 5e-2);
}

void test_dense_output_matches(void **)
{
    OrbitDynamics dyn(kEpoch, stand_in());
    dyn.add(std::make_unique<PointMassGravity>(kGm));
    const OrbitVector x0 = iss_like();
    OrbitPropagator prop(dyn, x0);
    double worst = 0.0;
    for (double t = 0.0; t <= 6000.0; t += 7.3) {
        const OrbitVector x = prop.state_at(t);
        prop.release_before(t);
        Eigen::Vector3d r, v;
        kepler_propagate(x0.head<3>(), x0.tail<3>(), kGm, t, r, v);
        worst = std::max(worst, (x.head<3>() - r).norm());
    }
    std::printf("dense output over 6000 s: worst |dr| = %.3e m\n", worst);
    assert_true(worst < 1e-3);
    bool thrown = false;
    try {
        prop.state_at(10.0); // released
    } catch (const std::logic_error &) {
        thrown = true;
    }
    assert_true(thrown);
}

// J2 about the rotation axis: the potential is axisymmetric, so in GCRF the
// energy v^2/2 + U and h_z are conserved; the node regresses at the secular
// rate -3/2 n J2 (R/p)^2 cos i (Vallado 2013, eq. 9-41).
void test_j2(void **)
{
    OrbitDynamics dyn(kEpoch, stand_in());
    dyn.add(std::make_unique<J2Gravity>(kGm, kRe, kJ2));
    const OrbitVector x0 = iss_like();
    auto energy = [](const OrbitVector &x) {
        const Eigen::Vector3d r = x.head<3>();
        const double rn = r.norm(), s2 = r.z() * r.z() / (rn * rn);
        const double u = -kGm / rn * (1.0 - kJ2 * (kRe / rn) * (kRe / rn) * 0.5 * (3.0 * s2 - 1.0));
        return 0.5 * x.tail<3>().squaredNorm() + u;
    };
    auto hz = [](const OrbitVector &x) { return x.head<3>().cross(x.tail<3>()).z(); };
    OrbitPropagator prop(dyn, x0);
    const OrbitVector x = prop.propagate_to(86400.0);
    const double de = std::abs(energy(x) - energy(x0)) / std::abs(energy(x0));
    const double dh = std::abs(hz(x) - hz(x0)) / std::abs(hz(x0));
    const KeplerElements e0 = kepler_from_cartesian(x0.head<3>(), x0.tail<3>(), kGm);
    const KeplerElements e1 = kepler_from_cartesian(x.head<3>(), x.tail<3>(), kGm);
    const double p = e0.a_m * (1 - e0.e * e0.e), n = std::sqrt(kGm / std::pow(e0.a_m, 3));
    const double rate = -1.5 * n * kJ2 * (kRe / p) * (kRe / p) * std::cos(e0.i_rad);
    const double measured = std::remainder(e1.raan_rad - e0.raan_rad, 2 * M_PI) / 86400.0;
    std::printf("J2 one day: |dE|/E = %.2e, |dh_z|/h_z = %.2e, node rate %.4f deg/day (secular "
                "theory %.4f)\n",
                de, dh, measured * 86400 * 180 / M_PI, rate * 86400 * 180 / M_PI);
    assert_true(de < 1e-10);
    assert_true(dh < 1e-10);
    // Osculating vs mean node: short-period terms ~1e-3 of the drift.
    assert_true(std::abs(measured / rate - 1.0) < 0.02);
}

class ConstantField : public MagneticFieldSource
{
  public:
    explicit ConstantField(Eigen::Vector3d b) : b_(std::move(b)) {}
    Eigen::Vector3d b_N_T(Instant, const Eigen::Vector3d &) override { return b_; }

  private:
    Eigen::Vector3d b_;
};

void test_truth_torque_free(void **)
{
    OrbitDynamics dyn(kEpoch, stand_in());
    dyn.add(std::make_unique<PointMassGravity>(kGm));
    TruthState s0;
    const OrbitVector x0 = iss_like();
    s0.r_N_m = x0.head<3>();
    s0.v_N_m_s = x0.tail<3>();
    s0.q_BN = quat_normalize(Quat(0.8, 0.1, -0.3, 0.5));
    s0.omega_BN_B_rad_s = Eigen::Vector3d(0.01, -0.02, 0.03);
    AttitudeConfig cfg;
    cfg.inertia_B_kg_m2 << 0.035, 0.001, -0.002, 0.001, 0.04, 0.0015, -0.002, 0.0015, 0.01;
    cfg.gravity_gradient = false;
    TruthPropagator tp(dyn, s0, cfg, nullptr);
    const Eigen::Vector3d h0 =
        angular_momentum_N(s0.q_BN, cfg.inertia_B_kg_m2, s0.omega_BN_B_rad_s);
    for (int k = 0; k < 36000; ++k) {
        tp.step(0.1);
    }
    const TruthState s = tp.state();
    const Eigen::Vector3d h = angular_momentum_N(s.q_BN, cfg.inertia_B_kg_m2, s.omega_BN_B_rad_s);
    Eigen::Vector3d r, v;
    kepler_propagate(x0.head<3>(), x0.tail<3>(), kGm, 3600.0, r, v);
    std::printf(
        "truth, torque-free 1 h at 0.1 s: |dH_N|/|H| = %.3e, orbit |dr| vs Kepler = %.3e m\n",
        (h - h0).norm() / h0.norm(), (s.r_N_m - r).norm());
    assert_true((h - h0).norm() / h0.norm() < 1e-10);
    assert_true((s.r_N_m - r).norm() < 1e-3);
    assert_true(std::abs(tp.time_s() - 3600.0) < 1e-9);
    assert_true(s.gyro_bias_B_rad_s.norm() == 0.0); // sigma = 0: deterministic
}

// A dipole in a constant field: dH_N/dt = R^T (m x b_B) = (R^T m) x b_N, so
// with the dipole fixed in B and a slow spin the momentum change over a short
// time matches the torque integral.
void test_truth_magnetic_and_gradient(void **)
{
    OrbitDynamics dyn(kEpoch, stand_in());
    dyn.add(std::make_unique<PointMassGravity>(kGm));
    const OrbitVector x0 = iss_like();
    TruthState s0;
    s0.r_N_m = x0.head<3>();
    s0.v_N_m_s = x0.tail<3>();
    AttitudeConfig cfg;
    cfg.gravity_gradient = false;
    const Eigen::Vector3d b_N(2e-5, -1e-5, 3e-5);
    TruthPropagator tp(dyn, s0, cfg, std::make_shared<ConstantField>(b_N));
    tp.set_dipole_B(Eigen::Vector3d(0.1, 0.0, 0.0));
    for (int k = 0; k < 10; ++k) {
        tp.step(0.1);
    }
    const TruthState s = tp.state();
    const Eigen::Vector3d h = angular_momentum_N(s.q_BN, cfg.inertia_B_kg_m2, s.omega_BN_B_rad_s);
    const Eigen::Vector3d expected =
        Eigen::Vector3d(0.1, 0, 0).cross(b_N) * 1.0; // identity attitude, ~no rotation
    std::printf("magnetic torque 1 s: H_N = [%.4e %.4e %.4e], m x b t = [%.4e %.4e %.4e]\n", h.x(),
                h.y(), h.z(), expected.x(), expected.y(), expected.z());
    assert_true((h - expected).norm() < 1e-4 * expected.norm());
    // Gravity gradient torque through the propagator equals the formula.
    AttitudeConfig cfg2;
    cfg2.inertia_B_kg_m2 = Eigen::Vector3d(0.01, 0.03, 0.04).asDiagonal();
    TruthPropagator tp2(dyn, s0, cfg2, nullptr);
    const Quat q = quat_normalize(Quat(0.9, 0.2, 0.3, -0.1));
    const Eigen::Vector3d tau = tp2.torque_B(0.0, q, s0.r_N_m);
    const Eigen::Vector3d ref = gravity_gradient_torque(
        cfg2.gravity_gradient_mu_m3_s2, dcm_from_quat(q) * s0.r_N_m, cfg2.inertia_B_kg_m2);
    assert_true((tau - ref).norm() <= 1e-15 * ref.norm() + 1e-30);
    assert_true(ref.norm() > 0.0);
}

// A piecewise-constant dipole within one step (coils switching off at
// different times): step_pieces integrates each piece. One piece is exactly
// step(); a dipole on for 37 ms of a 100 ms step, spinning at 15 deg/s,
// matches a 0.1 ms reference with the switch on a step boundary far better
// than holding the step's mean dipole does.
void test_truth_dipole_pieces(void **)
{
    OrbitDynamics dyn(kEpoch, stand_in());
    dyn.add(std::make_unique<PointMassGravity>(kGm));
    const OrbitVector x0 = iss_like();
    TruthState s0;
    s0.r_N_m = x0.head<3>();
    s0.v_N_m_s = x0.tail<3>();
    s0.omega_BN_B_rad_s = Eigen::Vector3d(0.2, -0.1, 0.15);
    AttitudeConfig cfg;
    cfg.gravity_gradient = false;
    cfg.inertia_B_kg_m2 = Eigen::Vector3d(0.006512, 0.006512, 0.003333).asDiagonal();
    const auto field = std::make_shared<ConstantField>(Eigen::Vector3d(2e-5, -1e-5, 3e-5));
    const Eigen::Vector3d m(0.2, -0.1, 0.15);
    // One piece == step().
    TruthPropagator a(dyn, s0, cfg, field), b(dyn, s0, cfg, field);
    a.set_dipole_B(m);
    a.step(0.1);
    b.step_pieces(0.1, {{0.1, m}});
    assert_true((a.state().omega_BN_B_rad_s - b.state().omega_BN_B_rad_s).norm() == 0.0);
    assert_true((a.state().q_BN - b.state().q_BN).norm() == 0.0);
    // Pieces (37 ms with m, 63 ms without) against the fine reference.
    TruthPropagator pw(dyn, s0, cfg, field), mean(dyn, s0, cfg, field), ref(dyn, s0, cfg, field);
    pw.step_pieces(0.1, {{0.037, m}, {0.063, Eigen::Vector3d::Zero()}});
    mean.set_dipole_B(0.37 * m);
    mean.step(0.1);
    for (int k = 0; k < 1000; ++k) {
        ref.set_dipole_B(k < 370 ? m : Eigen::Vector3d::Zero());
        ref.step(1e-4);
    }
    const Eigen::Vector3d w_ref = ref.state().omega_BN_B_rad_s;
    const double e_pw = (pw.state().omega_BN_B_rad_s - w_ref).norm();
    const double e_mean = (mean.state().omega_BN_B_rad_s - w_ref).norm();
    const double dw = (w_ref - s0.omega_BN_B_rad_s).norm();
    std::printf("dipole on 37 of 100 ms: rate change %.3e rad/s; error pieces %.3e, step-mean "
                "dipole %.3e rad/s\n",
                dw, e_pw, e_mean);
    assert_true(std::abs(pw.time_s() - 0.1) < 1e-15);
    assert_true(e_pw < 1e-6 * dw);
    assert_true(e_pw < 1e-2 * e_mean);
    assert_true((pw.state().q_BN - ref.state().q_BN).norm() < 1e-12);
    // Refused pieces.
    int thrown = 0;
    const std::vector<std::vector<TruthPropagator::DipolePiece>> bad = {
        {},
        {{0.05, m}},
        {{0.1, m}, {0.0, m}},
        {{-0.1, m}, {0.2, m}},
        {{0.1, Eigen::Vector3d(NAN, 0, 0)}}};
    for (const auto &p : bad) {
        try {
            pw.step_pieces(0.1, p);
        } catch (const std::invalid_argument &) {
            ++thrown;
        }
    }
    assert_int_equal(thrown, static_cast<int>(bad.size()));
    assert_true(std::abs(pw.time_s() - 0.1) < 1e-15); // nothing stepped
}

void test_bad_input(void **)
{
    int thrown = 0;
    try {
        OrbitDynamics dyn(kEpoch, nullptr);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    OrbitDynamics dyn(kEpoch, stand_in());
    try {
        dyn.derivative(0.0, iss_like()); // no model
    } catch (const std::logic_error &) {
        ++thrown;
    }
    dyn.add(std::make_unique<PointMassGravity>(kGm));
    try {
        OrbitPropagator p(dyn, OrbitVector::Zero());
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    TruthState s0;
    s0.r_N_m = iss_like().head<3>();
    s0.v_N_m_s = iss_like().tail<3>();
    AttitudeConfig cfg;
    cfg.inertia_B_kg_m2 =
        Eigen::Vector3d(1.0, 1.0, 3.0).asDiagonal(); // violates the triangle inequality
    try {
        TruthPropagator tp(dyn, s0, cfg, nullptr);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    AttitudeConfig ok;
    TruthPropagator tp(dyn, s0, ok, nullptr);
    try {
        tp.step(0.0);
    } catch (const std::invalid_argument &) {
        ++thrown;
    }
    assert_int_equal(thrown, 5);
}

} // namespace

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_body_one_day),
        cmocka_unit_test(test_dense_output_matches),
        cmocka_unit_test(test_j2),
        cmocka_unit_test(test_truth_torque_free),
        cmocka_unit_test(test_truth_magnetic_and_gradient),
        cmocka_unit_test(test_truth_dipole_pieces),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
