// The gyro model (gyro.hpp, docs/models/sensors.md).
#include "adcs_sim/sensors/gyro.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sensor_stages.hpp"

namespace adcs::sim
{

double gyro_range_dps(GyroRange r)
{
    switch (r) {
    case GyroRange::dps2000:
        return 2000.0;
    case GyroRange::dps1000:
        return 1000.0;
    case GyroRange::dps500:
        return 500.0;
    case GyroRange::dps250:
        return 250.0;
    case GyroRange::dps125:
        return 125.0;
    }
    throw std::invalid_argument("gyro range: unknown value");
}

double gyro_lsb_per_dps(GyroRange r)
{
    // BMX160 datasheet, gyroscope sensitivity per range (16-bit output).
    switch (r) {
    case GyroRange::dps2000:
        return 16.4;
    case GyroRange::dps1000:
        return 32.8;
    case GyroRange::dps500:
        return 65.6;
    case GyroRange::dps250:
        return 131.2;
    case GyroRange::dps125:
        return 262.4;
    }
    throw std::invalid_argument("gyro range: unknown value");
}

void validate(const GyroConfig &g)
{
    if (!finite_nonneg(g.arw_rad_s_sqrt_hz) || !finite_nonneg(g.bias_rw_rad_s_sqrt_s)) {
        sensor_config_error("gyro.arw_rad_s_sqrt_hz and gyro.bias_rw_rad_s_sqrt_s must be >= 0");
    }
    if (!g.bias0_rad_s.allFinite() || !g.scale_error.allFinite() || !g.misalignment.allFinite()) {
        sensor_config_error("gyro bias0, scale_error and misalignment must be finite");
    }
    if (g.misalignment.diagonal().cwiseAbs().maxCoeff() != 0.0) {
        sensor_config_error(
            "gyro.misalignment must have a zero diagonal (scale errors go in scale_error)");
    }
    if (!(g.scale_error.cwiseAbs().maxCoeff() < 0.5) ||
        !(g.misalignment.cwiseAbs().maxCoeff() < 0.5)) {
        sensor_config_error("gyro.scale_error and gyro.misalignment must be small (< 0.5)");
    }
    check_faults(g.faults, "gyro");
}

GyroOutput GyroOutput::bmx160(GyroRange r, bool quantise)
{
    GyroOutput o;
    o.quantise = quantise;
    o.lsb_rad_s = kSensorDeg / gyro_lsb_per_dps(r);
    o.code_min = -32768.0;
    o.code_max = 32767.0;
    o.range_rad_s = 32768.0 * o.lsb_rad_s; // 16-bit signed output
    return o;
}

GyroOutput GyroOutput::unlimited(double lsb_rad_s)
{
    constexpr double kInf = std::numeric_limits<double>::infinity();
    GyroOutput o;
    o.quantise = lsb_rad_s > 0.0;
    o.lsb_rad_s = lsb_rad_s;
    o.code_min = -kInf;
    o.code_max = kInf;
    o.range_rad_s = kInf;
    return o;
}

Gyro::Gyro(const GyroConfig &config, Streams streams)
    : Gyro(config, streams, GyroOutput::bmx160(config.range, config.quantise))
{
}

Gyro::Gyro(const GyroConfig &config, Streams streams, const GyroOutput &output)
    : cfg_(config), out_(output),
      m_(Eigen::Matrix3d::Identity() + Eigen::Matrix3d(config.scale_error.asDiagonal()) +
         config.misalignment),
      noise_(streams.noise), walk_(streams.walk),
      faults_(config.faults, streams.spike, streams.spike_u), bias_(config.bias0_rad_s)
{
}

Eigen::Vector3d Gyro::bias(const Eigen::Vector3d &truth_bias_rad_s, double t_s, double dt_s)
{
    if (cfg_.use_truth_bias) {
        bias_ = truth_bias_rad_s;
    } else if (!first_ && cfg_.bias_rw_rad_s_sqrt_s > 0.0) {
        // Exact discretisation of beta' = w: beta += sigma sqrt(dt) n.
        bias_ += walk_.vec3(cfg_.bias_rw_rad_s_sqrt_s * std::sqrt(dt_s));
    }
    return bias_ + faults_.bias_jump(t_s);
}

Eigen::Vector3d Gyro::errors(const Eigen::Vector3d &omega_B_rad_s,
                             const Eigen::Vector3d &bias_rad_s, double dt_s)
{
    const double sigma = cfg_.arw_rad_s_sqrt_hz / std::sqrt(dt_s);
    return m_ * omega_B_rad_s + bias_rad_s + noise_.vec3(sigma);
}

bool Gyro::saturate_quantise(Eigen::Vector3d &w) const
{
    bool saturated = false;
    for (int i = 0; i < 3; ++i) {
        if (std::isnan(w[i])) {
            continue;
        }
        if (out_.quantise) {
            const double code =
                std::clamp(std::round(w[i] / out_.lsb_rad_s), out_.code_min, out_.code_max);
            saturated = saturated || code <= out_.code_min || code >= out_.code_max;
            w[i] = code * out_.lsb_rad_s;
        } else {
            saturated = saturated || std::fabs(w[i]) >= out_.range_rad_s;
            w[i] = std::clamp(w[i], -out_.range_rad_s, out_.range_rad_s);
        }
    }
    return saturated;
}

bool Gyro::apply_faults(double t_s, Eigen::Vector3d &w)
{
    const Eigen::Vector3d previous = first_ ? w : last_;
    const bool ok = faults_.apply(t_s, previous, w);
    last_ = w;
    first_ = false;
    return ok;
}

Gyro::Reading Gyro::sample(const Eigen::Vector3d &omega_B_rad_s,
                           const Eigen::Vector3d &truth_bias_rad_s, double t_s, double dt_s)
{
    Reading r;
    r.bias_rad_s = bias(truth_bias_rad_s, t_s, dt_s);
    r.sensed_rad_s = errors(omega_B_rad_s, r.bias_rad_s, dt_s);
    r.saturated = saturate_quantise(r.sensed_rad_s);
    r.valid = apply_faults(t_s, r.sensed_rad_s);
    return r;
}

} // namespace adcs::sim
