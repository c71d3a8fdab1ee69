/* test_fast.c: the accuracy guard of the event-driven stepping (sim.c, want_substeps). Each
 * scenario runs twice, with the default stepping and with sim.fine_always (fine sub-steps and
 * full solver iterations on every step, the reference): per-class impulse and peak force
 * within 2 % (classes that carry >= 5 % of the total impulse; smaller ones within 2 % of the
 * total), tilt at impact within 0.05 deg (releases near upright; the inverted release turns
 * 84 deg in its flight, whose base-step integration is main's, within 0.1 deg), and the
 * default stepping takes at most a sixth of the reference's physics steps. Also: the same
 * trial twice is bit-identical (each in a new world; test_reuse: in a reused one too). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_test.h"
#include "trial_util.h"


static void impulses(const dr_result *r, double J[DR_NCLASS], double P[DR_NCLASS]) {
#define IMP_(pass, ID, name, drag, cr, cg, cb, label) r->loads_##name##_impulse,
#define PEAK_(pass, ID, name, drag, cr, cg, cb, label) r->loads_##name##_peak_force,
  double j[DR_NCLASS] = {DR_PART_CLASSES(IMP_, 0)};
  double p[DR_NCLASS] = {DR_PART_CLASSES(PEAK_, 0)};
#undef IMP_
#undef PEAK_
  memcpy(J, j, sizeof j);
  memcpy(P, p, sizeof p);
}

static void guard(const char *what, const char *const *sets, int n, double tilt_tol, const char *ref_sub) {
  const char *all[16], *ref[18];
  int na = 0;
  all[na++] = "aero.enabled=true";
  /* the scheduling of contacts, not the step at which a prop's strike passes rig.prop_fail_force
     (a threshold a base step crosses with its whole increment; breaks: test_gear) */
  all[na++] = "rig.prop_fail_force=0";
  for (int i = 0; i < n; i++) all[na++] = sets[i];
  memcpy(ref, all, sizeof(char *) * (size_t)na);
  ref[na] = "sim.fine_always=true";
  ref[na + 1] = ref_sub;
  dr_result a = tu_run(all, na, NULL), b = tu_run(ref, na + 2, NULL);
  double Ja[DR_NCLASS], Pa[DR_NCLASS], Jb[DR_NCLASS], Pb[DR_NCLASS], Jt = 0, Pt = b.loads_peak_total_force;
  impulses(&a, Ja, Pa);
  impulses(&b, Jb, Pb);
  for (int c = 0; c < DR_NCLASS; c++) Jt += Jb[c];
  printf("   %s: steps %d (%d fine) vs reference %d; tilt at impact %.4f vs %.4f deg\n", what, a.steps,
         a.fine_steps, b.steps, a.tilt_at_impact, b.tilt_at_impact);
  ENSURE(a.status == DR_STATUS_OK && b.status == DR_STATUS_OK);
  ENSURE(fabs(a.tilt_at_impact - b.tilt_at_impact) < tilt_tol);
  ENSURE(a.steps * 6 < b.steps);
  ENSURE(a.fine_steps > 0);
  for (int c = 0; c < DR_NCLASS; c++) {
    if (Jb[c] == 0 && Ja[c] == 0) continue;
    printf("     %-5s impulse %8.4f vs %8.4f N s (%+.2f %%), peak %8.1f vs %8.1f N (%+.2f %%)\n", dr_part_classes[c].name, Ja[c], Jb[c],
           100 * (Ja[c] / Jb[c] - 1), Pa[c], Pb[c], 100 * (Pa[c] / Pb[c] - 1));
    int major = Jb[c] >= 0.05 * Jt;
    ENSURE(fabs(Ja[c] - Jb[c]) <= 0.02 * (major ? Jb[c] : Jt));
    ENSURE(fabs(Pa[c] - Pb[c]) <= 0.02 * (major ? Pb[c] : Pt));
    /* a light secondary hit: the sub-step criteria bound the peak-force error by the weight */
    if (!major) ENSURE(fabs(Pa[c] - Pb[c]) <= b.total_mass * 9.81);
  }
}

static void upright_paper_drop(void) {
  const char *s[] = {"release.height=15", "release.roll=2.5", "release.pitch=-2.5"};
  guard("15 m, roll 2.5 pitch -2.5 (freefall-15m)", s, TU_N(s), 0.05, "sim.contact_substeps=20");
}

static void device_on_drop(void) {
  const char *s[] = {"release.height=15", "release.roll=2.5", "release.pitch=-2.5", "controller.mode=roll_pitch"};
  /* the device's stepper and controller run every physics step, so their flight depends on
     the sub-step: the reference keeps the default's 10 */
  guard("15 m, device on (roll_pitch)", s, TU_N(s), 0.05, "sim.contact_substeps=10");
}

static void rolled_drop(void) {
  const char *s[] = {"release.height=15", "release.roll=30"};
  guard("15 m, roll 30", s, TU_N(s), 0.05, "sim.contact_substeps=20");
}

static void side_landing_low(void) {
  const char *s[] = {"release.height=5", "release.roll=60", "release.pitch=20"};
  guard("5 m, roll 60 pitch 20 (lands on its side)", s, TU_N(s), 0.05, "sim.contact_substeps=20");
}

static void inverted_drop(void) {
  /* props strike first, their motors a fraction of a millimetre later: how the impulse splits
     between a motor and its prop disc is ill-conditioned (it moves by ~10 % between 10, 20 and 40
     sub-steps, and by 7 % with the flight's base step) while their sum, the arm group's load, is
     not. So the inverted drop compares the arm groups (arm + motor + prop: impulse, per-arm peak)
     and the total peak, against a reference with the default's 10 sub-steps, in vacuum: inverted,
     drag is at its largest and the reference's fine-stepped flight reaches the ground with a
     slightly different state (total peak -3 % with drag), so this case isolates the scheduling
     of the impact itself */
  const char *all[] = {"release.height=15", "release.roll=180"};
  const char *ref[] = {"release.height=15", "release.roll=180", "sim.fine_always=true"};
  dr_result a = tu_run(all, TU_N(all), NULL), b = tu_run(ref, TU_N(ref), NULL);
  double Ga = a.loads_arm_impulse + a.loads_motor_impulse + a.loads_prop_impulse;
  double Gb = b.loads_arm_impulse + b.loads_motor_impulse + b.loads_prop_impulse;
  double Ma = 0, Mb = 0;
  for (int i = 0; i < 4; i++) {
    Ma = fmax(Ma, a.loads_per_arm_peak_force[i]);
    Mb = fmax(Mb, b.loads_per_arm_peak_force[i]);
  }
  printf("   15 m, inverted: steps %d (%d fine) vs reference %d; arm groups %.4f vs %.4f N s (%+.2f %%), largest per-arm "
         "peak %.1f vs %.1f N (%+.2f %%), total peak %.1f vs %.1f N (%+.2f %%)\n", a.steps, a.fine_steps, b.steps, Ga, Gb,
         100 * (Ga / Gb - 1), Ma, Mb, 100 * (Ma / Mb - 1), a.loads_peak_total_force, b.loads_peak_total_force,
         100 * (a.loads_peak_total_force / b.loads_peak_total_force - 1));
  ENSURE(fabs(Ga / Gb - 1) < 0.02);
  /* 2.5 %: the discs' impact is damper-led (c v at touchdown), whose peak converges at first
     order in the sub-step; both runs take 0.1 ms sub-steps there and differ by 2.3 % (landing:
     docs/physics.md) */
  ENSURE(fabs(Ma / Mb - 1) < 0.025);
  ENSURE(fabs(a.loads_peak_total_force / b.loads_peak_total_force - 1) < 0.025);
  ENSURE(fabs(a.tilt_at_impact - b.tilt_at_impact) < 0.1);
  ENSURE(a.steps * 6 <= b.steps);
}

static void same_trial_twice_is_bit_identical(void) {
  const char *s[] = {"aero.enabled=true", "release.roll=30", "release.pitch=10"};
  dr_result a = tu_run(s, TU_N(s), NULL), b = tu_run(s, TU_N(s), NULL);
  ENSURE(a.steps == b.steps && a.fine_steps == b.fine_steps);
  ENSURE(memcmp(&a.loads_gear_peak_force, &b.loads_gear_peak_force, sizeof(double)) == 0);
  ENSURE(memcmp(&a.final_tilt_end, &b.final_tilt_end, sizeof(double)) == 0);
  ENSURE(memcmp(&a.tilt_at_impact, &b.tilt_at_impact, sizeof(double)) == 0);
}

int main(void) {
  RUN_TEST(upright_paper_drop);
  RUN_TEST(device_on_drop);
  RUN_TEST(rolled_drop);
  RUN_TEST(side_landing_low);
  RUN_TEST(inverted_drop);
  RUN_TEST(same_trial_twice_is_bit_identical);
  return TEST_SUMMARY();
}
