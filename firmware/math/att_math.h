/*
 * Small float32 vector, matrix and quaternion helpers (estimation, control, calibration).
 *
 * Conventions (DESIGN.md): quaternions are scalar first, q = [w, x, y, z],
 * with the Hamilton product; q_BN takes vectors from N into B:
 * v_B = R(q_BN) v_N = q_BN (x) [0, v_N] (x) conj(q_BN), and
 * R(p (x) q) = R(p) R(q), so q_CN = q_CB (x) q_BN.
 * Matrices are row-major float arrays (m[3 * row + col]).
 */
#ifndef ADCS_MATH_ATT_MATH_H
#define ADCS_MATH_ATT_MATH_H

#include "../adcs_check.h"

#ifdef __cplusplus
extern "C" {
#endif

/* 1 if all n values are finite (neither NaN nor Inf), else 0. */
int att_all_finite(const float *x, int n);

float att_dot3(const float a[3], const float b[3]);
void att_cross3(const float a[3], const float b[3], float out[3]);
float att_norm3(const float a[3]);
/* out = a / |a|. Returns 0, or -1 (out untouched) if |a| is zero, tiny or non-finite. */
ADCS_NODISCARD int att_unit3(const float a[3], float out[3]);
/* out = m v for a row-major 3x3 m; out must not alias v. */
void att_mat3_vec(const float m[9], const float v[3], float out[3]);
/* adj = adjugate of the row-major 3x3 m (transposed cofactors, so m adj = det(m) I);
 * returns det(m) by cofactor expansion along the first row. adj must not alias m.
 * The inverse is adj / det where det is non-zero; the caller judges det. */
float att_mat3_adjugate(const float m[9], float adj[9]);

/* out = p (x) q (Hamilton); out may alias p or q. */
void att_quat_mul(const float p[4], const float q[4], float out[4]);
/* q /= |q| with the scalar made non-negative. Returns 0, or -1 if |q| is zero or non-finite. */
ADCS_NODISCARD int att_quat_normalize(float q[4]);
/* R(q), row-major: v_B = R(q_BN) v_N for a unit q. */
void att_quat_to_dcm(const float q[4], float r[9]);
/* out = R(q) v; out must not alias v. */
void att_quat_rotate(const float q[4], const float v[3], float out[3]);
/* Unit quaternion of a proper rotation matrix (Shepperd 1978, largest-pivot
 * choice), scalar made non-negative. */
void att_dcm_to_quat(const float r[9], float q[4]);
/*
 * The attitude-error quaternion of a small-angle vector dtheta [rad]:
 * dq = [cos(|a|/2), -sin(|a|/2) a/|a|], so that R(dq) = I - [a x] + O(a^2).
 * This is Markley & Crassidis (2014, ch. 6, with their A(dq) = I - [a x])
 * written in this project's Hamilton q_BN convention: the true attitude is
 * q_BN = dq(dtheta) (x) q_BN_est, and dtheta is the rotation of the true body
 * axes relative to the estimated ones, in body axes.
 */
void att_err_quat(const float dtheta[3], float dq[4]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_MATH_ATT_MATH_H */
