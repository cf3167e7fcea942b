#include "adcs_sim/dynamics/teme.hpp"

#include <erfa.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "adcs_sim/dynamics/sgp4.hpp"
#include "adcs_sim/dynamics/tle.hpp"

namespace adcs::sim
{

namespace
{

Eigen::Matrix3d from_erfa(double m[3][3])
{
    Eigen::Matrix3d out;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            out(i, j) = m[i][j];
        }
    }
    return out;
}

} // namespace

Eigen::Matrix3d dcm_gcrf_from_teme(Instant t)
{
    if (!std::isfinite(t.tt1) || !std::isfinite(t.tt2)) {
        throw std::invalid_argument("dcm_gcrf_from_teme: non-finite TT date");
    }
    // Equation of the equinoxes, IAU 1994 (IAU 1980 nutation in longitude
    // times cos(mean obliquity) plus the two kinematic terms); TEME's x axis
    // is this angle east of the true equinox along the true equator.
    const double eq_rad = eraEqeq94(t.tt1, t.tt2);
    double r3[3][3];
    eraIr(r3);
    eraRz(-eq_rad, r3); // r_TOD = R3(-Eq) r_TEME
    double pn[3][3];
    eraPnm80(t.tt1, t.tt2, pn); // r_TOD = PN r_J2000
    double rb[3][3], rp[3][3], rbp[3][3];
    eraBp00(t.tt1, t.tt2, rb, rp, rbp); // rb: r_J2000 = B r_GCRS (eraBi00 offsets)
    const Eigen::Matrix3d tod_from_teme = from_erfa(r3);
    const Eigen::Matrix3d tod_from_j2000 = from_erfa(pn);
    const Eigen::Matrix3d j2000_from_gcrf = from_erfa(rb);
    return j2000_from_gcrf.transpose() * tod_from_j2000.transpose() * tod_from_teme;
}

OrbitStateN teme_km_to_gcrf(const Eigen::Vector3d &r_TEME_km, const Eigen::Vector3d &v_TEME_km_s,
                            Instant t)
{
    const Eigen::Matrix3d dcm = dcm_gcrf_from_teme(t);
    OrbitStateN s;
    s.r_N_m = dcm * (r_TEME_km * 1000.0);
    s.v_N_m_s = dcm * (v_TEME_km_s * 1000.0);
    return s;
}

OrbitStateN orbit_state_from_sgp4(const Sgp4 &sat, Instant t)
{
    double utc1 = 0.0;
    double utc2 = 0.0;
    to_utc_jd(t, utc1, utc2);
    // Difference of two-part UTC dates, large parts first, to keep ~10 us.
    const double tsince_min =
        ((utc1 - sat.epoch_utc_jd1()) + (utc2 - sat.epoch_utc_jd2())) * 1440.0;
    const TemeStateKm s = sat.propagate_or_throw(tsince_min);
    return teme_km_to_gcrf(s.r_TEME_km, s.v_TEME_km_s, t);
}

OrbitStateN orbit_state_from_tle(const std::string &line1, const std::string &line2, Instant t)
{
    return orbit_state_from_sgp4(Sgp4(parse_tle(line1, line2)), t);
}

} // namespace adcs::sim
