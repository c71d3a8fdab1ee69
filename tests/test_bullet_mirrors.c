/* test_bullet_mirrors.c: droprig's mirrors of Bullet code (issue 13) give the bits of Bullet's
 * own: the compound-vs-plane collision algorithm (phys_bullet.cpp GroundCompoundAlgorithm) and
 * the solver's iteration (DrSolver::solveSingleIteration). The nine kinds of trial of
 * trial_kinds.h run in a new world (the mirrors, the default) and in a world switched to
 * Bullet's code (dr_phys_set_bullet_mirrors off): every field of every result must match. The
 * collision mirror computes each child's transform and AABB once a step instead of twice and
 * skips children certainly above the ground's AABB; a skip that is not certain moves trials
 * (with the 1 mm spare of that test made -20 mm on purpose: all 9 trials differ). The solver
 * mirror leaves out a pass of no-op calls and runs copies of Bullet's row kernels inlined; with
 * its friction rows solved before the normals on purpose, all 9 differ, and so do they with the
 * generic kernel's two subtractions of the bodies' terms made one. */
#include <stdio.h>
#include <stdlib.h>

#include "dr_test.h"
#include "trial_kinds.h"
#include "trial_util.h"

static void mirrors_match_bullet(void) {
  dr_model *m[TK_N];
  dr_result mirror[TK_N];
  char err[512];
  for (int i = 0; i < TK_N; i++) {
    m[i] = tu_model(tk_sets[i], tk_nsets(i));
    ENSURE(dr_trial_run(m[i], 7, (uint64_t)i, &mirror[i], NULL, err, sizeof err) == 0);
  }
  ENSURE(mirror[0].steps > 1000 && mirror[0].fine_steps > 0 && mirror[4].gear_failed >= 1);
  /* a world of Bullet's own code: made by a first trial, then switched (test_reuse shows a
     reused world gives a new world's bits) */
  dr_workspace ws = {NULL};
  dr_result r;
  ENSURE(dr_trial_run_ws(m[0], 7, 0, &r, NULL, &ws, err, sizeof err) == 0 && ws.phys != NULL);
  dr_phys_set_bullet_mirrors(ws.phys, 0);
  int bad = 0;
  for (int i = 0; i < TK_N; i++) {
    ENSURE(dr_trial_run_ws(m[i], 7, (uint64_t)i, &r, NULL, &ws, err, sizeof err) == 0);
    char what[64];
    snprintf(what, sizeof what, "trial kind %d", i);
    bad += tk_differing_fields(&mirror[i], &r, what) > 0;
  }
  fprintf(stderr, "   %d kinds of trial: %d differ between the mirrors and Bullet's code\n", TK_N, bad);
  ENSURE(bad == 0);
  dr_workspace_free(&ws);
  for (int i = 0; i < TK_N; i++) free(m[i]);
}

int main(void) {
  RUN_TEST(mirrors_match_bullet);
  return TEST_SUMMARY();
}
