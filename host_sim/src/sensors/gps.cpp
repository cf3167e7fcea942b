// The GPS model (gps.hpp, docs/models/sensors.md).
#include "adcs_sim/sensors/gps.hpp"

#include <cmath>

#include "sensor_stages.hpp"

namespace adcs::sim
{

void validate(const GpsConfig &p)
{
    if (!finite_nonneg(p.sigma_m) || !finite_nonneg(p.dropout_rate_per_s) ||
        !(p.dropout_mean_s > 0.0) || !std::isfinite(p.dropout_mean_s)) {
        sensor_config_error(
            "gps: sigma_m, dropout_rate_per_s >= 0 and dropout_mean_s > 0 required");
    }
    check_faults(p.faults, "gps");
}

Gps::Gps(const GpsConfig &config, Streams streams)
    : cfg_(config), noise_(streams.noise), outage_rng_(streams.outage),
      faults_(config.faults, streams.spike, streams.spike_u)
{
}

bool Gps::update_outage(double dt_s)
{
    if (!first_ && outage_left_s_ > 0.0) {
        outage_left_s_ -= dt_s;
    }
    if (cfg_.dropout_rate_per_s > 0.0 && outage_left_s_ <= 0.0) {
        // An outage starts within this sample with probability 1 - exp(-rate dt).
        const double u = uniform01(outage_rng_);
        if (u < 1.0 - std::exp(-cfg_.dropout_rate_per_s * dt_s)) {
            outage_left_s_ = -cfg_.dropout_mean_s * std::log(1.0 - uniform01(outage_rng_));
        }
    }
    return outage_left_s_ > 0.0;
}

Eigen::Vector3d Gps::errors(const Eigen::Vector3d &r_E_m, double t_s)
{
    return r_E_m + noise_.vec3(cfg_.sigma_m) + faults_.bias_jump(t_s);
}

bool Gps::apply_faults(double t_s, Eigen::Vector3d &g)
{
    const Eigen::Vector3d previous = first_ ? g : last_;
    const bool ok = faults_.apply(t_s, previous, g);
    last_ = g;
    first_ = false;
    return ok;
}

Gps::Reading Gps::sample(const Eigen::Vector3d &r_E_m, double t_s, double dt_s)
{
    Reading r;
    r.outage = update_outage(dt_s);
    Eigen::Vector3d g = errors(r_E_m, t_s);
    if (r.outage) {
        g = last_fix_;
    }
    r.valid = apply_faults(t_s, g);
    if (!r.outage && r.valid) {
        last_fix_ = g;
    }
    r.sensed_r_E_m = g;
    return r;
}

} // namespace adcs::sim
