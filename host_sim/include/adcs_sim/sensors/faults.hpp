// The fault stage of the sensor models (docs/models/sensors.md, "Faults"):
// scheduled and random faults of one sensor, applied after saturation and
// quantisation (stuck, spike, NaN, dropout) or at the error stage (bias
// jump). Each sensor model owns one FaultInjector with its own streams.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "adcs_sim/random.hpp"

namespace adcs::sim
{

constexpr int kMaxDiodes = 8; // the sensor packet carries diode_current_uA[8]

enum class FaultKind {
    dropout,  // no reading: the valid bit (diodes: the mask bit) cleared, value zero
    stuck,    // the reading frozen at its value just before the fault started
    spike,    // `magnitude` added to the reading (after quantisation)
    nan,      // the reading is NaN (valid bit still set: the firmware must catch it)
    bias_jump // `magnitude` added to the bias from start_s on (before saturation)
};

// One fault of one sensor over [start_s, start_s + duration_s) of run time
// (seconds since the suite's first sample). duration_s <= 0 means "to the end".
struct FaultEvent {
    FaultKind kind = FaultKind::dropout;
    double start_s = 0.0;                                // [s] run time it starts
    double duration_s = 0.0;                             // [s] how long (<= 0: forever)
    Eigen::Vector3d magnitude = Eigen::Vector3d::Zero(); // [sensor unit] spike / bias jump
                                                         // (diodes: magnitude[0], uA)
    std::uint8_t diode_mask = 0xFF;                      // [-] diodes affected (photodiodes only)
    // Whether the event acts at run time t_s.
    bool active(double t_s) const
    {
        return t_s >= start_s && (duration_s <= 0.0 || t_s < start_s + duration_s);
    }
};

// Random faults and scheduled events of one sensor.
struct FaultConfig {
    std::vector<FaultEvent> events; // scheduled faults
    double spike_probability = 0.0; // [-] per sample, a random spike of spike_sigma
    double spike_sigma = 0.0;       // [sensor unit] 1-sigma per axis of a random spike
};

// Throws std::invalid_argument naming `sensor` for a probability outside
// [0, 1], a negative sigma or a non-finite event.
void check_faults(const FaultConfig &f, const std::string &sensor);

// The faults of one sensor over a run. The random spikes draw from two
// streams: `spike_seed` (the spike values) and `spike_u_seed` (whether a
// sample spikes); a configuration without random spikes never draws.
class FaultInjector
{
  public:
    FaultInjector(FaultConfig config, std::uint64_t spike_seed, std::uint64_t spike_u_seed);

    // Sum of the bias jumps active at t_s (3-axis sensors).
    Eigen::Vector3d bias_jump(double t_s) const;
    // Add the bias jumps active at t_s on diode j (magnitude[0] each, one
    // after the other) to its current v.
    void add_diode_bias_jumps(double t_s, std::size_t j, double &v) const;

    // Output faults of a 3-axis reading v at t_s: stuck (at `previous`, the
    // reading before the fault began), spike, random spike, NaN, dropout, in
    // increasing precedence. Returns false when the reading drops out (v is
    // then zero).
    bool apply(double t_s, const Eigen::Vector3d &previous, Eigen::Vector3d &v);
    // The same for n diode currents, per diode of each event's mask. Returns
    // the valid mask (bit j: diode j delivered a reading).
    std::uint8_t apply_diodes(double t_s, const std::array<double, kMaxDiodes> &previous,
                              std::array<double, kMaxDiodes> &cur, std::size_t n);

    const FaultConfig &config() const { return cfg_; }

  private:
    bool random_spike();
    FaultConfig cfg_;
    NormalStream spike_;
    std::mt19937_64 spike_u_;
    // Per event: the value a stuck fault holds (captured when it starts).
    std::vector<std::array<double, kMaxDiodes>> stuck_value_;
    std::vector<bool> stuck_set_;
};

} // namespace adcs::sim
