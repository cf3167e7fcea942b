// Sensor models of the simulator: magnetometer, gyro, photodiodes (with Earth
// albedo), GPS, and per-sensor faults, run as truth -> errors -> saturation
// and quantisation -> faults, each with its own seeded random stream.
// docs/models/sensors.md (equations, defaults, citations).
//
// One model per sensor, each a class whose named methods are the stages
// (STYLE.md "Truth apart from sensed"; the pattern of Basilisk's
// magnetometer module):
//   1. the true quantity in the sensor's frame (body B) from SensorTruth;
//   2. the sensor's deterministic errors (scale, non-orthogonality, bias,
//      coil bias, random-walk bias) and its noise;
//   3. saturation at the sensor's range, quantisation at its resolution;
//   4. the configured faults of the run (dropout, stuck, spike, NaN, bias
//      jump; the bias jump acts at stage 2).
// magnetometer.hpp, gyro.hpp, photodiodes.hpp and gps.hpp hold the models and
// their configurations (the magnetometer distortion T and the photodiode
// normal convention are stated there), faults.hpp the fault stage. The
// SensorSuite composes them with the environment's part of the photodiodes'
// input (Sun geometry and Earth albedo); CalibratedSensors
// (calibrated_sensors.hpp) is another configuration of the same models.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "adcs/messages.h"
#include "adcs_sim/dynamics/attitude.hpp"
#include "adcs_sim/env/albedo.hpp"
#include "adcs_sim/env/time.hpp"
#include "adcs_sim/random.hpp"
#include "adcs_sim/sensors/faults.hpp"
#include "adcs_sim/sensors/gps.hpp"
#include "adcs_sim/sensors/gyro.hpp"
#include "adcs_sim/sensors/magnetometer.hpp"
#include "adcs_sim/sensors/photodiodes.hpp"

namespace adcs::sim
{

// ---------------------------------------------------------------- truth input

// Everything the sensor models need about the world at one sample instant.
struct SensorTruth {
    Instant t;                                                   // [TT] sample instant
    std::uint64_t t_utc_us = 0;                                  // [us] UTC since 1970 (packet tag)
    Eigen::Vector3d r_N_m = Eigen::Vector3d::Zero();             // [m] position, GCRF
    Eigen::Vector3d r_E_m = Eigen::Vector3d::Zero();             // [m] position, ITRF
    Eigen::Matrix3d dcm_EN = Eigen::Matrix3d::Identity();        // [-] ITRF <- GCRF
    Quat q_BN = Quat(1.0, 0.0, 0.0, 0.0);                        // [-] attitude N -> B
    Eigen::Vector3d omega_BN_B_rad_s = Eigen::Vector3d::Zero();  // [rad/s] body rate, in B
    Eigen::Vector3d gyro_bias_B_rad_s = Eigen::Vector3d::Zero(); // [rad/s] truth-state bias (used
                                                                 // when GyroConfig::use_truth_bias)
    Eigen::Vector3d b_N_T = Eigen::Vector3d::Zero();             // [T] geomagnetic field at r, GCRF
    Eigen::Vector3d sun_N_m = Eigen::Vector3d::Zero(); // [m] geocentric Sun position, GCRF
    double shadow_fraction = 1.0;                      // [-] visible solar disc fraction 0..1
    Eigen::Vector3d coil_current_A = Eigen::Vector3d::Zero(); // [A] coil currents while the
                                                              // magnetometer samples
};

// Fill a SensorTruth from the truth state and the environment at t
// (r_E = dcm_EN r_N). Convenience for the SIL runner and the CLI.
SensorTruth make_sensor_truth(Instant t, std::uint64_t t_utc_us, const TruthState &state,
                              const Eigen::Matrix3d &dcm_EN, const Eigen::Vector3d &b_N_T,
                              const Eigen::Vector3d &sun_N_m, double shadow_fraction);

// ---------------------------------------------------------------- the suite

struct SensorSuiteConfig {
    MagnetometerConfig mag;
    GyroConfig gyro;
    PhotodiodeConfig diodes;
    GpsConfig gps;
    // Calibrated BMX160-class sensors as the estimator evaluation uses them
    // (no scale, non-orthogonality or bias errors), six photodiodes with 1 %
    // noise and TOMS albedo (uniform 0.3 when the file is absent), GPS 10 m.
    static SensorSuiteConfig pycubed_default();
    // The same with typical uncalibrated errors (docs/models/sensors.md):
    // magnetometer a, b, c = 1.04, 0.97, 1.02, rho, phi, lambda = 1.5, -1.0,
    // 2.0 deg, bias (2500, -1800, 3200) nT; gyro bias0 (0.1, -0.2, 0.15) deg/s.
    static SensorSuiteConfig pycubed_uncalibrated();
};

// Validate every field (throws std::invalid_argument naming the field).
void validate(const SensorSuiteConfig &config);

// Perturb the diodes' scale factors and normals: C_j *= 1 + scale_err n,
// az_j += normal_err n, el_j += normal_err n with independent standard normal
// n from a stream seeded by `seed` (reproducible). An elevation pushed past
// +-pi/2 is reflected (el = +-pi - el, az + pi: the same normal), azimuths are
// wrapped into [-pi, pi]. Returns the perturbed list.
std::vector<DiodeConfig> perturb_diodes(const std::vector<DiodeConfig> &nominal, double scale_err,
                                        double normal_err_rad, std::uint64_t seed);

// True and sensed values of the last sample, for logging.
struct SensorRecord {
    double t_s = 0.0; // [s] run time of the sample
    // Truth in the sensors' terms.
    Eigen::Vector3d b_B_nT = Eigen::Vector3d::Zero();            // [nT] true field, body
    Eigen::Vector3d omega_B_rad_s = Eigen::Vector3d::Zero();     // [rad/s] true rate, body
    Eigen::Vector3d gyro_bias_B_rad_s = Eigen::Vector3d::Zero(); // [rad/s] gyro bias (incl. jumps)
    Eigen::Vector3d mag_bias_nT = Eigen::Vector3d::Zero();       // [nT] bias incl. coil bias, jumps
    Eigen::Vector3d sun_B = Eigen::Vector3d::Zero();    // [-] unit Sun direction from the s/c
    double sun_distance_m = 0.0;                        // [m] spacecraft to Sun
    double shadow_fraction = 1.0;                       // [-]
    std::array<double, kMaxDiodes> diode_direct_uA{};   // [uA] C max(0, n.s) nu (AU/d)^2
    std::array<double, kMaxDiodes> diode_albedo_W_m2{}; // [W/m^2] albedo on each diode
    std::array<double, kMaxDiodes> diode_true_uA{};     // [uA] noise-free current
    double albedo_total_W_m2 = 0.0;                     // [W/m^2] sum over cells
    int albedo_cells = 0;                               // cells sunlit and visible
    Eigen::Vector3d r_E_m = Eigen::Vector3d::Zero();    // [m] true position, ITRF
    bool gps_outage = false;                            // GPS in a random outage
    // Sensed (double precision, before the packet's float32).
    Eigen::Vector3d mag_nT = Eigen::Vector3d::Zero();
    Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
    std::array<double, kMaxDiodes> diode_uA{};
    Eigen::Vector3d gps_r_E_m = Eigen::Vector3d::Zero();
    adcs_sensor_packet_t packet{};
};

// The PyCubed sensor set. Random streams (random.hpp): derive_seed(seed,
// 100 + k) for k = 0 magnetometer noise, 1 gyro noise, 2 gyro bias walk,
// 3 photodiode noise, 4 GPS noise, 5 GPS outages, 6..9 random spikes of the
// magnetometer, gyro, photodiodes and GPS; the same seed and the same truth
// sequence give the same packets bit for bit. (Streams below 100 are left to
// the truth propagation.)
class SensorSuite
{
  public:
    // Validates the configuration; loads the reflectivity grid when albedo is
    // on (the shared grid may be passed to avoid reloading; null: load).
    SensorSuite(const SensorSuiteConfig &config, std::uint64_t seed,
                std::shared_ptr<const ReflectivityGrid> reflectivity = nullptr);
    // One sample of every sensor at truth.t. dt_s > 0 is the sample period:
    // it sets the gyro's noise bandwidth (sigma = ARW / sqrt(dt)) and, from the
    // second call on, the time over which the bias walk and the GPS outages
    // advance. Throws std::invalid_argument on non-finite truth or dt_s <= 0.
    adcs_sensor_packet_t sample(const SensorTruth &truth, double dt_s);
    const SensorRecord &last() const { return rec_; }
    const SensorSuiteConfig &config() const { return cfg_; }
    // The diodes' true unit normals in B (from their azimuth and elevation).
    const std::vector<Eigen::Vector3d> &diode_normals_B() const { return diodes_.normals_B(); }
    // What the albedo used: "reflectivity grid <path>", "uniform reflectivity
    // 0.3 (no file ...)" or "off".
    const std::string &albedo_source() const { return albedo_note_; }
    // The cells of the last albedo update (for logging and tests).
    const AlbedoCells &albedo_cells() const { return cells_; }
    // Per-call cost accounting: albedo cell updates done so far.
    long albedo_updates() const { return albedo_updates_; }

  private:
    // The photodiodes' input at one sample: Sun direction and distance from
    // the truth, Earth albedo per diode (cells refreshed at
    // albedo_update_period_s, projected every sample); fills the record's
    // geometry and albedo fields.
    DiodeIllumination illumination(const SensorTruth &truth, const Eigen::Matrix3d &dcm_BN,
                                   double t_s);
    SensorSuiteConfig cfg_;
    Magnetometer mag_;
    Gyro gyro_;
    Photodiodes diodes_;
    Gps gps_;
    std::unique_ptr<AlbedoModel> albedo_;
    std::string albedo_note_ = "off";
    AlbedoCells cells_;
    AlbedoProjector projector_{4}; // 4 x 4 grid-cell blocks: fastest in bench/bench_albedo.cpp
    double last_albedo_t_ = -1e300;
    long albedo_updates_ = 0;
    bool first_ = true;
    Instant t0_;
    SensorRecord rec_;
};

} // namespace adcs::sim
