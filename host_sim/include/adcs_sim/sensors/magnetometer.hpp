// The magnetometer model (BMX160: BMM150 inside; docs/models/sensors.md,
// "Magnetometer"), run as true field -> errors -> saturation and
// quantisation -> faults (the pattern of Basilisk's magnetometer module).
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
#include <cstdint>
#include <optional>

#include "adcs_sim/random.hpp"
#include "adcs_sim/sensors/faults.hpp"

namespace adcs::sim
{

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

// Throws std::invalid_argument naming the field.
void validate(const MagnetometerConfig &m);

class Magnetometer
{
  public:
    // The seeds of the model's streams (random.hpp).
    struct Streams {
        std::uint64_t noise = 0;   // eta
        std::uint64_t spike = 0;   // random spike values
        std::uint64_t spike_u = 0; // whether a sample spikes
    };
    // One sample through every stage.
    struct Reading {
        Eigen::Vector3d bias_nT = Eigen::Vector3d::Zero();   // [nT] beta + K i + bias jumps
        Eigen::Vector3d sensed_nT = Eigen::Vector3d::Zero(); // [nT] the output
        bool valid = true;                                   // no dropout
        bool saturated = false;                              // an axis at full scale
    };

    // The configuration is taken as is (validate() checks it).
    Magnetometer(const MagnetometerConfig &config, Streams streams);

    // Stage 2, errors: T b + (beta + K i + bias jumps) + eta, and then the
    // field `interference_nT` of on-board sources the sensor also sees (the
    // calibrated sensors' coil coupling; none for the full model, whose coil
    // field is K i). b_B_nT is the true field in B [nT].
    Eigen::Vector3d errors(const Eigen::Vector3d &b_B_nT, const Eigen::Vector3d &coil_current_A,
                           double t_s, const std::optional<Eigen::Vector3d> &interference_nT,
                           Eigen::Vector3d &bias_nT);
    // Stage 3: clamp at range_nT and round to lsb_nT. Returns whether an axis
    // reached full scale.
    bool saturate_quantise(Eigen::Vector3d &m) const;
    // Stage 4: the configured faults at run time t_s. Returns false on a dropout.
    bool apply_faults(double t_s, Eigen::Vector3d &m);

    // Every stage in turn, at run time t_s.
    Reading sample(const Eigen::Vector3d &b_B_nT, const Eigen::Vector3d &coil_current_A, double t_s,
                   const std::optional<Eigen::Vector3d> &interference_nT = {});

    const MagnetometerConfig &config() const { return cfg_; }

  private:
    MagnetometerConfig cfg_;
    Eigen::Matrix3d t_;
    NormalStream noise_;
    FaultInjector faults_;
    bool first_ = true;
    Eigen::Vector3d last_ = Eigen::Vector3d::Zero(); // the last output (for stuck faults)
};

} // namespace adcs::sim
