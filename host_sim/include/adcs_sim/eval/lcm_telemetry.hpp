// LCM publishing of a SIL run and read-back of an lcm-logger log (docs/lcm.md).
//
// The channels and LCM types come from common/schema/lcm_channels.toml and the
// protocol schema (tools/gen_lcm.py); lcm-gen's C++ headers are built under
// build/lcm/include and used only inside lcm_telemetry.cpp, so this header needs
// nothing but the protocol structs.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "adcs/messages.h"

namespace lcm
{
class LCM;
}

namespace adcs::sim
{

// The simulator's true state at one step, as published on ADCS_TRUTH.
struct LcmTruth {
    double r_N_m[3] = {0, 0, 0};             // position, GCRF [m]
    double v_N_m_s[3] = {0, 0, 0};           // velocity, GCRF [m/s]
    double q_BN[4] = {1, 0, 0, 0};           // true attitude, scalar first, N -> B [-]
    double omega_BN_B_rad_s[3] = {0, 0, 0};  // true body rate, body frame [rad/s]
    double gyro_bias_B_rad_s[3] = {0, 0, 0}; // true gyro bias, body frame [rad/s]
    double b_B_nT[3] = {0, 0, 0};            // true geomagnetic field, body frame [nT]
    double sun_B[3] = {0, 0, 0};             // true unit vector to the Sun, body frame [-]
    double shadow = 1.0;                     // visible fraction of the Sun (1 sunlit, 0 umbra)
    double dipole_B_Am2[3] = {0, 0, 0};      // coil dipole applied over the step, body [A m^2]
};

// Everything published for one step. The packet pointers may be null (not
// published then).
struct LcmStep {
    std::int64_t step = 0;                             // step index k, from 0
    double t_s = 0.0;                                  // time since the run's start [s]
    std::int64_t t_us = 0;                             // UTC time tag [us since 1970]
    const adcs_sensor_packet_t *sensors = nullptr;     // sent at t_k
    const adcs_actuator_command_t *actuator = nullptr; // the firmware's answer
    const adcs_telemetry_t *telemetry = nullptr;       // the firmware's telemetry
    LcmTruth truth;                                    // the truth at t_k
    // The estimate's errors as the runner computed them (its summary and
    // timeseries.csv use these); when absent the publisher computes them from
    // the telemetry and the truth.
    std::optional<double> attitude_error_deg; // [deg] NaN: no estimate
    std::optional<double> sun_error_deg;      // [deg] NaN: no sun estimate
};

// Rotation angle between two attitudes q_a and q_b (scalar first) [deg]:
// 2 atan2(|v|, |w|) of q_a (x) q_b*, robust near 0 and 180 deg.
double attitude_angle_deg(const double q_a[4], const double q_b[4]);

// Publishes the channels of docs/lcm.md on one LCM URL (e.g.
// "udpm://239.255.76.67:7667?ttl=0"). Throws std::invalid_argument naming the
// URL when LCM cannot open it, std::runtime_error when a publish fails.
class LcmPublisher
{
  public:
    explicit LcmPublisher(const std::string &url);
    ~LcmPublisher();
    LcmPublisher(const LcmPublisher &) = delete;
    LcmPublisher &operator=(const LcmPublisher &) = delete;

    // ADCS_SENSORS, ADCS_ACTUATOR, ADCS_TELEMETRY (those present), ADCS_TRUTH,
    // and ADCS_ESTIMATE when the telemetry is present.
    void publish_step(const LcmStep &s);
    // ADCS_SUMMARY: the summary's JSON text and the step count.
    void publish_summary(const nlohmann::json &summary, std::int64_t steps);
    // Messages published so far, per channel.
    const std::map<std::string, std::int64_t> &counts() const { return counts_; }

  private:
    void publish(const char *channel, const void *buf, int len);
    template <typename T> void send(const char *channel, const T &msg);
    std::unique_ptr<lcm::LCM> lcm_;
    std::string url_;
    std::map<std::string, std::int64_t> counts_;
};

// One channel of a log: how many events, of which type, and the decoded
// messages (the last one, or every one when asked).
struct LcmChannelLog {
    std::string type;                             // "adcs_lcm.telemetry_t", or "unknown"
    std::int64_t count = 0;                       // events on the channel
    std::int64_t undecoded = 0;                   // events whose bytes matched no type of adcs_lcm
    std::int64_t first_utime = 0;                 // lcm-logger receive time of the first event [us]
    std::int64_t last_utime = 0;                  // and of the last [us]
    nlohmann::json last;                          // last decoded message (null if none)
    nlohmann::json all = nlohmann::json::array(); // every decoded message, if kept
};

struct LcmLog {
    std::int64_t events = 0;
    std::map<std::string, LcmChannelLog> channels;
};

// Reads an lcm-logger log with LCM's log API (lcm::LogFile) and decodes every
// event whose fingerprint is an adcs_lcm type. keep_all: the channels whose
// messages are all kept (the name "*" keeps every channel). Throws
// std::runtime_error naming the file when it cannot be opened or holds no
// event.
LcmLog read_lcm_log(const std::string &path, const std::vector<std::string> &keep_all = {});

nlohmann::json to_json(const LcmLog &log);

} // namespace adcs::sim
