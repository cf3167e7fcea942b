// TEME (True Equator, Mean Equinox of date: the frame of SGP4 output) to GCRF.
//
// TEME is defined through the IAU 1976/1980 theory (Vallado, Crawford, Hujsak
// & Kelso 2006, AIAA 2006-6753, appendix C): its z axis is the
// true (IAU 1980) pole of date, its x axis the mean equinox of date measured
// along the true equator, i.e. the frame in which GMST (IAU 1982) is the
// Earth's rotation angle. So
//   r_TOD  = R3(-Eq) r_TEME            Eq: equation of the equinoxes, eraEqeq94
//   r_J2000(mean, FK5) = PN80^T r_TOD   PN80: eraPnm80 (IAU 1976 precession,
//                                       IAU 1980 nutation, no celestial pole offsets)
//   r_GCRF = B^T r_J2000                B: ICRS frame bias (eraBp00 rb, i.e.
//                                       the eraBi00 offsets)
// Accuracy: the 1976/1980 models without the IERS celestial pole offsets
// differ from IAU 2006/2000A by up to some tens of mas in the 2020s
// (measured against skyfield: up to 26.6 mas; against Orekit's TEME, built on
// the same models: 0.011 mas; docs/models/sgp4.md); SGP4
// itself is good to about a kilometre, so this is far below its error.
#pragma once

#include <Eigen/Dense>

#include <string>

#include "adcs_sim/dynamics/sgp4.hpp"
#include "adcs_sim/env/time.hpp"

namespace adcs::sim
{

// GCRF <- TEME at the instant t (TT; the models take TT as TDB, < 2 ms apart).
// Throws std::invalid_argument for a non-finite date.
Eigen::Matrix3d dcm_gcrf_from_teme(Instant t);

// An orbital state in GCRF (N), SI units.
struct OrbitStateN {
    Eigen::Vector3d r_N_m = Eigen::Vector3d::Zero();   // [m] GCRF position
    Eigen::Vector3d v_N_m_s = Eigen::Vector3d::Zero(); // [m/s] GCRF velocity
};

// A TEME state [km, km/s] rotated into GCRF [m, m/s] at t. The velocity is
// rotated with the same matrix: the rate of TEME relative to GCRF
// (precession ~7.7e-12 rad/s plus nutation, ~1e-11 rad/s in all) is
// neglected, an error of |omega x r| < 1e-4 m/s in LEO and < 5e-4 m/s at GEO.
OrbitStateN teme_km_to_gcrf(const Eigen::Vector3d &r_TEME_km, const Eigen::Vector3d &v_TEME_km_s,
                            Instant t);

// The state of an initialised SGP4 satellite at the instant t in GCRF, for
// repeated evaluation (e.g. comparing a numerical propagation with SGP4).
// tsince is the UTC difference between t and the element epoch. Throws
// adcs::sim::Sgp4Error if SGP4 fails at t.
OrbitStateN orbit_state_from_sgp4(const Sgp4 &sat, Instant t);

// Orbit initialisation for the propagator: parse the TLE (checksums checked),
// run SGP4 (WGS-72, improved mode) to the instant t and rotate to GCRF.
// tsince is the UTC difference between t and the element epoch (UTC).
// Throws std::invalid_argument for a bad TLE (message names line and column)
// and adcs::sim::Sgp4Error (a std::runtime_error) if SGP4 fails at t.
OrbitStateN orbit_state_from_tle(const std::string &line1, const std::string &line2, Instant t);

} // namespace adcs::sim
