/*
 * The in-flight calibration runners (docs/control.md, "MAG_CAL" and
 * "DIODE_CAL"): feeding the magnetometer and photodiode calibrations from
 * the step, adopting a converged result, and the ground's CAL_START and
 * CAL_ABORT.
 */
#ifndef ADCS_CALIBRATION_CAL_RUN_H
#define ADCS_CALIBRATION_CAL_RUN_H

#include <stdint.h>

#include "../adcs.h"
#include "../adcs_stage.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One step of the calibration of the mode (MAG_CAL or DIODE_CAL; nothing in the others). */
void cal_run_step(adcs_t *self, const adcs_stage_in_t *ci);

/* ADCS_ADCS_FAULT_CAL_FAILED when either calibration is FAILED, else 0. */
uint16_t cal_run_fault(const adcs_t *self);

/* CAL_START (start = 1) or CAL_ABORT (start = 0) of target (ADCS_CAL_TARGET_*);
 * returns an ADCS_CMD_RESULT_* (docs/control.md, "Commands"). */
uint8_t adcs_cal_command(adcs_t *self, uint8_t target, int start);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CALIBRATION_CAL_RUN_H */
