/*
 * What adcs_command.c uses of the step's stages (not part of the flight
 * boundary in adcs.h): the mode entry actions and the calibration commands.
 */
#ifndef ADCS_ADCS_INTERNAL_H
#define ADCS_ADCS_INTERNAL_H

#include "adcs.h"
#include "calibration/cal_run.h" /* adcs_cal_command() */
#include "mode/mode_entry.h"     /* adcs_mode_entry() */

#endif /* ADCS_ADCS_INTERNAL_H */
