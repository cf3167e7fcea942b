/*
 * TRIAD attitude from two vector observations (Black 1964; Shuster & Oh
 * 1981; Markley & Crassidis 2014, sec. 5.2), with its covariance, used to
 * initialise the MEKF.
 */
#ifndef ADCS_ESTIMATION_TRIAD_H
#define ADCS_ESTIMATION_TRIAD_H

#include "../adcs_check.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Attitude q_BN with R(q_BN) r1_N = b1_B exactly (the anchor) and
 * b2_B, r2_N agreeing in the plane they span with the anchor. Vectors may
 * have any length (normalised inside). sigma1_rad, sigma2_rad: angular 1-sigma
 * of the two measured directions. The 3x3 attitude-error covariance
 * [rad^2, body frame, mekf.h convention] is the first-order TRIAD covariance
 * of Shuster & Oh (1981, sec. "TRIAD algorithm" covariance analysis), written
 * with the body-frame vectors:
 *   P = s1^2 I + |b1 x b2|^-2 [ (s2^2 - s1^2) b1 b1^T + s1^2 (b1.b2)(b1 b2^T + b2 b1^T) ].
 * The anchor should be the more accurate vector: its error enters the two
 * axes perpendicular to it, the second vector's only the rotation about it.
 * Needs: angle between b1 and b2, and between r1 and r2, >= min_sep_rad
 * (and <= pi - min_sep_rad).
 * Returns ADCS_OK; ADCS_ERR_ARG for NULL; ADCS_ERR_NONFINITE for NaN/Inf;
 * ADCS_ERR_RANGE for zero-length or near-parallel vectors or a sigma <= 0.
 * Outputs are written only on success.
 */
ADCS_NODISCARD int triad_solve(const float b1_B[3], const float r1_N[3], float sigma1_rad,
                               const float b2_B[3], const float r2_N[3], float sigma2_rad,
                               float min_sep_rad, float q_BN[4], float P_att[9]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_ESTIMATION_TRIAD_H */
