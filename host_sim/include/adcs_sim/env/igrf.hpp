// International Geomagnetic Reference Field (IGRF-13, IGRF-14): the official
// IAGA coefficient tables, interpolated in time, synthesised as Schmidt
// semi-normalised spherical harmonics to degree 13 (docs/models/igrf.md).
#pragma once

#include <Eigen/Dense>
#include <array>
#include <string>
#include <vector>

#include "adcs_sim/env/time.hpp"

namespace adcs::sim
{

struct EarthOrientation; // frames.hpp

constexpr int kIgrfMaxDegree = 13;
// Number of (n, m) pairs for 1 <= n <= 13, 0 <= m <= n, plus the unused n = 0.
constexpr int kIgrfPairs = (kIgrfMaxDegree + 1) * (kIgrfMaxDegree + 2) / 2;
constexpr double kIgrfReferenceRadius_m = 6371200.0; // IGRF reference radius a [m]

// Gauss coefficients of one instant, laid out by igrf_index(n, m).
struct IgrfCoefficients {
    double decimal_year = 0.0;          // [yr] the date they were interpolated for
    std::array<double, kIgrfPairs> g{}; // [nT] g_n^m
    std::array<double, kIgrfPairs> h{}; // [nT] h_n^m (zero for m = 0)
};

constexpr int igrf_index(int n, int m)
{
    return n * (n + 1) / 2 + m;
}

enum class IgrfGeneration { igrf13, igrf14 };

// The field at one point, geodetic north-east-down [nT].
struct FieldNed {
    double north_nT = 0.0; // [nT] X, towards geodetic north
    double east_nT = 0.0;  // [nT] Y, towards east
    double down_nT = 0.0;  // [nT] Z, along the WGS84 ellipsoid normal, downwards
};

class IgrfModel
{
  public:
    // Load an IAGA coefficient table (igrfNNcoeffs.txt layout: '#' comments,
    // a "c/s deg ord ..." line, a "g/h n m <epochs...> <YYYY-YY>" line, then
    // one row per coefficient). Throws std::runtime_error naming the path when
    // the file is missing, and path:line when a line is malformed or a
    // coefficient is missing or repeated.
    static IgrfModel load(const std::string &path);
    // The shipped table of a generation: data/igrf/igrf14coeffs.txt or igrf13coeffs.txt.
    static IgrfModel load(IgrfGeneration generation);

    // Validity: first epoch to last epoch + secular-variation span, e.g.
    // 1900.0 - 2030.0 for IGRF-14 [decimal year].
    double first_year() const { return epochs_.front(); }
    double last_year() const { return sv_end_; }
    const std::string &path() const { return path_; }

    // Coefficients at a decimal year: linear between 5-year epochs, the
    // secular variation after the last epoch (Alken et al. 2021, sec. 2).
    // Outside [first_year, last_year] throws std::out_of_range unless
    // allow_extrapolation (then the first interval's slope is continued
    // before it and the secular variation after it). Non-finite years throw
    // std::invalid_argument. No allocation.
    void coefficients(double decimal_year, bool allow_extrapolation, IgrfCoefficients &out) const;
    IgrfCoefficients coefficients(double decimal_year, bool allow_extrapolation = false) const;

  private:
    std::string path_;
    std::vector<double> epochs_;                    // [yr] main-field epochs
    std::vector<std::array<double, kIgrfPairs>> g_; // [nT] per epoch
    std::vector<std::array<double, kIgrfPairs>> h_; // [nT] per epoch
    std::array<double, kIgrfPairs> g_sv_{};         // [nT/yr]
    std::array<double, kIgrfPairs> h_sv_{};         // [nT/yr]
    double sv_end_ = 0.0;                           // [yr] end of the SV span
};

// Field vector in ITRF [nT] at the ITRF position r_E_m [m] (|r| >= 1 km).
// Pole-safe: along the polar axis the horizontal components are the limit
// approached along the meridian of the position's longitude (0 on the axis).
// Cheap (no allocation, no trigonometric call beyond one atan2/sqrt set).
Eigen::Vector3d igrf_field_itrf_nT(const IgrfCoefficients &c, const Eigen::Vector3d &r_E_m);

// Geocentric spherical components [nT]: radial (up), theta (south), phi (east)
// at radius r [m], geocentric colatitude theta [rad], longitude phi [rad].
void igrf_field_spherical_nT(const IgrfCoefficients &c, double r_m, double colat_rad,
                             double lon_rad, double &b_r_nT, double &b_theta_nT, double &b_phi_nT);

// Geodetic NED at a WGS84 point: latitude, longitude [rad], height above the
// ellipsoid [m]. Converts to geocentric, synthesises, and rotates the vector
// onto the geodetic local frame. Throws std::invalid_argument on |lat| > pi/2
// or non-finite input.
FieldNed igrf_field_ned_nT(const IgrfCoefficients &c, double lat_rad, double lon_rad,
                           double height_m);

// GCRF vector [nT] at the GCRF position r_N_m: rotates r into ITRF with eo,
// synthesises, rotates the field back (b_N = dcm_EN^T b_E).
Eigen::Vector3d igrf_field_gcrf_nT(const IgrfCoefficients &c, const EarthOrientation &eo,
                                   const Eigen::Vector3d &r_N_m);

} // namespace adcs::sim
