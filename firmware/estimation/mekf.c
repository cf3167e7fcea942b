/*
 * MEKF life cycle: configuration, initialisation, covariance reset and the
 * divergence check. Equations are in mekf_propagate.c and the update files;
 * the design is in docs/estimator.md.
 */
#include "mekf.h"

#include <math.h>
#include <string.h>

#include "adcs/messages.h"
#include "adcs/status.h"
#include "../math/att_math.h"
#include "../math/constants.h"

/* BMX160 data sheet (BST-BMX160-DS000-11, rev. 1.2, 2019), gyroscope output
 * noise density 0.007 deg/s/sqrt(Hz) = 1.22e-4 rad/sqrt(s). The data sheet gives
 * no bias instability; 3e-6 rad/s^1.5 is an assumed MEMS-class rate random walk
 * (docs/estimator.md, "Tuning"). */

void mekf_config_default(mekf_config_t *cfg)
{
    cfg->gyro_arw_rad_sqrt_s = 0.007f * ADCS_RAD_PER_DEG;
    cfg->gyro_rrw_rad_s_sqrt_s = 3.0e-6f;
    cfg->p0_att_rad = 30.0f * ADCS_RAD_PER_DEG;
    cfg->p0_bias_rad_s = 0.5f * ADCS_RAD_PER_DEG;
    cfg->max_att_sigma_rad = 60.0f * ADCS_RAD_PER_DEG;
    cfg->max_bias_sigma_rad_s = 5.0f * ADCS_RAD_PER_DEG;
    cfg->max_bias_rad_s = 10.0f * ADCS_RAD_PER_DEG;
    /* chi-square, 2 dof, P = 0.9999: -2 ln(1e-4) = 18.42 */
    cfg->gate_chi2 = 18.42f;
    cfg->max_consecutive_gated = 50u;
    cfg->max_dt_s = 10.0f;
}

static int positive_finite(float x)
{
    return isfinite(x) && x > 0.0f;
}

static int config_ok(const mekf_config_t *c)
{
    return positive_finite(c->gyro_arw_rad_sqrt_s) && positive_finite(c->gyro_rrw_rad_s_sqrt_s) &&
           positive_finite(c->p0_att_rad) && positive_finite(c->p0_bias_rad_s) &&
           positive_finite(c->max_att_sigma_rad) && positive_finite(c->max_bias_sigma_rad_s) &&
           positive_finite(c->max_bias_rad_s) && positive_finite(c->gate_chi2) &&
           positive_finite(c->max_dt_s) && c->max_consecutive_gated > 0u &&
           c->p0_att_rad < c->max_att_sigma_rad && c->p0_bias_rad_s < c->max_bias_sigma_rad_s;
}

static void set_p0(mekf_t *f)
{
    int i;
    float a = f->cfg.p0_att_rad * f->cfg.p0_att_rad;
    float b = f->cfg.p0_bias_rad_s * f->cfg.p0_bias_rad_s;
    memset(f->P, 0, sizeof f->P);
    for (i = 0; i < 3; i++) {
        f->P[i][i] = a;
        f->P[i + 3][i + 3] = b;
    }
}

int mekf_init(mekf_t *f, const mekf_config_t *cfg)
{
    if (f == NULL || cfg == NULL) {
        return ADCS_ERR_ARG;
    }
    if (!config_ok(cfg)) {
        return ADCS_ERR_RANGE;
    }
    memset(f, 0, sizeof *f);
    f->cfg = *cfg;
    f->q_BN[0] = 1.0f;
    set_p0(f);
    return ADCS_OK;
}

/* 1 if the symmetric 3x3 m is positive definite (Cholesky succeeds). */
static int spd3(const float m[9])
{
    float l00, l10, l20, l11, l21, d;
    int i, j;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < i; j++) {
            float a = m[3 * i + j], b = m[3 * j + i];
            if (fabsf(a - b) > 1e-6f * (fabsf(a) + fabsf(b)) + 1e-30f) {
                return 0;
            }
        }
    }
    if (!(m[0] > 0.0f)) {
        return 0;
    }
    l00 = sqrtf(m[0]);
    l10 = m[3] / l00;
    l20 = m[6] / l00;
    d = m[4] - l10 * l10;
    if (!(d > 0.0f)) {
        return 0;
    }
    l11 = sqrtf(d);
    l21 = (m[7] - l20 * l10) / l11;
    d = m[8] - l20 * l20 - l21 * l21;
    return d > 0.0f;
}

int mekf_set_attitude(mekf_t *f, const float q_BN[4], const float P_att[9])
{
    float q[4];
    int i, j;
    if (f == NULL || q_BN == NULL || P_att == NULL) {
        return ADCS_ERR_ARG;
    }
    if (!att_all_finite(q_BN, 4) || !att_all_finite(P_att, 9)) {
        return ADCS_ERR_NONFINITE;
    }
    memcpy(q, q_BN, sizeof q);
    if (att_quat_normalize(q) != 0) {
        return ADCS_ERR_NONFINITE;
    }
    if (!spd3(P_att)) {
        return ADCS_ERR_RANGE;
    }
    memcpy(f->q_BN, q, sizeof q);
    memset(f->P, 0, sizeof f->P);
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            f->P[i][j] = 0.5f * (P_att[3 * i + j] + P_att[3 * j + i]);
        }
        f->P[i + 3][i + 3] = f->cfg.p0_bias_rad_s * f->cfg.p0_bias_rad_s;
    }
    f->initialised = 1u;
    f->reinit_request = 0u;
    f->consecutive_gated = 0u;
    return ADCS_OK;
}

void mekf_clear_step_flags(mekf_t *f)
{
    f->est_flags = 0u;
    f->fault_flags = 0u;
}

void mekf_reset_covariance(mekf_t *f)
{
    set_p0(f);
    if (!att_all_finite(f->q_BN, 4) || att_quat_normalize(f->q_BN) != 0) {
        f->q_BN[0] = 1.0f;
        f->q_BN[1] = 0.0f;
        f->q_BN[2] = 0.0f;
        f->q_BN[3] = 0.0f;
        f->reinit_request = 1u;
    }
    if (!att_all_finite(f->bias_B_rad_s, 3)) {
        f->bias_B_rad_s[0] = 0.0f;
        f->bias_B_rad_s[1] = 0.0f;
        f->bias_B_rad_s[2] = 0.0f;
        f->reinit_request = 1u;
    }
    f->consecutive_gated = 0u;
    f->n_resets++;
    f->est_flags |= (uint16_t)ADCS_EST_FLAGS_COV_RESET;
}

int mekf_check_health(mekf_t *f)
{
    const float amax = f->cfg.max_att_sigma_rad * f->cfg.max_att_sigma_rad;
    const float bmax = f->cfg.max_bias_sigma_rad_s * f->cfg.max_bias_sigma_rad_s;
    int bad = 0, persistent = 0, i;
    if (!att_all_finite(&f->P[0][0], MEKF_N * MEKF_N) || !att_all_finite(f->q_BN, 4) ||
        !att_all_finite(f->bias_B_rad_s, 3)) {
        bad = 1;
    }
    for (i = 0; i < 3 && !bad; i++) {
        if (!(f->P[i][i] > 0.0f) || f->P[i][i] > amax || !(f->P[i + 3][i + 3] > 0.0f) ||
            f->P[i + 3][i + 3] > bmax) {
            bad = 1;
        }
    }
    if (!bad && att_norm3(f->bias_B_rad_s) > f->cfg.max_bias_rad_s) {
        /* An impossible bias means the state has run away, not just P. */
        bad = 1;
        persistent = 1;
        f->bias_B_rad_s[0] = 0.0f;
        f->bias_B_rad_s[1] = 0.0f;
        f->bias_B_rad_s[2] = 0.0f;
    }
    if (f->consecutive_gated >= f->cfg.max_consecutive_gated) {
        bad = 1;
        persistent = 1;
    }
    if (!bad) {
        return 0;
    }
    mekf_reset_covariance(f);
    if (persistent) {
        f->reinit_request = 1u;
    }
    f->fault_flags |= (uint16_t)ADCS_ADCS_FAULT_DIVERGED;
    return 1;
}
