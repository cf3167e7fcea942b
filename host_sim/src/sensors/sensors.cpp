// Sensor models (sensors.hpp, docs/models/sensors.md).
#include "adcs_sim/sensors/sensors.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "adcs_sim/env/ephemeris.hpp"

namespace adcs::sim
{
namespace
{

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Uniform deviate in [0, 1) from the raw 64-bit output (bit-for-bit across
// standard libraries, unlike std::uniform_real_distribution).
double uniform01(std::mt19937_64 &g)
{
    return static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0);
}

void bad(const std::string &what)
{
    throw std::invalid_argument("sensor config: " + what);
}

bool finite_nonneg(double v)
{
    return std::isfinite(v) && v >= 0.0;
}

void check_faults(const FaultConfig &f, const std::string &sensor)
{
    if (!(f.spike_probability >= 0.0 && f.spike_probability <= 1.0)) {
        bad(sensor + ".faults.spike_probability must be in [0, 1]");
    }
    if (!finite_nonneg(f.spike_sigma)) {
        bad(sensor + ".faults.spike_sigma must be >= 0");
    }
    for (std::size_t k = 0; k < f.events.size(); ++k) {
        const FaultEvent &e = f.events[k];
        const std::string name = sensor + ".faults.events[" + std::to_string(k) + "]";
        if (!std::isfinite(e.start_s) || !std::isfinite(e.duration_s)) {
            bad(name + ": start_s and duration_s must be finite");
        }
        if (!e.magnitude.allFinite()) {
            bad(name + ": magnitude must be finite");
        }
    }
}

// Round to the step, keeping the result inside +-range (the outermost code).
double quantise_clamped(double v, double lsb, double range, bool &saturated)
{
    if (std::isnan(v)) {
        return v;
    }
    if (v >= range || v <= -range) {
        saturated = true;
    }
    double q = std::clamp(v, -range, range);
    if (lsb > 0.0) {
        q = std::round(q / lsb) * lsb;
        const double top = std::floor(range / lsb) * lsb;
        q = std::clamp(q, -top, top);
    }
    return q;
}

} // namespace

// ---------------------------------------------------------------- helpers

SensorTruth make_sensor_truth(Instant t, std::uint64_t t_utc_us, const TruthState &state,
                              const Eigen::Matrix3d &dcm_EN, const Eigen::Vector3d &b_N_T,
                              const Eigen::Vector3d &sun_N_m, double shadow_fraction)
{
    SensorTruth s;
    s.t = t;
    s.t_utc_us = t_utc_us;
    s.r_N_m = state.r_N_m;
    s.r_E_m = dcm_EN * state.r_N_m;
    s.dcm_EN = dcm_EN;
    s.q_BN = state.q_BN;
    s.omega_BN_B_rad_s = state.omega_BN_B_rad_s;
    s.gyro_bias_B_rad_s = state.gyro_bias_B_rad_s;
    s.b_N_T = b_N_T;
    s.sun_N_m = sun_N_m;
    s.shadow_fraction = shadow_fraction;
    return s;
}

Eigen::Matrix3d MagnetometerConfig::distortion() const
{
    // Springmann & Cutler 2012, eq. 9 (Foster & Elkaim 2008).
    Eigen::Matrix3d t;
    t << a, 0.0, 0.0,                                      //
        b * std::sin(rho_rad), b * std::cos(rho_rad), 0.0, //
        c * std::sin(lambda_rad), c * std::sin(phi_rad) * std::cos(lambda_rad),
        c * std::cos(phi_rad) * std::cos(lambda_rad);
    return t;
}

double gyro_range_dps(GyroRange r)
{
    switch (r) {
    case GyroRange::dps2000:
        return 2000.0;
    case GyroRange::dps1000:
        return 1000.0;
    case GyroRange::dps500:
        return 500.0;
    case GyroRange::dps250:
        return 250.0;
    case GyroRange::dps125:
        return 125.0;
    }
    throw std::invalid_argument("gyro range: unknown value");
}

double gyro_lsb_per_dps(GyroRange r)
{
    // BMX160 datasheet, gyroscope sensitivity per range (16-bit output).
    switch (r) {
    case GyroRange::dps2000:
        return 16.4;
    case GyroRange::dps1000:
        return 32.8;
    case GyroRange::dps500:
        return 65.6;
    case GyroRange::dps250:
        return 131.2;
    case GyroRange::dps125:
        return 262.4;
    }
    throw std::invalid_argument("gyro range: unknown value");
}

Eigen::Vector3d DiodeConfig::normal_B() const
{
    return {std::cos(elevation_rad) * std::cos(azimuth_rad),
            std::cos(elevation_rad) * std::sin(azimuth_rad), std::sin(elevation_rad)};
}

std::vector<DiodeConfig> PhotodiodeConfig::pycubed_faces()
{
    return {{0.0, 0.0, 1.0},        {kPi, 0.0, 1.0},       {0.5 * kPi, 0.0, 1.0},
            {-0.5 * kPi, 0.0, 1.0}, {0.0, 0.5 * kPi, 1.0}, {0.0, -0.5 * kPi, 1.0}};
}

SensorSuiteConfig SensorSuiteConfig::pycubed_default()
{
    SensorSuiteConfig c;
    c.diodes.diodes = PhotodiodeConfig::pycubed_faces();
    return c;
}

SensorSuiteConfig SensorSuiteConfig::pycubed_uncalibrated()
{
    SensorSuiteConfig c = pycubed_default();
    c.mag.a = 1.04;
    c.mag.b = 0.97;
    c.mag.c = 1.02;
    c.mag.rho_rad = 1.5 * kDeg;
    c.mag.phi_rad = -1.0 * kDeg;
    c.mag.lambda_rad = 2.0 * kDeg;
    c.mag.bias_nT = Eigen::Vector3d(2500.0, -1800.0, 3200.0);
    c.gyro.bias0_rad_s = Eigen::Vector3d(0.1, -0.2, 0.15) * kDeg;
    return c;
}

void validate(const SensorSuiteConfig &c)
{
    const MagnetometerConfig &m = c.mag;
    if (!(m.a > 0.0 && m.b > 0.0 && m.c > 0.0) || !std::isfinite(m.a + m.b + m.c)) {
        bad("mag.a, mag.b, mag.c must be finite and > 0");
    }
    for (double ang : {m.rho_rad, m.phi_rad, m.lambda_rad}) {
        if (!(std::fabs(ang) < 0.25 * kPi)) {
            bad("mag non-orthogonality angles must be within +-45 deg");
        }
    }
    if (!m.bias_nT.allFinite() || !m.coil_bias_nT_per_A.allFinite()) {
        bad("mag.bias_nT and mag.coil_bias_nT_per_A must be finite");
    }
    if (!finite_nonneg(m.noise_nT) || !finite_nonneg(m.lsb_nT)) {
        bad("mag.noise_nT and mag.lsb_nT must be >= 0");
    }
    if (!(m.range_nT.minCoeff() > 0.0) || !m.range_nT.allFinite()) {
        bad("mag.range_nT must be > 0 on every axis");
    }
    check_faults(m.faults, "mag");

    const GyroConfig &g = c.gyro;
    if (!finite_nonneg(g.arw_rad_s_sqrt_hz) || !finite_nonneg(g.bias_rw_rad_s_sqrt_s)) {
        bad("gyro.arw_rad_s_sqrt_hz and gyro.bias_rw_rad_s_sqrt_s must be >= 0");
    }
    if (!g.bias0_rad_s.allFinite() || !g.scale_error.allFinite() || !g.misalignment.allFinite()) {
        bad("gyro bias0, scale_error and misalignment must be finite");
    }
    if (g.misalignment.diagonal().cwiseAbs().maxCoeff() != 0.0) {
        bad("gyro.misalignment must have a zero diagonal (scale errors go in scale_error)");
    }
    if (!(g.scale_error.cwiseAbs().maxCoeff() < 0.5) ||
        !(g.misalignment.cwiseAbs().maxCoeff() < 0.5)) {
        bad("gyro.scale_error and gyro.misalignment must be small (< 0.5)");
    }
    check_faults(g.faults, "gyro");

    const PhotodiodeConfig &d = c.diodes;
    if (d.diodes.empty() || d.diodes.size() > static_cast<std::size_t>(kMaxDiodes)) {
        bad("diodes: 1 to 8 diodes, got " + std::to_string(d.diodes.size()));
    }
    for (std::size_t k = 0; k < d.diodes.size(); ++k) {
        const DiodeConfig &e = d.diodes[k];
        if (!std::isfinite(e.azimuth_rad) || !std::isfinite(e.elevation_rad) ||
            !(e.scale_uA > 0.0) || !std::isfinite(e.scale_uA)) {
            bad("diodes[" + std::to_string(k) + "]: finite angles and scale_uA > 0 required");
        }
    }
    if (!finite_nonneg(d.noise_rel) || !finite_nonneg(d.lsb_uA) || !(d.full_scale_uA > 0.0) ||
        !std::isfinite(d.full_scale_uA)) {
        bad("diodes: noise_rel, lsb_uA >= 0 and full_scale_uA > 0 required");
    }
    if (!finite_nonneg(d.albedo_update_period_s)) {
        bad("diodes.albedo_update_period_s must be >= 0");
    }
    if (!(d.uniform_reflectivity >= 0.0 && d.uniform_reflectivity <= 1.5)) {
        bad("diodes.uniform_reflectivity must be in [0, 1.5]");
    }
    check_faults(d.faults, "diodes");

    const GpsConfig &p = c.gps;
    if (!finite_nonneg(p.sigma_m) || !finite_nonneg(p.dropout_rate_per_s) ||
        !(p.dropout_mean_s > 0.0) || !std::isfinite(p.dropout_mean_s)) {
        bad("gps: sigma_m, dropout_rate_per_s >= 0 and dropout_mean_s > 0 required");
    }
    check_faults(p.faults, "gps");
}

std::vector<DiodeConfig> perturb_diodes(const std::vector<DiodeConfig> &nominal, double scale_err,
                                        double normal_err_rad, std::uint64_t seed)
{
    if (!finite_nonneg(scale_err) || !finite_nonneg(normal_err_rad)) {
        throw std::invalid_argument("perturb_diodes: errors must be finite and >= 0");
    }
    NormalStream n(seed);
    std::vector<DiodeConfig> out = nominal;
    for (DiodeConfig &d : out) {
        const double ns = n.next(), na = n.next(), ne = n.next();
        d.scale_uA *= std::max(0.05, 1.0 + scale_err * ns);
        d.azimuth_rad += normal_err_rad * na;
        d.elevation_rad += normal_err_rad * ne;
        // Past a pole the normal comes down on the other side: reflect the
        // elevation and turn the azimuth half a turn (the same n_B).
        if (d.elevation_rad > 0.5 * kPi) {
            d.elevation_rad = kPi - d.elevation_rad;
            d.azimuth_rad += kPi;
        } else if (d.elevation_rad < -0.5 * kPi) {
            d.elevation_rad = -kPi - d.elevation_rad;
            d.azimuth_rad += kPi;
        }
        d.azimuth_rad = std::remainder(d.azimuth_rad, 2.0 * kPi);
    }
    return out;
}

// ---------------------------------------------------------------- the suite

SensorSuite::SensorSuite(const SensorSuiteConfig &config, std::uint64_t seed,
                         std::shared_ptr<const ReflectivityGrid> reflectivity)
    : cfg_(config), mag_noise_(derive_seed(seed, 100)), gyro_noise_(derive_seed(seed, 101)),
      gyro_walk_(derive_seed(seed, 102)), diode_noise_(derive_seed(seed, 103)),
      gps_noise_(derive_seed(seed, 104)), gps_outage_rng_(derive_seed(seed, 105)),
      spike_mag_(derive_seed(seed, 106)), spike_gyro_(derive_seed(seed, 107)),
      spike_diode_(derive_seed(seed, 108)), spike_gps_(derive_seed(seed, 109)),
      spike_mag_u_(derive_seed(seed, 206)), spike_gyro_u_(derive_seed(seed, 207)),
      spike_diode_u_(derive_seed(seed, 208)), spike_gps_u_(derive_seed(seed, 209))
{
    validate(cfg_);
    mag_t_ = cfg_.mag.distortion();
    gyro_m_ = Eigen::Matrix3d::Identity() + Eigen::Matrix3d(cfg_.gyro.scale_error.asDiagonal()) +
              cfg_.gyro.misalignment;
    for (const DiodeConfig &d : cfg_.diodes.diodes) {
        diode_n_B_.push_back(d.normal_B());
    }
    gyro_bias_ = cfg_.gyro.bias0_rad_s;
    if (cfg_.diodes.enabled && cfg_.diodes.albedo) {
        if (!reflectivity) {
            reflectivity = load_reflectivity_or_uniform(
                cfg_.diodes.reflectivity_file, cfg_.diodes.uniform_reflectivity, &albedo_note_);
        } else {
            albedo_note_ = "reflectivity grid " + reflectivity->source();
        }
        albedo_ = std::make_unique<AlbedoModel>(std::move(reflectivity));
    }
    auto size_state = [](FaultState &s, const FaultConfig &f) {
        s.stuck_value.assign(f.events.size(), std::array<double, kMaxDiodes>{});
        s.stuck_set.assign(f.events.size(), false);
    };
    size_state(fs_mag_, cfg_.mag.faults);
    size_state(fs_gyro_, cfg_.gyro.faults);
    size_state(fs_diode_, cfg_.diodes.faults);
    size_state(fs_gps_, cfg_.gps.faults);
}

bool SensorSuite::fault_active(const FaultEvent &e, double t) const
{
    return t >= e.start_s && (e.duration_s <= 0.0 || t < e.start_s + e.duration_s);
}

namespace
{

// Output-stage faults of a 3-axis sensor: stuck, spike, NaN, dropout (in that
// order of increasing precedence). Returns false when the reading drops out.
template <class Active>
bool apply_output_faults(const FaultConfig &f, std::vector<std::array<double, kMaxDiodes>> &stuck,
                         std::vector<bool> &stuck_set, const Eigen::Vector3d &previous,
                         Eigen::Vector3d &v, Active active, NormalStream &spike_n,
                         std::mt19937_64 &spike_u)
{
    bool valid = true;
    bool nan = false;
    for (std::size_t k = 0; k < f.events.size(); ++k) {
        const FaultEvent &e = f.events[k];
        if (!active(e)) {
            continue;
        }
        switch (e.kind) {
        case FaultKind::stuck:
            if (!stuck_set[k]) {
                for (int i = 0; i < 3; ++i) {
                    stuck[k][static_cast<std::size_t>(i)] = previous[i];
                }
                stuck_set[k] = true;
            }
            for (int i = 0; i < 3; ++i) {
                v[i] = stuck[k][static_cast<std::size_t>(i)];
            }
            break;
        case FaultKind::spike:
            v += e.magnitude;
            break;
        case FaultKind::nan:
            nan = true;
            break;
        case FaultKind::dropout:
            valid = false;
            break;
        case FaultKind::bias_jump:
            break;
        }
    }
    if (f.spike_probability > 0.0 && uniform01(spike_u) < f.spike_probability) {
        v += spike_n.vec3(f.spike_sigma);
    }
    if (nan) {
        v = Eigen::Vector3d::Constant(kNaN);
    }
    if (!valid) {
        v.setZero();
    }
    return valid;
}

template <class Active> Eigen::Vector3d bias_jumps(const FaultConfig &f, Active active)
{
    Eigen::Vector3d j = Eigen::Vector3d::Zero();
    for (const FaultEvent &e : f.events) {
        if (e.kind == FaultKind::bias_jump && active(e)) {
            j += e.magnitude;
        }
    }
    return j;
}

} // namespace

adcs_sensor_packet_t SensorSuite::sample(const SensorTruth &truth, double dt_s)
{
    if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
        throw std::invalid_argument("SensorSuite::sample: dt_s must be > 0, got " +
                                    std::to_string(dt_s));
    }
    if (!truth.r_N_m.allFinite() || !truth.r_E_m.allFinite() || !truth.q_BN.allFinite() ||
        !truth.omega_BN_B_rad_s.allFinite() || !truth.b_N_T.allFinite() ||
        !truth.sun_N_m.allFinite() || !truth.dcm_EN.allFinite() ||
        !truth.coil_current_A.allFinite() || !truth.gyro_bias_B_rad_s.allFinite() ||
        !(truth.shadow_fraction >= 0.0 && truth.shadow_fraction <= 1.0)) {
        throw std::invalid_argument("SensorSuite::sample: non-finite or out-of-range truth");
    }
    if (first_) {
        t0_ = truth.t;
    }
    // Run time rounded to the microsecond (the packet's resolution), so that
    // fault windows given in decimal seconds start on the intended sample
    // despite the two-part Julian date's ~10 ps rounding.
    const double t = std::round(seconds_between(t0_, truth.t) * 1e6) * 1e-6;
    auto active = [this, t](const FaultEvent &e) { return fault_active(e, t); };
    const Eigen::Matrix3d dcm_BN = dcm_from_quat(truth.q_BN);

    SensorRecord &r = rec_;
    r.t_s = t;
    adcs_sensor_packet_t p{};
    p.t_us = truth.t_utc_us;
    std::uint8_t valid = 0u, fault = 0u;

    // ---- magnetometer: m = T B + beta + K i + eta (Springmann & Cutler 2012, eq. 9)
    r.b_B_nT = dcm_BN * truth.b_N_T * 1e9;
    r.mag_bias_nT = cfg_.mag.bias_nT + cfg_.mag.coil_bias_nT_per_A * truth.coil_current_A +
                    bias_jumps(cfg_.mag.faults, active);
    {
        Eigen::Vector3d m = mag_t_ * r.b_B_nT + r.mag_bias_nT + mag_noise_.vec3(cfg_.mag.noise_nT);
        bool sat = false;
        for (int i = 0; i < 3; ++i) {
            m[i] = quantise_clamped(m[i], cfg_.mag.lsb_nT, cfg_.mag.range_nT[i], sat);
        }
        const bool ok =
            apply_output_faults(cfg_.mag.faults, fs_mag_.stuck_value, fs_mag_.stuck_set,
                                first_ ? m : last_mag_, m, active, spike_mag_, spike_mag_u_);
        r.mag_nT = m;
        last_mag_ = m;
        if (cfg_.mag.enabled && ok) {
            valid |= ADCS_SENSOR_VALID_MAG;
            if (sat) {
                fault |= ADCS_SENSOR_FAULT_MAG_SATURATED;
            }
        }
        for (int i = 0; i < 3; ++i) {
            p.mag_B_nT[i] = cfg_.mag.enabled ? static_cast<float>(m[i]) : 0.0f;
        }
    }

    // ---- gyro: w~ = (I + S + M) w + beta + eta, beta a random walk
    r.omega_B_rad_s = truth.omega_BN_B_rad_s;
    if (cfg_.gyro.use_truth_bias) {
        gyro_bias_ = truth.gyro_bias_B_rad_s;
    } else if (!first_ && cfg_.gyro.bias_rw_rad_s_sqrt_s > 0.0) {
        // Exact discretisation of beta' = w: beta += sigma sqrt(dt) n.
        gyro_bias_ += gyro_walk_.vec3(cfg_.gyro.bias_rw_rad_s_sqrt_s * std::sqrt(dt_s));
    }
    r.gyro_bias_B_rad_s = gyro_bias_ + bias_jumps(cfg_.gyro.faults, active);
    {
        // Rate noise averaged over the sample period: sigma = N / sqrt(dt).
        const double sigma = cfg_.gyro.arw_rad_s_sqrt_hz / std::sqrt(dt_s);
        Eigen::Vector3d w =
            gyro_m_ * r.omega_B_rad_s + r.gyro_bias_B_rad_s + gyro_noise_.vec3(sigma);
        const double lsb = kDeg / gyro_lsb_per_dps(cfg_.gyro.range);
        const double range = 32768.0 * lsb; // 16-bit signed output
        bool sat = false;
        for (int i = 0; i < 3; ++i) {
            if (std::isnan(w[i])) {
                continue;
            }
            if (cfg_.gyro.quantise) {
                const double code = std::clamp(std::round(w[i] / lsb), -32768.0, 32767.0);
                sat = sat || code <= -32768.0 || code >= 32767.0;
                w[i] = code * lsb;
            } else {
                sat = sat || std::fabs(w[i]) >= range;
                w[i] = std::clamp(w[i], -range, range);
            }
        }
        const bool ok =
            apply_output_faults(cfg_.gyro.faults, fs_gyro_.stuck_value, fs_gyro_.stuck_set,
                                first_ ? w : last_gyro_, w, active, spike_gyro_, spike_gyro_u_);
        r.gyro_rad_s = w;
        last_gyro_ = w;
        if (cfg_.gyro.enabled && ok) {
            valid |= ADCS_SENSOR_VALID_GYRO;
            if (sat) {
                fault |= ADCS_SENSOR_FAULT_GYRO_SATURATED;
            }
        }
        for (int i = 0; i < 3; ++i) {
            p.gyro_B_rad_s[i] = cfg_.gyro.enabled ? static_cast<float>(w[i]) : 0.0f;
        }
    }

    // ---- photodiodes: I = C max(0, n.s) nu k + C E_alb / E_AM0 k + eta, k = (AU/d)^2
    {
        const Eigen::Vector3d rel_N = truth.sun_N_m - truth.r_N_m;
        r.sun_distance_m = rel_N.norm();
        r.sun_B = r.sun_distance_m > 0.0 ? Eigen::Vector3d(dcm_BN * rel_N / r.sun_distance_m)
                                         : Eigen::Vector3d::Zero();
        r.shadow_fraction = truth.shadow_fraction;
        const double k_dist = (cfg_.diodes.sun_distance_scaling && r.sun_distance_m > 0.0)
                                  ? std::pow(kAstronomicalUnit_m / r.sun_distance_m, 2)
                                  : 1.0;
        const std::size_t n = diode_n_B_.size();
        r.diode_albedo_W_m2.fill(0.0);
        if (albedo_) {
            if (t - last_albedo_t_ >= cfg_.diodes.albedo_update_period_s || first_) {
                albedo_->compute(truth.r_E_m, truth.dcm_EN * truth.sun_N_m, cells_);
                projector_.build(cells_, albedo_->grid().rows(), albedo_->grid().cols());
                last_albedo_t_ = t;
                ++albedo_updates_;
            }
            const Eigen::Matrix3d dcm_EB = truth.dcm_EN * dcm_BN.transpose();
            for (std::size_t j = 0; j < n; ++j) {
                r.diode_albedo_W_m2[j] = projector_.irradiance(dcm_EB * diode_n_B_[j]);
            }
            r.albedo_total_W_m2 = cells_.total_W_m2;
            r.albedo_cells = cells_.cells_used();
        } else {
            r.albedo_total_W_m2 = 0.0;
            r.albedo_cells = 0;
        }
        std::array<double, kMaxDiodes> cur{};
        bool sat = false;
        for (std::size_t j = 0; j < n; ++j) {
            const double c = cfg_.diodes.diodes[j].scale_uA;
            const double cos_inc = diode_n_B_[j].dot(r.sun_B);
            r.diode_direct_uA[j] = c * std::max(0.0, cos_inc) * truth.shadow_fraction * k_dist;
            r.diode_true_uA[j] = r.diode_direct_uA[j] +
                                 c * r.diode_albedo_W_m2[j] / kSolarIrradianceAm0_W_m2 * k_dist;
            double v = r.diode_true_uA[j];
            const double noise = diode_noise_.next() * cfg_.diodes.noise_rel * c;
            if (v > 0.0 || cfg_.diodes.dark_noise) {
                v += noise;
            }
            // A bias jump acts before saturation, on the diodes of its mask.
            for (const FaultEvent &e : cfg_.diodes.faults.events) {
                if (e.kind == FaultKind::bias_jump && active(e) &&
                    ((e.diode_mask >> j) & 1u) != 0u) {
                    v += e.magnitude[0];
                }
            }
            if (v >= cfg_.diodes.full_scale_uA) {
                sat = true;
            }
            v = std::clamp(v, 0.0, cfg_.diodes.full_scale_uA);
            if (cfg_.diodes.lsb_uA > 0.0) {
                v = std::min(std::round(v / cfg_.diodes.lsb_uA) * cfg_.diodes.lsb_uA,
                             std::floor(cfg_.diodes.full_scale_uA / cfg_.diodes.lsb_uA) *
                                 cfg_.diodes.lsb_uA);
            }
            cur[j] = v;
        }
        // Output faults per diode.
        std::uint8_t mask = static_cast<std::uint8_t>((1u << n) - 1u);
        const FaultConfig &f = cfg_.diodes.faults;
        for (std::size_t k = 0; k < f.events.size(); ++k) {
            const FaultEvent &e = f.events[k];
            if (!active(e) || e.kind == FaultKind::bias_jump) {
                continue;
            }
            if (e.kind == FaultKind::stuck && !fs_diode_.stuck_set[k]) {
                fs_diode_.stuck_value[k] = first_ ? cur : last_diode_;
                fs_diode_.stuck_set[k] = true;
            }
            for (std::size_t j = 0; j < n; ++j) {
                if (((e.diode_mask >> j) & 1u) == 0u) {
                    continue;
                }
                switch (e.kind) {
                case FaultKind::stuck:
                    cur[j] = fs_diode_.stuck_value[k][j];
                    break;
                case FaultKind::spike:
                    cur[j] += e.magnitude[0];
                    break;
                case FaultKind::nan:
                    cur[j] = kNaN;
                    break;
                case FaultKind::dropout:
                    mask = static_cast<std::uint8_t>(mask & ~(1u << j));
                    break;
                case FaultKind::bias_jump:
                    break;
                }
            }
        }
        if (f.spike_probability > 0.0 && uniform01(spike_diode_u_) < f.spike_probability) {
            for (std::size_t j = 0; j < n; ++j) {
                cur[j] += spike_diode_.next() * f.spike_sigma;
            }
        }
        for (std::size_t j = 0; j < n; ++j) {
            if (((mask >> j) & 1u) == 0u) {
                cur[j] = 0.0;
            }
        }
        r.diode_uA = cur;
        last_diode_ = cur;
        if (cfg_.diodes.enabled) {
            p.n_diodes = static_cast<std::uint8_t>(n);
            for (std::size_t j = 0; j < n; ++j) {
                p.diode_current_uA[j] = static_cast<float>(cur[j]);
            }
            p.diode_valid_mask = mask;
            if (mask != 0u) {
                valid |= ADCS_SENSOR_VALID_DIODES;
            }
            if (sat) {
                fault |= ADCS_SENSOR_FAULT_DIODE_SATURATED;
            }
        }
    }

    // ---- GPS: r_E + eta, Poisson outages (position held, marked stale)
    {
        r.r_E_m = truth.r_E_m;
        if (!first_ && gps_outage_left_s_ > 0.0) {
            gps_outage_left_s_ -= dt_s;
        }
        if (cfg_.gps.dropout_rate_per_s > 0.0 && gps_outage_left_s_ <= 0.0) {
            // An outage starts within this sample with probability 1 - exp(-rate dt).
            const double u = uniform01(gps_outage_rng_);
            if (u < 1.0 - std::exp(-cfg_.gps.dropout_rate_per_s * dt_s)) {
                gps_outage_left_s_ =
                    -cfg_.gps.dropout_mean_s * std::log(1.0 - uniform01(gps_outage_rng_));
            }
        }
        r.gps_outage = gps_outage_left_s_ > 0.0;
        Eigen::Vector3d g =
            truth.r_E_m + gps_noise_.vec3(cfg_.gps.sigma_m) + bias_jumps(cfg_.gps.faults, active);
        bool fresh = !r.gps_outage;
        if (r.gps_outage) {
            g = gps_last_fix_;
        }
        const bool ok =
            apply_output_faults(cfg_.gps.faults, fs_gps_.stuck_value, fs_gps_.stuck_set,
                                first_ ? g : last_gps_, g, active, spike_gps_, spike_gps_u_);
        if (fresh && ok) {
            gps_last_fix_ = g;
        }
        r.gps_r_E_m = g;
        last_gps_ = g;
        if (cfg_.gps.enabled) {
            if (ok && fresh) {
                valid |= ADCS_SENSOR_VALID_GPS;
            }
            if (!fresh) {
                fault |= ADCS_SENSOR_FAULT_GPS_STALE;
            }
            for (int i = 0; i < 3; ++i) {
                p.gps_r_E_m[i] = static_cast<float>(g[i]);
            }
        }
    }

    p.valid = valid;
    p.fault = fault;
    p.coil_on = truth.coil_current_A.cwiseAbs().maxCoeff() > 0.0;
    r.packet = p;
    first_ = false;
    return p;
}

} // namespace adcs::sim
