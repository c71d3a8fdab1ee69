/* trial_util.h: run a trial from a list of `key=value` overrides, for tests. */
#ifndef DR_TRIAL_UTIL_H
#define DR_TRIAL_UTIL_H
#include <stdio.h>
#include <stdlib.h>

#include "config.h"
#include "trial.h"

/* builds the model from defaults + sets; aborts the test on bad input (a test bug) */
static inline dr_model *tu_model(const char *const *sets, int n) {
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

static inline dr_result tu_run(const char *const *sets, int n, const dr_observer *obs) {
  dr_model *m = tu_model(sets, n);
  dr_result r;
  char err[512];
  if (dr_trial_run(m, 1, 0, &r, obs, err, sizeof err) != 0) {
    fprintf(stderr, "trial failed: %s\n", err);
    exit(3);
  }
  free(m);
  return r;
}
#define TU_N(a) ((int)(sizeof(a) / sizeof((a)[0])))
#endif
