/* test_report.c: `droprig report` on a synthetic campaign written with the h5log writer
 * exactly per the campaign file contract (and on a real smoke campaign when
 * `droprig campaign` works): section headings in both formats, every PNG decodes with the
 * expected size and is not blank, the printed retention / paired / orientation / load
 * numbers equal /summary, trials.csv has one line per trial, a foreign file and an existing
 * report folder without --force exit 2 (via $DROPRIG_BIN) leaving the old report untouched,
 * files without /summary or optional columns still give a report that says what is
 * missing, and a missing paper table is reported instead of failing. Section 8 (filmstrips):
 * through a stand-in renderer (which trials, labels, image sizes in md/html, a failed trial),
 * and with the real `droprig report` on the smoke campaign (filmstrip_off/on.png decode at
 * 4x3 tiles of 320x240 and are not blank, --no-render, no EGL, --force over filmstrips) and on
 * the synthetic file (its trials cannot be re-run: the section says so).
 *
 * `test_report --big N` writes an N-trial synthetic campaign and times the report on it
 * (not part of ctest). Files are written in the working directory (ctest: build/tests). */
#define _POSIX_C_SOURCE 200809L
#include <cairo.h>
#include <fontconfig/fontconfig.h>
#include <hdf5.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <droprig/model.h>

#include "dr_test.h"
#include "h5log.h"
#include "plot.h"
#include "report.h"
#include "stats.h"

#define Z95 1.959963984540054

/* ------------------------------------------------------------ small helpers */

static uint64_t mix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/* uniform [0,1) from (index, stream) */
static double urand(int index, int stream) {
  return (double)(mix64(((uint64_t)index << 8) ^ (uint64_t)stream) >> 11) * 0x1.0p-53;
}

static int file_exists(const char *p) {
  struct stat st;
  return stat(p, &st) == 0;
}

static void rm_rf(const char *dir) {
  char cmd[1200];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  if (system(cmd) != 0) fprintf(stderr, "warning: %s failed\n", cmd);
}

static int run(const char *cmd) {
  int st = system(cmd);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static const char *bin(void) {
  const char *b = getenv("DROPRIG_BIN");
  return b && b[0] ? b : NULL;
}

static const char *source_dir(void) {
  const char *s = getenv("DROPRIG_SOURCE_DIR");
  return s && s[0] ? s : NULL;
}

/* ------------------------------------------------------------ synthetic campaign */

enum { ND_DEFAULT = 60 }; /* draws per height */

typedef struct syn {
  dr_schema s;
  int c_index, c_status, c_draw, c_device, c_height, c_mode, c_p_roll, c_p_bat;
  int c_fall, c_speed, c_tilt, c_max_tilt, c_roll, c_pitch, c_final, c_first, c_orient;
  int c_mass, c_com, c_inertia, c_imp[5], c_peak[5], c_moment, c_damaged, c_share;
  int c_total_imp, c_retained, c_settling, c_energy, c_steps;
} syn;

/* the synthetic file is one written before the prop class: five classes, on purpose (the
 * report reads the classes a file has; check_summary_numbers uses rig.h's list) */
static const char *const parts[5] = {"hub", "arm", "motor", "gear", "stage"};

static void syn_schema(syn *y, int full) {
  dr_schema *s = &y->s;
  char name[64];
  dr_schema_init(s);
  y->c_index = dr_schema_add(s, "index", DR_COL_I32, 1, "-", "trial index");
  y->c_status = dr_schema_add(s, "status", DR_COL_I32, 1, "-", "0 ok, 1 nan, 2 no_contact, 3 error");
  y->c_draw = dr_schema_add(s, "draw", DR_COL_I32, 1, "-", "dispersion draw");
  y->c_device = dr_schema_add(s, "device", DR_COL_I32, 1, "-", "0 off, 1 on");
  y->c_height = dr_schema_add(s, "cfg_release_height", DR_COL_F64, 1, "m", "release height");
  y->c_mode = dr_schema_add(s, "cfg_controller_mode", DR_COL_I32, 1, "-", "0 off 1 center 2 roll_only 3 roll_pitch");
  y->c_p_roll = dr_schema_add(s, "p_initial_roll", DR_COL_F64, 1, "deg", "dispersed");
  y->c_p_bat = dr_schema_add(s, "p_battery_mass", DR_COL_F64, 1, "kg", "dispersed");
  y->c_fall = dr_schema_add(s, "fall_time", DR_COL_F64, 1, "s", "");
  y->c_speed = dr_schema_add(s, "impact_speed", DR_COL_F64, 1, "m/s", "");
  y->c_tilt = dr_schema_add(s, "tilt_at_impact", DR_COL_F64, 1, "deg", "");
  y->c_max_tilt = dr_schema_add(s, "max_tilt", DR_COL_F64, 1, "deg", "");
  y->c_roll = dr_schema_add(s, "max_roll", DR_COL_F64, 1, "deg", "");
  y->c_pitch = dr_schema_add(s, "max_pitch", DR_COL_F64, 1, "deg", "");
  y->c_final = dr_schema_add(s, "final_tilt", DR_COL_F64, 1, "deg", "");
  y->c_first = dr_schema_add(s, "first_contact_part", DR_COL_I32, 1, "-", "");
  y->c_orient = dr_schema_add(s, "orientation_at_impact", DR_COL_I32, 1, "-", "");
  y->c_mass = dr_schema_add(s, "total_mass", DR_COL_F64, 1, "kg", "");
  y->c_com = dr_schema_add(s, "com", DR_COL_F64, 3, "m", "");
  y->c_inertia = dr_schema_add(s, "inertia", DR_COL_F64, 9, "kg m^2", "");
  for (int p = 0; p < 5; p++) {
    snprintf(name, sizeof name, "loads_%s_impulse", parts[p]);
    y->c_imp[p] = dr_schema_add(s, name, DR_COL_F64, 1, "N s", "");
    snprintf(name, sizeof name, "loads_%s_peak_force", parts[p]);
    y->c_peak[p] = dr_schema_add(s, name, DR_COL_F64, 1, "N", "");
  }
  y->c_moment = dr_schema_add(s, "loads_arm_root_moment_max", DR_COL_F64, 4, "N m", "");
  y->c_damaged = dr_schema_add(s, "loads_arms_damaged", DR_COL_I32, 1, "-", "");
  y->c_share = dr_schema_add(s, "loads_gear_share", DR_COL_F64, 1, "-", "");
  y->c_total_imp = dr_schema_add(s, "loads_total_impulse", DR_COL_F64, 3, "N s", "");
  y->c_steps = dr_schema_add(s, "steps", DR_COL_I32, 1, "-", "");
  y->c_retained = y->c_settling = y->c_energy = -1;
  if (full) {
    y->c_retained = dr_schema_add(s, "retained", DR_COL_I32, 1, "-", "tilt < 30 deg until contact");
    y->c_settling = dr_schema_add(s, "settling_time", DR_COL_F64, 1, "s", "");
    y->c_energy = dr_schema_add(s, "stage_energy", DR_COL_F64, 1, "J", "");
  }
  dr_schema_finish(s);
}

/* trial index = (height * nd + draw) * 2 + device */
static void syn_row(const syn *y, void *rows, size_t r, int index, int nd) {
  const dr_schema *s = &y->s;
  int dev = index % 2, draw = (index / 2) % nd, hi = index / 2 / nd;
  double height = hi ? 25.0 : 15.0;
  int status = index % 37 == 5 ? 2 : index % 53 == 7 ? 1 : 0;
  *dr_row_i32(s, rows, r, y->c_index) = index;
  *dr_row_i32(s, rows, r, y->c_status) = status;
  *dr_row_i32(s, rows, r, y->c_draw) = draw;
  *dr_row_i32(s, rows, r, y->c_device) = dev;
  *dr_row_f64(s, rows, r, y->c_height) = height;
  *dr_row_i32(s, rows, r, y->c_mode) = dev ? 3 : 1;
  *dr_row_f64(s, rows, r, y->c_p_roll) = 2.0 + urand(draw, 1);
  *dr_row_f64(s, rows, r, y->c_p_bat) = 0.2 + 0.01 * urand(draw, 2);
  double u = urand(index, 3);
  /* device off: mostly tumbled; on: mostly level */
  double max_tilt = dev ? (u < 0.8 ? 2.0 + 20.0 * urand(index, 4) : 30.0 + 100.0 * urand(index, 4))
                        : (u < 0.3 ? 5.0 + 20.0 * urand(index, 4) : 30.0 + 150.0 * urand(index, 4));
  double tilt = max_tilt * (0.6 + 0.4 * urand(index, 5));
  double speed = sqrt(2.0 * 9.81 * height) * (0.9 + 0.05 * urand(index, 6));
  int orient = tilt < 30.0 ? 1 : tilt < 120.0 ? 2 : 3;
  double imp_total = 1.08 * speed * (1.0 + 0.1 * urand(index, 7));
  double share = orient == 1 ? 0.75 + 0.2 * urand(index, 8) : 0.05 + 0.2 * urand(index, 8);
  double rest = imp_total * (1.0 - share);
  double w[5] = {0.2 + urand(index, 9), 0.5 + urand(index, 10), 0.5 + urand(index, 11), 0.0,
                 0.1 * urand(index, 12)};
  double wsum = w[0] + w[1] + w[2] + w[4];
  double imp[5];
  for (int p = 0; p < 5; p++) imp[p] = p == 3 ? imp_total * share : rest * w[p] / wsum;
  *dr_row_f64(s, rows, r, y->c_fall) = sqrt(2.0 * height / 9.81);
  *dr_row_f64(s, rows, r, y->c_speed) = speed;
  *dr_row_f64(s, rows, r, y->c_tilt) = status == 1 ? NAN : tilt;
  *dr_row_f64(s, rows, r, y->c_max_tilt) = max_tilt;
  *dr_row_f64(s, rows, r, y->c_roll) = fmin(max_tilt, 180.0) * (0.5 + 0.5 * urand(index, 13));
  *dr_row_f64(s, rows, r, y->c_pitch) = fmin(max_tilt, 90.0) * (0.3 + 0.7 * urand(index, 14));
  *dr_row_f64(s, rows, r, y->c_final) = orient == 1 ? 1.0 : orient == 2 ? 90.0 : 178.0;
  *dr_row_i32(s, rows, r, y->c_first) = status == 2 ? 5 : orient == 1 ? 3 : orient == 2 ? 2 : 0;
  *dr_row_i32(s, rows, r, y->c_orient) = status == 2 ? 0 : orient;
  *dr_row_f64(s, rows, r, y->c_mass) = 1.08;
  for (int k = 0; k < 3; k++) dr_row_f64(s, rows, r, y->c_com)[k] = k == 2 ? -0.02 : 0.0;
  for (int k = 0; k < 9; k++) dr_row_f64(s, rows, r, y->c_inertia)[k] = k % 4 == 0 ? 0.005 : 0.0;
  double ndmg = 0;
  for (int p = 0; p < 5; p++) {
    *dr_row_f64(s, rows, r, y->c_imp[p]) = imp[p];
    *dr_row_f64(s, rows, r, y->c_peak[p]) = imp[p] / (0.008 + 0.004 * urand(index, 20 + p));
  }
  for (int k = 0; k < 4; k++) {
    double m = 0.15 * imp[1] / 0.01 * 0.25 * (0.5 + urand(index, 30 + k));
    dr_row_f64(s, rows, r, y->c_moment)[k] = m;
    ndmg += m > 40.0;
  }
  *dr_row_i32(s, rows, r, y->c_damaged) = (int)ndmg;
  *dr_row_f64(s, rows, r, y->c_share) = share;
  for (int k = 0; k < 3; k++) dr_row_f64(s, rows, r, y->c_total_imp)[k] = k == 2 ? imp_total : 0.01;
  *dr_row_i32(s, rows, r, y->c_steps) = 5000 + index;
  if (y->c_retained >= 0) {
    *dr_row_i32(s, rows, r, y->c_retained) = max_tilt < 30.0;
    *dr_row_f64(s, rows, r, y->c_settling) = dev ? 0.3 + 0.5 * urand(index, 40) : NAN;
    *dr_row_f64(s, rows, r, y->c_energy) = dev ? 0.4 * urand(index, 41) : 0.0;
  }
}

static double rowf(const syn *y, void *rows, size_t r, int col) {
  return y->s.cols[col].type == DR_COL_F64 ? *dr_row_f64(&y->s, rows, r, col)
                                           : (double)*dr_row_i32(&y->s, rows, r, col);
}

/* /summary tables computed from the rows, as a campaign would */
static void syn_summary(const syn *y, dr_h5 *h, void *rows, size_t n, char *err, size_t errlen) {
  dr_schema rs, os, ls, ps;
  dr_schema_init(&rs);
  dr_schema_add(&rs, "release_height", DR_COL_F64, 1, "m", "");
  dr_schema_add(&rs, "mode", DR_COL_I32, 1, "-", "");
  dr_schema_add(&rs, "n", DR_COL_I32, 1, "-", "");
  dr_schema_add(&rs, "retained", DR_COL_I32, 1, "-", "");
  dr_schema_add(&rs, "rate", DR_COL_F64, 1, "-", "");
  dr_schema_add(&rs, "wilson_lo", DR_COL_F64, 1, "-", "");
  dr_schema_add(&rs, "wilson_hi", DR_COL_F64, 1, "-", "");
  dr_schema_finish(&rs);
  dr_schema_init(&os);
  dr_schema_add(&os, "release_height", DR_COL_F64, 1, "m", "");
  dr_schema_add(&os, "mode", DR_COL_I32, 1, "-", "");
  dr_schema_add(&os, "upright", DR_COL_I32, 1, "-", "");
  dr_schema_add(&os, "side", DR_COL_I32, 1, "-", "");
  dr_schema_add(&os, "inverted", DR_COL_I32, 1, "-", "");
  dr_schema_add(&os, "none", DR_COL_I32, 1, "-", "");
  dr_schema_finish(&os);
  void *rr = calloc(4, rs.row_size), *orr = calloc(4, os.row_size);
  const double hs[2] = {15.0, 25.0};
  const int ms[2] = {1, 3};
  int k = 0;
  for (int a = 0; a < 2; a++)
    for (int b = 0; b < 2; b++, k++) {
      int nn = 0, ret = 0, oc[4] = {0, 0, 0, 0};
      for (size_t i = 0; i < n; i++) {
        if (rowf(y, rows, i, y->c_status) != 0 || rowf(y, rows, i, y->c_height) != hs[a] ||
            rowf(y, rows, i, y->c_mode) != ms[b])
          continue;
        nn++;
        ret += (int)rowf(y, rows, i, y->c_retained);
        oc[(int)rowf(y, rows, i, y->c_orient)]++;
      }
      double lo, hi;
      dr_wilson_interval(ret, nn, Z95, &lo, &hi);
      *dr_row_f64(&rs, rr, (size_t)k, 0) = hs[a];
      *dr_row_i32(&rs, rr, (size_t)k, 1) = ms[b];
      *dr_row_i32(&rs, rr, (size_t)k, 2) = nn;
      *dr_row_i32(&rs, rr, (size_t)k, 3) = ret;
      *dr_row_f64(&rs, rr, (size_t)k, 4) = nn ? (double)ret / nn : NAN;
      *dr_row_f64(&rs, rr, (size_t)k, 5) = lo;
      *dr_row_f64(&rs, rr, (size_t)k, 6) = hi;
      *dr_row_f64(&os, orr, (size_t)k, 0) = hs[a];
      *dr_row_i32(&os, orr, (size_t)k, 1) = ms[b];
      for (int q = 0; q < 3; q++) *dr_row_i32(&os, orr, (size_t)k, 2 + q) = oc[q + 1];
      *dr_row_i32(&os, orr, (size_t)k, 5) = oc[0];
    }
  ENSURE(dr_h5_write_summary_table(h, "retention", &rs, rr, 4, err, errlen) == 0);
  ENSURE(dr_h5_write_summary_table(h, "orientation", &os, orr, 4, err, errlen) == 0);
  free(rr);
  free(orr);

  static const char *const ln[10] = {"mode", "class", "impulse_mean", "impulse_p50", "impulse_p95",
                                     "impulse_max", "peak_force_mean", "peak_force_p50",
                                     "peak_force_p95", "peak_force_max"};
  dr_schema_init(&ls);
  for (int c = 0; c < 10; c++) dr_schema_add(&ls, ln[c], c < 2 ? DR_COL_I32 : DR_COL_F64, 1, "", "");
  dr_schema_finish(&ls);
  void *lr = calloc(10, ls.row_size);
  double *v = malloc(n * sizeof *v);
  k = 0;
  for (int b = 0; b < 2; b++)
    for (int p = 0; p < 5; p++, k++) {
      *dr_row_i32(&ls, lr, (size_t)k, 0) = ms[b];
      *dr_row_i32(&ls, lr, (size_t)k, 1) = p;
      for (int w = 0; w < 2; w++) {
        size_t m = 0;
        for (size_t i = 0; i < n; i++)
          if (rowf(y, rows, i, y->c_status) == 0 && rowf(y, rows, i, y->c_mode) == ms[b])
            v[m++] = rowf(y, rows, i, w ? y->c_peak[p] : y->c_imp[p]);
        double mean = dr_mean(v, m), p50 = dr_quantile(v, m, 0.5), p95 = dr_quantile(v, m, 0.95);
        *dr_row_f64(&ls, lr, (size_t)k, 2 + 4 * w) = mean;
        *dr_row_f64(&ls, lr, (size_t)k, 3 + 4 * w) = p50;
        *dr_row_f64(&ls, lr, (size_t)k, 4 + 4 * w) = p95;
        *dr_row_f64(&ls, lr, (size_t)k, 5 + 4 * w) = v[m - 1];
      }
    }
  ENSURE(dr_h5_write_summary_table(h, "loads", &ls, lr, 10, err, errlen) == 0);
  free(lr);
  free(v);

  static const char *const pn[9] = {"release_height", "n_pairs", "both", "off_only", "on_only",
                                    "neither", "mcnemar_chi2", "mcnemar_p", "delta_rate"};
  dr_schema_init(&ps);
  for (int c = 0; c < 9; c++)
    dr_schema_add(&ps, pn[c], c == 0 || c >= 6 ? DR_COL_F64 : DR_COL_I32, 1, "", "");
  dr_schema_finish(&ps);
  void *pr = calloc(2, ps.row_size);
  for (int a = 0; a < 2; a++) {
    int cnt[4] = {0, 0, 0, 0};
    for (size_t i = 0; i + 1 < n; i++) {
      if (rowf(y, rows, i, y->c_height) != hs[a] || rowf(y, rows, i, y->c_device) != 0) continue;
      if (rowf(y, rows, i + 1, y->c_draw) != rowf(y, rows, i, y->c_draw)) continue;
      if (rowf(y, rows, i, y->c_status) != 0 || rowf(y, rows, i + 1, y->c_status) != 0) continue;
      int off = (int)rowf(y, rows, i, y->c_retained), on = (int)rowf(y, rows, i + 1, y->c_retained);
      cnt[off && on ? 0 : off ? 1 : on ? 2 : 3]++;
    }
    int np = cnt[0] + cnt[1] + cnt[2] + cnt[3];
    double chi2, p;
    dr_mcnemar(cnt[1], cnt[2], &chi2, &p);
    *dr_row_f64(&ps, pr, (size_t)a, 0) = hs[a];
    *dr_row_i32(&ps, pr, (size_t)a, 1) = np;
    for (int q = 0; q < 4; q++) *dr_row_i32(&ps, pr, (size_t)a, 2 + q) = cnt[q];
    *dr_row_f64(&ps, pr, (size_t)a, 6) = chi2;
    *dr_row_f64(&ps, pr, (size_t)a, 7) = p;
    *dr_row_f64(&ps, pr, (size_t)a, 8) = (double)(cnt[2] - cnt[1]) / np;
  }
  ENSURE(dr_h5_write_summary_table(h, "paired", &ps, pr, 2, err, errlen) == 0);
  free(pr);
  ENSURE(dr_h5_write_attr_str(h, "/summary", "retention_criterion",
                              "max_tilt < metrics.retention_tilt (30 deg) from release to first contact",
                              err, errlen) == 0);
}

/* the paper's Fig. 17 look: roll/pitch/yaw wander off or stay level; stage tracks */
static void syn_timeseries(dr_h5 *h, int index, int device, char *err, size_t errlen) {
  static const char *const names[14] = {"t", "height", "roll", "pitch", "yaw", "tilt", "p", "q", "r",
                                        "stage_x", "stage_y", "stage_cmd_x", "stage_cmd_y", "vz"};
  static const char *const units[14] = {"s", "m", "deg", "deg", "deg", "deg", "deg/s", "deg/s",
                                        "deg/s", "m", "m", "m", "m", "m/s"};
  enum { NS = 400 };
  double *d = calloc(NS * 14, sizeof *d);
  for (int i = 0; i < NS; i++) {
    double t = 1.75 * i / (NS - 1), *r = d + i * 14;
    double grow = device ? 3.0 * exp(-3.0 * t) : 2.5 * exp(2.0 * t);
    r[0] = t;
    r[1] = 15.0 - 0.5 * 9.81 * t * t;
    r[2] = grow * cos(6.0 * t);
    r[3] = 0.8 * grow * sin(5.0 * t);
    r[4] = device ? 0.5 * t : 4.0 * t;
    r[5] = hypot(r[2], r[3]);
    r[9] = device ? -0.03 * exp(-2.0 * t) * cos(6.0 * t) : 0.0;
    r[10] = device ? 0.025 * exp(-2.0 * t) * sin(5.0 * t) : 0.0;
    r[11] = device ? -0.035 * exp(-2.5 * t) * cos(6.0 * t - 0.2) : 0.0;
    r[12] = device ? 0.03 * exp(-2.5 * t) * sin(5.0 * t - 0.2) : 0.0;
    r[13] = -9.81 * t;
  }
  ENSURE(dr_h5_write_timeseries(h, index, NS, 14, d, names, units, err, errlen) == 0);
  free(d);
}

/* writes a synthetic campaign: full = the whole contract (summary, time series,
 * config_resolved, run_time_s); else /trials only, without the optional columns */
static int make_campaign(const char *path, int full, int nd) {
  syn y;
  syn_schema(&y, full);
  int n = 2 * 2 * nd;
  dr_h5_meta m;
  memset(&m, 0, sizeof m);
  m.version = "0.1.0-test";
  m.config_yaml = "campaign:\n  trials: 240\n  seed: 42\n  heights: [15, 25]\n  modes: [center, roll_pitch]\n";
  m.seed = 42;
  m.n_trials = n;
  m.shard = "0/1";
  m.created = "2024-05-01T12:34:56Z";
  dr_h5 *h = NULL;
  char err[1024] = "";
  if (dr_h5_create(path, 1, &m, &y.s, &h, err, sizeof err) != 0) {
    fprintf(stderr, "%s\n", err);
    return -1;
  }
  void *rows = calloc((size_t)n, y.s.row_size);
  for (int i = 0; i < n; i++) syn_row(&y, rows, (size_t)i, i, nd);
  if (full) {
    syn_timeseries(h, 0, 0, err, sizeof err);
    syn_timeseries(h, 1, 1, err, sizeof err);
  }
  /* in chunks, the last before the first: finish sorts them */
  size_t half = (size_t)n / 2;
  ENSURE(dr_h5_append(h, (char *)rows + half * y.s.row_size, (size_t)n - half, err, sizeof err) == 0);
  ENSURE(dr_h5_append(h, rows, half, err, sizeof err) == 0);
  if (full) {
    syn_summary(&y, h, rows, (size_t)n, err, sizeof err);
    ENSURE(dr_h5_write_attr_str(h, "/", "config_resolved",
                                "release_height: 15\ncontroller.mode: roll_pitch\nloads.allowable_arm_moment: 40\n"
                                "metrics.retention_tilt: 30\n",
                                err, sizeof err) == 0);
    ENSURE(dr_h5_write_attr_f64(h, "/", "run_time_s", 12.5, err, sizeof err) == 0);
  }
  free(rows);
  if (dr_h5_finish(h, err, sizeof err) != 0) {
    fprintf(stderr, "%s\n", err);
    return -1;
  }
  return n;
}

/* ------------------------------------------------------------ checks on a report */

static int near_rgb(uint32_t px, uint32_t rgb, int tol) {
  for (int sh = 0; sh <= 16; sh += 8) {
    int d = (int)((px >> sh) & 0xFF) - (int)((rgb >> sh) & 0xFF);
    if (d < -tol || d > tol) return 0;
  }
  return 1;
}

/* decodes, checks the size, counts non-white pixels and pixels of palette colour 0 */
static void check_png(const char *path) {
  cairo_surface_t *img = cairo_image_surface_create_from_png(path);
  ENSURE(cairo_surface_status(img) == CAIRO_STATUS_SUCCESS);
  if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) {
    fprintf(stderr, "  cannot decode %s\n", path);
    cairo_surface_destroy(img);
    return;
  }
  int w = cairo_image_surface_get_width(img), hgt = cairo_image_surface_get_height(img);
  int stride = cairo_image_surface_get_stride(img);
  const unsigned char *data = cairo_image_surface_get_data(img);
  long non_white = 0, series0 = 0;
  uint32_t rgb0 = dr_palette_rgb(0);
  for (int yy = 0; yy < hgt; yy++)
    for (int xx = 0; xx < w; xx++) {
      uint32_t p = ((const uint32_t *)(const void *)(data + (size_t)yy * stride))[xx] & 0xFFFFFFu;
      non_white += p != 0xFFFFFFu;
      series0 += near_rgb(p, rgb0, 10);
    }
  cairo_surface_destroy(img);
  ENSURE(w == DR_REPORT_FIG_W && hgt == DR_REPORT_FIG_H);
  ENSURE(non_white > 6000);  /* axes, text and data, not an empty canvas */
  ENSURE(series0 > 20);      /* the first series is drawn: not a "no data" plot */
  if (non_white <= 6000 || series0 <= 20)
    fprintf(stderr, "  %s: %ld non-white, %ld series-0 pixels\n", path, non_white, series0);
}

/* the rows of the first table after the line `heading` in md: cells[row][col] */
typedef struct {
  int nrows, ncols;
  char head[16][96];
  char cell[64][16][96];
} md_table;

static int md_col(const md_table *t, const char *header) {
  for (int c = 0; c < t->ncols; c++)
    if (!strcmp(t->head[c], header)) return c;
  fprintf(stderr, "  no column '%s' in the markdown table\n", header);
  return 15; /* an empty cell: the comparison fails */
}

static int md_find_table(const char *md, const char *heading, md_table *t) {
  memset(t, 0, sizeof *t);
  const char *p = strstr(md, heading);
  if (!p) return -1;
  p = strstr(p, "\n|");
  if (!p) return -1;
  p++;
  int line = 0;
  while (*p == '|' && t->nrows < 64) {
    const char *end = strchr(p, '\n');
    if (!end) end = p + strlen(p);
    if (line != 1) { /* the separator line */
      int col = 0;
      const char *q = p + 1;
      while (q < end && col < 16) {
        const char *bar = q;
        while (bar < end && !(*bar == '|' && bar[-1] != '\\')) bar++;
        const char *a = q, *b = bar;
        while (a < b && *a == ' ') a++;
        while (b > a && b[-1] == ' ') b--;
        if (line == 0) snprintf(t->head[col], sizeof t->head[0], "%.*s", (int)(b - a), a);
        else snprintf(t->cell[t->nrows][col], sizeof t->cell[0][0], "%.*s", (int)(b - a), a);
        col++;
        q = bar + 1;
      }
      if (line == 0) t->ncols = col;
      else t->nrows++;
    }
    line++;
    p = *end ? end + 1 : end;
  }
  return t->nrows > 0 ? 0 : -1;
}

static double cellnum(const md_table *t, int r, int c) { return strtod(t->cell[r][c], NULL); }

/* the printed value equals v at the printed precision: %.4g, or a percentage with two
 * decimals */
static int same_g(double printed, double v) { return fabs(printed - v) <= 5.01e-4 * fmax(fabs(v), 1e-300) + 1e-12; }
static int same_pct(double printed, double v) { return fabs(printed - 100.0 * v) <= 0.00501; }

static void check_summary_numbers(const char *h5, const char *md) {
  dr_schema s;
  void *rows = NULL;
  size_t n = 0;
  char err[512];
  md_table t;
  /* retention: every row, in file order */
  ENSURE(dr_h5_read_table(h5, "/summary/retention", &s, &rows, &n, err, sizeof err) == 0);
  ENSURE(md_find_table(md, "### 2.1 Retention per release height", &t) == 0);
  ENSURE((size_t)t.nrows == n);
  int c_h = dr_schema_find(&s, "release_height"), c_n = dr_schema_find(&s, "n");
  int c_k = dr_schema_find(&s, "retained"), c_r = dr_schema_find(&s, "rate");
  int c_lo = dr_schema_find(&s, "wilson_lo"), c_hi = dr_schema_find(&s, "wilson_hi");
  int m_h = md_col(&t, "release height (m)"), m_n = md_col(&t, "n"), m_k = md_col(&t, "retained");
  int m_r = md_col(&t, "rate"), m_lo = md_col(&t, "Wilson 95% low"), m_hi = md_col(&t, "Wilson 95% high");
  for (size_t r = 0; r < n && r < (size_t)t.nrows; r++) {
    ENSURE(cellnum(&t, (int)r, m_h) == *dr_row_f64(&s, rows, r, c_h));
    ENSURE(cellnum(&t, (int)r, m_n) == *dr_row_i32(&s, rows, r, c_n));
    ENSURE(cellnum(&t, (int)r, m_k) == *dr_row_i32(&s, rows, r, c_k));
    ENSURE(same_pct(cellnum(&t, (int)r, m_r), *dr_row_f64(&s, rows, r, c_r)));
    ENSURE(same_pct(cellnum(&t, (int)r, m_lo), *dr_row_f64(&s, rows, r, c_lo)));
    ENSURE(same_pct(cellnum(&t, (int)r, m_hi), *dr_row_f64(&s, rows, r, c_hi)));
    ENSURE(strstr(t.cell[r][m_r], "%") != NULL);
  }
  free(rows);

  /* paired */
  ENSURE(dr_h5_read_table(h5, "/summary/paired", &s, &rows, &n, err, sizeof err) == 0);
  ENSURE(md_find_table(md, "### 2.2 Paired effect", &t) == 0);
  ENSURE((size_t)t.nrows == n);
  {
    static const char *const pc[9] = {"release_height", "n_pairs", "both", "off_only", "on_only",
                                      "neither", "mcnemar_chi2", "mcnemar_p", "delta_rate"};
    static const char *const ph[9] = {"release height (m)", "pairs", "both retained", "off only (b)",
                                      "on only (c)", "neither", "chi2", "exact p", "delta"};
    for (size_t r = 0; r < n && r < (size_t)t.nrows; r++)
      for (int k = 0; k < 9; k++) {
        int sc = dr_schema_find(&s, pc[k]);
        double want = s.cols[sc].type == DR_COL_F64 ? *dr_row_f64(&s, rows, r, sc) : *dr_row_i32(&s, rows, r, sc);
        double got = cellnum(&t, (int)r, md_col(&t, ph[k]));
        if (k == 8) ENSURE(same_pct(got, want));
        else if (k >= 6) ENSURE(same_g(got, want));
        else ENSURE(got == want);
      }
  }
  free(rows);

  /* orientation counts */
  ENSURE(dr_h5_read_table(h5, "/summary/orientation", &s, &rows, &n, err, sizeof err) == 0);
  ENSURE(md_find_table(md, "### 4.2 Orientation class at impact", &t) == 0);
  ENSURE((size_t)t.nrows == n);
  static const char *const oc[4] = {"upright", "side", "inverted", "none"};
  for (size_t r = 0; r < n && r < (size_t)t.nrows; r++)
    for (int k = 0; k < 4; k++)
      ENSURE(cellnum(&t, (int)r, md_col(&t, oc[k])) == *dr_row_i32(&s, rows, r, dr_schema_find(&s, oc[k])));
  free(rows);

  /* loads: first table after 3.1 */
  ENSURE(dr_h5_read_table(h5, "/summary/loads", &s, &rows, &n, err, sizeof err) == 0);
  ENSURE(md_find_table(md, "### 3.1 Impulse and peak force", &t) == 0);
  ENSURE((size_t)t.nrows == n);
  const char *const *cls = dr_class_names; /* rig.h's class list */
  /* the md headers repeat p50/p95/max for impulse and peak force: by position after
   * "impulse mean" and "peak force mean" */
  int mi = md_col(&t, "impulse mean"), mp = md_col(&t, "peak force mean");
  static const char *const lc[8] = {"impulse_mean", "impulse_p50", "impulse_p95", "impulse_max",
                                    "peak_force_mean", "peak_force_p50", "peak_force_p95", "peak_force_max"};
  for (size_t r = 0; r < n && r < (size_t)t.nrows; r++) {
    int k = *dr_row_i32(&s, rows, r, dr_schema_find(&s, "class"));
    ENSURE(k >= 0 && k < DR_NCLASS && !strcmp(t.cell[r][md_col(&t, "class")], cls[k]));
    for (int q = 0; q < 8; q++)
      ENSURE(same_g(cellnum(&t, (int)r, (q < 4 ? mi : mp) + q % 4), *dr_row_f64(&s, rows, r, dr_schema_find(&s, lc[q]))));
  }
  free(rows);
}

static size_t count_lines(const char *path) {
  size_t len = 0, lines = 0;
  char *s = dr_test_slurp(path, &len);
  if (!s) return 0;
  for (size_t i = 0; i < len; i++) lines += s[i] == '\n';
  free(s);
  return lines;
}

/* every figure the markdown references exists, decodes and is not blank */
static int check_figures(const char *dir, const char *md) {
  int nfig = 0;
  for (const char *p = md; (p = strstr(p, "](")) != NULL; p += 2) {
    const char *q = p + 2, *e = strchr(q, ')');
    if (!e || e - q > 200 || e - q < 5 || strncmp(e - 4, ".png", 4)) continue;
    if (!strncmp(q, "filmstrip_", 10)) continue; /* not a figure: check_filmstrip */
    char path[1024];
    snprintf(path, sizeof path, "%s/%.*s", dir, (int)(e - q), q);
    check_png(path);
    nfig++;
  }
  return nfig;
}

/* a filmstrip of droprig report: 4 x 3 tiles of 320 x 240, rendered (many saturated pixels:
 * the vehicle's class colours; many distinct grey levels: sky, ground grid, shading) */
static void check_filmstrip(const char *path) {
  cairo_surface_t *img = cairo_image_surface_create_from_png(path);
  ENSURE(cairo_surface_status(img) == CAIRO_STATUS_SUCCESS);
  if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) {
    fprintf(stderr, "  cannot decode %s\n", path);
    cairo_surface_destroy(img);
    return;
  }
  int w = cairo_image_surface_get_width(img), hgt = cairo_image_surface_get_height(img);
  int stride = cairo_image_surface_get_stride(img);
  const unsigned char *data = cairo_image_surface_get_data(img);
  long colourful = 0;
  static unsigned char seen[256];
  memset(seen, 0, sizeof seen);
  for (int yy = 0; yy < hgt; yy++)
    for (int xx = 0; xx < w; xx++) {
      uint32_t p = ((const uint32_t *)(const void *)(data + (size_t)yy * stride))[xx];
      int r = (p >> 16) & 0xFF, g = (p >> 8) & 0xFF, b = p & 0xFF;
      int mx = r > g ? (r > b ? r : b) : (g > b ? g : b), mn = r < g ? (r < b ? r : b) : (g < b ? g : b);
      colourful += mx > 60 && mx - mn > mx / 2;
      seen[(r + g + b) / 3] = 1;
    }
  cairo_surface_destroy(img);
  int levels = 0;
  for (int i = 0; i < 256; i++) levels += seen[i];
  ENSURE(w == 4 * 320 && hgt == 3 * 240);
  ENSURE(colourful > 12 * 500); /* the vehicle in every tile */
  ENSURE(levels > 64);
  fprintf(stderr, "  %s: %dx%d, %ld colourful pixels, %d grey levels\n", path, w, hgt, colourful, levels);
}

/* html embeds figure `file` as a PNG data: URI with the given display size */
static int html_img(const char *html, const char *file, int w, int h) {
  char key[128], size[64];
  snprintf(key, sizeof key, "<img data-file=\"%s\" src=\"data:image/png;base64,iVBORw0KGgo", file);
  const char *p = strstr(html, key);
  if (!p) return 0;
  p = strchr(p + strlen(key), '"');
  snprintf(size, sizeof size, "\" width=\"%d\" height=\"%d\"", w, h);
  return p && !strncmp(p, size, strlen(size));
}

static void check_report(const char *h5, const char *dir, size_t ntrials, int full) {
  char path[1024];
  snprintf(path, sizeof path, "%s/report.md", dir);
  char *md = dr_test_slurp(path, NULL);
  snprintf(path, sizeof path, "%s/report.html", dir);
  char *html = dr_test_slurp(path, NULL);
  ENSURE(md && html);
  if (!md || !html) {
    free(md);
    free(html);
    return;
  }
  for (int i = 0; i < DR_REPORT_NSECTIONS; i++) {
    char h[256];
    const char *title = dr_report_section_title(i);
    snprintf(h, sizeof h, "\n## %s\n", title);
    ENSURE(strstr(md, h) != NULL);
    /* html escapes the apostrophe? no: only & < > " */
    snprintf(h, sizeof h, "\">%s</h2>", title);
    ENSURE(strstr(html, h) != NULL);
  }
  ENSURE(strstr(html, "<details><summary>") != NULL); /* collapsible config */
  ENSURE(strstr(md, "it cannot create a net torque about the centre of mass") != NULL);
  ENSURE(strstr(md, "The paper's eq. 11 assumes a support at the body origin.") != NULL);
  int nfig = check_figures(dir, md);
  if (full) {
    /* 11 figures at least; an empty class is a sentence ("no load"), never an empty plot */
    ENSURE(nfig >= 11);
    ENSURE(strstr(md, "](arm_moment.png)") || strstr(md, "Arm root bending moment: no load (0 N m in every ok trial"));
    ENSURE(strstr(md, "](scatter_tilt_arm.png)") || strstr(md, "No load on any arm set (arm + motor + prop) in any ok trial"));
    check_summary_numbers(h5, md);
    ENSURE(strstr(md, "~90°") != NULL && strstr(md, "> 90%") != NULL); /* paper entries */
  } else {
    ENSURE(nfig >= 5);
    ENSURE(strstr(md, "not in this file") != NULL);
  }
  /* html image references match the md ones */
  /* html: the same figures, embedded as data: URIs (a page that needs no other file) */
  ENSURE(strstr(html, "<img data-file=\"tilt_at_impact.png\" src=\"data:image/png;base64,iVBORw0KGgo") != NULL);
  ENSURE(strstr(html, "src=\"tilt_at_impact.png\"") == NULL);
  snprintf(path, sizeof path, "%s/trials.csv", dir);
  ENSURE(count_lines(path) == ntrials + 1);
  free(md);
  free(html);
}

/* ------------------------------------------------------------ tests */

static void test_synthetic(void) {
  const char *h5 = "test_report_syn.h5", *dir = "test_report_syn";
  int n = make_campaign(h5, 1, ND_DEFAULT);
  ENSURE(n == 4 * ND_DEFAULT);
  rm_rf(dir);
  dr_report_opts o = dr_default_report_opts();
  o.input = h5;
  o.out_dir = dir;
  char err[2048] = "";
  if (source_dir()) {
    static char data[1024];
    snprintf(data, sizeof data, "%s/data", source_dir());
    o.data_dir = data;
  }
  int rc = dr_report_write(&o, err, sizeof err);
  if (rc) fprintf(stderr, "  %s\n", err);
  ENSURE(rc == DR_REPORT_OK);
  check_report(h5, dir, (size_t)n, 1);
  char *md = dr_test_slurp("test_report_syn/report.md", NULL);
  ENSURE(md && strstr(md, "The filmstrips were not rendered: no renderer was given to the report.\n"));
  free(md);
  /* the CSV header expands arrays and keeps every column */
  char *csv = dr_test_slurp("test_report_syn/trials.csv", NULL);
  ENSURE(csv && strncmp(csv, "index,status,draw,device,cfg_release_height,", 44) == 0);
  ENSURE(csv && strstr(csv, ",com_0,com_1,com_2,inertia_0,") != NULL);
  ENSURE(csv && strstr(csv, ",loads_arm_root_moment_max_3,") != NULL);
  free(csv);
}

/* a stand-in for the renderer of `droprig report`: writes a small PNG, or fails for one trial */
typedef struct fake_film {
  int calls, index[4], fail_index;
  char label[4][64];
} fake_film;

static int fake_filmstrip(void *user, const char *input, int index, const char *label, const char *png_path, char *err,
                          size_t errlen) {
  fake_film *f = user;
  (void)input;
  if (f->calls < 4) {
    f->index[f->calls] = index;
    snprintf(f->label[f->calls], sizeof f->label[f->calls], "%s", label ? label : "");
  }
  f->calls++;
  if (index == f->fail_index) {
    snprintf(err, errlen, "stand-in failure for trial %d.", index);
    return -1;
  }
  cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 64, 48);
  cairo_t *cr = cairo_create(s);
  cairo_set_source_rgb(cr, 0.2, 0.6, 0.6);
  cairo_paint(cr);
  cairo_destroy(cr);
  int rc = cairo_surface_write_to_png(s, png_path) == CAIRO_STATUS_SUCCESS ? 0 : -1;
  cairo_surface_destroy(s);
  return rc;
}

/* section 8 through a stand-in renderer: the trials of section 5 (0 and 1), their labels,
 * the images in md and html with their own size, a failed trial, --force semantics */
static void test_filmstrip_section(void) {
  const char *h5 = "test_report_syn.h5", *dir = "test_report_film";
  rm_rf(dir);
  fake_film ff = {.fail_index = -1};
  dr_report_opts o = dr_default_report_opts();
  o.input = h5;
  o.out_dir = dir;
  o.filmstrip = fake_filmstrip;
  o.filmstrip_user = &ff;
  char err[2048] = "";
  int rc = dr_report_write(&o, err, sizeof err);
  if (rc) fprintf(stderr, "  %s\n", err);
  ENSURE(rc == DR_REPORT_OK);
  ENSURE(ff.calls == 2 && ff.index[0] == 0 && ff.index[1] == 1);
  ENSURE(!strcmp(ff.label[0], "DEVICE OFF\ntrial 0") && !strcmp(ff.label[1], "DEVICE ON\ntrial 1"));
  char *md = dr_test_slurp("test_report_film/report.md", NULL);
  char *html = dr_test_slurp("test_report_film/report.html", NULL);
  ENSURE(md && strstr(md, "\n## 8. Filmstrips\n") && strstr(md, "### 8.1 Device off") && strstr(md, "### 8.2 Device on"));
  ENSURE(md && strstr(md, "They are the trials of section 5 (one dispersion draw with the device off and on)."));
  ENSURE(md && strstr(md, "![Trial 0, device off (controller mode center), draw 0: release 15 m, tilt at impact "));
  ENSURE(md && strstr(md, "](filmstrip_off.png)") && strstr(md, "](filmstrip_on.png)"));
  ENSURE(md && !strstr(md, "not rendered"));
  ENSURE(html && html_img(html, "filmstrip_off.png", 64, 48));
  ENSURE(html && html_img(html, "filmstrip_on.png", 64, 48));
  ENSURE(html && html_img(html, "retention.png", 800, 500));
  ENSURE(file_exists("test_report_film/filmstrip_off.png") && !file_exists("test_report_film/.filmstrip_off.png.tmp"));
  free(md);
  free(html);

  /* a folder holding only a filmstrip already holds a report: refused, untouched */
  rm_rf("test_report_film2");
  mkdir("test_report_film2", 0777);
  FILE *g = fopen("test_report_film2/filmstrip_on.png", "w");
  fputs("old", g);
  fclose(g);
  o.out_dir = "test_report_film2";
  ff.calls = 0;
  ENSURE(dr_report_write(&o, err, sizeof err) == DR_REPORT_BAD_INPUT);
  ENSURE(strstr(err, "filmstrip_on.png") && strstr(err, "--force"));
  ENSURE(ff.calls == 0 && !file_exists("test_report_film2/report.md"));
  char *old = dr_test_slurp("test_report_film2/filmstrip_on.png", NULL);
  ENSURE(old && !strcmp(old, "old"));
  free(old);

  /* --force, trial 1 fails: its reason in one sentence, the other still shown, the old
   * filmstrip_on.png removed as stale */
  o.force = 1;
  ff.fail_index = 1;
  ENSURE(dr_report_write(&o, err, sizeof err) == DR_REPORT_OK);
  md = dr_test_slurp("test_report_film2/report.md", NULL);
  ENSURE(md && strstr(md, "](filmstrip_off.png)") && !strstr(md, "](filmstrip_on.png)"));
  ENSURE(md && strstr(md, "Trial 1 was not rendered: stand-in failure for trial 1.\n"));
  ENSURE(!file_exists("test_report_film2/filmstrip_on.png") && !file_exists("test_report_film2/.filmstrip_on.png.tmp"));
  free(md);

  /* no renderer, with the caller's reason */
  o.filmstrip = NULL;
  o.no_filmstrip_reason = "`--no-render` was given";
  ENSURE(dr_report_write(&o, err, sizeof err) == DR_REPORT_OK);
  md = dr_test_slurp("test_report_film2/report.md", NULL);
  ENSURE(md && strstr(md, "The filmstrips were not rendered: `--no-render` was given.\n"));
  ENSURE(md && !strstr(md, "### 8.1"));
  ENSURE(!file_exists("test_report_film2/filmstrip_off.png")); /* stale */
  free(md);
}

static void test_minimal_file(void) {
  /* /trials without retained/settling/stage_energy, no /summary, no /timeseries */
  const char *h5 = "test_report_min.h5", *dir = "test_report_min";
  int n = make_campaign(h5, 0, 10);
  rm_rf(dir);
  dr_report_opts o = dr_default_report_opts();
  o.input = h5;
  o.out_dir = dir;
  char err[2048] = "";
  fake_film ff = {.fail_index = -1};
  o.filmstrip = fake_filmstrip;
  o.filmstrip_user = &ff;
  int rc = dr_report_write(&o, err, sizeof err);
  if (rc) fprintf(stderr, "  %s\n", err);
  ENSURE(rc == DR_REPORT_OK);
  check_report(h5, dir, (size_t)n, 0);
  /* no time series: the first ok device-off trial and its twin */
  ENSURE(ff.calls == 2 && ff.index[0] == 0 && ff.index[1] == 1);
  char *m0 = dr_test_slurp("test_report_min/report.md", NULL);
  ENSURE(m0 && strstr(m0, "They are the first device-off trial with status ok and its paired twin"));
  free(m0);
  char *md = dr_test_slurp("test_report_min/report.md", NULL);
  ENSURE(md && strstr(md, "No `/timeseries` in this file") != NULL);
  ENSURE(md && strstr(md, "`/summary/retention` is not in this file") != NULL);
  ENSURE(md && strstr(md, "computed from `/trials` (`/summary/orientation` is not in this file)") != NULL);
  free(md);
}

/* a campaign killed before dr_h5_finish: rows in completion order, one index twice */
static void test_unfinished(void) {
  const char *h5 = "test_report_unfinished.h5", *dir = "test_report_unfinished";
  syn y;
  syn_schema(&y, 1);
  dr_h5_meta m;
  memset(&m, 0, sizeof m);
  m.version = "0.1.0-test";
  m.config_yaml = "";
  m.n_trials = 40;
  dr_h5 *h = NULL;
  char err[1024] = "";
  ENSURE(dr_h5_create(h5, 1, &m, &y.s, &h, err, sizeof err) == 0);
  if (!h) return;
  void *rows = calloc(21, y.s.row_size);
  for (int i = 0; i < 10; i++) syn_row(&y, rows, (size_t)i, 10 + i, 10); /* 10..19 */
  for (int i = 0; i < 10; i++) syn_row(&y, rows, (size_t)(10 + i), i, 10); /* 0..9 */
  syn_row(&y, rows, 20, 5, 10);                                          /* 5 again */
  ENSURE(dr_h5_append(h, rows, 21, err, sizeof err) == 0);
  ENSURE(dr_h5_flush(h, err, sizeof err) == 0);
  dr_h5_close(h);
  free(rows);
  rm_rf(dir);
  dr_report_opts o = dr_default_report_opts();
  o.input = h5;
  o.out_dir = dir;
  int rc = dr_report_write(&o, err, sizeof err);
  if (rc) fprintf(stderr, "  %s\n", err);
  ENSURE(rc == DR_REPORT_OK);
  ENSURE(count_lines("test_report_unfinished/trials.csv") == 20 + 1);
  char *md = dr_test_slurp("test_report_unfinished/report.md", NULL);
  ENSURE(md && strstr(md, "| trials in the file | 20 |") != NULL);
  ENSURE(md && strstr(md, "holds 21 rows that are not sorted by index or repeat an index") != NULL);
  ENSURE(md && strstr(md, "computed from `/trials` (`/summary/retention` is not in this file)") != NULL);
  free(md);
}

static void test_paper_not_found(void) {
  const char *h5 = "test_report_syn.h5", *dir = "test_report_nopaper";
  rm_rf(dir);
  setenv("DROPRIG_DATA_DIR", "/nonexistent/droprig-data", 1);
  dr_report_opts o = dr_default_report_opts();
  o.input = h5;
  o.out_dir = dir;
  o.formats = DR_REPORT_MD;
  char err[2048] = "";
  ENSURE(dr_report_write(&o, err, sizeof err) == DR_REPORT_OK);
  unsetenv("DROPRIG_DATA_DIR");
  char *md = dr_test_slurp("test_report_nopaper/report.md", NULL);
  ENSURE(md && strstr(md, "Table 3 could not be read") != NULL);
  ENSURE(md && strstr(md, "/nonexistent/droprig-data") != NULL);
  ENSURE(!file_exists("test_report_nopaper/report.html")); /* md only */
  free(md);
  /* found through the source tree (compile-time location) when the env is unset */
  char dir2[1024];
  ENSURE(dr_report_find_data_dir(NULL, dir2, sizeof dir2) == 0);
}

static void test_cli(void) {
  const char *b = bin();
  if (!b) {
    fprintf(stderr, "  DROPRIG_BIN not set (ctest sets it)\n");
    ENSURE(b != NULL);
    return;
  }
  char cmd[4096];
  /* not HDF5 */
  FILE *f = fopen("test_report_foreign.txt", "w");
  fputs("this is not a campaign\n", f);
  fclose(f);
  snprintf(cmd, sizeof cmd, "'%s' report test_report_foreign.txt -o test_report_foreign_out 2> test_report_err.txt", b);
  ENSURE(run(cmd) == 2);
  char *e = dr_test_slurp("test_report_err.txt", NULL);
  ENSURE(e && strstr(e, "test_report_foreign.txt") != NULL);
  free(e);
  ENSURE(!file_exists("test_report_foreign_out/report.md"));
  /* HDF5 without /trials */
  hid_t h = H5Fcreate("test_report_foreign.h5", H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  hsize_t dims[1] = {4};
  hid_t sp = H5Screate_simple(1, dims, NULL);
  hid_t ds = H5Dcreate2(h, "/data", H5T_NATIVE_DOUBLE, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  double v[4] = {1, 2, 3, 4};
  H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
  H5Dclose(ds);
  H5Sclose(sp);
  H5Fclose(h);
  snprintf(cmd, sizeof cmd, "'%s' report test_report_foreign.h5 -o test_report_foreign_out 2> test_report_err.txt", b);
  ENSURE(run(cmd) == 2);
  e = dr_test_slurp("test_report_err.txt", NULL);
  ENSURE(e && strstr(e, "test_report_foreign.h5") != NULL && strstr(e, "/trials") != NULL);
  free(e);
  /* missing file, bad options */
  snprintf(cmd, sizeof cmd, "'%s' report no_such_file.h5 -o x 2> /dev/null", b);
  ENSURE(run(cmd) == 2);
  snprintf(cmd, sizeof cmd, "'%s' report test_report_syn.h5 2> /dev/null", b);
  ENSURE(run(cmd) == 2);
  snprintf(cmd, sizeof cmd, "'%s' report test_report_syn.h5 -o x --format pdf 2> /dev/null", b);
  ENSURE(run(cmd) == 2);

  /* an existing report is refused without --force and left untouched */
  const char *dir = "test_report_cli";
  rm_rf(dir);
  snprintf(cmd, sizeof cmd, "'%s' report test_report_syn.h5 -o %s -q 2> test_report_err.txt", b, dir);
  ENSURE(run(cmd) == 0);
  /* the synthetic file has no stored scenario to re-run (no campaign_resolved): section 8 and
   * one warning say so, and the report is written */
  char *m0 = dr_test_slurp("test_report_cli/report.md", NULL);
  ENSURE(m0 && strstr(m0, "\n## 8. Filmstrips\n"));
  ENSURE(m0 && strstr(m0, "The filmstrips were not rendered: the trial cannot be re-run from this file ("));
  ENSURE(m0 && strstr(m0, "campaign_resolved"));
  free(m0);
  e = dr_test_slurp("test_report_err.txt", NULL);
  ENSURE(e && strstr(e, "warning: filmstrip of trial 0 not rendered") && !strstr(e, "trial 1 not rendered"));
  free(e);
  ENSURE(!file_exists("test_report_cli/filmstrip_off.png") && !file_exists("test_report_cli/.filmstrip_off.png.tmp"));
  size_t len0 = 0;
  char *before = dr_test_slurp("test_report_cli/report.md", &len0);
  FILE *g = fopen("test_report_cli/report.md", "a"); /* mark it: a rewrite would drop this */
  fputs("MARKER\n", g);
  fclose(g);
  struct stat st0, st1;
  stat("test_report_cli/report.md", &st0);
  snprintf(cmd, sizeof cmd, "'%s' report test_report_syn.h5 -o %s 2> test_report_err.txt", b, dir);
  ENSURE(run(cmd) == 2);
  e = dr_test_slurp("test_report_err.txt", NULL);
  ENSURE(e && strstr(e, "--force") != NULL && strstr(e, dir) != NULL);
  free(e);
  stat("test_report_cli/report.md", &st1);
  char *after = dr_test_slurp("test_report_cli/report.md", NULL);
  ENSURE(after && strstr(after, "MARKER") != NULL);
  ENSURE(st0.st_mtime == st1.st_mtime && st0.st_size == st1.st_size);
  free(after);
  /* --force rewrites it */
  snprintf(cmd, sizeof cmd, "'%s' report test_report_syn.h5 -o %s --force -q", b, dir);
  ENSURE(run(cmd) == 0);
  after = dr_test_slurp("test_report_cli/report.md", NULL);
  ENSURE(after && !strstr(after, "MARKER") && before && !strcmp(after, before));
  free(after);
  free(before);
}

/* section 8 of the smoke report (test_report_smoke/): both filmstrips rendered and shown
 * (or, without EGL, the reason); then --no-render, no EGL, and --force over filmstrips */
static void check_smoke_filmstrips(const char *b) {
  char cmd[4096];
  char *md = dr_test_slurp("test_report_smoke/report.md", NULL);
  char *html = dr_test_slurp("test_report_smoke/report.html", NULL);
  ENSURE(md && html);
  if (!md || !html) {
    free(md);
    free(html);
    return;
  }
  ENSURE(strstr(md, "\n## 8. Filmstrips\n") && strstr(html, "\">8. Filmstrips</h2>"));
  if (strstr(md, "the headless EGL renderer could not be opened")) {
    fprintf(stderr, "  no EGL here: the filmstrips are not rendered (checked: the section says why)\n");
  } else {
    ENSURE(!strstr(md, "not rendered"));
    ENSURE(strstr(md, "### 8.1 Device off") && strstr(md, "### 8.2 Device on"));
    ENSURE(strstr(md, "](filmstrip_off.png)") && strstr(md, "](filmstrip_on.png)"));
    ENSURE(strstr(md, ", device off (controller mode off), draw ") && strstr(md, ", device on (controller mode roll_pitch), draw "));
    ENSURE(html_img(html, "filmstrip_off.png", 1280, 720));
    ENSURE(html_img(html, "filmstrip_on.png", 1280, 720));
    check_filmstrip("test_report_smoke/filmstrip_off.png");
    check_filmstrip("test_report_smoke/filmstrip_on.png");
    ENSURE(!file_exists("test_report_smoke/frame_0000.png")); /* no frame files */
  }
  free(md);
  free(html);

  /* --no-render: the sentence, no filmstrips */
  rm_rf("test_report_smoke_nr");
  snprintf(cmd, sizeof cmd, "'%s' report test_report_smoke.h5 -o test_report_smoke_nr -q --no-render", b);
  ENSURE(run(cmd) == 0);
  md = dr_test_slurp("test_report_smoke_nr/report.md", NULL);
  ENSURE(md && strstr(md, "The filmstrips were not rendered: `--no-render` was given.\n"));
  free(md);
  html = dr_test_slurp("test_report_smoke_nr/report.html", NULL);
  ENSURE(html && strstr(html, "The filmstrips were not rendered: <code>--no-render</code> was given."));
  free(html);
  ENSURE(!file_exists("test_report_smoke_nr/filmstrip_off.png") && !file_exists("test_report_smoke_nr/filmstrip_on.png"));

  /* no EGL vendor (glvnd): the renderer's reason, exit 0 (as test_render_cli: without glvnd the
     variable has no effect) */
  rm_rf("test_report_smoke_noegl");
  snprintf(cmd, sizeof cmd,
           "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json '%s' report test_report_smoke.h5 -o test_report_smoke_noegl -q "
           "2> test_report_err.txt", b);
  ENSURE(run(cmd) == 0);
  md = dr_test_slurp("test_report_smoke_noegl/report.md", NULL);
  if (md && strstr(md, "](filmstrip_off.png)")) fprintf(stderr, "  (EGL is not glvnd: no-EGL path not exercised)\n");
  else {
    ENSURE(md && strstr(md, "The filmstrips were not rendered: the headless EGL renderer could not be opened (") &&
           strstr(md, "EGL"));
    ENSURE(!file_exists("test_report_smoke_noegl/filmstrip_off.png"));
    char *e = dr_test_slurp("test_report_err.txt", NULL);
    ENSURE(e && strstr(e, "warning: filmstrip of trial"));
    free(e);
  }
  free(md);

  /* --force covers the filmstrips: without it a folder holding only them is refused and
     untouched; with --force and --no-render the old ones go (they would show other trials) */
  remove("test_report_smoke_nr/report.md");
  remove("test_report_smoke_nr/report.html");
  remove("test_report_smoke_nr/trials.csv");
  FILE *g = fopen("test_report_smoke_nr/filmstrip_off.png", "w");
  fputs("old", g);
  fclose(g);
  snprintf(cmd, sizeof cmd, "'%s' report test_report_smoke.h5 -o test_report_smoke_nr 2> test_report_err.txt", b);
  ENSURE(run(cmd) == 2);
  char *e = dr_test_slurp("test_report_err.txt", NULL);
  ENSURE(e && strstr(e, "filmstrip_off.png") && strstr(e, "--force"));
  free(e);
  char *old = dr_test_slurp("test_report_smoke_nr/filmstrip_off.png", NULL);
  ENSURE(old && !strcmp(old, "old") && !file_exists("test_report_smoke_nr/report.md"));
  free(old);
  snprintf(cmd, sizeof cmd, "'%s' report test_report_smoke.h5 -o test_report_smoke_nr -q --force --no-render", b);
  ENSURE(run(cmd) == 0);
  ENSURE(!file_exists("test_report_smoke_nr/filmstrip_off.png") && file_exists("test_report_smoke_nr/report.md"));
}

/* section 7's closing paragraph says "significant gain" exactly when the pooled McNemar test
 * of /summary/paired is significant with c > b; expect_gain: 1 yes, 0 no, -1 either */
static void check_conclusion(const char *h5, const char *md_path, int expect_gain) {
  dr_schema s;
  void *rows = NULL;
  size_t n = 0;
  char err[512];
  ENSURE(dr_h5_read_table(h5, "/summary/paired", &s, &rows, &n, err, sizeof err) == 0);
  int cb = dr_schema_find(&s, "off_only"), cc = dr_schema_find(&s, "on_only");
  ENSURE(cb >= 0 && cc >= 0);
  int bsum = 0, csum = 0;
  for (size_t i = 0; i < n && cb >= 0 && cc >= 0; i++) {
    bsum += *dr_row_i32(&s, rows, i, cb);
    csum += *dr_row_i32(&s, rows, i, cc);
  }
  free(rows);
  double chi2, p;
  dr_mcnemar(bsum, csum, &chi2, &p);
  char *md = dr_test_slurp(md_path, NULL);
  ENSURE(md != NULL);
  if (!md) return;
  int says_gain = strstr(md, "a statistically significant gain") != NULL;
  int says_none = strstr(md, "the paper's contrast between the two does not appear") != NULL;
  fprintf(stderr, "  %s: b %d, c %d, exact p %.3g; report says gain %d, no contrast %d\n", h5, bsum, csum, p,
          says_gain, says_none);
  ENSURE(says_gain == (p < 0.05 && csum > bsum));
  ENSURE(!(says_gain && says_none));
  if (expect_gain >= 0) ENSURE(says_gain == expect_gain);
  free(md);
}

/* the closing paragraph of section 7 must agree with the paired test the report prints:
 * a real, deterministic campaign with tumbling releases (60 paired draws of tumble.yaml) */
static void test_conclusion_follows_mcnemar(void) {
  const char *b = bin(), *src = source_dir();
  ENSURE(b && src);
  if (!b || !src) return;
  char cmd[4096];
  remove("test_report_tumble.h5");
  snprintf(cmd, sizeof cmd,
           "'%s' campaign -c '%s/config/tumble.yaml' --trials 60 -o test_report_tumble.h5 --quiet > /dev/null 2>&1", b, src);
  ENSURE(run(cmd) == 0);
  rm_rf("test_report_tumble");
  snprintf(cmd, sizeof cmd, "'%s' report test_report_tumble.h5 -o test_report_tumble -q --no-render", b);
  ENSURE(run(cmd) == 0);
  check_conclusion("test_report_tumble.h5", "test_report_tumble/report.md", 1);
}

/* a real smoke campaign, once `droprig campaign` exists */
static void test_smoke(void) {
  const char *b = bin(), *src = source_dir();
  if (!b || !src) {
    fprintf(stderr, "  DROPRIG_BIN / DROPRIG_SOURCE_DIR not set (ctest sets them)\n");
    ENSURE(b && src);
    return;
  }
  char cfg[1024], cmd[4096];
  snprintf(cfg, sizeof cfg, "%s/config/smoke.yaml", src);
  if (!file_exists(cfg)) {
    fprintf(stderr, "  %s not present\n", cfg);
    ENSURE(file_exists(cfg));
    return;
  }
  remove("test_report_smoke.h5");
  snprintf(cmd, sizeof cmd, "'%s' campaign -c '%s' -o test_report_smoke.h5 > test_report_smoke.log 2>&1", b, cfg);
  int rc = run(cmd);
  if (rc != 0 || !file_exists("test_report_smoke.h5")) {
    fprintf(stderr, "  droprig campaign exited %d (see test_report_smoke.log)\n", rc);
    ENSURE(rc == 0 && file_exists("test_report_smoke.h5"));
    return;
  }
  rm_rf("test_report_smoke");
  snprintf(cmd, sizeof cmd, "'%s' report test_report_smoke.h5 -o test_report_smoke -q", b);
  ENSURE(run(cmd) == 0);
  dr_schema s;
  void *rows = NULL;
  size_t n = 0;
  char err[512];
  ENSURE(dr_h5_read_trials("test_report_smoke.h5", &s, &rows, &n, err, sizeof err) == 0);
  /* 3.5: the worst trial by peak force re-runs bit for bit, and its recorded peak force and CoM
     peak are the stored loads_<class>_peak_force maximum and peak_accel_g of that trial */
  {
    char *m5 = dr_test_slurp("test_report_smoke/report.md", NULL);
    const char *w = m5 ? strstr(m5, "| peak force | ") : NULL;
    int idx = -1;
    double pf = NAN, pc = NAN;
    ENSURE(w && sscanf(w, "| peak force | %d | bit for bit | %lf | %lf |", &idx, &pf, &pc) == 3);
    for (size_t i = 0; i < n && idx >= 0; i++) {
      if (*dr_row_i32(&s, rows, i, 0) != idx) continue;
      double best = 0;
      for (int k = 0; k < s.ncols; k++)
        if (strstr(s.cols[k].name, "_peak_force") && !strncmp(s.cols[k].name, "loads_", 6) &&
            s.cols[k].count == 1 && strcmp(s.cols[k].name, "loads_arm_peak_force_sum") != 0 &&
            strstr(s.cols[k].name, "leg") == NULL && strstr(s.cols[k].name, "per_arm") == NULL)
          best = fmax(best, *dr_row_f64(&s, rows, i, k));
      double g = *dr_row_f64(&s, rows, i, dr_schema_find(&s, "peak_accel_g"));
      ENSURE(fabs(pf - best) <= 5e-4 * best);
      ENSURE(fabs(pc - g) <= 5e-4 * g);
    }
    const char *a5 = m5 ? strstr(m5, "### 3.5 Worst cases over time") : NULL, *b5 = a5 ? strstr(a5, "### 3.6") : NULL;
    ENSURE(a5 && b5 && strstr(a5, "](worst_0_force.png)") && strstr(a5, "](worst_0_accel.png)"));
    if (a5 && b5) {
      const char *dff = strstr(a5, "differs");
      ENSURE(!dff || dff > b5); /* every re-run reproduced its row */
    }
    ENSURE(m5 && strstr(m5, "](exceed_force.png)"));
    free(m5);
  }
  free(rows);
  /* the smoke campaign carries the whole contract */
  char path[256];
  snprintf(path, sizeof path, "test_report_smoke/report.md");
  char *md = dr_test_slurp(path, NULL);
  int full = md && !strstr(md, "`/summary/retention` is not in this file") &&
             !strstr(md, "`/summary/paired` is not in this file") &&
             !strstr(md, "`/summary/loads` is not in this file") &&
             !strstr(md, "`/summary/orientation` is not in this file");
  if (!full) fprintf(stderr, "  smoke campaign lacks /summary tables\n");
  ENSURE(full); /* the campaign writes every /summary table */
  free(md);
  check_smoke_filmstrips(b);
  if (full) {
    check_report("test_report_smoke.h5", "test_report_smoke", n, 1);
    check_conclusion("test_report_smoke.h5", "test_report_smoke/report.md", 0);
  } else {
    char *m2 = dr_test_slurp(path, NULL);
    for (int i = 0; i < DR_REPORT_NSECTIONS; i++) ENSURE(m2 && strstr(m2, dr_report_section_title(i)));
    if (m2) check_figures("test_report_smoke", m2);
    free(m2);
    ENSURE(count_lines("test_report_smoke/trials.csv") == n + 1);
  }
}

/* the report's tables for a file without /summary come from the same computation as the
 * campaign's /summary (dr_summary_compute): the smoke file with /summary deleted prints the
 * numbers of the original's /summary */
static void test_summary_recomputed(void) {
  const char *b = bin();
  size_t len = 0;
  char *bytes = dr_test_slurp("test_report_smoke.h5", &len);
  ENSURE(b && bytes); /* test_smoke ran first */
  if (!b || !bytes) {
    free(bytes);
    return;
  }
  FILE *f = fopen("test_report_nosummary.h5", "wb");
  ENSURE(f && fwrite(bytes, 1, len, f) == len);
  if (f) fclose(f);
  free(bytes);
  hid_t h = H5Fopen("test_report_nosummary.h5", H5F_ACC_RDWR, H5P_DEFAULT);
  ENSURE(h >= 0 && H5Ldelete(h, "/summary", H5P_DEFAULT) >= 0);
  if (h >= 0) H5Fclose(h);
  rm_rf("test_report_nosummary");
  char cmd[2048];
  snprintf(cmd, sizeof cmd, "'%s' report test_report_nosummary.h5 -o test_report_nosummary -q --no-render", b);
  ENSURE(run(cmd) == 0);
  char *md = dr_test_slurp("test_report_nosummary/report.md", NULL);
  ENSURE(md && strstr(md, "computed from `/trials` (`/summary/retention` is not in this file)"));
  ENSURE(md && strstr(md, "computed from `/trials` (`/summary/loads` is not in this file)"));
  ENSURE(md && strstr(md, "computed from `/trials` (`/summary/paired` is not in this file)"));
  if (md) check_summary_numbers("test_report_smoke.h5", md);
  free(md);
}

static double now_s(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int big(int ntrials) {
  int nd = ntrials / 4 > 0 ? ntrials / 4 : 1;
  double t0 = now_s();
  int n = make_campaign("test_report_big.h5", 1, nd);
  double t1 = now_s();
  rm_rf("test_report_big");
  dr_report_opts o = dr_default_report_opts();
  o.input = "test_report_big.h5";
  o.out_dir = "test_report_big";
  char err[2048] = "";
  int rc = dr_report_write(&o, err, sizeof err);
  double t2 = now_s();
  fprintf(stderr, "%d trials: campaign file %.1f s, report %.1f s (rc %d %s)\n", n, t1 - t0, t2 - t1, rc, err);
  return rc;
}

int main(int argc, char **argv) {
  /* sanitizer builds: the report code runs in this process too (leak-checked here, with
   * fontconfig's caches released below); the droprig children keep those caches until exit,
   * which LeakSanitizer would turn into a non-zero exit status */
  const char *asan = getenv("ASAN_OPTIONS");
  char opts[1024];
  snprintf(opts, sizeof opts, "%s%sdetect_leaks=0", asan ? asan : "", asan && asan[0] ? ":" : "");
  setenv("ASAN_OPTIONS", opts, 1);
  int rc;
  if (argc == 3 && !strcmp(argv[1], "--big")) {
    rc = big(atoi(argv[2]));
  } else {
    RUN_TEST(test_synthetic);
    RUN_TEST(test_filmstrip_section);
    RUN_TEST(test_minimal_file);
    RUN_TEST(test_unfinished);
    RUN_TEST(test_paper_not_found);
    RUN_TEST(test_cli);
    RUN_TEST(test_smoke);
    RUN_TEST(test_summary_recomputed);
    RUN_TEST(test_conclusion_follows_mcnemar);
    rc = TEST_SUMMARY();
  }
  cairo_debug_reset_static_data();
  FcFini();
  return rc;
}
