// SGP4/SDP4 from the equations of Spacetrack Report No. 3 (Hoots & Roehrich
// 1980, "STR#3" below; section numbers refer to it) with the corrections of
// Vallado, Crawford, Hujsak & Kelso, AIAA 2006-6753 ("V06" below). Symbols
// follow STR#3 where it names them (xke = k_e, ao = a_0'', no = n_0'', ...).
// Distances are in Earth radii and time in minutes inside the method; the
// result is scaled to km and km/s at the end, as the method defines.
#include "adcs_sim/dynamics/sgp4.hpp"

#include <erfa.h>

#include <cmath>
#include <limits>
#include <sstream>

namespace adcs::sim
{

namespace
{

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kDeg = kPi / 180.0;
constexpr double kMinPerDay = 1440.0;
constexpr double kTwoThirds = 2.0 / 3.0;
// JD of 1949 Dec 31 00:00 UT, the origin of the "days since 1950" epoch
// the deep-space theory counts from (STR#3 sec. 10, DEEP).
constexpr double kJd1950 = 2433281.5;

// Rotation rate of the Earth [rad/min] used by the resonance terms (STR#3 DEEP
// "RPTIM").
constexpr double kEarthRateRadMin = 4.37526908801129966e-3;

// Lunar and solar mean motions [rad/min] and orbit eccentricities (STR#3 DEEP
// ZNS, ZES, ZNL, ZEL).
constexpr double kSunMeanMotion = 1.19459e-5;
constexpr double kSunEcc = 0.01675;
constexpr double kMoonMeanMotion = 1.5835218e-4;
constexpr double kMoonEcc = 0.05490;

// Below 3 degrees inclination the node rate terms of the lunar-solar secular
// perturbation are dropped (STR#3 DEEP, 5.2359877E-2 rad).
constexpr double kSmallInclination = 5.2359877e-2;

// Direct (non-Lyddane) long-period periodics are used above this
// inclination; V06 keeps 0.2 rad and tests the perturbed value (its "Lyddane
// choice" cases 14128, 20413).
constexpr double kLyddaneInclination = 0.2;

} // namespace

const char *to_string(Sgp4Status status)
{
    switch (status) {
    case Sgp4Status::ok:
        return "ok";
    case Sgp4Status::mean_eccentricity_out_of_range:
        return "mean eccentricity out of range (error 1)";
    case Sgp4Status::mean_motion_not_positive:
        return "mean motion not positive (error 2)";
    case Sgp4Status::perturbed_eccentricity_out_of_range:
        return "perturbed eccentricity out of range (error 3)";
    case Sgp4Status::semi_latus_rectum_negative:
        return "semi-latus rectum negative (error 4)";
    case Sgp4Status::decayed:
        return "satellite decayed (error 6)";
    }
    return "unknown SGP4 status";
}

Sgp4Error::Sgp4Error(Sgp4Status status, double tsince_min, const std::string &what)
    : std::runtime_error(what), status_(status), tsince_min_(tsince_min)
{
}

namespace
{

// Per-body geometry of the lunar-solar theory: the s_i and z_ij factors of
// STR#3 DEEP (the block computed once for the Sun and once for the Moon).
struct BodyFactors {
    double s1, s2, s3, s4, s5, s6, s7;
    double z1, z2, z3, z11, z12, z13, z21, z22, z23, z31, z32, z33;
};

struct SatelliteAngles {
    double em, emsq, betasq, rtemsq, sinim, cosim, sinomm, cosomm, xnoi;
};

// zcosg..zsinh: cos/sin of the body's argument of perigee, inclination and
// node referred to the satellite's orbit frame; cc: the body's
// perturbation constant C1 (STR#3 DEEP C1SS, C1L).
BodyFactors body_factors(double zcosg, double zsing, double zcosi, double zsini, double zcosh,
                         double zsinh, double cc, const SatelliteAngles &s)
{
    // Direction cosines of the body's orbit in the satellite's node frame.
    const double a1 = zcosg * zcosh + zsing * zcosi * zsinh;
    const double a3 = -zsing * zcosh + zcosg * zcosi * zsinh;
    const double a7 = -zcosg * zsinh + zsing * zcosi * zcosh;
    const double a8 = zsing * zsini;
    const double a9 = zsing * zsinh + zcosg * zcosi * zcosh;
    const double a10 = zcosg * zsini;
    const double a2 = s.cosim * a7 + s.sinim * a8;
    const double a4 = s.cosim * a9 + s.sinim * a10;
    const double a5 = -s.sinim * a7 + s.cosim * a8;
    const double a6 = -s.sinim * a9 + s.cosim * a10;

    // ... and in the satellite's perigee frame.
    const double x1 = a1 * s.cosomm + a2 * s.sinomm;
    const double x2 = a3 * s.cosomm + a4 * s.sinomm;
    const double x3 = -a1 * s.sinomm + a2 * s.cosomm;
    const double x4 = -a3 * s.sinomm + a4 * s.cosomm;
    const double x5 = a5 * s.sinomm;
    const double x6 = a6 * s.sinomm;
    const double x7 = a5 * s.cosomm;
    const double x8 = a6 * s.cosomm;

    BodyFactors f{};
    f.z31 = 12.0 * x1 * x1 - 3.0 * x3 * x3;
    f.z32 = 24.0 * x1 * x2 - 6.0 * x3 * x4;
    f.z33 = 12.0 * x2 * x2 - 3.0 * x4 * x4;
    f.z1 = 3.0 * (a1 * a1 + a2 * a2) + f.z31 * s.emsq;
    f.z2 = 6.0 * (a1 * a3 + a2 * a4) + f.z32 * s.emsq;
    f.z3 = 3.0 * (a3 * a3 + a4 * a4) + f.z33 * s.emsq;
    f.z11 = -6.0 * a1 * a5 + s.emsq * (-24.0 * x1 * x7 - 6.0 * x3 * x5);
    f.z12 = -6.0 * (a1 * a6 + a3 * a5) +
            s.emsq * (-24.0 * (x2 * x7 + x1 * x8) - 6.0 * (x3 * x6 + x4 * x5));
    f.z13 = -6.0 * a3 * a6 + s.emsq * (-24.0 * x2 * x8 - 6.0 * x4 * x6);
    f.z21 = 6.0 * a2 * a5 + s.emsq * (24.0 * x1 * x5 - 6.0 * x3 * x7);
    f.z22 = 6.0 * (a4 * a5 + a2 * a6) +
            s.emsq * (24.0 * (x2 * x5 + x1 * x6) - 6.0 * (x4 * x7 + x3 * x8));
    f.z23 = 6.0 * a4 * a6 + s.emsq * (24.0 * x2 * x6 - 6.0 * x4 * x8);
    f.z1 = f.z1 + f.z1 + s.betasq * f.z31;
    f.z2 = f.z2 + f.z2 + s.betasq * f.z32;
    f.z3 = f.z3 + f.z3 + s.betasq * f.z33;
    f.s3 = cc * s.xnoi;
    f.s2 = -0.5 * f.s3 / s.rtemsq;
    f.s4 = f.s3 * s.rtemsq;
    f.s1 = -15.0 * s.em * f.s4;
    f.s5 = x1 * x3 + x2 * x4;
    f.s6 = x2 * x3 + x1 * x4;
    f.s7 = x2 * x4 - x1 * x3;
    return f;
}

// Secular rates [rad/min, 1/min] that one body contributes (STR#3 DEEP: SES,
// SIS, SLS, SGHS, SHS for the Sun; SEL.. for the Moon). dh is not yet divided
// by sin(i).
struct BodySecular {
    double de, di, dm, dgh, dh;
};

BodySecular body_secular(const BodyFactors &f, double zn, double emsq)
{
    BodySecular r{};
    r.de = f.s1 * zn * f.s5;
    r.di = f.s2 * zn * (f.z11 + f.z13);
    r.dm = -zn * f.s3 * (f.z1 + f.z3 - 14.0 - 6.0 * emsq);
    r.dgh = f.s4 * zn * (f.z31 + f.z33 - 6.0);
    r.dh = -zn * f.s2 * (f.z21 + f.z23);
    return r;
}

// Long-period increments of one body at time t (STR#3 DEEP, entry DPPER).
struct PeriodicIncrement {
    double e, i, l, gh, h;
};

} // namespace

Sgp4Constants sgp4_constants(Sgp4Gravity gravity)
{
    // WGS-72 and WGS-84 values as tabulated in V06; the original xke of
    // STR#3 sec. 11 (constants) for wgs72_old.
    double mu = 0.0;
    double re = 0.0;
    double xke = 0.0;
    double j2 = 0.001082616;
    double j3 = -0.00000253881;
    double j4 = -0.00000165597;
    switch (gravity) {
    case Sgp4Gravity::wgs72_old:
        mu = 398600.79964;
        re = 6378.135;
        xke = 0.0743669161;
        break;
    case Sgp4Gravity::wgs72:
        mu = 398600.8;
        re = 6378.135;
        xke = 60.0 / std::sqrt(re * re * re / mu);
        break;
    case Sgp4Gravity::wgs84:
        mu = 398600.5;
        re = 6378.137;
        xke = 60.0 / std::sqrt(re * re * re / mu);
        j2 = 0.00108262998905;
        j3 = -0.00000253215306;
        j4 = -0.00000161098761;
        break;
    }
    return {mu, re, xke, j2, j3, j4, j3 / j2};
}

namespace
{

// Long-period coefficient of the J3 term in L (STR#3 sec. 6, A_3,0 term),
// with the V06 guard against division by zero at i = 180 deg.
double j3_l_coefficient(double j3oj2, double sini, double cosi)
{
    const double den = (std::fabs(cosi + 1.0) > 1.5e-12) ? (1.0 + cosi) : 1.5e-12;
    return -0.25 * j3oj2 * sini * (3.0 + 5.0 * cosi) / den;
}

bool all_finite(const TleElements &e)
{
    return std::isfinite(e.inclination_deg) && std::isfinite(e.raan_deg) &&
           std::isfinite(e.eccentricity) && std::isfinite(e.arg_perigee_deg) &&
           std::isfinite(e.mean_anomaly_deg) && std::isfinite(e.mean_motion_rev_day) &&
           std::isfinite(e.bstar_per_earth_radii) && std::isfinite(e.epoch_utc_jd1) &&
           std::isfinite(e.epoch_utc_jd2);
}

Sgp4Result failed(Sgp4Status status)
{
    const double nan = std::numeric_limits<double>::quiet_NaN();
    Sgp4Result r;
    r.status = status;
    r.state.r_TEME_km.setConstant(nan);
    r.state.v_TEME_km_s.setConstant(nan);
    return r;
}

} // namespace

Sgp4::Sgp4(const TleElements &el, Sgp4Gravity gravity, Sgp4Mode mode)
    : satnum_(el.satnum), epoch_jd1_(el.epoch_utc_jd1), epoch_jd2_(el.epoch_utc_jd2),
      k_(sgp4_constants(gravity)), mode_(mode)
{
    std::ostringstream id;
    id << "SGP4 satellite " << el.satnum << ": ";
    if (!all_finite(el)) {
        throw std::invalid_argument(id.str() + "non-finite element");
    }
    if (!(el.eccentricity >= 0.0 && el.eccentricity < 1.0)) {
        throw std::invalid_argument(id.str() + "eccentricity " + std::to_string(el.eccentricity) +
                                    " outside [0, 1)");
    }
    if (!(el.mean_motion_rev_day > 0.0)) {
        throw std::invalid_argument(id.str() + "mean motion " +
                                    std::to_string(el.mean_motion_rev_day) + " rev/d not positive");
    }
    if (!(el.inclination_deg >= 0.0 && el.inclination_deg <= 180.0)) {
        throw std::invalid_argument(id.str() + "inclination " + std::to_string(el.inclination_deg) +
                                    " deg outside [0, 180]");
    }
    const double xke = k_.xke_per_min;
    const double re = k_.radius_km;
    const double j2 = k_.j2;

    ecco_ = el.eccentricity;
    inclo_ = el.inclination_deg * kDeg;
    nodeo_ = el.raan_deg * kDeg;
    argpo_ = el.arg_perigee_deg * kDeg;
    mo_ = el.mean_anomaly_deg * kDeg;
    bstar_ = el.bstar_per_earth_radii;
    // [rad/min]; divided by (1440 / 2 pi) rather than multiplied by its
    // inverse, to round as the reference code does (against python-sgp4 the
    // largest difference over the verification set drops from 4.1e-10 km to
    // 2.8e-10 km).
    const double no_kozai = el.mean_motion_rev_day / (kMinPerDay / kTwoPi);

    // Recover the Brouwer mean motion and semi-major axis from the Kozai mean
    // motion of the element set (STR#3 sec. 6, a_1, delta_1, a_0, delta_0, n_0'').
    const double eccsq = ecco_ * ecco_;
    const double omeosq = 1.0 - eccsq;
    const double rteosq = std::sqrt(omeosq);
    const double cosio = std::cos(inclo_);
    const double cosio2 = cosio * cosio;
    const double sinio = std::sin(inclo_);
    const double ak = std::pow(xke / no_kozai, kTwoThirds);
    const double d1 = 0.75 * j2 * (3.0 * cosio2 - 1.0) / (rteosq * omeosq);
    double del = d1 / (ak * ak);
    const double adel = ak * (1.0 - del * del - del * (1.0 / 3.0 + 134.0 * del * del / 81.0));
    del = d1 / (adel * adel);
    no_ = no_kozai / (1.0 + del);
    const double ao = std::pow(xke / no_, kTwoThirds);
    const double po = ao * omeosq;
    const double con42 = 1.0 - 5.0 * cosio2;
    con41_ = -con42 - cosio2 - cosio2; // 3 cos^2 i - 1
    const double posq = po * po;
    const double rp = ao * (1.0 - ecco_); // perigee radius [Earth radii]

    // Greenwich sidereal angle of the epoch (V06 Rev 1, operation modes). Improved mode:
    // IAU-82 GMST of the epoch taking UT1 = UTC, as the published method does.
    // AFSPC mode: the THETAG function of STR#3 sec. 10 from 1970 Jan 0.0.
    // The epoch enters the method only here and in the lunar-solar angles,
    // as days since 1950 formed from a one-part JD (V06 sgp4init interface:
    // JD rounded to ~4.7e-10 d). That rounding is kept on purpose: it is part
    // of the published verification output (up to 4 mm for the e = 0.97 case
    // 23333 if the two-part epoch were used instead). tsince does not depend
    // on it.
    const double epoch_jd = epoch_jd1_ + epoch_jd2_;
    const double epoch_1950_d = epoch_jd - kJd1950;
    if (mode_ == Sgp4Mode::improved) {
        gsto_ = eraGmst82(epoch_jd, 0.0);
    } else {
        const double ts70 = epoch_1950_d - 7305.0;
        const double ds70 = std::floor(ts70 + 1.0e-8);
        const double tfrac = ts70 - ds70;
        const double c1 = 1.72027916940703639e-2;
        const double thgr70 = 1.7321343856509374;
        const double fk5r = 5.07551419432269442e-15;
        gsto_ = std::fmod(thgr70 + c1 * ds70 + (c1 + kTwoPi) * tfrac + ts70 * ts70 * fk5r, kTwoPi);
        if (gsto_ < 0.0) {
            gsto_ += kTwoPi;
        }
    }

    // Atmospheric density model parameters s and (q0 - s)^4 (STR#3 sec. 6,
    // 78 km and 120 km altitude, in Earth radii), lowered for low perigees.
    simple_drag_ = rp < (220.0 / re + 1.0);
    double sfour = 78.0 / re + 1.0;
    double qzms24 = std::pow((120.0 - 78.0) / re, 4.0);
    const double perigee_km = (rp - 1.0) * re;
    if (perigee_km < 156.0) {
        sfour = perigee_km - 78.0;
        if (perigee_km < 98.0) {
            sfour = 20.0;
        }
        qzms24 = std::pow((120.0 - sfour) / re, 4.0);
        sfour = sfour / re + 1.0;
    }
    const double pinvsq = 1.0 / posq;
    const double tsi = 1.0 / (ao - sfour); // xi
    eta_ = ao * ecco_ * tsi;
    const double etasq = eta_ * eta_;
    const double eeta = ecco_ * eta_;
    const double psisq = std::fabs(1.0 - etasq);
    const double coef = qzms24 * std::pow(tsi, 4.0);
    const double coef1 = coef / std::pow(psisq, 3.5);
    // C1..C5 (STR#3 sec. 6).
    const double cc2 = coef1 * no_ *
                       (ao * (1.0 + 1.5 * etasq + eeta * (4.0 + etasq)) +
                        0.375 * j2 * tsi / psisq * con41_ * (8.0 + 3.0 * etasq * (8.0 + etasq)));
    cc1_ = bstar_ * cc2;
    double cc3 = 0.0;
    if (ecco_ > 1.0e-4) {
        cc3 = -2.0 * coef * tsi * k_.j3oj2 * no_ * sinio / ecco_;
    }
    x1mth2_ = 1.0 - cosio2;
    cc4_ = 2.0 * no_ * coef1 * ao * omeosq *
           (eta_ * (2.0 + 0.5 * etasq) + ecco_ * (0.5 + 2.0 * etasq) -
            j2 * tsi / (ao * psisq) *
                (-3.0 * con41_ * (1.0 - 2.0 * eeta + etasq * (1.5 - 0.5 * eeta)) +
                 0.75 * x1mth2_ * (2.0 * etasq - eeta * (1.0 + etasq)) * std::cos(2.0 * argpo_)));
    cc5_ = 2.0 * coef1 * ao * omeosq * (1.0 + 2.75 * (etasq + eeta) + eeta * etasq);

    // Secular rates of M, omega, Omega from J2 (to second order) and J4
    // (STR#3 sec. 6, Mdot, omega-dot, Omega-dot).
    const double cosio4 = cosio2 * cosio2;
    const double temp1 = 1.5 * j2 * pinvsq * no_;
    const double temp2 = 0.5 * temp1 * j2 * pinvsq;
    const double temp3 = -0.46875 * k_.j4 * pinvsq * pinvsq * no_;
    mdot_ = no_ + 0.5 * temp1 * rteosq * con41_ +
            0.0625 * temp2 * rteosq * (13.0 - 78.0 * cosio2 + 137.0 * cosio4);
    argpdot_ = -0.5 * temp1 * con42 + 0.0625 * temp2 * (7.0 - 114.0 * cosio2 + 395.0 * cosio4) +
               temp3 * (3.0 - 36.0 * cosio2 + 49.0 * cosio4);
    const double xhdot1 = -temp1 * cosio;
    nodedot_ =
        xhdot1 + (0.5 * temp2 * (4.0 - 19.0 * cosio2) + 2.0 * temp3 * (3.0 - 7.0 * cosio2)) * cosio;
    omgcof_ = bstar_ * cc3 * std::cos(argpo_);
    xmcof_ = 0.0;
    if (ecco_ > 1.0e-4) {
        xmcof_ = -kTwoThirds * coef * bstar_ / eeta;
    }
    nodecf_ = 3.5 * omeosq * xhdot1 * cc1_;
    t2cof_ = 1.5 * cc1_;
    xlcof_ = j3_l_coefficient(k_.j3oj2, sinio, cosio);
    aycof_ = -0.5 * k_.j3oj2 * sinio;
    delmo_ = std::pow(1.0 + eta_ * std::cos(mo_), 3.0);
    sinmao_ = std::sin(mo_);
    x7thm1_ = 7.0 * cosio2 - 1.0;

    // Periods of 225 min and more take the deep-space branch (STR#3 sec. 1: near-Earth below 225
    // min, SDP4 sec. 7).
    if (kTwoPi / no_ >= 225.0) {
        deep_ = true;
        simple_drag_ = true;
        init_deep_space(epoch_1950_d, eccsq);
    }

    if (!simple_drag_) {
        // D2..D4 and the t^3..t^5 coefficients of the drag terms (STR#3 sec. 6).
        const double cc1sq = cc1_ * cc1_;
        d2_ = 4.0 * ao * tsi * cc1sq;
        const double temp = d2_ * tsi * cc1_ / 3.0;
        d3_ = (17.0 * ao + sfour) * temp;
        d4_ = 0.5 * temp * ao * tsi * (221.0 * ao + 31.0 * sfour) * cc1_;
        t3cof_ = d2_ + 2.0 * cc1sq;
        t4cof_ = 0.25 * (3.0 * d3_ + cc1_ * (12.0 * d2_ + 10.0 * cc1sq));
        t5cof_ = 0.2 * (3.0 * d4_ + 12.0 * cc1_ * d3_ + 6.0 * d2_ * d2_ +
                        15.0 * cc1sq * (2.0 * d2_ + cc1sq));
    }
}

void Sgp4::init_deep_space(double epoch_1950_d, double eccsq)
{
    const double xke = k_.xke_per_min;
    SatelliteAngles s{};
    s.em = ecco_;
    s.emsq = eccsq;
    s.betasq = 1.0 - eccsq;
    s.rtemsq = std::sqrt(s.betasq);
    s.sinim = std::sin(inclo_);
    s.cosim = std::cos(inclo_);
    s.sinomm = std::sin(argpo_);
    s.cosomm = std::cos(argpo_);
    s.xnoi = 1.0 / no_;
    const double snodm = std::sin(nodeo_);
    const double cnodm = std::cos(nodeo_);

    // Lunar orbit at epoch from its mean node (STR#3 DEEP, DAY counted from
    // 1900 Jan 0.5; XNODCE, ZCOSIL, ZSINHL, GAM).
    const double day = epoch_1950_d + 18261.5;
    const double xnodce = std::fmod(4.5236020 - 9.2422029e-4 * day, kTwoPi);
    const double stem = std::sin(xnodce);
    const double ctem = std::cos(xnodce);
    const double zcosil = 0.91375164 - 0.03568096 * ctem;
    const double zsinil = std::sqrt(1.0 - zcosil * zcosil);
    const double zsinhl = 0.089683511 * stem / zsinil;
    const double zcoshl = std::sqrt(1.0 - zsinhl * zsinhl);
    const double gam = 5.8351514 + 0.0019443680 * day;
    double zx = 0.39785416 * stem / zsinil;
    const double zy = zcoshl * ctem + 0.91744867 * zsinhl * stem;
    zx = gam + std::atan2(zx, zy) - xnodce;
    const double zcosgl = std::cos(zx);
    const double zsingl = std::sin(zx);

    // Solar orbit: fixed ecliptic angles (STR#3 DEEP ZCOSGS, ZSINGS, ZCOSIS,
    // ZSINIS) and C1SS; lunar: C1L.
    const BodyFactors sf =
        body_factors(0.1945905, -0.98088458, 0.91744867, 0.39785416, cnodm, snodm, 2.9864797e-6, s);
    const BodyFactors mf =
        body_factors(zcosgl, zsingl, zcosil, zsinil, zcoshl * cnodm + zsinhl * snodm,
                     snodm * zcoshl - cnodm * zsinhl, 4.7968065e-7, s);

    auto periodics = [&](const BodyFactors &f, double zm0, double zn, double ze) {
        BodyPeriodics p{};
        p.mean_anomaly_epoch_rad = zm0;
        p.mean_motion_rad_min = zn;
        p.eccentricity = ze;
        p.e2 = 2.0 * f.s1 * f.s6;
        p.e3 = 2.0 * f.s1 * f.s7;
        p.i2 = 2.0 * f.s2 * f.z12;
        p.i3 = 2.0 * f.s2 * (f.z13 - f.z11);
        p.l2 = -2.0 * f.s3 * f.z2;
        p.l3 = -2.0 * f.s3 * (f.z3 - f.z1);
        p.l4 = -2.0 * f.s3 * (-21.0 - 9.0 * s.emsq) * ze;
        p.gh2 = 2.0 * f.s4 * f.z32;
        p.gh3 = 2.0 * f.s4 * (f.z33 - f.z31);
        p.gh4 = -18.0 * f.s4 * ze;
        p.h2 = -2.0 * f.s2 * f.z22;
        p.h3 = -2.0 * f.s2 * (f.z23 - f.z21);
        return p;
    };
    // Mean anomalies of Sun and Moon at epoch (STR#3 DEEP ZMOS, ZMOL).
    sun_ = periodics(sf, std::fmod(6.2565837 + 0.017201977 * day, kTwoPi), kSunMeanMotion, kSunEcc);
    moon_ = periodics(mf, std::fmod(4.7199672 + 0.22997150 * day - gam, kTwoPi), kMoonMeanMotion,
                      kMoonEcc);

    // Lunar-solar secular rates (STR#3 DEEP, DOT terms).
    const BodySecular ssec = body_secular(sf, kSunMeanMotion, eccsq);
    const BodySecular msec = body_secular(mf, kMoonMeanMotion, eccsq);
    const bool near_equatorial = inclo_ < kSmallInclination || inclo_ > kPi - kSmallInclination;
    double shs = near_equatorial ? 0.0 : ssec.dh;
    if (s.sinim != 0.0) {
        shs /= s.sinim;
    }
    const double sgs = ssec.dgh - s.cosim * shs;
    const double shll = near_equatorial ? 0.0 : msec.dh;
    dedt_ = ssec.de + msec.de;
    didt_ = ssec.di + msec.di;
    dmdt_ = ssec.dm + msec.dm;
    domdt_ = sgs + msec.dgh;
    dnodt_ = shs;
    if (s.sinim != 0.0) {
        domdt_ -= s.cosim / s.sinim * shll;
        dnodt_ += shll / s.sinim;
    }

    // Resonance classes (STR#3 DEEP): 24 h (n between 0.0034906585 and
    // 0.0052359877 rad/min) and 12 h with e >= 0.5 (8.26e-3..9.24e-3 rad/min).
    const double nm = no_;
    const double em = ecco_;
    if (nm > 0.0034906585 && nm < 0.0052359877) {
        resonance_ = Resonance::one_day;
    }
    if (nm >= 8.26e-3 && nm <= 9.24e-3 && em >= 0.5) {
        resonance_ = Resonance::half_day;
    }
    if (resonance_ == Resonance::none) {
        return;
    }
    const double theta = std::fmod(gsto_, kTwoPi);
    const double aonv = std::pow(nm / xke, kTwoThirds);
    const double cosim = s.cosim;
    const double sinim = s.sinim;
    const double xpidot = argpdot_ + nodedot_;

    if (resonance_ == Resonance::half_day) {
        // Geopotential resonance of 12 h orbits: eccentricity functions G_lmp
        // (polynomial fits in e) and inclination functions F_lmp (STR#3 DEEP).
        const double cosisq = cosim * cosim;
        const double emsq = eccsq;
        const double eoc = em * emsq;
        const double g201 = -0.306 - (em - 0.64) * 0.440;
        double g211 = 0, g310 = 0, g322 = 0, g410 = 0, g422 = 0, g520 = 0;
        double g521 = 0, g532 = 0, g533 = 0;
        if (em <= 0.65) {
            g211 = 3.616 - 13.2470 * em + 16.2900 * emsq;
            g310 = -19.302 + 117.3900 * em - 228.4190 * emsq + 156.5910 * eoc;
            g322 = -18.9068 + 109.7927 * em - 214.6334 * emsq + 146.5816 * eoc;
            g410 = -41.122 + 242.6940 * em - 471.0940 * emsq + 313.9530 * eoc;
            g422 = -146.407 + 841.8800 * em - 1629.014 * emsq + 1083.4350 * eoc;
            g520 = -532.114 + 3017.977 * em - 5740.032 * emsq + 3708.2760 * eoc;
        } else {
            g211 = -72.099 + 331.819 * em - 508.738 * emsq + 266.724 * eoc;
            g310 = -346.844 + 1582.851 * em - 2415.925 * emsq + 1246.113 * eoc;
            g322 = -342.585 + 1554.908 * em - 2366.899 * emsq + 1215.972 * eoc;
            g410 = -1052.797 + 4758.686 * em - 7193.992 * emsq + 3651.957 * eoc;
            g422 = -3581.690 + 16178.110 * em - 24462.770 * emsq + 12422.520 * eoc;
            if (em > 0.715) {
                g520 = -5149.66 + 29936.92 * em - 54087.36 * emsq + 31324.56 * eoc;
            } else {
                g520 = 1464.74 - 4664.75 * em + 3763.64 * emsq;
            }
        }
        if (em < 0.7) {
            g533 = -919.22770 + 4988.6100 * em - 9064.7700 * emsq + 5542.21 * eoc;
            g521 = -822.71072 + 4568.6173 * em - 8491.4146 * emsq + 5337.524 * eoc;
            g532 = -853.66600 + 4690.2500 * em - 8624.7700 * emsq + 5341.4 * eoc;
        } else {
            g533 = -37995.780 + 161616.52 * em - 229838.20 * emsq + 109377.94 * eoc;
            g521 = -51752.104 + 218913.95 * em - 309468.16 * emsq + 146349.42 * eoc;
            g532 = -40023.880 + 170470.89 * em - 242699.48 * emsq + 115605.82 * eoc;
        }
        const double sini2 = sinim * sinim;
        const double f220 = 0.75 * (1.0 + 2.0 * cosim + cosisq);
        const double f221 = 1.5 * sini2;
        const double f321 = 1.875 * sinim * (1.0 - 2.0 * cosim - 3.0 * cosisq);
        const double f322 = -1.875 * sinim * (1.0 + 2.0 * cosim - 3.0 * cosisq);
        const double f441 = 35.0 * sini2 * f220;
        const double f442 = 39.3750 * sini2 * sini2;
        const double f522 = 9.84375 * sinim *
                            (sini2 * (1.0 - 2.0 * cosim - 5.0 * cosisq) +
                             0.33333333 * (-2.0 + 4.0 * cosim + 6.0 * cosisq));
        const double f523 = sinim * (4.92187512 * sini2 * (-2.0 - 4.0 * cosim + 10.0 * cosisq) +
                                     6.56250012 * (1.0 + 2.0 * cosim - 3.0 * cosisq));
        const double f542 =
            29.53125 * sinim * (2.0 - 8.0 * cosim + cosisq * (-12.0 + 8.0 * cosim + 10.0 * cosisq));
        const double f543 =
            29.53125 * sinim * (-2.0 - 8.0 * cosim + cosisq * (12.0 + 8.0 * cosim - 10.0 * cosisq));
        // Resonance strengths Q22, Q32, Q44, Q52, Q54 (STR#3 DEEP ROOT22..ROOT54).
        const double root22 = 1.7891679e-6;
        const double root32 = 3.7393792e-7;
        const double root44 = 7.3636953e-9;
        const double root52 = 1.1428639e-7;
        const double root54 = 2.1765803e-9;
        double t1 = 3.0 * nm * nm * aonv * aonv;
        double t = t1 * root22;
        d2201_ = t * f220 * g201;
        d2211_ = t * f221 * g211;
        t1 *= aonv;
        t = t1 * root32;
        d3210_ = t * f321 * g310;
        d3222_ = t * f322 * g322;
        t1 *= aonv;
        t = 2.0 * t1 * root44;
        d4410_ = t * f441 * g410;
        d4422_ = t * f442 * g422;
        t1 *= aonv;
        t = t1 * root52;
        d5220_ = t * f522 * g520;
        d5232_ = t * f523 * g532;
        t = 2.0 * t1 * root54;
        d5421_ = t * f542 * g521;
        d5433_ = t * f543 * g533;
        xlamo_ = std::fmod(mo_ + nodeo_ + nodeo_ - theta - theta, kTwoPi);
        xfact_ = mdot_ + dmdt_ + 2.0 * (nodedot_ + dnodt_ - kEarthRateRadMin) - no_;
    } else {
        // Synchronous (24 h) resonance (STR#3 DEEP, Q22, Q31, Q33 terms).
        const double q22 = 1.7891679e-6;
        const double q31 = 2.1460748e-6;
        const double q33 = 2.2123015e-7;
        const double emsq = eccsq;
        const double g200 = 1.0 + emsq * (-2.5 + 0.8125 * emsq);
        const double g310 = 1.0 + 2.0 * emsq;
        const double g300 = 1.0 + emsq * (-6.0 + 6.60937 * emsq);
        const double f220 = 0.75 * (1.0 + cosim) * (1.0 + cosim);
        const double f311 = 0.9375 * sinim * sinim * (1.0 + 3.0 * cosim) - 0.75 * (1.0 + cosim);
        const double f330 = 1.875 * std::pow(1.0 + cosim, 3.0);
        const double base = 3.0 * nm * nm * aonv * aonv;
        del2_ = 2.0 * base * f220 * g200 * q22;
        del3_ = 3.0 * base * f330 * g300 * q33 * aonv;
        del1_ = base * f311 * g310 * q31 * aonv;
        xlamo_ = std::fmod(mo_ + nodeo_ + argpo_ - theta, kTwoPi);
        xfact_ = mdot_ + xpidot - kEarthRateRadMin + dmdt_ + domdt_ + dnodt_ - no_;
    }
}

void Sgp4::deep_secular(double t, double &em, double &argpm, double &inclm, double &mm,
                        double &nodem, double &nm) const
{
    em += dedt_ * t;
    inclm += didt_ * t;
    argpm += domdt_ * t;
    nodem += dnodt_ * t;
    mm += dmdt_ * t;
    if (resonance_ == Resonance::none) {
        return;
    }
    // Greenwich angle at t and the resonance integrator (STR#3 DEEP, DPSEC):
    // second-order Taylor steps of 720 min for the resonant angle lambda and
    // the mean motion, from epoch, then a partial step to t.
    const double theta = std::fmod(gsto_ + t * kEarthRateRadMin, kTwoPi);
    constexpr double kStep = 720.0;
    constexpr double kHalfStepSq = 0.5 * kStep * kStep;
    const double delt = (t > 0.0) ? kStep : -kStep;
    // Phase angles of the resonance terms (STR#3 DEEP FASX2..G54).
    const double fasx2 = 0.13130908, fasx4 = 2.8843198, fasx6 = 0.37448087;
    const double g22 = 5.7686396, g32 = 0.95240898, g44 = 1.8014998, g52 = 1.0508330,
                 g54 = 4.4108898;
    double xli = xlamo_;
    double xni = no_;
    double atime = 0.0;
    double xndt = 0.0;
    double xldot = 0.0;
    double xnddt = 0.0;
    double ft = 0.0;
    for (;;) {
        if (resonance_ == Resonance::one_day) {
            xndt = del1_ * std::sin(xli - fasx2) + del2_ * std::sin(2.0 * (xli - fasx4)) +
                   del3_ * std::sin(3.0 * (xli - fasx6));
            xnddt = del1_ * std::cos(xli - fasx2) + 2.0 * del2_ * std::cos(2.0 * (xli - fasx4)) +
                    3.0 * del3_ * std::cos(3.0 * (xli - fasx6));
        } else {
            const double xomi = argpo_ + argpdot_ * atime;
            const double x2omi = xomi + xomi;
            const double x2li = xli + xli;
            xndt = d2201_ * std::sin(x2omi + xli - g22) + d2211_ * std::sin(xli - g22) +
                   d3210_ * std::sin(xomi + xli - g32) + d3222_ * std::sin(-xomi + xli - g32) +
                   d4410_ * std::sin(x2omi + x2li - g44) + d4422_ * std::sin(x2li - g44) +
                   d5220_ * std::sin(xomi + xli - g52) + d5232_ * std::sin(-xomi + xli - g52) +
                   d5421_ * std::sin(xomi + x2li - g54) + d5433_ * std::sin(-xomi + x2li - g54);
            xnddt = d2201_ * std::cos(x2omi + xli - g22) + d2211_ * std::cos(xli - g22) +
                    d3210_ * std::cos(xomi + xli - g32) + d3222_ * std::cos(-xomi + xli - g32) +
                    d5220_ * std::cos(xomi + xli - g52) + d5232_ * std::cos(-xomi + xli - g52) +
                    2.0 * (d4410_ * std::cos(x2omi + x2li - g44) + d4422_ * std::cos(x2li - g44) +
                           d5421_ * std::cos(xomi + x2li - g54) +
                           d5433_ * std::cos(-xomi + x2li - g54));
        }
        xldot = xni + xfact_;
        xnddt *= xldot;
        if (std::fabs(t - atime) < kStep) {
            ft = t - atime;
            break;
        }
        xli += xldot * delt + xndt * kHalfStepSq;
        xni += xndt * delt + xnddt * kHalfStepSq;
        atime += delt;
    }
    nm = xni + xndt * ft + xnddt * ft * ft * 0.5;
    const double xl = xli + xldot * ft + xndt * ft * ft * 0.5;
    if (resonance_ == Resonance::one_day) {
        mm = xl - nodem - argpm + theta;
    } else {
        mm = xl - 2.0 * nodem + 2.0 * theta;
    }
}

void Sgp4::deep_periodics(double t, double &ep, double &inclp, double &nodep, double &argpp,
                          double &mp) const
{
    // Both bodies: F2, F3 of the body's true anomaly from its mean anomaly to
    // first order in its eccentricity (STR#3 DEEP, DPPER).
    PeriodicIncrement sum{0.0, 0.0, 0.0, 0.0, 0.0};
    for (const BodyPeriodics *b : {&sun_, &moon_}) {
        const double zm = b->mean_anomaly_epoch_rad + b->mean_motion_rad_min * t;
        const double zf = zm + 2.0 * b->eccentricity * std::sin(zm);
        const double sinzf = std::sin(zf);
        const double f2 = 0.5 * sinzf * sinzf - 0.25;
        const double f3 = -0.5 * sinzf * std::cos(zf);
        sum.e += b->e2 * f2 + b->e3 * f3;
        sum.i += b->i2 * f2 + b->i3 * f3;
        sum.l += b->l2 * f2 + b->l3 * f3 + b->l4 * sinzf;
        sum.gh += b->gh2 * f2 + b->gh3 * f3 + b->gh4 * sinzf;
        sum.h += b->h2 * f2 + b->h3 * f3;
    }
    inclp += sum.i;
    ep += sum.e;
    const double sinip = std::sin(inclp);
    const double cosip = std::cos(inclp);
    if (inclp >= kLyddaneInclination) {
        const double ph = sum.h / sinip;
        argpp += sum.gh - cosip * ph;
        nodep += ph;
        mp += sum.l;
        return;
    }
    // Lyddane's non-singular form for small inclination: perturb
    // (sin i sin Omega, sin i cos Omega) and the mean longitude instead of
    // Omega and omega (STR#3 DEEP; V06 on the quadrant of Omega).
    const double sinop = std::sin(nodep);
    const double cosop = std::cos(nodep);
    const double alfdp = sinip * sinop + (sum.h * cosop + sum.i * cosip * sinop);
    const double betdp = sinip * cosop + (-sum.h * sinop + sum.i * cosip * cosop);
    nodep = std::fmod(nodep, kTwoPi);
    if (mode_ == Sgp4Mode::afspc && nodep < 0.0) {
        nodep += kTwoPi;
    }
    const double xls = mp + argpp + cosip * nodep + (sum.l + sum.gh - sum.i * nodep * sinip);
    const double xnoh = nodep;
    nodep = std::atan2(alfdp, betdp);
    if (mode_ == Sgp4Mode::afspc && nodep < 0.0) {
        nodep += kTwoPi;
    }
    if (std::fabs(xnoh - nodep) > kPi) {
        nodep += (nodep < xnoh) ? kTwoPi : -kTwoPi;
    }
    mp += sum.l;
    argpp = xls - mp - cosip * nodep;
}

Sgp4Result Sgp4::propagate(double t) const
{
    if (!std::isfinite(t)) {
        throw std::invalid_argument("SGP4: non-finite tsince");
    }
    const double xke = k_.xke_per_min;
    const double j2 = k_.j2;

    // Secular gravity and atmospheric drag (STR#3 sec. 6).
    const double xmdf = mo_ + mdot_ * t;
    const double argpdf = argpo_ + argpdot_ * t;
    const double nodedf = nodeo_ + nodedot_ * t;
    double argpm = argpdf;
    double mm = xmdf;
    const double t2 = t * t;
    double nodem = nodedf + nodecf_ * t2;
    double tempa = 1.0 - cc1_ * t;
    double tempe = bstar_ * cc4_ * t;
    double templ = t2cof_ * t2;
    if (!simple_drag_) {
        const double delomg = omgcof_ * t;
        const double delmtemp = 1.0 + eta_ * std::cos(xmdf);
        const double delm = xmcof_ * (delmtemp * delmtemp * delmtemp - delmo_);
        const double temp = delomg + delm;
        mm = xmdf + temp;
        argpm = argpdf - temp;
        const double t3 = t2 * t;
        const double t4 = t3 * t;
        tempa = tempa - d2_ * t2 - d3_ * t3 - d4_ * t4;
        tempe += bstar_ * cc5_ * (std::sin(mm) - sinmao_);
        templ = templ + t3cof_ * t3 + t4 * (t4cof_ + t * t5cof_);
    }
    double nm = no_;
    double em = ecco_;
    double inclm = inclo_;
    if (deep_) {
        deep_secular(t, em, argpm, inclm, mm, nodem, nm);
    }
    if (nm <= 0.0) {
        return failed(Sgp4Status::mean_motion_not_positive);
    }
    const double am = std::pow(xke / nm, kTwoThirds) * tempa * tempa;
    nm = xke / std::pow(am, 1.5);
    em -= tempe;
    // V06: -0.001 tolerance, then clamp to 1e-6.
    if (em >= 1.0 || em < -0.001) {
        return failed(Sgp4Status::mean_eccentricity_out_of_range);
    }
    if (em < 1.0e-6) {
        em = 1.0e-6;
    }
    mm += no_ * templ;
    double xlm = mm + argpm + nodem;
    nodem = std::fmod(nodem, kTwoPi);
    argpm = std::fmod(argpm, kTwoPi);
    xlm = std::fmod(xlm, kTwoPi);
    mm = std::fmod(xlm - argpm - nodem, kTwoPi);

    double ep = em;
    double xincp = inclm;
    double argpp = argpm;
    double nodep = nodem;
    double mp = mm;
    double sinip = std::sin(inclm);
    double cosip = std::cos(inclm);
    double aycof = aycof_;
    double xlcof = xlcof_;
    double con41 = con41_;
    double x1mth2 = x1mth2_;
    double x7thm1 = x7thm1_;
    if (deep_) {
        deep_periodics(t, ep, xincp, nodep, argpp, mp);
        if (xincp < 0.0) {
            xincp = -xincp;
            nodep += kPi;
            argpp -= kPi;
        }
        if (ep < 0.0 || ep > 1.0) {
            return failed(Sgp4Status::perturbed_eccentricity_out_of_range);
        }
        sinip = std::sin(xincp);
        cosip = std::cos(xincp);
        aycof = -0.5 * k_.j3oj2 * sinip;
        xlcof = j3_l_coefficient(k_.j3oj2, sinip, cosip);
        const double cosisq = cosip * cosip;
        con41 = 3.0 * cosisq - 1.0;
        x1mth2 = 1.0 - cosisq;
        x7thm1 = 7.0 * cosisq - 1.0;
    }

    // Long-period J3 periodics in the (e cos w, e sin w, L) variables (STR#3 sec. 6).
    const double axnl = ep * std::cos(argpp);
    double temp = 1.0 / (am * (1.0 - ep * ep));
    const double aynl = ep * std::sin(argpp) + temp * aycof;
    const double xl = mp + argpp + nodep + temp * xlcof * axnl;

    // Kepler's equation for E + w (STR#3 sec. 6), Newton steps limited to
    // 0.95 rad (V06), at most 10 iterations, to 1e-12 rad.
    const double u = std::fmod(xl - nodep, kTwoPi);
    double eo1 = u;
    double sineo1 = 0.0;
    double coseo1 = 1.0;
    double tem5 = 9999.9;
    for (int k = 0; k < 10 && std::fabs(tem5) >= 1.0e-12; ++k) {
        sineo1 = std::sin(eo1);
        coseo1 = std::cos(eo1);
        tem5 = (u - aynl * coseo1 + axnl * sineo1 - eo1) / (1.0 - coseo1 * axnl - sineo1 * aynl);
        if (std::fabs(tem5) >= 0.95) {
            tem5 = (tem5 > 0.0) ? 0.95 : -0.95;
        }
        eo1 += tem5;
    }

    // Short-period J2 periodics and the state (STR#3 sec. 6).
    const double ecose = axnl * coseo1 + aynl * sineo1;
    const double esine = axnl * sineo1 - aynl * coseo1;
    const double el2 = axnl * axnl + aynl * aynl;
    const double pl = am * (1.0 - el2);
    if (pl < 0.0) {
        return failed(Sgp4Status::semi_latus_rectum_negative);
    }
    const double rl = am * (1.0 - ecose);
    const double rdotl = std::sqrt(am) * esine / rl;
    const double rvdotl = std::sqrt(pl) / rl;
    const double betal = std::sqrt(1.0 - el2);
    temp = esine / (1.0 + betal);
    const double sinu = am / rl * (sineo1 - aynl - axnl * temp);
    const double cosu = am / rl * (coseo1 - axnl + aynl * temp);
    double su = std::atan2(sinu, cosu);
    const double sin2u = (cosu + cosu) * sinu;
    const double cos2u = 1.0 - 2.0 * sinu * sinu;
    temp = 1.0 / pl;
    const double temp1 = 0.5 * j2 * temp;
    const double temp2 = temp1 * temp;

    const double mrt = rl * (1.0 - 1.5 * temp2 * betal * con41) + 0.5 * temp1 * x1mth2 * cos2u;
    su -= 0.25 * temp2 * x7thm1 * sin2u;
    const double xnode = nodep + 1.5 * temp2 * cosip * sin2u;
    const double xinc = xincp + 1.5 * temp2 * cosip * sinip * cos2u;
    const double mvt = rdotl - nm * temp1 * x1mth2 * sin2u / xke;
    const double rvdot = rvdotl + nm * temp1 * (x1mth2 * cos2u + 1.5 * con41) / xke;

    // Orientation vectors U (radial) and V (along-track) (STR#3 sec. 6).
    const double sinsu = std::sin(su);
    const double cossu = std::cos(su);
    const double snod = std::sin(xnode);
    const double cnod = std::cos(xnode);
    const double sini = std::sin(xinc);
    const double cosi = std::cos(xinc);
    const double xmx = -snod * cosi;
    const double xmy = cnod * cosi;
    const Eigen::Vector3d uvec(xmx * sinsu + cnod * cossu, xmy * sinsu + snod * cossu,
                               sini * sinsu);
    const Eigen::Vector3d vvec(xmx * cossu - cnod * sinsu, xmy * cossu - snod * sinsu,
                               sini * cossu);
    const double vkmpersec = k_.radius_km * xke / 60.0;

    Sgp4Result result;
    result.state.r_TEME_km = mrt * k_.radius_km * uvec;
    result.state.v_TEME_km_s = (mvt * uvec + rvdot * vvec) * vkmpersec;
    // Radius below one Earth radius: decayed (V06 error 6); the state is kept.
    result.status = (mrt < 1.0) ? Sgp4Status::decayed : Sgp4Status::ok;
    return result;
}

TemeStateKm Sgp4::propagate_or_throw(double tsince_min) const
{
    const Sgp4Result r = propagate(tsince_min);
    if (r.status != Sgp4Status::ok) {
        std::ostringstream msg;
        msg << "SGP4 satellite " << satnum_ << " at tsince " << tsince_min
            << " min: " << to_string(r.status);
        throw Sgp4Error(r.status, tsince_min, msg.str());
    }
    return r.state;
}

} // namespace adcs::sim
