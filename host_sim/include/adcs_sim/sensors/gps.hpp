// The GPS model (docs/models/sensors.md, "GPS"): true ITRF position ->
// errors (white noise, bias jumps) and Poisson outages (the last fix held,
// marked stale) -> faults.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <random>

#include "adcs_sim/random.hpp"
#include "adcs_sim/sensors/faults.hpp"

namespace adcs::sim
{

struct GpsConfig {
    bool enabled = true;
    double sigma_m = 10.0;           // [m] 1-sigma white noise per ITRF axis
    double dropout_rate_per_s = 0.0; // [1/s] Poisson rate at which outages start
    double dropout_mean_s = 60.0;    // [s] mean outage length (exponential)
    FaultConfig faults;
};

// Throws std::invalid_argument naming the field.
void validate(const GpsConfig &p);

class Gps
{
  public:
    // The seeds of the model's streams (random.hpp).
    struct Streams {
        std::uint64_t noise = 0;   // eta
        std::uint64_t outage = 0;  // outage starts and lengths
        std::uint64_t spike = 0;   // random spike values
        std::uint64_t spike_u = 0; // whether a sample spikes
    };
    struct Reading {
        Eigen::Vector3d sensed_r_E_m = Eigen::Vector3d::Zero(); // [m] the output, ITRF
        bool outage = false; // in a random outage: the last fix held (stale)
        bool valid = true;   // no dropout
    };

    Gps(const GpsConfig &config, Streams streams);

    // Advance the outage process by dt_s (from the second sample on) and
    // perhaps start one; returns whether an outage is on.
    bool update_outage(double dt_s);
    // Stage 2, errors: r_E + eta + bias jumps.
    Eigen::Vector3d errors(const Eigen::Vector3d &r_E_m, double t_s);
    // Stage 4: the configured faults at run time t_s. Returns false on a dropout.
    bool apply_faults(double t_s, Eigen::Vector3d &g);

    // Every stage in turn.
    Reading sample(const Eigen::Vector3d &r_E_m, double t_s, double dt_s);

    const GpsConfig &config() const { return cfg_; }

  private:
    GpsConfig cfg_;
    NormalStream noise_;
    std::mt19937_64 outage_rng_;
    FaultInjector faults_;
    double outage_left_s_ = 0.0;
    Eigen::Vector3d last_fix_ = Eigen::Vector3d::Zero(); // the last fresh, valid fix
    bool first_ = true;
    Eigen::Vector3d last_ = Eigen::Vector3d::Zero(); // the last output (for stuck faults)
};

} // namespace adcs::sim
