// Calibrated-sensor readings; calibrated_sensors.hpp.
#include "adcs_sim/sensors/calibrated_sensors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace adcs::sim
{
namespace
{

constexpr double kDeg = 3.14159265358979323846 / 180.0;

double quantise(double v, double lsb)
{
    return lsb > 0.0 ? std::round(v / lsb) * lsb : v;
}

} // namespace

void validate(const CalibratedSensorConfig &c)
{
    for (double v : {c.gyro_arw_deg_s_sqrt_hz, c.gyro_lsb_deg_s, c.mag_noise_nT, c.mag_lsb_nT,
                     c.diode_noise_rel, c.gps_noise_m}) {
        if (!(v >= 0.0) || !std::isfinite(v)) {
            throw std::invalid_argument(
                "calibrated sensors: noise figures must be finite and >= 0");
        }
    }
    if (!(c.mag_scale.minCoeff() > 0.0) || !c.mag_scale.allFinite() || !c.mag_bias_nT.allFinite()) {
        throw std::invalid_argument(
            "calibrated sensors: mag_scale must be > 0 and mag_bias_nT finite");
    }
    for (double d : c.diode_scale) {
        if (!(d > 0.0) || !std::isfinite(d)) {
            throw std::invalid_argument("calibrated sensors: diode_scale must be > 0");
        }
    }
    if (!(c.diode_tilt_deg >= 0.0 && c.diode_tilt_deg < 45.0)) {
        throw std::invalid_argument("calibrated sensors: diode_tilt_deg must be in [0, 45) deg");
    }
    if (!(c.coil_coupling_nT_per_Am2 >= 0.0) || !std::isfinite(c.coil_coupling_nT_per_Am2)) {
        throw std::invalid_argument("calibrated sensors: coil_coupling_nT_per_Am2 must be >= 0");
    }
}

CalibratedSensors::CalibratedSensors(const CalibratedSensorConfig &config, std::uint64_t seed)
    : cfg_(config), gyro_(derive_seed(seed, 1)), mag_(derive_seed(seed, 2)),
      diode_(derive_seed(seed, 3)), gps_(derive_seed(seed, 4))
{
    validate(cfg_);
    // Photodiode normals: the six faces, tilted when diode_tilt_deg > 0.
    NormalStream tilt(derive_seed(seed, 5));
    for (int j = 0; j < 6; ++j) {
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[j / 2] = (j % 2 == 0) ? 1.0 : -1.0;
        if (cfg_.diode_tilt_deg > 0.0) {
            Eigen::Vector3d d = tilt.vec3(1.0);
            d -= d.dot(n) * n;
            n = (n * std::cos(cfg_.diode_tilt_deg * kDeg) +
                 d.normalized() * std::sin(cfg_.diode_tilt_deg * kDeg))
                    .normalized();
        }
        diode_n_B_[static_cast<std::size_t>(j)] = n;
    }
}

adcs_sensor_packet_t CalibratedSensors::sample(const WorldSample &w, double dt_s, bool coils_on,
                                               const Eigen::Vector3d &coil_dipole_B_Am2)
{
    // Discrete white noise of a rate sensor sampled at dt: sigma = N / sqrt(dt).
    const double gyro_sigma = cfg_.gyro_arw_deg_s_sqrt_hz * kDeg / std::sqrt(dt_s);
    adcs_sensor_packet_t p{};
    p.t_us = w.t_utc_us;
    const Eigen::Vector3d gyro =
        w.x.omega_BN_B_rad_s + w.x.gyro_bias_B_rad_s + gyro_.vec3(gyro_sigma);
    Eigen::Vector3d mag =
        cfg_.mag_scale.cwiseProduct(w.b_B_nT) + cfg_.mag_bias_nT + mag_.vec3(cfg_.mag_noise_nT);
    if (coils_on) {
        mag += cfg_.coil_coupling_nT_per_Am2 * coil_dipole_B_Am2;
    }
    const Eigen::Vector3d gps = w.r_E_m + gps_.vec3(cfg_.gps_noise_m);
    for (int i = 0; i < 3; ++i) {
        p.gyro_B_rad_s[i] = static_cast<float>(quantise(gyro[i], cfg_.gyro_lsb_deg_s * kDeg));
        p.mag_B_nT[i] = static_cast<float>(quantise(mag[i], cfg_.mag_lsb_nT));
        p.gps_r_E_m[i] = static_cast<float>(gps[i]);
    }
    p.n_diodes = 6u;
    for (int j = 0; j < 6; ++j) {
        const auto ju = static_cast<std::size_t>(j);
        const double n_dot_s = cfg_.diode_tilt_deg > 0.0
                                   ? diode_n_B_[ju].dot(w.sun_B)
                                   : (j % 2 == 0 ? 1.0 : -1.0) * w.sun_B[j / 2];
        const double current = cfg_.diode_scale[ju] * std::max(0.0, n_dot_s) * w.shadow +
                               diode_.next() * cfg_.diode_noise_rel;
        p.diode_current_uA[j] = static_cast<float>(std::max(0.0, current));
    }
    p.diode_valid_mask = 0x3Fu;
    p.valid = ADCS_SENSOR_VALID_MAG | ADCS_SENSOR_VALID_GYRO | ADCS_SENSOR_VALID_DIODES |
              ADCS_SENSOR_VALID_GPS;
    p.coil_on = coils_on;
    return p;
}

} // namespace adcs::sim
