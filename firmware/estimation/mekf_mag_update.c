/*
 * MEKF unit-vector measurement update, and its magnetometer instance.
 *
 * Measurement: the direction of a vector, b_B = R(q_BN) r_N (unit r_N).
 * Unit vectors are used rather than the full field vector because the
 * attitude only lives in the direction: the on-board IGRF's magnitude error
 * and residual magnetometer scale errors then do not reach the attitude, and
 * the sun sensor (whose magnitude is an irradiance, not a known quantity)
 * uses the same model.
 *
 * Noise: a measured unit vector has its error in the plane perpendicular to
 * the true direction, covariance sigma^2 (I - b b^T) (Shuster & Oh 1981, the
 * "QUEST measurement model"; Markley & Crassidis 2014, ch. 5 and sec. 6.2).
 * That 3x3 covariance is singular; projecting the measurement onto an
 * orthonormal tangent basis t1, t2 of the predicted direction gives the exact,
 * regular 2x2 covariance sigma^2 I_2, so two independent scalar updates
 * (sequential processing of uncorrelated measurements) replace the 3x3 inverse.
 *
 * Linearisation (Markley & Crassidis 2014, sec. 6.2; Lefferts, Markley &
 * Shuster 1982): with R(q) = (I - [dtheta x]) R(q_est),
 *   b(dtheta) = b_est + [b_est x] dtheta  =>  H = [[b_est x], 0_3],
 * and the tangential components z_i = t_i^T b_meas have H_i = t_i^T [b_est x].
 */
#include <math.h>
#include <string.h>

#include "adcs/messages.h"
#include "adcs/status.h"
#include "../math/att_math.h"
#include "../math/kalman.h"
#include "mekf.h"
#include "../adcs_check.h"

int mekf_vector_model(const float q_BN[4], const float ref_N[3], float pred_B[3], float t1[3],
                      float t2[3], float H[2 * MEKF_N])
{
    float r[3], e[3] = {0.0f, 0.0f, 0.0f}, c[3];
    int i, k = 0;
    if (att_unit3(ref_N, r) != 0) {
        return ADCS_ERR_RANGE;
    }
    att_quat_rotate(q_BN, r, pred_B);
    /* The axis least aligned with the prediction gives a well-conditioned t1. */
    for (i = 1; i < 3; i++) {
        if (fabsf(pred_B[i]) < fabsf(pred_B[k])) {
            k = i;
        }
    }
    e[k] = 1.0f;
    att_cross3(pred_B, e, c);
    if (att_unit3(c, t1) != 0) {
        return ADCS_ERR_RANGE;
    }
    att_cross3(pred_B, t1, t2);
    /* Row i of H: t_i^T [b x] = (t_i x b)^T; bias columns zero. */
    memset(H, 0, sizeof(float) * 2 * MEKF_N);
    att_cross3(t1, pred_B, &H[0]);
    att_cross3(t2, pred_B, &H[MEKF_N]);
    return ADCS_OK;
}

/* Fold the error state into q and beta (Markley & Crassidis 2014, sec. 6.2):
 * q <- dq(dtheta) (x) q, beta <- beta + dbeta. */
static void apply_error(mekf_t *f, const float dx[MEKF_N])
{
    float dq[4], qn[4];
    att_err_quat(dx, dq);
    att_quat_mul(dq, f->q_BN, qn);
    if (att_quat_normalize(qn) == 0) {
        memcpy(f->q_BN, qn, sizeof qn);
    }
    f->bias_B_rad_s[0] += dx[3];
    f->bias_B_rad_s[1] += dx[4];
    f->bias_B_rad_s[2] += dx[5];
}

/* Innovation covariance S = H P H^T + r I_2 (attitude block; H has no bias part) and the
 * chi-square statistic nis = z^T S^-1 z (2 dof; Bar-Shalom, Li & Kirubarajan 2001,
 * sec. 5.4). Returns 0, or -1 when S is not positive definite and finite. */
static int innovation_nis(const mekf_t *f, const float H[2 * MEKF_N], const float z[2], float r,
                          float *nis)
{
    float S00 = r, S01 = 0.0f, S11 = r, det;
    int i, j;
    for (i = 0; i < 3; i++) {
        for (j = 0; j < 3; j++) {
            S00 += H[i] * f->P[i][j] * H[j];
            S01 += H[i] * f->P[i][j] * H[MEKF_N + j];
            S11 += H[MEKF_N + i] * f->P[i][j] * H[MEKF_N + j];
        }
    }
    det = S00 * S11 - S01 * S01;
    if (!(det > 0.0f) || !isfinite(det)) {
        return -1;
    }
    *nis = (S11 * z[0] * z[0] - 2.0f * S01 * z[0] * z[1] + S00 * z[1] * z[1]) / det;
    return 0;
}

int mekf_vector_update(mekf_t *f, const float meas_B[3], const float ref_N[3], float sigma_rad,
                       uint16_t used_flag, uint16_t gated_flag, mekf_update_result_t *result)
{
    float pred[3], t1[3], t2[3], H[2 * MEKF_N], m[3], z[2];
    float nis, r;
    mekf_update_result_t res;

    if (result != NULL) {
        *result = MEKF_UPDATE_DEGENERATE;
    }
    if (f == NULL || meas_B == NULL || ref_N == NULL) {
        return ADCS_ERR_ARG;
    }
    if (!att_all_finite(meas_B, 3) || !att_all_finite(ref_N, 3) || !isfinite(sigma_rad)) {
        f->n_nonfinite++;
        f->fault_flags |= (uint16_t)ADCS_ADCS_FAULT_NONFINITE_INPUT;
        if (result != NULL) {
            *result = MEKF_UPDATE_NONFINITE;
        }
        return ADCS_ERR_NONFINITE;
    }
    if (!(sigma_rad > 0.0f) || att_unit3(meas_B, m) != 0 ||
        mekf_vector_model(f->q_BN, ref_N, pred, t1, t2, H) != ADCS_OK) {
        return ADCS_ERR_RANGE;
    }
    r = sigma_rad * sigma_rad;
    z[0] = att_dot3(t1, m);
    z[1] = att_dot3(t2, m);

    if (innovation_nis(f, H, z, r, &nis) != 0) {
        return ADCS_ERR_RANGE;
    }
    if (att_dot3(m, pred) <= 0.0f) {
        /* More than 90 deg off: the tangent projection folds back, so the
         * statistic would understate the error. Always an outlier. */
        nis = 1.0e30f;
    }
    f->last_nis = nis;
    if (!(nis <= f->cfg.gate_chi2)) {
        f->n_gated++;
        if (f->consecutive_gated < UINT16_MAX) {
            f->consecutive_gated++;
        }
        f->est_flags |= gated_flag;
        res = MEKF_UPDATE_GATED;
    } else {
        float dx[MEKF_N] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
        /* Two sequential scalar updates (math/kalman.h). r > 0 makes each innovation
         * variance positive while P is positive semi-definite; a refused one means P is
         * not, and the step is not applied (the health check below judges P). */
        if (kf_joseph_scalar_update(&f->P[0][0], MEKF_N, MEKF_N, &H[0], z[0], r, dx) == 0 &&
            kf_joseph_scalar_update(&f->P[0][0], MEKF_N, MEKF_N, &H[MEKF_N], z[1], r, dx) == 0) {
            apply_error(f, dx);
            f->consecutive_gated = 0u;
            f->n_updates++;
            f->est_flags |= used_flag;
            res = MEKF_UPDATE_APPLIED;
        } else {
            res = MEKF_UPDATE_DEGENERATE;
        }
    }
    if (result != NULL) {
        *result = res;
    }
    /* its verdict is in fault_flags */
    ADCS_IGNORE_STATUS(mekf_check_health(f));
    return ADCS_OK;
}

int mekf_mag_update(mekf_t *f, const float mag_B[3], const float b_N[3], float sigma_rad,
                    mekf_update_result_t *result)
{
    return mekf_vector_update(f, mag_B, b_N, sigma_rad, (uint16_t)ADCS_EST_FLAGS_MAG_USED,
                              (uint16_t)ADCS_EST_FLAGS_MAG_GATED, result);
}
