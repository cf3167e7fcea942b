// Attitude of the simulator: the project's one set of quaternion utilities,
// rigid-body dynamics, the attitude torques, and the truth state with the
// gyro-bias random walk.
//
// Quaternion convention (DESIGN.md, written once here and tested once in
// tests/sim/test_attitude.cpp):
//   - scalar first, q = [w, x, y, z] = [cos(phi/2), sin(phi/2) e];
//   - Hamilton product: (p (x) q) = [pw qw - pv.qv, pw qv + qw pv + pv x qv];
//   - q_BN takes vectors from N into B: v_B = R(q_BN) v_N with
//       [0, v_B] = q_BN (x) [0, v_N] (x) q_BN^*,
//     so R(q) = dcm_from_quat(q) is the Hamilton rotation matrix of q (Sola
//     2017, "Quaternion kinematics for the error-state Kalman filter",
//     eq. 115), the transpose of the attitude matrix A(q) of Markley &
//     Crassidis (2014), sec. 2.9.3, whose product is Shuster's. The firmware
//     (firmware/math/att_math.h) uses the same convention in float32;
//     tests/sim/test_attitude.cpp checks the two against each other;
//   - composition: q_CN = q_CB (x) q_BN  (R(q_CN) = R(q_CB) R(q_BN)), in the
//     same order as the direction cosine matrices;
//   - kinematics: q_BN' = -1/2 [0, omega_BN_B] (x) q_BN. Derivation: over dt
//     the body frame turns by dphi = omega_BN_B dt about its own axes, so
//     dcm_BN(t + dt) = (I - [dphi x]) dcm_BN(t) (Markley & Crassidis 2014,
//     sec. 3.1: dcm_BN' = -[omega_BN_B x] dcm_BN); since R(dq) = I + [2 dq_v x]
//     for a small dq = [1, dq_v] and R(p (x) q) = R(p) R(q), the step is
//     q_BN(t + dt) = [1, -dphi / 2] (x) q_BN(t).
//
// Rigid body: J omega' = tau - omega x J omega (Euler's equation, Markley &
// Crassidis 2014, sec. 3.3), full inertia tensor, omega = omega_BN_B.
#pragma once

#include <Eigen/Dense>
#include <cstdint>

#include "adcs_sim/random.hpp"

namespace adcs::sim
{

using Quat = Eigen::Vector4d; // [w, x, y, z], scalar first

// Hamilton product p (x) q.
Quat quat_multiply(const Quat &p, const Quat &q);
Quat quat_conjugate(const Quat &q);
// Unit quaternion with w >= 0 (the same rotation). Throws
// std::invalid_argument if |q| is zero or not finite.
Quat quat_normalize(const Quat &q);
Quat quat_identity();
// Rotation of angle_rad about the unit axis (normalised here; throws on a
// zero axis): R(q) turns a vector by angle_rad about axis. As q_BN, B is N
// turned by -angle_rad about axis (a vector fixed in N appears turned by
// +angle_rad in B's coordinates).
Quat quat_from_axis_angle(const Eigen::Vector3d &axis, double angle_rad);
// R(q_BN): v_B = R v_N (q normalised first).
Eigen::Matrix3d dcm_from_quat(const Quat &q_BN);
// Inverse of dcm_from_quat (Shepperd's method, Markley & Crassidis 2014,
// sec. 2.9.3); throws if dcm is not a rotation to 1e-6.
Quat quat_from_dcm(const Eigen::Matrix3d &dcm_BN);
// v_B = R(q_BN) v_N.
Eigen::Vector3d quat_rotate(const Quat &q_BN, const Eigen::Vector3d &v_N);
// q' = -1/2 [0, omega_BN_B] (x) q.
Quat quat_derivative(const Quat &q_BN, const Eigen::Vector3d &omega_BN_B_rad_s);
// Rotation angle between two attitudes, 0..pi [rad].
double quat_angle_between(const Quat &a, const Quat &b);

// Mass properties of the spacecraft.
struct RigidBody {
    Eigen::Matrix3d inertia_B_kg_m2 =
        Eigen::Matrix3d::Identity(); // [kg m^2] about the centre of mass, body axes
};

// Euler's equation: omega' = J^-1 (tau - omega x J omega). j_inv is J^-1
// (pass it precomputed: it is constant).
Eigen::Vector3d omega_derivative(const Eigen::Matrix3d &inertia_B_kg_m2,
                                 const Eigen::Matrix3d &inertia_inv_B,
                                 const Eigen::Vector3d &omega_BN_B_rad_s,
                                 const Eigen::Vector3d &torque_B_N_m);

// Torque of a magnetic dipole m in the field b, both in B: tau = m x b.
// m in [A m^2], b in [T] (not nT), result [N m].
Eigen::Vector3d magnetic_torque(const Eigen::Vector3d &dipole_B_Am2, const Eigen::Vector3d &b_B_T);

// Gravity-gradient torque tau = 3 mu / |r|^5 (r_B x J r_B), r_B the position
// of the spacecraft from the Earth's centre expressed in B (Markley &
// Crassidis 2014, sec. 3.3.6.1). mu in [m^3/s^2]; throws if r_B is zero.
Eigen::Vector3d gravity_gradient_torque(double mu_m3_s2, const Eigen::Vector3d &r_B_m,
                                        const Eigen::Matrix3d &inertia_B_kg_m2);

// Angular momentum in N: H_N = R(q_BN)^T J omega [kg m^2/s]; kinetic energy
// 1/2 omega.J omega [J].
Eigen::Vector3d angular_momentum_N(const Quat &q_BN, const Eigen::Matrix3d &inertia_B_kg_m2,
                                   const Eigen::Vector3d &omega_BN_B_rad_s);
double rotational_energy(const Eigen::Matrix3d &inertia_B_kg_m2,
                         const Eigen::Vector3d &omega_BN_B_rad_s);

// The truth state of one spacecraft.
// Packed order (to_vector/from_vector): [r_N (3), v_N (3), q_BN (4), omega_BN_B (3), gyro_bias_B
// (3)].
struct TruthState {
    Eigen::Vector3d r_N_m = Eigen::Vector3d::Zero();             // [m] position, GCRF
    Eigen::Vector3d v_N_m_s = Eigen::Vector3d::Zero();           // [m/s] velocity, GCRF
    Quat q_BN = Quat(1.0, 0.0, 0.0, 0.0);                        // [-] attitude, N -> B
    Eigen::Vector3d omega_BN_B_rad_s = Eigen::Vector3d::Zero();  // [rad/s] body rate w.r.t. N, in B
    Eigen::Vector3d gyro_bias_B_rad_s = Eigen::Vector3d::Zero(); // [rad/s] true gyro bias, in B
};
using TruthVector = Eigen::Matrix<double, 16, 1>;
TruthVector to_vector(const TruthState &s);
TruthState from_vector(const TruthVector &x);

// Gyro bias random walk beta' = eta, eta white with spectral density
// sigma^2 per axis [(rad/s)^2 / s]. Exact discretisation over dt:
// beta(t + dt) = beta(t) + sigma sqrt(dt) n, n ~ N(0, I).
//
// The deviates come from its own NormalStream (random.hpp, which states the
// seed policy). sigma = 0 makes the walk deterministic (the generator is not
// even drawn from).
class GyroBiasWalk
{
  public:
    // sigma_rad_s_sqrt_s >= 0 [rad/s/sqrt(s)]; throws std::invalid_argument otherwise.
    GyroBiasWalk(double sigma_rad_s_sqrt_s, std::uint64_t seed);
    // Advance beta by dt_s >= 0 (throws on negative dt).
    Eigen::Vector3d step(const Eigen::Vector3d &bias_B_rad_s, double dt_s);
    double sigma() const { return sigma_; }

  private:
    double sigma_;
    NormalStream noise_;
};

} // namespace adcs::sim
