/* test_rig.c: masses and inertias from part geometry against hand formulas; the
 * configuration loader (defaults = config/rig/quad7.yaml, nesting, include, errors). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <droprig/model.h>

#include "dr_test.h"
#include "mathx.h"
#include "trial_util.h"

static const char *src_dir(void) {
  const char *d = getenv("DROPRIG_SOURCE_DIR");
  return d ? d : "..";
}

static void masses_add_up_to_the_paper(void) {
  dr_model *m = tu_model(NULL, 0);
  fprintf(stderr, "   total %.4f kg (paper ~1.08), frame %.4f (0.60), carriages+battery %.4f (0.48)\n", m->total_mass,
          m->body[0].mass, m->body[1].mass + m->body[2].mass);
  ENSURE_NEAR(m->total_mass, 1.08, 1e-9);
  ENSURE_NEAR(m->body[0].mass, 0.60, 1e-9);
  /* physics.md: a 7-inch frame of ~1 kg: Ixx ~ Iyy ~ 0.003-0.006 kg m^2 */
  ENSURE(m->inertia[0] > 0.003 && m->inertia[0] < 0.006);
  ENSURE(m->inertia[4] > 0.003 && m->inertia[4] < 0.006);
  free(m);
}

/* everything but the four motors made negligible: four cylinders on the X diagonals */
static void motor_ring_inertia(void) {
  const char *sets[] = {"rig.hub_mass=1e-4", "rig.arm_mass=1e-4", "rig.gear_mass=1e-4", "rig.stage_mass=1e-4",
                        "rig.carriage_mass=1e-4", "battery.mass=1e-4", "rig.motor_mass=5"};
  dr_model *m = tu_model(sets, TU_N(sets));
  double mm = 5, L = 0.150, r = 0.0145, h = 0.030;
  double Ixx = 4 * mm * (L * L / 2) + 4 * mm * (3 * r * r + h * h) / 12;
  double Izz = 4 * mm * L * L + 4 * mm * r * r / 2;
  fprintf(stderr, "   Ixx %.6e (analytic %.6e), Izz %.6e (analytic %.6e)\n", m->inertia[0], Ixx, m->inertia[8], Izz);
  ENSURE_NEAR(m->inertia[0], Ixx, 0.005 * Ixx);
  ENSURE_NEAR(m->inertia[4], Ixx, 0.005 * Ixx);
  ENSURE_NEAR(m->inertia[8], Izz, 0.005 * Izz);
  ENSURE(fabs(m->inertia[1]) + fabs(m->inertia[2]) + fabs(m->inertia[5]) < 1e-12);
  free(m);
}

/* hub and battery only (equal masses), the battery hanging below: parallel-axis about the CoM */
static void hub_and_battery_parallel_axis(void) {
  const char *sets[] = {"rig.hub_mass=5", "rig.arm_mass=1e-4", "rig.gear_mass=1e-4", "rig.stage_mass=1e-4",
                        "rig.carriage_mass=1e-4", "battery.mass=5", "rig.motor_mass=1e-4"};
  dr_model *m = tu_model(sets, TU_N(sets));
  /* hub 100 x 60 x 40 mm at z = 0; battery 75 x 35 x 35 mm centred at z = -0.0675 */
  double a = 0.1, b = 0.06, c = 0.04, ba = 0.075, bb = 0.035, bc = 0.035, d = 0.0675;
  double Ixx = 5 * (b * b + c * c) / 12 + 5 * (bb * bb + bc * bc) / 12 + 2 * 5 * (d / 2) * (d / 2);
  double Izz = 5 * (a * a + b * b) / 12 + 5 * (ba * ba + bb * bb) / 12;
  fprintf(stderr, "   Ixx %.6e (analytic %.6e), Izz %.6e (analytic %.6e), CoM z %.5f (analytic %.5f)\n", m->inertia[0], Ixx,
          m->inertia[8], Izz, m->com[2], -d / 2);
  ENSURE_NEAR(m->inertia[0], Ixx, 0.01 * Ixx);
  ENSURE_NEAR(m->inertia[8], Izz, 0.01 * Izz);
  ENSURE_NEAR(m->com[2], -d / 2, 0.01 * d);
  free(m);
}

/* rig.inertia_scale scales each body's own inertia; the system adds the parallel-axis terms */
static void inertia_scale(void) {
  const char *one[] = {"rig.inertia_scale=1"}, *two[] = {"rig.inertia_scale=2"};
  dr_model *a = tu_model(one, 1), *b = tu_model(two, 1);
  for (int k = 0; k < DR_NBODY; k++) ENSURE_NEAR(b->body[k].inertia[0], 2 * a->body[k].inertia[0], 1e-15);
  double pa = 0, pb = 0; /* parallel-axis part of the system Ixx is unchanged */
  for (int k = 0; k < DR_NBODY; k++) {
    pa += a->body[k].inertia[0];
    pb += b->body[k].inertia[0];
  }
  ENSURE_NEAR(b->inertia[0] - pb, a->inertia[0] - pa, 1e-12);
  ENSURE(b->inertia[0] > 1.5 * a->inertia[0]);
  free(a);
  free(b);
}

static void quad7_file_equals_the_defaults(void) {
  char path[1024], err[1024];
  snprintf(path, sizeof path, "%s/config/rig/quad7.yaml", src_dir());
  dr_spec a, b = dr_default_spec();
  ENSURE(dr_config_load_spec(path, NULL, 0, &a, err, sizeof err) == 0);
  const char *diff = NULL;
  int same = dr_spec_equal(&a, &b, &diff);
  if (!same) fprintf(stderr, "   differs at %s\n", diff);
  ENSURE(same);
}

static void write_file(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  fputs(text, f);
  fclose(f);
}

static void nested_dotted_and_include(void) {
  char err[1024];
  write_file("cfg_base.yaml", "release:\n  height: 7.5\n  roll: 3\nground: {friction: 0.3}\n");
  write_file("cfg_top.yaml", "include: cfg_base.yaml\nrelease.roll: 4\nrelease.omega: [1, 2, 3]\n");
  dr_spec s;
  ENSURE(dr_config_load_spec("cfg_top.yaml", NULL, 0, &s, err, sizeof err) == 0);
  ENSURE(s.release_height == 7.5);
  ENSURE(s.release_roll == 4); /* the including file wins */
  ENSURE(s.ground_friction == 0.3);
  ENSURE(s.release_omega[2] == 3);
  const char *sets[] = {"release.roll=-2"};
  ENSURE(dr_config_load_spec("cfg_top.yaml", sets, 1, &s, err, sizeof err) == 0);
  ENSURE(s.release_roll == -2); /* --set wins over files */
}

static void config_errors_name_file_line_key_value(void) {
  char err[1024];
  dr_spec s;
  write_file("cfg_bad1.yaml", "release:\n  hieght: 15\n");
  ENSURE(dr_config_load_spec("cfg_bad1.yaml", NULL, 0, &s, err, sizeof err) != 0);
  fprintf(stderr, "   %s\n", err);
  ENSURE(strstr(err, "cfg_bad1.yaml:2") && strstr(err, "release.hieght") && strstr(err, "15"));
  write_file("cfg_bad2.yaml", "ground:\n  friction: lots\n");
  ENSURE(dr_config_load_spec("cfg_bad2.yaml", NULL, 0, &s, err, sizeof err) != 0);
  fprintf(stderr, "   %s\n", err);
  ENSURE(strstr(err, "cfg_bad2.yaml:2") && strstr(err, "ground.friction") && strstr(err, "lots"));
  write_file("cfg_bad3.yaml", "release: [1, 2\n");
  ENSURE(dr_config_load_spec("cfg_bad3.yaml", NULL, 0, &s, err, sizeof err) != 0);
  fprintf(stderr, "   %s\n", err);
  ENSURE(strstr(err, "cfg_bad3.yaml") && strstr(err, "YAML"));
  write_file("cfg_bad4.yaml", "include: nowhere.yaml\n");
  ENSURE(dr_config_load_spec("cfg_bad4.yaml", NULL, 0, &s, err, sizeof err) != 0);
  fprintf(stderr, "   %s\n", err);
  ENSURE(strstr(err, "cfg_bad4.yaml:1") && strstr(err, "nowhere.yaml"));
  const char *sets[] = {"stage.offset_y=0.03"}; /* beyond the default 20 mm travel */
  ENSURE(dr_config_load_spec(NULL, sets, 1, &s, err, sizeof err) != 0);
  fprintf(stderr, "   %s\n", err);
  ENSURE(strstr(err, "stage.offset_y") && strstr(err, "0.03") && strstr(err, "travel"));
}

int main(void) {
  RUN_TEST(masses_add_up_to_the_paper);
  RUN_TEST(motor_ring_inertia);
  RUN_TEST(hub_and_battery_parallel_axis);
  RUN_TEST(inertia_scale);
  RUN_TEST(quad7_file_equals_the_defaults);
  RUN_TEST(nested_dotted_and_include);
  RUN_TEST(config_errors_name_file_line_key_value);
  return TEST_SUMMARY();
}
