/* result.h: internal name of the result part of the public droprig/trial.h (DR_RESULT_FIELDS,
 * dr_result and its field table, JSON); here what needs the internal JSON writer. */
#ifndef DR_RESULT_H
#define DR_RESULT_H
#include <droprig/trial.h>

#include "rig.h"
#include "sim.h" /* DR_STATUS_* (droprig/errors.h) and dr_state, which users of this header had from here */

struct dr_json;
/* the result's members into the object open in j (src/json.h), to add members of one's own */
void dr_result_write_json_members(const dr_result *r, struct dr_json *j);

#endif
