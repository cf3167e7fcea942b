/*
 * Ground commands and the parameter table; contract in adcs.h
 * (adcs_command), table with units, ranges and defaults in docs/control.md.
 */
#include <math.h>
#include <string.h>

#include "adcs.h"
#include "adcs/status.h"
#include "adcs_internal.h"

#define CMD_DEG 0.01745329252f

typedef struct {
    uint16_t id;    /* ADCS_PARAM_* (its storage type: param_ref()) */
    float scale;    /* stored = value * scale (deg -> rad), 1 otherwise */
    float min, max; /* [value unit] inclusive range of the value on the wire */
} param_desc_t;

static const param_desc_t PARAMS[] = {
    {ADCS_PARAM_POINT_MODE, 1.0f, 5.0f, 7.0f},
    {ADCS_PARAM_AUTONOMOUS, 1.0f, 0.0f, 1.0f},
    {ADCS_PARAM_MAG_CAL_ENABLED, 1.0f, 0.0f, 1.0f},
    {ADCS_PARAM_DIODE_CAL_ENABLED, 1.0f, 0.0f, 1.0f},
    {ADCS_PARAM_DETUMBLE_LAW, 1.0f, 0.0f, 1.0f},
    {ADCS_PARAM_DETUMBLE_GAIN, 1.0f, 0.0f, 1.0e-2f},
    {ADCS_PARAM_DETUMBLE_ENTER, CMD_DEG, 0.01f, 100.0f},
    {ADCS_PARAM_DETUMBLE_EXIT, CMD_DEG, 0.01f, 100.0f},
    {ADCS_PARAM_DETUMBLE_DWELL, 1.0f, 0.0f, 86400.0f},
    {ADCS_PARAM_RETUMBLE_DWELL, 1.0f, 0.0f, 86400.0f},
    {ADCS_PARAM_BDOT_TAU, 1.0f, 0.0f, 600.0f},
    {ADCS_PARAM_XI_M, CMD_DEG, 0.0f, 90.0f},
    {ADCS_PARAM_M_MAX, 1.0f, 1.0e-4f, 10.0f},
    {ADCS_PARAM_CONTROL_PERIOD, 1.0f, 0.01f, 10.0f},
    {ADCS_PARAM_MAG_SETTLE, 1.0f, 0.0f, 10.0f},
    {ADCS_PARAM_KP, 1.0f, 0.0f, 1.0e-2f},
    {ADCS_PARAM_KD, 1.0f, 0.0f, 1.0f},
    {ADCS_PARAM_KI, 1.0f, 0.0f, 1.0e-3f},
    {ADCS_PARAM_POINT_ENTER_SIGMA, CMD_DEG, 0.01f, 90.0f},
    {ADCS_PARAM_POINT_EXIT_SIGMA, CMD_DEG, 0.01f, 180.0f},
    {ADCS_PARAM_POINT_DWELL, 1.0f, 0.0f, 86400.0f},
    {ADCS_PARAM_INTEG_ZONE, CMD_DEG, 0.0f, 180.0f},
    {ADCS_PARAM_INTEG_MAX, 1.0f, 0.0f, 1.0e4f},
    {ADCS_PARAM_NADIR_KP, 1.0f, 0.0f, 1.0e-2f},
    {ADCS_PARAM_NADIR_KD, 1.0f, 0.0f, 1.0f},
    {ADCS_PARAM_NADIR_KI, 1.0f, 0.0f, 1.0e-3f},
    {ADCS_PARAM_SUN_FACE_X, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_SUN_FACE_X + 1u, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_SUN_FACE_X + 2u, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_NADIR_FACE_X, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_NADIR_FACE_X + 1u, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_NADIR_FACE_X + 2u, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_NORMAL_FACE_X, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_NORMAL_FACE_X + 1u, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_NORMAL_FACE_X + 2u, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_SAFE_EXIT_DWELL, 1.0f, 0.0f, 86400.0f},
    {ADCS_PARAM_MAG_CAL_SAMPLES, 1.0f, 16.0f, (float)MAG_CAL_MAX_SAMPLES},
    {ADCS_PARAM_MAG_CAL_DECIMATION, 1.0f, 1.0f, 3600.0f},
    {ADCS_PARAM_MAG_CAL_TIMEOUT, 1.0f, 1.0f, 864000.0f},
    {ADCS_PARAM_DIODE_CAL_TIMEOUT, 1.0f, 1.0f, 864000.0f},
    {ADCS_PARAM_INERTIA_X, 1.0f, 1.0e-5f, 10.0f},
    {ADCS_PARAM_INERTIA_X + 1u, 1.0f, 1.0e-5f, 10.0f},
    {ADCS_PARAM_INERTIA_X + 2u, 1.0f, 1.0e-5f, 10.0f},
    {ADCS_PARAM_RESIDUAL_DIPOLE_X, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_RESIDUAL_DIPOLE_X + 1u, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_RESIDUAL_DIPOLE_X + 2u, 1.0f, -1.0f, 1.0f},
    {ADCS_PARAM_GG_FEEDFORWARD, 1.0f, 0.0f, 1.0f},
    {ADCS_PARAM_RESIDUAL_DIPOLE_EST, 1.0f, 0.0f, 1.0f},
    {ADCS_PARAM_POINT_DAMP_EXIT, CMD_DEG, 0.001f, 10.0f},
    {ADCS_PARAM_POINT_DAMP_ENTER, CMD_DEG, 0.001f, 10.0f},
    {ADCS_PARAM_ALBEDO_MODEL, 1.0f, 0.0f, 1.0f},
    {ADCS_PARAM_ALBEDO_RHO, 1.0f, 0.0f, ADCS_ALBEDO_RHO_MAX},
    {ADCS_PARAM_ALBEDO_ERR, 1.0f, 0.0f, 10.0f},
};

#define N_PARAMS (sizeof PARAMS / sizeof PARAMS[0])

static const param_desc_t *param_find(uint16_t id)
{
    size_t k;
    for (k = 0; k < N_PARAMS; k++) {
        if (PARAMS[k].id == id) {
            return &PARAMS[k];
        }
    }
    return NULL;
}

/* The storage of parameter id in cfg: a float (*f), a uint8_t (*u) or a uint16_t (*w);
 * all NULL if unknown. ADCS_PARAM_M_MAX maps to axis 0; the setter copies it to all axes. */
static void param_ref(adcs_config_t *c, uint16_t id, float **f, uint8_t **u, uint16_t **w)
{
    *f = NULL;
    *u = NULL;
    *w = NULL;
    if (id >= ADCS_PARAM_SUN_FACE_X && id < ADCS_PARAM_SUN_FACE_X + 3u) {
        *f = &c->ctrl.sun_face_B[id - ADCS_PARAM_SUN_FACE_X];
        return;
    }
    if (id >= ADCS_PARAM_NADIR_FACE_X && id < ADCS_PARAM_NADIR_FACE_X + 3u) {
        *f = &c->ctrl.nadir_face_B[id - ADCS_PARAM_NADIR_FACE_X];
        return;
    }
    if (id >= ADCS_PARAM_NORMAL_FACE_X && id < ADCS_PARAM_NORMAL_FACE_X + 3u) {
        *f = &c->ctrl.normal_face_B[id - ADCS_PARAM_NORMAL_FACE_X];
        return;
    }
    if (id >= ADCS_PARAM_RESIDUAL_DIPOLE_X && id < ADCS_PARAM_RESIDUAL_DIPOLE_X + 3u) {
        *f = &c->ctrl.residual_dipole_B_Am2[id - ADCS_PARAM_RESIDUAL_DIPOLE_X];
        return;
    }
    if (id >= ADCS_PARAM_INERTIA_X && id < ADCS_PARAM_INERTIA_X + 3u) {
        *f = &c->ctrl.inertia_B_kg_m2[id - ADCS_PARAM_INERTIA_X];
        return;
    }
    switch (id) {
    case ADCS_PARAM_POINT_MODE:
        *u = &c->mode.point_mode;
        break;
    case ADCS_PARAM_AUTONOMOUS:
        *u = &c->mode.autonomous;
        break;
    case ADCS_PARAM_MAG_CAL_ENABLED:
        *u = &c->mode.mag_cal_enabled;
        break;
    case ADCS_PARAM_DIODE_CAL_ENABLED:
        *u = &c->mode.diode_cal_enabled;
        break;
    case ADCS_PARAM_DETUMBLE_LAW:
        *u = &c->ctrl.detumble_law;
        break;
    case ADCS_PARAM_GG_FEEDFORWARD:
        *u = &c->ctrl.gg_feedforward;
        break;
    case ADCS_PARAM_RESIDUAL_DIPOLE_EST:
        *u = &c->ctrl.residual_dipole_estimate;
        break;
    case ADCS_PARAM_ALBEDO_MODEL:
        *u = &c->albedo_model;
        break;
    case ADCS_PARAM_ALBEDO_RHO:
        *f = &c->albedo.rho;
        break;
    case ADCS_PARAM_ALBEDO_ERR:
        *f = &c->albedo_err_rel;
        break;
    case ADCS_PARAM_POINT_DAMP_EXIT:
        *f = &c->ctrl.point_damp_exit_rad_s;
        break;
    case ADCS_PARAM_POINT_DAMP_ENTER:
        *f = &c->ctrl.point_damp_enter_rad_s;
        break;
    case ADCS_PARAM_DETUMBLE_GAIN:
        *f = &c->ctrl.detumble_gain_Nms;
        break;
    case ADCS_PARAM_DETUMBLE_ENTER:
        *f = &c->mode.detumble_enter_rad_s;
        break;
    case ADCS_PARAM_DETUMBLE_EXIT:
        *f = &c->mode.detumble_exit_rad_s;
        break;
    case ADCS_PARAM_DETUMBLE_DWELL:
        *f = &c->mode.detumble_dwell_s;
        break;
    case ADCS_PARAM_RETUMBLE_DWELL:
        *f = &c->mode.retumble_dwell_s;
        break;
    case ADCS_PARAM_BDOT_TAU:
        *f = &c->ctrl.bdot_tau_s;
        break;
    case ADCS_PARAM_XI_M:
        *f = &c->ctrl.xi_m_rad;
        break;
    case ADCS_PARAM_M_MAX:
        *f = &c->ctrl.m_max_Am2[0];
        break;
    case ADCS_PARAM_CONTROL_PERIOD:
        *f = &c->ctrl.control_period_s;
        break;
    case ADCS_PARAM_MAG_SETTLE:
        *f = &c->ctrl.mag_settle_s;
        break;
    case ADCS_PARAM_KP:
        *f = &c->ctrl.pd.kp_Nm_rad;
        break;
    case ADCS_PARAM_KD:
        *f = &c->ctrl.pd.kd_Nms_rad;
        break;
    case ADCS_PARAM_KI:
        *f = &c->ctrl.pd.ki_Nm_rad_s;
        break;
    case ADCS_PARAM_POINT_ENTER_SIGMA:
        *f = &c->mode.point_enter_sigma_rad;
        break;
    case ADCS_PARAM_POINT_EXIT_SIGMA:
        *f = &c->mode.point_exit_sigma_rad;
        break;
    case ADCS_PARAM_POINT_DWELL:
        *f = &c->mode.point_dwell_s;
        break;
    case ADCS_PARAM_INTEG_ZONE:
        *f = &c->ctrl.pd.integ_zone_rad;
        break;
    case ADCS_PARAM_NADIR_KP:
        *f = &c->ctrl.nadir_kp_Nm_rad;
        break;
    case ADCS_PARAM_NADIR_KD:
        *f = &c->ctrl.nadir_kd_Nms_rad;
        break;
    case ADCS_PARAM_NADIR_KI:
        *f = &c->ctrl.nadir_ki_Nm_rad_s;
        break;
    case ADCS_PARAM_INTEG_MAX:
        *f = &c->ctrl.pd.integ_max_rad_s;
        break;
    case ADCS_PARAM_SAFE_EXIT_DWELL:
        *f = &c->mode.safe_exit_dwell_s;
        break;
    case ADCS_PARAM_MAG_CAL_SAMPLES:
        *w = &c->cal.mag_samples;
        break;
    case ADCS_PARAM_MAG_CAL_DECIMATION:
        *w = &c->cal.mag_decimation;
        break;
    case ADCS_PARAM_MAG_CAL_TIMEOUT:
        *f = &c->cal.mag_timeout_s;
        break;
    case ADCS_PARAM_DIODE_CAL_TIMEOUT:
        *f = &c->cal.diode_timeout_s;
        break;
    default:
        break;
    }
}

static float param_value(const param_desc_t *d, adcs_config_t *c)
{
    float *f;
    uint8_t *u;
    uint16_t *w;
    param_ref(c, d->id, &f, &u, &w);
    if (f != NULL) {
        return *f / d->scale;
    }
    if (w != NULL) {
        return (float)*w;
    }
    return (u != NULL) ? (float)*u : 0.0f;
}

/* Set one parameter on a copy of the configuration, check the whole, then adopt it. */
static uint8_t param_set(adcs_t *self, const param_desc_t *d, float v)
{
    adcs_config_t c = self->cfg;
    float *f;
    uint8_t *u;
    uint16_t *w;
    if (!isfinite(v) || v < d->min || v > d->max) {
        return (uint8_t)ADCS_CMD_RESULT_BAD_ARGUMENT;
    }
    param_ref(&c, d->id, &f, &u, &w);
    if ((u != NULL || w != NULL) && v != floorf(v)) {
        return (uint8_t)ADCS_CMD_RESULT_BAD_ARGUMENT;
    }
    if (u != NULL) {
        *u = (uint8_t)v;
    } else if (w != NULL) {
        *w = (uint16_t)v;
    } else if (f != NULL) {
        *f = v * d->scale;
        if (d->id == ADCS_PARAM_M_MAX) {
            c.ctrl.m_max_Am2[1] = c.ctrl.m_max_Am2[2] = c.ctrl.m_max_Am2[0];
        }
    }
    if (adcs_config_check(&c) != ADCS_OK) {
        return (uint8_t)ADCS_CMD_RESULT_BAD_ARGUMENT; /* e.g. exit above enter, a zero face */
    }
    self->cfg = c;
    adcs_apply_control_config(self);
    return (uint8_t)ADCS_CMD_RESULT_OK;
}

static uint8_t set_mode(adcs_t *self, uint8_t target)
{
    const uint8_t r =
        mode_command(&self->mm, target, self->health.safe_fault_active, self->mekf.initialised);
    if (r == (uint8_t)ADCS_CMD_RESULT_OK) {
        adcs_mode_entry(self);
    }
    return r;
}

int adcs_command(adcs_t *self, const adcs_command_t *cmd, adcs_command_ack_t *ack)
{
    uint8_t r = (uint8_t)ADCS_CMD_RESULT_OK;
    float value = 0.0f;
    if (self == NULL || cmd == NULL || ack == NULL) {
        return ADCS_ERR_ARG;
    }
    switch (cmd->opcode) {
    case ADCS_CMD_OPCODE_SET_MODE:
        r = set_mode(self, (uint8_t)cmd->mode);
        break;
    case ADCS_CMD_OPCODE_CAL_START:
        r = adcs_cal_command(self, (uint8_t)cmd->cal_target, 1);
        break;
    case ADCS_CMD_OPCODE_CAL_ABORT:
        r = adcs_cal_command(self, (uint8_t)cmd->cal_target, 0);
        break;
    case ADCS_CMD_OPCODE_PARAM_SET:
    case ADCS_CMD_OPCODE_PARAM_GET: {
        const param_desc_t *d = param_find(cmd->param_id);
        if (cmd->param_id >= ADCS_PARAM_RESIDUAL_DIPOLE_EST_X &&
            cmd->param_id < ADCS_PARAM_RESIDUAL_DIPOLE_EST_X + 3u) {
            /* read-only: the on-board residual-dipole estimate (0 until valid) */
            r = (cmd->opcode == ADCS_CMD_OPCODE_PARAM_SET) ? (uint8_t)ADCS_CMD_RESULT_BAD_ARGUMENT
                                                           : (uint8_t)ADCS_CMD_RESULT_OK;
            value = self->m_res_est_Am2[cmd->param_id - ADCS_PARAM_RESIDUAL_DIPOLE_EST_X];
            break;
        }
        if (d == NULL) {
            r = (uint8_t)ADCS_CMD_RESULT_UNKNOWN_PARAM;
            break;
        }
        if (cmd->opcode == ADCS_CMD_OPCODE_PARAM_SET) {
            r = param_set(self, d, cmd->param_value);
        }
        value = param_value(d, &self->cfg);
        break;
    }
    default:
        r = (uint8_t)ADCS_CMD_RESULT_BAD_OPCODE;
        break;
    }
    if (r != (uint8_t)ADCS_CMD_RESULT_OK && self->cmd_rejected < UINT32_MAX) {
        self->cmd_rejected++;
    }
    memset(ack, 0, sizeof *ack);
    ack->cmd_seq = cmd->cmd_seq;
    ack->opcode = cmd->opcode;
    ack->result = (adcs_cmd_result_t)r;
    ack->mode = (adcs_adcs_mode_t)self->mm.mode;
    ack->value = value;
    return ADCS_OK;
}
