// The magnetometer model (magnetometer.hpp, docs/models/sensors.md).
#include "adcs_sim/sensors/magnetometer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "sensor_stages.hpp"

namespace adcs::sim
{

Eigen::Matrix3d MagnetometerConfig::distortion() const
{
    // Springmann & Cutler 2012, eq. 9 (Foster & Elkaim 2008).
    Eigen::Matrix3d t;
    t << a, 0.0, 0.0,                                      //
        b * std::sin(rho_rad), b * std::cos(rho_rad), 0.0, //
        c * std::sin(lambda_rad), c * std::sin(phi_rad) * std::cos(lambda_rad),
        c * std::cos(phi_rad) * std::cos(lambda_rad);
    return t;
}

void validate(const MagnetometerConfig &m)
{
    if (!(m.a > 0.0 && m.b > 0.0 && m.c > 0.0) || !std::isfinite(m.a + m.b + m.c)) {
        sensor_config_error("mag.a, mag.b, mag.c must be finite and > 0");
    }
    for (double ang : {m.rho_rad, m.phi_rad, m.lambda_rad}) {
        if (!(std::fabs(ang) < 0.25 * kSensorPi)) {
            sensor_config_error("mag non-orthogonality angles must be within +-45 deg");
        }
    }
    if (!m.bias_nT.allFinite() || !m.coil_bias_nT_per_A.allFinite()) {
        sensor_config_error("mag.bias_nT and mag.coil_bias_nT_per_A must be finite");
    }
    if (!finite_nonneg(m.noise_nT) || !finite_nonneg(m.lsb_nT)) {
        sensor_config_error("mag.noise_nT and mag.lsb_nT must be >= 0");
    }
    if (!(m.range_nT.minCoeff() > 0.0) || !m.range_nT.allFinite()) {
        sensor_config_error("mag.range_nT must be > 0 on every axis");
    }
    check_faults(m.faults, "mag");
}

Magnetometer::Magnetometer(const MagnetometerConfig &config, Streams streams)
    : cfg_(config), t_(config.distortion()), noise_(streams.noise),
      faults_(config.faults, streams.spike, streams.spike_u)
{
}

Eigen::Vector3d Magnetometer::errors(const Eigen::Vector3d &b_B_nT,
                                     const Eigen::Vector3d &coil_current_A, double t_s,
                                     const std::optional<Eigen::Vector3d> &interference_nT,
                                     Eigen::Vector3d &bias_nT)
{
    // Springmann & Cutler 2012, eq. 9.
    bias_nT = cfg_.bias_nT + cfg_.coil_bias_nT_per_A * coil_current_A + faults_.bias_jump(t_s);
    Eigen::Vector3d m = t_ * b_B_nT + bias_nT + noise_.vec3(cfg_.noise_nT);
    if (interference_nT) {
        m += *interference_nT;
    }
    return m;
}

bool Magnetometer::saturate_quantise(Eigen::Vector3d &m) const
{
    bool saturated = false;
    for (int i = 0; i < 3; ++i) {
        m[i] = quantise_clamped(m[i], cfg_.lsb_nT, cfg_.range_nT[i], saturated);
    }
    return saturated;
}

bool Magnetometer::apply_faults(double t_s, Eigen::Vector3d &m)
{
    const Eigen::Vector3d previous = first_ ? m : last_;
    const bool ok = faults_.apply(t_s, previous, m);
    last_ = m;
    first_ = false;
    return ok;
}

Magnetometer::Reading Magnetometer::sample(const Eigen::Vector3d &b_B_nT,
                                           const Eigen::Vector3d &coil_current_A, double t_s,
                                           const std::optional<Eigen::Vector3d> &interference_nT)
{
    Reading r;
    r.sensed_nT = errors(b_B_nT, coil_current_A, t_s, interference_nT, r.bias_nT);
    r.saturated = saturate_quantise(r.sensed_nT);
    r.valid = apply_faults(t_s, r.sensed_nT);
    return r;
}

} // namespace adcs::sim
