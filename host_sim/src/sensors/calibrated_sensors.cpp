// Calibrated-sensor readings: a configuration of the sensor models;
// calibrated_sensors.hpp.
#include "adcs_sim/sensors/calibrated_sensors.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "sensor_packet.hpp"
#include "sensor_stages.hpp"

namespace adcs::sim
{
namespace
{

constexpr double kDeg = kSensorDeg;
constexpr double kInf = std::numeric_limits<double>::infinity();

const CalibratedSensorConfig &validated(const CalibratedSensorConfig &c)
{
    validate(c);
    return c;
}

// The streams this configuration does not draw from (no faults, no bias walk,
// no outages) are seeded 0: their numbers below stay those of the original
// calibrated sensors, derive_seed(seed, 1..5).
GyroConfig gyro_config(const CalibratedSensorConfig &c)
{
    GyroConfig g;
    g.arw_rad_s_sqrt_hz = c.gyro_arw_deg_s_sqrt_hz * kDeg;
    g.use_truth_bias = true; // the world's bias walk (derive_seed(seed, 0))
    return g;
}

MagnetometerConfig mag_config(const CalibratedSensorConfig &c)
{
    MagnetometerConfig m;
    m.a = c.mag_scale[0];
    m.b = c.mag_scale[1];
    m.c = c.mag_scale[2];
    m.bias_nT = c.mag_bias_nT;
    m.noise_nT = c.mag_noise_nT;
    m.range_nT = Eigen::Vector3d::Constant(kInf);
    m.lsb_nT = c.mag_lsb_nT;
    return m;
}

PhotodiodeConfig diode_config(const CalibratedSensorConfig &c)
{
    PhotodiodeConfig d;
    d.diodes = PhotodiodeConfig::pycubed_faces();
    for (std::size_t j = 0; j < d.diodes.size(); ++j) {
        d.diodes[j].scale_uA = c.diode_scale[j];
    }
    d.noise_rel = c.diode_noise_rel;
    d.noise_relative_to_scale = false; // a fraction of full scale, 1 uA
    d.dark_noise = true;
    d.full_scale_uA = kInf;
    d.sun_distance_scaling = false;
    d.albedo = false;
    return d;
}

// The six face normals +X, -X, +Y, -Y, +Z, -Z, each tilted by diode_tilt_deg
// in a direction drawn from stream 5 when the tilt is not zero.
std::vector<Eigen::Vector3d> diode_normals(const CalibratedSensorConfig &c, std::uint64_t seed)
{
    NormalStream tilt(derive_seed(seed, 5));
    std::vector<Eigen::Vector3d> normals;
    for (int j = 0; j < 6; ++j) {
        Eigen::Vector3d n = Eigen::Vector3d::Zero();
        n[j / 2] = (j % 2 == 0) ? 1.0 : -1.0;
        if (c.diode_tilt_deg > 0.0) {
            Eigen::Vector3d d = tilt.vec3(1.0);
            d -= d.dot(n) * n;
            n = (n * std::cos(c.diode_tilt_deg * kDeg) +
                 d.normalized() * std::sin(c.diode_tilt_deg * kDeg))
                    .normalized();
        }
        normals.push_back(n);
    }
    return normals;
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
    : cfg_(validated(config)), gyro_(gyro_config(cfg_), {derive_seed(seed, 1), 0, 0, 0},
                                     GyroOutput::unlimited(cfg_.gyro_lsb_deg_s * kDeg)),
      mag_(mag_config(cfg_), {derive_seed(seed, 2), 0, 0}),
      diodes_(diode_config(cfg_), diode_normals(cfg_, seed), {derive_seed(seed, 3), 0, 0}),
      gps_(GpsConfig{true, cfg_.gps_noise_m, 0.0, 60.0, {}}, {derive_seed(seed, 4), 0, 0, 0})
{
}

adcs_sensor_packet_t CalibratedSensors::sample(const WorldSample &w, double dt_s, bool coils_on,
                                               const Eigen::Vector3d &coil_dipole_B_Am2)
{
    // No faults in this configuration: the run time the fault stage sees is
    // immaterial.
    constexpr double kRunTime_s = 0.0;
    adcs_sensor_packet_t p{};
    p.t_us = w.t_utc_us;
    pack_gyro(true, gyro_.sample(w.x.omega_BN_B_rad_s, w.x.gyro_bias_B_rad_s, kRunTime_s, dt_s), p);
    std::optional<Eigen::Vector3d> coil_nT;
    if (coils_on) {
        coil_nT = cfg_.coil_coupling_nT_per_Am2 * coil_dipole_B_Am2;
    }
    pack_mag(true, mag_.sample(w.b_B_nT, Eigen::Vector3d::Zero(), kRunTime_s, coil_nT), p);
    DiodeIllumination ill;
    ill.sun_B = w.sun_B;
    ill.shadow_fraction = w.shadow;
    pack_diodes(true, diodes_.sample(ill, kRunTime_s), diodes_.count(), p);
    pack_gps(true, gps_.sample(w.r_E_m, kRunTime_s, dt_s), p);
    p.coil_on = coils_on;
    return p;
}

} // namespace adcs::sim
