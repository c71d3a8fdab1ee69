/* test_reuse.c: a per-thread world reused across trials (dr_workspace, issue 13) gives results
 * bit-identical to a new world per trial. Nine different trials (device off and on, a side
 * landing from 60 deg roll, an inverted release, compliant gear that breaks, Hunt-Crossley
 * ground, the stage lock off, fine sub-steps throughout, a 2 m drop) run once each in a new
 * world, then all in one workspace, forwards and then backwards, so that every trial follows
 * another kind of trial (different bodies, locks, contacts and world size): every field of every
 * result must match bit for bit. A reused world that kept something of its previous trial
 * moves trials: with the part laws left over (the reset broken on purpose) 11 of the 18 differ.
 * Campaigns reuse one world per thread (dr_campaign_run_trial_ws): test_campaign's 1- against
 * 2-thread bit-identity runs the same trials in different worlds and orders. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_test.h"
#include "trial_util.h"

#define NSC 9
static const char *const sc_sets[NSC][6] = {
    {"aero.enabled=true", "release.roll=2.5", "release.pitch=-2.5"},
    {"aero.enabled=true", "release.roll=2.5", "release.pitch=-2.5", "controller.mode=roll_pitch"},
    {"aero.enabled=true", "release.roll=60", "release.height=3"},
    {"release.roll=180", "release.height=5"},
    {"release.height=5", "gear.model=compliant", "gear.fail_force=800", "release.roll=3"},
    {"ground.model=hunt_crossley", "release.pitch=4"},
    {"aero.enabled=true", "sim.stage_lock=false", "release.roll=-3"},
    {"sim.fine_always=true", "sim.after_contact=0.3", "release.height=4"},
    {"release.height=2", "release.roll=8", "controller.mode=roll_only"},
};

static int nsets(int i) {
  int n = 0;
  while (n < 6 && sc_sets[i][n]) n++;
  return n;
}

/* number of fields of a and b that differ in any bit (their names printed) */
static int differing_fields(const dr_result *a, const dr_result *b, const char *what) {
  int nf, bad = 0;
  const dr_result_field *f = dr_result_fields(&nf);
  for (int i = 0; i < nf; i++) {
    size_t size = (f[i].kind == DR_RES_D || f[i].kind == DR_RES_A ? sizeof(double) : sizeof(int)) * (size_t)f[i].count;
    if (memcmp((const char *)a + f[i].offset, (const char *)b + f[i].offset, size) != 0) {
      if (bad < 4) fprintf(stderr, "   %s: %s differs (%.17g vs %.17g)\n", what, f[i].path, dr_result_get(a, &f[i], 0),
                           dr_result_get(b, &f[i], 0));
      bad++;
    }
  }
  return bad;
}

static void reused_world_is_bit_identical(void) {
  dr_model *m[NSC];
  dr_result fresh[NSC];
  char err[512];
  for (int i = 0; i < NSC; i++) {
    m[i] = tu_model(sc_sets[i], nsets(i));
    ENSURE(dr_trial_run(m[i], 7, (uint64_t)i, &fresh[i], NULL, err, sizeof err) == 0);
  }
  /* the scenarios really differ: contact, lock and fine steps are exercised */
  fprintf(stderr, "   steps %d fine %d, gear legs broken %d\n", fresh[0].steps, fresh[0].fine_steps, fresh[4].gear_failed);
  ENSURE(fresh[0].steps > 1000 && fresh[0].fine_steps > 0 && fresh[4].gear_failed >= 1);
  ENSURE(fresh[3].orientation_at_impact == DR_ORIENT_INVERTED);
  dr_workspace ws = {NULL};
  int bad = 0, runs = 0;
  for (int pass = 0; pass < 2; pass++)
    for (int k = 0; k < NSC; k++) {
      int i = pass == 0 ? k : NSC - 1 - k;
      dr_result r;
      ENSURE(dr_trial_run_ws(m[i], 7, (uint64_t)i, &r, NULL, &ws, err, sizeof err) == 0);
      ENSURE(ws.phys != NULL); /* the first trial's world is kept */
      char what[64];
      snprintf(what, sizeof what, "scenario %d, pass %d", i, pass);
      bad += differing_fields(&fresh[i], &r, what) > 0;
      runs++;
    }
  fprintf(stderr, "   %d trials in one reused world: %d differ from a new world's\n", runs, bad);
  ENSURE(runs == 2 * NSC && bad == 0);
  dr_workspace_free(&ws);
  ENSURE(ws.phys == NULL);
  for (int i = 0; i < NSC; i++) free(m[i]);
}

int main(void) {
  RUN_TEST(reused_world_is_bit_identical);
  return TEST_SUMMARY();
}
