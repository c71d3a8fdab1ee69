/* trial_util.h: run a trial from a list of `key=value` overrides, for tests. */
#ifndef DR_TRIAL_UTIL_H
#define DR_TRIAL_UTIL_H
#include <stdio.h>
#include <stdlib.h>

#include <droprig/model.h>

#include "trial.h" /* internal: the tests built on it step dr_state themselves */

/* Tests built on tu_model compare with vacuum analytics (free fall, impulse balance,
 * reaction rotation), so they start from aero.enabled=false; a test that wants air
 * passes aero.enabled=true, which overrides it. */
static const char *const tu_base_sets[] = {"aero.enabled=false"};

/* builds the model from the defaults + sets alone (no base sets: air as configured); aborts
 * the test on bad input (a test bug) */
static inline dr_model *tu_build(const char *const *sets, int n) {
  dr_spec sp;
  char err[1024];
  if (dr_config_load_spec(NULL, sets, n, &sp, err, sizeof err) != 0) {
    fprintf(stderr, "test config error: %s\n", err);
    exit(3);
  }
  dr_model *m = malloc(sizeof *m);
  if (dr_model_build(&sp, m, err, sizeof err) != 0) {
    fprintf(stderr, "test model error: %s\n", err);
    exit(3);
  }
  return m;
}

/* builds the model from defaults + base + sets; aborts the test on bad input (a test bug) */
static inline dr_model *tu_model(const char *const *sets, int n) {
  const char *all[64];
  int na = 0;
  for (size_t i = 0; i < sizeof tu_base_sets / sizeof tu_base_sets[0]; i++) all[na++] = tu_base_sets[i];
  for (int i = 0; i < n && na < 64; i++) all[na++] = sets[i];
  return tu_build(all, na);
}

/* runs one trial (seed 1, index 0) with the observer obs (may be NULL); model_out (may be
 * NULL) receives the model, which the caller then frees; aborts the test if the run fails */
static inline dr_result tu_run_model(const char *const *sets, int n, const dr_observer *obs, dr_model **model_out) {
  dr_model *m = tu_model(sets, n);
  dr_result r;
  char err[512];
  if (dr_trial_run(m, 1, 0, &r, obs, err, sizeof err) != 0) {
    fprintf(stderr, "trial failed: %s\n", err);
    exit(3);
  }
  if (model_out) *model_out = m;
  else free(m);
  return r;
}

static inline dr_result tu_run(const char *const *sets, int n, const dr_observer *obs) {
  return tu_run_model(sets, n, obs, NULL);
}
#define TU_N(a) ((int)(sizeof(a) / sizeof((a)[0])))
#endif
