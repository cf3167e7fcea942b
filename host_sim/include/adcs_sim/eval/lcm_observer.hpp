// The LCM publisher as a RunObserver of the SIL runner: `adcs-sim run --lcm URL`
// and `--lcm-log` (docs/lcm.md). Publishes every step's sensors, actuator
// command, telemetry, truth and estimate, and the summary at the end, on a
// live LCM URL, into an LCM log file (LCM's file provider), or both.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "adcs_sim/eval/lcm_telemetry.hpp"
#include "adcs_sim/sil/runner.hpp"

namespace adcs::sim
{

class LcmObserver : public sil::RunObserver
{
  public:
    // url: an LCM URL to publish on ("" for none); log_path: an LCM log file
    // to write ("" for none); at least one of them. realtime: publish no
    // faster than this many times real time (the run sleeps between steps);
    // 0 publishes as fast as the run goes. Throws std::invalid_argument when
    // LCM cannot open the URL or the file, or realtime < 0.
    LcmObserver(const std::string &url, const std::string &log_path, double realtime = 0.0);
    void on_step(const sil::StepRecord &record) override;
    void on_end(const nlohmann::json &summary) override;
    // Messages published so far per channel (the same on each destination).
    const std::map<std::string, std::int64_t> &counts() const;

  private:
    std::vector<std::unique_ptr<LcmPublisher>> pubs_;
    double realtime_;
    double t0_s_ = 0.0;
    bool started_ = false;
    std::chrono::steady_clock::time_point wall0_;
    std::int64_t steps_ = 0;
};

// The truth and packets of a step record in the publisher's form (the packet
// pointers point into `record`).
LcmStep to_lcm_step(const sil::StepRecord &record);

} // namespace adcs::sim
