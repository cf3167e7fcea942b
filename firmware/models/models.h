/*
 * On-board models: the reference vectors the estimator compares its
 * measurements with. Inexpensive float32 versions of the simulator's models
 * (IGRF, Earth rotation, Sun position); their errors against the simulator's
 * full models are stated in docs/onboard-models.md.
 */
#ifndef ADCS_MODELS_MODELS_H
#define ADCS_MODELS_MODELS_H

#include "../adcs_check.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Everything the estimator needs at one instant, all in N = GCRF unless named. */
typedef struct {
    float b_N_nT[3];   /* [nT] geomagnetic field at the satellite, inertial frame */
    float sun_N[3];    /* [-] unit vector from the satellite towards the Sun, inertial */
    float r_N_m[3];    /* [m] satellite position, inertial */
    float dcm_EN[9];   /* [-] row-major rotation taking inertial vectors into Earth-fixed */
    float sun_dist_m;  /* [m] satellite-to-Sun distance */
    uint8_t in_shadow; /* 1 when the cylindrical Earth shadow covers the satellite */
} adcs_models_out_t;

/*
 * Evaluate the on-board models at time t_us (UTC, microseconds since
 * 1970-01-01T00:00:00Z, as in the sensor packet) for the Earth-fixed (ITRF)
 * position r_E_m (from the GPS field of the sensor packet).
 * Needs: out != NULL, r_E_m finite with |r| between 6.0e6 and 1.0e8 m, and a
 * time within the on-board IGRF's validity (ADCS_IGRF_EPOCH_US to
 * ADCS_IGRF_END_US in igrf_coeffs.h: 2025-01-01T00:00:00Z to
 * 2030-01-01T00:00:00Z, both included).
 * Returns ADCS_OK and fills *out; ADCS_ERR_ARG for NULL pointers,
 * ADCS_ERR_NONFINITE for a NaN or infinite coordinate of r_E_m,
 * ADCS_ERR_RANGE for a position or time outside the models' domain (then *out
 * is left unchanged).
 */
ADCS_NODISCARD int adcs_models_eval(uint64_t t_us, const float r_E_m[3], adcs_models_out_t *out);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_MODELS_MODELS_H */
