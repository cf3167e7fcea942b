// Quaternions, rigid-body dynamics and attitude torques (attitude.hpp).
#include "adcs_sim/dynamics/attitude.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace adcs::sim
{

Quat quat_multiply(const Quat &p, const Quat &q)
{
    const double pw = p(0), qw = q(0);
    const Eigen::Vector3d pv = p.tail<3>(), qv = q.tail<3>();
    Quat r;
    r(0) = pw * qw - pv.dot(qv);
    r.tail<3>() = pw * qv + qw * pv + pv.cross(qv);
    return r;
}

Quat quat_conjugate(const Quat &q)
{
    return Quat(q(0), -q(1), -q(2), -q(3));
}

Quat quat_identity()
{
    return Quat(1.0, 0.0, 0.0, 0.0);
}

Quat quat_normalize(const Quat &q)
{
    const double n = q.norm();
    if (!(n > 0.0) || !std::isfinite(n)) {
        std::ostringstream msg;
        msg << "quat_normalize: quaternion [" << q.transpose() << "] has zero or non-finite norm";
        throw std::invalid_argument(msg.str());
    }
    return (q(0) < 0.0 ? -q : q) / n;
}

Quat quat_from_axis_angle(const Eigen::Vector3d &axis, double angle_rad)
{
    const double n = axis.norm();
    if (!(n > 0.0) || !std::isfinite(n) || !std::isfinite(angle_rad)) {
        throw std::invalid_argument(
            "quat_from_axis_angle: axis must be non-zero and finite, angle finite");
    }
    Quat q;
    q(0) = std::cos(0.5 * angle_rad);
    q.tail<3>() = std::sin(0.5 * angle_rad) * axis / n;
    return q;
}

Eigen::Matrix3d dcm_from_quat(const Quat &q_in)
{
    const Quat q = q_in / q_in.norm();
    const double w = q(0), x = q(1), y = q(2), z = q(3);
    /* The Hamilton rotation matrix: R(q) v = vector part of q (x) [0, v] (x) q*
       (Sola 2017, eq. 115; the transpose of Markley & Crassidis' A(q)). */
    Eigen::Matrix3d r;
    r << 1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y), //
        2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),  //
        2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y);
    return r;
}

Quat quat_from_dcm(const Eigen::Matrix3d &r)
{
    if (!r.allFinite() || (r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        std::abs(r.determinant() - 1.0) > 1e-6) {
        throw std::invalid_argument(
            "quat_from_dcm: matrix is not a proper rotation (orthonormality or det off by > 1e-6)");
    }
    /* Shepperd's method: pick the largest of 4 w^2, 4 x^2, 4 y^2, 4 z^2 for conditioning
       (Markley & Crassidis 2014, sec. 2.9.3), written for A = R^T, their attitude matrix:
       A01 - A10 = 4 w z, A20 - A02 = 4 w y, A12 - A21 = 4 w x. */
    const Eigen::Matrix3d a = r.transpose();
    const double tr = a.trace();
    Quat q;
    if (tr >= a(0, 0) && tr >= a(1, 1) && tr >= a(2, 2)) {
        const double s = 2.0 * std::sqrt(1.0 + tr); // 4 w
        q << 0.25 * s, (a(1, 2) - a(2, 1)) / s, (a(2, 0) - a(0, 2)) / s, (a(0, 1) - a(1, 0)) / s;
    } else if (a(0, 0) >= a(1, 1) && a(0, 0) >= a(2, 2)) {
        const double s = 2.0 * std::sqrt(1.0 + a(0, 0) - a(1, 1) - a(2, 2)); // 4 x
        q << (a(1, 2) - a(2, 1)) / s, 0.25 * s, (a(0, 1) + a(1, 0)) / s, (a(0, 2) + a(2, 0)) / s;
    } else if (a(1, 1) >= a(2, 2)) {
        const double s = 2.0 * std::sqrt(1.0 - a(0, 0) + a(1, 1) - a(2, 2)); // 4 y
        q << (a(2, 0) - a(0, 2)) / s, (a(0, 1) + a(1, 0)) / s, 0.25 * s, (a(1, 2) + a(2, 1)) / s;
    } else {
        const double s = 2.0 * std::sqrt(1.0 - a(0, 0) - a(1, 1) + a(2, 2)); // 4 z
        q << (a(0, 1) - a(1, 0)) / s, (a(0, 2) + a(2, 0)) / s, (a(1, 2) + a(2, 1)) / s, 0.25 * s;
    }
    return quat_normalize(q);
}

Eigen::Vector3d quat_rotate(const Quat &q_BN, const Eigen::Vector3d &v_N)
{
    return dcm_from_quat(q_BN) * v_N;
}

Quat quat_derivative(const Quat &q_BN, const Eigen::Vector3d &w)
{
    /* q' = -1/2 [0, w] (x) q, written out (attitude.hpp derives it) */
    const double qw = q_BN(0);
    const Eigen::Vector3d qv = q_BN.tail<3>();
    Quat d;
    d(0) = 0.5 * w.dot(qv);
    d.tail<3>() = -0.5 * (qw * w + w.cross(qv));
    return d;
}

double quat_angle_between(const Quat &a, const Quat &b)
{
    const Quat d = quat_multiply(quat_conjugate(a / a.norm()), b / b.norm());
    return 2.0 * std::atan2(d.tail<3>().norm(), std::abs(d(0)));
}

Eigen::Vector3d omega_derivative(const Eigen::Matrix3d &j, const Eigen::Matrix3d &j_inv,
                                 const Eigen::Vector3d &w, const Eigen::Vector3d &tau)
{
    return j_inv * (tau - w.cross(j * w));
}

Eigen::Vector3d magnetic_torque(const Eigen::Vector3d &m, const Eigen::Vector3d &b)
{
    return m.cross(b);
}

Eigen::Vector3d gravity_gradient_torque(double mu, const Eigen::Vector3d &r_B,
                                        const Eigen::Matrix3d &j)
{
    const double rn2 = r_B.squaredNorm();
    if (!(rn2 > 0.0) || !std::isfinite(rn2)) {
        throw std::invalid_argument("gravity_gradient_torque: position is zero or not finite");
    }
    const double rn = std::sqrt(rn2);
    return (3.0 * mu / (rn2 * rn2 * rn)) * r_B.cross(j * r_B);
}

Eigen::Vector3d angular_momentum_N(const Quat &q_BN, const Eigen::Matrix3d &j,
                                   const Eigen::Vector3d &w)
{
    return dcm_from_quat(q_BN).transpose() * (j * w);
}

double rotational_energy(const Eigen::Matrix3d &j, const Eigen::Vector3d &w)
{
    return 0.5 * w.dot(j * w);
}

TruthVector to_vector(const TruthState &s)
{
    TruthVector x;
    x << s.r_N_m, s.v_N_m_s, s.q_BN, s.omega_BN_B_rad_s, s.gyro_bias_B_rad_s;
    return x;
}

TruthState from_vector(const TruthVector &x)
{
    TruthState s;
    s.r_N_m = x.segment<3>(0);
    s.v_N_m_s = x.segment<3>(3);
    s.q_BN = x.segment<4>(6);
    s.omega_BN_B_rad_s = x.segment<3>(10);
    s.gyro_bias_B_rad_s = x.segment<3>(13);
    return s;
}

GyroBiasWalk::GyroBiasWalk(double sigma, std::uint64_t seed) : sigma_(sigma), noise_(seed)
{
    if (!(sigma >= 0.0) || !std::isfinite(sigma)) {
        throw std::invalid_argument("GyroBiasWalk: sigma must be >= 0 and finite");
    }
}

Eigen::Vector3d GyroBiasWalk::step(const Eigen::Vector3d &bias, double dt_s)
{
    if (!(dt_s >= 0.0) || !std::isfinite(dt_s)) {
        throw std::invalid_argument("GyroBiasWalk::step: dt must be >= 0 and finite");
    }
    if (sigma_ == 0.0 || dt_s == 0.0) {
        return bias;
    }
    return bias + noise_.vec3(sigma_ * std::sqrt(dt_s));
}

} // namespace adcs::sim
