/*
 * Low-precision Sun position (Astronomical Almanac, sec. C5 "Low precision formulas
 * for the Sun", about 0.01 deg 1950-2050), rotated from the mean equator and equinox
 * of date into GCRF with the IAU 2006 precession of frames.h. Measured error
 * against DE421 is in docs/onboard-models.md.
 */
#ifndef ADCS_MODELS_SUN_H
#define ADCS_MODELS_SUN_H

#include "../math/constants.h"
#include "frames.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ADCS_AU_M, the astronomical unit, is in math/constants.h. */

/*
 * Geocentric position of the Sun in GCRF [m] at the TT instant tt (from adcs_time_tt):
 * apparent direction (the formula's mean longitude includes the annual aberration),
 * geometric distance.
 * Returns ADCS_OK; ADCS_ERR_ARG for a NULL pointer; ADCS_ERR_RANGE when tt is
 * outside 2017-2050 (day outside [6209, 18262]).
 */
int adcs_sun_N(const adcs_tt_t *tt, float s_N_m[3]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_MODELS_SUN_H */
