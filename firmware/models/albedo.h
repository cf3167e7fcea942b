/*
 * On-board Earth albedo on the photodiodes: the Earth as a uniform Lambertian sphere of
 * reflectivity rho (the uniform case of Bhanderi's cell model, Bhanderi 2005, PhD thesis,
 * Aalborg University; the simulator's model in docs/models/albedo.md), integrated over
 * the part of the visible spherical cap that is sunlit with a small fixed Gauss-Legendre
 * quadrature. docs/estimator.md, "Earth albedo on board", gives the equations, the
 * accuracy against the simulator's full-grid model and the cost.
 *
 * With gamma the angle at the Earth's centre between the sub-satellite point and a
 * surface point p = R n_c, x = cos(gamma), phi the azimuth about r measured from the
 * Sun's projection, the albedo irradiance on a flat diode of unit normal n, relative to
 * the direct solar irradiance at the spacecraft, is
 *     a(n) = (rho / pi) R^2 Int_{R/|r|}^1 dx Int_{lit arc} dphi
 *            cos(theta_in) cos(theta_out) max(0, n . u) / d^2,
 * cos(theta_in) = n_c . s, cos(theta_out) = (|r| x - R) / d, d = |p - r|,
 * u = (p - r) / d: the continuous form of the cell sum E_c = rho E A_c cos(theta_in)
 * cos(theta_out) / (pi d^2) (Bhanderi 2005, ch. 3). The lit arc of each ring,
 * |phi| < phi_t with cos(phi_t) = -x (r^ . s) / (sqrt(1 - x^2) |s_perp|), is integrated
 * on its own so that the terminator is a limit of integration, not a kink inside it.
 *
 * The function returns per diode the albedo vector A_j = sum_k w_k u_k over the
 * quadrature nodes in front of the diode (n_j . u_k > 0), so that a_j = n_j . A_j, and
 * the derivative of a_j with respect to the normal or the attitude is that of n_j . A_j
 * with A_j held fixed (what diode_cal.c uses for its Jacobian).
 *
 * Portable C99, float32, no heap, no state; every vector in one frame of the caller's
 * choice (the sphere is uniform, so the Earth's rotation does not enter).
 */
#ifndef ADCS_MODELS_ALBEDO_H
#define ADCS_MODELS_ALBEDO_H

#include "../adcs_check.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ADCS_ALBEDO_MAX_ORDER 8  /* Gauss-Legendre orders tabulated: 1..8 */
#define ADCS_ALBEDO_MAX_DIODES 8 /* the sensor packet's diode_current_uA[8] */
#define ADCS_ALBEDO_RHO_MAX 1.5f /* [-] largest reflectivity accepted (TOMS reaches 1.07) */

/* Model settings; adcs_albedo_config_default() fills every field. */
typedef struct {
    float rho;            /* [-] uniform Lambertian reflectivity, 0 .. ADCS_ALBEDO_RHO_MAX */
    float earth_radius_m; /* [m] sphere radius (the simulator's 6371.01 km) */
    uint8_t rings;        /* [-] Gauss-Legendre nodes in x = cos(gamma), 1..8 */
    uint8_t sectors;      /* [-] Gauss-Legendre nodes across each ring's lit arc, 1..8 */
} adcs_albedo_config_t;

/* Defaults: rho 0.4, R 6371.01 km, 4 rings x 8 sectors (docs/estimator.md). cfg != NULL. */
void adcs_albedo_config_default(adcs_albedo_config_t *cfg);

/* 1 if every field of cfg is in its documented range (above), else 0. cfg != NULL. */
int adcs_albedo_config_ok(const adcs_albedo_config_t *cfg);

/*
 * Albedo vectors of n_diodes flat diodes with unit normals normals[j] for a spacecraft at
 * r_m (from the Earth's centre) and the Sun along sun (any non-zero length; from the
 * Earth's centre or the spacecraft, the difference is below 5e-5 rad), all in one frame.
 * A[j] = sum over the nodes in front of diode j of w_k u_k; a_j = normals[j] . A[j] is
 * the albedo irradiance relative to the direct one (current C_j k a_j in the diode model
 * of sun_sensor.h). A[j] is zero when no lit Earth is in front of diode j.
 * Returns ADCS_OK; ADCS_ERR_ARG for NULL pointers or n_diodes > ADCS_ALBEDO_MAX_DIODES;
 * ADCS_ERR_NONFINITE for a NaN/Inf input; ADCS_ERR_RANGE for a bad configuration, a zero
 * sun vector or |r| not in (R, 1e8 m). On an error A is zeroed (when not NULL).
 */
ADCS_NODISCARD int adcs_albedo_vectors(const adcs_albedo_config_t *cfg, const float r_m[3],
                                       const float sun[3], const float normals[][3],
                                       uint8_t n_diodes, float A[][3]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_MODELS_ALBEDO_H */
