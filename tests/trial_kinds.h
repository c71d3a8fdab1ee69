/* trial_kinds.h: nine kinds of trial that between them take every path of the contact phase
 * (device off and on, a side landing from 60 deg roll, an inverted release, compliant gear that
 * breaks, Hunt-Crossley ground, the stage lock off, fine sub-steps throughout, a 2 m drop), and
 * a bitwise comparison of two results, for tests that must give the same bits two ways
 * (test_reuse; test_golden runs them against its golden table). */
#ifndef DR_TRIAL_KINDS_H
#define DR_TRIAL_KINDS_H
#include <stdio.h>
#include <string.h>

#include <droprig/trial.h>

#define TK_N 9
static const char *const tk_sets[TK_N][6] = {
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

static inline int tk_nsets(int i) {
  int n = 0;
  while (n < 6 && tk_sets[i][n]) n++;
  return n;
}

/* number of fields of a and b that differ in any bit (the first few named on stderr) */
static inline int tk_differing_fields(const dr_result *a, const dr_result *b, const char *what) {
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
#endif
