// Classical (Keplerian) orbital elements <-> Cartesian state, Kepler's
// equation, and the analytic two-body propagator used as the reference of the
// numerical integrators.
//
// Elliptic orbits only (0 <= e < 1); parabolic and hyperbolic states are
// rejected with std::invalid_argument. Angles in radians.
//
// Singular geometries and the convention used for each (the returned
// elements always reproduce the input state through cartesian_from_kepler):
//   - circular (e < kCircularTolerance): the argument of periapsis is
//     undefined; argp_rad = 0 and the anomaly is the argument of latitude
//     (angle from the ascending node).
//   - equatorial (i < kEquatorialTolerance or pi - i < kEquatorialTolerance):
//     the node is undefined; raan_rad = 0 and argp_rad is the longitude of
//     periapsis measured from the x axis (in the sense of motion).
//   - circular and equatorial: raan_rad = argp_rad = 0, the anomaly is the
//     true longitude.
//
// References: Vallado, D.A. (2013), Fundamentals of Astrodynamics and
// Applications, 4th ed., algorithms 9 (RV2COE) and 10 (COE2RV);
// Montenbruck, O. & Gill, E. (2000), Satellite Orbits, Springer, sec. 2.2
// (eq. 2.32-2.56).
#pragma once

#include <Eigen/Dense>

namespace adcs::sim
{

constexpr double kCircularTolerance = 1e-11;   // [-] e below this is treated as circular
constexpr double kEquatorialTolerance = 1e-11; // [rad] i (or pi - i) below this is equatorial

struct KeplerElements {
    double a_m = 0.0;      // [m] semi-major axis (> 0)
    double e = 0.0;        // [-] eccentricity, 0 <= e < 1
    double i_rad = 0.0;    // [rad] inclination, 0..pi
    double raan_rad = 0.0; // [rad] right ascension of the ascending node, 0..2pi
    double argp_rad = 0.0; // [rad] argument of periapsis, 0..2pi
    double nu_rad = 0.0;   // [rad] true anomaly, 0..2pi
};

// Solve Kepler's equation M = E - e sin E for E (Newton iteration,
// converged to machine precision). Requires 0 <= e < 1;
// any M (reduced to -pi..pi internally, result consistent with M).
double eccentric_from_mean_anomaly(double mean_rad, double e);
double true_from_eccentric_anomaly(double ecc_rad, double e);
double eccentric_from_true_anomaly(double nu_rad, double e);
double mean_from_true_anomaly(double nu_rad, double e);
double true_from_mean_anomaly(double mean_rad, double e);

// Elements -> position and velocity in the frame the elements refer to
// (GCRF in this simulator). mu_m3_s2 > 0. Throws std::invalid_argument on
// a_m <= 0, e outside [0, 1), non-finite values.
void cartesian_from_kepler(const KeplerElements &el, double mu_m3_s2, Eigen::Vector3d &r_m,
                           Eigen::Vector3d &v_m_s);

// Position and velocity -> elements (conventions for the singular cases
// above). Throws std::invalid_argument if the orbit is not elliptic, r is
// zero, or r and v are parallel.
KeplerElements kepler_from_cartesian(const Eigen::Vector3d &r_m, const Eigen::Vector3d &v_m_s,
                                     double mu_m3_s2);

// Analytic two-body propagation by dt_s (either sign): converts to elements,
// advances the mean anomaly by n dt, converts back. Exact up to rounding.
void kepler_propagate(const Eigen::Vector3d &r0_m, const Eigen::Vector3d &v0_m_s, double mu_m3_s2,
                      double dt_s, Eigen::Vector3d &r_m, Eigen::Vector3d &v_m_s);

} // namespace adcs::sim
