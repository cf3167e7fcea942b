// The simulator's real environment and force models behind the
// propagator's interfaces (propagator.hpp): IERS Earth orientation with EOP,
// Sun and Moon ephemerides, EIGEN-6S spherical-harmonic gravity, Harris-Priester
// drag, cannonball SRP with conical shadow, Sun and Moon point masses, and
// IGRF for the attitude torques. docs/models/propagation.md.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>

#include "adcs_sim/env/atmosphere.hpp"
#include "adcs_sim/env/eop.hpp"
#include "adcs_sim/env/frames.hpp"
#include "adcs_sim/env/gravity.hpp"
#include "adcs_sim/env/igrf.hpp"
#include "adcs_sim/dynamics/propagator.hpp"

namespace adcs::sim
{

// IAU 2006/2000A CIO-based GCRF -> ITRF with the EOP table (frames.hpp,
// EarthOrientationCache: CIP X, Y, s interpolated between hourly nodes, ERA
// and polar motion exact per call); Sun from eraEpv00 and Moon from
// eraMoon98 (ephemeris.hpp), geometric.
class EopEnvironment : public OrbitEnvironment
{
  public:
    // The EOP table is shared (the cache keeps a reference to it); throws
    // std::invalid_argument if it is null.
    explicit EopEnvironment(std::shared_ptr<const EopTable> eop, double cip_node_step_s = 3600.0);
    void earth_orientation(Instant t, Eigen::Matrix3d &dcm_EN,
                           Eigen::Vector3d &omega_EN_E_rad_s) override;
    Eigen::Vector3d sun_N_m(Instant t) override;
    Eigen::Vector3d moon_N_m(Instant t) override;
    // The full EarthOrientation at t (through the cache).
    EarthOrientation orientation(Instant t) { return cache_.at(t); }
    const EopTable &eop() const { return *eop_; }

  private:
    std::shared_ptr<const EopTable> eop_;
    EarthOrientationCache cache_;
};

// Gravity of a GravityField (gravity.hpp) evaluated in ITRF and rotated into
// GCRF: a_N = dcm_EN^T a_E(dcm_EN r_N).
class FieldGravity : public ForceModel
{
  public:
    explicit FieldGravity(GravityField field) : field_(std::move(field)) {}
    Eigen::Vector3d acceleration_N(const ForceContext &c) override
    {
        return c.dcm_EN.transpose() * field_.acceleration_E(c.r_E_m);
    }
    const char *name() const override { return "spherical-harmonic gravity"; }
    const GravityField &field() const { return field_; }

  private:
    GravityField field_;
};

// Which gravity model the orbit uses.
enum class GravityOption { point_mass, j2, spherical_harmonics };

// The occulting Earth of the SRP shadow.
enum class ShadowModel {
    wgs84_ellipsoid, // conical shadow past the WGS84 ellipsoid's limb (as Orekit)
    sphere           // conical shadow past a sphere of 6378137 m
};

// The spacecraft and force-model settings of one propagation.
struct OrbitForceConfig {
    GravityOption gravity = GravityOption::spherical_harmonics;
    int degree = 20;          // [-] spherical harmonics degree (<= 70 for the shipped file)
    int order = 20;           // [-] spherical harmonics order (<= degree)
    std::string gravity_file; // ICGEM file; empty = data/gravity/eigen-6s_d70.gfc
    bool drag = true;         // Harris-Priester drag
    bool srp = true;          // cannonball SRP, conical Earth shadow
    bool third_body = true;   // Sun and Moon point masses
    double mass_kg = 4.0;     // [kg]
    double area_m2 = 0.03;    // [m^2] cross-section for drag and SRP
    double cd = 2.2;          // [-] drag coefficient
    double cr = 1.5;          // [-] radiation-pressure coefficient (1 absorbing .. 2 mirror)
    double hp_exponent = HarrisPriester::kDefaultExponent; // [-] Harris-Priester cos^n exponent
    ShadowModel shadow = ShadowModel::wgs84_ellipsoid;     // occulting Earth of the SRP shadow
    double body_node_step_s = 60.0; // [s] Sun/Moon interpolation node spacing
};

// Validate the configuration (throws std::invalid_argument naming the field).
void validate(const OrbitForceConfig &config);

// The orbit dynamics for `config` at `epoch` over `environment`: gravity
// coefficients (time-variable terms evaluated at the epoch), then drag, SRP
// and third bodies as enabled.
std::unique_ptr<OrbitDynamics> make_orbit_dynamics(Instant epoch, const OrbitForceConfig &config,
                                                   std::shared_ptr<OrbitEnvironment> environment);

// IGRF field for the attitude torques, in GCRF [T]. The Gauss coefficients
// are re-interpolated whenever the date has moved by more than
// refresh_days (secular variation < 200 nT/yr: < 0.03 nT at the default 1 h).
class IgrfFieldSource : public MagneticFieldSource
{
  public:
    IgrfFieldSource(std::shared_ptr<const IgrfModel> model,
                    std::shared_ptr<EopEnvironment> environment, double refresh_days = 1.0 / 24.0);
    Eigen::Vector3d b_N_T(Instant t, const Eigen::Vector3d &r_N_m) override;

  private:
    std::shared_ptr<const IgrfModel> model_;
    std::shared_ptr<EopEnvironment> env_;
    double refresh_days_;
    double coeff_jd_ = -1e300; // [d] JD(TT) the coefficients were made for
    IgrfCoefficients coeffs_;
};

} // namespace adcs::sim
