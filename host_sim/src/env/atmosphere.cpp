#include "adcs_sim/env/atmosphere.hpp"

#include "adcs_sim/env/frames.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>

namespace adcs::sim
{

namespace
{

// Montenbruck & Gill 2000, Table 3.8: Harris-Priester minimum and maximum
// densities for mean solar activity (published in g/km^3; here in kg/m^3,
// 1 g/km^3 = 1e-12 kg/m^3).
struct Row {
    double h_m;     // [m] height
    double rho_min; // [kg/m^3] antapex density
    double rho_max; // [kg/m^3] apex density
};
constexpr Row kTable[] = {
    {100e3, 4.974e-07, 4.974e-07}, {120e3, 2.490e-08, 2.490e-08},  {130e3, 8.377e-09, 8.710e-09},
    {140e3, 3.899e-09, 4.059e-09}, {150e3, 2.122e-09, 2.215e-09},  {160e3, 1.263e-09, 1.344e-09},
    {170e3, 8.008e-10, 8.758e-10}, {180e3, 5.283e-10, 6.010e-10},  {190e3, 3.617e-10, 4.297e-10},
    {200e3, 2.557e-10, 3.162e-10}, {210e3, 1.839e-10, 2.396e-10},  {220e3, 1.341e-10, 1.853e-10},
    {230e3, 9.949e-11, 1.455e-10}, {240e3, 7.488e-11, 1.157e-10},  {250e3, 5.709e-11, 9.308e-11},
    {260e3, 4.403e-11, 7.555e-11}, {270e3, 3.430e-11, 6.182e-11},  {280e3, 2.697e-11, 5.095e-11},
    {290e3, 2.139e-11, 4.226e-11}, {300e3, 1.708e-11, 3.526e-11},  {320e3, 1.099e-11, 2.511e-11},
    {340e3, 7.214e-12, 1.819e-11}, {360e3, 4.824e-12, 1.337e-11},  {380e3, 3.274e-12, 9.955e-12},
    {400e3, 2.249e-12, 7.492e-12}, {420e3, 1.558e-12, 5.684e-12},  {440e3, 1.091e-12, 4.355e-12},
    {460e3, 7.701e-13, 3.362e-12}, {480e3, 5.474e-13, 2.612e-12},  {500e3, 3.916e-13, 2.042e-12},
    {520e3, 2.819e-13, 1.605e-12}, {540e3, 2.042e-13, 1.267e-12},  {560e3, 1.488e-13, 1.005e-12},
    {580e3, 1.092e-13, 7.997e-13}, {600e3, 8.070e-14, 6.390e-13},  {620e3, 6.012e-14, 5.123e-13},
    {640e3, 4.519e-14, 4.121e-13}, {660e3, 3.430e-14, 3.325e-13},  {680e3, 2.632e-14, 2.691e-13},
    {700e3, 2.043e-14, 2.185e-13}, {720e3, 1.607e-14, 1.779e-13},  {740e3, 1.281e-14, 1.452e-13},
    {760e3, 1.036e-14, 1.190e-13}, {780e3, 8.496e-15, 9.776e-14},  {800e3, 7.069e-15, 8.059e-14},
    {840e3, 4.680e-15, 5.741e-14}, {880e3, 3.200e-15, 4.210e-14},  {920e3, 2.210e-15, 3.130e-14},
    {960e3, 1.560e-15, 2.360e-14}, {1000e3, 1.150e-15, 1.810e-14},
};
constexpr std::size_t kRows = std::size(kTable);

constexpr double kE2 = kWgs84F * (2.0 - kWgs84F); // [-] first eccentricity squared

void check_position(const Eigen::Vector3d &r, const char *who)
{
    const double n = r.norm();
    if (!std::isfinite(n) || n < 100e3) {
        throw std::invalid_argument(std::string(who) +
                                    ": position must be finite and at least 100 km from the "
                                    "Earth's centre, |r| = " +
                                    std::to_string(n) + " m");
    }
}

} // namespace

double wgs84_geodetic_height_m(const Eigen::Vector3d &r_E_m)
{
    check_position(r_E_m, "wgs84_geodetic_height_m");
    // ERFA eraGc2gd (WGS84) through the frames module: one geodetic conversion
    // for the whole simulator.
    return itrf_to_geodetic(r_E_m).height_m;
}

double wgs84_radial_height_m(const Eigen::Vector3d &r_E_m)
{
    check_position(r_E_m, "wgs84_radial_height_m");
    const double r = r_E_m.norm();
    const double sin_phi = r_E_m.z() / r;
    const double cos2 = 1.0 - sin_phi * sin_phi;
    return r - kWgs84A_m * std::sqrt((1.0 - kE2) / (1.0 - kE2 * cos2));
}

HarrisPriester::HarrisPriester(double cos_exponent) : n_(cos_exponent)
{
    if (!std::isfinite(cos_exponent) || cos_exponent < 1.0 || cos_exponent > 12.0) {
        throw std::invalid_argument("HarrisPriester: cosine exponent must be in [1, 12], got " +
                                    std::to_string(cos_exponent));
    }
}

double HarrisPriester::density_kg_m3(double height_m, const Eigen::Vector3d &r_m,
                                     const Eigen::Vector3d &r_sun_m) const
{
    if (!std::isfinite(height_m)) {
        throw std::invalid_argument("HarrisPriester: non-finite height");
    }
    const double r_norm = r_m.norm();
    const double sun_norm = r_sun_m.norm();
    if (!std::isfinite(r_norm) || !std::isfinite(sun_norm) || r_norm == 0.0 || sun_norm == 0.0) {
        throw std::invalid_argument("HarrisPriester: position and Sun vectors must be finite and "
                                    "non-zero");
    }
    if (height_m < kMinHeight_m) {
        throw std::domain_error("HarrisPriester: height " + std::to_string(height_m) +
                                " m is below the table's lowest height 100000 m");
    }
    if (height_m > kMaxHeight_m) {
        return 0.0;
    }
    // Bulge apex: the Sun direction rotated by the lag about z (M&G eq. 3.103:
    // right ascension alpha_sun + 30 deg, declination delta_sun).
    const Eigen::Vector3d sun = r_sun_m / sun_norm;
    const double cl = std::cos(kLag_rad);
    const double sl = std::sin(kLag_rad);
    const Eigen::Vector3d apex(cl * sun.x() - sl * sun.y(), sl * sun.x() + cl * sun.y(), sun.z());
    const double cos_psi = apex.dot(r_m) / (apex.norm() * r_norm);
    // cos^n(psi/2) = ((1 + cos psi)/2)^(n/2)  (M&G eq. 3.104).
    const double half = std::fmax(0.0, 0.5 * (1.0 + cos_psi));
    const double cos_pow = std::pow(half, 0.5 * n_);

    // Interval h_i <= h <= h_{i+1} (the lower row for h on a node).
    std::size_t i = 0;
    while (i + 2 < kRows && height_m > kTable[i + 1].h_m) {
        ++i;
    }
    const Row &lo = kTable[i];
    const Row &hi = kTable[i + 1];
    // Exponential interpolation, M&G eqs. 3.99-3.101: rho(h) = rho_i exp((h_i - h)/H),
    // H = (h_i - h_{i+1})/ln(rho_{i+1}/rho_i), written as rho_i (rho_{i+1}/rho_i)^f.
    const double f = (height_m - lo.h_m) / (hi.h_m - lo.h_m);
    const double rho_min = lo.rho_min * std::pow(hi.rho_min / lo.rho_min, f);
    const double rho_max = lo.rho_max * std::pow(hi.rho_max / lo.rho_max, f);
    return rho_min + (rho_max - rho_min) * cos_pow;
}

double HarrisPriester::density_kg_m3(const Eigen::Vector3d &r_N_m, const Eigen::Vector3d &r_E_m,
                                     const Eigen::Vector3d &r_sun_N_m) const
{
    return density_kg_m3(wgs84_geodetic_height_m(r_E_m), r_N_m, r_sun_N_m);
}

} // namespace adcs::sim
