/*
 * The on-board orbit normal, for nadir pointing's LVLH frame (docs/control.md,
 * "Nadir pointing"): h ~ r_prev x (r - r_prev) from successive inertial
 * positions, low-pass filtered (first order) and normalised.
 */
#ifndef ADCS_ESTIMATION_ORBIT_NORMAL_H
#define ADCS_ESTIMATION_ORBIT_NORMAL_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Positions older than this are not differenced (the normal keeps its last value). */
#define ORBIT_NORMAL_MAX_GAP_S 120.0f /* [s] */

typedef struct {
    float r_prev_N_m[3];  /* [m] previous inertial position */
    float h_N[3];         /* [-] filtered orbit normal, unit (zero until known) */
    float since_r_prev_s; /* [s] time since r_prev_N_m */
    uint8_t have_r_prev;  /* 1 once r_prev_N_m holds a position */
    uint8_t have_h;       /* 1 once h_N is valid */
    float r_norm_m;       /* [m] last |r| (mean motion for the gain and the LVLH rate) */
} orbit_normal_t;

/*
 * One step of dt_s [s] with the position r_N_m [m] (NULL: none this step).
 * tau_s >= 0 is the filter's time constant (0: no filtering). The first
 * usable pair of positions sets h_N; later ones are blended in with weight
 * 1 - exp(-elapsed / tau_s). A degenerate cross product leaves h_N as it was.
 */
void orbit_normal_update(orbit_normal_t *self, const float *r_N_m, float dt_s, float tau_s);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_ESTIMATION_ORBIT_NORMAL_H */
