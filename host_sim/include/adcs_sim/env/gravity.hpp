// Earth gravity: ICGEM .gfc loader (static and time-variable coefficients) and
// the acceleration of a spherical-harmonic field at an Earth-fixed position,
// plus the point-mass and J2-only approximations. Positions and accelerations
// are in the Earth-fixed frame E (ITRF); the caller rotates them (docs/models/forces.md).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "adcs_sim/env/time.hpp"

namespace adcs::sim
{

// Fully normalised Stokes coefficients of one epoch (or of a static model).
// C(n, m), S(n, m) are stored in a lower-triangular array, index n(n+1)/2 + m.
struct GravityCoefficients {
    std::string model_name;  // from the file header ("modelname"), may be empty
    std::string tide_system; // from the file header ("tide_system"), may be empty
    double gm_m3_s2 = 0.0;   // [m^3/s^2] earth_gravity_constant of the model
    double radius_m = 0.0;   // [m] reference radius of the model
    int max_degree = 0;      // [-] highest degree (and order) stored
    std::vector<double> c;   // [-] fully normalised C_nm, size (N+1)(N+2)/2
    std::vector<double> s;   // [-] fully normalised S_nm, same size

    static std::size_t index(int n, int m)
    {
        return static_cast<std::size_t>(n) * static_cast<std::size_t>(n + 1) / 2 +
               static_cast<std::size_t>(m);
    }
    double C(int n, int m) const { return c[index(n, m)]; }
    double S(int n, int m) const { return s[index(n, m)]; }
    // J2 = -sqrt(5) Cbar_20 (the unnormalised zonal, sign convention J_n = -C_n0).
    double j2() const;
};

// A gravity model as read from an ICGEM 1.0 .gfc file: the static part and the
// time-variable terms (gfct + trnd + annual/semi-annual acos/asin) kept apart so
// that coefficients_at() can evaluate them at any epoch.
class IcgemGravityModel
{
  public:
    // Read and validate a .gfc file (ICGEM format 1.0, Barthelmes & Förste 2011).
    // Header keys earth_gravity_constant, radius and max_degree are required;
    // norm must be "fully_normalized" (the ICGEM default when absent). Data
    // keys: gfc, gfct (t0 yyyymmdd[.hhmm]), trnd or dot [1/yr], acos and asin
    // (period in years). Throws std::runtime_error "<path>:<line>: <reason>" on a
    // malformed line, an unknown key or normalisation, a degree or order out of
    // range, a duplicated coefficient or a rate/periodic term without its gfct;
    // "<path>: ..." for a missing header key or an unreadable file.
    static IcgemGravityModel load(const std::string &path);

    // Coefficients at the TT instant t (Instant from time.hpp):
    //   G(t) = gfct + trnd (t - t0) + sum_k [asin_k sin(2 pi (t - t0)/p_k)
    //                                       + acos_k cos(2 pi (t - t0)/p_k)]
    // (the rule stated in the EIGEN-6S header) with t - t0 in Julian years
    // (365.25 d) and a t0 "yyyymmdd" at 12:00 TT of that day, as Orekit reads it
    // ("yyyymmdd.hhmm" at the given time, TT). Static (gfc) terms copy through.
    GravityCoefficients coefficients_at(Instant t_tt) const;
    // The same with t - t0 measured from 2000-01-01T12:00 TT in Julian years.
    GravityCoefficients coefficients_at_years_since_j2000(double years) const;

    const std::string &path() const { return path_; }
    int max_degree() const { return static_.max_degree; }

  private:
    struct PeriodicTerm {
        std::size_t index;                         // coefficient index n(n+1)/2 + m
        double period_years;                       // [yr]
        double a_cos_c, a_cos_s, a_sin_c, a_sin_s; // [-] amplitudes (C and S)
        bool has_cos, has_sin;
    };
    struct TimeVariable {
        std::size_t index;       // coefficient index
        double t0_years_j2000;   // [yr] reference epoch since J2000 TT
        double trend_c, trend_s; // [1/yr]
        std::vector<PeriodicTerm> periodic;
    };
    std::string path_;
    GravityCoefficients static_; // gfc terms and gfct offsets (at t0)
    std::vector<TimeVariable> variable_;
};

// Which approximation a GravityField evaluates.
enum class GravityKind {
    point_mass,         // -GM r / |r|^3
    j2,                 // point mass + J2 zonal (closed form)
    spherical_harmonics // full field to the chosen degree and order
};

// The gravity acceleration of one coefficient set, truncated to (degree, order).
// All recursion factors are computed at construction; acceleration_E() does no
// allocation. Not thread-safe: acceleration_E() writes a private workspace, so
// give each thread its own copy.
class GravityField
{
  public:
    // Full field to degree n_max and order m_max (0 <= m_max <= n_max <= file's
    // max_degree). Throws std::invalid_argument naming the bad value.
    GravityField(const GravityCoefficients &coefficients, int n_max, int m_max);
    // Point mass with GM [m^3/s^2] (> 0).
    static GravityField point_mass(double gm_m3_s2);
    // Point mass + J2 (unnormalised, e.g. coefficients.j2()), reference radius [m].
    static GravityField j2_only(double gm_m3_s2, double radius_m, double j2);

    // Acceleration [m/s^2] in the Earth-fixed frame at r_E_m [m] (ITRF). Throws
    // std::invalid_argument if r_E_m is not finite or |r| is below 1 m.
    Eigen::Vector3d acceleration_E(const Eigen::Vector3d &r_E_m) const;

    GravityKind kind() const { return kind_; }
    int degree() const { return n_max_; }
    int order() const { return m_max_; }
    double gm_m3_s2() const { return gm_; }
    double radius_m() const { return radius_; }

  private:
    GravityField() = default;
    Eigen::Vector3d spherical_harmonics_E(const Eigen::Vector3d &r_E_m) const;

    GravityKind kind_ = GravityKind::point_mass;
    double gm_ = 0.0;     // [m^3/s^2]
    double radius_ = 0.0; // [m]
    double j2_ = 0.0;     // [-]
    int n_max_ = 0;
    int m_max_ = 0;
    int stride_ = 0; // row length of the V/W workspace: m_max + 2
    // Per (n, m) of the field, row-major with stride m_max + 1 (n = 0..n_max):
    std::vector<double> c_, s_;       // [-] coefficients
    std::vector<double> k_x1_, k_x2_; // [-] normalised factors of the x/y terms
    std::vector<double> k_z_;         // [-] normalised factor of the z term
    // Per (n, m) of the V/W recursion (n = 0..n_max+1, m = 0..min(n, m_max+1)):
    std::vector<double> a_nm_, b_nm_;   // [-] zonal/tesseral recursion factors
    std::vector<double> d_mm_;          // [-] sectorial factor, per m
    mutable std::vector<double> v_, w_; // workspace V_nm, W_nm
};

} // namespace adcs::sim
