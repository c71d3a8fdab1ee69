/* test_study_cli.c: the droprig binary end to end for design studies: a Saltelli campaign
 * (N (d + 2) draws, the A/B/AB_m structure in /trials), `sensitivity` (text, JSON, bad
 * input), `campaign --dry-run` (its CSV equals the /trials inputs bit for bit; never
 * overwrites), `config -c CAMPAIGN.yaml` (validates, prints resolved keys; bad keys exit 2). */
#include "campaign_util.h"
#include "dr_test.h"
#include "sensitivity.h"

#include <math.h>

static char dir[256], cfg[512], h5[512], csv[512], log_[512], js[512];

static void setup(void) {
  cu_tmpdir(dir, sizeof dir, "study_cli");
  cu_path(cfg, sizeof cfg, dir, "salt.yaml");
  cu_path(h5, sizeof h5, dir, "salt.h5");
  cu_path(csv, sizeof csv, dir, "inputs.csv");
  cu_path(log_, sizeof log_, dir, "log.txt");
  cu_path(js, sizeof js, dir, "sens.json");
  char text[2048];
  snprintf(text, sizeof text,
           "include: %s/config/freefall-15m.yaml\n"
           "sim.after_contact: 0.2\n"
           "campaign:\n  trials: 5\n  seed: 3\n  sampling: saltelli\n  store_timeseries: 0\n"
           "dispersions:\n  release.omega.x: normal(0, 25)\n  battery.mass: uniform(0.15, 0.25)\n",
           getenv("DROPRIG_SOURCE_DIR"));
  cu_write_text(cfg, text);
}

static void test_saltelli_campaign(void) {
  ENSURE(cu_run(log_, "campaign", "-c", cfg, "-o", h5, "--quiet", "--threads", "2", NULL) == 0);
  cu_table *t = malloc(sizeof *t);
  ENSURE(cu_read_trials(h5, t) == 0);
  ENSURE(t->n == 5 * 4); /* N (d + 2), d = 2 */
  int c0 = dr_schema_find(&t->schema, "p_release_omega_x"), c1 = dr_schema_find(&t->schema, "p_battery_mass");
  ENSURE(c0 >= 0 && c1 >= 0);
  int ok = t->n == 20;
  for (size_t i = 0; ok && i < 5; i++) {
    double *A[2], *B[2], *AB0[2], *AB1[2];
    int cols[2] = {c0, c1};
    for (int k = 0; k < 2; k++) {
      A[k] = dr_row_f64(&t->schema, t->rows, 4 * i, cols[k]);
      B[k] = dr_row_f64(&t->schema, t->rows, 4 * i + 1, cols[k]);
      AB0[k] = dr_row_f64(&t->schema, t->rows, 4 * i + 2, cols[k]);
      AB1[k] = dr_row_f64(&t->schema, t->rows, 4 * i + 3, cols[k]);
    }
    ok = *AB0[0] == *B[0] && *AB0[1] == *A[1] && *AB1[0] == *A[0] && *AB1[1] == *B[1] && *A[0] != *B[0];
  }
  ENSURE(ok);
  /* sensitivity: text and JSON with Sobol fields */
  ENSURE(cu_run(log_, "sensitivity", h5, NULL) == 0);
  char *out = cu_read_text(log_);
  ENSURE(strstr(out, "p_battery_mass") && strstr(out, "Sobol over 5 complete base rows"));
  free(out);
  ENSURE(cu_run(log_, "sensitivity", h5, "--json", "-o", js, "--boot", "20", NULL) == 0);
  out = cu_read_text(js);
  ENSURE(strstr(out, "\"sampling\": \"saltelli\"") && strstr(out, "\"ST_hi\"") && strstr(out, "\"retained\""));
  free(out);
  /* outputs as outcomes.h lists them; sim.after_contact 0.2 s: no trial rests, so tipped_over
     (-1: undetermined) has no rows, never a copy of rested's */
  dr_sens_result *sr = calloc(1, sizeof *sr);
  char serr[1024] = "";
  ENSURE(dr_sens_analyze(h5, 20, sr, serr, sizeof serr) == DR_OK);
  int ktip = -1, krest = -1, kroll = -1, kprop = -1, kstage = -1, kpitch = -1;
  for (int k = 0; k < sr->nout; k++) {
    const char *o = sr->out[k];
    if (!strcmp(o, "tipped_over")) ktip = k;
    if (!strcmp(o, "rested")) krest = k;
    if (!strcmp(o, "max_roll")) kroll = k;
    if (!strcmp(o, "max_pitch")) kpitch = k;
    if (!strcmp(o, "loads_prop_peak_force")) kprop = k;
    if (!strcmp(o, "loads_stage_peak_force")) kstage = k;
  }
  ENSURE(ktip >= 0 && krest >= 0 && kroll >= 0 && kpitch >= 0 && kprop >= 0 && kstage >= 0);
  if (ktip >= 0 && krest >= 0 && sr->ngroups == 1) {
    ENSURE(sr->g[0].n == 10 && sr->g[0].n_out[krest] == 10 && sr->g[0].n_out[ktip] == 0); /* A and B rows */
    ENSURE(isnan(sr->g[0].prcc[(size_t)ktip * (size_t)sr->nparam]));
  }
  dr_sens_free(sr);
  free(sr);
  ENSURE(cu_run(log_, "sensitivity", cfg, NULL) == 2); /* not HDF5 */
  ENSURE(cu_run(log_, "sensitivity", h5, "--boot", "0", NULL) == 2);
  free(t->rows);
  free(t);
}

static void test_dry_run(void) {
  ENSURE(cu_run(log_, "campaign", "-c", cfg, "--dry-run", "-o", csv, NULL) == 0);
  char *text = cu_read_text(csv);
  const char *hdr = "index,draw,device,cfg_release_height,cfg_controller_mode,p_release_omega_x,p_battery_mass,valid\n";
  ENSURE(!strncmp(text, hdr, strlen(hdr)));
  cu_table *t = malloc(sizeof *t);
  ENSURE(cu_read_trials(h5, t) == 0);
  int c0 = dr_schema_find(&t->schema, "p_release_omega_x"), c1 = dr_schema_find(&t->schema, "p_battery_mass");
  int cd = dr_schema_find(&t->schema, "draw");
  const char *p = strchr(text, '\n');
  size_t rows = 0;
  int same = 1;
  while (p && p[1]) {
    int idx, draw, dev, mode, valid;
    double h, a, b;
    if (sscanf(p + 1, "%d,%d,%d,%lf,%d,%lf,%lf,%d", &idx, &draw, &dev, &h, &mode, &a, &b, &valid) != 8) {
      same = 0;
      break;
    }
    if (rows >= t->n || *dr_row_i32(&t->schema, t->rows, rows, 0) != idx ||
        *dr_row_i32(&t->schema, t->rows, rows, cd) != draw || *dr_row_f64(&t->schema, t->rows, rows, c0) != a ||
        *dr_row_f64(&t->schema, t->rows, rows, c1) != b || valid != 1)
      same = 0;
    rows++;
    p = strchr(p + 1, '\n');
  }
  ENSURE(same && rows == t->n);
  free(text);
  free(t->rows);
  free(t);
  /* an existing output is refused and kept */
  cu_write_text(csv, "keep\n");
  ENSURE(cu_run(log_, "campaign", "-c", cfg, "--dry-run", "-o", csv, NULL) == 2);
  text = cu_read_text(csv);
  ENSURE(!strcmp(text, "keep\n"));
  free(text);
}

static void test_config_campaign(void) {
  ENSURE(cu_run(log_, "config", "-c", cfg, NULL) == 0);
  char *out = cu_read_text(log_);
  ENSURE(strstr(out, "a valid campaign file: 20 draws, 20 trials, 2 dispersed dimensions") != NULL);
  ENSURE(strstr(out, "campaign.sampling: saltelli") && strstr(out, "campaign.trials: 5\n"));
  ENSURE(strstr(out, "release.height: 15") && strstr(out, "dispersions.battery.mass: uniform(0.15, 0.25)"));
  free(out);
  char bad[512];
  cu_path(bad, sizeof bad, dir, "bad.yaml");
  cu_write_text(bad, "campaign:\n  trials: 4\n  sampling: sobolish\n");
  ENSURE(cu_run(log_, "config", "-c", bad, NULL) == 2);
  out = cu_read_text(log_);
  ENSURE(strstr(out, "bad.yaml:3") && strstr(out, "campaign.sampling") && strstr(out, "sobolish"));
  free(out);
}

/* retained count of the ok rows of a file, computed here from /trials */
static void count_retained(const char *path, int *n, int *x) {
  cu_table *t = malloc(sizeof *t);
  *n = *x = 0;
  if (cu_read_trials(path, t) == 0) {
    int cs = dr_schema_find(&t->schema, "status"), cr = dr_schema_find(&t->schema, "retained");
    for (size_t i = 0; i < t->n; i++)
      if (*dr_row_i32(&t->schema, t->rows, i, cs) == 0) (*n)++, *x += *dr_row_i32(&t->schema, t->rows, i, cr) != 0;
    free(t->rows);
  }
  free(t);
}

static void test_compare(void) {
  char cdir[512], md[600], cfg2[512], h52[512], text[1024];
  cu_path(cdir, sizeof cdir, dir, "cmp");
  snprintf(md, sizeof md, "%s/compare.md", cdir);
  /* a file against itself: no difference, every trial matched with identical inputs */
  ENSURE(cu_run(log_, "compare", h5, h5, "-o", cdir, NULL) == 0);
  char *out = cu_read_text(md);
  ENSURE(strstr(out, "+0.0 pp") != NULL);
  ENSURE(strstr(out, "Matched trials (same seed and index, both ok, same device): 20, of which 20 with identical inputs") != NULL);
  ENSURE(strstr(out, "A only 0, B only 0") && strstr(out, "McNemar exact p = 1"));
  ENSURE(strstr(out, "tipped over | not in this file") || strstr(out, "tipped over | "));
  ENSURE(cu_exists(cdir) && cu_run(log_, "compare", h5, h5, "-o", cdir, NULL) == 2); /* no overwrite */
  free(out);
  /* B: the same draws released from 25 m instead of 15 m */
  cu_path(cfg2, sizeof cfg2, dir, "salt25.yaml");
  cu_path(h52, sizeof h52, dir, "salt25.h5");
  snprintf(text, sizeof text, "include: salt.yaml\nrelease.height: 25\n");
  cu_write_text(cfg2, text);
  ENSURE(cu_run(log_, "campaign", "-c", cfg2, "-o", h52, "--quiet", NULL) == 0);
  ENSURE(cu_run(log_, "compare", h5, h52, "-o", cdir, "--force", NULL) == 0);
  out = cu_read_text(md);
  int na, xa, nb, xb;
  count_retained(h5, &na, &xa);
  count_retained(h52, &nb, &xb);
  char want[256];
  snprintf(want, sizeof want, "| retained | %.1f %% (%d/%d) [", 100.0 * xa / na, xa, na);
  ENSURE(strstr(out, want) != NULL);
  snprintf(want, sizeof want, "| %.1f %% (%d/%d) [", 100.0 * xb / nb, xb, nb);
  ENSURE(strstr(out, want) != NULL);
  snprintf(want, sizeof want, "%+.1f pp [", 100.0 * ((double)xb / nb - (double)xa / na));
  ENSURE(strstr(out, want) != NULL);
  /* the heights differ, so no matched pair has identical inputs */
  ENSURE(strstr(out, "both ok, same device): 20, of which 0 with identical inputs") != NULL);
  free(out);
  ENSURE(cu_run(log_, "compare", h5, "no-such.h5", "-o", cdir, "--force", NULL) == 2);
}

int main(void) {
  setup();
  RUN_TEST(test_saltelli_campaign);
  RUN_TEST(test_dry_run);
  RUN_TEST(test_config_campaign);
  RUN_TEST(test_compare);
  int rc = TEST_SUMMARY();
  if (rc == 0) cu_rmdir(dir);
  return rc;
}
