// Sun from eraEpv00, Moon from eraMoon98, and a node cache for the loop.
#include "adcs_sim/env/ephemeris.hpp"

#include <erfa.h>
#include <erfam.h>

#include <cmath>
#include <stdexcept>

namespace adcs::sim
{

namespace
{

constexpr double kLightTimePerMetre_d = 1.0 / (ERFA_CMPS * ERFA_DAYSEC); // [d/m]
constexpr double kAuPerDayToMps = kAstronomicalUnit_m / ERFA_DAYSEC;

// Barycentric position [au] and velocity [au/d] of the Earth and the Sun.
void earth_sun_bary(double d1, double d2, Eigen::Vector3d &earth_p, Eigen::Vector3d &earth_v,
                    Eigen::Vector3d &sun_p, Eigen::Vector3d &sun_v)
{
    double pvh[2][3], pvb[2][3];
    // Status +1 only warns of a date outside 1900-2100.
    eraEpv00(d1, d2, pvh, pvb);
    earth_p = Eigen::Vector3d(pvb[0][0], pvb[0][1], pvb[0][2]);
    earth_v = Eigen::Vector3d(pvb[1][0], pvb[1][1], pvb[1][2]);
    // Heliocentric Earth = barycentric Earth - barycentric Sun.
    sun_p = earth_p - Eigen::Vector3d(pvh[0][0], pvh[0][1], pvh[0][2]);
    sun_v = earth_v - Eigen::Vector3d(pvh[1][0], pvh[1][1], pvh[1][2]);
}

// Geocentric Sun [m, m/s]; with light time the Sun is taken at t - tau.
void sun_pv(Instant t, bool light_time, Eigen::Vector3d &r, Eigen::Vector3d &v)
{
    Eigen::Vector3d ep, ev, sp, sv;
    earth_sun_bary(t.tt1, t.tt2, ep, ev, sp, sv);
    r = (sp - ep) * kAstronomicalUnit_m;
    v = (sv - ev) * kAuPerDayToMps;
    if (light_time) {
        for (int i = 0; i < 2; ++i) {
            const double tau_d = r.norm() * kLightTimePerMetre_d;
            Eigen::Vector3d ep2, ev2, sp2, sv2;
            earth_sun_bary(t.tt1, t.tt2 - tau_d, ep2, ev2, sp2, sv2);
            r = (sp2 - ep) * kAstronomicalUnit_m;
            // d/dt [S(t - tau) - E(t)], tau's rate (~1e-7) neglected.
            v = (sv2 - ev) * kAuPerDayToMps;
        }
    }
}

void moon_pv(Instant t, Eigen::Vector3d &r, Eigen::Vector3d &v)
{
    double pv[2][3];
    eraMoon98(t.tt1, t.tt2, pv);
    r = Eigen::Vector3d(pv[0][0], pv[0][1], pv[0][2]) * kAstronomicalUnit_m;
    v = Eigen::Vector3d(pv[1][0], pv[1][1], pv[1][2]) * kAuPerDayToMps;
}

// Cubic Hermite on [0, h] at u = s / h from end positions and velocities.
Eigen::Vector3d hermite(const Eigen::Vector3d &p0, const Eigen::Vector3d &v0,
                        const Eigen::Vector3d &p1, const Eigen::Vector3d &v1, double h, double u)
{
    const double u2 = u * u, u3 = u2 * u;
    return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * h * v0 + (-2 * u3 + 3 * u2) * p1 +
           (u3 - u2) * h * v1;
}

} // namespace

Eigen::Vector3d sun_position_gcrf_m(Instant t, bool light_time)
{
    Eigen::Vector3d r, v;
    sun_pv(t, light_time, r, v);
    return r;
}

Eigen::Vector3d moon_position_gcrf_m(Instant t)
{
    Eigen::Vector3d r, v;
    moon_pv(t, r, v);
    return r;
}

SunMoonCache::SunMoonCache(double node_step_s, bool sun_light_time)
    : step_s_(node_step_s), step_d_(node_step_s / ERFA_DAYSEC), light_time_(sun_light_time)
{
    if (!(node_step_s > 0.0) || node_step_s > 86400.0) {
        throw std::invalid_argument("SunMoonCache: node step must be in (0, 86400] s");
    }
}

void SunMoonCache::refresh(Instant t)
{
    const double d = (t.tt1 - ERFA_DJ00) + t.tt2;
    const double k = std::floor(d / step_d_);
    if (k == node_index_) {
        return;
    }
    const Instant a{ERFA_DJ00, k * step_d_};
    const Instant b{ERFA_DJ00, (k + 1.0) * step_d_};
    if (k == node_index_ + 1.0) {
        n0_ = n1_;
    } else {
        sun_pv(a, light_time_, n0_.sun_r, n0_.sun_v);
        moon_pv(a, n0_.moon_r, n0_.moon_v);
    }
    sun_pv(b, light_time_, n1_.sun_r, n1_.sun_v);
    moon_pv(b, n1_.moon_r, n1_.moon_v);
    node_index_ = k;
}

void SunMoonCache::at(Instant t, Eigen::Vector3d &r_sun_N_m, Eigen::Vector3d &r_moon_N_m)
{
    refresh(t);
    const double u = ((t.tt1 - ERFA_DJ00) + t.tt2) / step_d_ - node_index_;
    r_sun_N_m = hermite(n0_.sun_r, n0_.sun_v, n1_.sun_r, n1_.sun_v, step_s_, u);
    r_moon_N_m = hermite(n0_.moon_r, n0_.moon_v, n1_.moon_r, n1_.moon_v, step_s_, u);
}

} // namespace adcs::sim
