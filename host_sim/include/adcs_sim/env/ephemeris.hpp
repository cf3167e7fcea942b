// Analytical Sun and Moon ephemerides in GCRF (docs/models/time-frames.md).
#pragma once

#include <Eigen/Dense>

#include "adcs_sim/env/time.hpp"

namespace adcs::sim
{

constexpr double kAstronomicalUnit_m = 149597870700.0; // IAU 2012 Resolution B2 [m]

// Geocentric Sun position in GCRF axes [m] from eraEpv00 (VSOP2000-based
// Earth ephemeris, BCRS, ~ a few km). Geometric (both bodies at t) unless
// light_time: then the Sun is taken at t - |r|/c (astrometric position,
// no aberration), iterated twice. TT stands in for TDB (1.7 ms).
Eigen::Vector3d sun_position_gcrf_m(Instant t, bool light_time = false);

// Geocentric Moon position in GCRF [m] from eraMoon98 (Meeus 1998; ERFA
// returns it already rotated from the mean ecliptic of date into GCRS;
// 2.9" RMS, 18" worst in direction per the ERFA notes). Geometric.
Eigen::Vector3d moon_position_gcrf_m(Instant t);

// Both positions for a propagation loop: eraEpv00 costs ~30 us and
// eraMoon98 ~3 us, so they are evaluated (with their velocities) at nodes
// node_step_s apart (default 1 h, aligned on TT multiples of the step from
// J2000) and interpolated by cubic Hermite; interpolation error in
// direction < 1e-9 rad for the Sun, < 1e-8 rad for the Moon (Moon98's
// velocity omits a < 3 mm/s term) (tested). Not thread-safe; one per propagator.
class SunMoonCache
{
  public:
    explicit SunMoonCache(double node_step_s = 3600.0, bool sun_light_time = false);
    void at(Instant t, Eigen::Vector3d &r_sun_N_m, Eigen::Vector3d &r_moon_N_m);

  private:
    struct Node {
        Eigen::Vector3d sun_r, sun_v, moon_r, moon_v; // [m], [m/s] geocentric, GCRF
    };
    void refresh(Instant t);
    double step_s_;
    double step_d_;
    bool light_time_;
    double node_index_ = -1.0e300;
    Node n0_, n1_;
};

} // namespace adcs::sim
