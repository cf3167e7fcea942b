/*
 * Sun direction from photodiode currents, with eclipse detection.
 *
 * Model: I_j = C_j max(0, n_j . s) + noise, with n_j the unit normal of
 * diode j in the body frame, C_j its scale (current at normal incidence and
 * 1 AU, same unit as the currents) and s the body-frame sun vector scaled by
 * the irradiance relative to 1 AU. For the lit diodes y_j = I_j / C_j is
 * linear in s, so s is the linear least-squares solution
 * (N^T N) s = N^T y over the lit rows (e.g. Springmann & Cutler 2014 for
 * the same coarse-sun-sensor model), then normalised.
 */
#ifndef ADCS_ESTIMATION_SUN_SENSOR_H
#define ADCS_ESTIMATION_SUN_SENSOR_H

#include "../adcs_check.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SUN_SENSOR_MAX_DIODES 8 /* the sensor packet carries diode_current_uA[8] */

/* Calibration and thresholds; sun_sensor_config_default() fills every field. */
typedef struct {
    uint8_t n_diodes;                         /* [-] diodes fitted, 1..SUN_SENSOR_MAX_DIODES */
    float normal_B[SUN_SENSOR_MAX_DIODES][3]; /* [-] unit normal of each diode, body frame */
    float scale_uA[SUN_SENSOR_MAX_DIODES];    /* [uA] C_j: current at normal incidence, 1 AU */
    float lit_threshold;   /* [-] y_j = I_j/C_j above which diode j is used (lit) */
    float eclipse_enter;   /* [-] total sum of max(0, y_j) below which eclipse is declared */
    float eclipse_exit;    /* [-] total above which eclipse ends; > eclipse_enter */
    float max_condition;   /* [-] largest accepted condition number of N^T N */
    float max_residual;    /* [-] largest accepted rms residual of y_j over the lit diodes */
    float noise_rel;       /* [-] 1-sigma current noise as a fraction of C_j */
    float sigma_floor_rad; /* [rad] direction error floor (calibration, albedo), in quadrature */
} sun_sensor_config_t;

/* Persistent state: the calibration and the eclipse hysteresis. */
typedef struct {
    sun_sensor_config_t cfg;
    uint8_t eclipse; /* 1 while eclipse is declared */
} sun_sensor_t;

typedef enum {
    SUN_QUALITY_INVALID = 0, /* no direction: eclipse, fewer than 2 lit diodes */
    SUN_QUALITY_LOW = 1,     /* a direction, but under-determined or poorly conditioned */
    SUN_QUALITY_GOOD = 2     /* >= 3 well-spread lit diodes: usable by the estimator */
} sun_quality_t;

typedef struct {
    float sun_B[3];        /* [-] unit sun direction, body frame (zero when INVALID) */
    float s_B[3];          /* [-] unnormalised solution: irradiance relative to 1 AU */
    float sigma_rad;       /* [rad] 1-sigma direction error (when GOOD) */
    float total;           /* [-] sum of max(0, y_j) over the valid diodes */
    float condition;       /* [-] condition number of N^T N (0 when fewer than 3 lit) */
    float residual_rms;    /* [-] rms of y_j - n_j.s over the lit diodes */
    uint8_t n_lit;         /* [-] diodes used */
    uint8_t lit_mask;      /* [-] bit j: diode j used */
    uint8_t n_valid;       /* [-] diodes with a finite reading */
    uint8_t n_nonfinite;   /* [-] readings rejected as NaN/Inf this call */
    uint8_t eclipse;       /* 1 while eclipse is declared */
    sun_quality_t quality; /* see sun_quality_t */
} sun_sensor_result_t;

/*
 * Defaults: the six PyCubed faces +X, -X, +Y, -Y, +Z, -Z (diodes 0..5), C_j = 1,
 * lit_threshold 0.05 (87 deg incidence), eclipse below 0.3 and back above 0.5
 * (a lit cube face set sums to >= 1 for any sun direction), condition <= 100,
 * rms residual <= 0.05, noise 1 % of C_j, floor 0.5 deg. cfg != NULL.
 */
void sun_sensor_config_default(sun_sensor_config_t *cfg);

/*
 * Copy and check the calibration: 1 <= n_diodes <= SUN_SENSOR_MAX_DIODES, unit
 * normals (renormalised; zero-length rejected), C_j > 0, thresholds finite,
 * 0 <= eclipse_enter < eclipse_exit, max_condition >= 1. Not eclipsed.
 * Returns ADCS_OK, ADCS_ERR_ARG (NULL), ADCS_ERR_RANGE (bad calibration).
 */
ADCS_NODISCARD int sun_sensor_init(sun_sensor_t *s, const sun_sensor_config_t *cfg);

/*
 * One solution from n currents (current_uA[j] used when j < n, j < n_diodes
 * and bit j of valid_mask is set). NaN/Inf readings are skipped and counted.
 * Updates the eclipse hysteresis (unchanged when no reading is valid).
 * Returns ADCS_OK (see res->quality), ADCS_ERR_ARG for NULL pointers.
 */
ADCS_NODISCARD int sun_sensor_solve(sun_sensor_t *s, const float *current_uA, uint8_t n,
                                    uint8_t valid_mask, sun_sensor_result_t *res);

/*
 * The same with an extra 1-sigma per reading, extra_sigma_rel[j] as a fraction of C_j
 * (e.g. the error of a modelled albedo that was subtracted from the currents; NULL: none):
 * the direction sigma uses sqrt(noise_rel^2 + e^2), e the largest extra sigma of the lit
 * diodes, in place of noise_rel.
 */
ADCS_NODISCARD int sun_sensor_solve_sigma(sun_sensor_t *s, const float *current_uA, uint8_t n,
                                          uint8_t valid_mask, const float *extra_sigma_rel,
                                          sun_sensor_result_t *res);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_ESTIMATION_SUN_SENSOR_H */
