/* result.h: internal name of the result part of the public droprig/trial.h (DR_RESULT_FIELDS,
 * dr_result and its field table, JSON). */
#ifndef DR_RESULT_H
#define DR_RESULT_H
#include <droprig/trial.h>

#include "rig.h"
#include "sim.h" /* DR_STATUS_* (droprig/errors.h) and dr_state, which users of this header had from here */

#endif
