// Harris-Priester upper-atmosphere density (Montenbruck & Gill 2000, sec. 3.5.2)
// and the WGS84 heights it is evaluated at. docs/models/forces.md.
#pragma once

#include <Eigen/Core>

namespace adcs::sim
{

// WGS84 ellipsoid (NIMA TR8350.2, 2000).
constexpr double kWgs84A_m = 6378137.0;         // [m] equatorial radius
constexpr double kWgs84F = 1.0 / 298.257223563; // [-] flattening

// Geodetic height [m] above the WGS84 ellipsoid of an Earth-fixed position r_E_m
// [m] (along the ellipsoid normal; itrf_to_geodetic of frames.hpp, ERFA
// eraGc2gd). Throws std::invalid_argument if r_E_m is not finite or closer
// than 100 km to the Earth's centre.
double wgs84_geodetic_height_m(const Eigen::Vector3d &r_E_m);

// The height Orekit's HarrisPriester uses: |r| minus the ellipsoid radius at the
// geocentric latitude of r, r - a sqrt((1 - e^2)/(1 - e^2 cos^2 phi')), measured
// along the radius, not the normal. It differs from the geodetic height by up
// to 2.6 m at 500 km (45 deg latitude; 4e-5 relative in density); offered to match Orekit.
double wgs84_radial_height_m(const Eigen::Vector3d &r_E_m);

// Harris-Priester density with the published min/max table of Montenbruck &
// Gill 2000, Table 3.8 (100-1000 km, mean solar activity), exponential
// interpolation in height (eqs. 3.99-3.101) and the diurnal bulge (eqs.
// 3.102-3.104): rho = rho_min + (rho_max - rho_min) cos^n(psi/2), psi the angle
// between the position and the bulge apex, which lags the Sun by 30 deg in right
// ascension.
class HarrisPriester
{
  public:
    static constexpr double kMinHeight_m = 100e3;          // [m] lowest table height
    static constexpr double kMaxHeight_m = 1000e3;         // [m] above this the density is 0
    static constexpr double kLag_rad = 0.5235987755982988; // [rad] 30 deg bulge lag
    static constexpr double kDefaultExponent = 4.0;        // [-] see constructor

    // n is the cosine exponent: M&G recommend 2 for low-inclination and 6 for
    // polar orbits; the default 4 is the middle of that range and Orekit's
    // default (HarrisPriester(sun, earth)). Throws std::invalid_argument unless
    // n is finite and in [1, 12].
    explicit HarrisPriester(double cos_exponent = kDefaultExponent);

    // Density [kg/m^3] at height_m [m] for a position r_m [m] and the Sun's
    // position r_sun_m [m], both in one frame whose z axis is the Earth's
    // rotation axis: GCRF as in M&G, or ITRF as Orekit does (the bulge is the
    // Sun direction rotated by +30 deg about z). Returns 0 above 1000 km; throws
    // std::domain_error below 100 km (the table ends there: a propagation that
    // reaches it has re-entered) and std::invalid_argument for non-finite or
    // zero vectors.
    double density_kg_m3(double height_m, const Eigen::Vector3d &r_m,
                         const Eigen::Vector3d &r_sun_m) const;

    // The same with the WGS84 geodetic height of the Earth-fixed position
    // r_E_m; the bulge geometry uses r_N_m and r_sun_N_m (GCRF).
    double density_kg_m3(const Eigen::Vector3d &r_N_m, const Eigen::Vector3d &r_E_m,
                         const Eigen::Vector3d &r_sun_N_m) const;

    double cos_exponent() const { return n_; }

  private:
    double n_;
};

} // namespace adcs::sim
