/* render_campaign.h: the CLI's side of the film library (src/film/render_trial.h): a
 * campaign file's trial looked up (scenario, seed) before dr_render_trial. The film library's
 * DR_FILM_* codes are dr_rc values (src/dr_rc.h), returned as they are. */
#ifndef DR_RENDER_CAMPAIGN_H
#define DR_RENDER_CAMPAIGN_H
#include <stddef.h>

#include <droprig/spec.h>

#include "render_trial.h"

/* trial `trial` of a campaign file as `droprig campaign` ran it: the stored base scenario
   (config_resolved), that trial's dispersions (and device half when paired) and the campaign
   seed (*seed) and the index of its random streams (*stream, may be NULL: the trial index, or
   for a sweep's file its index within the design point). DR_OK, or DR_BAD_INPUT with err. */
int dr_cli_load_campaign_trial(const char *h5, unsigned long long trial, dr_spec *spec, unsigned long long *seed,
                               unsigned long long *stream, char *err, size_t errlen);

/* dr_cli_load_campaign_trial + dr_render_trial: renders trial `trial` of campaign file h5.
   spec (may be NULL) receives the trial's scenario. Returns a dr_rc (info filled as by
   dr_render_trial). */
int dr_cli_render_campaign_trial(const char *h5, int trial, const dr_render_trial_opts *o, dr_render_trial_info *info,
                                 dr_spec *spec, char *err, size_t errlen);

#endif
