/* test_fit.c: droprig fit (montecarlo/fit.h) recovers parameters that droprig itself put into
 * synthetic traces, its 95 % intervals cover the truth at their rate, parameters a slow force
 * trace cannot separate are flagged, and bad data exits 2 naming the file and line, with
 * nothing written.
 *
 * The synthetic force traces are made without the fit's own forward model: a trial's contact
 * log (src/series.h dr_contact_log, the rows of `droprig trial --impact`) is averaged over each
 * sample interval here, then noise is added and the trace goes through the CSV reader. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <droprig/model.h>
#include <droprig/trial.h>

#include "dr_test.h"
#include "fit.h"
#include "rng.h"
#include "series.h"

#define K_TRUE 5.0e4
#define C_TRUE 200.0

static void rec_substep(void *user, const dr_model *m, const dr_state *s, double h) {
  (void)m;
  dr_contact_log_substep(user, s, h);
}

/* the vertical ground force of spec's trial averaged over the sample intervals of t[0..n)
 * (model time), from the contact log rows (t, h, fz) */
static int clean_force(const dr_spec *spec, const double *t, int n, double *y) {
  dr_model *m = malloc(sizeof *m);
  char err[1024];
  dr_spec s = *spec;
  s.sim_after_contact = 0.3;
  if (!m || dr_model_build(&s, m, err, sizeof err) != DR_OK) {
    free(m);
    return -1;
  }
  dr_contact_log log;
  dr_contact_log_init(&log);
  dr_observer obs = {&log, NULL, rec_substep};
  dr_result r;
  int rc = dr_trial_run(m, 1, 0, &r, &obs, err, sizeof err) == DR_OK ? 0 : -1;
  for (int i = 0; i < n && rc == 0; i++) {
    double a = t[i] - 0.5 * (i > 0 ? t[i] - t[i - 1] : t[1] - t[0]);
    double b = t[i] + 0.5 * (i < n - 1 ? t[i + 1] - t[i] : t[n - 1] - t[n - 2]);
    double J = 0;
    for (int k = 0; k < log.n; k++) {
      const double *row = &log.data[(size_t)k * DR_CONTACT_LOG_NCOL];
      double lo = fmax(a, row[0]), hi = fmin(b, row[0] + row[1]);
      if (hi > lo) J += row[4] * (hi - lo);
    }
    y[i] = J / (b - a);
  }
  dr_contact_log_free(&log);
  free(m);
  return rc;
}

/* writes t + shift, y + noise as a trace CSV */
static void write_trace(const char *path, const char *col, const double *t, const double *y, int n, double shift,
                        double noise, uint64_t seed) {
  FILE *f = fopen(path, "w");
  dr_rng g = dr_rng_make(seed, 0, 0);
  fprintf(f, "t_s,%s\n", col);
  for (int i = 0; i < n; i++) fprintf(f, "%.9f,%.9g\n", t[i] + shift, y[i] + noise * dr_rng_normal(&g));
  fclose(f);
}

static int fit_file(const char *path, const dr_spec *start, const char *const *keys, int np, dr_fit_result *r) {
  dr_fit_drop *d = calloc(1, sizeof *d);
  char err[2048];
  int rc = dr_trace_read(path, &d->trace, err, sizeof err);
  dr_fit_param p[DR_FIT_MAX_KEYS];
  for (int j = 0; j < np && rc == DR_OK; j++) rc = dr_fit_param_lookup(keys[j], &p[j], err, sizeof err);
  dr_fit_options o = dr_fit_default_options();
  if (rc == DR_OK) rc = dr_fit_run(start, d, 1, p, np, &o, r, err, sizeof err);
  if (rc != DR_OK) fprintf(stderr, "fit of %s: %s\n", path, err);
  dr_trace_free(&d->trace);
  free(d);
  return rc;
}

static dr_spec drop_spec(double height) {
  dr_spec s = dr_default_spec();
  s.release_height = height;
  return s;
}

/* samples at rate (Hz) from t0 (model time) for dur seconds */
static int grid(double *t, double t0, double rate, double dur) {
  int n = (int)(dur * rate);
  for (int i = 0; i < n; i++) t[i] = t0 + i / rate;
  return n;
}

static const char *const KC[2] = {"ground.stiffness", "ground.damping"};

/* the start of the force-plate fits: the 2 m drop with k and c at 1.5x / 0.7x the truth */
static dr_spec plate_start(void) {
  dr_spec start = drop_spec(2.0);
  start.ground_stiffness = 1.5 * K_TRUE;
  start.ground_damping = 0.7 * C_TRUE;
  return start;
}

/* the 2 m drop on a force plate at rate Hz (0.2 s from 0.56 s, at most 1000 samples), 10 N of
 * noise (seed), its clock shift s ahead: written to path and k and c fitted from start */
static int fit_plate(const char *path, double rate, double shift, uint64_t seed, const dr_spec *start,
                     dr_fit_result *r) {
  static double t[1000], y[1000];
  dr_spec truth = drop_spec(2.0);
  int n = grid(t, 0.56, rate, 0.2);
  ENSURE(n <= 1000 && clean_force(&truth, t, n, y) == 0);
  write_trace(path, "force_N", t, y, n, shift, 10, seed);
  return fit_file(path, start, KC, 2, r);
}

/* a 2 m drop, 2 kHz force plate, 10 N noise, clock offset 12.3 ms: both keys back within
 * their intervals from 1.5x / 0.7x, the contact time found, nothing flagged */
static void test_recovers_force(void) {
  dr_spec start = plate_start();
  dr_fit_result r;
  ENSURE(fit_plate("fit_force.csv", 2000, 0.0123, 7, &start, &r) == DR_OK);
  fprintf(stderr, "  k %.1f [%.1f, %.1f], c %.2f [%.2f, %.2f], rms %.2f N, %d trials, corr %.3f\n", r.value[0],
          r.lo[0], r.hi[0], r.value[1], r.lo[1], r.hi[1], r.rms, r.trials, r.corr[0][1]);
  ENSURE(r.lo[0] <= K_TRUE && K_TRUE <= r.hi[0]);
  ENSURE(r.lo[1] <= C_TRUE && C_TRUE <= r.hi[1]);
  ENSURE(r.hi[0] / r.lo[0] < 1.2); /* a real measurement, not a wide interval */
  ENSURE(!r.poor[0] && !r.poor[1]);
  ENSURE(r.rms > 8 && r.rms < 12);  /* the noise, 10 N */
  ENSURE(r.rms_start > 5 * r.rms);
  ENSURE(fabs(r.sd[0] / r.value[0]) < 0.05);
  /* the model's first contact is at 0.6443-0.6444 s of model time: + 12.3 ms in the data */
  ENSURE(fabs(r.t_contact[0] - (0.6444 + 0.0123)) < 3e-4);
  ENSURE(!r.misfit[0]);
  dr_fit_result_free(&r);
  /* 1 kHz: the found onset is off by up to a sample, and the damper's jump at touch misplaced by
     a sample is a local minimum (k 71000, c 64, RMS 170 N) unless the start is aligned first */
  ENSURE(fit_plate("fit_force_1k.csv", 1000, 0.0123, 2, &start, &r) == DR_OK);
  fprintf(stderr, "  1 kHz: k %.1f [%.1f, %.1f], c %.2f [%.2f, %.2f], rms %.2f N\n", r.value[0], r.lo[0], r.hi[0],
          r.value[1], r.lo[1], r.hi[1], r.rms);
  ENSURE(r.lo[0] <= K_TRUE && K_TRUE <= r.hi[0]);
  ENSURE(r.lo[1] <= C_TRUE && C_TRUE <= r.hi[1]);
  ENSURE(r.rms < 12 && !r.misfit[0]);
  dr_fit_result_free(&r);
  /* gear.stroke with rigid legs changes nothing: unbounded alone, the other two keep their intervals */
  const char *k3[3] = {"ground.stiffness", "gear.stroke", "ground.damping"};
  ENSURE(fit_file("fit_force.csv", &start, k3, 3, &r) == DR_OK);
  ENSURE(r.poor[1] && !isfinite(r.sd[1]) && strstr(r.why[1], "do not depend on it"));
  ENSURE(!r.poor[0] && !r.poor[2]);
  ENSURE(r.lo[0] <= K_TRUE && K_TRUE <= r.hi[0] && r.hi[0] / r.lo[0] < 1.2);
  dr_fit_result_free(&r);
}

/* an accelerometer on the CoM (accel_g, 5 kHz, 2 g noise, its specific force with gravity: 1 g
 * at rest): the stiffness back within its interval from 2x */
static void test_recovers_accel(void) {
  static double t[2000], y[2000];
  dr_spec truth = drop_spec(1.0);
  int n = grid(t, 0.40, 5000, 0.12);
  char err[1024];
  ENSURE(dr_fit_simulate(&truth, DR_TRACE_ACCEL, "", t, n, 0.45, 0.2, y, err, sizeof err) == DR_OK);
  write_trace("fit_accel.csv", "accel_g", t, y, n, 0.0, 2.0, 3);
  dr_spec start = truth;
  start.ground_stiffness = 2 * K_TRUE;
  const char *keys[1] = {"ground.stiffness"};
  dr_fit_result r;
  ENSURE(fit_file("fit_accel.csv", &start, keys, 1, &r) == DR_OK);
  fprintf(stderr, "  accel: k %.1f [%.1f, %.1f], rms %.3f g\n", r.value[0], r.lo[0], r.hi[0], r.rms);
  ENSURE(r.lo[0] <= K_TRUE && K_TRUE <= r.hi[0]);
  ENSURE(r.rms > 1.6 && r.rms < 2.4);
  ENSURE(!r.poor[0]);
  dr_fit_result_free(&r);
  /* on a motor of a drop tilted 15 deg (--sensor motor_0): one leg lands first and the frame
     turns, so the motor's specific force is not the CoM's (in a level drop every point of the
     translating vehicle reads the same); the same key back */
  truth.release_roll = 15;
  start.release_roll = 15;
  ENSURE(dr_fit_simulate(&truth, DR_TRACE_ACCEL, "motor_0", t, n, 0.45, 0.2, y, err, sizeof err) == DR_OK);
  double ycom[2000];
  ENSURE(dr_fit_simulate(&truth, DR_TRACE_ACCEL, "", t, n, 0.45, 0.2, ycom, err, sizeof err) == DR_OK);
  double diff = 0;
  for (int i = 0; i < n; i++) diff = fmax(diff, fabs(y[i] - ycom[i]));
  ENSURE(diff > 1.0); /* the carriage's own motion: not the CoM's signal */
  write_trace("fit_accel_motor.csv", "accel_g", t, y, n, 0.0, 2.0, 4);
  dr_fit_drop *d = calloc(1, sizeof *d);
  dr_fit_param p;
  dr_fit_options o = dr_fit_default_options();
  snprintf(o.sensor, sizeof o.sensor, "motor_0");
  ENSURE(dr_trace_read("fit_accel_motor.csv", &d->trace, err, sizeof err) == DR_OK);
  ENSURE(dr_fit_param_lookup("ground.stiffness", &p, err, sizeof err) == DR_OK);
  ENSURE(dr_fit_run(&start, d, 1, &p, 1, &o, &r, err, sizeof err) == DR_OK);
  fprintf(stderr, "  accel on motor_0, 15 deg roll: k %.1f [%.1f, %.1f], rms %.3f g (largest difference from the CoM's %.1f g)\n",
          r.value[0], r.lo[0], r.hi[0], r.rms, diff);
  /* within 2 %, not within the interval: a frame point's motion in a tilted drop is not
     continuous in the keys (docs/calibration.md, section 8), its intervals are too narrow */
  ENSURE(fabs(r.value[0] / K_TRUE - 1) < 0.02);
  ENSURE(r.rms < 2.4);
  dr_fit_result_free(&r);
  dr_trace_free(&d->trace);
  free(d);
}

/* over 50 noise seeds, the 95 % intervals of both keys hold the truth in 90-99 of the 100
 * intervals (Bin(100, 0.95): outside that range with probability 0.035) */
static void test_coverage(void) {
  static double t[600], y[600];
  dr_spec truth = drop_spec(2.0);
  int n = grid(t, 0.60, 2000, 0.12);
  ENSURE(clean_force(&truth, t, n, y) == 0);
  dr_spec start = truth;
  start.ground_stiffness = 1.3 * K_TRUE;
  start.ground_damping = 0.8 * C_TRUE;
  int held = 0, total = 0, trials = 0;
  for (uint64_t seed = 1; seed <= 50; seed++) {
    write_trace("fit_coverage.csv", "force_N", t, y, n, 0.0, 20, 100 + seed);
    dr_fit_result r;
    if (fit_file("fit_coverage.csv", &start, KC, 2, &r) != DR_OK) {
      ENSURE(0);
      continue;
    }
    held += r.lo[0] <= K_TRUE && K_TRUE <= r.hi[0];
    held += r.lo[1] <= C_TRUE && C_TRUE <= r.hi[1];
    total += 2;
    trials += r.trials;
    dr_fit_result_free(&r);
  }
  fprintf(stderr, "  coverage: %d of %d intervals hold the truth (%d trials in all)\n", held, total, trials);
  ENSURE(total == 100);
  ENSURE(held >= 90 && held <= 99);
}

/* a force plate at 200 Hz sees the 5 ms impact in one or two samples: their means fix the impulse,
 * not how stiffness and damping share it; both are flagged */
static void test_slow_sampling_flagged(void) {
  dr_spec start = plate_start();
  dr_fit_result r;
  ENSURE(fit_plate("fit_slow.csv", 200, 0.0031, 11, &start, &r) == DR_OK);
  fprintf(stderr, "  200 Hz: k %.1f [%.1f, %.1f], c %.2f [%.2f, %.2f], corr %.4f; %s / %s\n", r.value[0], r.lo[0],
          r.hi[0], r.value[1], r.lo[1], r.hi[1], r.corr[0][1], r.why[0], r.why[1]);
  ENSURE(r.poor[0] && r.poor[1]);
  dr_fit_result_free(&r);
}

/* compliant legs (gear.model compliant) in series with the ground: a level drop lands on the legs
 * alone and cannot tell the two springs apart (correlation -1), an inverted drop lands on the
 * props, ground only; the two drops together (a manifest, each with its own --set) identify all
 * four keys */
static void test_manifest_identifies_gear(void) {
  static double t[1000], y[1000];
  const char *dir_sets[2] = {"", "release.roll=180"};
  const char *files[2] = {"fit_gear_level.csv", "fit_gear_inverted.csv"};
  for (int d = 0; d < 2; d++) {
    dr_spec truth = drop_spec(1.0);
    truth.gear_model = DR_GEAR_COMPLIANT;
    if (d == 1) truth.release_roll = 180;
    int n = grid(t, 0.40, 5000, 0.15);
    ENSURE(clean_force(&truth, t, n, y) == 0);
    write_trace(files[d], "force_N", t, y, n, 0.0, 10, 20 + d);
  }
  FILE *f = fopen("fit_gear_manifest.txt", "w");
  fprintf(f, "# level, then inverted\n%s\n%s %s\n", files[0], files[1], dir_sets[1]);
  fclose(f);
  const char *keys[4] = {"ground.stiffness", "ground.damping", "gear.stiffness", "gear.damping"};
  const double truth_v[4] = {5e4, 200, 2e4, 40};
  dr_fit_param p[4];
  char err[2048];
  for (int j = 0; j < 4; j++) ENSURE(dr_fit_param_lookup(keys[j], &p[j], err, sizeof err) == DR_OK);
  dr_spec start = drop_spec(1.0);
  start.gear_model = DR_GEAR_COMPLIANT;
  start.ground_stiffness = 8e4;
  start.ground_damping = 150;
  start.gear_stiffness = 3e4;
  start.gear_damping = 60;
  dr_fit_options o = dr_fit_default_options();
  for (int both = 0; both < 2; both++) {
    dr_fit_drop *drops = calloc(2, sizeof *drops);
    int nd = 0;
    if (both) ENSURE(dr_fit_read_manifest("fit_gear_manifest.txt", drops, &nd, 2, err, sizeof err) == DR_OK);
    else ENSURE(dr_trace_read(files[0], &drops[nd++].trace, err, sizeof err) == DR_OK);
    ENSURE(nd == both + 1);
    ENSURE(!both || (drops[1].nsets == 1 && !strcmp(drops[1].sets[0], "release.roll=180")));
    dr_fit_result r;
    ENSURE(dr_fit_run(&start, drops, nd, p, 4, &o, &r, err, sizeof err) == DR_OK);
    fprintf(stderr, "  %s: k %.0f [%.0f, %.0f] %d, gear k %.0f [%.0f, %.0f] %d, corr %.3f\n",
            both ? "level + inverted" : "level alone", r.value[0], r.lo[0], r.hi[0], r.poor[0], r.value[2], r.lo[2],
            r.hi[2], r.poor[2], r.corr[0][2]);
    if (!both) {
      ENSURE(r.poor[0] && r.poor[2]);
      ENSURE(fabs(r.corr[0][2]) > 0.95);
    } else {
      /* four intervals at once: each within 4 sd of the truth (one 95 % interval in five misses at
         random; the coverage itself is test_coverage's) */
      for (int j = 0; j < 4; j++) {
        fprintf(stderr, "    %s %.6g [%.6g, %.6g] sd %.3g: truth at %.2f sd\n", keys[j], r.value[j], r.lo[j], r.hi[j],
                r.sd[j], (truth_v[j] - r.value[j]) / r.sd[j]);
        ENSURE(!r.poor[j]);
        ENSURE(fabs(truth_v[j] - r.value[j]) < 4 * r.sd[j]);
        ENSURE(r.sd[j] < 0.03 * truth_v[j]);
      }
    }
    dr_fit_result_free(&r);
    for (int d = 0; d < nd; d++) dr_trace_free(&drops[d].trace);
    free(drops);
  }
}

/* runs droprig with args; returns its exit status, stderr+stdout into out */
static int run_droprig(const char *args, char *out, size_t len) {
  const char *bin = getenv("DROPRIG_BIN");
  char cmd[4096];
  snprintf(cmd, sizeof cmd, "%s %s 2>&1", bin ? bin : "droprig", args);
  FILE *p = popen(cmd, "r");
  size_t n = p ? fread(out, 1, len - 1, p) : 0;
  out[n] = '\0';
  int st = p ? pclose(p) : -1;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int exists(const char *path) {
  struct stat st;
  return stat(path, &st) == 0;
}

/* each bad input: exit 2, the message names the file and line (or the key), no -o DIR made */
static void test_bad_data(void) {
  const char *src = getenv("DROPRIG_SOURCE_DIR");
  char dir[1024];
  snprintf(dir, sizeof dir, "%s/tests/data/fit", src ? src : "..");
  struct {
    const char *file, *keys, *expect;
  } cases[] = {
      {"bad_time.csv", "ground.stiffness", "bad_time.csv:5: t_s 0.002 does not increase"},
      {"bad_nan.csv", "ground.stiffness", "bad_nan.csv:5: column 'force_N': 'nan' is not a finite number"},
      {"no_contact.csv", "ground.stiffness", "no_contact.csv: no contact in the trace"},
      {"both_columns.csv", "ground.stiffness", "both_columns.csv:1: the header must have exactly one of"},
      {"neither_column.csv", "ground.stiffness", "neither_column.csv:1: the header must have exactly one of"},
      {"drop2m_2k.csv", "ground.stifness", "--fit: unknown key 'ground.stifness'"},
      {"drop2m_2k.csv", "sim.contact_substeps", "key 'sim.contact_substeps' is not a real number"},
      {"drop2m_2k.csv", "ground.stiffness --sensor nopart", "--sensor: no part 'nopart'"},
  };
  rmdir("fit_bad_out");
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    char args[2048], out[8192];
    snprintf(args, sizeof args, "fit --data %s/%s --set release.height=2 --fit %s -o fit_bad_out", dir, cases[i].file,
             cases[i].keys);
    int st = run_droprig(args, out, sizeof out);
    int named = strstr(out, cases[i].expect) != NULL;
    if (st != 2 || !named) fprintf(stderr, "  %s: exit %d, said: %s", cases[i].file, st, out);
    ENSURE(st == 2);
    ENSURE(named);
    ENSURE(!exists("fit_bad_out"));
  }
  /* a manifest line that is not key=value names the manifest's line */
  FILE *f = fopen("fit_manifest_bad.txt", "w");
  fprintf(f, "# drops\n%s/drop2m_2k.csv release.height=2\n%s/drop2m_2k.csv release.height\n", dir, dir);
  fclose(f);
  char out[8192];
  int st = run_droprig("fit --manifest fit_manifest_bad.txt --fit ground.stiffness -o fit_bad_out", out, sizeof out);
  ENSURE(st == 2);
  ENSURE(strstr(out, "fit_manifest_bad.txt:3: 'release.height': expected key=value") != NULL);
  ENSURE(!exists("fit_bad_out"));
}

/* the stored trace is today's physics: tests/data/fit/drop2m_2k.csv less the clean force of
 * today's 2 m drop (averaged here over the same sample intervals, the 12.3 ms clock offset
 * taken off) is its 10 N noise alone. A change of the contact physics fails here first, with
 * the remedy (the CLI fit below would only see a biased key): the trace made before issue 27's
 * located touchdowns was 269 N off at the first contact sample (RMS 25.3 N; today's: 29 N,
 * 9.5 N) and fitted ground.stiffness 54310 [53199, 55444] */
static void test_stored_trace_current(void) {
  const char *src = getenv("DROPRIG_SOURCE_DIR");
  char path[1024], line[256];
  snprintf(path, sizeof path, "%s/tests/data/fit/drop2m_2k.csv", src ? src : "..");
  static double t[1000], y[1000], m[1000];
  int n = 0;
  FILE *f = fopen(path, "r");
  ENSURE(f != NULL);
  if (!f) return;
  while (n < 1000 && fgets(line, sizeof line, f))
    if (sscanf(line, "%lf,%lf", &t[n], &y[n]) == 2) t[n] -= 0.0123, n++;
  fclose(f);
  ENSURE(n == 400);
  dr_spec truth = drop_spec(2.0);
  ENSURE(clean_force(&truth, t, n, m) == 0);
  double ss = 0, worst = 0, pk = 0;
  for (int i = 0; i < n; i++) {
    ss += (y[i] - m[i]) * (y[i] - m[i]);
    worst = fmax(worst, fabs(y[i] - m[i]));
    pk = fmax(pk, m[i]);
  }
  double rms = sqrt(ss / n);
  fprintf(stderr, "  stored trace less today's model: RMS %.2f N, largest %.1f N (noise 10 N; model peak %.0f N)\n", rms,
          worst, pk);
  int ok = rms > 8 && rms < 12 && worst < 45 && pk > 1000;
  if (!ok)
    fprintf(stderr, "  the physics changed: regenerate it (tests/data/fit/make_trace.py, its options in its header) "
            "and re-measure docs/calibration.md sections 2-3\n");
  ENSURE(ok);
}

/* the CLI end to end on the stored trace: JSON fields, the files of -o DIR, and fit.yaml read
 * back as a campaign include with the dispersions */
static void test_cli_outputs(void) {
  const char *src = getenv("DROPRIG_SOURCE_DIR");
  char args[2048], out[16384];
  (void)system("rm -rf fit_cli_out"); /* a fit left by an earlier run is not replaced without --force */
  snprintf(args, sizeof args,
           "fit --data %s/tests/data/fit/drop2m_2k.csv --set release.height=2 --set ground.stiffness=8e4 "
           "--fit ground.stiffness,ground.damping --json -o fit_cli_out", src ? src : "..");
  int st = run_droprig(args, out, sizeof out);
  ENSURE(st == 0);
  double k = 0, lo = 0, hi = 0;
  const char *p = strstr(out, "\"ground.stiffness\": {\"value\": ");
  ENSURE(p && sscanf(p, "\"ground.stiffness\": {\"value\": %lf, \"ci95\": [%lf, %lf]", &k, &lo, &hi) == 3);
  ENSURE(lo <= K_TRUE && K_TRUE <= hi && lo < k && k < hi);
  ENSURE(strstr(out, "\"rms\": ") && strstr(out, "\"n\": ") && strstr(out, "\"correlation\": [[1, "));
  ENSURE(exists("fit_cli_out/fit.yaml") && exists("fit_cli_out/fit-values.yaml") && exists("fit_cli_out/fit.png") &&
         exists("fit_cli_out/fit.json") && exists("fit_cli_out/fit.csv"));
  /* again into the same DIR: refused up front (exit 2), the files as they were; --force replaces */
  struct stat before, after;
  ENSURE(stat("fit_cli_out/fit.yaml", &before) == 0);
  char again[2300];
  snprintf(again, sizeof again, "%s --max-iter 1", args);
  ENSURE(run_droprig(again, out, sizeof out) == 2 && strstr(out, "exists; use --force"));
  ENSURE(stat("fit_cli_out/fit.yaml", &after) == 0 && after.st_ino == before.st_ino &&
         after.st_mtim.tv_nsec == before.st_mtim.tv_nsec && after.st_mtim.tv_sec == before.st_mtim.tv_sec);
  snprintf(again, sizeof again, "%s --force", args);
  ENSURE(run_droprig(again, out, sizeof out) == 0);
  ENSURE(stat("fit_cli_out/fit.yaml", &after) == 0 && after.st_ino != before.st_ino);
  FILE *f = fopen("fit_cli_campaign.yaml", "w");
  fprintf(f, "include: fit_cli_out/fit.yaml\nrelease.height: 2\ncampaign:\n  trials: 3\n");
  fclose(f);
  st = run_droprig("config -c fit_cli_campaign.yaml", out, sizeof out);
  ENSURE(st == 0);
  ENSURE(strstr(out, "2 dispersed dimensions") != NULL);
  ENSURE(strstr(out, "dispersions.ground.stiffness: normal(") != NULL || strstr(out, "ground.stiffness: normal(") != NULL);
  if (st != 0 || !strstr(out, "normal(")) fprintf(stderr, "%s", out);
}

/* droprig bench's fit row: the two-key fit of a 2 m drop runs and meets the truth (5 %) in well
 * under 200 trials (a count, not a timing: the cores are shared) */
static void test_bench_row(void) {
  double cpu;
  int trials, iter;
  char err[1024];
  ENSURE(dr_fit_bench(&cpu, &trials, &iter, err, sizeof err) == DR_OK);
  fprintf(stderr, "  bench: %.3f s thread CPU, %d trials, %d iterations\n", cpu, trials, iter);
  ENSURE(trials > 5 && trials < 200);
}

int main(void) {
  RUN_TEST(test_recovers_force);
  RUN_TEST(test_recovers_accel);
  RUN_TEST(test_slow_sampling_flagged);
  RUN_TEST(test_manifest_identifies_gear);
  RUN_TEST(test_bad_data);
  RUN_TEST(test_stored_trace_current);
  RUN_TEST(test_cli_outputs);
  RUN_TEST(test_bench_row);
  RUN_TEST(test_coverage);
  return TEST_SUMMARY();
}
