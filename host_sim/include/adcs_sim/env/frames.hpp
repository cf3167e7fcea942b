// GCRF (N) <-> ITRF (E) with the IAU 2006/2000A CIO-based transformation
// (IERS Conventions 2010, ch. 5), and WGS84 geodetic <-> ITRF, local NED.
#pragma once

#include <Eigen/Dense>

#include "adcs_sim/env/eop.hpp"
#include "adcs_sim/env/time.hpp"

namespace adcs::sim
{

// Earth rotation rate, d(ERA)/d(UT1) = 2 pi * 1.00273781191135448 rev per
// day (IERS Conventions 2010, eq. 5.15) [rad/s].
constexpr double kEarthRotationRate_rad_s = 7.292115146706979e-5;

// The orientation of ITRF relative to GCRF at one instant.
//   r_E = dcm_EN r_N
//   v_E = dcm_EN v_N - omega_EN_E x r_E        (= dcm_EN (v_N - omega_EN_N x r_N))
//   v_N = dcm_EN^T (v_E + omega_EN_E x r_E)
// omega_EN_E is the Earth's spin about the CIP, rotated into ITRF by the
// polar-motion matrix; the slow rates of precession-nutation and polar
// motion (< 1e-11 rad/s) are neglected.
struct EarthOrientation {
    Eigen::Matrix3d dcm_EN = Eigen::Matrix3d::Identity();       // [-] E <- N
    Eigen::Vector3d omega_EN_E_rad_s = Eigen::Vector3d::Zero(); // [rad/s] E relative to N, in E
    double era_rad = 0.0;                                       // [rad] Earth rotation angle (UT1)
    double x_cip = 0.0;                                         // [rad] CIP X in GCRS, dX included
    double y_cip = 0.0;                                         // [rad] CIP Y in GCRS, dY included
    double s_cio = 0.0;                                         // [rad] CIO locator s
    EopValues eop;                                              // the EOP values used

    Eigen::Vector3d position_to_itrf(const Eigen::Vector3d &r_N_m) const { return dcm_EN * r_N_m; }
    Eigen::Vector3d position_to_gcrf(const Eigen::Vector3d &r_E_m) const
    {
        return dcm_EN.transpose() * r_E_m;
    }
    void to_itrf(const Eigen::Vector3d &r_N_m, const Eigen::Vector3d &v_N_m_s,
                 Eigen::Vector3d &r_E_m, Eigen::Vector3d &v_E_m_s) const
    {
        r_E_m = dcm_EN * r_N_m;
        v_E_m_s = dcm_EN * v_N_m_s - omega_EN_E_rad_s.cross(r_E_m);
    }
    void to_gcrf(const Eigen::Vector3d &r_E_m, const Eigen::Vector3d &v_E_m_s,
                 Eigen::Vector3d &r_N_m, Eigen::Vector3d &v_N_m_s) const
    {
        r_N_m = dcm_EN.transpose() * r_E_m;
        v_N_m_s = dcm_EN.transpose() * (v_E_m_s + omega_EN_E_rad_s.cross(r_E_m));
    }
};

// Full evaluation: EOP at t (throws std::out_of_range outside the table),
// eraXys06a (X, Y, s) + dX, dY, eraC2ixys, eraEra00(UT1), eraSp00,
// eraPom00. Costs ~0.1 ms (the 2000A nutation series): use
// EarthOrientationCache in a propagation loop.
EarthOrientation earth_orientation(Instant t, const EopTable &eop);
// The same with EOP values supplied by the caller (e.g. from another source).
EarthOrientation earth_orientation(Instant t, const EopValues &eop);

// The same transformation with the slowly varying CIP X, Y and s
// interpolated linearly between nodes node_step_s apart (default 1 h,
// aligned on TT multiples of the step from J2000, so results do not depend
// on call order); ERA, EOP and polar motion are evaluated exactly at every
// call (TT - UTC is cached per UTC day). Interpolation error < 1e-10 rad
// at the default step (tested). Not
// thread-safe (it caches the current node pair); one per propagator.
class EarthOrientationCache
{
  public:
    explicit EarthOrientationCache(const EopTable &eop, double node_step_s = 3600.0);
    EarthOrientation at(Instant t);

  private:
    struct Node {
        double x = 0.0, y = 0.0, s = 0.0; // [rad] bare IAU 2006/2000A values (no dX, dY)
    };
    EopTable eop_; // a copy: the cache never dangles
    double step_d_;
    double node_index_ = -1.0e300; // index of the node at the start of the cached interval
    Node n0_, n1_;
    double day_lo_ = 1.0,
           day_hi_ = 0.0;         // [d] TT since J2000 of the cached UTC day (empty at start)
    double tt_minus_utc_d_ = 0.0; // [d] TT - UTC on that day
    bool leap_day_ = false;       // the day ends in a leap second
};

// WGS84 geodetic coordinates.
struct Geodetic {
    double lat_rad = 0.0;  // [rad] geodetic latitude, -pi/2..pi/2
    double lon_rad = 0.0;  // [rad] east longitude
    double height_m = 0.0; // [m] height above the WGS84 ellipsoid
};

// eraGd2gc with WGS84. Throws std::invalid_argument on |lat| > pi/2,
// non-finite input, or what ERFA rejects.
Eigen::Vector3d geodetic_to_itrf_m(const Geodetic &g);
// eraGc2gd with WGS84; longitude in (-pi, pi]. Throws std::invalid_argument
// on non-finite input or the geocentre.
Geodetic itrf_to_geodetic(const Eigen::Vector3d &r_E_m);

// Rows are the geodetic north, east and down unit vectors in ITRF at
// (lat, lon): v_NED = dcm_ned_from_itrf(lat, lon) v_E.
Eigen::Matrix3d dcm_ned_from_itrf(double lat_rad, double lon_rad);

} // namespace adcs::sim
