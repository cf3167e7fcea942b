/*
 * The scalar Kalman measurement update shared by the MEKF
 * (estimation/mekf_mag_update.c) and the photodiode calibration's augmented
 * filter (calibration/diode_cal.c): z = h^T dx + v, var(v) = r, applied in
 * Joseph form P <- (I - k h^T) P (I - k h^T)^T + r k k^T (Bucy & Joseph 1968;
 * Maybeck 1979, vol. 1), evaluated with A = I - k h^T factored so that it
 * costs O(n^2), then symmetrised. Sequential updates accumulate the error
 * estimate in dx (PX4 ECL's measurementUpdate() has the same shape).
 */
#ifndef ADCS_MATH_KALMAN_H
#define ADCS_MATH_KALMAN_H

#include "../adcs_check.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest state the update holds (its scratch vectors are on the stack). */
#define KF_N_MAX 32

/*
 * One scalar update of the n x n covariance P (row-major, row stride `stride` >= n, so an
 * n-state block of a larger array can be updated) with the measurement row h[n], the
 * innovation z (before dx) and its noise variance r; dx[n] is the error estimate so far,
 * updated in place. 1 <= n <= KF_N_MAX.
 * Returns 0; -1 (P and dx untouched) when the innovation variance h^T P h + r is not
 * positive and finite, or n is out of range.
 */
ADCS_NODISCARD int kf_joseph_scalar_update(float *P, int n, int stride, const float *h, float z,
                                           float r, float *dx);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_MATH_KALMAN_H */
