// Calibration data sets from the sensor models (`adcs-sim sensors`): a freely tumbling spacecraft
// on an ISS-like orbit (IGRF-14 field, ERFA Sun, WGS84 conical shadow, J2 orbit, rigid body with
// gravity gradient), sampled by the SensorSuite with uncalibrated
// magnetometer and photodiode errors. docs/models/sensors.md, "Data sets".
//
// Files written to the output folder:
//   mag.csv       t_s,mx_nT,my_nT,mz_nT,bref_nT   sensed field (body), |B| of the model
//   diodes.csv    t_s,sun_x_B,sun_y_B,sun_z_B,i1,...,iN   TRUE unit Sun vector in
//                 body, sensed currents [uA] (zero when dark)
//   gyro.csv      t_s,gx_rad_s,gy_rad_s,gz_rad_s,wx_rad_s,wy_rad_s,wz_rad_s
//                 sensed rate, true rate (body)
//   reference.csv t_s,q_w,q_x,q_y,q_z,bx_N_nT,by_N_nT,bz_N_nT,sx_N,sy_N,sz_N,shadow
//                 true attitude q_BN, model field in GCRF, unit Sun vector from
//                 the spacecraft in GCRF, shadow fraction
//   truth.json    the true sensor parameters (magnetometer a b c rho phi lambda
//                 bias, per-diode scale, azimuth, elevation and normal), the seed,
//                 the orbit and what the albedo used
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <string>

#include "adcs_sim/sensors/sensors.hpp"

namespace adcs::sim
{

struct SensorDatasetConfig {
    std::string epoch_utc = "2027-03-15T06:00:00Z"; // start
    double duration_s = 5600.0;                     // [s] about one orbit
    double dt_s = 1.0;                              // [s] sample period
    double truth_dt_s = 0.1;                        // [s] attitude integration step (<= dt_s)
    std::uint64_t seed = 1;                         // every random stream derives from it
    // ISS-like circular orbit.
    double altitude_m = 420e3;                    // [m]
    double inclination_deg = 51.64;               // [deg]
    double raan_deg = 40.0;                       // [deg]
    double arg_lat_deg = 0.0;                     // [deg]
    Eigen::Vector3d omega0_deg_s{3.0, -4.0, 5.0}; // [deg/s] initial tumble
    // PyCubed 1.5U inertia (uniform 2 kg box 10 x 10 x 17 cm).
    Eigen::Vector3d inertia_diag_kg_m2{0.006512, 0.006512, 0.003333};
    // Sensors: pycubed_uncalibrated() with diode errors drawn below.
    SensorSuiteConfig sensors = SensorSuiteConfig::pycubed_uncalibrated();
    double diode_scale_err = 0.05;     // [-] 1-sigma relative scale error per diode
    double diode_normal_err_deg = 2.0; // [deg] 1-sigma azimuth / elevation error per diode
};

struct SensorDatasetResult {
    long samples = 0;             // rows written per file
    double sunlit_fraction = 0.0; // [-] samples with shadow fraction > 0.5
    std::string albedo_source;    // what the albedo used
    double wall_s = 0.0;          // [s]
};

// Run and write the files into out_dir (created if missing). Throws
// std::invalid_argument for a bad configuration, std::runtime_error when a
// file cannot be written or a data file is missing.
SensorDatasetResult write_sensor_dataset(const SensorDatasetConfig &config,
                                         const std::string &out_dir);

} // namespace adcs::sim
