/* test_contact_symmetry.c: contact that keeps symmetry. A symmetric body landing level stays
 * level whatever lands first: every part gets the points of its contact patch (phys_rim.cpp:
 * a box's face corners, a cylinder's rim cross or the ends of the line it lies on, a capsule's
 * two ends), the part's law shared over them by depth.
 *  - a lone box (face), cylinder (face and side) and capsule (side) dropped flat at 5 m/s
 *    through phys.h: spin after the bounce < 0.01 rad/s, lateral drift < 1 mm;
 *  - the vehicle in vacuum, level: the short gear (battery box lands flat, 3 and 9 m), the
 *    broken-leg case (compliant legs that all break, 15 m), inverted onto its prop discs and,
 *    without them, onto its motor bells (15 m): at rest, final tilt < 0.1 deg, the four arms'
 *    peaks equal within 1 %, lateral drift of the CoM < 1 mm (< 3 mm for the short gear from
 *    9 m, which bounces on its battery box for 1.6 s before it rests; frictionless drops drift
 *    < 1 um). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_test.h"
#include "mathx.h"
#include "sim.h"
#include "trial_util.h"

/* shape 0 box (0.1 x 0.1 x 0.04 m), 1 cylinder (r 0.05, half length 0.02), 2 capsule (r 0.02,
 * half length 0.05); side: the axis horizontal (about x). Returns the spin after 0.05 s (rad/s)
 * and the lateral drift (m) */
static void lone_drop(int shape, int side, double *spin, double *drift) {
  dr_phys_world_def wd = {9.81, 1, 0.0, 0.6, 0.0, 5e4, 200, 0, 0, 20};
  dr_phys *p = dr_phys_create(&wd);
  dr_phys_ground_active(p, 1);
  dr_phys_body_def d;
  memset(&d, 0, sizeof d);
  d.mass = 1.0;
  d.inertia[0] = d.inertia[1] = d.inertia[2] = 1e-3;
  d.n_shapes = 1;
  dr_phys_shape *s = &d.shapes[0];
  s->shape = shape;
  if (shape == 0) v3_set(s->half, 0.05, 0.05, 0.02);
  else if (shape == 1) v3_set(s->half, 0.05, 0.05, 0.02);
  else v3_set(s->half, 0.02, 0.02, 0.05);
  s->rot[0] = s->rot[4] = s->rot[8] = 1;
  double a = side ? DR_PI / 2 : 0;
  d.quat[0] = sin(a / 2);
  d.quat[3] = cos(a / 2);
  double below = shape == 0 ? 0.02 : shape == 1 ? (side ? 0.05 : 0.02) : (side ? 0.02 : 0.07);
  d.pos[2] = below + 0.0005;
  d.vel[2] = -5.0;
  dr_phys_add_body(p, &d);
  for (int i = 0; i < 500; i++) dr_phys_step(p, 1e-4);
  double pos[3], q[4], v[3], w[3];
  dr_phys_get_body(p, 0, pos, q, v, w);
  *spin = v3_norm(w);
  *drift = hypot(pos[0], pos[1]);
  dr_phys_destroy(p);
}

static void lone_parts_land_level(void) {
  const char *names[4] = {"box on its face", "cylinder on its face", "cylinder on its side", "capsule on its side"};
  const int sh[4] = {0, 1, 1, 2}, side[4] = {0, 0, 1, 1};
  for (int i = 0; i < 4; i++) {
    double spin, drift;
    lone_drop(sh[i], side[i], &spin, &drift);
    fprintf(stderr, "   %-22s spin %.2e rad/s, drift %.2e m\n", names[i], spin, drift);
    ENSURE(spin < 0.01);
    ENSURE(drift < 1e-3);
  }
}

/* the vehicle, vacuum, level; inverted: release.roll=180. Runs to rest or to sim.after_contact */
static void vehicle_case(const char *what, const char *const *extra, int n, int arms, double drift_tol) {
  const char *sets[16] = {"release.roll=0", "release.pitch=0", "sim.after_contact=3"};
  int k = 3;
  for (int i = 0; i < n; i++) sets[k++] = extra[i];
  dr_model *m = tu_model(sets, k);
  dr_state *s = malloc(sizeof *s);
  char err[256];
  if (dr_state_init(m, s, 1, 0, err, sizeof err) != 0) exit(3);
  double c0[2] = {s->com[0], s->com[1]};
  while (!dr_step(m, s)) {
  }
  dr_result r;
  dr_trial_collect(m, s, &r);
  double drift = hypot(s->com[0] - c0[0], s->com[1] - c0[1]);
  double lo = INFINITY, hi = 0;
  for (int a = 0; a < 4; a++) {
    lo = fmin(lo, r.loads_per_arm_peak_force[a]);
    hi = fmax(hi, r.loads_per_arm_peak_force[a]);
  }
  double tilt = s->tilt / DR_DEG, final = r.orientation_at_impact == DR_ORIENT_INVERTED ? 180 - tilt : tilt;
  fprintf(stderr, "   %-40s first %s, rested %d, final tilt off level %.4f deg, drift %.2e m, arm peaks %.1f..%.1f N\n",
          what, r.first_contact_part < DR_NCLASS ? dr_class_names[r.first_contact_part] : "none", r.rested, final,
          drift, lo, hi);
  ENSURE(s->status == DR_STATUS_OK);
  ENSURE(final < 0.1);
  ENSURE(r.rested == 1);
  ENSURE(drift < drift_tol);
  if (arms) ENSURE(hi > 0 && hi / lo - 1 < 0.01);
  dr_state_free(s);
  free(s);
  free(m);
}

static void vehicle_lands_level(void) {
  const char *shortgear3[] = {"rig.gear_length=0.03", "release.height=3"};
  const char *shortgear9[] = {"rig.gear_length=0.03", "release.height=9"};
  const char *broken[] = {"gear.model=compliant", "release.height=15"};
  const char *inverted[] = {"release.roll=180", "release.height=15"};
  const char *inverted0[] = {"release.roll=180", "release.height=15", "ground.friction=0"};
  const char *bells[] = {"release.roll=180", "release.height=15", "rig.prop_radius=0"};
  vehicle_case("short gear, 3 m (battery box flat)", shortgear3, TU_N(shortgear3), 0, 1e-3);
  vehicle_case("short gear, 9 m", shortgear9, TU_N(shortgear9), 0, 3e-3);
  vehicle_case("compliant legs, 15 m (all break)", broken, TU_N(broken), 0, 1e-3);
  vehicle_case("inverted, 15 m (prop discs)", inverted, TU_N(inverted), 1, 1e-3);
  vehicle_case("inverted, 15 m (prop discs), no friction", inverted0, TU_N(inverted0), 1, 1e-3);
  vehicle_case("inverted, 15 m, no props (motor bells)", bells, TU_N(bells), 1, 1e-3);
}

int main(void) {
  RUN_TEST(lone_parts_land_level);
  RUN_TEST(vehicle_lands_level);
  return TEST_SUMMARY();
}
