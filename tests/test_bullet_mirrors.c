/* test_bullet_mirrors.c: droprig's mirrors of Bullet code (issue 13) give the bits of Bullet's
 * own: the compound-vs-plane collision algorithm (phys_bullet.cpp GroundCompoundAlgorithm) and
 * the solver's iteration (DrSolver::solveSingleIteration), the world's step (LawWorld's
 * createPredictiveContacts and predictUnconstraintMotion), the broadphase on fixed proxies and
 * tree nodes (pool_broadphase.h; test_broadphase compares its trees with Bullet's) and the
 * constraint solve with its island lists (island_solve.h: with the island's manifolds left
 * unsorted on purpose, all 9 trials differ). The nine kinds of trial of
 * trial_kinds.h run in a new world (the mirrors, the default) and in a world switched to
 * Bullet's code (dr_phys_set_bullet_mirrors off): every field of every result must match. The
 * collision mirror computes each child's transform and AABB once a step instead of twice and
 * skips children certainly above the ground's AABB; a skip that is not certain moves trials
 * (with the 1 mm spare of that test made -20 mm on purpose: all 9 trials differ). The solver
 * mirror leaves out a pass of no-op calls and runs copies of Bullet's row kernels inlined; with
 * its friction rows solved before the normals on purpose, all 9 differ, and so do they with the
 * generic kernel's two subtractions of the bodies' terms made one. The results do not show the
 * broadphase boxes, which Bullet widens to the pose it predicts a step ahead, so a checksum of
 * them after every physics step must match too (a prediction over 0 s instead of the step:
 * all 9 differ there, none in the results). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_test.h"
#include "trial_kinds.h"
#include "trial_util.h"

/* a checksum of every vehicle body's broadphase box after every physics step: the boxes are
 * widened to the pose Bullet predicts one step ahead (predictUnconstraintMotion), which the
 * results need not show (the ground pair forms either way) */
typedef struct {
  uint64_t sum;
  long steps;
} box_sum;
static void sum_boxes(void *user, const dr_model *m, const dr_state *s, double h) {
  (void)m;
  (void)h;
  box_sum *b = user;
  for (int k = 0; k < DR_NBODY; k++) {
    double lo[3], hi[3];
    if (dr_phys_broadphase_box(s->phys, k, lo, hi) != 0) continue;
    for (int i = 0; i < 6; i++) {
      uint64_t x;
      memcpy(&x, i < 3 ? &lo[i] : &hi[i - 3], sizeof x);
      b->sum = (b->sum ^ x) * 1099511628211u;
    }
  }
  b->steps++;
}

static void mirrors_match_bullet(void) {
  dr_model *m[TK_N];
  dr_result mirror[TK_N];
  box_sum boxes[TK_N] = {{0, 0}};
  char err[512];
  for (int i = 0; i < TK_N; i++) {
    m[i] = tu_model(tk_sets[i], tk_nsets(i));
    dr_observer obs = {&boxes[i], NULL, sum_boxes};
    ENSURE(dr_trial_run(m[i], 7, (uint64_t)i, &mirror[i], &obs, err, sizeof err) == 0);
  }
  ENSURE(mirror[0].steps > 1000 && mirror[0].fine_steps > 0 && mirror[4].gear_failed >= 1);
  /* a world of Bullet's own code: made by a first trial, then switched (test_reuse shows a
     reused world gives a new world's bits) */
  dr_workspace ws = {NULL};
  dr_result r;
  ENSURE(dr_trial_run_ws(m[0], 7, 0, &r, NULL, &ws, err, sizeof err) == 0 && ws.phys != NULL);
  dr_phys_set_bullet_mirrors(ws.phys, 0);
  int bad = 0, bad_boxes = 0;
  for (int i = 0; i < TK_N; i++) {
    box_sum b = {0, 0};
    dr_observer obs = {&b, NULL, sum_boxes};
    ENSURE(dr_trial_run_ws(m[i], 7, (uint64_t)i, &r, &obs, &ws, err, sizeof err) == 0);
    char what[64];
    snprintf(what, sizeof what, "trial kind %d", i);
    bad += tk_differing_fields(&mirror[i], &r, what) > 0;
    bad_boxes += b.sum != boxes[i].sum || b.steps != boxes[i].steps;
  }
  fprintf(stderr, "   %d kinds of trial: %d differ between the mirrors and Bullet's code, %d in their broadphase boxes\n",
          TK_N, bad, bad_boxes);
  ENSURE(bad == 0);
  ENSURE(bad_boxes == 0);
  dr_workspace_free(&ws);
  for (int i = 0; i < TK_N; i++) free(m[i]);
}

int main(void) {
  RUN_TEST(mirrors_match_bullet);
  return TEST_SUMMARY();
}
