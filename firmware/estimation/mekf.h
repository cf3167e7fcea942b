/*
 * Multiplicative extended Kalman filter (MEKF) for attitude and gyro bias.
 *
 * State: the attitude q_BN (unit quaternion, Hamilton, scalar first, takes
 * vectors from N = GCRF into B) and the gyro bias beta_B [rad/s], with the
 * gyro model w_meas = w_BN_B + beta + eta_v, d(beta)/dt = eta_u
 * (Lefferts, Markley & Shuster 1982; Markley & Crassidis 2014,
 * sec. 6.2). The filter carries the 6-element error state
 * x = [dtheta (3), dbeta (3)] with covariance P, where dtheta is the
 * rotation of the true body axes relative to the estimated ones:
 * q_BN = dq(dtheta) (x) q_BN_est (att_err_quat(), att_math.h), so that
 * R(q_BN) = (I - [dtheta x]) R(q_BN_est) to first order, exactly the
 * attitude-error convention of Markley & Crassidis (2014, ch. 6). After
 * each measurement update the error is folded into q and beta and reset to
 * zero (the "reset" of Markley & Crassidis 2014, sec. 6.2).
 *
 * Files: mekf.c (init, reset, health), mekf_propagate.c (gyro propagation),
 * mekf_mag_update.c and mekf_sun_update.c (one measurement model each),
 * triad.c (initial attitude). The filter never reads models or sensors: the
 * caller passes measured and reference vectors, so calibration and control
 * code can drive it directly.
 *
 * Flags use the telemetry bit sets of common/include/adcs/messages.h
 * (ADCS_EST_FLAGS_* and ADCS_ADCS_FAULT_*).
 */
#ifndef ADCS_ESTIMATION_MEKF_H
#define ADCS_ESTIMATION_MEKF_H

#include "../adcs_check.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MEKF_N 6 /* error-state dimension: dtheta (3), dbeta (3) */

/* Tuning and limits. mekf_config_default() fills every field. */
typedef struct {
    float gyro_arw_rad_sqrt_s;      /* [rad/sqrt(s)] gyro angle random walk sigma_v */
    float gyro_rrw_rad_s_sqrt_s;    /* [rad/s^1.5] gyro bias random walk sigma_u */
    float p0_att_rad;               /* [rad] 1-sigma attitude after a covariance reset */
    float p0_bias_rad_s;            /* [rad/s] 1-sigma gyro bias at init and after a reset */
    float max_att_sigma_rad;        /* [rad] attitude 1-sigma beyond which P counts as diverged */
    float max_bias_sigma_rad_s;     /* [rad/s] bias 1-sigma beyond which P counts as diverged */
    float max_bias_rad_s;           /* [rad/s] |bias estimate| beyond which the state is diverged */
    float gate_chi2;                /* [-] chi-square gate on the 2-dof innovation of one vector */
    uint16_t max_consecutive_gated; /* [-] rejections in a row that declare divergence */
    float max_dt_s;                 /* [s] longest accepted propagation step */
} mekf_config_t;

/* Filter state; all fields readable, written only through mekf_* functions. */
typedef struct {
    mekf_config_t cfg;
    float q_BN[4];              /* [-] attitude estimate, unit quaternion */
    float bias_B_rad_s[3];      /* [rad/s] gyro bias estimate, body frame */
    float P[MEKF_N][MEKF_N];    /* error-state covariance: rad^2, rad^2/s, (rad/s)^2 blocks */
    uint8_t initialised;        /* 1 once q_BN holds an attitude (mekf_set_attitude) */
    uint8_t reinit_request;     /* 1 when divergence asks the caller for a fresh TRIAD */
    uint16_t est_flags;         /* ADCS_EST_FLAGS_* raised since mekf_clear_step_flags() */
    uint16_t fault_flags;       /* ADCS_ADCS_FAULT_* raised since mekf_clear_step_flags() */
    uint16_t consecutive_gated; /* [-] gate rejections in a row (any vector) */
    float last_nis;             /* [-] normalised innovation squared of the last update */
    uint32_t n_updates;         /* [-] vector updates applied since init */
    uint32_t n_gated;           /* [-] vector updates rejected by the gate since init */
    uint32_t n_nonfinite;       /* [-] calls rejected for NaN/Inf inputs since init */
    uint32_t n_resets;          /* [-] covariance resets since init */
} mekf_t;

/* Defaults for a BMX160-class gyro (docs/estimator.md, "Tuning"). cfg != NULL. */
void mekf_config_default(mekf_config_t *cfg);

/*
 * Initialise: copy *cfg (checked: every sigma finite and > 0, gate > 0,
 * max_dt_s > 0), q = identity, bias = 0, P = diag(p0_att^2, p0_bias^2),
 * counters zero, not initialised.
 * Returns ADCS_OK, ADCS_ERR_ARG for NULL, ADCS_ERR_RANGE for a bad config.
 */
ADCS_NODISCARD int mekf_init(mekf_t *f, const mekf_config_t *cfg);

/*
 * Set the attitude (e.g. from TRIAD) with its 3x3 attitude-error covariance
 * P_att [rad^2] (row-major, body-frame dtheta); bias is kept, its covariance
 * set to p0_bias^2 I, cross terms zero. Marks the filter initialised.
 * Returns ADCS_OK, ADCS_ERR_ARG for NULL, ADCS_ERR_NONFINITE for NaN/Inf or
 * a zero quaternion, ADCS_ERR_RANGE if P_att is not symmetric positive
 * definite (checked by a Cholesky factorisation). Nothing changes on error.
 */
ADCS_NODISCARD int mekf_set_attitude(mekf_t *f, const float q_BN[4], const float P_att[9]);

/* Clear the per-step bits of est_flags and fault_flags (call once per step). */
void mekf_clear_step_flags(mekf_t *f);

/*
 * Covariance reset: P = diag(p0_att^2, p0_bias^2), raise ADCS_EST_FLAGS_COV_RESET,
 * count it. A non-finite q or bias is also reset (identity, zero) and then
 * reinit_request is raised, since the attitude is lost.
 */
void mekf_reset_covariance(mekf_t *f);

/*
 * Divergence check, run after every propagation and update: P or state
 * non-finite, a diagonal element <= 0 or beyond max_*_sigma^2, |bias| beyond
 * max_bias_rad_s, or max_consecutive_gated gate rejections in a row.
 * On divergence: mekf_reset_covariance(), raise ADCS_ADCS_FAULT_DIVERGED, and
 * for persistent gate rejection also reinit_request (the attitude itself is
 * suspect, so the caller should re-run TRIAD). Returns 1 if it reset, else 0.
 */
ADCS_NODISCARD int mekf_check_health(mekf_t *f);

/*
 * Gyro propagation over dt_s with the measured rate gyro_B_rad_s
 * (mekf_propagate.c); defined for any state, initialised or not. Returns ADCS_OK, ADCS_ERR_ARG for
 * NULL, ADCS_ERR_NONFINITE for a NaN/Inf rate or dt (counted in n_nonfinite,
 * ADCS_ADCS_FAULT_NONFINITE_INPUT raised, state untouched), ADCS_ERR_RANGE for dt <= 0 or >
 * max_dt_s.
 */
ADCS_NODISCARD int mekf_propagate(mekf_t *f, const float gyro_B_rad_s[3], float dt_s);

/*
 * The discrete error-state transition matrix Phi and process noise Q of one
 * step with the bias-corrected rate omega_B_rad_s [rad/s] (exposed for tests
 * and for calibration code). Phi and Q are row-major 6x6.
 */
void mekf_transition(const float omega_B_rad_s[3], float dt_s, float sigma_v, float sigma_u,
                     float Phi[MEKF_N * MEKF_N], float Q[MEKF_N * MEKF_N]);

/*
 * Result of one vector update (mag or sun).
 */
typedef enum {
    MEKF_UPDATE_APPLIED = 0,   /* innovation accepted and folded into the state */
    MEKF_UPDATE_GATED = 1,     /* rejected by the chi-square gate (counted) */
    MEKF_UPDATE_NONFINITE = 2, /* rejected: NaN/Inf input (counted) */
    MEKF_UPDATE_DEGENERATE = 3 /* rejected: zero-length vector or bad sigma */
} mekf_update_result_t;

/*
 * Generic unit-vector update shared by the magnetometer and sun models:
 * measured direction meas_B (any length, normalised inside), reference
 * direction ref_N (any length, normalised inside), tangential 1-sigma
 * sigma_rad [rad]. Details in mekf_mag_update.c. Sets *result (may be NULL).
 * Returns ADCS_OK when the call was handled (applied or rejected, see
 * *result), ADCS_ERR_ARG for NULL f/meas/ref, ADCS_ERR_NONFINITE for NaN/Inf,
 * ADCS_ERR_RANGE for a zero-length vector or sigma <= 0.
 */
ADCS_NODISCARD int mekf_vector_update(mekf_t *f, const float meas_B[3], const float ref_N[3],
                                      float sigma_rad, uint16_t used_flag, uint16_t gated_flag,
                                      mekf_update_result_t *result);

/*
 * Magnetometer update (mekf_mag_update.c): mag_B = measured field (any unit,
 * e.g. nT), b_N = reference field (same or any unit), sigma_rad = angular
 * 1-sigma of the measured direction. Raises ADCS_EST_FLAGS_MAG_USED or
 * ADCS_EST_FLAGS_MAG_GATED. Returns as mekf_vector_update().
 */
ADCS_NODISCARD int mekf_mag_update(mekf_t *f, const float mag_B[3], const float b_N[3],
                                   float sigma_rad, mekf_update_result_t *result);

/*
 * Sun update (mekf_sun_update.c): sun_B = measured sun direction, sun_N =
 * reference, sigma_rad its angular 1-sigma. Raises ADCS_EST_FLAGS_SUN_USED or
 * ADCS_EST_FLAGS_SUN_GATED. Returns as mekf_vector_update().
 */
ADCS_NODISCARD int mekf_sun_update(mekf_t *f, const float sun_B[3], const float sun_N[3],
                                   float sigma_rad, mekf_update_result_t *result);

/*
 * The linearised unit-vector model used by the updates: predicted body
 * direction pred_B = R(q_BN) ref_N / |ref_N|, tangent basis t1, t2
 * (orthonormal, both perpendicular to pred_B) and the 2x6 Jacobian
 * H = [T^T [pred_B x], 0] of the tangential components T^T b with respect
 * to the error state (row-major 2x6). Returns ADCS_OK or ADCS_ERR_RANGE for
 * a zero-length reference.
 */
ADCS_NODISCARD int mekf_vector_model(const float q_BN[4], const float ref_N[3], float pred_B[3],
                                     float t1[3], float t2[3], float H[2 * MEKF_N]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_ESTIMATION_MEKF_H */
