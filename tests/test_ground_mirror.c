/* test_ground_mirror.c: droprig's mirror of Bullet's compound-vs-plane collision algorithm
 * (phys_bullet.cpp GroundCompoundAlgorithm, issue 13) gives the contacts of Bullet's own to the
 * bit. The nine kinds of trial of trial_kinds.h run in a new world (the mirror, the default)
 * and in a world switched to Bullet's algorithm (dr_phys_set_ground_mirror off): every field of
 * every result must match. The mirror computes each child's transform and AABB once a step
 * instead of twice and skips children certainly above the ground's AABB; a skip that is not
 * certain moves trials (with the 1 mm spare of that test made -20 mm on purpose, children
 * Bullet would test are skipped: all 9 trials differ). */
#include <stdio.h>
#include <stdlib.h>

#include "dr_test.h"
#include "trial_kinds.h"
#include "trial_util.h"

static void mirror_matches_bullet(void) {
  dr_model *m[TK_N];
  dr_result mirror[TK_N];
  char err[512];
  for (int i = 0; i < TK_N; i++) {
    m[i] = tu_model(tk_sets[i], tk_nsets(i));
    ENSURE(dr_trial_run(m[i], 7, (uint64_t)i, &mirror[i], NULL, err, sizeof err) == 0);
  }
  ENSURE(mirror[0].steps > 1000 && mirror[0].fine_steps > 0 && mirror[4].gear_failed >= 1);
  /* a world of Bullet's own algorithm: made by a first trial, then switched (test_reuse shows a
     reused world gives a new world's bits) */
  dr_workspace ws = {NULL};
  dr_result r;
  ENSURE(dr_trial_run_ws(m[0], 7, 0, &r, NULL, &ws, err, sizeof err) == 0 && ws.phys != NULL);
  dr_phys_set_ground_mirror(ws.phys, 0);
  int bad = 0;
  for (int i = 0; i < TK_N; i++) {
    ENSURE(dr_trial_run_ws(m[i], 7, (uint64_t)i, &r, NULL, &ws, err, sizeof err) == 0);
    char what[64];
    snprintf(what, sizeof what, "trial kind %d", i);
    bad += tk_differing_fields(&mirror[i], &r, what) > 0;
  }
  fprintf(stderr, "   %d kinds of trial: %d differ between the mirror and Bullet's algorithm\n", TK_N, bad);
  ENSURE(bad == 0);
  dr_workspace_free(&ws);
  for (int i = 0; i < TK_N; i++) free(m[i]);
}

int main(void) {
  RUN_TEST(mirror_matches_bullet);
  return TEST_SUMMARY();
}
