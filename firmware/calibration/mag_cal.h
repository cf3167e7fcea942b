/*
 * Attitude-independent magnetometer calibration (scale, non-orthogonality,
 * bias, and optionally a bias driven by the torque-coil currents).
 *
 * Sensor model (docs/calibration.md "1. Magnetometer, Model"; Foster & Elkaim 2008; Springmann &
 * Cutler 2012): m = T B + beta + K i + eta, T = [[a,          0,                0              ],
 *          [b sin(rho), b cos(rho),       0              ],
 *          [c sin(lam), c sin(phi) cos(lam), c cos(phi) cos(lam)]],
 * with m the measured field [nT], B the true field in the sensor axes [nT],
 * scale factors a, b, c [-], non-orthogonality angles rho, phi, lambda [rad],
 * constant bias beta [nT], optional coil-current bias K i (K: 3x3 [nT/A],
 * column j the bias per ampere in coil j; Springmann & Cutler 2012,
 * "time-varying bias"), and noise eta. The calibrated field is
 *     B = T^-1 (m - beta - K i).
 *
 * The attitude is not needed: only |B| is compared with the reference field
 * magnitude |B_ref| from the on-board IGRF at the same position and time
 * (Alonso & Shuster 2002; Springmann & Cutler 2012).
 *
 * Solver (mag_cal.c):
 *  1. Linear initial guess (ellipsoid fit): (m - beta)^T A (m - beta) = |B_ref|^2
 *     with A = T^-T T^-1 is linear in the ten unknowns (A, A beta, beta^T A beta)
 *     when the last one is freed (the "centred"/linear step of Alonso & Shuster
 *     2002, and the linear step of Foster & Elkaim 2008). beta = A^-1 (A beta); T^-1 is
 *     the lower-triangular factor of A = T^-T T^-1.
 *  2. Levenberg-Marquardt (Levenberg 1944; Marquardt 1963) on the magnitude
 *     residual r_k = |T^-1 (m_k - beta - K i_k)| - |B_ref,k| over the 9
 *     (or 18 with the coil model) parameters, with analytic Jacobian.
 *  3. Checks: too few samples, an indefinite ellipsoid, the condition number
 *     of the column-equilibrated normal matrix J^T J at the solution,
 *     convergence of the step, and plausible parameter ranges. Any failure
 *     returns an error and the reason in mag_cal_report_t::status, never a
 *     solution.
 *
 * Memory: all samples live in mag_cal_t (no heap). With the defaults
 * (MAG_CAL_MAX_SAMPLES 1024, coil currents stored) sizeof(mag_cal_t) is
 * 1024 * 7 * 4 + 36 = 28 708 bytes (printed and bounded by
 * tests/unit/test_mag_cal.c); with -DMAG_CAL_STORE_CURRENTS=0 it is
 * 1024 * 4 * 4 + 36 = 16 420 bytes. mag_cal_solve() uses about 3 KB of stack.
 */
#ifndef ADCS_CALIBRATION_MAG_CAL_H
#define ADCS_CALIBRATION_MAG_CAL_H

#include "../adcs_check.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#ifndef MAG_CAL_MAX_SAMPLES
#define MAG_CAL_MAX_SAMPLES 1024
#endif
#if MAG_CAL_MAX_SAMPLES < 16 || MAG_CAL_MAX_SAMPLES > 65535
#error "MAG_CAL_MAX_SAMPLES must be within 16..65535 (counts are uint16_t)"
#endif

/* 1: store three coil currents per sample so the coil-bias model can be fitted. */
#ifndef MAG_CAL_STORE_CURRENTS
#define MAG_CAL_STORE_CURRENTS 1
#endif
#if MAG_CAL_STORE_CURRENTS != 0 && MAG_CAL_STORE_CURRENTS != 1
#error "MAG_CAL_STORE_CURRENTS must be 0 or 1"
#endif

#define MAG_CAL_N_COILS 3 /* torque coils (x, y, z) whose currents drive the bias */
#define MAG_CAL_N_BASE 9  /* a, b, c, rho, phi, lambda, beta (3) */
#define MAG_CAL_N_MAX (MAG_CAL_N_BASE + 3 * MAG_CAL_N_COILS) /* with the coil model: 18 */

typedef struct {
    float a, b, c;                      /* [-] scale factors */
    float rho_rad, phi_rad, lambda_rad; /* [rad] non-orthogonality angles */
    float bias_nT[3];                   /* [nT] constant bias beta, sensor axes */
    /* [nT/A] coil bias K: bias_nT += coil_nT_per_A[r][j] * i_A[j]; zero unless fitted */
    float coil_nT_per_A[3][MAG_CAL_N_COILS];
    uint8_t coil_model; /* 1 when coil_nT_per_A was fitted */
} mag_cal_params_t;     /* T lower-triangular, model above */

/* a = b = c = 1, angles 0, bias 0, no coil model. p != NULL. */
void mag_cal_params_identity(mag_cal_params_t *p);

/* T (row-major 3x3) of the parameters. p, T != NULL. */
void mag_cal_params_matrix(const mag_cal_params_t *p, float T[9]);

/* B = T^-1 (m - bias): the calibrated field [nT]; the coil term is ignored
 * (use mag_cal_apply_currents() when coils may be on). b may alias m. */
void mag_cal_apply(const mag_cal_params_t *p, const float m_B_nT[3], float b_B_nT[3]);

/* B = T^-1 (m - bias - K i) with the coil currents i_A [A] (NULL: zero). */
void mag_cal_apply_currents(const mag_cal_params_t *p, const float m_B_nT[3], const float i_A[3],
                            float b_B_nT[3]);

/* Settings; mag_cal_config_default() fills every field. */
typedef struct {
    uint16_t min_samples;    /* [-] fewest samples accepted (>= 2x the parameter count) */
    uint16_t max_iterations; /* [-] Levenberg-Marquardt iterations before NOT_CONVERGED */
    float step_tol;          /* [-] converged when |dx| < step_tol (1 + |x|), x normalised */
    float max_condition;     /* [-] largest accepted condition number of equilibrated J^T J */
    float max_rms_rel;       /* [-] largest accepted residual rms / mean |B_ref| */
    float min_scale;         /* [-] smallest plausible scale factor */
    float max_scale;         /* [-] largest plausible scale factor */
    float max_angle_rad;     /* [rad] largest plausible |rho|, |phi|, |lambda| */
    uint8_t coil_model;      /* 1: also fit K (needs MAG_CAL_STORE_CURRENTS and coil activity) */
} mag_cal_config_t;

typedef enum {
    MAG_CAL_STATUS_OK = 0,
    MAG_CAL_STATUS_TOO_FEW = 1,         /* fewer than min_samples samples */
    MAG_CAL_STATUS_DEGENERATE = 2,      /* the ellipsoid fit failed: data do not span 3-D */
    MAG_CAL_STATUS_ILL_CONDITIONED = 3, /* condition number above max_condition */
    MAG_CAL_STATUS_NOT_CONVERGED = 4,   /* no convergence within max_iterations */
    MAG_CAL_STATUS_OUT_OF_RANGE = 5,    /* scales, angles or residual implausible */
    MAG_CAL_STATUS_NONFINITE = 6        /* NaN/Inf arose in the solution */
} mag_cal_status_t;

/* Short name of a status ("OK", "TOO_FEW", ...); never NULL. */
const char *mag_cal_status_name(mag_cal_status_t s);

typedef struct {
    mag_cal_status_t status; /* why mag_cal_solve() failed, or OK */
    uint16_t n_samples;      /* [-] samples used */
    uint16_t n_params;       /* [-] 9, or 18 with the coil model */
    uint16_t iterations;     /* [-] Levenberg-Marquardt iterations taken */
    float initial_rms_nT;    /* [nT] magnitude residual rms of the linear initial guess */
    float residual_rms_nT;   /* [nT] magnitude residual rms at the solution */
    float condition;         /* [-] condition number of the equilibrated J^T J */
    /* 1-sigma of each parameter from rms^2 (J^T J)^-1, in the order a, b, c [-],
     * rho, phi, lambda [rad], bias [nT], then K column-wise [nT/A]; 0 if not computed */
    float sigma[MAG_CAL_N_MAX];
} mag_cal_report_t;

typedef struct {
    mag_cal_config_t cfg;
    uint16_t count;                     /* [-] samples stored */
    float m_nT[MAG_CAL_MAX_SAMPLES][3]; /* [nT] measured field, sensor axes */
    float bref_nT[MAG_CAL_MAX_SAMPLES]; /* [nT] reference field magnitude */
#if MAG_CAL_STORE_CURRENTS
    float i_A[MAG_CAL_MAX_SAMPLES][MAG_CAL_N_COILS]; /* [A] coil currents */
#endif
} mag_cal_t;

/* Defaults: min_samples 40, 50 iterations, step_tol 1e-5, max_condition 1e4,
 * max_rms_rel 0.02, scales 0.5..2, angles <= 0.35 rad (20 deg), no coil model. */
void mag_cal_config_default(mag_cal_config_t *cfg);

/* Default configuration and no samples. self != NULL. */
void mag_cal_reset(mag_cal_t *self);

/* Set the configuration (keeps the samples). Returns ADCS_OK, ADCS_ERR_ARG
 * (NULL) or ADCS_ERR_RANGE (min_samples < 2x parameters or > capacity, a
 * tolerance or bound not finite and positive, min_scale >= max_scale, coil
 * model without MAG_CAL_STORE_CURRENTS). Nothing changes on error. */
ADCS_NODISCARD int mag_cal_configure(mag_cal_t *self, const mag_cal_config_t *cfg);

/* Drop the samples, keep the configuration. */
void mag_cal_clear(mag_cal_t *self);

/* Store one sample (coil currents zero). Returns ADCS_OK, ADCS_ERR_ARG (NULL),
 * ADCS_ERR_NONFINITE (NaN/Inf), ADCS_ERR_RANGE when full or bref_nT <= 0. */
ADCS_NODISCARD int mag_cal_add(mag_cal_t *self, const float m_B_nT[3], float bref_nT);

/* As mag_cal_add() with the coil currents i_A [A] at the sample (stored only
 * when MAG_CAL_STORE_CURRENTS; NULL means zero). */
ADCS_NODISCARD int mag_cal_add_currents(mag_cal_t *self, const float m_B_nT[3], float bref_nT,
                                        const float i_A[3]);

uint16_t mag_cal_count(const mag_cal_t *self);

/*
 * Fit the parameters to the stored samples. ADCS_OK only on a converged,
 * well-conditioned, plausible fit; then *out holds it (coil_model set when the
 * coil model was fitted). Otherwise returns ADCS_ERR_RANGE (rep->status says
 * why: TOO_FEW, DEGENERATE, ILL_CONDITIONED, NOT_CONVERGED, OUT_OF_RANGE) or
 * ADCS_ERR_NONFINITE, and *out is untouched. ADCS_ERR_ARG for NULL self/out;
 * rep may be NULL. The samples are kept.
 */
ADCS_NODISCARD int mag_cal_solve(mag_cal_t *self, mag_cal_params_t *out, mag_cal_report_t *rep);

/*
 * The magnitude residual r = |T^-1 (m - beta - K i)| - bref [nT] and, when
 * J != NULL, its gradient with respect to the parameter vector x in the
 * report's order (a, b, c, rho, phi, lambda, beta, K column-wise; n_params
 * 9 or 18). Exposed for tests and the ground tool's independent solver.
 */
float mag_cal_residual(const float x[MAG_CAL_N_MAX], uint16_t n_params, const float m_nT[3],
                       const float i_A[3], float bref_nT, float J[MAG_CAL_N_MAX]);

/* Parameter vector <-> struct, in the order above. */
void mag_cal_params_to_vector(const mag_cal_params_t *p, float x[MAG_CAL_N_MAX]);
void mag_cal_vector_to_params(const float x[MAG_CAL_N_MAX], uint16_t n_params, mag_cal_params_t *p);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CALIBRATION_MAG_CAL_H */
