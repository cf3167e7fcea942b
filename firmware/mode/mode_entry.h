/*
 * The ADCS side of the mode manager (mode_manager.h holds the pure logic):
 * what the manager is fed each step and what is done on entering a mode
 * (filter resets, calibration starts; docs/control.md, "Mode manager").
 */
#ifndef ADCS_MODE_MODE_ENTRY_H
#define ADCS_MODE_MODE_ENTRY_H

#include <stdint.h>

#include "../adcs.h"
#include "../adcs_stage.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The actions on entering self->mm.mode: MAG_CAL clears the samples, DIODE_CAL starts the
 * augmented filter (FAILED if it cannot), DETUMBLE resets B-dot, the pointing modes reset
 * the PID, start by damping and take the residual-dipole estimate if it has one. */
void adcs_mode_entry(adcs_t *self);

/*
 * One step of the mode manager from *ci and this step's fault bits (ADCS_ADCS_FAULT_*):
 * sets self->safe_fault_active, steps the manager and runs the entry actions when the
 * mode changed.
 */
void adcs_mode_update(adcs_t *self, const adcs_stage_in_t *ci, uint16_t fault);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_MODE_MODE_ENTRY_H */
