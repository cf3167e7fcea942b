/*
 * B-dot detumbling: m = -(k / |B|^2) dB/dt, from the magnetometer alone
 * (Stickler & Alfriend 1976, JSR 13(5); normalised by |B|^2 as in
 * Avanzini & Giulietti 2012, so that the same gain k [N m s] as B-cross
 * applies: for a fast tumble dB_B/dt ~ -omega x B_B, and then
 * m = (k / |B|^2) omega x B = B-cross, bcross.h).
 *
 * The field derivative is the finite difference of successive valid field
 * samples (taken with the coils off, docs/control.md "Duty cycling"), passed
 * through a first-order low-pass filter with time constant tau_s:
 *   d_k = a d_{k-1} + (1 - a) (B_k - B_{k-1}) / h,  a = exp(-h / tau_s),
 * h the time between the two samples. Invalid samples (coils on, NaN,
 * saturated) are skipped: h grows; beyond max_gap_s the filter restarts.
 */
#ifndef ADCS_CONTROL_BDOT_H
#define ADCS_CONTROL_BDOT_H

#include "../adcs_check.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    float gain_Nms;     /* [N m s] k; see bcross_gain_avanzini() */
    float tau_filter_s; /* [s] derivative low-pass time constant, >= 0 (0: no filter) */
    float max_gap_s;    /* [s] longest gap between samples before the filter restarts */
    float m_max_Am2[3]; /* [A m^2] per-axis dipole limit, > 0 */
} bdot_config_t;

typedef struct {
    bdot_config_t cfg;
    float b_prev_nT[3]; /* [nT] last valid field sample, body frame */
    float dbdt_nT_s[3]; /* [nT/s] filtered field derivative, body frame */
    float since_prev_s; /* [s] time since b_prev_nT was taken */
    uint8_t have_prev;  /* 1 once a sample is held */
    uint8_t have_deriv; /* 1 once dbdt_nT_s holds a derivative */
    uint8_t saturated;  /* 1 if the last command was scaled down */
} bdot_t;

/*
 * Copy and check cfg (gain >= 0, tau >= 0, max_gap > 0, limits > 0, all
 * finite) and clear the filter. Returns ADCS_OK, ADCS_ERR_ARG (NULL),
 * ADCS_ERR_RANGE (bad config; *self untouched).
 */
ADCS_NODISCARD int bdot_init(bdot_t *self, const bdot_config_t *cfg);

/* Forget the held sample and the derivative (e.g. when detumbling restarts). */
void bdot_reset(bdot_t *self);

/*
 * One control step dt_s [s] after the previous one. b_B_nT is this step's
 * field reading (NULL when there is no usable reading: coils on, invalid,
 * NaN). Writes the saturated dipole command to m_out_Am2 (zero until a
 * derivative exists). Returns ADCS_OK, ADCS_ERR_ARG (NULL self/m_out),
 * ADCS_ERR_RANGE (dt_s negative or non-finite; m_out zeroed).
 */
ADCS_NODISCARD int bdot_step(bdot_t *self, const float *b_B_nT, float dt_s, float m_out_Am2[3]);

#ifdef __cplusplus
}
#endif

#endif /* ADCS_CONTROL_BDOT_H */
