/*
 * What the stages after estimation (mode manager, calibrations, controller)
 * read of one step (adcs.c builds it; not part of the flight boundary in
 * adcs.h). Pointers stay valid for the step only.
 */
#ifndef ADCS_ADCS_STAGE_H
#define ADCS_ADCS_STAGE_H

#include <stdint.h>

#include "adcs.h"
#include "models/models.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    float dt_s;                    /* [s] step */
    int gyro_ok;                   /* this step's gyro reading is valid */
    int mag_ok;                    /* this step's (corrected) field reading is valid */
    const float *mag_B_nT;         /* [nT] the field reading, body, calibrated */
    const float *mag_raw_nT;       /* [nT] the same before the calibration (MAG_CAL input) */
    const adcs_models_out_t *mdl;  /* on-board models, NULL without a position */
    const adcs_sensor_packet_t *p; /* this step's packet (diode currents) */
    uint8_t eclipse;               /* 1 in eclipse (photodiodes or model shadow) */
    int rate_ok;                   /* the held gyro sample is usable (not lost) */
    float w_B_rad_s[3];            /* [rad/s] held gyro minus estimated bias (0 if !rate_ok) */
    int field_ok;                  /* b_ctrl_B_nT holds a field */
    float b_ctrl_B_nT[3];          /* [nT] field for control: reading, else model at estimate */
} adcs_stage_in_t;

#ifdef __cplusplus
}
#endif

#endif /* ADCS_ADCS_STAGE_H */
