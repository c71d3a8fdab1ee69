/* test_public_api.c: a program written against the public headers alone (<droprig/droprig.h>,
 * nothing from src/, montecarlo/ or analysis/) does what include/droprig/droprig.h lists: a
 * config to a validated spec with errors naming the key, a model, one trial that falls as
 * physics says, the result through its field table, and a campaign run, resumed, read back
 * and merged. tests/layers.sh keeps this file to public includes. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <droprig/droprig.h>

#include "dr_test.h"

static char err[2048];

static void test_version(void) {
  const char *v = dr_version();
  ENSURE(v != NULL && strchr(v, '.') != NULL);
}

/* the key table: every key has a unit and a doc; release.height is in metres */
static void test_keys(void) {
  int n = 0;
  const dr_spec_key *keys = dr_spec_keys(&n);
  ENSURE(n > 100);
  for (int i = 0; i < n; i++) ENSURE(keys[i].unit != NULL && keys[i].doc != NULL && keys[i].doc[0]);
  const dr_spec_key *k = dr_spec_find("release.height");
  ENSURE(k != NULL && strcmp(k->unit, "m") == 0);
  dr_spec s = dr_default_spec();
  ENSURE(dr_spec_set(&s, k, "7.5", "test", err, sizeof err) == DR_OK);
  ENSURE(dr_spec_get(&s, k, 0) == 7.5 && s.release_height == 7.5);
  ENSURE(dr_spec_set(&s, k, "abc", "test", err, sizeof err) == DR_BAD_INPUT);
  ENSURE(strstr(err, "release.height") != NULL);
}

/* bad input: DR_BAD_INPUT, a message naming the key and the value */
static void test_bad_input(void) {
  dr_spec spec;
  const char *sets[] = {"release.height=-3"};
  ENSURE(dr_config_load_spec(NULL, sets, 1, &spec, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(strstr(err, "release.height") != NULL && strstr(err, "-3") != NULL);
  const char *typo[] = {"release.heigth=3"};
  ENSURE(dr_config_load_spec(NULL, typo, 1, &spec, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(strstr(err, "release.heigth") != NULL);
  ENSURE(dr_config_load_spec("/nonexistent/droprig.yaml", NULL, 0, &spec, err, sizeof err) == DR_BAD_INPUT);
  ENSURE(strstr(err, "/nonexistent/droprig.yaml") != NULL);
}

/* a vacuum drop from 5 m: the lowest point meets the ground at t = sqrt(2 h / g), the CoM
 * arrives at sqrt(2 g h); contact is seen within one 1 ms step (measured: 0.45 ms early, 4.9 mm/s) */
static void test_trial(void) {
  const double h = 5.0, g = 9.81;
  const char *sets[] = {"release.height=5", "aero.enabled=false", "sim.after_contact=0.5"};
  dr_spec spec;
  ENSURE(dr_config_load_trial_spec(NULL, sets, 3, &spec, err, sizeof err) == DR_OK);
  dr_model m;
  ENSURE(dr_model_build(&spec, &m, err, sizeof err) == DR_OK);
  ENSURE(m.total_mass > 0.5 && m.total_mass < 5.0);
  dr_result r;
  ENSURE(dr_trial_run(&m, 1, 0, &r, NULL, err, sizeof err) == DR_OK);
  ENSURE(r.status == DR_STATUS_OK);
  ENSURE_NEAR(r.fall_time, sqrt(2 * h / g), 1e-3);
  ENSURE_NEAR(r.impact_speed, sqrt(2 * g * h), g * 1e-3);
  ENSURE_NEAR(r.total_mass, m.total_mass, 1e-12);
  /* the field table reads the same values and carries the units */
  int n = 0, seen = 0;
  const dr_result_field *f = dr_result_fields(&n);
  for (int i = 0; i < n; i++) {
    if (strcmp(f[i].path, "fall_time") == 0) {
      seen++;
      ENSURE(strcmp(f[i].unit, "s") == 0);
      ENSURE(dr_result_get(&r, &f[i], 0) == r.fall_time);
    }
  }
  ENSURE(seen == 1);
  /* a trial is a function of (model, seed, index): the same again, bit for bit, also in a workspace */
  dr_result r2;
  dr_workspace ws = {0};
  ENSURE(dr_trial_run_ws(&m, 1, 0, &r2, NULL, &ws, err, sizeof err) == DR_OK);
  ENSURE(memcmp(&r.fall_time, &r2.fall_time, sizeof r.fall_time) == 0 && r.steps == r2.steps);
  dr_workspace_free(&ws);
}

/* a 4-trial campaign run through the public entry points, resumed (nothing to do), read back
 * from its file and merged */
static void test_campaign(void) {
  const char *srcdir = getenv("DROPRIG_SOURCE_DIR");
  ENSURE(srcdir != NULL);
  if (!srcdir) return;
  char dir[] = "/tmp/droprig_public_api_XXXXXX";
  ENSURE(mkdtemp(dir) != NULL);
  char cfg[1024], out[1100], merged[1100];
  snprintf(cfg, sizeof cfg, "%s/config/smoke.yaml", srcdir);
  snprintf(out, sizeof out, "%s/out.h5", dir);
  snprintf(merged, sizeof merged, "%s/merged.h5", dir);

  dr_campaign *c = NULL;
  ENSURE(dr_campaign_load("/nonexistent/campaign.yaml", NULL, &c, err, sizeof err) == DR_BAD_INPUT && c == NULL);
  const char *sets[] = {"sim.after_contact=0.05"};
  dr_campaign_overrides ov = {.trials = 2, .sets = sets, .nsets = 1};
  ENSURE(dr_campaign_load(cfg, &ov, &c, err, sizeof err) == DR_OK && c != NULL);
  if (!c) return;
  dr_campaign_run_opts o = {.out_path = out, .threads = 1, .quiet = 1, .progress = 0};
  dr_campaign_stats st;
  ENSURE(dr_campaign_execute(c, &o, &st, err, sizeof err) == DR_OK);
  ENSURE(st.n_run == 4 && st.n_rows == 4 && st.n_not_ok == 0); /* paired: 2 draws, 4 trials */
  ENSURE(access(out, R_OK) == 0);
  o.resume = 1;
  ENSURE(dr_campaign_execute(c, &o, &st, err, sizeof err) == DR_OK);
  ENSURE(st.n_run == 0 && st.n_rows == 4);
  dr_campaign_free(c);

  dr_campaign *stored = NULL;
  ENSURE(dr_campaign_load_stored(out, &stored, err, sizeof err) == DR_OK && stored != NULL);
  dr_campaign_free(stored);
  const char *inputs[] = {out};
  int missing = -1;
  ENSURE(dr_campaign_merge(inputs, 1, merged, 0, 0, &missing, err, sizeof err) == DR_OK);
  ENSURE(missing == 0 && access(merged, R_OK) == 0);

  remove(merged);
  remove(out);
  rmdir(dir);
}

int main(void) {
  RUN_TEST(test_version);
  RUN_TEST(test_keys);
  RUN_TEST(test_bad_input);
  RUN_TEST(test_trial);
  RUN_TEST(test_campaign);
  return TEST_SUMMARY();
}
