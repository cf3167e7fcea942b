// Magnetorquer coils and their DRV8830 drivers (magnetorquer.hpp).
#include "adcs_sim/sensors/magnetorquer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace adcs::sim
{
namespace
{

constexpr double kPi = 3.14159265358979323846;
constexpr double kVsetStep_V = 4.0 * kDrv8830Vref_V / 64.0; // [V] 80.3 mV

double sign_of(double v)
{
    return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
}

void bad(const std::string &what)
{
    throw std::invalid_argument("magnetorquer config: " + what);
}

// Side-a unit vector made normal to the axis.
Eigen::Vector3d side_a_unit(const CoilConfig &c)
{
    const Eigen::Vector3d n = c.axis_B.normalized();
    Eigen::Vector3d a = c.side_a_dir_B - n * n.dot(c.side_a_dir_B);
    return a.normalized();
}

// Field of a straight segment from a_end to b_end (current a -> b) at the
// origin-shifted vectors a = A - P, b = B - P (Biot-Savart integrated along the
// segment): mu0 I / (4 pi) (a x b) (|a| + |b|) / (|a| |b| (|a| |b| + a . b)).
Eigen::Vector3d segment_field(const Eigen::Vector3d &a, const Eigen::Vector3d &b, double current)
{
    const Eigen::Vector3d axb = a.cross(b);
    const double la = a.norm(), lb = b.norm();
    const double den = la * lb * (la * lb + a.dot(b));
    if (!(axb.squaredNorm() > 1e-30 * (la * la + lb * lb) * (la * la + lb * lb)) || !(den > 0.0)) {
        // On the segment's line (outside the segment the field is zero, on it undefined).
        if (a.dot(b) < 0.0) {
            throw std::invalid_argument("coil field: point on the winding");
        }
        return Eigen::Vector3d::Zero();
    }
    return kMu0 * current / (4.0 * kPi) * axb * (la + lb) / den;
}

} // namespace

double drv8830_voltage(int vset)
{
    if (vset == 0) {
        return 0.0;
    }
    if (vset < kDrv8830VsetMin || vset > kDrv8830VsetMax) {
        throw std::invalid_argument("DRV8830: VSET " + std::to_string(vset) +
                                    " is reserved or out of range (0 or 0x06..0x3F)");
    }
    return kVsetStep_V * vset;
}

int drv8830_vset_for(double v_V)
{
    const double v = std::fabs(v_V);
    if (!std::isfinite(v)) {
        throw std::invalid_argument("DRV8830: non-finite voltage request");
    }
    const double lowest = drv8830_voltage(kDrv8830VsetMin);
    if (v < 0.5 * lowest) {
        return 0;
    }
    const long code = std::lround(v / kVsetStep_V);
    if (code < kDrv8830VsetMin) {
        return kDrv8830VsetMin;
    }
    return code > kDrv8830VsetMax ? kDrv8830VsetMax : static_cast<int>(code);
}

double CoilConfig::area_m2() const
{
    return shape == CoilShape::circular ? kPi * radius_m * radius_m : side_a_m * side_b_m;
}

MagnetorquerConfig MagnetorquerConfig::pycubed_default()
{
    MagnetorquerConfig c;
    // Rectangular coils in the +X, +Y, +Z side panels of a 10 x 10 x 17 cm body.
    c.coils[0].axis_B = Eigen::Vector3d::UnitX();
    c.coils[0].center_B_m = Eigen::Vector3d(0.05, 0.0, 0.0);
    c.coils[0].side_a_dir_B = Eigen::Vector3d::UnitY();
    c.coils[0].side_a_m = 0.08;
    c.coils[0].side_b_m = 0.14;
    c.coils[1].axis_B = Eigen::Vector3d::UnitY();
    c.coils[1].center_B_m = Eigen::Vector3d(0.0, 0.05, 0.0);
    c.coils[1].side_a_dir_B = Eigen::Vector3d::UnitX();
    c.coils[1].side_a_m = 0.08;
    c.coils[1].side_b_m = 0.14;
    c.coils[2].axis_B = Eigen::Vector3d::UnitZ();
    c.coils[2].center_B_m = Eigen::Vector3d(0.0, 0.0, 0.085);
    c.coils[2].side_a_dir_B = Eigen::Vector3d::UnitX();
    c.coils[2].side_a_m = 0.08;
    c.coils[2].side_b_m = 0.08;
    for (auto &k : c.coils) {
        k.shape = CoilShape::rectangular;
        k.turns = 200.0;
        k.resistance_ohm = 30.0;
        k.max_current_A = 0.25;
    }
    return c;
}

void validate(const MagnetorquerConfig &c)
{
    Eigen::Matrix3d axes;
    for (int k = 0; k < 3; ++k) {
        const CoilConfig &coil = c.coils[static_cast<std::size_t>(k)];
        const std::string name = "coil " + std::to_string(k) + ": ";
        if (!coil.axis_B.allFinite() || !(coil.axis_B.norm() > 0.0)) {
            bad(name + "axis_B must be a non-zero finite vector");
        }
        if (!coil.center_B_m.allFinite()) {
            bad(name + "center_B_m must be finite");
        }
        if (!(coil.turns > 0.0) || !std::isfinite(coil.turns)) {
            bad(name + "turns must be > 0");
        }
        if (!(coil.resistance_ohm > 0.0) || !std::isfinite(coil.resistance_ohm)) {
            bad(name + "resistance_ohm must be > 0");
        }
        if (!(coil.max_current_A > 0.0)) {
            bad(name + "max_current_A must be > 0");
        }
        if (coil.shape == CoilShape::circular) {
            if (!(coil.radius_m > 0.0) || !std::isfinite(coil.radius_m)) {
                bad(name + "radius_m must be > 0");
            }
        } else {
            if (!(coil.side_a_m > 0.0) || !(coil.side_b_m > 0.0) ||
                !std::isfinite(coil.side_a_m * coil.side_b_m)) {
                bad(name + "side_a_m and side_b_m must be > 0");
            }
            const Eigen::Vector3d n = coil.axis_B.normalized();
            const Eigen::Vector3d a = coil.side_a_dir_B - n * n.dot(coil.side_a_dir_B);
            if (!coil.side_a_dir_B.allFinite() || !(a.norm() > 1e-6 * coil.side_a_dir_B.norm())) {
                bad(name + "side_a_dir_B must not be parallel to the axis");
            }
        }
        axes.col(k) = coil.axis_B.normalized();
    }
    if (std::fabs(axes.determinant()) < 1e-3) {
        bad("the three coil axes are (nearly) coplanar: no dipole in every direction");
    }
    if (!(c.supply_V > 0.0) || !std::isfinite(c.supply_V)) {
        bad("supply_V must be > 0");
    }
    if (!(c.driver_on_resistance_ohm >= 0.0) || !std::isfinite(c.driver_on_resistance_ohm)) {
        bad("driver_on_resistance_ohm must be >= 0");
    }
    if (!(c.pwm_resolution_s >= 0.0) || !(c.pwm_resolution_s <= 1.0)) {
        bad("pwm_resolution_s must be in [0, 1] s");
    }
}

Eigen::Vector3d coil_field_B_T(const CoilConfig &coil, double current_A, const Eigen::Vector3d &p,
                               CoilFieldModel model)
{
    const Eigen::Vector3d n = coil.axis_B.normalized();
    const Eigen::Vector3d rel = p - coil.center_B_m;
    const double ni = coil.turns * current_A;
    if (model == CoilFieldModel::dipole) {
        const double r = rel.norm();
        if (!(r > 0.0)) {
            throw std::invalid_argument("coil dipole field: point at the coil centre");
        }
        const Eigen::Vector3d m = ni * coil.area_m2() * n;
        const Eigen::Vector3d rh = rel / r;
        return kMu0 / (4.0 * kPi) * (3.0 * rh * m.dot(rh) - m) / (r * r * r);
    }
    if (coil.shape == CoilShape::circular) {
        // Simpson, Lane, Immer & Youngquist 2001 (NASA/TM-2013-217919), eqs. for
        // B_rho and B_z with alpha^2 = a^2 + r^2 - 2 a rho, beta^2 = a^2 + r^2 + 2 a rho,
        // k^2 = 1 - alpha^2 / beta^2, C = mu0 I / pi.
        const double a = coil.radius_m;
        const double z = rel.dot(n);
        const Eigen::Vector3d radial = rel - z * n;
        const double rho = radial.norm();
        const double r2 = rho * rho + z * z;
        if (rho < 1e-12 * a) {
            const double bz = kMu0 * ni * a * a / (2.0 * std::pow(a * a + z * z, 1.5));
            return bz * n;
        }
        const double alpha2 = a * a + r2 - 2.0 * a * rho;
        if (!(alpha2 > 1e-24 * a * a)) {
            throw std::invalid_argument("coil field: point on the winding");
        }
        const double beta2 = a * a + r2 + 2.0 * a * rho;
        const double beta = std::sqrt(beta2);
        const double k = std::sqrt(std::max(0.0, 1.0 - alpha2 / beta2));
        const double ek = std::comp_ellint_2(k);
        const double kk = std::comp_ellint_1(k);
        const double c = kMu0 * ni / kPi;
        const double b_rho =
            c * z / (2.0 * alpha2 * beta * rho) * ((a * a + r2) * ek - alpha2 * kk);
        const double b_z = c / (2.0 * alpha2 * beta) * ((a * a - r2) * ek + alpha2 * kk);
        return b_rho * (radial / rho) + b_z * n;
    }
    // Rectangular loop: four straight sides, counter-clockwise about the axis.
    const Eigen::Vector3d ea = side_a_unit(coil);
    const Eigen::Vector3d eb = n.cross(ea);
    const double ha = 0.5 * coil.side_a_m, hb = 0.5 * coil.side_b_m;
    const Eigen::Vector3d corners[4] = {
        coil.center_B_m + ha * ea + hb * eb, coil.center_B_m - ha * ea + hb * eb,
        coil.center_B_m - ha * ea - hb * eb, coil.center_B_m + ha * ea - hb * eb};
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (int s = 0; s < 4; ++s) {
        b += segment_field(corners[s] - p, corners[(s + 1) % 4] - p, ni);
    }
    return b;
}

Magnetorquers::Magnetorquers(const MagnetorquerConfig &config) : cfg_(config)
{
    validate(cfg_);
    for (int k = 0; k < 3; ++k) {
        const CoilConfig &c = cfg_.coils[static_cast<std::size_t>(k)];
        m_per_a_.col(k) = c.turns * c.area_m2() * c.axis_B.normalized();
    }
}

void Magnetorquers::off()
{
    drive_ = CoilDrive{};
}

void Magnetorquers::set_voltage(int k, double v_signed)
{
    const auto ku = static_cast<std::size_t>(k);
    const CoilConfig &c = cfg_.coils[ku];
    const int vset = drv8830_vset_for(v_signed);
    const double dir = vset == 0 ? 0.0 : sign_of(v_signed);
    // The bridge regulates the coil voltage up to the supply less its own drop.
    const double v_max =
        cfg_.supply_V * c.resistance_ohm / (c.resistance_ohm + cfg_.driver_on_resistance_ohm);
    double v = std::min(drv8830_voltage(vset), v_max);
    double i = v / c.resistance_ohm;
    if (i > c.max_current_A) {
        i = c.max_current_A;
        v = i * c.resistance_ohm;
    }
    drive_.vset[ku] = vset;
    drive_.direction[ku] = static_cast<int>(dir);
    drive_.voltage_V[k] = dir * v;
    drive_.current_A[k] = dir * i;
}

double Magnetorquers::step_current_A(int k, int vset) const
{
    const CoilConfig &c = cfg_.coils[static_cast<std::size_t>(k)];
    const double v_max =
        cfg_.supply_V * c.resistance_ohm / (c.resistance_ohm + cfg_.driver_on_resistance_ohm);
    return std::min(std::min(drv8830_voltage(vset), v_max) / c.resistance_ohm, c.max_current_A);
}

void Magnetorquers::realise_current(int k, double i_A, double on_s)
{
    const auto ku = static_cast<std::size_t>(k);
    const double need = std::fabs(i_A);
    if (!(need > 0.0) || !(on_s > 0.0)) {
        return; // coil off (drive_ was reset by the caller)
    }
    // The smallest step whose current reaches the request; none: the largest
    // step (saturated), on for the whole window.
    int vset = kDrv8830VsetMax;
    for (int v = kDrv8830VsetMin; v <= kDrv8830VsetMax; ++v) {
        if (step_current_A(k, v) >= need) {
            vset = v;
            break;
        }
    }
    const double level = step_current_A(k, vset);
    double t_on = on_s;
    if (level > need) {
        // Equal charge over the window: level t_on = |i| T.
        t_on = on_s * need / level;
        const double res = cfg_.pwm_resolution_s;
        if (res > 0.0) {
            t_on = std::min(on_s, std::round(t_on / res) * res);
        }
    }
    if (!(t_on > 0.0)) {
        return; // below half a switching tick: off
    }
    const double dir = sign_of(i_A);
    drive_.vset[ku] = vset;
    drive_.direction[ku] = static_cast<int>(dir);
    drive_.voltage_V[k] = dir * level * cfg_.coils[ku].resistance_ohm;
    drive_.current_A[k] = dir * level;
    drive_.coil_on_time_s[k] = t_on;
}

const CoilDrive &Magnetorquers::command(const adcs_actuator_command_t &cmd)
{
    const double on_s = static_cast<double>(cmd.on_time_us) * 1e-6;
    switch (cmd.mode) {
    case ADCS_COIL_MODE_OFF:
        off();
        return drive_;
    case ADCS_COIL_MODE_DIPOLE: {
        Eigen::Vector3d m;
        for (int k = 0; k < 3; ++k) {
            m[k] = static_cast<double>(cmd.dipole_B_Am2[k]);
        }
        if (!m.allFinite()) {
            throw std::invalid_argument("magnetorquers: non-finite dipole command");
        }
        // Currents realising m: m = M i (M invertible: validated).
        const Eigen::Vector3d i = m_per_a_.colPivHouseholderQr().solve(m);
        drive_ = CoilDrive{};
        for (int k = 0; k < 3; ++k) {
            realise_current(k, i[k], on_s);
        }
        break;
    }
    case ADCS_COIL_MODE_DUTY: {
        drive_ = CoilDrive{};
        for (int k = 0; k < 3; ++k) {
            const double d = static_cast<double>(cmd.coil_duty[k]);
            if (!std::isfinite(d) || std::fabs(d) > 1.0) {
                throw std::invalid_argument("magnetorquers: coil_duty[" + std::to_string(k) +
                                            "] = " + std::to_string(d) + " is outside [-1, 1]");
            }
            set_voltage(k, d * drv8830_voltage(kDrv8830VsetMax));
            drive_.coil_on_time_s[k] = drive_.vset[static_cast<std::size_t>(k)] != 0 ? on_s : 0.0;
        }
        break;
    }
    default:
        throw std::invalid_argument("magnetorquers: unknown coil mode " +
                                    std::to_string(static_cast<int>(cmd.mode)));
    }
    drive_.on_time_s = on_s;
    return drive_;
}

Eigen::Vector3d Magnetorquers::max_dipole_Am2() const
{
    Eigen::Vector3d m;
    for (int k = 0; k < 3; ++k) {
        const CoilConfig &c = cfg_.coils[static_cast<std::size_t>(k)];
        const double v = std::min(drv8830_voltage(kDrv8830VsetMax),
                                  cfg_.supply_V * c.resistance_ohm /
                                      (c.resistance_ohm + cfg_.driver_on_resistance_ohm));
        m[k] = m_per_a_.col(k).norm() * std::min(c.max_current_A, v / c.resistance_ohm);
    }
    return m;
}

Eigen::Vector3d Magnetorquers::current_A_at(double t_s) const
{
    Eigen::Vector3d i = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
        if (t_s >= 0.0 && t_s < drive_.coil_on_time_s[k]) {
            i[k] = drive_.current_A[k];
        }
    }
    return i;
}

Eigen::Vector3d Magnetorquers::dipole_on_B_Am2() const
{
    return m_per_a_ * drive_.current_A;
}

Eigen::Vector3d Magnetorquers::dipole_B_Am2_at(double t_s) const
{
    return m_per_a_ * current_A_at(t_s);
}

Eigen::Vector3d Magnetorquers::mean_dipole_B_Am2(double dt_s) const
{
    if (!(dt_s > 0.0)) {
        throw std::invalid_argument("magnetorquers: mean dipole needs dt_s > 0");
    }
    return mean_dipole_B_Am2(0.0, dt_s);
}

Eigen::Vector3d Magnetorquers::mean_dipole_B_Am2(double t0_s, double t1_s) const
{
    if (!(t1_s > t0_s) || !std::isfinite(t1_s - t0_s)) {
        throw std::invalid_argument("magnetorquers: mean dipole needs t1_s > t0_s");
    }
    const double len = t1_s - t0_s;
    Eigen::Vector3d i = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
        // Overlap of [t0, t1] with coil k's on-window [0, t_k).
        const double on =
            std::clamp(std::min(t1_s, drive_.coil_on_time_s[k]) - std::max(t0_s, 0.0), 0.0, len);
        i[k] = drive_.current_A[k] * (on / len);
    }
    return m_per_a_ * i;
}

std::vector<double> Magnetorquers::switch_times_s() const
{
    std::vector<double> t;
    for (int k = 0; k < 3; ++k) {
        if (drive_.current_A[k] != 0.0 && drive_.coil_on_time_s[k] > 0.0) {
            t.push_back(drive_.coil_on_time_s[k]);
        }
    }
    std::sort(t.begin(), t.end());
    t.erase(std::unique(t.begin(), t.end()), t.end());
    return t;
}

Eigen::Vector3d Magnetorquers::torque_B_N_m(const Eigen::Vector3d &dipole_B_Am2,
                                            const Eigen::Vector3d &b_B_T)
{
    return dipole_B_Am2.cross(b_B_T);
}

Eigen::Vector3d Magnetorquers::field_B_T(const Eigen::Vector3d &currents_A,
                                         const Eigen::Vector3d &p_B_m, CoilFieldModel model) const
{
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
        if (currents_A[k] != 0.0) {
            b += coil_field_B_T(cfg_.coils[static_cast<std::size_t>(k)], currents_A[k], p_B_m,
                                model);
        }
    }
    return b;
}

Eigen::Matrix3d Magnetorquers::field_matrix_nT_per_A(const Eigen::Vector3d &p_B_m,
                                                     CoilFieldModel model) const
{
    Eigen::Matrix3d k;
    for (int c = 0; c < 3; ++c) {
        k.col(c) = coil_field_B_T(cfg_.coils[static_cast<std::size_t>(c)], 1.0, p_B_m, model) * 1e9;
    }
    return k;
}

} // namespace adcs::sim
