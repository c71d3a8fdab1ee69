/* render_campaign.c: campaign lookups around the film library (src/film/). */
#define _POSIX_C_SOURCE 200809L
#include "render_campaign.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "campaign.h"
#include "cli.h"

int dr_cli_load_campaign_trial(const char *h5, unsigned long long trial, dr_spec *spec, unsigned long long *seed,
                               unsigned long long *stream, char *err, size_t errlen) {
  if (access(h5, R_OK) != 0) {
    snprintf(err, errlen, "%s: cannot read: %s", h5, strerror(errno));
    return DR_EXIT_USAGE;
  }
  char cerr[2048];
  dr_campaign *camp = NULL;
  if (dr_campaign_load_stored(h5, &camp, cerr, sizeof cerr) != 0) {
    snprintf(err, errlen, "%s", cerr);
    return DR_EXIT_USAGE;
  }
  int rc = 0;
  if (trial >= (unsigned long long)camp->n_trials) {
    snprintf(err, errlen, "%s: --trial %llu is out of range (the campaign has trials 0..%d)", h5, trial,
             camp->n_trials - 1);
    rc = DR_EXIT_USAGE;
  } else if (dr_campaign_trial_spec(camp, (int)trial, spec, NULL, cerr, sizeof cerr) != 0) {
    snprintf(err, errlen, "%s: %s", h5, cerr);
    rc = DR_EXIT_USAGE;
  } else {
    *seed = camp->seed;
    if (stream) *stream = (unsigned long long)dr_campaign_local_index(camp, (int)trial, NULL);
  }
  dr_campaign_free(camp);
  return rc;
}

int dr_cli_render_campaign_trial(const char *h5, int trial, const dr_render_trial_opts *o, dr_render_trial_info *info,
                                 dr_spec *spec, char *err, size_t errlen) {
  dr_spec local;
  unsigned long long seed = 0, stream = 0;
  if (!spec) spec = &local;
  memset(info, 0, sizeof *info);
  info->contact_frame = -1;
  if (trial < 0) {
    snprintf(err, errlen, "%s: trial %d is out of range", h5, trial);
    return DR_EXIT_USAGE;
  }
  int rc = dr_cli_load_campaign_trial(h5, (unsigned long long)trial, spec, &seed, &stream, err, errlen);
  if (rc) return rc;
  char src[1200];
  snprintf(src, sizeof src, "%s trial %d", h5, trial);
  return dr_render_trial(spec, seed, stream, src, o, info, err, errlen);
}
