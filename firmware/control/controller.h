/*
 * The controller of the mode (docs/control.md): B-cross / B-dot detumbling,
 * rate damping then sun or nadir pointing with the gravity-gradient and
 * residual-dipole feed-forward, the residual-dipole estimator of the
 * coils-off modes, and the actuator command with duty cycling (adcs.h, top).
 */
#ifndef ADCS_CONTROL_CONTROLLER_H
#define ADCS_CONTROL_CONTROLLER_H

#include <stdint.h>

#include "../adcs.h"
#include "../adcs_stage.h"

#ifdef __cplusplus
extern "C" {
#endif

#define CONTROLLER_DIPOLE_WINDOW_S 60.0f  /* [s] residual-dipole estimator window */
#define CONTROLLER_DIPOLE_MIN_WINDOWS 20u /* windows before the estimate is used */

/* Fill ci->rate_ok, ci->w_B_rad_s (the held gyro sample minus the estimated bias, while
 * the gyro is not lost), ci->field_ok and ci->b_ctrl_B_nT (the reading, else the model
 * rotated by the estimate) from self and the rest of *ci. */
void controller_prepare(const adcs_t *self, adcs_stage_in_t *ci);

/* The residual-dipole estimator (dipole_est.h): one step while the coils were off over the
 * last interval in MAG_CAL, DIODE_CAL and ESTIMATE, with a rate, a field, an attitude and a
 * position; otherwise the open window is dropped. */
void controller_dipole_estimate(adcs_t *self, const adcs_stage_in_t *ci);

/*
 * The controller of self->mm.mode; fills *act (coils OFF in BOOT, SAFE, MAG_CAL,
 * DIODE_CAL, ESTIMATE or without a usable dipole), records the commanded dipole in self
 * and returns ADCS_ADCS_FAULT_ACTUATOR_SATURATED when the command was clipped, else 0.
 */
uint16_t controller_step(adcs_t *self, const adcs_stage_in_t *ci, adcs_actuator_command_t *act);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CONTROL_CONTROLLER_H */
