/*
 * Magnetorquer helpers shared by the controllers: per-axis dipole saturation
 * that keeps the direction, the projection of a desired torque onto the
 * plane a dipole can act in, and the field-unit conversion.
 *
 * A coil dipole m [A m^2] in the field B [T] gives the torque
 * tau = m x B [N m] (Markley & Crassidis 2014, ch. 3, magnetic torque); it can never
 * have a component along B, which is what makes magnetic control
 * underactuated at every instant.
 */
#ifndef ADCS_CONTROL_MTQ_H
#define ADCS_CONTROL_MTQ_H

#include "../adcs_check.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MTQ_T_PER_NT 1.0e-9f /* [T/nT] */

/*
 * Scale m_Am2 by one common factor s in (0, 1] so that |m_i| <= m_max_Am2[i]
 * on every axis: s = min_i m_max_i / |m_i|. Unlike clipping each axis alone
 * this keeps the dipole's direction and therefore the direction of the torque
 * m x B (the component that makes B-dot and the projected PD work).
 * Needs m_max_Am2[i] > 0. A non-finite m is replaced by zero.
 * Returns 1 if the dipole was scaled down (or zeroed), else 0. out may alias m.
 */
int mtq_saturate(const float m_Am2[3], const float m_max_Am2[3], float out_Am2[3]);

/*
 * The dipole of least norm whose torque is the part of tau_B_Nm perpendicular
 * to B: m = (B x tau) / |B|^2, so that m x B = tau - (tau.b) b with b = B/|B|
 * (the "projection-based" law of Lovera & Astolfi 2004, Automatica 40(8),
 * where u is their virtual torque).
 * b_B_nT in nT, tau in N m, m in A m^2. Returns 0, or -1 (out zeroed) for a
 * field weaker than 100 nT or non-finite input.
 */
ADCS_NODISCARD int mtq_project(const float b_B_nT[3], const float tau_B_Nm[3], float m_out_Am2[3]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CONTROL_MTQ_H */
