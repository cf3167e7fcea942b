// Orbit and attitude propagation of the truth state (docs/models/dynamics.md,
// docs/models/propagation.md).
//
// Scheme (designed for >= 20,000x real time with 20x20 gravity, every
// perturbation and 0.1 s attitude steps):
//   - The orbit (r_N, v_N) is integrated on its own with the adaptive
//     Dormand-Prince 5(4) (integrators.hpp), steps of tens of seconds, and
//     read at any instant through the integrator's 4th-order dense output.
//   - The attitude (q_BN, omega_BN_B) is integrated with fixed-step RK4 at
//     the attitude step (0.1 s), the quaternion renormalised after each
//     step; the orbit position needed by the gravity-gradient torque comes
//     from the orbit's dense output at each RK4 stage.
//   - Earth orientation is evaluated at every orbit derivative call through
//     the OrbitEnvironment (which should itself cache the expensive
//     precession-nutation); the Sun and Moon are evaluated at nodes
//     node_step_s apart and interpolated linearly in between
//     (EnvironmentNodes); the geomagnetic field is sampled along the orbit at
//     nodes field_step_s apart and interpolated linearly in N.
//   - The gyro bias follows its random walk by the exact discretisation
//     once per attitude step (attitude.hpp, GyroBiasWalk).
// The orbit does not depend on the attitude (cannonball drag and SRP), so
// the one-way coupling orbit -> attitude is exact up to the interpolation.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "adcs_sim/dynamics/attitude.hpp"
#include "adcs_sim/dynamics/integrators.hpp"
#include "adcs_sim/env/time.hpp"

namespace adcs::sim
{

using OrbitVector = Eigen::Matrix<double, 6, 1>; // [r_N (m), v_N (m/s)]

// The instant `seconds` of TT after `epoch`, without calling ERFA (the
// dynamics' time argument is TT seconds since the epoch).
Instant instant_after(Instant epoch, double seconds);

// What the force models need about the Earth and the bodies at one instant.
// Implementations must be cheap per call (they are called at every
// derivative evaluation) and deterministic.
class OrbitEnvironment
{
  public:
    virtual ~OrbitEnvironment() = default;
    // dcm_EN takes GCRF into ITRF (r_E = dcm_EN r_N); omega_EN_E is the
    // Earth's angular velocity relative to GCRF, in ITRF [rad/s].
    virtual void earth_orientation(Instant t, Eigen::Matrix3d &dcm_EN,
                                   Eigen::Vector3d &omega_EN_E_rad_s) = 0;
    // Geocentric Sun and Moon positions in GCRF [m].
    virtual Eigen::Vector3d sun_N_m(Instant t) = 0;
    virtual Eigen::Vector3d moon_N_m(Instant t) = 0;
};

// A stand-in environment without EOP or ephemerides: the Earth turns about
// the GCRF z axis at the IERS rate from angle theta0 at the epoch, the Sun and
// Moon are fixed at the given positions. For tests of the dynamics only.
class UniformRotationEnvironment : public OrbitEnvironment
{
  public:
    UniformRotationEnvironment(Instant epoch, double theta0_rad,
                               Eigen::Vector3d sun_N_m = {1.496e11, 0.0, 0.0},
                               Eigen::Vector3d moon_N_m = {0.0, 3.844e8, 0.0});
    void earth_orientation(Instant t, Eigen::Matrix3d &dcm_EN,
                           Eigen::Vector3d &omega_EN_E_rad_s) override;
    Eigen::Vector3d sun_N_m(Instant) override { return sun_; }
    Eigen::Vector3d moon_N_m(Instant) override { return moon_; }

  private:
    Instant epoch_;
    double theta0_;
    Eigen::Vector3d sun_, moon_;
};

// Linear interpolation of a slowly varying vector function of time between
// nodes `step_s` apart, aligned on multiples of the step from `epoch` (so the
// result does not depend on call order). The two bracketing nodes are cached.
// Error for a function with second derivative a: a step^2 / 8 (the Moon's
// geocentric acceleration 2.7e-3 m/s^2 gives 1.2 m at 60 s, 1e-8 relative).
class VectorNodes
{
  public:
    template <class F> Eigen::Vector3d at(double t_s, F &&f)
    {
        const double k = std::floor(t_s / step_s);
        if (k != k0_) {
            if (k == k0_ + 1.0) {
                v0_ = v1_;
            } else {
                v0_ = f(k * step_s);
            }
            v1_ = f((k + 1.0) * step_s);
            k0_ = k;
        }
        const double u = t_s / step_s - k;
        return v0_ + u * (v1_ - v0_);
    }
    double step_s = 60.0; // [s] node spacing

  private:
    double k0_ = -1e300;
    Eigen::Vector3d v0_ = Eigen::Vector3d::Zero(), v1_ = Eigen::Vector3d::Zero();
};

// Everything a force model may use, computed once per derivative call.
struct ForceContext {
    double t_s = 0.0;                                   // [s] TT since the epoch
    Instant t;                                          // the same instant
    Eigen::Vector3d r_N_m, v_N_m_s;                     // [m], [m/s] GCRF state
    Eigen::Matrix3d dcm_EN;                             // [-] ITRF <- GCRF
    Eigen::Vector3d omega_EN_E_rad_s;                   // [rad/s] Earth rotation, in ITRF
    Eigen::Vector3d r_E_m;                              // [m] position in ITRF
    Eigen::Vector3d sun_N_m = Eigen::Vector3d::Zero();  // [m] Sun, GCRF (if any model needs it)
    Eigen::Vector3d moon_N_m = Eigen::Vector3d::Zero(); // [m] Moon, GCRF (if any model needs it)
};

// One perturbing (or central) acceleration.
class ForceModel
{
  public:
    virtual ~ForceModel() = default;
    virtual Eigen::Vector3d acceleration_N(const ForceContext &c) = 0; // [m/s^2] GCRF
    virtual const char *name() const = 0;
    virtual bool needs_sun() const { return false; }
    virtual bool needs_moon() const { return false; }
};

// -GM r / |r|^3 in GCRF.
class PointMassGravity : public ForceModel
{
  public:
    explicit PointMassGravity(double gm_m3_s2);
    Eigen::Vector3d acceleration_N(const ForceContext &c) override;
    const char *name() const override { return "point-mass gravity"; }

  private:
    double gm_;
};

// Point mass plus the J2 zonal in closed form, about the ITRF z axis
// (Montenbruck & Gill 2000, eq. 3.30 with n = 2, m = 0; Vallado 2013,
// eq. 8-31).
class J2Gravity : public ForceModel
{
  public:
    J2Gravity(double gm_m3_s2, double radius_m, double j2);
    Eigen::Vector3d acceleration_N(const ForceContext &c) override;
    const char *name() const override { return "J2 gravity"; }

  private:
    double gm_, radius_, j2_;
};

// The orbit's equations of motion: sum of the force models at (t, r, v).
// Owns the models; evaluates the environment once per call.
class OrbitDynamics
{
  public:
    OrbitDynamics(Instant epoch, std::shared_ptr<OrbitEnvironment> environment,
                  double body_node_step_s = 60.0);
    void add(std::unique_ptr<ForceModel> model);
    // d/dt [r, v] at t_s seconds (TT) after the epoch.
    OrbitVector derivative(double t_s, const OrbitVector &x);
    // The context the models see (for tests and diagnostics).
    ForceContext context(double t_s, const OrbitVector &x);
    Instant epoch() const { return epoch_; }
    long evaluations() const { return evaluations_; }
    const std::vector<std::unique_ptr<ForceModel>> &models() const { return models_; }
    OrbitEnvironment &environment() { return *env_; }

  private:
    Instant epoch_;
    std::shared_ptr<OrbitEnvironment> env_;
    std::vector<std::unique_ptr<ForceModel>> models_;
    bool need_sun_ = false, need_moon_ = false;
    VectorNodes sun_nodes_, moon_nodes_;
    long evaluations_ = 0;
};

// Adaptive orbit propagation with dense output over the recent steps.
class OrbitPropagator
{
  public:
    // Default tolerances: 1e-12 relative, 1e-6 m (m/s) absolute: sub-mm
    // local accuracy per step in LEO.
    static AdaptiveOptions default_options();
    OrbitPropagator(OrbitDynamics &dynamics, const OrbitVector &x0,
                    const AdaptiveOptions &options = default_options());
    // Integrate to t_s exactly (t_s >= time_s()) and return the state there;
    // the dense history restarts at t_s.
    OrbitVector propagate_to(double t_s);
    // The state at t_s from the dense output, stepping forward as needed.
    // t_s must not be before the release time (std::logic_error otherwise).
    OrbitVector state_at(double t_s);
    // The caller will not ask for times before t_s again: older steps are
    // dropped from the history.
    void release_before(double t_s);
    double time_s() const { return dp_.time(); }
    const AdaptiveStats &stats() const { return dp_.stats(); }

  private:
    struct Segment {
        double t0, t1;
        DormandPrince54<OrbitVector> stepper; // interpolates over [t0, t1]
    };
    OrbitDynamics &dyn_;
    DormandPrince54<OrbitVector> dp_;
    std::deque<Segment> history_;
    double released_ = 0.0;
};

// Source of the geomagnetic field for the attitude torques.
class MagneticFieldSource
{
  public:
    virtual ~MagneticFieldSource() = default;
    // Field in GCRF [T] at the GCRF position r_N_m at instant t.
    virtual Eigen::Vector3d b_N_T(Instant t, const Eigen::Vector3d &r_N_m) = 0;
};

// Settings of the attitude part of the truth propagation.
struct AttitudeConfig {
    Eigen::Matrix3d inertia_B_kg_m2 = Eigen::Vector3d(0.03, 0.03, 0.01).asDiagonal(); // [kg m^2]
    Eigen::Vector3d residual_dipole_B_Am2 =
        Eigen::Vector3d::Zero();                       // [A m^2] constant parasitic dipole
    bool gravity_gradient = true;                      // gravity-gradient torque on/off
    double gravity_gradient_mu_m3_s2 = 3.986004415e14; // [m^3/s^2] GM for the gradient
    double field_step_s = 1.0;                         // [s] geomagnetic-field node spacing
    double gyro_bias_sigma_rad_s_sqrt_s = 0.0;         // [rad/s/sqrt(s)] bias random walk
    std::uint64_t seed = 1;                            // seed of the bias walk's generator
};

// The coupled truth propagation: orbit (adaptive, dense) + attitude (RK4).
class TruthPropagator
{
  public:
    // `field` may be null (no magnetic torque: the dipole is ignored).
    TruthPropagator(OrbitDynamics &dynamics, const TruthState &x0, const AttitudeConfig &config,
                    std::shared_ptr<MagneticFieldSource> field,
                    const AdaptiveOptions &orbit_options = OrbitPropagator::default_options());
    // Commanded coil dipole in B [A m^2], held constant over the next steps.
    void set_dipole_B(const Eigen::Vector3d &m_B_Am2) { dipole_cmd_ = m_B_Am2; }
    // An extra external torque in B [N m] (held), e.g. a disturbance.
    void set_external_torque_B(const Eigen::Vector3d &tau_B_N_m) { tau_ext_ = tau_B_N_m; }
    // Advance by dt_s > 0 (one RK4 attitude step; throws on dt <= 0).
    void step(double dt_s);
    // One step of dt_s made of consecutive pieces, each with its own constant
    // coil dipole (a piecewise-constant dipole, e.g. coils switching off at
    // different times): one RK4 attitude step per piece (the last one runs to
    // dt_s exactly), the gyro-bias walk and the clock advanced once by dt_s.
    // Throws std::invalid_argument for no pieces, a piece length <= 0, a
    // non-finite dipole or lengths not adding up to dt_s (to 1e-9 of it). The
    // last piece's dipole stays set.
    struct DipolePiece {
        double dt_s = 0.0;                                      // [s] piece length
        Eigen::Vector3d dipole_B_Am2 = Eigen::Vector3d::Zero(); // [A m^2] held over the piece
    };
    void step_pieces(double dt_s, const std::vector<DipolePiece> &pieces);
    double time_s() const { return t_s_; }
    Instant instant() const { return instant_after(dyn_.epoch(), t_s_); }
    TruthState state();
    // Field in GCRF [T] at the current time (interpolated, as the torque uses it).
    Eigen::Vector3d b_N_T();
    // Torque model at a given attitude-state (for tests): total torque in B.
    Eigen::Vector3d torque_B(double t_s, const Quat &q_BN, const Eigen::Vector3d &r_N_m);
    OrbitPropagator &orbit() { return orbit_; }

  private:
    Eigen::Vector3d field_N(double t_s);
    // RK4 of (q, w) over [t0_s, t0_s + h_s] with the dipole now set.
    void attitude_rk4(double t0_s, double h_s);
    // Bias walk, clock and orbit history after a step of dt_s.
    void finish_step(double dt_s);
    OrbitDynamics &dyn_;
    AttitudeConfig cfg_;
    Eigen::Matrix3d j_inv_;
    std::shared_ptr<MagneticFieldSource> field_;
    OrbitPropagator orbit_;
    GyroBiasWalk walk_;
    double t_s_ = 0.0, t_comp_ = 0.0; // [s] time since the epoch and its Kahan compensation
    Quat q_;
    Eigen::Vector3d w_, bias_;
    Eigen::Vector3d dipole_cmd_ = Eigen::Vector3d::Zero(), tau_ext_ = Eigen::Vector3d::Zero();
    VectorNodes field_nodes_;
};

} // namespace adcs::sim
