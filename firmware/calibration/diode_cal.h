/*
 * Recursive photodiode calibration: the MEKF (estimation/mekf.h) augmented
 * with each diode's scale C_j, azimuth alpha_j and elevation epsilon_j
 * (Springmann & Cutler 2014, "On-orbit calibration of photodiodes for
 * attitude determination", JGCD 37(6): the attitude filter with the
 * calibration parameters appended to the state).
 *
 * Diode model (docs/models/sensors.md "Photodiodes", the simulator's photodiode; sun_sensor.h):
 *     I_j = C_j k max(0, n_j . s_B) + eta_j,   s_B = R(q_BN) s_N (unit),
 *     n_j = [cos(eps_j) cos(alpha_j), cos(eps_j) sin(alpha_j), sin(eps_j)]
 * with k = (1 AU / d)^2 the irradiance relative to 1 AU (input field
 * irradiance_rel; C_j is the current at normal incidence at 1 AU, as in
 * sun_sensor.h), and
 * in the body frame (azimuth alpha_j from +X towards +Y, elevation eps_j
 * from the X-Y plane towards +Z). The six PyCubed faces are +X (0, 0),
 * -X (pi, 0), +Y (pi/2, 0), -Y (-pi/2, 0), +Z (-, pi/2), -Z (-, -pi/2).
 * Partial shadow and albedo are not in the filter's model: diode updates are
 * skipped in eclipse (input flag), and albedo is an error the filter sees as
 * noise: with the position r_N given, diode j's noise variance is inflated by
 *     (albedo_rel C_j k f_j (1 + s_N . r_N / |r_N|) / 2)^2,
 * f_j = clamp((n_j . nadir_B + 0.34) / 1.34, 0, 1), the current the lit Earth
 * below can add on a face that sees it (the Earth fills a cone of 70 deg
 * half-angle at 420 km; the reflected flux is at most about 0.3 of the direct
 * one, Bhanderi 2005), and a diode whose term exceeds albedo_gate_rel C_j is
 * skipped (docs/calibration.md).
 * With cfg.albedo_model set (and r_N given) the albedo is modelled instead: the
 * measurement becomes
 *     h_j = C_j k (max(0, n_j . s_B) + n_j . A_j),   A_j = R(q_BN) A_j,N,
 * A_j,N the albedo vector of models/albedo.h at the current estimate (held fixed
 * over the step), and the noise term and the gate use the model's error
 * albedo_model_err_rel x n_j . A_j in place of the crude bound above.
 *
 * Error state (6 + 3N): x = [dtheta (3), dbeta (3), then per diode
 * (dC_j, du_j, dv_j)], with dtheta, dbeta exactly as in mekf.h. (u_j, v_j) is
 * the tilt of n_j in the fixed tangent basis of the nominal normal n0_j:
 *     n_j = (n0_j + u_j e_alpha + v_j e_eps) / |n0_j + u_j e_alpha + v_j e_eps|,
 * e_alpha = dn/dalpha / cos(eps) = [-sin a, cos a, 0] and
 * e_eps = dn/deps = [-sin e cos a, -sin e sin a, cos e] at the nominal
 * (alpha0, eps0). To first order u_j = cos(eps_j) d(alpha_j) and
 * v_j = d(eps_j): Springmann & Cutler's azimuth and elevation errors, measured
 * as arc on the unit sphere. This keeps the +Z and -Z faces observable: at
 * eps = +-90 deg dn/dalpha = 0, so an (alpha, eps) error state would be
 * singular exactly for two of the six PyCubed diodes. Azimuth and elevation
 * are reported from n_j (diode_cal_azel_from_normal()).
 *
 * The calibration covariance is kept across eclipses: in eclipse only the
 * attitude and bias blocks are propagated (the parameters are constant, with
 * an optional random walk) and the magnetometer keeps updating the attitude.
 *
 * Memory: sizeof(diode_cal_t) is 4 484 bytes on the host (30 x 30 covariance:
 * 3 600 of them; printed by tests/unit/test_diode_cal.c); no heap.
 */
#ifndef ADCS_CALIBRATION_DIODE_CAL_H
#define ADCS_CALIBRATION_DIODE_CAL_H

#include "../adcs_check.h"
#include <stdint.h>

#include "../estimation/mekf.h"
#include "../estimation/sun_sensor.h"
#include "../models/albedo.h"

#ifdef __cplusplus
extern "C" {
#endif

#define DIODE_CAL_MAX_DIODES SUN_SENSOR_MAX_DIODES
#define DIODE_CAL_N_MAX (MEKF_N + 3 * DIODE_CAL_MAX_DIODES) /* 30 */

/* Tuning; diode_cal_config_default() fills every field. */
typedef struct {
    float sigma_mag_rad;         /* [rad] 1-sigma of the measured field direction */
    float noise_rel;             /* [-] 1-sigma current noise as a fraction of C_j */
    float noise_floor;           /* [current unit] absolute noise floor, in quadrature */
    float p0_scale_rel;          /* [-] initial 1-sigma of C_j / C_j nominal */
    float p0_normal_rad;         /* [rad] initial 1-sigma of each tilt component u_j, v_j */
    float q_scale_rel_sqrt_s;    /* [1/sqrt(s)] random walk of C_j / C_j (0: constant) */
    float q_normal_rad_sqrt_s;   /* [rad/sqrt(s)] random walk of u_j, v_j (0: constant) */
    float lit_min;               /* [-] diode used when n.s (predicted) and I/C exceed it */
    float gate_chi2;             /* [-] chi-square gate on one scalar innovation (1 dof) */
    float conv_scale_rel;        /* [-] converged when every sigma(C_j)/C_j is below */
    float conv_normal_rad;       /* [rad] ... and every sigma(u_j), sigma(v_j) is below */
    float albedo_rel;            /* [-] Earth albedo current on a face looking straight down at a
                                    fully lit Earth, as a fraction of C_j (0: no albedo term) */
    float p0_att_rad;            /* [rad] least initial attitude 1-sigma per axis (0: as handed) */
    float albedo_gate_rel;       /* [-] diode skipped when its albedo term exceeds this x C_j */
    uint8_t albedo_model;        /* 1: the on-board albedo model (models/albedo.h) is part of the
                                    measurement; its error, not the whole albedo, is then the
                                    noise term and the gated quantity */
    float albedo_model_err_rel;  /* [-] 1-sigma error of the modelled albedo as a fraction of it */
    adcs_albedo_config_t albedo; /* [-] the model's reflectivity and quadrature */
} diode_cal_config_t;

/* One step's input (the mode manager fills it from the sensor packet and the
 * on-board models). */
typedef struct {
    float dt_s;                          /* [s] since the last step (0: no propagation) */
    float gyro_B_rad_s[3];               /* [rad/s] measured rate */
    float mag_B[3];                      /* [any] calibrated magnetometer, body */
    float mag_N[3];                      /* [any] reference field, N */
    uint8_t mag_valid;                   /* 1: use mag_B / mag_N */
    float sun_N[3];                      /* [-] reference sun direction, N (any length) */
    float irradiance_rel;                /* [-] (1 AU / Sun distance)^2; 0 means 1 */
    float current[DIODE_CAL_MAX_DIODES]; /* [current unit] diode currents */
    uint8_t n_diodes;                    /* [-] entries of current[] present */
    uint8_t valid_mask;                  /* [-] bit j: current[j] valid */
    uint8_t eclipse;                     /* 1: in (partial) shadow, no diode update */
    float r_N[3];                        /* [any] satellite position, N (zero: no albedo term) */
} diode_cal_input_t;

typedef struct {
    diode_cal_config_t cfg;
    mekf_t att;                                /* attitude filter: cfg, q, bias, counters */
    sun_sensor_config_t nominal;               /* the diode model calibration started from */
    uint8_t n_diodes;                          /* [-] diodes calibrated */
    uint8_t started;                           /* 1 after a successful diode_cal_start() */
    uint8_t failed;                            /* 1 after a non-finite state (restart) */
    float scale[DIODE_CAL_MAX_DIODES];         /* [current unit] C_j estimate */
    float tilt[DIODE_CAL_MAX_DIODES][2];       /* [-] (u_j, v_j) estimate */
    float n0_B[DIODE_CAL_MAX_DIODES][3];       /* [-] nominal unit normals */
    float e_alpha[DIODE_CAL_MAX_DIODES][3];    /* [-] tangent basis at n0 (azimuth) */
    float e_eps[DIODE_CAL_MAX_DIODES][3];      /* [-] tangent basis at n0 (elevation) */
    float P[DIODE_CAL_N_MAX][DIODE_CAL_N_MAX]; /* error covariance (units of the state) */
    float sunlit_s;                            /* [s] time with diode updates */
    uint32_t n_diode_updates;                  /* [-] diode measurements applied */
    uint32_t n_diode_gated;                    /* [-] diode measurements rejected by the gate */
    uint32_t n_diode_albedo;                   /* [-] diode measurements skipped for albedo */
    uint32_t n_mag_updates;                    /* [-] magnetometer updates applied */
} diode_cal_t;

/* Defaults (docs/calibration.md): mag 1 deg, noise 1 %, floor 1e-3, initial
 * sigma 10 % and 3 deg, no random walk, lit_min 0.1, gate 16 (1 dof),
 * converged at 0.3 % and 0.15 deg, albedo term 0.3, albedo gate 0.2, initial
 * attitude sigma at least 5 deg. cfg != NULL. */
void diode_cal_config_default(diode_cal_config_t *cfg);

/*
 * Start from the current attitude filter *att (must be initialised: its q,
 * bias, attitude/bias covariance and configuration are taken over) and the
 * nominal diode model *nominal (normals, scales, n_diodes). cfg NULL means the
 * defaults. Returns ADCS_OK, ADCS_ERR_ARG (NULL self/att/nominal), ADCS_ERR_RANGE
 * (att not initialised, a bad nominal model or config).
 */
ADCS_NODISCARD int diode_cal_start(diode_cal_t *self, const diode_cal_config_t *cfg,
                                   const mekf_t *att, const sun_sensor_config_t *nominal);

/*
 * One filter step: gyro propagation over dt_s (when > 0), the magnetometer
 * update (when mag_valid), then one scalar update per lit diode (unless
 * eclipse). Returns ADCS_OK, ADCS_ERR_ARG (NULL, or not started),
 * ADCS_ERR_NONFINITE (a NaN/Inf input: state untouched), ADCS_ERR_RANGE
 * (dt_s < 0 or > the MEKF's max_dt_s). A non-finite covariance after an update
 * marks the filter failed (every later call returns ADCS_ERR_RANGE).
 */
ADCS_NODISCARD int diode_cal_step(diode_cal_t *self, const diode_cal_input_t *in);

/* 0..100: the least-advanced parameter's sigma on a log scale from its
 * initial value to the convergence threshold; 0 when not started. */
uint8_t diode_cal_progress_pct(const diode_cal_t *self);

/* 1 when every parameter sigma is below the configured thresholds, else 0. */
int diode_cal_converged(const diode_cal_t *self);

/*
 * The calibrated diode model (*calibrated = the nominal one with normal_B and
 * scale_uA replaced) and, when att_out != NULL, the attitude filter with the
 * current q, bias and 6x6 covariance. Returns ADCS_OK, ADCS_ERR_ARG (NULL, not
 * started), ADCS_ERR_RANGE (failed, or the result does not pass sun_sensor_init()).
 */
ADCS_NODISCARD int diode_cal_result(const diode_cal_t *self, sun_sensor_config_t *calibrated,
                                    mekf_t *att_out);

/* Diode j's current normal estimate (unit, body) and its 1-sigma [rad] (the
 * larger tilt sigma) and scale 1-sigma. Returns ADCS_OK or ADCS_ERR_ARG. */
ADCS_NODISCARD int diode_cal_diode(const diode_cal_t *self, uint8_t j, float normal_B[3],
                                   float *scale, float *sigma_normal_rad, float *sigma_scale);

/* n of (alpha, eps) as above, and its partial derivatives dn/dalpha, dn/deps
 * (either may be NULL). */
void diode_cal_normal_from_azel(float azimuth_rad, float elevation_rad, float n[3], float dn_daz[3],
                                float dn_del[3]);

/* alpha = atan2(n_y, n_x), eps = asin(n_z) of a unit n (alpha = 0 on the poles). */
void diode_cal_azel_from_normal(const float n[3], float *azimuth_rad, float *elevation_rad);

/*
 * The measurement model of diode j for the reference sun direction sun_N:
 * predicted current h(dx) with the error state dx applied to the current
 * estimate (dx NULL: zero), and, when H != NULL, its Jacobian dh/dx at
 * dx = 0 (DIODE_CAL_N_MAX entries, 6 + 3 n_diodes used). Exposed for the
 * finite-difference test. Returns h, or 0 for a bad j.
 */
float diode_cal_predict(const diode_cal_t *self, uint8_t j, const float sun_N[3], const float *dx,
                        float H[DIODE_CAL_N_MAX]);

/*
 * The same with the albedo term C_j n_j . R(q_BN) albedo_N added (albedo_N: diode j's
 * albedo vector of models/albedo.h in N, held fixed; NULL: none, as diode_cal_predict).
 * The Jacobian is that of the sum with albedo_N fixed; *direct (when not NULL) receives
 * n_j . s_B, the direct term's cosine, for the lit test. Returns h, or 0 for a bad j.
 */
float diode_cal_predict_albedo(const diode_cal_t *self, uint8_t j, const float sun_N[3],
                               const float *albedo_N, const float *dx, float H[DIODE_CAL_N_MAX],
                               float *direct);
/* (The prediction is at 1 AU; diode_cal_step() scales it and H by irradiance_rel.) */

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CALIBRATION_DIODE_CAL_H */
