/*
 * Physical and mathematical constants of the flight code, float32, each
 * defined once (SI units; the name carries any other unit).
 */
#ifndef ADCS_MATH_CONSTANTS_H
#define ADCS_MATH_CONSTANTS_H

/* pi and 2 pi, float32 (both round to the nearest float of the exact value). */
#define ADCS_PI_F 3.14159265358979f
#define ADCS_TWO_PI_F 6.28318530717959f

/* [rad/deg] pi / 180; the nearest float32, 0x1.1df46ap-6. */
#define ADCS_RAD_PER_DEG 0.01745329252f

/* [m] astronomical unit (IAU 2012 Resolution B2). */
#define ADCS_AU_M 1.495978707e11f

/* [m^3/s^2] Earth's gravitational parameter GM (EGM96 / EIGEN value). */
#define ADCS_GM_EARTH_M3_S2 3.986004415e14f

/* [m] WGS84 equatorial radius of the Earth. */
#define ADCS_EARTH_RADIUS_EQ_M 6378137.0f

/* [W/m^2] mean total solar irradiance at 1 AU, the AM0 photodiode reference
 * (Kopp & Lean 2011, 1360.8 +- 0.5 W/m^2). */
#define ADCS_SOLAR_IRRADIANCE_AM0_W_M2 1360.8f

/* The values above are written for IEEE-754 binary32 floats (compile-time check). */
typedef char adcs_constants_need_float32[(sizeof(float) == 4u) ? 1 : -1];

#endif /* ADCS_MATH_CONSTANTS_H */
