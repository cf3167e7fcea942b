// LCM publishing and log read-back (lcm_telemetry.hpp, docs/lcm.md).
#include "adcs_sim/eval/lcm_telemetry.hpp"

#include <algorithm>
#include <cmath>
#include <lcm/lcm-cpp.hpp>
#include <stdexcept>
#include <vector>

#include "adcs_lcm/support.hpp"

namespace adcs::sim
{

double attitude_angle_deg(const double q_a[4], const double q_b[4])
{
    // Vector and scalar part of q_a (x) conj(q_b), Hamilton product, scalar first.
    const double w = q_a[0] * q_b[0] + q_a[1] * q_b[1] + q_a[2] * q_b[2] + q_a[3] * q_b[3];
    const double x = -q_a[0] * q_b[1] + q_a[1] * q_b[0] - q_a[2] * q_b[3] + q_a[3] * q_b[2];
    const double y = -q_a[0] * q_b[2] + q_a[1] * q_b[3] + q_a[2] * q_b[0] - q_a[3] * q_b[1];
    const double z = -q_a[0] * q_b[3] - q_a[1] * q_b[2] + q_a[2] * q_b[1] + q_a[3] * q_b[0];
    const double v = std::sqrt(x * x + y * y + z * z);
    return 2.0 * std::atan2(v, std::fabs(w)) * 180.0 / M_PI;
}

LcmPublisher::LcmPublisher(const std::string &url)
    : lcm_(std::make_unique<lcm::LCM>(url)), url_(url)
{
    if (!lcm_->good()) {
        throw std::invalid_argument("--lcm: LCM cannot open the URL '" + url +
                                    "' (expected e.g. udpm://239.255.76.67:7667?ttl=0)");
    }
}

LcmPublisher::~LcmPublisher() = default;

void LcmPublisher::publish(const char *channel, const void *buf, int len)
{
    if (lcm_->publish(channel, buf, static_cast<unsigned int>(len)) != 0) {
        throw std::runtime_error(std::string("LCM publish on ") + channel + " to " + url_ +
                                 " failed");
    }
    ++counts_[channel];
}

template <typename T> void LcmPublisher::send(const char *channel, const T &msg)
{
    const int n = msg.getEncodedSize();
    std::vector<std::uint8_t> buf(static_cast<size_t>(n));
    if (msg.encode(buf.data(), 0, n) != n) {
        throw std::runtime_error(std::string("LCM encode for ") + channel + " failed");
    }
    publish(channel, buf.data(), n);
}

void LcmPublisher::publish_step(const LcmStep &s)
{
    using namespace adcs_lcm;
    if (s.sensors != nullptr) {
        send(CHANNEL_ADCS_SENSORS, to_lcm(*s.sensors));
    }
    if (s.actuator != nullptr) {
        send(CHANNEL_ADCS_ACTUATOR, to_lcm(*s.actuator));
    }
    if (s.telemetry != nullptr) {
        send(CHANNEL_ADCS_TELEMETRY, to_lcm(*s.telemetry));
    }
    truth_t t{};
    t.step = s.step;
    t.t_s = s.t_s;
    t.t_us = s.t_us;
    std::copy(s.truth.r_N_m, s.truth.r_N_m + 3, t.r_N_m);
    std::copy(s.truth.v_N_m_s, s.truth.v_N_m_s + 3, t.v_N_m_s);
    std::copy(s.truth.q_BN, s.truth.q_BN + 4, t.q_BN);
    std::copy(s.truth.omega_BN_B_rad_s, s.truth.omega_BN_B_rad_s + 3, t.omega_BN_B_rad_s);
    std::copy(s.truth.gyro_bias_B_rad_s, s.truth.gyro_bias_B_rad_s + 3, t.gyro_bias_B_rad_s);
    std::copy(s.truth.b_B_nT, s.truth.b_B_nT + 3, t.b_B_nT);
    std::copy(s.truth.sun_B, s.truth.sun_B + 3, t.sun_B);
    t.shadow = s.truth.shadow;
    std::copy(s.truth.dipole_B_Am2, s.truth.dipole_B_Am2 + 3, t.dipole_B_Am2);
    send(CHANNEL_ADCS_TRUTH, t);
    if (s.telemetry == nullptr) {
        return;
    }
    const adcs_telemetry_t &tm = *s.telemetry;
    estimate_t e{};
    e.step = s.step;
    e.t_s = s.t_s;
    e.t_us = s.t_us;
    e.mode = static_cast<std::uint8_t>(tm.mode);
    for (int i = 0; i < 4; ++i) {
        e.q_BN_est[i] = static_cast<double>(tm.q_BN[i]);
        e.q_BN_true[i] = s.truth.q_BN[i];
    }
    e.attitude_error_deg =
        s.attitude_error_deg ? *s.attitude_error_deg : attitude_angle_deg(e.q_BN_est, e.q_BN_true);
    for (int i = 0; i < 3; ++i) {
        e.omega_error_B_rad_s[i] =
            static_cast<double>(tm.omega_BN_B_rad_s[i]) - s.truth.omega_BN_B_rad_s[i];
        e.gyro_bias_error_B_rad_s[i] =
            static_cast<double>(tm.gyro_bias_B_rad_s[i]) - s.truth.gyro_bias_B_rad_s[i];
    }
    e.sun_error_deg = std::nan("");
    if (s.sun_error_deg) {
        e.sun_error_deg = *s.sun_error_deg;
    } else if ((tm.est & ADCS_EST_FLAGS_SUN_VALID) != 0u) {
        double dot = 0.0;
        double n_est = 0.0;
        double n_true = 0.0;
        for (int i = 0; i < 3; ++i) {
            dot += static_cast<double>(tm.sun_B[i]) * s.truth.sun_B[i];
            n_est += static_cast<double>(tm.sun_B[i]) * static_cast<double>(tm.sun_B[i]);
            n_true += s.truth.sun_B[i] * s.truth.sun_B[i];
        }
        if (n_est > 0.0 && n_true > 0.0) {
            const double c = std::clamp(dot / std::sqrt(n_est * n_true), -1.0, 1.0);
            e.sun_error_deg = std::acos(c) * 180.0 / M_PI;
        }
    }
    send(CHANNEL_ADCS_ESTIMATE, e);
}

void LcmPublisher::publish_summary(const nlohmann::json &summary, std::int64_t steps)
{
    adcs_lcm::run_summary_t m{};
    m.steps = steps;
    m.json = summary.dump();
    send(adcs_lcm::CHANNEL_ADCS_SUMMARY, m);
}

LcmLog read_lcm_log(const std::string &path, const std::vector<std::string> &keep_all)
{
    lcm::LogFile file(path, "r");
    if (!file.good()) {
        throw std::runtime_error("cannot open LCM log '" + path + "'");
    }
    const bool keep_every =
        std::find(keep_all.begin(), keep_all.end(), std::string("*")) != keep_all.end();
    LcmLog log;
    for (const lcm::LogEvent *ev = file.readNextEvent(); ev != nullptr; ev = file.readNextEvent()) {
        LcmChannelLog &ch = log.channels[ev->channel];
        if (ch.count == 0) {
            ch.first_utime = ev->timestamp;
        }
        ++ch.count;
        ++log.events;
        ch.last_utime = ev->timestamp;
        nlohmann::json msg;
        std::string type;
        if (!adcs_lcm::decode_to_json(ev->data, ev->datalen, &msg, &type)) {
            ++ch.undecoded;
            if (ch.type.empty()) {
                ch.type = "unknown";
            }
            continue;
        }
        if (ch.type.empty() || ch.type == "unknown") {
            ch.type = type;
        } else if (ch.type != type) {
            ch.type = "mixed";
        }
        if (keep_every ||
            std::find(keep_all.begin(), keep_all.end(), ev->channel) != keep_all.end()) {
            ch.all.push_back(msg);
        }
        ch.last = std::move(msg);
    }
    if (log.events == 0) {
        throw std::runtime_error("LCM log '" + path + "' holds no event (not an lcm-logger log?)");
    }
    return log;
}

nlohmann::json to_json(const LcmLog &log)
{
    nlohmann::json channels = nlohmann::json::object();
    for (const auto &[name, ch] : log.channels) {
        nlohmann::json j = {{"type", ch.type},
                            {"count", ch.count},
                            {"undecoded", ch.undecoded},
                            {"first_utime", ch.first_utime},
                            {"last_utime", ch.last_utime},
                            {"last", ch.last}};
        if (!ch.all.empty()) {
            j["messages"] = ch.all;
        }
        channels[name] = j;
    }
    return {{"events", log.events}, {"schema_hash", adcs_lcm::kSchemaHash}, {"channels", channels}};
}

} // namespace adcs::sim
