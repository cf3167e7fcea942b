/*
 * On-board time scales and the inertial (N = GCRF) to Earth-fixed (E = ITRF)
 * rotation in float32: Earth rotation angle (IERS 2010 eq. 5.15) in 64-bit
 * fixed point, IAU 2006 precession angles, the leading terms of the IAU 2000B
 * nutation series and the equation of the origins; zero polar motion and
 * UT1 = UTC. Equations, float32 budget and measured error against the full
 * IAU 2006/2000A rotation (ERFA c2t06a) are in docs/onboard-models.md.
 */
#ifndef ADCS_MODELS_FRAMES_H
#define ADCS_MODELS_FRAMES_H

#include "../adcs_check.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* TAI - UTC [s]: 37 s since 2017-01-01 (IERS Bulletin C); valid until the next leap
 * second, which IERS announces six months ahead. A second of error here moves the
 * precession, nutation and Sun by < 0.04 arcsec (the Earth rotation uses UTC). */
#define ADCS_TAI_UTC_S 37
/* TT - UTC [us] = TAI - UTC + 32.184 s. */
#define ADCS_TT_UTC_US (ADCS_TAI_UTC_S * 1000000ll + 32184000ll)
/* J2000.0 as a POSIX time: 2000-01-01T12:00:00 [us since 1970]. */
#define ADCS_J2000_POSIX_US 946728000000000ll
/* Domain of the time functions [us since 1970, UTC]: 2017-01-01 (the leap second
 * constant) to 2050-01-01 (the truncated series). */
#define ADCS_FRAMES_T_MIN_US 1483228800000000ull
#define ADCS_FRAMES_T_MAX_US 2524608000000000ull

/* An instant in TT split so float32 keeps its precision. */
typedef struct {
    int32_t day;      /* [d] whole days since J2000.0 TT (2000-01-01T12:00:00 TT) */
    float sec_of_day; /* [s] TT seconds into that day, [0, 86400) */
    float t_cy;       /* [cy] Julian centuries of TT since J2000.0 */
} adcs_tt_t;

/*
 * Split the UTC instant t_us (us since 1970) into TT day, seconds and centuries.
 * Returns ADCS_OK; ADCS_ERR_ARG if tt is NULL; ADCS_ERR_RANGE outside
 * [ADCS_FRAMES_T_MIN_US, ADCS_FRAMES_T_MAX_US] (tt left unchanged).
 */
ADCS_NODISCARD int adcs_time_tt(uint64_t t_us, adcs_tt_t *tt);

/* Earth rotation angle (IERS 2010 eq. 5.15) at UTC t_us with UT1 = UTC, in units of
 * 2^-64 turn (wraps exactly once per turn); defined for every t_us. */
uint64_t adcs_era_q64(uint64_t t_us);

/* The same angle in radians, [0, 2 pi). */
float adcs_era_rad(uint64_t t_us);

/* Mean obliquity of the ecliptic [rad] (IAU 2006, IERS 2010 eq. 5.40, linear term). */
float adcs_mean_obliquity(float t_cy);

/* Precession matrix P (row-major) taking GCRF vectors into the mean equator and equinox
 * of date: P = R3(-z_A) R2(theta_A) R3(-zeta_A), IAU 2006 angles (IERS 2010 eq. 5.40). */
void adcs_precession_dcm(float t_cy, float p[9]);

/* Nutation in longitude and obliquity [rad]: the nine largest terms of IAU 2000B
 * (McCarthy & Luzum 2003, table 1). */
void adcs_nutation(float t_cy, float *dpsi_rad, float *deps_rad);

/*
 * Rotation taking GCRF vectors into ITRF at UTC t_us, row-major (v_E = dcm_EN v_N):
 * dcm_EN = R3(GST) N P, zero polar motion, UT1 = UTC.
 * Returns ADCS_OK; ADCS_ERR_ARG if dcm_EN is NULL; ADCS_ERR_RANGE outside
 * [ADCS_FRAMES_T_MIN_US, ADCS_FRAMES_T_MAX_US] (dcm_EN left unchanged).
 */
int adcs_dcm_EN(uint64_t t_us, float dcm_EN[9]);

/* out = m v and out = m^T v for a row-major 3x3 m; out must not alias v. */
void adcs_mat3_mulv(const float m[9], const float v[3], float out[3]);
void adcs_mat3_tmulv(const float m[9], const float v[3], float out[3]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_MODELS_FRAMES_H */
