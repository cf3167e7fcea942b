// The sensor packet from the models' readings (private to
// host_sim/src/sensors): one function per sensor, shared by the SensorSuite
// and CalibratedSensors so both fill the packet the same way. Each ORs its
// valid and fault bits into p.
#pragma once

#include <cstddef>

#include "adcs/messages.h"
#include "adcs_sim/sensors/gps.hpp"
#include "adcs_sim/sensors/gyro.hpp"
#include "adcs_sim/sensors/magnetometer.hpp"
#include "adcs_sim/sensors/photodiodes.hpp"

namespace adcs::sim
{

inline void pack_mag(bool enabled, const Magnetometer::Reading &m, adcs_sensor_packet_t &p)
{
    if (enabled && m.valid) {
        p.valid |= ADCS_SENSOR_VALID_MAG;
        if (m.saturated) {
            p.fault |= ADCS_SENSOR_FAULT_MAG_SATURATED;
        }
    }
    for (int i = 0; i < 3; ++i) {
        p.mag_B_nT[i] = enabled ? static_cast<float>(m.sensed_nT[i]) : 0.0f;
    }
}

inline void pack_gyro(bool enabled, const Gyro::Reading &g, adcs_sensor_packet_t &p)
{
    if (enabled && g.valid) {
        p.valid |= ADCS_SENSOR_VALID_GYRO;
        if (g.saturated) {
            p.fault |= ADCS_SENSOR_FAULT_GYRO_SATURATED;
        }
    }
    for (int i = 0; i < 3; ++i) {
        p.gyro_B_rad_s[i] = enabled ? static_cast<float>(g.sensed_rad_s[i]) : 0.0f;
    }
}

inline void pack_diodes(bool enabled, const Photodiodes::Reading &d, std::size_t n,
                        adcs_sensor_packet_t &p)
{
    if (!enabled) {
        return;
    }
    p.n_diodes = static_cast<std::uint8_t>(n);
    for (std::size_t j = 0; j < n; ++j) {
        p.diode_current_uA[j] = static_cast<float>(d.sensed_uA[j]);
    }
    p.diode_valid_mask = d.valid_mask;
    if (d.valid_mask != 0u) {
        p.valid |= ADCS_SENSOR_VALID_DIODES;
    }
    if (d.saturated) {
        p.fault |= ADCS_SENSOR_FAULT_DIODE_SATURATED;
    }
}

inline void pack_gps(bool enabled, const Gps::Reading &s, adcs_sensor_packet_t &p)
{
    if (!enabled) {
        return;
    }
    if (s.valid && !s.outage) {
        p.valid |= ADCS_SENSOR_VALID_GPS;
    }
    if (s.outage) {
        p.fault |= ADCS_SENSOR_FAULT_GPS_STALE;
    }
    for (int i = 0; i < 3; ++i) {
        p.gps_r_E_m[i] = static_cast<float>(s.sensed_r_E_m[i]);
    }
}

} // namespace adcs::sim
