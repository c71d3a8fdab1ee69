/* floor.h: the numerical floor of a campaign's outcomes (`droprig campaign --floor`, issue 27).
 * The campaign's trials are run again with sim.dt halved (the impact sub-step dt /
 * sim.contact_substeps halves with it), and per outcome and device group the trials whose
 * outcome differs between the two runs are counted: how many outcomes the time step alone
 * decides. A paired device effect is resolved only when it moves more trials than that
 * (report section 2.2).
 *
 * /summary/floor, one row per (outcome, device): outcome (DR_FLOOR_*), device (0 off, 1 on;
 * 0 for an unpaired campaign), n (trials ok in both runs; tipped_over: that came to rest in
 * both, tipped_over >= 0), flips (of them, outcome differs),
 * rate (flips / n, NaN when n = 0). Attributes: dt, dt_floor (s), contact_substeps,
 * outcomes ("0 retained, 1 tipped_over, 2 arms_over_allowable"). */
#ifndef DR_FLOOR_H
#define DR_FLOOR_H
#include <stddef.h>

#include "campaign.h"

#define DR_FLOOR_OUTCOMES(X)                                                 \
  X(RETAINED, "retained", "retained")                                       \
  X(TIPPED, "tipped_over", "tipped_over")                                   \
  X(ARMS, "arms_over_allowable", "loads_arms_damaged") /* > 0: an arm over allowable */

enum {
#define DR_FLOOR_ENUM(id, name, col) DR_FLOOR_##id,
  DR_FLOOR_OUTCOMES(DR_FLOOR_ENUM)
#undef DR_FLOOR_ENUM
  DR_FLOOR_N
};

typedef struct dr_floor {
  double dt, dt_floor;          /* s: the campaign's sim.dt and the rerun's */
  int n[DR_FLOOR_N][2];         /* trials ok in both runs, per outcome and device */
  int flips[DR_FLOOR_N][2];     /* of them, outcome differs */
  int paired;                   /* device groups 0 and 1 (else all in 0) */
} dr_floor;

/* outcome name of DR_FLOOR_* k ("tipped_over") */
const char *dr_floor_outcome_name(int k);

/* counts the flips between the /trials tables of path (the campaign) and floor_path (the
 * rerun at dt / 2) by trial index; DR_OK or DR_FAIL / DR_BAD_INPUT with err */
dr_rc dr_floor_count(const char *path, const char *floor_path, dr_floor *f, char *err, size_t errlen);

/* reruns campaign c (loaded anew by the caller: its base sim.dt is halved here) with the run
 * options o into PATH.floor.h5 beside o->out_path, counts the flips and writes /summary/floor
 * into o->out_path (a copy renamed into place, so a kill leaves the old or the new file);
 * the rerun's file is removed. Returns a DR_CAMPAIGN_* code (DR_CAMPAIGN_OK) with err. */
dr_rc dr_floor_run(dr_campaign *c, const dr_campaign_run_opts *o, dr_floor *f, char *err, size_t errlen);

#endif
