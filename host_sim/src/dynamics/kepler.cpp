// Keplerian elements and Kepler's equation (kepler.hpp).
#include "adcs_sim/dynamics/kepler.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace adcs::sim
{

namespace
{

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

double wrap_two_pi(double a)
{
    double w = std::fmod(a, kTwoPi);
    if (w < 0.0) {
        w += kTwoPi;
    }
    return w >= kTwoPi ? 0.0 : w;
}

double wrap_pi(double a)
{
    double w = wrap_two_pi(a);
    return w > kPi ? w - kTwoPi : w;
}

void check_e(double e, const char *who)
{
    if (!(e >= 0.0 && e < 1.0)) {
        std::ostringstream msg;
        msg << who << ": eccentricity " << e
            << " outside [0, 1) (only elliptic orbits are supported)";
        throw std::invalid_argument(msg.str());
    }
}

} // namespace

double eccentric_from_mean_anomaly(double mean_rad, double e)
{
    check_e(e, "eccentric_from_mean_anomaly");
    if (!std::isfinite(mean_rad)) {
        throw std::invalid_argument("eccentric_from_mean_anomaly: mean anomaly is not finite");
    }
    const double m = wrap_pi(mean_rad);
    const double turns = mean_rad - m; // multiple of 2 pi, restored at the end
    // Newton on f(E) = E - e sin E - M from E0 = M + e sin M (e < 0.8) or
    // E0 = +-pi (Montenbruck & Gill 2000, sec. 2.2.3); f is monotonic for
    // e < 1, so Newton converges from these starters.
    double ecc = e < 0.8 ? m + e * std::sin(m) : (m >= 0.0 ? kPi : -kPi);
    for (int k = 0; k < 50; ++k) {
        const double f = ecc - e * std::sin(ecc) - m;
        const double fp = 1.0 - e * std::cos(ecc);
        const double d = f / fp;
        ecc -= d;
        if (std::abs(d) <= 4e-16 * std::max(1.0, std::abs(ecc))) {
            break;
        }
    }
    return ecc + turns;
}

double true_from_eccentric_anomaly(double ecc_rad, double e)
{
    check_e(e, "true_from_eccentric_anomaly");
    /* Montenbruck & Gill 2000, eq. 2.43 (half-angle form avoids the quadrant problem) */
    // Evaluated on E reduced to (-pi, pi] so that nu lands in the same
    // revolution as E; the whole turns are added back.
    const double ew = wrap_pi(ecc_rad);
    const double nu = 2.0 * std::atan2(std::sqrt(1.0 + e) * std::sin(0.5 * ew),
                                       std::sqrt(1.0 - e) * std::cos(0.5 * ew));
    return nu + (ecc_rad - ew);
}

double eccentric_from_true_anomaly(double nu_rad, double e)
{
    check_e(e, "eccentric_from_true_anomaly");
    const double nw = wrap_pi(nu_rad);
    const double ecc = 2.0 * std::atan2(std::sqrt(1.0 - e) * std::sin(0.5 * nw),
                                        std::sqrt(1.0 + e) * std::cos(0.5 * nw));
    return ecc + (nu_rad - nw);
}

double mean_from_true_anomaly(double nu_rad, double e)
{
    const double ecc = eccentric_from_true_anomaly(nu_rad, e);
    return ecc - e * std::sin(ecc); /* Kepler's equation, Montenbruck & Gill 2000, eq. 2.42 */
}

double true_from_mean_anomaly(double mean_rad, double e)
{
    return true_from_eccentric_anomaly(eccentric_from_mean_anomaly(mean_rad, e), e);
}

void cartesian_from_kepler(const KeplerElements &el, double mu_m3_s2, Eigen::Vector3d &r_m,
                           Eigen::Vector3d &v_m_s)
{
    if (!(mu_m3_s2 > 0.0) || !std::isfinite(mu_m3_s2)) {
        throw std::invalid_argument("cartesian_from_kepler: mu must be positive and finite");
    }
    if (!(el.a_m > 0.0) || !std::isfinite(el.a_m)) {
        throw std::invalid_argument("cartesian_from_kepler: semi-major axis " +
                                    std::to_string(el.a_m) + " m must be positive and finite");
    }
    check_e(el.e, "cartesian_from_kepler");
    if (!std::isfinite(el.i_rad) || !std::isfinite(el.raan_rad) || !std::isfinite(el.argp_rad) ||
        !std::isfinite(el.nu_rad)) {
        throw std::invalid_argument("cartesian_from_kepler: an angle is not finite");
    }
    /* Perifocal position and velocity, Vallado 2013, algorithm 10 */
    const double p = el.a_m * (1.0 - el.e * el.e);
    const double cnu = std::cos(el.nu_rad), snu = std::sin(el.nu_rad);
    const double rad = p / (1.0 + el.e * cnu);
    const double sq = std::sqrt(mu_m3_s2 / p);
    const Eigen::Vector3d r_pqw(rad * cnu, rad * snu, 0.0);
    const Eigen::Vector3d v_pqw(-sq * snu, sq * (el.e + cnu), 0.0);
    // PQW -> inertial: R3(-raan) R1(-i) R3(-argp).
    const Eigen::Matrix3d rot = (Eigen::AngleAxisd(el.raan_rad, Eigen::Vector3d::UnitZ()) *
                                 Eigen::AngleAxisd(el.i_rad, Eigen::Vector3d::UnitX()) *
                                 Eigen::AngleAxisd(el.argp_rad, Eigen::Vector3d::UnitZ()))
                                    .toRotationMatrix();
    r_m = rot * r_pqw;
    v_m_s = rot * v_pqw;
}

KeplerElements kepler_from_cartesian(const Eigen::Vector3d &r_m, const Eigen::Vector3d &v_m_s,
                                     double mu_m3_s2)
{
    if (!(mu_m3_s2 > 0.0) || !std::isfinite(mu_m3_s2)) {
        throw std::invalid_argument("kepler_from_cartesian: mu must be positive and finite");
    }
    if (!r_m.allFinite() || !v_m_s.allFinite()) {
        throw std::invalid_argument("kepler_from_cartesian: state is not finite");
    }
    const double rn = r_m.norm();
    if (rn == 0.0) {
        throw std::invalid_argument("kepler_from_cartesian: position is zero");
    }
    /* Vallado 2013, algorithm 9 (RV2COE) */
    const Eigen::Vector3d h = r_m.cross(v_m_s);
    const double hn = h.norm();
    if (hn <= 1e-12 * rn * v_m_s.norm() || hn == 0.0) {
        throw std::invalid_argument(
            "kepler_from_cartesian: position and velocity are parallel (rectilinear orbit)");
    }
    const double v2 = v_m_s.squaredNorm();
    const double energy = 0.5 * v2 - mu_m3_s2 / rn;
    if (!(energy < 0.0)) {
        throw std::invalid_argument(
            "kepler_from_cartesian: orbit is not elliptic (specific energy " +
            std::to_string(energy) + " J/kg >= 0)");
    }
    const Eigen::Vector3d evec = ((v2 - mu_m3_s2 / rn) * r_m - r_m.dot(v_m_s) * v_m_s) / mu_m3_s2;
    KeplerElements el;
    el.a_m = -mu_m3_s2 / (2.0 * energy);
    el.e = evec.norm();
    check_e(el.e, "kepler_from_cartesian");
    el.i_rad = std::atan2(std::hypot(h.x(), h.y()), h.z());
    const Eigen::Vector3d node(-h.y(), h.x(), 0.0); // z x h
    const double nn = node.norm();
    const bool circular = el.e < kCircularTolerance;
    const bool equatorial =
        el.i_rad < kEquatorialTolerance || kPi - el.i_rad < kEquatorialTolerance;
    // Angles measured in the orbital plane, in the sense of motion, from a
    // reference direction: atan2 with the angular-momentum unit vector gives
    // the right quadrant without acos precision loss.
    const Eigen::Vector3d w = h / hn;
    auto angle_from = [&w](const Eigen::Vector3d &from, const Eigen::Vector3d &to) {
        return std::atan2(w.dot(from.cross(to)), from.dot(to));
    };
    Eigen::Vector3d ref; // direction of zero anomaly-plus-argp
    if (equatorial) {
        el.raan_rad = 0.0;
        ref = Eigen::Vector3d::UnitX();
    } else {
        el.raan_rad = wrap_two_pi(std::atan2(node.y(), node.x()));
        ref = node / nn;
    }
    // Retrograde equatorial orbits (i = pi, raan = 0): angle_from measures
    // about w = -z, and R3(0) R1(pi) R3(argp) maps the perifocal x axis to
    // (cos argp, -sin argp, 0), the same angle: no special case needed.
    if (circular) {
        // argp = 0 and the anomaly is the argument of latitude (or true
        // longitude); e is kept as computed. The position this reproduces
        // differs from the input by at most 2 a e (< 0.2 mm for LEO at the
        // tolerance).
        el.argp_rad = 0.0;
        el.nu_rad = wrap_two_pi(angle_from(ref, r_m));
    } else {
        el.argp_rad = wrap_two_pi(angle_from(ref, evec));
        el.nu_rad = wrap_two_pi(angle_from(evec, r_m));
    }
    return el;
}

void kepler_propagate(const Eigen::Vector3d &r0_m, const Eigen::Vector3d &v0_m_s, double mu_m3_s2,
                      double dt_s, Eigen::Vector3d &r_m, Eigen::Vector3d &v_m_s)
{
    if (!std::isfinite(dt_s)) {
        throw std::invalid_argument("kepler_propagate: dt is not finite");
    }
    KeplerElements el = kepler_from_cartesian(r0_m, v0_m_s, mu_m3_s2);
    const double n =
        std::sqrt(mu_m3_s2 / (el.a_m * el.a_m * el.a_m)); /* mean motion, M&G eq. 2.36 */
    const double m0 = mean_from_true_anomaly(el.nu_rad, el.e);
    // Reduce n dt modulo 2 pi before adding to keep the anomaly small.
    const double dm = std::fmod(n * dt_s, kTwoPi);
    el.nu_rad = true_from_mean_anomaly(m0 + dm, el.e);
    cartesian_from_kepler(el, mu_m3_s2, r_m, v_m_s);
}

} // namespace adcs::sim
