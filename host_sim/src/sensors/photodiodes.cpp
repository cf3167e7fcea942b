// The photodiode model (photodiodes.hpp, docs/models/sensors.md).
#include "adcs_sim/sensors/photodiodes.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sensor_stages.hpp"

namespace adcs::sim
{
namespace
{

std::vector<Eigen::Vector3d> normals_of(const std::vector<DiodeConfig> &diodes)
{
    std::vector<Eigen::Vector3d> n;
    for (const DiodeConfig &d : diodes) {
        n.push_back(d.normal_B());
    }
    return n;
}

} // namespace

Eigen::Vector3d DiodeConfig::normal_B() const
{
    return {std::cos(elevation_rad) * std::cos(azimuth_rad),
            std::cos(elevation_rad) * std::sin(azimuth_rad), std::sin(elevation_rad)};
}

std::vector<DiodeConfig> PhotodiodeConfig::pycubed_faces()
{
    constexpr double kPi = kSensorPi;
    return {{0.0, 0.0, 1.0},        {kPi, 0.0, 1.0},       {0.5 * kPi, 0.0, 1.0},
            {-0.5 * kPi, 0.0, 1.0}, {0.0, 0.5 * kPi, 1.0}, {0.0, -0.5 * kPi, 1.0}};
}

void validate(const PhotodiodeConfig &d)
{
    if (d.diodes.empty() || d.diodes.size() > static_cast<std::size_t>(kMaxDiodes)) {
        sensor_config_error("diodes: 1 to 8 diodes, got " + std::to_string(d.diodes.size()));
    }
    for (std::size_t k = 0; k < d.diodes.size(); ++k) {
        const DiodeConfig &e = d.diodes[k];
        if (!std::isfinite(e.azimuth_rad) || !std::isfinite(e.elevation_rad) ||
            !(e.scale_uA > 0.0) || !std::isfinite(e.scale_uA)) {
            sensor_config_error("diodes[" + std::to_string(k) +
                                "]: finite angles and scale_uA > 0 required");
        }
    }
    if (!finite_nonneg(d.noise_rel) || !finite_nonneg(d.lsb_uA) || !(d.full_scale_uA > 0.0) ||
        !std::isfinite(d.full_scale_uA)) {
        sensor_config_error("diodes: noise_rel, lsb_uA >= 0 and full_scale_uA > 0 required");
    }
    if (!finite_nonneg(d.albedo_update_period_s)) {
        sensor_config_error("diodes.albedo_update_period_s must be >= 0");
    }
    if (!(d.uniform_reflectivity >= 0.0 && d.uniform_reflectivity <= 1.5)) {
        sensor_config_error("diodes.uniform_reflectivity must be in [0, 1.5]");
    }
    check_faults(d.faults, "diodes");
}

Photodiodes::Photodiodes(const PhotodiodeConfig &config, Streams streams)
    : Photodiodes(config, normals_of(config.diodes), streams)
{
}

Photodiodes::Photodiodes(const PhotodiodeConfig &config, std::vector<Eigen::Vector3d> normals_B,
                         Streams streams)
    : cfg_(config), n_B_(std::move(normals_B)), noise_(streams.noise),
      faults_(config.faults, streams.spike, streams.spike_u)
{
    if (n_B_.size() != cfg_.diodes.size() || n_B_.size() > static_cast<std::size_t>(kMaxDiodes)) {
        throw std::invalid_argument("Photodiodes: one normal per diode, at most 8");
    }
}

void Photodiodes::true_currents(const DiodeIllumination &ill, Reading &r) const
{
    const double k = ill.distance_factor;
    for (std::size_t j = 0; j < n_B_.size(); ++j) {
        const double c = cfg_.diodes[j].scale_uA;
        const double cos_inc = n_B_[j].dot(ill.sun_B);
        r.direct_uA[j] = c * std::max(0.0, cos_inc) * ill.shadow_fraction * k;
        r.true_uA[j] = r.direct_uA[j] + c * ill.albedo_W_m2[j] / kSolarIrradianceAm0_W_m2 * k;
    }
}

void Photodiodes::errors(double t_s, Reading &r)
{
    for (std::size_t j = 0; j < n_B_.size(); ++j) {
        double v = r.true_uA[j];
        double noise = noise_.next() * cfg_.noise_rel;
        if (cfg_.noise_relative_to_scale) {
            noise *= cfg_.diodes[j].scale_uA;
        }
        if (v > 0.0 || cfg_.dark_noise) {
            v += noise;
        }
        // A bias jump acts before saturation, on the diodes of its mask.
        faults_.add_diode_bias_jumps(t_s, j, v);
        r.sensed_uA[j] = v;
    }
}

void Photodiodes::saturate_quantise(Reading &r) const
{
    const double fs = cfg_.full_scale_uA;
    const double lsb = cfg_.lsb_uA;
    for (std::size_t j = 0; j < n_B_.size(); ++j) {
        double v = r.sensed_uA[j];
        if (v >= fs) {
            r.saturated = true;
        }
        v = std::clamp(v, 0.0, fs);
        if (lsb > 0.0) {
            v = std::min(std::round(v / lsb) * lsb, std::floor(fs / lsb) * lsb);
        }
        r.sensed_uA[j] = v;
    }
}

void Photodiodes::apply_faults(double t_s, Reading &r)
{
    const std::array<double, kMaxDiodes> previous = first_ ? r.sensed_uA : last_;
    r.valid_mask = faults_.apply_diodes(t_s, previous, r.sensed_uA, n_B_.size());
    last_ = r.sensed_uA;
    first_ = false;
}

Photodiodes::Reading Photodiodes::sample(const DiodeIllumination &ill, double t_s)
{
    Reading r;
    true_currents(ill, r);
    errors(t_s, r);
    saturate_quantise(r);
    apply_faults(t_s, r);
    return r;
}

} // namespace adcs::sim
