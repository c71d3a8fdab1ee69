/* dryrun.c: the sampled inputs table of a campaign (see dryrun.h). */
#define _POSIX_C_SOURCE 200809L
#include "dryrun.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fsutil.h"

int dr_campaign_write_inputs_csv(const dr_campaign *c, FILE *f) {
  fprintf(f, "index,draw,device,cfg_release_height,cfg_controller_mode");
  for (int d = 0; d < c->disp.ndims; d++) {
    char name[64];
    dr_disp_column(&c->disp, d, name, sizeof name, NULL);
    fprintf(f, ",%s", name);
  }
  fprintf(f, ",valid\n");
  int bad = 0;
  double v[DR_DISP_MAX * 3];
  for (int i = 0; i < c->n_trials; i++) {
    dr_spec sp;
    char err[512];
    int ok = dr_campaign_trial_spec(c, i, &sp, v, err, sizeof err) == 0;
    bad += !ok;
    fprintf(f, "%d,%d,%d,%.17g,%d", i, dr_campaign_draw_of(c, i, NULL), sp.controller_mode != DR_MODE_OFF,
            sp.release_height, sp.controller_mode);
    for (int d = 0; d < c->disp.ndims; d++) fprintf(f, ",%.17g", v[d]);
    fprintf(f, ",%d\n", ok);
  }
  return bad;
}

dr_rc dr_campaign_dry_run(const dr_campaign *c, const char *out, int force, int *bad, char *err, size_t errlen) {
  *bad = 0;
  if (dr_output_check(out, 0, err, errlen) != DR_OK) return DR_BAD_INPUT;
  struct stat st;
  if (stat(out, &st) == 0 && !force) {
    snprintf(err, errlen, "%s exists; use --force to overwrite it", out);
    return DR_BAD_INPUT;
  }
  dr_remove_stale_tmps(out, ".tmp.");
  char tmp[4200];
  if (snprintf(tmp, sizeof tmp, "%s.tmp.%ld", out, (long)getpid()) >= (int)sizeof tmp) {
    snprintf(err, errlen, "%s: output path too long", out);
    return DR_BAD_INPUT;
  }
  FILE *f = fopen(tmp, "wb");
  if (!f) {
    snprintf(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
    return DR_FAIL;
  }
  *bad = dr_campaign_write_inputs_csv(c, f); /* a row at a time: memory does not grow with the trials */
  int e = ferror(f) ? errno : 0;
  if (fflush(f) != 0 && !e) e = errno;
  if (!e && fsync(fileno(f)) != 0) e = errno;
  if (fclose(f) != 0 && !e) e = errno;
  if (e || rename(tmp, out) != 0) {
    if (!e) e = errno;
    unlink(tmp);
    snprintf(err, errlen, "%s: cannot write the dry-run table: %s", out, strerror(e ? e : EIO));
    return DR_FAIL;
  }
  dr_fsync_dir_of(out);
  return DR_OK;
}
