/*
 * B-cross detumbling with the gyro: m = (k / |B|) omega x b, b = B / |B|
 * (Avanzini & Giulietti 2012, "Magnetic detumbling of a rigid spacecraft",
 * JGCD 35(4), 1326-1334: the control law of their sec. III). Its torque is
 * m x B = -k (omega - (omega.b) b): the rate component perpendicular to the
 * field decays with rate k / J, and the field's rotation along the orbit
 * makes every component perpendicular in turn.
 *
 * Gain: their quasi-minimum-time criterion (sec. IV)
 *   k* = 2 n (1 + sin xi_m) J_min,
 * n the orbital mean motion, xi_m the inclination of the orbit on the
 * geomagnetic equator and J_min the smallest principal moment of inertia
 * (bcross_gain_avanzini()). The derivation and the resulting detumble time
 * against the ideal bound J omega0 / (m B) are in docs/control.md.
 */
#ifndef ADCS_CONTROL_BCROSS_H
#define ADCS_CONTROL_BCROSS_H

#ifdef __cplusplus
extern "C" {
#endif

/* Mean motion [rad/s] of a circular orbit of radius r_m [m] (GM: ADCS_GM_EARTH_M3_S2,
 * math/constants.h). */
float bcross_mean_motion(float r_m);

/* k* = 2 n (1 + sin xi_m) J_min [N m s] (Avanzini & Giulietti 2012, sec. IV). */
float bcross_gain_avanzini(float mean_motion_rad_s, float xi_m_rad, float j_min_kg_m2);

/*
 * Dipole m = k (omega x B) / |B|^2, saturated per axis keeping its direction
 * (mtq_saturate). gain_Nms >= 0, omega in rad/s, b in nT, m_max > 0.
 * Returns 1 if saturated, 0 if not, -1 (m zeroed) for non-finite input or a
 * field weaker than 100 nT.
 */
int bcross_command(float gain_Nms, const float omega_B_rad_s[3], const float b_B_nT[3],
                   const float m_max_Am2[3], float m_out_Am2[3]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CONTROL_BCROSS_H */
