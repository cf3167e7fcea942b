// SGP4/SDP4 analytical orbit propagation of TLE mean elements into the TEME
// frame (True Equator, Mean Equinox of date; see teme.hpp).
//
// The method is Hoots & Roehrich, "Models for Propagation of NORAD Element
// Sets", Spacetrack Report No. 3 (1980), with the corrections collected in
// Vallado, Crawford, Hujsak & Kelso, "Revisiting Spacetrack Report #3",
// AIAA 2006-6753: one merged SGP4/SDP4 ("SGP4" hereafter), WGS-72 constants,
// the 'improved' operation mode (GMST of the epoch from the IAU-82 formula,
// no AFSPC angle wrapping in the Lyddane branch), the deep-space resonance
// integrator restarted at epoch, and the published error codes. Written for
// this project from the equations; see docs/models/sgp4.md.
#pragma once

#include "adcs_sim/dynamics/tle.hpp"

#include <Eigen/Core>

#include <stdexcept>
#include <string>

namespace adcs::sim
{

// Earth constants of the propagator. SGP4 element sets are fitted with WGS-72,
// so wgs72 is the one to use with published TLEs (Vallado et al. 2006).
enum class Sgp4Gravity {
    wgs72,     // mu = 398600.8 km^3/s^2, Re = 6378.135 km, xke from mu and Re
    wgs72_old, // Spacetrack Report No. 3 values: xke = 0.0743669161 /min
    wgs84,     // mu = 398600.5, Re = 6378.137 km, EGM-96 J2, J3, J4 (not for fitted TLEs)
};

// The constants of one gravity model (Vallado et al. 2006).
struct Sgp4Constants {
    double mu_km3_s2;   // [km^3/s^2] gravitational parameter
    double radius_km;   // [km] equatorial radius (the method's distance unit)
    double xke_per_min; // [1/min] sqrt(mu / Re^3) in Earth radii and minutes
    double j2;          // [-] zonal harmonics
    double j3;          // [-]
    double j4;          // [-]
    double j3oj2;       // [-] J3 / J2
};
Sgp4Constants sgp4_constants(Sgp4Gravity gravity);

// Operation mode (Vallado et al., AIAA 2006-6753-Rev1): improved is the default
// and what the published verification output uses; afspc reproduces the
// Air Force Space Command code's sidereal time formula and angle wrapping.
enum class Sgp4Mode { improved, afspc };

// The error codes of the method (Vallado et al. 2006). Values match
// the published numbers; never renumber.
enum class Sgp4Status {
    ok = 0,
    mean_eccentricity_out_of_range = 1,      // mean e >= 1 or e < -0.001 after drag
    mean_motion_not_positive = 2,            // mean motion <= 0 after resonance/drag
    perturbed_eccentricity_out_of_range = 3, // lunar-solar perturbed e outside [0, 1]
    semi_latus_rectum_negative = 4,          // p = a (1 - e^2) < 0
    // 5 retired: "epoch elements are sub-orbital" (not raised since 2006).
    decayed = 6, // radius below one Earth radius
};

// Short name of a status ("decayed", ...), for messages.
const char *to_string(Sgp4Status status);

// Position and velocity in TEME, km and km/s as the method produces them.
struct TemeStateKm {
    Eigen::Vector3d r_TEME_km = Eigen::Vector3d::Zero();   // [km]
    Eigen::Vector3d v_TEME_km_s = Eigen::Vector3d::Zero(); // [km/s]
};

// One propagation result. When status != ok, state holds what the equations
// gave (for decayed: the sub-surface position; otherwise NaN).
struct Sgp4Result {
    Sgp4Status status = Sgp4Status::ok;
    TemeStateKm state;
};

// Thrown by Sgp4::propagate_or_throw.
class Sgp4Error : public std::runtime_error
{
  public:
    Sgp4Error(Sgp4Status status, double tsince_min, const std::string &what);
    Sgp4Status status() const { return status_; }
    double tsince_min() const { return tsince_min_; }

  private:
    Sgp4Status status_;
    double tsince_min_;
};

class Sgp4
{
  public:
    // Initialise from mean elements. Throws std::invalid_argument for elements
    // outside the domain of the method (non-finite values, e outside [0, 1),
    // mean motion <= 0, inclination outside [0, pi]). Errors that only show
    // when propagating (including at epoch) come from propagate().
    explicit Sgp4(const TleElements &elements, Sgp4Gravity gravity = Sgp4Gravity::wgs72,
                  Sgp4Mode mode = Sgp4Mode::improved);

    // Propagate tsince_min minutes from the element epoch (negative: before).
    // Status tells whether the state is valid; throws only
    // std::invalid_argument for a non-finite tsince_min. Const and
    // reentrant: the deep-space integrator restarts at epoch on every call
    // (its fixed 720 min grid makes this bit-identical to continuing it).
    Sgp4Result propagate(double tsince_min) const;

    // The same, throwing Sgp4Error (a std::runtime_error naming the satellite,
    // the time and the status) unless the status is ok.
    TemeStateKm propagate_or_throw(double tsince_min) const;

    // Element epoch as a two-part UTC Julian date.
    double epoch_utc_jd1() const { return epoch_jd1_; }
    double epoch_utc_jd2() const { return epoch_jd2_; }
    long satnum() const { return satnum_; }
    bool deep_space() const { return deep_; }

  private:
    // Lunar or solar coefficients of the long-period periodics (STR#3 DEEP,
    // "DPPER" terms): e2, e3 etc. multiply F2 = sin^2(f)/2 - 1/4 and
    // F3 = -sin(f) cos(f)/2 of the body's mean position.
    struct BodyPeriodics {
        double mean_anomaly_epoch_rad, mean_motion_rad_min, eccentricity;
        double e2, e3, i2, i3, l2, l3, l4, gh2, gh3, gh4, h2, h3;
    };
    enum class Resonance { none, one_day, half_day };

    void init_deep_space(double epoch_days_1950, double eccsq);
    // Lunar-solar secular rates and the resonance integration to time t_min,
    // applied to the drag-updated mean elements (STR#3 DEEP "DPSEC").
    void deep_secular(double t_min, double &em, double &argpm, double &inclm, double &mm,
                      double &nodem, double &nm) const;
    // Lunar-solar long-period periodics at t_min (STR#3 DEEP "DPPER", with
    // the Lyddane form below 0.2 rad inclination).
    void deep_periodics(double t_min, double &ep, double &inclp, double &nodep, double &argpp,
                        double &mp) const;

    long satnum_ = 0;
    double epoch_jd1_ = 0.0, epoch_jd2_ = 0.0;
    Sgp4Constants k_{};
    Sgp4Mode mode_ = Sgp4Mode::improved;

    // Mean elements at epoch (Brouwer mean motion after un-Kozai).
    double ecco_ = 0, inclo_ = 0, nodeo_ = 0, argpo_ = 0, mo_ = 0, no_ = 0, bstar_ = 0;
    double gsto_ = 0; // [rad] Greenwich sidereal angle at epoch
    // Near-Earth secular and drag coefficients (STR#3 sec. 6 notation).
    bool deep_ = false, simple_drag_ = false;
    double aycof_ = 0, con41_ = 0, cc1_ = 0, cc4_ = 0, cc5_ = 0, d2_ = 0, d3_ = 0, d4_ = 0;
    double delmo_ = 0, eta_ = 0, argpdot_ = 0, omgcof_ = 0, sinmao_ = 0, t2cof_ = 0, t3cof_ = 0,
           t4cof_ = 0, t5cof_ = 0, x1mth2_ = 0, x7thm1_ = 0, mdot_ = 0, nodedot_ = 0, xlcof_ = 0,
           xmcof_ = 0, nodecf_ = 0;
    // Deep space: lunar-solar periodics and secular rates, resonance terms.
    BodyPeriodics sun_{}, moon_{};
    double dedt_ = 0, didt_ = 0, dmdt_ = 0, domdt_ = 0, dnodt_ = 0;
    Resonance resonance_ = Resonance::none;
    double d2201_ = 0, d2211_ = 0, d3210_ = 0, d3222_ = 0, d4410_ = 0, d4422_ = 0, d5220_ = 0,
           d5232_ = 0, d5421_ = 0, d5433_ = 0, del1_ = 0, del2_ = 0, del3_ = 0;
    double xfact_ = 0, xlamo_ = 0;
};

} // namespace adcs::sim
