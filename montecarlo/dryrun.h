/* dryrun.h: the sampled inputs of every trial of a campaign, nothing run
 * (`droprig campaign --dry-run`).
 *
 * CSV, one header line then one row per trial index in order: index, draw, device,
 * cfg_release_height, cfg_controller_mode (the /trials columns of the same names), one
 * p_<key> column per dispersion dimension (the values /trials would hold, %.17g so they
 * read back bit for bit), and valid (1 if the sampled spec passes dr_spec_validate; the
 * campaign would write status 3 for a 0). */
#ifndef DR_DRYRUN_H
#define DR_DRYRUN_H
#include <stdio.h>

#include "campaign.h"

/* writes the table to f; returns the number of trials whose spec does not validate */
int dr_campaign_write_inputs_csv(const dr_campaign *c, FILE *f);

/* `campaign --dry-run`: the table into out through OUT.tmp.PID (fsync, rename, fsync of the
 * folder), a row at a time so memory stays flat however many trials. Refused (DR_BAD_INPUT,
 * err) like a campaign's output: "", a device or FIFO, or existing without force; a killed
 * dry run's temporary is removed. *bad: trials whose spec does not validate. */
dr_rc dr_campaign_dry_run(const dr_campaign *c, const char *out, int force, int *bad, char *err, size_t errlen);

#endif
