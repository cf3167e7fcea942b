// Orbit and attitude propagation of the truth state (propagator.hpp).
#include "adcs_sim/dynamics/propagator.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace adcs::sim
{

namespace
{
constexpr double kSecondsPerDay = 86400.0;
// Earth rotation rate d(ERA)/d(UT1), IERS Conventions 2010, eq. 5.15 [rad/s].
constexpr double kEarthRate_rad_s = 7.292115146706979e-5;
// A horizon far beyond any simulation, for free-running adaptive steps.
constexpr double kFarFuture_s = 1e15;
} // namespace

Instant instant_after(Instant epoch, double seconds)
{
    Instant t = epoch;
    t.tt2 += seconds / kSecondsPerDay;
    return t;
}

UniformRotationEnvironment::UniformRotationEnvironment(Instant epoch, double theta0_rad,
                                                       Eigen::Vector3d sun_N_m,
                                                       Eigen::Vector3d moon_N_m)
    : epoch_(epoch), theta0_(theta0_rad), sun_(std::move(sun_N_m)), moon_(std::move(moon_N_m))
{
}

void UniformRotationEnvironment::earth_orientation(Instant t, Eigen::Matrix3d &dcm_EN,
                                                   Eigen::Vector3d &omega)
{
    const double dt_s = ((t.tt1 - epoch_.tt1) + (t.tt2 - epoch_.tt2)) * kSecondsPerDay;
    const double th = theta0_ + kEarthRate_rad_s * dt_s;
    const double c = std::cos(th), s = std::sin(th);
    // R3(theta): frame rotation about z by the Earth's rotation angle.
    dcm_EN << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
    omega = Eigen::Vector3d(0.0, 0.0, kEarthRate_rad_s);
}

PointMassGravity::PointMassGravity(double gm) : gm_(gm)
{
    if (!(gm > 0.0) || !std::isfinite(gm)) {
        throw std::invalid_argument("PointMassGravity: GM must be positive and finite");
    }
}

Eigen::Vector3d PointMassGravity::acceleration_N(const ForceContext &c)
{
    const double r2 = c.r_N_m.squaredNorm();
    return (-gm_ / (r2 * std::sqrt(r2))) * c.r_N_m;
}

J2Gravity::J2Gravity(double gm, double radius, double j2) : gm_(gm), radius_(radius), j2_(j2)
{
    if (!(gm > 0.0) || !(radius > 0.0) || !std::isfinite(j2)) {
        throw std::invalid_argument("J2Gravity: GM and radius must be positive, J2 finite");
    }
}

Eigen::Vector3d J2Gravity::acceleration_N(const ForceContext &c)
{
    const Eigen::Vector3d &r = c.r_E_m;
    const double r2 = r.squaredNorm();
    const double rn = std::sqrt(r2);
    const double z2 = r.z() * r.z() / r2;
    /* a = -GM r/r^3 - 3/2 J2 GM R^2 / r^5 [x (1 - 5 z^2/r^2), y (1 - 5 z^2/r^2), z (3 - 5 z^2/r^2)]
       (Vallado 2013, eq. 8-31) */
    const double k = -1.5 * j2_ * gm_ * radius_ * radius_ / (r2 * r2 * rn);
    Eigen::Vector3d a_E(k * r.x() * (1.0 - 5.0 * z2), k * r.y() * (1.0 - 5.0 * z2),
                        k * r.z() * (3.0 - 5.0 * z2));
    a_E -= (gm_ / (r2 * rn)) * r;
    return c.dcm_EN.transpose() * a_E;
}

OrbitDynamics::OrbitDynamics(Instant epoch, std::shared_ptr<OrbitEnvironment> environment,
                             double body_node_step_s)
    : epoch_(epoch), env_(std::move(environment))
{
    if (!env_) {
        throw std::invalid_argument("OrbitDynamics: environment is null");
    }
    if (!(body_node_step_s > 0.0) || !std::isfinite(body_node_step_s)) {
        throw std::invalid_argument("OrbitDynamics: body_node_step_s must be positive");
    }
    sun_nodes_.step_s = body_node_step_s;
    moon_nodes_.step_s = body_node_step_s;
}

void OrbitDynamics::add(std::unique_ptr<ForceModel> model)
{
    if (!model) {
        throw std::invalid_argument("OrbitDynamics::add: model is null");
    }
    need_sun_ = need_sun_ || model->needs_sun();
    need_moon_ = need_moon_ || model->needs_moon();
    models_.push_back(std::move(model));
}

ForceContext OrbitDynamics::context(double t_s, const OrbitVector &x)
{
    ForceContext c;
    c.t_s = t_s;
    c.t = instant_after(epoch_, t_s);
    c.r_N_m = x.head<3>();
    c.v_N_m_s = x.tail<3>();
    env_->earth_orientation(c.t, c.dcm_EN, c.omega_EN_E_rad_s);
    c.r_E_m = c.dcm_EN * c.r_N_m;
    if (need_sun_) {
        c.sun_N_m = sun_nodes_.at(
            t_s, [this](double tn) { return env_->sun_N_m(instant_after(epoch_, tn)); });
    }
    if (need_moon_) {
        c.moon_N_m = moon_nodes_.at(
            t_s, [this](double tn) { return env_->moon_N_m(instant_after(epoch_, tn)); });
    }
    return c;
}

OrbitVector OrbitDynamics::derivative(double t_s, const OrbitVector &x)
{
    if (models_.empty()) {
        throw std::logic_error("OrbitDynamics: no force model added");
    }
    const ForceContext c = context(t_s, x);
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    for (auto &m : models_) {
        a += m->acceleration_N(c);
    }
    ++evaluations_;
    OrbitVector d;
    d.head<3>() = c.v_N_m_s;
    d.tail<3>() = a;
    return d;
}

AdaptiveOptions OrbitPropagator::default_options()
{
    AdaptiveOptions o;
    o.rel_tol = 1e-12;
    o.abs_tol = 1e-6;
    o.max_step = 300.0;
    return o;
}

OrbitPropagator::OrbitPropagator(OrbitDynamics &dynamics, const OrbitVector &x0,
                                 const AdaptiveOptions &options)
    : dyn_(dynamics), dp_(options)
{
    if (!x0.allFinite() || x0.head<3>().norm() < 1e3) {
        throw std::invalid_argument(
            "OrbitPropagator: initial state is not finite or inside the Earth's centre");
    }
    dp_.reset([this](double t, const OrbitVector &x) { return dyn_.derivative(t, x); }, 0.0, x0);
}

OrbitVector OrbitPropagator::propagate_to(double t_s)
{
    if (t_s < dp_.time()) {
        std::ostringstream msg;
        msg << "OrbitPropagator::propagate_to: t = " << t_s << " s is before the current time "
            << dp_.time() << " s";
        throw std::logic_error(msg.str());
    }
    auto f = [this](double t, const OrbitVector &x) { return dyn_.derivative(t, x); };
    while (dp_.time() < t_s) {
        const double t0 = dp_.time();
        dp_.step_to_limit(f, t_s);
        history_.push_back(Segment{t0, dp_.time(), dp_});
    }
    history_.clear();
    released_ = t_s;
    return dp_.state();
}

OrbitVector OrbitPropagator::state_at(double t_s)
{
    if (t_s < released_) {
        std::ostringstream msg;
        msg.precision(15);
        msg << "OrbitPropagator::state_at: t = " << t_s << " s is before the released time "
            << released_ << " s";
        throw std::logic_error(msg.str());
    }
    if (t_s == dp_.time()) {
        return dp_.state();
    }
    auto f = [this](double t, const OrbitVector &x) { return dyn_.derivative(t, x); };
    while (dp_.time() < t_s) {
        const double t0 = dp_.time();
        dp_.step_to_limit(f, kFarFuture_s);
        history_.push_back(Segment{t0, dp_.time(), dp_});
    }
    for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
        if (t_s >= it->t0 && t_s <= it->t1) {
            return it->stepper.interpolate(t_s);
        }
    }
    // Only reachable right after propagate_to() for t_s in (released, now).
    std::ostringstream msg;
    msg.precision(15);
    msg << "OrbitPropagator::state_at: t = " << t_s << " s is not covered by the dense history";
    throw std::logic_error(msg.str());
}

void OrbitPropagator::release_before(double t_s)
{
    released_ = std::max(released_, t_s);
    while (history_.size() > 1 && history_.front().t1 < released_) {
        history_.pop_front();
    }
}

TruthPropagator::TruthPropagator(OrbitDynamics &dynamics, const TruthState &x0,
                                 const AttitudeConfig &config,
                                 std::shared_ptr<MagneticFieldSource> field,
                                 const AdaptiveOptions &orbit_options)
    : dyn_(dynamics), cfg_(config), field_(std::move(field)),
      orbit_(dynamics, (OrbitVector() << x0.r_N_m, x0.v_N_m_s).finished(), orbit_options),
      walk_(config.gyro_bias_sigma_rad_s_sqrt_s, config.seed), q_(quat_normalize(x0.q_BN)),
      w_(x0.omega_BN_B_rad_s), bias_(x0.gyro_bias_B_rad_s)
{
    const Eigen::Matrix3d &j = cfg_.inertia_B_kg_m2;
    if (!j.allFinite() || (j - j.transpose()).norm() > 1e-12 * j.norm()) {
        throw std::invalid_argument("TruthPropagator: inertia tensor must be finite and symmetric");
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(j);
    const Eigen::Vector3d p = eig.eigenvalues();
    if (!(p.minCoeff() > 0.0) || p(0) + p(1) < p(2) * (1.0 - 1e-12)) {
        throw std::invalid_argument("TruthPropagator: inertia tensor must be positive definite and "
                                    "satisfy the triangle inequality");
    }
    j_inv_ = j.inverse();
    if (!(cfg_.field_step_s > 0.0) || !std::isfinite(cfg_.field_step_s)) {
        throw std::invalid_argument("TruthPropagator: field_step_s must be positive");
    }
    if (!w_.allFinite() || !bias_.allFinite()) {
        throw std::invalid_argument("TruthPropagator: initial rate or bias not finite");
    }
    field_nodes_.step_s = cfg_.field_step_s;
}

Eigen::Vector3d TruthPropagator::field_N(double t_s)
{
    if (!field_) {
        return Eigen::Vector3d::Zero();
    }
    return field_nodes_.at(t_s, [this](double tn) {
        const OrbitVector x = orbit_.state_at(tn);
        return field_->b_N_T(instant_after(dyn_.epoch(), tn), x.head<3>());
    });
}

Eigen::Vector3d TruthPropagator::b_N_T()
{
    return field_N(t_s_);
}

Eigen::Vector3d TruthPropagator::torque_B(double t_s, const Quat &q, const Eigen::Vector3d &r_N_m)
{
    const Eigen::Matrix3d dcm_BN = dcm_from_quat(q);
    Eigen::Vector3d tau = tau_ext_;
    if (cfg_.gravity_gradient) {
        tau += gravity_gradient_torque(cfg_.gravity_gradient_mu_m3_s2, dcm_BN * r_N_m,
                                       cfg_.inertia_B_kg_m2);
    }
    if (field_) {
        tau += magnetic_torque(dipole_cmd_ + cfg_.residual_dipole_B_Am2, dcm_BN * field_N(t_s));
    }
    return tau;
}

void TruthPropagator::step(double dt)
{
    if (!(dt > 0.0) || !std::isfinite(dt)) {
        throw std::invalid_argument("TruthPropagator::step: dt must be positive and finite");
    }
    attitude_rk4(t_s_, dt);
    finish_step(dt);
}

void TruthPropagator::step_pieces(double dt, const std::vector<DipolePiece> &pieces)
{
    if (!(dt > 0.0) || !std::isfinite(dt) || pieces.empty()) {
        throw std::invalid_argument(
            "TruthPropagator::step_pieces: dt must be positive and finite, with pieces");
    }
    double total = 0.0;
    for (const DipolePiece &p : pieces) {
        if (!(p.dt_s > 0.0) || !std::isfinite(p.dt_s) || !p.dipole_B_Am2.allFinite()) {
            throw std::invalid_argument("TruthPropagator::step_pieces: piece length must be "
                                        "positive and finite, its dipole finite");
        }
        total += p.dt_s;
    }
    if (!(std::fabs(total - dt) <= 1e-9 * dt)) {
        throw std::invalid_argument("TruthPropagator::step_pieces: pieces of " +
                                    std::to_string(total) + " s in all for a step of " +
                                    std::to_string(dt) + " s");
    }
    const double t0 = t_s_;
    double start = 0.0; // [s] piece start relative to t0
    for (std::size_t j = 0; j < pieces.size(); ++j) {
        const double len = j + 1 == pieces.size() ? dt - start : pieces[j].dt_s;
        dipole_cmd_ = pieces[j].dipole_B_Am2;
        if (len > 0.0) {
            attitude_rk4(t0 + start, len);
        }
        start += pieces[j].dt_s;
    }
    finish_step(dt);
}

void TruthPropagator::attitude_rk4(double t0, double dt)
{
    using Vec7 = Eigen::Matrix<double, 7, 1>;
    // Orbit positions at the three RK4 stage times (dense output).
    const Eigen::Vector3d r0 = orbit_.state_at(t0).head<3>();
    const Eigen::Vector3d rh = orbit_.state_at(t0 + 0.5 * dt).head<3>();
    const Eigen::Vector3d r1 = orbit_.state_at(t0 + dt).head<3>();
    auto f = [&](double t, const Vec7 &x) {
        const Eigen::Vector3d &r = (t == t0) ? r0 : (t == t0 + dt ? r1 : rh);
        const Quat q = x.head<4>();
        const Eigen::Vector3d w = x.tail<3>();
        Vec7 d;
        d.head<4>() = quat_derivative(q, w);
        d.tail<3>() = omega_derivative(cfg_.inertia_B_kg_m2, j_inv_, w, torque_B(t, q, r));
        return d;
    };
    Vec7 x;
    x << q_, w_;
    x = rk4_step(f, t0, x, dt);
    q_ = quat_normalize(x.head<4>());
    w_ = x.tail<3>();
}

void TruthPropagator::finish_step(double dt)
{
    bias_ = walk_.step(bias_, dt);
    // Compensated (Kahan) summation keeps t exact to rounding over millions
    // of 0.1 s steps (plain summation drifts by ~1e-9 s per 1e4 steps).
    const double t0 = t_s_;
    const double y = dt - t_comp_;
    const double t_new = t0 + y;
    t_comp_ = (t_new - t0) - y;
    t_s_ = t_new;
    orbit_.release_before(t_s_);
}

TruthState TruthPropagator::state()
{
    const OrbitVector x = orbit_.state_at(t_s_);
    TruthState s;
    s.r_N_m = x.head<3>();
    s.v_N_m_s = x.tail<3>();
    s.q_BN = q_;
    s.omega_BN_B_rad_s = w_;
    s.gyro_bias_B_rad_s = bias_;
    return s;
}

} // namespace adcs::sim
