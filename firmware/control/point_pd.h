/*
 * The pointing law shared by sun and nadir pointing: a PID on the attitude
 * error with its torque projected onto the plane the coils can act in.
 *
 *   tau = Kp e + Ki integral(e) - Kd w_err + tau_ff (desired torque, body)
 *   m   = s [(B x tau) / |B|^2 + m_ff]              (mtq_project)
 *   m  <- per-axis saturation keeping the direction (mtq_saturate)
 *
 * tau_ff and m_ff are feedforward terms the caller sets before each step:
 * minus the modelled gravity-gradient torque, and minus the spacecraft's
 * residual (parasitic) dipole, which cancels its torque exactly whatever the
 * field (docs/control.md, "Disturbance feedforward"). s = duty_scale >= 1
 * is period / on-time: duty-cycled coils act only part of each period, so the
 * command is raised to give the intended mean dipole.
 *
 * e [rad] is the rotation the body still has to make (body axes), w_err
 * [rad/s] the body rate relative to the target frame. With m x B =
 * tau - (tau.b) b only the part of tau perpendicular to the field acts; the
 * field's rotation along an inclined orbit makes the system controllable on
 * average and the projected PD stable for gains that are small against the
 * orbit rate (Lovera & Astolfi 2004, Automatica 40(8), "projection based"
 * control; gains and their choice in docs/control.md).
 *
 * Anti-windup (docs/control.md): the integral runs only while |e| is within
 * integ_zone_rad and the previous command was not saturated (conditional
 * integration), and each component is clamped to +-integ_max_rad_s.
 */
#ifndef ADCS_CONTROL_POINT_PD_H
#define ADCS_CONTROL_POINT_PD_H

#include "../adcs_check.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    float kp_Nm_rad;       /* [N m / rad] proportional gain */
    float kd_Nms_rad;      /* [N m s / rad] rate gain */
    float ki_Nm_rad_s;     /* [N m / (rad s)] integral gain (0: PD) */
    float integ_zone_rad;  /* [rad] integrate only while |e| is below this */
    float integ_max_rad_s; /* [rad s] clamp of each integral component */
    float m_max_Am2[3];    /* [A m^2] per-axis dipole limit, > 0 */
} point_pd_config_t;

typedef struct {
    point_pd_config_t cfg;
    float integ_rad_s[3]; /* [rad s] integral of e, body axes */
    float tau_cmd_Nm[3];  /* [N m] desired torque of the last step */
    float tau_ff_Nm[3];   /* [N m] feedforward torque, set by the caller (zeroed by reset) */
    float m_ff_Am2[3];    /* [A m^2] feedforward dipole, set by the caller (zeroed by reset) */
    float duty_scale;     /* [-] period / coil on-time, set by the caller (1 after init) */
    uint8_t saturated;    /* 1 if the last dipole was scaled down */
} point_pd_t;

/* Copy and check cfg (gains >= 0, zone and clamp >= 0, limits > 0, finite); clear the
 * integral. Returns ADCS_OK, ADCS_ERR_ARG (NULL), ADCS_ERR_RANGE (*self untouched). */
ADCS_NODISCARD int point_pd_init(point_pd_t *self, const point_pd_config_t *cfg);

/* Zero the integral and the saturation flag (on entering a pointing mode). */
void point_pd_reset(point_pd_t *self);

/*
 * One step over dt_s [s]: err_B_rad, rate_err_B_rad_s as above, b_B_nT the
 * field in the body frame [nT]. Writes the saturated dipole [A m^2].
 * Returns ADCS_OK; ADCS_ERR_ARG (NULL); ADCS_ERR_NONFINITE (non-finite input,
 * m zeroed, integral kept); ADCS_ERR_RANGE (dt_s < 0, or a field below
 * 100 nT: m zeroed).
 */
ADCS_NODISCARD int point_pd_step(point_pd_t *self, const float err_B_rad[3],
                                 const float rate_err_B_rad_s[3], const float b_B_nT[3], float dt_s,
                                 float m_out_Am2[3]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CONTROL_POINT_PD_H */
