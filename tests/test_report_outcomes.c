/* test_report_outcomes.c: the report reads tip-over as outcomes.h defines it. A small
 * campaign file whose tipped_over holds 1, 0 and -1 (did not rest): the section-1 table
 * counts tipped over the determined trials only, shows the undetermined apart, and a height
 * at which no trial rested says "no verdict" instead of a 100 % tip-over. Labels from the
 * file: a campaign with `gear.model: compliant` set (not dispersed, no p_gear_model column)
 * is labelled compliant, and without a cfg_controller_mode column the device-on group is
 * named by the file's campaign.device_mode; section 6 plots the arm set (arm + motor + prop),
 * so a file where only props touch is not "no load". A continuous release height gets binned tables
 * only (no table of one row per exact height), and in a sweep file (a `design` column) the
 * McNemar pairs are (design point, draw), never two points' trials of one draw. A thrust
 * scenario without ground (flight.enabled, ground.enabled false) gets the flight section
 * (recovered and recovered-within-T counts with Wilson intervals) and no impact sections,
 * tip-over or paper Table 3. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dr_test.h"
#include "h5log.h"
#include "plot.h"
#include "report.h"

/* a campaign file at path with schema s (finished) and the meta of a test campaign: config
 * campaign.yaml text, seed, n_trials planned; NULL (a failed check) when it cannot be made */
static dr_h5 *create_file(const char *path, const dr_schema *s, const char *config_yaml, uint64_t seed, int n_trials) {
  dr_h5_meta m;
  memset(&m, 0, sizeof m);
  m.version = "0.1.0-test";
  m.config_yaml = config_yaml;
  m.seed = seed;
  m.n_trials = n_trials;
  m.shard = "0/1";
  m.created = "2024-05-01T12:34:56Z";
  dr_h5 *h = NULL;
  char err[1024] = "";
  ENSURE(dr_h5_create(path, 1, &m, s, &h, err, sizeof err) == 0);
  return h;
}

/* the report of the campaign file h5 into dir (removed first), vector figures as vector
 * says (0: none); its report.md (free it), NULL (a failed check) when there is none */
static char *report_md(const char *h5, const char *dir, int vector) {
  char cmd[600];
  snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
  ENSURE(system(cmd) == 0);
  dr_report_opts o = dr_default_report_opts();
  o.input = h5;
  o.out_dir = dir;
  o.vector = vector;
  char err[2048] = "";
  int rc = dr_report_write(&o, err, sizeof err);
  if (rc) fprintf(stderr, "  %s\n", err);
  ENSURE(rc == DR_REPORT_OK);
  char md_path[600];
  snprintf(md_path, sizeof md_path, "%s/report.md", dir);
  char *md = dr_test_slurp(md_path, NULL);
  ENSURE(md != NULL);
  return md;
}

enum { NPER = 20 }; /* trials per height */

/* height 15 m: i % 4 == 0 tipped, == 1 did not rest, else upright; 25 m: none rested */
static int tip_code(int h, int i) {
  if (h == 1) return -1;
  return i % 4 == 0 ? 1 : i % 4 == 1 ? -1 : 0;
}

static void write_file(const char *path) {
  dr_schema s;
  dr_schema_init(&s);
  int c_idx = dr_schema_add(&s, "index", DR_COL_I32, 1, "-", NULL);
  int c_st = dr_schema_add(&s, "status", DR_COL_I32, 1, "-", NULL);
  int c_draw = dr_schema_add(&s, "draw", DR_COL_I32, 1, "-", NULL);
  int c_h = dr_schema_add(&s, "cfg_release_height", DR_COL_F64, 1, "m", NULL);
  int c_ret = dr_schema_add(&s, "retained", DR_COL_I32, 1, "-", NULL);
  int c_mt = dr_schema_add(&s, "max_tilt", DR_COL_F64, 1, "deg", NULL);
  int c_rest = dr_schema_add(&s, "rested", DR_COL_I32, 1, "-", NULL);
  int c_tip = dr_schema_add(&s, "tipped_over", DR_COL_I32, 1, "-", NULL);
  dr_schema_finish(&s);
  dr_h5 *h = create_file(path, &s, "campaign:\n  trials: 40\n", 3, 2 * NPER);
  char err[1024] = "";
  char *rows = calloc(2 * NPER, s.row_size);
  for (int k = 0; k < 2 * NPER; k++) {
    void *r = rows + (size_t)k * s.row_size;
    int hh = k / NPER, i = k % NPER, t = tip_code(hh, i);
    *dr_row_i32(&s, r, 0, c_idx) = k;
    *dr_row_i32(&s, r, 0, c_st) = 0;
    *dr_row_i32(&s, r, 0, c_draw) = k;
    *dr_row_f64(&s, r, 0, c_h) = hh ? 25.0 : 15.0;
    *dr_row_i32(&s, r, 0, c_ret) = 1;
    *dr_row_f64(&s, r, 0, c_mt) = 5.0;
    *dr_row_i32(&s, r, 0, c_rest) = t >= 0;
    *dr_row_i32(&s, r, 0, c_tip) = t;
  }
  ENSURE(dr_h5_append(h, rows, 2 * NPER, err, sizeof err) == 0);
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  free(rows);
}

static void test_tip_undetermined(void) {
  const char *h5 = "test_report_outcomes.h5", *dir = "rep_outcomes_out";
  write_file(h5);
  char *md = report_md(h5, dir, 0);
  if (!md) return;
  /* 15 m: 5 tipped of the 15 determined (33.3 %), 5 undetermined */
  const char *row15 = strstr(md, "| 15 m |");
  ENSURE(row15 && strstr(row15, "| 5 of 15 | 33.33 %") && strstr(row15, "| 5 |"));
  /* 25 m: no trial rested: no verdict, never "20 of 20" */
  const char *row25 = strstr(md, "| 25 m |");
  ENSURE(row25 && strstr(row25, "| 0 of 0 | no verdict | 20 |"));
  ENSURE(strstr(md, "20 of 20") == NULL);
  ENSURE(strstr(md, "undetermined: 25 of 40") != NULL);
  free(md);
}

/* paired, compliant gear not dispersed, no cfg_controller_mode column */
static void write_gear_file(const char *path) {
  dr_schema s;
  dr_schema_init(&s);
  int c_idx = dr_schema_add(&s, "index", DR_COL_I32, 1, "-", NULL);
  int c_st = dr_schema_add(&s, "status", DR_COL_I32, 1, "-", NULL);
  int c_draw = dr_schema_add(&s, "draw", DR_COL_I32, 1, "-", NULL);
  int c_dev = dr_schema_add(&s, "device", DR_COL_I32, 1, "-", NULL);
  int c_h = dr_schema_add(&s, "cfg_release_height", DR_COL_F64, 1, "m", NULL);
  int c_ret = dr_schema_add(&s, "retained", DR_COL_I32, 1, "-", NULL);
  int c_share = dr_schema_add(&s, "loads_gear_share", DR_COL_F64, 1, "-", NULL);
  int c_arm = dr_schema_add(&s, "loads_per_arm_peak_force", DR_COL_F64, 4, "N", NULL);
  int c_bot = dr_schema_add(&s, "gear_bottomed", DR_COL_I32, 1, "-", NULL);
  int c_fail = dr_schema_add(&s, "gear_failed", DR_COL_I32, 1, "-", NULL);
  int c_tilt = dr_schema_add(&s, "tilt_at_impact", DR_COL_F64, 1, "deg", NULL);
  int c_ia = dr_schema_add(&s, "loads_arm_impulse", DR_COL_F64, 1, "N s", NULL);
  int c_im = dr_schema_add(&s, "loads_motor_impulse", DR_COL_F64, 1, "N s", NULL);
  int c_ip = dr_schema_add(&s, "loads_prop_impulse", DR_COL_F64, 1, "N s", NULL);
  dr_schema_finish(&s);
  dr_h5 *h = create_file(path, &s, "gear.model: compliant\ncampaign:\n  trials: 20\n  paired: true\n", 4, 2 * NPER);
  char err[1024] = "";
  char *rows = calloc(2 * NPER, s.row_size);
  for (int k = 0; k < 2 * NPER; k++) {
    void *r = rows + (size_t)k * s.row_size;
    *dr_row_i32(&s, r, 0, c_idx) = k;
    *dr_row_i32(&s, r, 0, c_st) = 0;
    *dr_row_i32(&s, r, 0, c_draw) = k / 2;
    *dr_row_i32(&s, r, 0, c_dev) = k % 2;
    *dr_row_f64(&s, r, 0, c_h) = 5.0 + k;
    *dr_row_i32(&s, r, 0, c_ret) = k % 3 != 0;
    *dr_row_f64(&s, r, 0, c_share) = 0.5;
    for (int a = 0; a < 4; a++) dr_row_f64(&s, r, 0, c_arm)[a] = 10.0 * a + k;
    *dr_row_i32(&s, r, 0, c_bot) = k > 10 ? 4 : 0;
    *dr_row_i32(&s, r, 0, c_fail) = k > 30;
    /* only the props touch: the arm set (arm + motor + prop) is loaded, arm and motor are not */
    *dr_row_f64(&s, r, 0, c_tilt) = 2.0 * k;
    *dr_row_f64(&s, r, 0, c_ia) = 0.0;
    *dr_row_f64(&s, r, 0, c_im) = 0.0;
    *dr_row_f64(&s, r, 0, c_ip) = 0.01 * k;
  }
  ENSURE(dr_h5_append(h, rows, 2 * NPER, err, sizeof err) == 0);
  ENSURE(dr_h5_write_attr_str(h, "/", "config_resolved",
                              "gear.model: compliant  # -; rigid: ...; compliant: ...\n"
                              "gear.stroke: 0.015  # m; travel\ngear.fail_force: 1.2e+03  # N; breaks\n"
                              "controller.mode: off  # -; mode\n",
                              err, sizeof err) == 0);
  ENSURE(dr_h5_write_attr_str(h, "/", "campaign_resolved",
                              "campaign.trials: 20\ncampaign.paired: true\ncampaign.device_mode: roll_only\n", err,
                              sizeof err) == 0);
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  free(rows);
}

static void test_labels_from_file(void) {
  const char *h5 = "test_report_gearcfg.h5", *dir = "rep_gearcfg_out";
  write_gear_file(h5);
  char *md = report_md(h5, dir, 0);
  if (!md) return;
  ENSURE(strstr(md, "| compliant gear | 40 |") != NULL);
  ENSURE(strstr(md, "rigid gear") == NULL);
  ENSURE(strstr(md, "every trial has `gear.model: compliant` (not dispersed); `gear.stroke` 0.015 m") != NULL);
  ENSURE(strstr(md, "`p_gear_model`") == NULL); /* not listed as a missing column */
  ENSURE(strstr(md, "device on (roll_only)") != NULL);
  /* section 6 plots the arm set: props only loaded is a load, not "no load" */
  ENSURE(strstr(md, "](scatter_tilt_arm.png)") != NULL && strstr(md, "No load on") == NULL);
  free(md);
}

/* continuous heights (the gear file: 40 distinct) give binned paired / orientation tables */
static void test_continuous_binned(void) {
  char *md = dr_test_slurp("rep_gearcfg_out/report.md", NULL);
  ENSURE(md != NULL);
  if (!md) return;
  ENSURE(strstr(md, "Per exact height") == NULL);
  ENSURE(strstr(md, "| 5 | ") == NULL && strstr(md, "| 44 | ") == NULL); /* no row per exact height */
  const char *p22 = strstr(md, "### 2.2 Paired effect");
  ENSURE(p22 && strstr(p22, "| 5-12.8 m | 4 |") != NULL); /* 4 pairs in the first of 5 quantile bins */
  free(md);
}

static void write_sweep_file(const char *path) {
  dr_schema s;
  dr_schema_init(&s);
  int c_idx = dr_schema_add(&s, "index", DR_COL_I32, 1, "-", NULL);
  int c_st = dr_schema_add(&s, "status", DR_COL_I32, 1, "-", NULL);
  int c_draw = dr_schema_add(&s, "draw", DR_COL_I32, 1, "-", NULL);
  int c_dev = dr_schema_add(&s, "device", DR_COL_I32, 1, "-", NULL);
  int c_h = dr_schema_add(&s, "cfg_release_height", DR_COL_F64, 1, "m", NULL);
  int c_ret = dr_schema_add(&s, "retained", DR_COL_I32, 1, "-", NULL);
  int c_des = dr_schema_add(&s, "design", DR_COL_I32, 1, "-", NULL);
  dr_schema_finish(&s);
  dr_h5 *h = create_file(path, &s, "campaign:\n  trials: 10\n  paired: true\n", 5, 40);
  char err[1024] = "";
  char *rows = calloc(40, s.row_size);
  for (int k = 0; k < 40; k++) {
    void *r = rows + (size_t)k * s.row_size;
    int des = k / 20, draw = (k % 20) / 2, dev = k % 2;
    *dr_row_i32(&s, r, 0, c_idx) = k;
    *dr_row_i32(&s, r, 0, c_st) = 0;
    *dr_row_i32(&s, r, 0, c_draw) = draw;
    *dr_row_i32(&s, r, 0, c_dev) = dev;
    *dr_row_f64(&s, r, 0, c_h) = 15.0;
    /* off: retained on even draws; on: always at point 0, never at point 1 */
    *dr_row_i32(&s, r, 0, c_ret) = dev ? des == 0 : draw % 2 == 0;
    *dr_row_i32(&s, r, 0, c_des) = des;
  }
  ENSURE(dr_h5_append(h, rows, 40, err, sizeof err) == 0);
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  free(rows);
}

static void test_sweep_pairs(void) {
  const char *h5 = "test_report_sweeppairs.h5";
  write_sweep_file(h5);
  char *md = report_md(h5, "rep_sweeppairs_out", 0);
  if (!md) return;
  /* 2 points x 10 draws: 20 pairs, b = 5 (point 1, even draws), c = 5 (point 0, odd draws) */
  ENSURE(strstr(md, "over 20 paired draws b = 5 pairs kept their attitude only with the device off and c = 5") != NULL);
  ENSURE(strstr(md, "| all | 20 | 5 | 5 | 5 | 5 |") != NULL || strstr(md, "| 15 m | 20 | 5 | 5 | 5 | 5 |") != NULL);
  free(md);
}

static void write_flight_file(const char *path) {
  dr_schema s;
  dr_schema_init(&s);
  int c_idx = dr_schema_add(&s, "index", DR_COL_I32, 1, "-", NULL);
  int c_st = dr_schema_add(&s, "status", DR_COL_I32, 1, "-", NULL);
  int c_draw = dr_schema_add(&s, "draw", DR_COL_I32, 1, "-", NULL);
  int c_dev = dr_schema_add(&s, "device", DR_COL_I32, 1, "-", NULL);
  int c_ret = dr_schema_add(&s, "retained", DR_COL_I32, 1, "-", NULL);
  int c_tip = dr_schema_add(&s, "tipped_over", DR_COL_I32, 1, "-", NULL);
  int c_fp = dr_schema_add(&s, "first_contact_part", DR_COL_I32, 1, "-", NULL);
  int c_pk = dr_schema_add(&s, "loads_arm_peak_force", DR_COL_F64, 1, "N", NULL);
  int c_rt = dr_schema_add(&s, "flight_recovery_time", DR_COL_F64, 1, "s", NULL);
  int c_mt = dr_schema_add(&s, "flight_max_tilt_after_failure", DR_COL_F64, 1, "deg", NULL);
  int c_re = dr_schema_add(&s, "flight_rotor_energy", DR_COL_F64, 1, "J", NULL);
  dr_schema_finish(&s);
  dr_h5 *h = create_file(path, &s, "campaign:\n  trials: 10\n  paired: true\n", 6, 20);
  char err[1024] = "";
  char *rows = calloc(20, s.row_size);
  for (int k = 0; k < 20; k++) {
    void *r = rows + (size_t)k * s.row_size;
    int dev = k % 2, j = k / 2;
    *dr_row_i32(&s, r, 0, c_idx) = k;
    *dr_row_i32(&s, r, 0, c_st) = 0;
    *dr_row_i32(&s, r, 0, c_draw) = j;
    *dr_row_i32(&s, r, 0, c_dev) = dev;
    *dr_row_i32(&s, r, 0, c_ret) = dev;
    *dr_row_i32(&s, r, 0, c_tip) = -1;
    *dr_row_i32(&s, r, 0, c_fp) = 6; /* none */
    *dr_row_f64(&s, r, 0, c_pk) = 0.0;
    /* off: recovered in 2 of 10 (1.5, 2.5 s); on: every one, 0.25 j s */
    *dr_row_f64(&s, r, 0, c_rt) = dev ? 0.25 * j : j == 3 ? 1.5 : j == 7 ? 2.5 : NAN;
    *dr_row_f64(&s, r, 0, c_mt) = dev ? 10.0 + j : 40.0 + j;
    *dr_row_f64(&s, r, 0, c_re) = 700.0 + j;
  }
  ENSURE(dr_h5_append(h, rows, 20, err, sizeof err) == 0);
  ENSURE(dr_h5_write_attr_str(h, "/", "config_resolved",
                              "ground.enabled: false  # -; vacuum\nflight.enabled: true  # -; rotors\n"
                              "flight.detect_delay: 0.05  # s\nflight.recovery_tilt: 2  # deg\n"
                              "failure.mode: motor_out  # -; mode\nfailure.time: 1  # s\nfailure.motors: 1  # -\n",
                              err, sizeof err) == 0);
  ENSURE(dr_h5_finish(h, err, sizeof err) == 0);
  free(rows);
}

static void test_flight_section(void) {
  const char *h5 = "test_report_flight.h5";
  write_flight_file(h5);
  char *md = report_md(h5, "rep_flight_out", DR_PLOT_SVG); /* every figure also as SVG with its data as CSV */
  if (!md) return;
  const char *f = strstr(md, "## Flight after the failure");
  ENSURE(f != NULL);
  if (f) {
    /* within 0.5 / 1 / 2 s: off 0 / 0 / 1 of 10; on 3 / 5 / 9 of 10 */
    ENSURE(strstr(f, "| device off | 10 | 2: 20.00 % (5.67 % - 50.98 %) | 0: 0.00 % (0.00 % - 27.75 %) | "
                     "0: 0.00 % (0.00 % - 27.75 %) | 1: 10.00 % (1.79 % - 40.42 %) |") != NULL);
    ENSURE(strstr(f, "| device on | 10 | 10: 100.00 % (72.25 % - 100.00 %) | 3: 30.00 %") != NULL);
    ENSURE(strstr(f, "| 5: 50.00 %") != NULL && strstr(f, "| 9: 90.00 %") != NULL);
    ENSURE(strstr(f, "`failure.mode: motor_out`, `failure.motors` 1, `failure.time` 1 s") != NULL);
  }
  ENSURE(strstr(md, "## 3. Impact loads per part class\n\nDoes not apply") != NULL);
  ENSURE(strstr(md, "Does not apply: the paper's Table 3") != NULL);
  ENSURE(strstr(md, "Tip-over does not apply") != NULL && strstr(md, "No trial came to rest") == NULL);
  ENSURE(strstr(md, "no load") == NULL && strstr(md, "No load") == NULL);
  free(md);
  /* the flight figure as SVG beside the PNG, and its data: 20 values of the largest tilt */
  char *svg = dr_test_slurp("rep_flight_out/flight_max_tilt.svg", NULL);
  char *csv = dr_test_slurp("rep_flight_out/flight_max_tilt.csv", NULL);
  ENSURE(svg && strncmp(svg, "<?xml", 5) == 0 && strstr(svg, "<svg") != NULL);
  ENSURE(csv && strstr(csv, "# Largest tilt after the failure; x: tilt (deg)") == csv && strstr(csv, "\nseries,value\n"));
  int rows = 0;
  for (const char *p = csv ? strstr(csv, "series,value\n") : NULL; p && (p = strchr(p, '\n')) && p[1]; p++) rows++;
  ENSURE(rows == 20);
  free(svg);
  free(csv);
}

int main(void) {
  RUN_TEST(test_tip_undetermined);
  RUN_TEST(test_labels_from_file);
  RUN_TEST(test_continuous_binned);
  RUN_TEST(test_sweep_pairs);
  RUN_TEST(test_flight_section);
  return TEST_SUMMARY();
}
