/*
 * On-board estimate of the spacecraft's residual (parasitic) dipole m_res from
 * the gyro while the coils are off. Euler's equation (Markley & Crassidis
 * 2014, sec. 3.3) with the torques m_res x B and the gravity gradient tau_gg,
 * integrated over a window [t0, t1]:
 *
 *   J (w1 - w0) + int (w x J w - tau_gg) dt = int (m_res x B) dt = -[S x] m_res,
 *   S = int B dt,
 *
 * is linear in m_res. Integrating instead of differentiating the gyro keeps
 * its noise to the two end samples. Each window adds A = -[S x] and
 * y = J dw + int (w x J w - tau_gg) dt to the normal equations
 * N = sum A^T A, r = sum A^T y; the field's turning along the orbit makes N
 * regular. docs/control.md, "Residual dipole".
 */
#ifndef ADCS_CONTROL_DIPOLE_EST_H
#define ADCS_CONTROL_DIPOLE_EST_H

#include "../adcs_check.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    float window_s;     /* [s] window length */
    float S_T_s[3];     /* [T s] int B dt over the open window, body */
    float G_Nms[3];     /* [N m s] int (w x J w - tau_gg) dt over the open window */
    float w0_rad_s[3];  /* [rad/s] rate at the window start */
    float t_s;          /* [s] time in the open window */
    uint8_t open;       /* 1 while a window is open */
    float N[9];         /* [(T s)^2] normal matrix, row-major */
    float r[3];         /* [T s N m s] right-hand side */
    uint16_t n_windows; /* [-] windows accumulated */
} dipole_est_t;

/* Clear everything; window_s > 0 (else 60 s). */
void dipole_est_reset(dipole_est_t *self, float window_s);

/* Drop the open window (coils switched on, a data gap); the accumulated windows stay. */
void dipole_est_abort_window(dipole_est_t *self);

/*
 * One step of dt_s [s] with the coils off: the inertia diagonal J [kg m^2],
 * the body rate w [rad/s], the field b [nT] and the modelled gravity-gradient
 * torque tau_gg [N m] at this step. Closes the window (adds it) after
 * window_s. Non-finite input or dt <= 0 aborts the window.
 */
void dipole_est_step(dipole_est_t *self, const float J_kg_m2[3], const float w_rad_s[3],
                     const float b_B_nT[3], const float tau_gg_Nm[3], float dt_s);

/*
 * The least-squares dipole [A m^2] from at least min_windows windows.
 * Returns 0, or -1 (m untouched) with too few windows or a normal matrix
 * whose Cholesky pivots fall below 1e-4 of its largest diagonal element
 * (the field has not turned enough).
 */
ADCS_NODISCARD int dipole_est_solve(const dipole_est_t *self, uint16_t min_windows,
                                    float m_out_Am2[3]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CONTROL_DIPOLE_EST_H */
