/* trial.h: one drop, from model to result. The public part (dr_trial_run, dr_workspace,
 * dr_observer, dr_result) is droprig/trial.h; here is what needs the internal dr_state. */
#ifndef DR_TRIAL_H
#define DR_TRIAL_H
#include <stdint.h>

#include <droprig/trial.h>

#include "dr_rc.h"
#include "result.h"
#include "sim.h"

/* fill r from a finished state */
void dr_trial_collect(const dr_model *m, const dr_state *s, dr_result *r);

#endif
