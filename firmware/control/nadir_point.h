/*
 * Nadir pointing: a chosen body face towards nadir and a second, orthogonal
 * face along the orbit normal, i.e. the body held in the local-vertical /
 * local-horizontal frame T, which turns at the orbit rate about the orbit
 * normal h: omega_TN_N = n h / |h|.
 *
 * Target attitude by TRIAD on the pairs (nadir_face_B, -r/|r|) and
 * (normal_face_B, h/|h|) (Black 1964; Markley & Crassidis 2014, sec. 5.2).
 * Attitude error from q_BT = q_BN (x) conj(q_TN): with q_BT = [w, v], w >= 0,
 * the body is turned relative to T by a = -2 atan2(|v|, w) v / |v|
 * (att_err_quat() convention, att_math.h), so the rotation still to make is
 * e = -a; the rate error is omega_BN_B - R(q_BN) omega_TN_N.
 */
#ifndef ADCS_CONTROL_NADIR_POINT_H
#define ADCS_CONTROL_NADIR_POINT_H

#include "../adcs_check.h"
#include "point_pd.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * Target q_TN and its inertial rate omega_TN_N [rad/s] from the position
 * r_N_m [m], the orbit-normal direction h_N (any length), the mean motion
 * n_rad_s and the two faces (any lengths; must not be parallel).
 * Returns 0, or -1 (outputs untouched) for degenerate or non-finite input.
 */
ADCS_NODISCARD int nadir_target(const float r_N_m[3], const float h_N[3], float n_rad_s,
                                const float nadir_face_B[3], const float normal_face_B[3],
                                float q_TN[4], float omega_TN_N_rad_s[3]);

/*
 * Errors of q_BN, omega_BN_B against the target (header comment).
 * err_B_rad and rate_err_B_rad_s in body axes.
 */
void nadir_point_error(const float q_BN[4], const float omega_BN_B_rad_s[3], const float q_TN[4],
                       const float omega_TN_N_rad_s[3], float err_B_rad[3],
                       float rate_err_B_rad_s[3]);

/*
 * The share [0, 1] of the gravity-gradient torque the nadir law cancels by feedforward, for
 * the attitude q_BN, the position r_N_m [m], the nadir face and the principal inertia
 * J_B_kg_m2 [kg m^2]. With the nadir face on the axis of least inertia the gravity gradient
 * has two stable equilibria, the face at nadir and at zenith (the potential
 * 3/2 n^2 u^T J u of the zenith direction u in body axes is least for u along that axis
 * either way; Hughes 1986, "Spacecraft Attitude Dynamics", ch. 9): its torque is kept as the
 * restoring stiffness while the face is below the local horizon (f . u < 0) and cancelled
 * above it, ramped over 0 <= f . u <= 0.05 (3 deg), so that the law has no equilibrium at
 * the inverted attitude. Any other nadir face: 1 (the gravity gradient does not restore
 * the target). 0 for degenerate input.
 */
float nadir_gg_share(const float q_BN[4], const float r_N_m[3], const float nadir_face_B[3],
                     const float J_B_kg_m2[3]);

/*
 * The pitch stiffness 3 mu / |r|^3 (J_t - J_f) [N m/rad] of the gravity gradient about the
 * target (J_f the inertia of the nadir-face axis, J_t the larger of the other two; Hughes
 * 1986, ch. 9) when the nadir face is on the axis of least inertia, else 0. Where the law
 * cancels the gravity gradient (nadir_gg_share), it adds this to Kp, so that the cancelled
 * spring is replaced by a magnetic one of the same size and the slew from the upper
 * hemisphere is not left to the weak Kp alone (docs/control.md). 0 for degenerate input.
 */
float nadir_gg_stiffness(const float r_N_m[3], const float nadir_face_B[3],
                         const float J_B_kg_m2[3]);

/*
 * One nadir-pointing step (target, errors, point_pd_step). angle_rad (may be
 * NULL) receives the angle between nadir_face_B and the estimated nadir.
 * Returns as point_pd_step(), or ADCS_ERR_RANGE for a degenerate target.
 */
ADCS_NODISCARD int nadir_point_step(point_pd_t *pd, const float q_BN[4],
                                    const float omega_BN_B_rad_s[3], const float r_N_m[3],
                                    const float h_N[3], float n_rad_s, const float nadir_face_B[3],
                                    const float normal_face_B[3], const float b_B_nT[3], float dt_s,
                                    float m_out_Am2[3], float *angle_rad);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CONTROL_NADIR_POINT_H */
