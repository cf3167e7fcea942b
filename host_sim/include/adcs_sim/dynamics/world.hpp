// The simulated world of one spacecraft, stepped one way for every user (the
// open-loop estimator evaluation, the SIL runner): the coupled truth
// propagation (orbit with the full force models, rigid-body attitude with
// gravity-gradient, residual-dipole and coil torques, gyro-bias walk) and
// the environment the sensors see at each instant (Earth orientation, IGRF
// field, Sun direction, conical WGS84 shadow). docs/sil.md, "One step".
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "adcs_sim/dynamics/attitude.hpp"
#include "adcs_sim/dynamics/orbit_models.hpp"
#include "adcs_sim/dynamics/propagator.hpp"
#include "adcs_sim/env/time.hpp"

namespace adcs::sim
{

struct WorldConfig {
    std::string epoch_utc = "2027-03-01T00:00:00Z"; // start (on-board IGRF valid 2025-2030)
    // Orbit: Keplerian elements at the epoch (GCRF).
    double altitude_m = 450e3;     // [m] semi-major axis minus the WGS84 equatorial radius
    double eccentricity = 0.0;     // [-]
    double inclination_deg = 51.6; // [deg]
    double raan_deg = 30.0;        // [deg]
    double arg_perigee_deg = 0.0;  // [deg]
    double true_anomaly_deg = 0.0; // [deg] (argument of latitude for a circular orbit)
    OrbitForceConfig forces = default_forces();
    // Spacecraft: PyCubed 1.5U, 2.0 kg uniform box 0.10 x 0.10 x 0.1705 m
    // (I = m (b^2 + c^2) / 12).
    Eigen::Vector3d inertia_diag_kg_m2{0.006512, 0.006512, 0.003333}; // [kg m^2]
    Eigen::Vector3d residual_dipole_Am2{1e-3, -1e-3, 2e-3};           // [A m^2] parasitic dipole
    bool gravity_gradient = true;                                     // gravity-gradient torque
    // Initial attitude: rotation of q0_angle_rad about q0_axis (attitude.hpp).
    Eigen::Vector3d q0_axis{1.0, 2.0, 3.0};            // [-] (normalised)
    double q0_angle_rad = 1.0;                         // [rad]
    Eigen::Vector3d omega0_deg_s{0.5, -1.0, 0.8};      // [deg/s] initial body rate
    Eigen::Vector3d gyro_bias0_deg_s{0.1, -0.2, 0.15}; // [deg/s] initial gyro bias
    double gyro_bias_rw_rad_s_sqrt_s = 3e-6;           // [rad/s/sqrt(s)] bias walk
    double truth_dt_s = 0.1;                           // [s] attitude integration step
    double field_step_s = 1.0;        // [s] geomagnetic-field interpolation nodes of the torque
    std::uint64_t bias_walk_seed = 1; // seed of the gyro-bias walk's stream
    // [s] Sun position of sample(): 0 evaluates eraEpv00 at every sample
    // (~30 us); > 0 interpolates between nodes this far apart (SunMoonCache,
    // ephemeris.hpp: direction error < 1e-9 rad at 3600 s).
    double sun_cache_node_s = 0.0;
    static OrbitForceConfig default_forces()
    {
        OrbitForceConfig f;
        f.mass_kg = 2.0;
        f.area_m2 = 0.015;
        return f;
    }
};

// Everything the sensor models and the metrics need at one instant.
struct WorldSample {
    double t_s = 0.0;            // [s] since the epoch (TT)
    Instant t;                   // the instant
    std::uint64_t t_utc_us = 0;  // [us] UTC since 1970-01-01 (the packets' time tag)
    TruthState x;                // truth state
    Eigen::Matrix3d dcm_BN;      // [-] GCRF -> body
    Eigen::Matrix3d dcm_EN;      // [-] GCRF -> ITRF
    Eigen::Vector3d r_E_m;       // [m] position, ITRF
    Eigen::Vector3d sun_N_m;     // [m] Sun from the Earth's centre, GCRF
    Eigen::Vector3d sun_dir_N;   // [-] unit vector spacecraft -> Sun, GCRF
    Eigen::Vector3d sun_B;       // [-] the same in the body frame
    double sun_distance_m = 0.0; // [m] spacecraft -> Sun
    double shadow = 1.0;         // [-] visible fraction of the Sun (1 sunlit, 0 umbra)
    Eigen::Vector3d b_N_T;       // [T] IGRF field at the spacecraft, GCRF
    Eigen::Vector3d b_B_nT;      // [nT] the same in the body frame
};

// Check a configuration as World's constructor does (throws
// std::invalid_argument naming the field), without loading any model.
void validate(const WorldConfig &config);

class World
{
  public:
    // Throws std::invalid_argument naming the bad field.
    explicit World(const WorldConfig &config);
    ~World();
    World(const World &) = delete;
    World &operator=(const World &) = delete;
    // Truth steps in dt_s (dt_s must be a whole multiple of truth_dt_s;
    // throws std::invalid_argument otherwise).
    int substeps(double dt_s) const;
    // Coil dipole in the body frame, held from the next truth step on.
    void set_dipole_B(const Eigen::Vector3d &m_B_Am2);
    // One truth step of truth_dt_s.
    void step_truth();
    // One truth step of truth_dt_s made of pieces with their own constant
    // dipole (TruthPropagator::step_pieces); the lengths must add up to
    // truth_dt_s (to 1e-9 of it; std::invalid_argument otherwise, from the
    // propagator).
    void step_truth_pieces(const std::vector<TruthPropagator::DipolePiece> &pieces);
    // substeps(dt_s) truth steps with the dipole held.
    void advance(double dt_s);
    WorldSample sample();
    const WorldConfig &config() const { return cfg_; }
    double time_s() const;

  private:
    struct Impl;
    WorldConfig cfg_;
    std::unique_ptr<Impl> impl_;
};

} // namespace adcs::sim
