// Sensor readings of *calibrated* sensors: truth plus the errors the
// estimator is designed for (white noise, gyro bias and its random walk
// from the truth state, quantisation at the BMX160's resolution, photodiode
// noise, GPS position noise), with a few optional simple uncalibrated errors
// (diagonal magnetometer scale and bias, photodiode scales and tilted
// normals, an isotropic coil coupling while the coils are on). The
// estimator evaluation (adcs-sim estimate) uses them, and the SIL runner when
// a scenario asks for sensors.model = "calibrated". The full uncalibrated
// errors (non-orthogonality, albedo, coil fields, faults) belong to the full
// sensor suite (sensors.hpp). Both are configurations of the same models
// (magnetometer.hpp, gyro.hpp, photodiodes.hpp, gps.hpp): here without
// saturation, faults, random walk or outages, the gyro quantised at
// gyro_lsb_deg_s, dark photodiodes still noisy (the reading clamped at 0),
// and the coil coupling seen by the magnetometer after its noise.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>

#include "adcs/messages.h"
#include "adcs_sim/dynamics/world.hpp"
#include "adcs_sim/random.hpp"
#include "adcs_sim/sensors/gps.hpp"
#include "adcs_sim/sensors/gyro.hpp"
#include "adcs_sim/sensors/magnetometer.hpp"
#include "adcs_sim/sensors/photodiodes.hpp"

namespace adcs::sim
{

struct CalibratedSensorConfig {
    // Gyro (BMX160 datasheet: output noise 0.007 deg/s/sqrt(Hz); range +-250 deg/s at
    // 131.2 LSB/(deg/s)).
    double gyro_arw_deg_s_sqrt_hz = 0.007; // [deg/s/sqrt(Hz)]
    double gyro_lsb_deg_s = 1.0 / 131.2;   // [deg/s] quantisation step
    // Magnetometer after calibration: white noise per axis (500 nT assumed, the
    // firmware's default tuning) and the BMX160's 0.3 uT resolution (datasheet).
    double mag_noise_nT = 500.0; // [nT] 1 sigma per axis
    double mag_lsb_nT = 300.0;   // [nT] quantisation step
    // Photodiodes: six faces +X, -X, +Y, -Y, +Z, -Z, unit scale, noise 1 % of full scale.
    double diode_noise_rel = 0.01; // [-] 1 sigma, fraction of full scale
    double gps_noise_m = 10.0;     // [m] 1 sigma per axis
    // Optional simple uncalibrated errors (all off by default). Magnetometer
    // m = diag(mag_scale) B + mag_bias; photodiode j reads
    // diode_scale[j] max(0, n_j.s) with n_j its face normal tilted by
    // diode_tilt_deg in a direction drawn from the seed (stream 5).
    Eigen::Vector3d mag_scale{1.0, 1.0, 1.0};              // [-]
    Eigen::Vector3d mag_bias_nT{0.0, 0.0, 0.0};            // [nT]
    std::array<double, 6> diode_scale{{1, 1, 1, 1, 1, 1}}; // [-] +X, -X, +Y, -Y, +Z, -Z
    double diode_tilt_deg = 0.0;                           // [deg], < 45
    // A sample taken with the coils on carries coil_coupling * dipole [nT].
    double coil_coupling_nT_per_Am2 = 2.0e4; // [nT/(A m^2)] isotropic coupling at the sensor
};

// Throws std::invalid_argument for a negative figure.
void validate(const CalibratedSensorConfig &c);

class CalibratedSensors
{
  public:
    // Streams derive_seed(seed, 1..4): gyro, magnetometer, photodiodes, GPS
    // (stream 0 is the world's gyro-bias walk).
    CalibratedSensors(const CalibratedSensorConfig &config, std::uint64_t seed);
    // The packet of one step of dt_s at the world sample w. coils_on: the
    // coils are energised while the magnetometer samples, with the dipole
    // coil_dipole_B_Am2 (sets the packet's coil_on flag and adds the coupling).
    adcs_sensor_packet_t sample(const WorldSample &w, double dt_s, bool coils_on = false,
                                const Eigen::Vector3d &coil_dipole_B_Am2 = Eigen::Vector3d::Zero());

  private:
    CalibratedSensorConfig cfg_;
    Gyro gyro_;
    Magnetometer mag_;
    Photodiodes diodes_;
    Gps gps_;
};

} // namespace adcs::sim
