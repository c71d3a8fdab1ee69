/* test_dispersion.c: dispersion parsing (errors naming FILE:LINE and key), sampling
 * bounds and determinism, Latin-hypercube strata, inverse normal CDF, mass scale. */
#include <math.h>
#include <string.h>

#include "dispersion.h"
#include "dr_test.h"

static int add(dr_disp_set *s, const char *key, const char *text, char *err) {
  return dr_disp_add(s, key, text, "cfg.yaml:7", err, 1024);
}

/* the entry is rejected with a message naming the source and the key */
static void expect_error(const char *key, const char *text, const char *needle) {
  dr_disp_set s;
  char err[1024] = "";
  char want[256];
  dr_disp_init(&s);
  int rc = add(&s, key, text, err);
  snprintf(want, sizeof want, "cfg.yaml:7: dispersions.%s:", key);
  ENSURE(rc != 0);
  ENSURE(strstr(err, want) != NULL);
  if (needle) ENSURE(strstr(err, needle) != NULL);
  if (rc == 0 || !strstr(err, want) || (needle && !strstr(err, needle)))
    fprintf(stderr, "  %s: %s -> '%s'\n", key, text, err);
}

static void test_parse_errors(void) {
  expect_error("release.heigth", "uniform(1, 2)", "unknown key");
  expect_error("release.roll", "uniform(3, -3)", "not below");
  expect_error("release.roll", "uniform(2, 2)", "not below");
  expect_error("release.roll", "gauss(0, 1)", "not a distribution");
  expect_error("release.roll", "uniform(0)", "2 arguments");
  expect_error("release.roll", "normal(0, 0)", "sigma");
  expect_error("release.roll", "normal(0, -1)", "sigma");
  expect_error("release.roll", "normal(0, 100)", "range");
  expect_error("release.roll", "uniform(-200, 0)", "range");
  expect_error("release.roll", "truncnormal(0, 1, 2, 1)", "not below");
  expect_error("release.roll", "uniform(a, 1)", "not a number");
  expect_error("controller.mode", "choice([off, fly])", "fly");
  expect_error("controller.mode", "uniform(0, 3)", "enum");
  expect_error("ground.enabled", "normal(0, 1)", "boolean");
  expect_error("release.omega.w", "normal(0, 1)", "unknown key");
  expect_error("release.height", "constant(-1)", "range");
  expect_error("rig.mass_scale", "uniform(0, 2)", "range");
  /* a vector dispersed whole and per component */
  dr_disp_set s;
  char err[1024];
  dr_disp_init(&s);
  ENSURE(add(&s, "release.omega", "normal(0, 5)", err) == 0);
  ENSURE(add(&s, "release.omega.y", "normal(0, 1)", err) != 0);
  ENSURE(strstr(err, "release.omega") != NULL);
}

static void test_dims_and_columns(void) {
  dr_disp_set s;
  char err[1024], name[64];
  const char *unit;
  dr_disp_init(&s);
  ENSURE(add(&s, "release.height", "choice([15, 25])", err) == 0);
  ENSURE(add(&s, "release.omega", "normal(0, 5)", err) == 0);
  ENSURE(add(&s, "imu.gyro_bias.z", "uniform(-0.1, 0.1)", err) == 0);
  ENSURE(add(&s, "controller.mode", "choice([off, roll_pitch])", err) == 0);
  ENSURE(add(&s, "sim.contact_substeps", "uniform(2, 20)", err) == 0);
  ENSURE(s.n == 5 && s.ndims == 7);
  dr_disp_column(&s, 0, name, sizeof name, &unit);
  ENSURE(!strcmp(name, "p_release_height") && !strcmp(unit, "m"));
  dr_disp_column(&s, 2, name, sizeof name, &unit);
  ENSURE(!strcmp(name, "p_release_omega_y") && !strcmp(unit, "deg/s"));
  dr_disp_column(&s, 4, name, sizeof name, NULL);
  ENSURE(!strcmp(name, "p_imu_gyro_bias_z"));
  /* a later entry for the same key replaces it in place (an include overridden) */
  ENSURE(add(&s, "release.height", "choice([5, 10])", err) == 0);
  ENSURE(s.n == 5 && s.d[0].choice[0] == 5);
  double v[16], w[16];
  for (uint64_t d = 0; d < 200; d++) {
    dr_disp_sample(&s, NULL, 42, d, v);
    dr_disp_sample(&s, NULL, 42, d, w);
    ENSURE(memcmp(v, w, sizeof(double) * (size_t)s.ndims) == 0); /* pure function of (seed, draw) */
    ENSURE(v[0] == 5 || v[0] == 10);
    ENSURE(v[4] >= -0.1 && v[4] <= 0.1);
    ENSURE(v[5] == 0 || v[5] == 3);            /* enum index */
    ENSURE(v[6] == floor(v[6]) && v[6] >= 2 && v[6] <= 20); /* rounded integer */
    dr_spec sp = dr_default_spec();
    dr_disp_apply(&s, v, &sp);
    ENSURE(sp.release_height == v[0] && sp.release_omega[2] == v[3] && sp.imu_gyro_bias[2] == v[4]);
    ENSURE(sp.controller_mode == (int)v[5] && sp.sim_contact_substeps == (int)v[6]);
  }
  dr_disp_sample(&s, NULL, 43, 0, w);
  dr_disp_sample(&s, NULL, 42, 0, v);
  ENSURE(memcmp(v, w, sizeof(double) * (size_t)s.ndims) != 0);
}

static void test_truncnormal_bounds(void) {
  dr_disp_set s;
  char err[1024];
  dr_disp_init(&s);
  ENSURE(add(&s, "release.pitch", "truncnormal(0, 2, -3, 3)", err) == 0);
  ENSURE(add(&s, "battery.mass", "normal(0.20, 0.005)", err) == 0);
  double sum = 0, v[2];
  int n = 4000;
  for (int d = 0; d < n; d++) {
    dr_disp_sample(&s, NULL, 9, (uint64_t)d, v);
    ENSURE(v[0] >= -3 && v[0] <= 3);
    sum += v[1];
  }
  ENSURE_NEAR(sum / n, 0.20, 0.0005);
}

static void test_plusminus(void) {
  expect_error("release.roll", "plusminus(3, 2)", "0 <= a < b");
  expect_error("release.roll", "plusminus(-1, 2)", "0 <= a < b");
  expect_error("release.pitch", "plusminus(2, 100)", "range");
  dr_disp_set s;
  char err[1024];
  dr_disp_init(&s);
  ENSURE(add(&s, "release.roll", "plusminus(2, 3)", err) == 0);
  int neg = 0, pos = 0, inside = 1;
  for (int d = 0; d < 1000; d++) {
    double v;
    dr_disp_sample(&s, NULL, 3, (uint64_t)d, &v);
    inside &= fabs(v) >= 2 && fabs(v) <= 3;
    neg += v < 0;
    pos += v > 0;
  }
  ENSURE(inside);
  ENSURE(neg > 430 && pos > 430);
  /* LHS: 20 strata of u -> 10 strata of each sign */
  dr_disp_lhs l;
  int hit[20] = {0}, ok = 1;
  ENSURE(dr_disp_lhs_init(&l, &s, 3, 20) == 0);
  for (int d = 0; d < 20; d++) {
    double v;
    dr_disp_sample(&s, &l, 3, (uint64_t)d, &v);
    double u = v < 0 ? (1 - (fabs(v) - 2)) / 2 : (1 + (v - 2)) / 2; /* inverse of the map */
    int k = (int)floor(u * 20);
    if (k >= 0 && k < 20) hit[k]++;
  }
  for (int k = 0; k < 20; k++) ok &= hit[k] == 1;
  ENSURE(ok);
  dr_disp_lhs_free(&l);
}

static void test_mass_scale(void) {
  dr_disp_set s;
  char err[1024];
  dr_disp_init(&s);
  ENSURE(add(&s, "rig.mass_scale", "constant(1.5)", err) == 0);
  dr_spec a = dr_default_spec(), b = a;
  double v = 1.5;
  dr_disp_apply(&s, &v, &b);
  ENSURE_NEAR(b.battery_mass, 1.5 * a.battery_mass, 1e-15);
  ENSURE_NEAR(b.rig_hub_mass, 1.5 * a.rig_hub_mass, 1e-15);
  ENSURE_NEAR(b.rig_carriage_mass, 1.5 * a.rig_carriage_mass, 1e-15);
  ENSURE(b.release_height == a.release_height);
}

static void test_lhs(void) {
  dr_disp_set s;
  char err[1024];
  dr_disp_init(&s);
  ENSURE(add(&s, "release.roll", "uniform(-3, 3)", err) == 0);
  ENSURE(add(&s, "release.pitch", "normal(0, 2)", err) == 0);
  ENSURE(add(&s, "release.height", "choice([1, 2, 3, 4])", err) == 0);
  ENSURE(add(&s, "aero.cd_box", "truncnormal(1.1, 0.5, 1.0, 1.2)", err) == 0);
  size_t n = 40;
  dr_disp_lhs l;
  ENSURE(dr_disp_lhs_init(&l, &s, 5, n) == 0);
  int hit_u[40] = {0}, hit_n[40] = {0}, hit_t[40] = {0}, opt[5] = {0};
  for (size_t d = 0; d < n; d++) {
    double v[4];
    dr_disp_sample(&s, &l, 5, d, v);
    int ku = (int)floor((v[0] + 3) / 6 * (double)n);
    /* normal: stratum of its CDF value */
    int kn = (int)floor(0.5 * erfc(-v[1] / 2 / sqrt(2.0)) * (double)n);
    double a = (1.0 - 1.1) / 0.5, b = (1.2 - 1.1) / 0.5, z = (v[3] - 1.1) / 0.5;
    double Pa = 0.5 * erfc(-a / sqrt(2.0)), Pb = 0.5 * erfc(-b / sqrt(2.0)), Pz = 0.5 * erfc(-z / sqrt(2.0));
    int kt = (int)floor((Pz - Pa) / (Pb - Pa) * (double)n);
    if (ku >= 0 && ku < 40) hit_u[ku]++;
    if (kn >= 0 && kn < 40) hit_n[kn]++;
    if (kt >= 0 && kt < 40) hit_t[kt]++;
    if (v[2] >= 1 && v[2] <= 4) opt[(int)v[2]]++;
  }
  int ok_u = 1, ok_n = 1, ok_t = 1;
  for (int k = 0; k < 40; k++) {
    ok_u &= hit_u[k] == 1;
    ok_n &= hit_n[k] == 1;
    ok_t &= hit_t[k] == 1;
  }
  ENSURE(ok_u);
  ENSURE(ok_n);
  ENSURE(ok_t);
  ENSURE(opt[1] == 10 && opt[2] == 10 && opt[3] == 10 && opt[4] == 10); /* strata map evenly */
  dr_disp_lhs_free(&l);
}

static void test_ppf(void) {
  /* up to x = 5: beyond it p = Phi(x) rounds to 1 in double (the sampler mirrors upper
   * tails into the lower one, where erfc keeps the precision) */
  for (double x = -8; x <= 5; x += 0.37) {
    double p = 0.5 * erfc(-x / sqrt(2.0));
    ENSURE_NEAR(dr_norm_ppf(p), x, 1e-9 * (1 + fabs(x)));
  }
  ENSURE_NEAR(dr_norm_ppf(0.975), 1.959963984540054, 1e-12);
  ENSURE(dr_norm_ppf(0.5) == 0 || fabs(dr_norm_ppf(0.5)) < 1e-16);
}

int main(void) {
  RUN_TEST(test_parse_errors);
  RUN_TEST(test_dims_and_columns);
  RUN_TEST(test_truncnormal_bounds);
  RUN_TEST(test_plusminus);
  RUN_TEST(test_mass_scale);
  RUN_TEST(test_lhs);
  RUN_TEST(test_ppf);
  return TEST_SUMMARY();
}
