// The gyro model (BMX160: BMI160 gyro inside; docs/models/sensors.md,
// "Gyro"): true rate -> errors w~ = (I + S + M) w + beta + eta, beta a random
// walk or the truth state's bias -> 16-bit quantisation and saturation ->
// faults.
#pragma once

#include <Eigen/Dense>
#include <cstdint>

#include "adcs_sim/random.hpp"
#include "adcs_sim/sensors/faults.hpp"

namespace adcs::sim
{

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

// Throws std::invalid_argument naming the field.
void validate(const GyroConfig &g);

// The output stage of a gyro: the code step and the code (or rate) limits.
struct GyroOutput {
    bool quantise = true;     // round to lsb_rad_s (else only clamp at range_rad_s)
    double lsb_rad_s = 0.0;   // [rad/s] one code
    double code_min = 0.0;    // [-] lowest code
    double code_max = 0.0;    // [-] highest code
    double range_rad_s = 0.0; // [rad/s] full scale without quantisation
    // The BMX160's 16-bit signed output at range r (GyroConfig::range).
    static GyroOutput bmx160(GyroRange r, bool quantise);
    // A step of lsb_rad_s (0: none) and no saturation.
    static GyroOutput unlimited(double lsb_rad_s);
};

class Gyro
{
  public:
    // The seeds of the model's streams (random.hpp).
    struct Streams {
        std::uint64_t noise = 0;   // eta
        std::uint64_t walk = 0;    // the bias random walk (unused with use_truth_bias)
        std::uint64_t spike = 0;   // random spike values
        std::uint64_t spike_u = 0; // whether a sample spikes
    };
    struct Reading {
        Eigen::Vector3d bias_rad_s = Eigen::Vector3d::Zero();   // [rad/s] beta + bias jumps
        Eigen::Vector3d sensed_rad_s = Eigen::Vector3d::Zero(); // [rad/s] the output
        bool valid = true;                                      // no dropout
        bool saturated = false;                                 // a code at its limit
    };

    // The BMX160 output of config.range; the configuration is taken as is
    // (validate() checks it).
    Gyro(const GyroConfig &config, Streams streams);
    Gyro(const GyroConfig &config, Streams streams, const GyroOutput &output);

    // The bias at this sample: the truth state's (use_truth_bias) or the
    // model's walk advanced by dt_s (from the second sample on), plus the
    // active bias jumps.
    Eigen::Vector3d bias(const Eigen::Vector3d &truth_bias_rad_s, double t_s, double dt_s);
    // Stage 2, errors: (I + S + M) w + beta + eta, eta of sigma = ARW / sqrt(dt)
    // (rate noise averaged over the sample period).
    Eigen::Vector3d errors(const Eigen::Vector3d &omega_B_rad_s, const Eigen::Vector3d &bias_rad_s,
                           double dt_s);
    // Stage 3: quantise and saturate each axis (NaN passes). Returns whether
    // a code reached its limit.
    bool saturate_quantise(Eigen::Vector3d &w) const;
    // Stage 4: the configured faults at run time t_s. Returns false on a dropout.
    bool apply_faults(double t_s, Eigen::Vector3d &w);

    // Every stage in turn.
    Reading sample(const Eigen::Vector3d &omega_B_rad_s, const Eigen::Vector3d &truth_bias_rad_s,
                   double t_s, double dt_s);

    const GyroConfig &config() const { return cfg_; }

  private:
    GyroConfig cfg_;
    GyroOutput out_;
    Eigen::Matrix3d m_; // I + S + M
    NormalStream noise_, walk_;
    FaultInjector faults_;
    Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
    bool first_ = true;
    Eigen::Vector3d last_ = Eigen::Vector3d::Zero(); // the last output (for stuck faults)
};

} // namespace adcs::sim
