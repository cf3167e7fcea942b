/*
 * adcs_models_eval: the on-board models assembled for the estimator (models.h).
 * GPS position ITRF -> GCRF with frames.c, IGRF field in ITRF rotated to GCRF, the
 * geocentric Sun of sun.c corrected for the satellite's parallax, and a cylindrical
 * Earth shadow. docs/onboard-models.md has the equations and error budget.
 */
#include "models.h"

#include <math.h>
#include <stddef.h>

#include "adcs/status.h"
#include "frames.h"
#include "igrf.h"
#include "igrf_coeffs.h"
#include "sun.h"
#include "../math/constants.h"

/* Shadow cylinder radius [m]: the WGS84 equatorial radius. Where the shadow boundary
 * crosses the polar regions the cylinder is up to 21 km too wide; the cylinder also has
 * no penumbra (about 8 s of a LEO eclipse entry or exit). */
#define MODELS_SHADOW_R_M ADCS_EARTH_RADIUS_EQ_M

int adcs_models_eval(uint64_t t_us, const float r_E_m[3], adcs_models_out_t *out)
{
    adcs_models_out_t o;
    adcs_tt_t tt;
    float b_E[3], s_N[3], d[3], r2, s2, s_dot_r_over_s, dist;
    int k, st;

    if (out == NULL) {
        return ADCS_ERR_ARG;
    }
    st = adcs_igrf_check_domain(t_us, r_E_m);
    if (st != ADCS_OK) {
        return st;
    }
    /* inside the IGRF window every step below is inside its own domain; the checks stay
     * so that a change of window cannot produce unchecked output */
    st = adcs_time_tt(t_us, &tt);
    if (st == ADCS_OK) {
        st = adcs_dcm_EN(t_us, o.dcm_EN);
    }
    if (st == ADCS_OK) {
        st = adcs_igrf_field_E(t_us, r_E_m, b_E);
    }
    if (st == ADCS_OK) {
        st = adcs_sun_N(&tt, s_N);
    }
    if (st != ADCS_OK) {
        return st;
    }
    adcs_mat3_tmulv(o.dcm_EN, r_E_m, o.r_N_m);
    adcs_mat3_tmulv(o.dcm_EN, b_E, o.b_N_nT);

    /* satellite-to-Sun: the parallax |r|/|s| is 4.7e-5 rad (0.003 deg) at 7000 km and
     * 6.7e-4 rad (0.04 deg) at 1e8 m, so it is kept. In float32 the difference of a
     * 1.5e11 m and a 7e6 m vector loses 8 km, 5e-8 rad of direction. */
    for (k = 0; k < 3; k++) {
        d[k] = s_N[k] - o.r_N_m[k];
    }
    dist = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (k = 0; k < 3; k++) {
        o.sun_N[k] = d[k] / dist;
    }
    o.sun_dist_m = dist;

    /* cylindrical shadow (Montenbruck & Gill 2000, sec. 3.4.2, eclipse conditions): behind the
     * Earth along the Sun line and within one Earth radius of that line */
    r2 = r_E_m[0] * r_E_m[0] + r_E_m[1] * r_E_m[1] + r_E_m[2] * r_E_m[2];
    s2 = s_N[0] * s_N[0] + s_N[1] * s_N[1] + s_N[2] * s_N[2];
    s_dot_r_over_s = (s_N[0] * o.r_N_m[0] + s_N[1] * o.r_N_m[1] + s_N[2] * o.r_N_m[2]) / sqrtf(s2);
    o.in_shadow = (uint8_t)(s_dot_r_over_s < 0.0f && r2 - s_dot_r_over_s * s_dot_r_over_s <
                                                         MODELS_SHADOW_R_M * MODELS_SHADOW_R_M);
    *out = o;
    return ADCS_OK;
}
