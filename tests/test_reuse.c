/* test_reuse.c: a per-thread world reused across trials (dr_workspace, issue 13) gives results
 * bit-identical to a new world per trial. The nine kinds of trial of trial_kinds.h run once each
 * in a new world, then all in one workspace, forwards and then backwards, so that every trial follows
 * another kind of trial (different bodies, locks, contacts and world size): every field of every
 * result must match bit for bit. A reused world that kept something of its previous trial
 * moves trials: with the part laws left over (the reset broken on purpose) 11 of the 18 differ.
 * Campaigns reuse one world per thread (dr_campaign_run_trial_ws): test_campaign's 1- against
 * 2-thread bit-identity runs the same trials in different worlds and orders. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_test.h"
#include "trial_kinds.h"
#include "trial_util.h"

static void reused_world_is_bit_identical(void) {
  dr_model *m[TK_N];
  dr_result fresh[TK_N];
  char err[512];
  for (int i = 0; i < TK_N; i++) {
    m[i] = tu_model(tk_sets[i], tk_nsets(i));
    ENSURE(dr_trial_run(m[i], 7, (uint64_t)i, &fresh[i], NULL, err, sizeof err) == 0);
  }
  /* the scenarios really differ: contact, lock and fine steps are exercised */
  fprintf(stderr, "   steps %d fine %d, gear legs broken %d\n", fresh[0].steps, fresh[0].fine_steps, fresh[4].gear_failed);
  ENSURE(fresh[0].steps > 1000 && fresh[0].fine_steps > 0 && fresh[4].gear_failed >= 1);
  ENSURE(fresh[3].orientation_at_impact == DR_ORIENT_INVERTED);
  dr_workspace ws = {NULL};
  int bad = 0, runs = 0;
  for (int pass = 0; pass < 2; pass++)
    for (int k = 0; k < TK_N; k++) {
      int i = pass == 0 ? k : TK_N - 1 - k;
      dr_result r;
      ENSURE(dr_trial_run_ws(m[i], 7, (uint64_t)i, &r, NULL, &ws, err, sizeof err) == 0);
      ENSURE(ws.phys != NULL); /* the first trial's world is kept */
      char what[64];
      snprintf(what, sizeof what, "scenario %d, pass %d", i, pass);
      bad += tk_differing_fields(&fresh[i], &r, what) > 0;
      runs++;
    }
  fprintf(stderr, "   %d trials in one reused world: %d differ from a new world's\n", runs, bad);
  ENSURE(runs == 2 * TK_N && bad == 0);
  dr_workspace_free(&ws);
  ENSURE(ws.phys == NULL);
  for (int i = 0; i < TK_N; i++) free(m[i]);
}

int main(void) {
  RUN_TEST(reused_world_is_bit_identical);
  return TEST_SUMMARY();
}
