// Helpers shared by the sensor models (private to host_sim/src/sensors).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace adcs::sim
{

constexpr double kSensorPi = 3.14159265358979323846;
constexpr double kSensorDeg = kSensorPi / 180.0;

[[noreturn]] inline void sensor_config_error(const std::string &what)
{
    throw std::invalid_argument("sensor config: " + what);
}

inline bool finite_nonneg(double v)
{
    return std::isfinite(v) && v >= 0.0;
}

// Round to the step, keeping the result inside +-range (the outermost code);
// sets `saturated` when v reaches the range. NaN passes through.
inline double quantise_clamped(double v, double lsb, double range, bool &saturated)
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

} // namespace adcs::sim
