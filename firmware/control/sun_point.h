/*
 * Sun pointing: turn a chosen body face towards the Sun and hold it
 * inertially (the Sun moves 1 deg/day). The face normal f_B and the body-frame
 * sun direction s_B give the rotation the body has to make,
 *   e = phi (f x s) / |f x s|,  phi = atan2(|f x s|, f.s),
 * a rotation about f x s that carries f onto s (for s opposite to f any axis
 * perpendicular to f). The rate target is zero: the rotation about the sun
 * line is damped too, which leaves a defined attitude (docs/control.md).
 */
#ifndef ADCS_CONTROL_SUN_POINT_H
#define ADCS_CONTROL_SUN_POINT_H

#include "../adcs_check.h"
#include "point_pd.h"

#ifdef __cplusplus
extern "C" {
#endif

/*
 * e [rad] from face_B and sun_B (any lengths, normalised inside).
 * Returns 0, or -1 (e zeroed) for a zero-length or non-finite vector.
 */
ADCS_NODISCARD int sun_point_error(const float face_B[3], const float sun_B[3], float err_B_rad[3]);

/*
 * One sun-pointing step: the estimated attitude q_BN and body rate
 * omega_BN_B_rad_s, the inertial sun direction sun_N (from the on-board
 * model; works through eclipse), the body field b_B_nT [nT]. Writes the dipole
 * [A m^2] and the pointing error angle [rad] (may be NULL).
 * Returns as point_pd_step(), or ADCS_ERR_RANGE for a degenerate face or sun.
 */
ADCS_NODISCARD int sun_point_step(point_pd_t *pd, const float q_BN[4],
                                  const float omega_BN_B_rad_s[3], const float sun_N[3],
                                  const float face_B[3], const float b_B_nT[3], float dt_s,
                                  float m_out_Am2[3], float *angle_rad);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CONTROL_SUN_POINT_H */
