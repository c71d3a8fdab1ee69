/* droprig/errors.h: what a droprig library call and a droprig run can end with.
 *
 * Public header (include/droprig/, C11, standard headers only). Two kinds of code, never mixed:
 *
 * dr_rc, the return code. A function that can fail on bad input or at run time returns a
 * dr_rc and writes its message (naming file:line, key, value, range and unit) into the
 * caller's err buffer:
 *   DR_OK           done
 *   DR_FAIL         failure while running (I/O, HDF5, renderer, out of memory); partial
 *                   output may have been removed, the input was fine
 *   DR_BAD_INPUT    bad configuration, option or input file; nothing was written
 *   DR_INTERRUPTED  a campaign stopped on SIGINT (journal synced, checkpoint written)
 *   DR_TERMINATED   the same on SIGTERM
 * The values equal the exit status of the droprig command (0, 1, 2, 128 + signal): the CLI
 * turns a dr_rc into its exit status in one place (dr_cli_exit, src/cli/cli.h). Bugs are not
 * return codes: they are DR_ASSERT (src/dr_assert.h, internal). Older module names for the
 * same values live in the internal headers: DR_CAMPAIGN_* (montecarlo/campaign.h),
 * DR_REPORT_OK/FAIL/BAD_INPUT (analysis/report.h), DR_FILM_* (src/film/render_trial.h),
 * DR_EXIT_* (src/cli/cli.h).
 *
 * DR_STATUS_*, the trial status. Data, not a return code: how a simulated drop ended. It is
 * the result field `status` (droprig/trial.h), the HDF5 /trials column of that name and what
 * the report counts; a trial that ends in DR_STATUS_NAN is a valid result of a successful run
 * (dr_trial_run returned DR_OK). */
#ifndef DROPRIG_ERRORS_H
#define DROPRIG_ERRORS_H

typedef enum dr_rc {
  DR_OK = 0,
  DR_FAIL = 1,
  DR_BAD_INPUT = 2,
  DR_INTERRUPTED = 130, /* 128 + SIGINT */
  DR_TERMINATED = 143   /* 128 + SIGTERM */
} dr_rc;

/* how a trial ended (result field `status`; names in dr_status_names, droprig/trial.h):
 * ok; nan: numerical blow-up, the run stopped; no_contact: never touched the ground within
 * sim.duration; error: the trial's spec or model could not be set up (campaign rows) */
enum { DR_STATUS_OK = 0, DR_STATUS_NAN = 1, DR_STATUS_NO_CONTACT = 2, DR_STATUS_ERROR = 3 };

#endif
