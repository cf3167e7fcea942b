/* Mission mode manager; contract and transition list in mode_manager.h and docs/control.md. */
#include "mode_manager.h"

#include <math.h>
#include <string.h>

#include "adcs/status.h"
#include "../math/constants.h"

void mode_config_default(mode_config_t *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->detumble_enter_rad_s = 3.0f * ADCS_RAD_PER_DEG;
    cfg->detumble_exit_rad_s = 0.5f * ADCS_RAD_PER_DEG;
    cfg->detumble_dwell_s = 60.0f;
    cfg->retumble_dwell_s = 30.0f;
    cfg->point_enter_sigma_rad = 3.0f * ADCS_RAD_PER_DEG;
    cfg->point_exit_sigma_rad = 10.0f * ADCS_RAD_PER_DEG;
    cfg->point_dwell_s = 60.0f;
    cfg->safe_exit_dwell_s = 60.0f;
    cfg->point_mode = (uint8_t)ADCS_ADCS_MODE_SUN_POINT;
    cfg->autonomous = 1u;
    cfg->mag_cal_enabled = 1u;
    cfg->diode_cal_enabled = 1u;
}

static int pos_finite(float x)
{
    return isfinite(x) && x > 0.0f;
}

static int nonneg_finite(float x)
{
    return isfinite(x) && x >= 0.0f;
}

int mode_config_check(const mode_config_t *c)
{
    if (c == NULL) {
        return ADCS_ERR_ARG;
    }
    if (!pos_finite(c->detumble_enter_rad_s) || !pos_finite(c->detumble_exit_rad_s) ||
        !(c->detumble_exit_rad_s < c->detumble_enter_rad_s) ||
        !pos_finite(c->point_enter_sigma_rad) || !pos_finite(c->point_exit_sigma_rad) ||
        !(c->point_enter_sigma_rad < c->point_exit_sigma_rad) ||
        !nonneg_finite(c->detumble_dwell_s) || !nonneg_finite(c->retumble_dwell_s) ||
        !nonneg_finite(c->point_dwell_s) || !nonneg_finite(c->safe_exit_dwell_s) ||
        (c->point_mode != (uint8_t)ADCS_ADCS_MODE_SUN_POINT &&
         c->point_mode != (uint8_t)ADCS_ADCS_MODE_NADIR_POINT &&
         c->point_mode != (uint8_t)ADCS_ADCS_MODE_ESTIMATE) ||
        c->autonomous > 1u || c->mag_cal_enabled > 1u || c->diode_cal_enabled > 1u) {
        return ADCS_ERR_RANGE;
    }
    return ADCS_OK;
}

int mode_init(mode_manager_t *self, const mode_config_t *cfg)
{
    int rc;
    if (self == NULL || cfg == NULL) {
        return ADCS_ERR_ARG;
    }
    rc = mode_config_check(cfg);
    if (rc != ADCS_OK) {
        return rc;
    }
    memset(self, 0, sizeof *self);
    self->cfg = *cfg;
    self->mode = (uint8_t)ADCS_ADCS_MODE_BOOT;
    self->prev_mode = (uint8_t)ADCS_ADCS_MODE_BOOT;
    return ADCS_OK;
}

void mode_enter(mode_manager_t *self, uint8_t mode)
{
    if (mode == self->mode) {
        return;
    }
    self->prev_mode = self->mode;
    self->mode = mode;
    self->entered = 1u;
    self->time_in_mode_s = 0.0f;
    self->below_s = 0.0f;
    self->above_s = 0.0f;
    self->sigma_ok_s = 0.0f;
    if (mode != (uint8_t)ADCS_ADCS_MODE_SAFE) {
        self->safe_latched = 0u;
    }
    self->transitions++;
}

static int cal_needed(uint8_t enabled, uint8_t state)
{
    return enabled != 0u && state != (uint8_t)ADCS_CAL_STATE_CONVERGED;
}

static int cal_finished(uint8_t state)
{
    return state == (uint8_t)ADCS_CAL_STATE_CONVERGED || state == (uint8_t)ADCS_CAL_STATE_FAILED ||
           state == (uint8_t)ADCS_CAL_STATE_ABORTED;
}

uint8_t mode_next_stage(const mode_manager_t *self, uint8_t from_mode, uint8_t mag_cal_state,
                        uint8_t diode_cal_state)
{
    if (from_mode == (uint8_t)ADCS_ADCS_MODE_DETUMBLE &&
        cal_needed(self->cfg.mag_cal_enabled, mag_cal_state)) {
        return (uint8_t)ADCS_ADCS_MODE_MAG_CAL;
    }
    if ((from_mode == (uint8_t)ADCS_ADCS_MODE_DETUMBLE ||
         from_mode == (uint8_t)ADCS_ADCS_MODE_MAG_CAL) &&
        cal_needed(self->cfg.diode_cal_enabled, diode_cal_state)) {
        return (uint8_t)ADCS_ADCS_MODE_DIODE_CAL;
    }
    return (uint8_t)ADCS_ADCS_MODE_ESTIMATE;
}

static float add_if(float acc, int cond, float dt)
{
    return cond ? acc + dt : 0.0f;
}

/* Dwell timers: reset whenever their condition breaks (an unknown rate breaks both). */
static void mode_update_timers(mode_manager_t *self, const mode_input_t *in, float dt)
{
    const mode_config_t *c = &self->cfg;
    const int rate_known = in->rate_valid != 0u && isfinite(in->rate_rad_s);
    const int sigma_ok = in->est_initialised != 0u && isfinite(in->att_sigma_rad) &&
                         in->att_sigma_rad < c->point_enter_sigma_rad;
    self->below_s =
        add_if(self->below_s, rate_known && in->rate_rad_s < c->detumble_exit_rad_s, dt);
    self->above_s =
        add_if(self->above_s, rate_known && in->rate_rad_s > c->detumble_enter_rad_s, dt);
    self->sigma_ok_s = add_if(self->sigma_ok_s, sigma_ok, dt);
    self->fault_free_s = add_if(self->fault_free_s, in->fault == 0u, dt);
}

/* Transitions of the modes after detumbling (calibrations, estimation, pointing). */
static void mode_step_later(mode_manager_t *self, const mode_input_t *in, uint8_t m)
{
    const mode_config_t *c = &self->cfg;
    switch (m) {
    case ADCS_ADCS_MODE_MAG_CAL:
        if (cal_finished(in->mag_cal_state)) {
            mode_enter(self, mode_next_stage(self, m, in->mag_cal_state, in->diode_cal_state));
        }
        break;
    case ADCS_ADCS_MODE_DIODE_CAL:
        if (cal_finished(in->diode_cal_state)) {
            mode_enter(self, (uint8_t)ADCS_ADCS_MODE_ESTIMATE);
        }
        break;
    case ADCS_ADCS_MODE_ESTIMATE:
        if (c->point_mode != (uint8_t)ADCS_ADCS_MODE_ESTIMATE &&
            self->sigma_ok_s >= c->point_dwell_s && self->sigma_ok_s > 0.0f) {
            mode_enter(self, c->point_mode);
        }
        break;
    case ADCS_ADCS_MODE_SUN_POINT:
    case ADCS_ADCS_MODE_NADIR_POINT:
        if (in->est_initialised == 0u || !isfinite(in->att_sigma_rad) ||
            in->att_sigma_rad > c->point_exit_sigma_rad) {
            mode_enter(self, (uint8_t)ADCS_ADCS_MODE_ESTIMATE);
        }
        break;
    default:
        break;
    }
}

/* The autonomous sequence: detumbling, the way back to it, then the later modes. */
static void mode_step_autonomous(mode_manager_t *self, const mode_input_t *in, uint8_t m)
{
    const mode_config_t *c = &self->cfg;
    if (m == (uint8_t)ADCS_ADCS_MODE_DETUMBLE) {
        if (self->below_s >= c->detumble_dwell_s) {
            mode_enter(self, mode_next_stage(self, m, in->mag_cal_state, in->diode_cal_state));
        }
        return;
    }
    /* Every later mode goes back to detumbling when the rate climbs. */
    if (self->above_s >= c->retumble_dwell_s && self->above_s > 0.0f) {
        mode_enter(self, (uint8_t)ADCS_ADCS_MODE_DETUMBLE);
        return;
    }
    mode_step_later(self, in, m);
}

uint8_t mode_step(mode_manager_t *self, const mode_input_t *in)
{
    const mode_config_t *c = &self->cfg;
    const float dt = (isfinite(in->dt_s) && in->dt_s > 0.0f) ? in->dt_s : 0.0f;
    const uint8_t m = self->mode;

    self->entered = 0u;
    self->time_in_mode_s += dt;
    mode_update_timers(self, in, dt);

    /* Faults first, from every mode. */
    if (in->fault != 0u) {
        if (m != (uint8_t)ADCS_ADCS_MODE_SAFE) {
            mode_enter(self, (uint8_t)ADCS_ADCS_MODE_SAFE);
        }
        return self->mode;
    }
    if (m == (uint8_t)ADCS_ADCS_MODE_BOOT) {
        if (in->sensors_ok != 0u) {
            mode_enter(self, (uint8_t)ADCS_ADCS_MODE_DETUMBLE);
        }
        return self->mode;
    }
    if (m == (uint8_t)ADCS_ADCS_MODE_SAFE) {
        if (self->safe_latched == 0u && self->fault_free_s >= c->safe_exit_dwell_s) {
            mode_enter(self, (uint8_t)ADCS_ADCS_MODE_DETUMBLE);
        }
        return self->mode;
    }
    if (c->autonomous != 0u) {
        mode_step_autonomous(self, in, m);
    }
    return self->mode;
}

uint8_t mode_command(mode_manager_t *self, uint8_t target, uint8_t fault_active,
                     uint8_t est_initialised)
{
    if (target == (uint8_t)ADCS_ADCS_MODE_BOOT || target > (uint8_t)ADCS_ADCS_MODE_NADIR_POINT) {
        return (uint8_t)ADCS_CMD_RESULT_BAD_ARGUMENT;
    }
    if (target != (uint8_t)ADCS_ADCS_MODE_SAFE && fault_active != 0u) {
        return (uint8_t)ADCS_CMD_RESULT_BAD_STATE;
    }
    if ((target == (uint8_t)ADCS_ADCS_MODE_SUN_POINT ||
         target == (uint8_t)ADCS_ADCS_MODE_NADIR_POINT ||
         target == (uint8_t)ADCS_ADCS_MODE_DIODE_CAL) &&
        est_initialised == 0u) {
        return (uint8_t)ADCS_CMD_RESULT_BAD_STATE;
    }
    mode_enter(self, target);
    self->entered = 1u; /* also when re-entering the same mode: restarts its actions */
    self->time_in_mode_s = 0.0f;
    if (target == (uint8_t)ADCS_ADCS_MODE_SAFE) {
        self->safe_latched = 1u;
    }
    return (uint8_t)ADCS_CMD_RESULT_OK;
}
