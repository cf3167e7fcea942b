// LcmObserver (lcm_observer.hpp, docs/lcm.md).
#include "adcs_sim/eval/lcm_observer.hpp"

#include <filesystem>
#include <stdexcept>
#include <thread>

namespace adcs::sim
{

LcmStep to_lcm_step(const sil::StepRecord &r)
{
    LcmStep s;
    s.step = r.k;
    s.t_s = r.t_s;
    s.t_us = static_cast<std::int64_t>(r.truth.t_utc_us);
    s.sensors = &r.sensors;
    s.actuator = &r.actuator;
    s.telemetry = &r.telemetry;
    const TruthState &x = r.truth.x;
    for (int i = 0; i < 3; ++i) {
        s.truth.r_N_m[i] = x.r_N_m[i];
        s.truth.v_N_m_s[i] = x.v_N_m_s[i];
        s.truth.omega_BN_B_rad_s[i] = x.omega_BN_B_rad_s[i];
        s.truth.gyro_bias_B_rad_s[i] = x.gyro_bias_B_rad_s[i];
        s.truth.b_B_nT[i] = r.truth.b_B_nT[i];
        s.truth.sun_B[i] = r.truth.sun_B[i];
        s.truth.dipole_B_Am2[i] = r.dipole_B_Am2[i];
    }
    for (int i = 0; i < 4; ++i) {
        s.truth.q_BN[i] = x.q_BN[i]; // Quat: [w, x, y, z]
    }
    s.truth.shadow = r.truth.shadow;
    s.attitude_error_deg = r.attitude_error_deg;
    s.sun_error_deg = r.sun_error_deg;
    return s;
}

LcmObserver::LcmObserver(const std::string &url, const std::string &log_path, double realtime)
    : realtime_(realtime)
{
    if (!(realtime >= 0.0)) {
        throw std::invalid_argument("--lcm-realtime must be >= 0 (0: no pacing)");
    }
    if (url.empty() && log_path.empty()) {
        throw std::invalid_argument("LcmObserver needs an LCM URL or a log file");
    }
    if (!url.empty()) {
        pubs_.push_back(std::make_unique<LcmPublisher>(url));
    }
    if (!log_path.empty()) {
        // LCM's file provider writes every message published on it to the log.
        const std::string abs = std::filesystem::absolute(log_path).string();
        pubs_.push_back(std::make_unique<LcmPublisher>("file://" + abs + "?mode=w"));
    }
}

const std::map<std::string, std::int64_t> &LcmObserver::counts() const
{
    return pubs_.front()->counts();
}

void LcmObserver::on_step(const sil::StepRecord &record)
{
    if (!started_) {
        started_ = true;
        t0_s_ = record.t_s;
        wall0_ = std::chrono::steady_clock::now();
    }
    if (realtime_ > 0.0) {
        // Pacing: step k goes out no earlier than (t_k - t_0) / realtime after the first.
        const std::chrono::duration<double> lag((record.t_s - t0_s_) / realtime_);
        std::this_thread::sleep_until(
            wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(lag));
    }
    const LcmStep s = to_lcm_step(record);
    for (auto &p : pubs_) {
        p->publish_step(s);
    }
    ++steps_;
}

void LcmObserver::on_end(const nlohmann::json &summary)
{
    for (auto &p : pubs_) {
        p->publish_summary(summary, steps_);
    }
}

} // namespace adcs::sim
