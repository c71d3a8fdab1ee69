/* droprig/droprig.h: the droprig library's public API in one include.
 *
 * Public headers (include/droprig/, installed under <prefix>/include/droprig/; C11, standard
 * headers only, no Bullet or HDF5 type):
 *   errors.h    dr_rc (the return code, equal to the CLI's exit status) and DR_STATUS_*
 *   spec.h      the configuration key table and dr_spec (range, unit, doc per key)
 *   model.h     a config file to a validated dr_spec (dr_config_load_spec), dr_model_build
 *   trial.h     dr_trial_run: one drop, model + (seed, index) -> dr_result, and the result
 *               field list DR_RESULT_FIELDS
 *   campaign.h  dr_campaign_load / _execute (run, resume) / _merge and their options
 * Everything else (the headers in src/, src/physics/, montecarlo/, analysis/) is internal
 * and may change. Link: droprig_mc and droprig_core (CMake targets), plus their libraries. */
#ifndef DROPRIG_DROPRIG_H
#define DROPRIG_DROPRIG_H

#include "campaign.h"
#include "errors.h"
#include "model.h"
#include "spec.h"
#include "trial.h"

#ifdef __cplusplus
extern "C" {
#endif

/* the library version, "MAJOR.MINOR.PATCH" (the project version in CMakeLists.txt) */
const char *dr_version(void);

#ifdef __cplusplus
}
#endif
#endif
