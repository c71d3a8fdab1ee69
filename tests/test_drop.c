/* test_drop.c: drops on the ground against analytic values (physics.md section 6). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <string.h>

#include "dr_test.h"
#include "trial_util.h"

static const double g = 9.81;

static void fall_time_and_impact_speed(void) {
  const double heights[2] = {15.0, 25.0};
  for (int i = 0; i < 2; i++) {
    char h[64];
    snprintf(h, sizeof h, "release.height=%g", heights[i]);
    const char *sets[] = {h};
    dr_model *m;
    dr_result r = tu_run_model(sets, 1, NULL, &m);
    const double dt = m->dt;
    free(m);
    double t = sqrt(2 * heights[i] / g), v = sqrt(2 * g * heights[i]);
    fprintf(stderr, "   h=%g m: fall %.5f s (analytic %.5f, err %.4f%%), impact %.4f m/s (analytic %.4f, err %.4f%%)\n",
            heights[i], r.fall_time, t, 100 * (r.fall_time / t - 1), r.impact_speed, v, 100 * (r.impact_speed / v - 1));
    /* semi-implicit Euler at sim.dt reaches the ground within one step of the parabola
       (physics.md section 2: -0.022 % / -0.025 % at 15 m, where one step is 0.057 %) */
    ENSURE_NEAR(r.fall_time, t, dt);
    ENSURE_NEAR(r.impact_speed, v, g * dt);
    ENSURE(r.status == DR_STATUS_OK);
  }
}

/* impulses and peaks of every part class (rig.h's list) */
#define TD_IMP_(r, ID, nm, drag, cr, cg, cb, label) (r)->loads_##nm##_impulse,
#define TD_PK_(r, ID, nm, drag, cr, cg, cb, label) (r)->loads_##nm##_peak_force,
static double class_sum(const dr_result *r) {
  const double v[DR_NCLASS] = {DR_PART_CLASSES(TD_IMP_, r)};
  double s = 0;
  for (int c = 0; c < DR_NCLASS; c++) s += v[c];
  return s;
}

static void upright_drop_loads_the_gear(void) {
  const char *sets[] = {"release.height=15"};
  dr_result r = tu_run(sets, 1, NULL);
  double share = r.loads_gear_impulse / class_sum(&r);
  fprintf(stderr, "   upright: gear share %.4f, first contact %s, peak gear force %.0f N\n", share,
          dr_contact_part_names[r.first_contact_part], r.loads_gear_peak_force);
  ENSURE(share > 0.90);
  ENSURE(r.first_contact_part == DR_CLASS_GEAR);
  ENSURE(r.orientation_at_impact == DR_ORIENT_UPRIGHT);
}

static void inverted_drop_loads_arms_motors_hub_props(void) {
  const char *sets[] = {"release.height=15", "release.roll=180"};
  dr_result r = tu_run(sets, 2, NULL);
  /* the prop discs (rig.prop_radius) stand highest: inverted, they strike first */
  double top = r.loads_arm_impulse + r.loads_motor_impulse + r.loads_hub_impulse + r.loads_prop_impulse;
  double share = top / class_sum(&r);
  fprintf(stderr, "   inverted: arms+motors+hub share %.4f, gear %.3f N s, first contact %s, tilt %.1f deg\n", share,
          r.loads_gear_impulse, dr_contact_part_names[r.first_contact_part], r.tilt_at_impact);
  ENSURE(share > 0.90);
  ENSURE(r.loads_gear_impulse < 0.01 * class_sum(&r));
  ENSURE(r.orientation_at_impact == DR_ORIENT_INVERTED);
  ENSURE(r.first_contact_part == DR_CLASS_MOTOR || r.first_contact_part == DR_CLASS_HUB ||
         r.first_contact_part == DR_CLASS_ARM || r.first_contact_part == DR_CLASS_PROP);
}

/* total ground impulse = M (v_end - v_impact) + M g (t_end - t_contact) */
static void impulse_balance(const char *const *sets, int n, const char *label) {
  dr_model *m = tu_model(sets, n);
  dr_state s;
  char err[256];
  ENSURE(dr_state_init(m, &s, 1, 0, err, sizeof err) == 0);
  double v_first[3] = {0, 0, 0}, t_first = 0;
  int seen = 0;
  while (!dr_step(m, &s)) {
    if (s.contact_seen && !seen) {
      seen = 1;
      t_first = s.t_first;
      memcpy(v_first, s.v_impact, sizeof v_first);
    }
  }
  double M = m->total_mass;
  double expect_z = M * (s.com_vel[2] - v_first[2]) + M * g * (s.t - t_first);
  double expect_x = M * (s.com_vel[0] - v_first[0]), expect_y = M * (s.com_vel[1] - v_first[1]);
  fprintf(stderr, "   %s: ground impulse z %.4f N s, M dv + M g t = %.4f (err %.3f%%); x %.4f vs %.4f\n", label,
          s.J_total[2], expect_z, 100 * (s.J_total[2] / expect_z - 1), s.J_total[0], expect_x);
  /* documented bound (physics.md section 2): the balance holds to 0.1 % of the impact impulse */
  ENSURE_NEAR(s.J_total[2], expect_z, 0.001 * fabs(expect_z));
  ENSURE_NEAR(s.J_total[0], expect_x, 0.001 * fabs(expect_z));
  ENSURE_NEAR(s.J_total[1], expect_y, 0.001 * fabs(expect_z));
  dr_state_free(&s);
  free(m);
}

static void impulse_balance_upright_and_tilted(void) {
  const char *up[] = {"release.height=15"};
  impulse_balance(up, 1, "upright");
  const char *tilt[] = {"release.height=15", "release.roll=35", "release.pitch=20"};
  impulse_balance(tilt, 3, "tilted");
}

static void resting_force_equals_weight(void) {
  const char *sets[] = {"release.height=2", "sim.after_contact=2"};
  dr_model *m = tu_model(sets, 2);
  dr_result r;
  char err[256];
  ENSURE(dr_trial_run(m, 1, 0, &r, NULL, err, sizeof err) == 0);
  double W = m->total_mass * g;
  fprintf(stderr, "   resting force %.4f N, weight %.4f N (err %.4f%%), gear share %.4f\n", r.rest_force, W,
          100 * (r.rest_force / W - 1), r.loads_gear_share);
  ENSURE_NEAR(r.rest_force, W, 0.01 * W);
  ENSURE(r.loads_gear_share > 0.99); /* upright rests on the gear only */
  free(m);
}

static char *json_of(const char *const *sets, int n) {
  dr_result r = tu_run(sets, n, NULL);
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  dr_result_write_json(&r, f, NULL);
  fclose(f);
  return buf;
}

static void same_trial_twice_is_bit_identical(void) {
  const char *sets[] = {"release.height=15", "release.roll=40", "release.omega=[30, -20, 10]"};
  char *a = json_of(sets, 3), *b = json_of(sets, 3);
  ENSURE(strcmp(a, b) == 0);
  free(a);
  free(b);
}

static void halving_dt_converges_at(const char *tilted) {
  const char *s1[] = {"release.height=15", tilted, "sim.dt=0.001"};
  const char *s2[] = {"release.height=15", tilted, "sim.dt=0.0005"};
  fprintf(stderr, "   %s:\n", tilted);
  dr_result a = tu_run(s1, 3, NULL), b = tu_run(s2, 3, NULL);
  const double ia[DR_NCLASS] = {DR_PART_CLASSES(TD_IMP_, &a)}, ib[DR_NCLASS] = {DR_PART_CLASSES(TD_IMP_, &b)};
  const double pa[DR_NCLASS] = {DR_PART_CLASSES(TD_PK_, &a)}, pb[DR_NCLASS] = {DR_PART_CLASSES(TD_PK_, &b)};
  double total = class_sum(&a);
  for (int c = 0; c < DR_NCLASS; c++) {
    fprintf(stderr, "   %-5s impulse %.4f -> %.4f N s (%+.2f%% of total), peak %.0f -> %.0f N (%+.1f%%)\n", dr_class_names[c],
            ia[c], ib[c], 100 * (ib[c] - ia[c]) / total, pa[c], pb[c], pa[c] > 0 ? 100 * (pb[c] / pa[c] - 1) : 0.0);
    /* each class's impulse moves by < 2% of the impact impulse */
    ENSURE(fabs(ib[c] - ia[c]) < 0.02 * total);
  }
  double pt_a = a.loads_peak_total_force, pt_b = b.loads_peak_total_force;
  fprintf(stderr, "   total peak %.0f -> %.0f N (%+.1f%%)\n", pt_a, pt_b, 100 * (pt_b / pt_a - 1));
  /* documented bound (physics.md section 2): the windowed total peak moves < 3 % when dt halves */
  ENSURE(fabs(pt_b / pt_a - 1) < 0.03);
}

static void halving_dt_converges(void) {
  halving_dt_converges_at("release.roll=35"); /* gear first, tips towards the motors */
  halving_dt_converges_at("release.roll=120"); /* lands on two arms and their motors */
  halving_dt_converges_at("release.pitch=60");
}

int main(void) {
  RUN_TEST(fall_time_and_impact_speed);
  RUN_TEST(upright_drop_loads_the_gear);
  RUN_TEST(inverted_drop_loads_arms_motors_hub_props);
  RUN_TEST(impulse_balance_upright_and_tilted);
  RUN_TEST(resting_force_equals_weight);
  RUN_TEST(same_trial_twice_is_bit_identical);
  RUN_TEST(halving_dt_converges);
  return TEST_SUMMARY();
}
