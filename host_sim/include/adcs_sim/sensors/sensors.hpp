// Sensor models of the simulator: magnetometer, gyro, photodiodes (with Earth
// albedo), GPS, and per-sensor faults, run as truth -> errors -> saturation
// and quantisation -> faults, each with its own seeded random stream.
// docs/models/sensors.md (equations, defaults, citations).
//
// Pipeline of SensorSuite::sample (STYLE.md "Truth apart from sensed"):
//   1. the true quantity in the sensor's frame (body B) from SensorTruth;
//   2. the sensor's deterministic errors (scale, non-orthogonality, bias,
//      coil bias, random-walk bias) and its noise;
//   3. saturation at the sensor's range, quantisation at its resolution;
//   4. the configured faults of the run (dropout, stuck, spike, NaN, bias
//      jump; the bias jump acts at stage 2).
//
// ---------------------------------------------------------------------------
// PHOTODIODE NORMAL CONVENTION (shared with the calibration, docs/calibration.md
// "Model and convention", and the SIL scenarios, docs/scenario.md): a diode's
// unit normal in the body frame B is given by its azimuth az and elevation el,
//     n_B = [cos(el) cos(az), cos(el) sin(az), sin(el)],
// az measured in the body x-y plane from +x_B towards +y_B (right-handed about
// +z_B), el from the x-y plane towards +z_B, both in radians in the structs
// (degrees on the command line and in truth.json). The six PyCubed faces, in
// the packet's diode order 0..5:
//     +X: az 0,      el 0        -X: az pi,  el 0
//     +Y: az pi/2,   el 0        -Y: az -pi/2, el 0
//     +Z: az 0,      el +pi/2    -Z: az 0,   el -pi/2
// (at el = +-pi/2 the azimuth does not change n: a calibration estimating it
// there must treat it as degenerate).
// ---------------------------------------------------------------------------
//
// MAGNETOMETER DISTORTION (Foster & Elkaim 2008; Springmann & Cutler 2012,
// eq. 9; the firmware's mag_cal_params_t uses the same parameters): the
// reading is m = T B + beta + K i + eta with
//     T = [[a,          0,                  0                ],
//          [b sin(rho), b cos(rho),         0                ],
//          [c sin(lam), c sin(phi) cos(lam), c cos(phi) cos(lam)]],
// scale factors a, b, c, non-orthogonality angles rho, phi, lambda, bias beta
// [nT], K [nT/A] the field of the coils at the magnetometer per ampere of coil
// current i, eta white noise.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "adcs/messages.h"
#include "adcs_sim/env/albedo.hpp"
#include "adcs_sim/dynamics/attitude.hpp"
#include "adcs_sim/random.hpp"
#include "adcs_sim/env/time.hpp"

namespace adcs::sim
{

constexpr int kMaxDiodes = 8; // the sensor packet carries diode_current_uA[8]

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

// ---------------------------------------------------------------- faults

enum class FaultKind {
    dropout,  // no reading: the valid bit (diodes: the mask bit) cleared, value zero
    stuck,    // the reading frozen at its value just before the fault started
    spike,    // `magnitude` added to the reading (after quantisation)
    nan,      // the reading is NaN (valid bit still set: the firmware must catch it)
    bias_jump // `magnitude` added to the bias from start_s on (before saturation)
};

// One fault of one sensor over [start_s, start_s + duration_s) of run time
// (seconds since the suite's first sample). duration_s <= 0 means "to the end".
struct FaultEvent {
    FaultKind kind = FaultKind::dropout;
    double start_s = 0.0;                                // [s] run time it starts
    double duration_s = 0.0;                             // [s] how long (<= 0: forever)
    Eigen::Vector3d magnitude = Eigen::Vector3d::Zero(); // [sensor unit] spike / bias jump
                                                         // (diodes: magnitude[0], uA)
    std::uint8_t diode_mask = 0xFF;                      // [-] diodes affected (photodiodes only)
};

// Random faults and scheduled events of one sensor.
struct FaultConfig {
    std::vector<FaultEvent> events; // scheduled faults
    double spike_probability = 0.0; // [-] per sample, a random spike of spike_sigma
    double spike_sigma = 0.0;       // [sensor unit] 1-sigma per axis of a random spike
};

// ---------------------------------------------------------------- sensors

struct MagnetometerConfig {
    bool enabled = true;
    // T (lower triangular, see above): scale factors and non-orthogonality.
    double a = 1.0, b = 1.0, c = 1.0;                             // [-]
    double rho_rad = 0.0, phi_rad = 0.0, lambda_rad = 0.0;        // [rad]
    Eigen::Vector3d bias_nT = Eigen::Vector3d::Zero();            // [nT] hard-iron bias beta
    Eigen::Matrix3d coil_bias_nT_per_A = Eigen::Matrix3d::Zero(); // [nT/A] K: column k = field of
                                                                  // coil k per ampere
    double noise_nT = 500.0; // [nT] 1-sigma white noise per axis
    // BMX160 (BMM150 inside) datasheet: range +-1300 uT (x, y), +-2500 uT (z),
    // resolution 0.3 uT.
    Eigen::Vector3d range_nT{1300e3, 1300e3, 2500e3}; // [nT] full scale per axis
    double lsb_nT = 300.0;                            // [nT] quantisation step (0: none)
    FaultConfig faults;
    // The distortion matrix T of a, b, c, rho, phi, lambda.
    Eigen::Matrix3d distortion() const;
};

// BMX160 (BMI160 gyro) full-scale ranges and their datasheet sensitivities.
enum class GyroRange { dps2000, dps1000, dps500, dps250, dps125 };
double gyro_range_dps(GyroRange r);   // 2000 .. 125 [deg/s]
double gyro_lsb_per_dps(GyroRange r); // 16.4 .. 262.4 [LSB/(deg/s)]

struct GyroConfig {
    bool enabled = true;
    // BMX160 datasheet: output noise density 0.007 deg/s/sqrt(Hz).
    double arw_rad_s_sqrt_hz = 0.007 * 3.14159265358979323846 / 180.0; // [rad/s/sqrt(Hz)]
    double bias_rw_rad_s_sqrt_s = 3e-6; // [rad/s/sqrt(s)] bias random walk (assumed)
    Eigen::Vector3d bias0_rad_s = Eigen::Vector3d::Zero(); // [rad/s] initial bias
    // Use SensorTruth::gyro_bias_B_rad_s (the truth propagator's walk) instead of
    // the model's own walk.
    bool use_truth_bias = false;
    Eigen::Vector3d scale_error = Eigen::Vector3d::Zero();  // [-] diagonal scale-factor errors
    Eigen::Matrix3d misalignment = Eigen::Matrix3d::Zero(); // [rad] off-diagonal cross-axis
                                                            // terms (diagonal must be zero)
    GyroRange range = GyroRange::dps250;                    // full scale; 16-bit signed output
    bool quantise = true;                                   // round to the range's LSB
    FaultConfig faults;
};

// One photodiode: I = C max(0, n . s_B) nu (AU/d)^2 + C E_albedo / E_AM0 + eta.
struct DiodeConfig {
    double azimuth_rad = 0.0;   // [rad] normal azimuth (convention above)
    double elevation_rad = 0.0; // [rad] normal elevation
    double scale_uA = 1.0;      // [uA] C_j: current at normal incidence, 1 AU, no albedo
    Eigen::Vector3d normal_B() const;
};

struct PhotodiodeConfig {
    bool enabled = true;
    std::vector<DiodeConfig> diodes;  // 1..kMaxDiodes (default the six faces)
    double noise_rel = 0.01;          // [-] 1-sigma white noise, fraction of C_j
    bool dark_noise = false;          // noise also on unlit diodes (else a dark diode reads 0)
    double full_scale_uA = 1.5;       // [uA] saturation (relative to C_j = 1)
    double lsb_uA = 0.0;              // [uA] quantisation step (0: none)
    bool sun_distance_scaling = true; // (1 AU / |r_sun - r|)^2 on the direct and albedo terms
    // Albedo: Bhanderi's cell model (albedo.hpp) over the reflectivity grid.
    bool albedo = true;
    std::string reflectivity_file; // empty: default_reflectivity_path(); uniform if absent
    double uniform_reflectivity = kDefaultUniformReflectivity; // [-] fallback
    double albedo_update_period_s = 1.0; // [s] the sunlit-visible cells are recomputed at this
                                         // period (0: every sample); the per-diode projection
                                         // (AlbedoProjector, exact) runs every sample with the
                                         // current attitude
    FaultConfig faults;
    // Six faces +X, -X, +Y, -Y, +Z, -Z with unit scale.
    static std::vector<DiodeConfig> pycubed_faces();
};

struct GpsConfig {
    bool enabled = true;
    double sigma_m = 10.0;           // [m] 1-sigma white noise per ITRF axis
    double dropout_rate_per_s = 0.0; // [1/s] Poisson rate at which outages start
    double dropout_mean_s = 60.0;    // [s] mean outage length (exponential)
    FaultConfig faults;
};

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
    const std::vector<Eigen::Vector3d> &diode_normals_B() const { return diode_n_B_; }
    // What the albedo used: "reflectivity grid <path>", "uniform reflectivity
    // 0.3 (no file ...)" or "off".
    const std::string &albedo_source() const { return albedo_note_; }
    // The cells of the last albedo update (for logging and tests).
    const AlbedoCells &albedo_cells() const { return cells_; }
    // Per-call cost accounting: albedo cell updates done so far.
    long albedo_updates() const { return albedo_updates_; }

  private:
    // Per scheduled event: the value a stuck fault holds (captured at its start).
    struct FaultState {
        std::vector<std::array<double, kMaxDiodes>> stuck_value;
        std::vector<bool> stuck_set;
    };
    bool fault_active(const FaultEvent &e, double t) const;
    SensorSuiteConfig cfg_;
    Eigen::Matrix3d mag_t_;
    Eigen::Matrix3d gyro_m_;
    std::vector<Eigen::Vector3d> diode_n_B_;
    NormalStream mag_noise_, gyro_noise_, gyro_walk_, diode_noise_, gps_noise_;
    std::mt19937_64 gps_outage_rng_;
    NormalStream spike_mag_, spike_gyro_, spike_diode_, spike_gps_;
    std::mt19937_64 spike_mag_u_, spike_gyro_u_, spike_diode_u_, spike_gps_u_;
    std::unique_ptr<AlbedoModel> albedo_;
    std::string albedo_note_ = "off";
    AlbedoCells cells_;
    AlbedoProjector projector_{4}; // 4 x 4 grid-cell blocks: fastest in bench/bench_albedo.cpp
    double last_albedo_t_ = -1e300;
    long albedo_updates_ = 0;
    bool first_ = true;
    Instant t0_;
    Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero();
    double gps_outage_left_s_ = 0.0;
    Eigen::Vector3d gps_last_fix_ = Eigen::Vector3d::Zero();
    // Last outputs (for stuck faults).
    Eigen::Vector3d last_mag_ = Eigen::Vector3d::Zero(), last_gyro_ = Eigen::Vector3d::Zero(),
                    last_gps_ = Eigen::Vector3d::Zero();
    std::array<double, kMaxDiodes> last_diode_{};
    FaultState fs_mag_, fs_gyro_, fs_diode_, fs_gps_;
    SensorRecord rec_;
};

} // namespace adcs::sim
