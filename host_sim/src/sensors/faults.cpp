// The fault stage of the sensor models (faults.hpp, docs/models/sensors.md).
#include "adcs_sim/sensors/faults.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace adcs::sim
{
namespace
{

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void bad(const std::string &what)
{
    throw std::invalid_argument("sensor config: " + what);
}

} // namespace

void check_faults(const FaultConfig &f, const std::string &sensor)
{
    if (!(f.spike_probability >= 0.0 && f.spike_probability <= 1.0)) {
        bad(sensor + ".faults.spike_probability must be in [0, 1]");
    }
    if (!(std::isfinite(f.spike_sigma) && f.spike_sigma >= 0.0)) {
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

FaultInjector::FaultInjector(FaultConfig config, std::uint64_t spike_seed,
                             std::uint64_t spike_u_seed)
    : cfg_(std::move(config)), spike_(spike_seed), spike_u_(spike_u_seed),
      stuck_value_(cfg_.events.size(), std::array<double, kMaxDiodes>{}),
      stuck_set_(cfg_.events.size(), false)
{
}

Eigen::Vector3d FaultInjector::bias_jump(double t_s) const
{
    Eigen::Vector3d j = Eigen::Vector3d::Zero();
    for (const FaultEvent &e : cfg_.events) {
        if (e.kind == FaultKind::bias_jump && e.active(t_s)) {
            j += e.magnitude;
        }
    }
    return j;
}

void FaultInjector::add_diode_bias_jumps(double t_s, std::size_t j, double &v) const
{
    for (const FaultEvent &e : cfg_.events) {
        if (e.kind == FaultKind::bias_jump && e.active(t_s) && ((e.diode_mask >> j) & 1u) != 0u) {
            v += e.magnitude[0];
        }
    }
}

bool FaultInjector::random_spike()
{
    return cfg_.spike_probability > 0.0 && uniform01(spike_u_) < cfg_.spike_probability;
}

bool FaultInjector::apply(double t_s, const Eigen::Vector3d &previous, Eigen::Vector3d &v)
{
    bool valid = true;
    bool nan = false;
    for (std::size_t k = 0; k < cfg_.events.size(); ++k) {
        const FaultEvent &e = cfg_.events[k];
        if (!e.active(t_s)) {
            continue;
        }
        switch (e.kind) {
        case FaultKind::stuck:
            if (!stuck_set_[k]) {
                for (int i = 0; i < 3; ++i) {
                    stuck_value_[k][static_cast<std::size_t>(i)] = previous[i];
                }
                stuck_set_[k] = true;
            }
            for (int i = 0; i < 3; ++i) {
                v[i] = stuck_value_[k][static_cast<std::size_t>(i)];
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
        case FaultKind::bias_jump: // acts at the error stage (bias_jump)
            break;
        }
    }
    if (random_spike()) {
        v += spike_.vec3(cfg_.spike_sigma);
    }
    if (nan) {
        v = Eigen::Vector3d::Constant(kNaN);
    }
    if (!valid) {
        v.setZero();
    }
    return valid;
}

std::uint8_t FaultInjector::apply_diodes(double t_s, const std::array<double, kMaxDiodes> &previous,
                                         std::array<double, kMaxDiodes> &cur, std::size_t n)
{
    std::uint8_t mask = static_cast<std::uint8_t>((1u << n) - 1u);
    for (std::size_t k = 0; k < cfg_.events.size(); ++k) {
        const FaultEvent &e = cfg_.events[k];
        if (!e.active(t_s) || e.kind == FaultKind::bias_jump) {
            continue;
        }
        if (e.kind == FaultKind::stuck && !stuck_set_[k]) {
            stuck_value_[k] = previous;
            stuck_set_[k] = true;
        }
        for (std::size_t j = 0; j < n; ++j) {
            if (((e.diode_mask >> j) & 1u) == 0u) {
                continue;
            }
            switch (e.kind) {
            case FaultKind::stuck:
                cur[j] = stuck_value_[k][j];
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
    if (random_spike()) {
        for (std::size_t j = 0; j < n; ++j) {
            cur[j] += spike_.next() * cfg_.spike_sigma;
        }
    }
    for (std::size_t j = 0; j < n; ++j) {
        if (((mask >> j) & 1u) == 0u) {
            cur[j] = 0.0;
        }
    }
    return mask;
}

} // namespace adcs::sim
