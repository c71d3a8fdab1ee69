/* test_spec_si.c: the SI copy of the spec (dr_spec_si, src/spec.h): every unit string of the
 * key table has a DR_SPEC_UNITS row, degrees become radians, g becomes m/s^2 with the
 * scenario's gravity, SI keys are copied bit for bit, and dr_model_build fills dr_model.si. */
#include <math.h>
#include <string.h>

#include <droprig/model.h>
#include <droprig/spec.h>

#include "dr_test.h"
#include "mathx.h"

/* a double field of s (dr_spec or dr_spec_si: the same generated layout) at a key's offset */
static double field(const void *s, const dr_spec_key *k, int comp) {
  return ((const double *)((const char *)s + k->offset))[comp];
}

static void test_every_unit_known(void) {
  int n;
  const dr_spec_key *keys = dr_spec_keys(&n);
  ENSURE(sizeof(dr_spec_si) == sizeof(dr_spec));
  for (int i = 0; i < n; i++) {
    const dr_spec_unit *u = dr_spec_unit_find(keys[i].unit);
    if (!u) fprintf(stderr, "key %s: unit '%s' is not in DR_SPEC_UNITS\n", keys[i].key, keys[i].unit);
    ENSURE(u != NULL);
    /* an int key cannot hold a converted value */
    if (u && keys[i].kind == DR_KIND_I) ENSURE(u->factor == 1.0 && !u->per_gravity);
  }
  ENSURE(dr_spec_unit_find("mm") == NULL && dr_spec_unit_find(NULL) == NULL);
  ENSURE(!strcmp(dr_spec_unit_find("deg")->si_unit, "rad"));
  ENSURE(!strcmp(dr_spec_unit_find("deg/s")->si_unit, "rad/s"));
  ENSURE(!strcmp(dr_spec_unit_find("g")->si_unit, "m/s^2"));
}

static void test_conversions(void) {
  dr_spec s = dr_default_spec();
  s.release_roll = 30.0;
  s.release_pitch = -90.0;
  s.release_omega[0] = 180.0;
  s.release_omega[2] = -360.0;
  s.controller_latch_out = 2.0;
  s.imu_gyro_noise = 0.5;
  s.controller_landing_accel = 3.0;
  s.sim_gravity = 9.0;
  s.release_height = 12.5;
  dr_spec_si si;
  memset(&si, 0x5a, sizeof si);
  dr_spec_to_si(&s, &si);
  ENSURE_NEAR(si.release_roll, DR_PI / 6.0, 1e-15);
  ENSURE_NEAR(si.release_pitch, -DR_PI / 2.0, 1e-15);
  ENSURE_NEAR(si.release_omega[0], DR_PI, 1e-15);
  ENSURE(si.release_omega[1] == 0.0);
  ENSURE_NEAR(si.release_omega[2], -2.0 * DR_PI, 1e-15);
  ENSURE_NEAR(si.controller_latch_out, 2.0 * DR_PI / 180.0, 1e-17);
  ENSURE_NEAR(si.imu_gyro_noise, 0.5 * DR_PI / 180.0, 1e-17);
  ENSURE(si.controller_landing_accel == 27.0); /* 3 g of this scenario's 9 m/s^2 */
  ENSURE(si.release_height == 12.5 && si.sim_gravity == 9.0);
  ENSURE(si.controller_mode == s.controller_mode && si.stage_microsteps == s.stage_microsteps &&
         si.stage_homing == s.stage_homing);
  /* every F and V key: x factor (x gravity for g), SI units copied bit for bit */
  int n, converted = 0;
  const dr_spec_key *keys = dr_spec_keys(&n);
  for (int i = 0; i < n; i++) {
    const dr_spec_key *k = &keys[i];
    if (k->kind != DR_KIND_F && k->kind != DR_KIND_V) continue;
    const dr_spec_unit *u = dr_spec_unit_find(k->unit);
    if (!u) continue;
    for (int c = 0; c < (k->kind == DR_KIND_V ? 3 : 1); c++) {
      double v = field(&s, k, c), want = u->per_gravity ? v * s.sim_gravity : v * u->factor;
      ENSURE(memcmp(&want, (const char *)&si + k->offset + (size_t)c * sizeof(double), sizeof want) == 0);
      if (u->factor != 1.0 || u->per_gravity) converted += v != 0.0;
    }
  }
  ENSURE(converted >= 8); /* the deg, deg/s, deg/s/sqrt(Hz) and g keys set above (and defaults) */
}

static void test_model_holds_si(void) {
  dr_spec s = dr_default_spec();
  s.release_roll = 12.0;
  s.release_yaw = -45.0;
  s.release_omega[1] = 90.0;
  static dr_model m;
  char err[256];
  ENSURE(dr_model_build(&s, &m, err, sizeof err) == 0);
  dr_spec_si si;
  dr_spec_to_si(&s, &si);
  ENSURE(memcmp(&m.si, &si, sizeof si) == 0);
  ENSURE(m.spec.release_roll == 12.0); /* the spec keeps the user's degrees */
  ENSURE_NEAR(m.si.release_roll, 12.0 * DR_PI / 180.0, 1e-16);
  ENSURE(m.roll0 == m.si.release_roll && m.yaw0 == m.si.release_yaw && m.omega0[1] == m.si.release_omega[1]);
  ENSURE_NEAR(m.omega0[1], DR_PI / 2.0, 1e-15);
}

int main(void) {
  RUN_TEST(test_every_unit_known);
  RUN_TEST(test_conversions);
  RUN_TEST(test_model_holds_si);
  return TEST_SUMMARY();
}
