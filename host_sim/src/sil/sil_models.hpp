// The SIL runner's sensor and actuator models behind small interfaces
// (private to host_sim/src/sil): the scenario chooses which (sensors.model,
// actuators.model); the magnetometer-calibration bookkeeping of the summary.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "adcs/messages.h"
#include "adcs_sim/sil/lockstep.hpp"
#include "adcs_sim/sil/runner.hpp"
#include "adcs_sim/sil/scenario.hpp"
#include "adcs_sim/world.hpp"

namespace adcs::sim::sil
{

class SensorModel
{
  public:
    virtual ~SensorModel() = default;
    // The packet of one step of dt_s at w; coils_on / coil_current_A: the
    // coils' state while the magnetometer samples.
    virtual adcs_sensor_packet_t sample(const WorldSample &w, double dt_s, bool coils_on,
                                        const Eigen::Vector3d &coil_current_A) = 0;
    virtual nlohmann::json describe() const = 0;
    // True magnetometer parameters {a, b, c, rho_deg, phi_deg, lambda_deg,
    // bias_nT[3]}, or null when the model has none (calibrated sensors).
    virtual nlohmann::json true_mag_params() const { return nullptr; }
};

class ActuatorModel
{
  public:
    virtual ~ActuatorModel() = default;
    // Latch the command of this step (t = 0 is the command's time).
    virtual void command(const adcs_actuator_command_t &cmd) = 0;
    // Mean dipole over [t0_s, t1_s] after the command [A m^2].
    virtual Eigen::Vector3d mean_dipole_B_Am2(double t0_s, double t1_s) const = 0;
    // Times after the command at which the dipole changes (a coil switches
    // off), ascending; between them the dipole is constant.
    virtual std::vector<double> switch_times_s() const = 0;
    // Coil currents t_s after the command [A] (zero for the ideal model).
    virtual Eigen::Vector3d current_A_at(double t_s) const = 0;
    // Coils energised t_s after the command.
    virtual bool on_at(double t_s) const = 0;
    virtual nlohmann::json describe() const = 0;
};

std::unique_ptr<SensorModel> make_sensor_model(const Scenario &s);
std::unique_ptr<ActuatorModel> make_actuator_model(const Scenario &s);

// Raw magnetometer samples (coils off) and the true field magnitude, for
// the residuals before and after the firmware's calibration.
class MagCalLog
{
  public:
    void add(const StepRecord &r);
    // The summary's mag_cal object: the firmware's estimate read over the
    // link (the CalReport of a CAL_REPORT command, adcs_link.h), the true
    // parameters when the sensor model has them, and the magnitude residual
    // rms before (raw readings) and after (readings corrected with the estimate).
    nlohmann::json summary(LockstepLink &link, std::uint16_t &cmd_seq, const SensorModel &sensors);

  private:
    std::vector<Eigen::Vector3d> m_nT_;
    std::vector<double> bref_nT_;
};

} // namespace adcs::sim::sil
