/*
 * The mission mode manager: which mode the ADCS is in, from the rates, the
 * estimator's health, the calibrations' states, the faults and the ground's
 * commands. Pure logic over a small state (no sensors, no models): adcs.c
 * feeds it one mode_input_t per step and acts on the mode it returns
 * (which controller runs, which calibration collects).
 *
 * Automatic sequence (docs/control.md, "Mode manager", lists every
 * transition with its guard):
 *
 *   BOOT --valid sensors--> DETUMBLE --|w| < exit for dwell--> MAG_CAL
 *     --mag cal CONVERGED/FAILED/ABORTED--> DIODE_CAL --diode cal done--> ESTIMATE
 *     --estimator initialised, attitude sigma < enter for dwell--> SUN_POINT or NADIR_POINT
 *   SUN/NADIR_POINT --sigma > exit (or estimator lost)--> ESTIMATE
 *   MAG_CAL, DIODE_CAL, ESTIMATE, *_POINT --|w| > enter for retumble dwell--> DETUMBLE
 *   any --fault--> SAFE --no fault for safe dwell--> DETUMBLE (not when SAFE was commanded)
 *
 * A calibration already CONVERGED (or disabled) is skipped. The two rate
 * thresholds and the two sigma thresholds form hysteresis bands; the dwell
 * times filter noise. With `autonomous` = 0 only faults and commands change
 * the mode.
 */
#ifndef ADCS_MODE_MODE_MANAGER_H
#define ADCS_MODE_MODE_MANAGER_H

#include "../adcs_check.h"
#include <stdint.h>

#include "adcs/messages.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Thresholds; mode_config_default() fills every field (values in docs/control.md). */
typedef struct {
    float detumble_enter_rad_s;  /* [rad/s] |w| above which detumbling (re)starts */
    float detumble_exit_rad_s;   /* [rad/s] |w| below which detumbling is done; < enter */
    float detumble_dwell_s;      /* [s] time |w| must stay below exit */
    float retumble_dwell_s;      /* [s] time |w| must stay above enter to go back */
    float point_enter_sigma_rad; /* [rad] attitude 1-sigma below which pointing may start */
    float point_exit_sigma_rad;  /* [rad] attitude 1-sigma above which pointing stops; > enter */
    float point_dwell_s;         /* [s] time sigma must stay below enter */
    float safe_exit_dwell_s;     /* [s] fault-free time before leaving an automatic SAFE */
    uint8_t point_mode;          /* ADCS_ADCS_MODE_SUN_POINT, _NADIR_POINT or _ESTIMATE (none) */
    uint8_t autonomous;          /* 1: automatic transitions; 0: faults and commands only */
    uint8_t mag_cal_enabled;     /* 1: run MAG_CAL after detumbling */
    uint8_t diode_cal_enabled;   /* 1: run DIODE_CAL after MAG_CAL */
} mode_config_t;

/* What the manager sees each step. */
typedef struct {
    float dt_s;              /* [s] time since the previous step */
    float rate_rad_s;        /* [rad/s] |w| estimate (valid when rate_valid) */
    uint8_t rate_valid;      /* 1 when rate_rad_s is a measurement this step */
    uint8_t sensors_ok;      /* 1 when this step had a usable gyro or magnetometer reading */
    uint8_t fault;           /* 1 when a fault that demands SAFE is raised this step */
    uint8_t est_initialised; /* 1 when the estimator holds an attitude */
    float att_sigma_rad;     /* [rad] largest attitude 1-sigma of the estimator */
    uint8_t mag_cal_state;   /* ADCS_CAL_STATE_* of the magnetometer calibration */
    uint8_t diode_cal_state; /* ADCS_CAL_STATE_* of the photodiode calibration */
} mode_input_t;

typedef struct {
    mode_config_t cfg;
    uint8_t mode;         /* ADCS_ADCS_MODE_* now */
    uint8_t prev_mode;    /* mode before the last transition */
    uint8_t entered;      /* 1 on the step (or command) that entered `mode` */
    uint8_t safe_latched; /* 1 when SAFE was commanded: no automatic exit */
    float time_in_mode_s; /* [s] since the mode was entered */
    float below_s;        /* [s] |w| continuously below detumble_exit */
    float above_s;        /* [s] |w| continuously above detumble_enter */
    float sigma_ok_s;     /* [s] sigma continuously below point_enter */
    float fault_free_s;   /* [s] without a fault */
    uint32_t transitions; /* [-] mode changes since init */
} mode_manager_t;

void mode_config_default(mode_config_t *cfg);

/* Check cfg: thresholds finite and > 0, exit < enter for rates, enter < exit for sigmas,
 * dwell times >= 0, point_mode one of SUN_POINT, NADIR_POINT, ESTIMATE, flags 0/1.
 * Returns ADCS_OK or ADCS_ERR_RANGE (ADCS_ERR_ARG for NULL). */
ADCS_NODISCARD int mode_config_check(const mode_config_t *cfg);

/* Start in BOOT with cfg (checked). Returns as mode_config_check(). */
ADCS_NODISCARD int mode_init(mode_manager_t *self, const mode_config_t *cfg);

/*
 * One step: update the dwell timers from *in and apply the first transition
 * whose guard holds (docs/control.md). Returns the mode after the step;
 * self->entered tells whether it changed.
 */
uint8_t mode_step(mode_manager_t *self, const mode_input_t *in);

/*
 * The mode that follows the end of detumbling or of a calibration, skipping
 * calibrations that are disabled or already CONVERGED: from DETUMBLE the
 * first of MAG_CAL, DIODE_CAL, ESTIMATE; from MAG_CAL the first of
 * DIODE_CAL, ESTIMATE; from anything else ESTIMATE.
 */
uint8_t mode_next_stage(const mode_manager_t *self, uint8_t from_mode, uint8_t mag_cal_state,
                        uint8_t diode_cal_state);

/*
 * A commanded mode change (SET_MODE, CAL_START). Returns an ADCS_CMD_RESULT_*:
 * BAD_ARGUMENT for BOOT or a value outside adcs_mode; BAD_STATE to leave SAFE
 * while `fault_active`, or for a pointing mode without an initialised
 * estimator (est_initialised = 0), or DIODE_CAL without one; else OK and the
 * mode is entered (SAFE by command is latched).
 */
uint8_t mode_command(mode_manager_t *self, uint8_t target, uint8_t fault_active,
                     uint8_t est_initialised);

/* Enter `mode` now (used by the transitions and by calibration aborts). */
void mode_enter(mode_manager_t *self, uint8_t mode);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_MODE_MODE_MANAGER_H */
