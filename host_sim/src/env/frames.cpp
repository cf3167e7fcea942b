// CIO-based GCRS -> ITRS (IERS Conventions 2010, eq. 5.1:
// [ITRS] = W(t) R(t) Q(t) [GCRS]) and WGS84 geodetic conversions, via ERFA.
#include "adcs_sim/env/frames.hpp"

#include <erfa.h>
#include <erfam.h>

#include <cmath>
#include <stdexcept>

namespace adcs::sim
{

namespace
{

Eigen::Matrix3d to_eigen(const double m[3][3])
{
    Eigen::Matrix3d out;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            out(i, j) = m[i][j];
        }
    }
    return out;
}

// Assemble the rotation from the CIP (X, Y, s) already corrected by dX, dY
// and the Earth rotation angle.
EarthOrientation assemble(Instant t, const EopValues &eop, double x, double y, double s, double era)
{
    EarthOrientation eo;
    eo.eop = eop;
    eo.x_cip = x;
    eo.y_cip = y;
    eo.s_cio = s;
    double rc2i[3][3];
    eraC2ixys(x, y, s, rc2i); // Q(t)^T: GCRS -> CIRS
    eo.era_rad = era;         // R(t) = R3(ERA)
    double rpom[3][3];
    eraPom00(eop.xp_rad, eop.yp_rad, eraSp00(t.tt1, t.tt2), rpom); // W(t)
    double rc2t[3][3];
    eraC2tcio(rc2i, eo.era_rad, rpom, rc2t);
    eo.dcm_EN = to_eigen(rc2t);
    // Spin about the CIP (the TIRS z axis), carried into ITRS by W.
    eo.omega_EN_E_rad_s = to_eigen(rpom) * Eigen::Vector3d(0.0, 0.0, kEarthRotationRate_rad_s);
    return eo;
}

} // namespace

EarthOrientation earth_orientation(Instant t, const EopTable &eop)
{
    return earth_orientation(t, eop.at(t));
}

EarthOrientation earth_orientation(Instant t, const EopValues &v)
{
    double x = 0.0, y = 0.0, s = 0.0;
    eraXys06a(t.tt1, t.tt2, &x, &y, &s);
    // IERS Conventions 2010, eq. 5.26: the observed offsets add to X, Y; s is
    // evaluated from the model X, Y (the offsets' effect on s is < 1 uas).
    double ut1_1 = 0.0, ut1_2 = 0.0;
    to_ut1_jd(t, v.ut1_minus_utc_s, ut1_1, ut1_2);
    return assemble(t, v, x + v.dx_rad, y + v.dy_rad, s, eraEra00(ut1_1, ut1_2));
}

EarthOrientationCache::EarthOrientationCache(const EopTable &eop, double node_step_s)
    : eop_(eop), step_d_(node_step_s / 86400.0)
{
    if (!(node_step_s > 0.0) || node_step_s > 86400.0) {
        throw std::invalid_argument("EarthOrientationCache: node step must be in (0, 86400] s");
    }
}

EarthOrientation EarthOrientationCache::at(Instant t)
{
    // Days since J2000 TT, split to keep precision.
    const double d = (t.tt1 - ERFA_DJ00) + t.tt2;
    // UTC: TT - UTC is constant over a UTC day without a leap second, so
    // the ERFA leap-second look-ups run once per day (on a leap-second day
    // every call takes the full ERFA route).
    if (!(d >= day_lo_ && d < day_hi_)) {
        const double mjd = std::floor(mjd_utc(t));
        const Instant start = instant_from_utc_jd(ERFA_DJM0, mjd);
        const Instant end = instant_from_utc_jd(ERFA_DJM0, mjd + 1.0);
        const double day_s = seconds_between(start, end);
        day_lo_ = (start.tt1 - ERFA_DJ00) + start.tt2;
        day_hi_ = (end.tt1 - ERFA_DJ00) + end.tt2;
        leap_day_ = std::fabs(day_s - 86400.0) > 1e-3;
        // TT - UTC [d]: start is TT at UTC = MJD mjd, whose whole days
        // instant_from_utc_jd keeps in tt1, so the difference is exact.
        tt_minus_utc_d_ = ((start.tt1 - ERFA_DJM0) - mjd) + start.tt2;
    }
    EopValues v;
    double era = 0.0;
    if (leap_day_) {
        v = eop_.at(t);
        double ut1_1 = 0.0, ut1_2 = 0.0;
        to_ut1_jd(t, v.ut1_minus_utc_s, ut1_1, ut1_2);
        era = eraEra00(ut1_1, ut1_2);
    } else {
        // UTC = TT - (TT - UTC), kept two-part (tt1 + small part).
        const double utc2 = t.tt2 - tt_minus_utc_d_;
        v = eop_.is_zero() ? EopValues{} : eop_.at_mjd_utc((t.tt1 - ERFA_DJM0) + utc2);
        era = eraEra00(t.tt1, utc2 + v.ut1_minus_utc_s / 86400.0);
    }
    const double k = std::floor(d / step_d_);
    if (k != node_index_) {
        const double d0 = k * step_d_;
        if (k == node_index_ + 1.0) {
            n0_ = n1_;
        } else {
            eraXys06a(ERFA_DJ00, d0, &n0_.x, &n0_.y, &n0_.s);
        }
        eraXys06a(ERFA_DJ00, d0 + step_d_, &n1_.x, &n1_.y, &n1_.s);
        node_index_ = k;
    }
    const double w = d / step_d_ - k;
    const double x = n0_.x + w * (n1_.x - n0_.x);
    const double y = n0_.y + w * (n1_.y - n0_.y);
    const double s = n0_.s + w * (n1_.s - n0_.s);
    return assemble(t, v, x + v.dx_rad, y + v.dy_rad, s, era);
}

Eigen::Vector3d geodetic_to_itrf_m(const Geodetic &g)
{
    if (!std::isfinite(g.lat_rad) || !std::isfinite(g.lon_rad) || !std::isfinite(g.height_m) ||
        std::fabs(g.lat_rad) > ERFA_DPI / 2.0 + 1e-15) {
        throw std::invalid_argument(
            "geodetic_to_itrf_m: latitude must be within +-90 deg and all values finite");
    }
    double xyz[3];
    const double lat = std::fmax(-ERFA_DPI / 2.0, std::fmin(ERFA_DPI / 2.0, g.lat_rad));
    if (eraGd2gc(ERFA_WGS84, g.lon_rad, lat, g.height_m, xyz) != 0) {
        throw std::invalid_argument("geodetic_to_itrf_m: ERFA rejected the point");
    }
    return Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
}

Geodetic itrf_to_geodetic(const Eigen::Vector3d &r_E_m)
{
    if (!r_E_m.allFinite() || r_E_m.norm() < 1.0) {
        throw std::invalid_argument(
            "itrf_to_geodetic: position must be finite and away from the geocentre");
    }
    double xyz[3] = {r_E_m.x(), r_E_m.y(), r_E_m.z()};
    Geodetic g;
    if (eraGc2gd(ERFA_WGS84, xyz, &g.lon_rad, &g.lat_rad, &g.height_m) != 0) {
        throw std::invalid_argument("itrf_to_geodetic: ERFA rejected the point");
    }
    // eraGc2gd (Fukushima 2006) leaves up to ~1e-11 rad of latitude error at
    // 2000 km height (20 um); two Newton steps on the normal condition
    // f(phi) = p sin(phi) - z cos(phi) - e^2 N sin(phi) cos(phi) = 0 bring
    // it to rounding level (Montenbruck & Gill 2000, sec. 5.3 for f).
    double a = 0.0, fl = 0.0;
    eraEform(ERFA_WGS84, &a, &fl);
    const double e2 = fl * (2.0 - fl);
    const double p = std::hypot(r_E_m.x(), r_E_m.y()), z = r_E_m.z();
    double phi = g.lat_rad;
    for (int i = 0; i < 2; ++i) {
        const double s = std::sin(phi), c = std::cos(phi);
        const double w2 = 1.0 - e2 * s * s;
        const double n = a / std::sqrt(w2);
        const double f = p * s - z * c - e2 * n * s * c;
        const double df = p * c + z * s - e2 * n * ((c * c - s * s) + e2 * s * s * c * c / w2);
        if (df != 0.0) {
            phi -= f / df;
        }
    }
    const double s = std::sin(phi), c = std::cos(phi);
    g.lat_rad = phi;
    g.height_m = p * c + z * s - a * std::sqrt(1.0 - e2 * s * s);
    return g;
}

Eigen::Matrix3d dcm_ned_from_itrf(double lat_rad, double lon_rad)
{
    const double sl = std::sin(lat_rad), cl = std::cos(lat_rad);
    const double so = std::sin(lon_rad), co = std::cos(lon_rad);
    Eigen::Matrix3d m;
    m << -sl * co, -sl * so, cl, //
        -so, co, 0.0,            //
        -cl * co, -cl * so, -sl;
    return m;
}

} // namespace adcs::sim
