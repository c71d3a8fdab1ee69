/* test_cli.c: the droprig executable on bad input: one clear message naming file, key and
 * value, exit status 2, and no output file written; the library functions behind it return
 * the dr_rc values (src/dr_rc.h) that the exit status is made from. */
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

#include "config.h"
#include "dr_test.h"
#include "json.h"
#include "series.h"

static char out[8192];

/* runs droprig with args, stderr+stdout captured into out; returns the exit status */
static int run(const char *args) {
  const char *bin = getenv("DROPRIG_BIN");
  char cmd[4096];
  snprintf(cmd, sizeof cmd, "%s %s > cli_out.txt 2>&1", bin ? bin : "droprig", args);
  int st = system(cmd);
  FILE *f = fopen("cli_out.txt", "r");
  size_t n = f ? fread(out, 1, sizeof out - 1, f) : 0;
  out[n] = '\0';
  if (f) fclose(f);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int exists(const char *p) {
  struct stat st;
  return stat(p, &st) == 0;
}

static void write_file(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  fputs(text, f);
  fclose(f);
}

static void expect_bad(const char *args, const char *const *needles, int n) {
  remove("cli_result.json");
  char full[2048];
  snprintf(full, sizeof full, "trial %s -o cli_result.json", args);
  int st = run(full);
  fprintf(stderr, "   [%d] %s", st, out);
  ENSURE(st == 2);
  for (int i = 0; i < n; i++) {
    if (!strstr(out, needles[i])) fprintf(stderr, "   missing '%s'\n", needles[i]);
    ENSURE(strstr(out, needles[i]) != NULL);
  }
  ENSURE(!exists("cli_result.json"));
  ENSURE(strchr(out, '\n') == strrchr(out, '\n')); /* one line */
}

static void bad_inputs(void) {
  write_file("cli_unknown.yaml", "release:\n  height: 15\n  speeed: 3\n");
  const char *a[] = {"cli_unknown.yaml:3", "release.speeed", "3"};
  expect_bad("-c cli_unknown.yaml", a, 3);
  write_file("cli_type.yaml", "sim:\n  dt: fast\n");
  const char *b[] = {"cli_type.yaml:2", "sim.dt", "fast"};
  expect_bad("-c cli_type.yaml", b, 3);
  write_file("cli_mass.yaml", "rig:\n  hub_mass: -0.2\n");
  const char *c[] = {"cli_mass.yaml:2", "rig.hub_mass", "-0.2"};
  expect_bad("-c cli_mass.yaml", c, 3);
  const char *d[] = {"stage.travel", "0.05"};
  expect_bad("--set stage.travel=0.05", d, 2);
  const char *e[] = {"stage.offset_x", "0.03", "travel"};
  expect_bad("--set stage.offset_x=0.03", e, 3);
  const char *f[] = {"release.height", "0"};
  expect_bad("--set release.height=0", f, 2);
  const char *g[] = {"release.height", "-5"};
  expect_bad("--set release.height=-5", g, 2);
  const char *h[] = {"cli_missing.yaml", "cannot open"};
  expect_bad("-c cli_missing.yaml", h, 2);
  const char *i[] = {"--bogus"};
  expect_bad("--bogus", i, 1);
  /* a blank value is refused like an empty one (it read as 0) */
  const char *j[] = {"--set", "ground.friction", "' '", "not a number"};
  expect_bad("--set 'ground.friction= '", j, 4);
  write_file("cli_blank.yaml", "ground:\n  friction: \" \"\n");
  const char *k[] = {"cli_blank.yaml:2", "ground.friction", "not a number"};
  expect_bad("-c cli_blank.yaml", k, 3);
  const char *l[] = {"release.omega", "not a number"};
  expect_bad("--set 'release.omega=[1, , 2]'", l, 2);
  /* a check across keys blames the key the user gave, not the default it collides with */
  const char *m[] = {"--set: key 'rig.gear_radius': value '0.5'", "rig.gear_length", "diameter"};
  expect_bad("--set rig.gear_radius=0.5", m, 3);
  write_file("cli_gear.yaml", "rig:\n  gear_radius: 0.3\n");
  const char *n[] = {"cli_gear.yaml:2: key 'rig.gear_radius': value '0.3'", "rig.gear_length"};
  expect_bad("-c cli_gear.yaml", n, 2);
  /* in-range values the model cannot run are refused, saying why (issue 32: status nan) */
  const char *q[] = {"flight.rotor_drag", "sim.dt", "blow up"};
  expect_bad("--set flight.enabled=true --set flight.rotor_drag=0.5", q, 3);
  const char *r[] = {"rig.carriage_mass", "times heavier", "battery.mass"};
  expect_bad("--set rig.carriage_mass=0.01 --set battery.mass=5", r, 3);
  const char *o[] = {"did you mean 'release.height'"};
  expect_bad("--set release.heigth=3", o, 1);
}

static void help_and_version(void) {
  ENSURE(run("--help") == 0 && strstr(out, "trial") && strstr(out, "campaign"));
  ENSURE(run("--version") == 0 && strstr(out, "droprig "));
  ENSURE(run("trial --help") == 0 && strstr(out, "--json"));
  ENSURE(run("rig --help") == 0);
  ENSURE(run("frobnicate") == 2 && strstr(out, "frobnicate"));
}

static void good_trial_writes_json(void) {
  remove("cli_ok.json");
  ENSURE(run("trial --set release.height=2 --set sim.after_contact=0.2 --json -o cli_ok.json") == 0);
  ENSURE(strstr(out, "\"fall_time\"") && strstr(out, "\"loads\":{\"hub\":{\"impulse\""));
  ENSURE(exists("cli_ok.json"));
  ENSURE(run("rig") == 0 && strstr(out, "total mass 1.0800 kg"));
}

/* bad input is DR_BAD_INPUT (2, the exit status of bad input), a write error DR_FAIL (1) */
static void library_return_codes(void) {
  ENSURE(DR_OK == 0 && DR_FAIL == 1 && DR_BAD_INPUT == 2);
  char err[1024] = "";
  dr_spec sp;
  ENSURE(dr_config_load_spec(NULL, NULL, 0, &sp, err, sizeof err) == DR_OK);
  const char *travel[] = {"stage.travel=0.05"};
  ENSURE(dr_config_load_spec(NULL, travel, 1, &sp, err, sizeof err) == DR_BAD_INPUT && strstr(err, "stage.travel"));
  ENSURE(dr_config_load_spec("cli_missing.yaml", NULL, 0, &sp, err, sizeof err) == DR_BAD_INPUT &&
         strstr(err, "cannot open"));
  write_file("cli_twice.yaml", "sim:\n  dt: 0.001\nsim.dt: 0.002\n");
  ENSURE(dr_config_load_spec("cli_twice.yaml", NULL, 0, &sp, err, sizeof err) == DR_BAD_INPUT && strstr(err, "twice"));
  ENSURE(dr_config_apply_set(&sp, "no_equals_sign", err, sizeof err) == DR_BAD_INPUT);
  sp = dr_default_spec();
  ENSURE(dr_spec_validate(&sp, "test", err, sizeof err) == DR_OK);
  sp.metrics_upright_tilt = sp.metrics_inverted_tilt;
  ENSURE(dr_spec_validate(&sp, "test", err, sizeof err) == DR_BAD_INPUT && strstr(err, "metrics.upright_tilt"));
  sp = dr_default_spec();
  sp.imu_latency = 10.0 * DR_IMU_BUF / sp.imu_rate;
  ENSURE(dr_spec_check_imu(&sp, err, sizeof err) == DR_BAD_INPUT && strstr(err, "in flight"));
  sp = dr_default_spec();
  sp.rig_gear_length = sp.rig_gear_radius; /* shorter than the leg's diameter */
  dr_model *m = malloc(sizeof *m);
  ENSURE(m && dr_model_build(&sp, m, err, sizeof err) == DR_BAD_INPUT && strstr(err, "rig.gear_length"));
  free(m);
  dr_series ser;
  dr_series_init(&ser);
  FILE *ro = fopen("cli_twice.yaml", "r"); /* a stream that refuses writes */
  ENSURE(ro && dr_series_write_csv(&ser, ro) == DR_FAIL);
  if (ro) fclose(ro);
  dr_series_free(&ser);
}

/* the shortest decimal that reads back, without an exponent where Python's repr has none */
static void shortest_numbers(void) {
  static const struct {
    double v;
    const char *s;
  } c[] = {{30, "30"}, {0.6, "0.6"}, {1e-5, "1e-05"}, {1e-4, "0.0001"}, {0.1 + 0.2, "0.30000000000000004"},
           {3.1e-6, "3.1e-06"}, {1e16, "1e+16"}, {123456789012345.0, "123456789012345"}, {-0.0, "-0"},
           {5e4, "50000"}, {1.08, "1.08"}, {-2.5, "-2.5"}};
  char b[48];
  for (size_t i = 0; i < sizeof c / sizeof c[0]; i++) {
    dr_fmt_double(b, sizeof b, c[i].v);
    if (strcmp(b, c[i].s)) fprintf(stderr, "   %.17g -> %s, not %s\n", c[i].v, b, c[i].s);
    ENSURE(!strcmp(b, c[i].s) && strtod(b, NULL) == c[i].v);
  }
  char *buf = NULL;
  size_t len = 0;
  FILE *m = open_memstream(&buf, &len);
  dr_json_put_string(m, "a\"b\\c\n\x01\x7f\xc3\xa9\xff");
  dr_json_put_number(m, NAN);
  fclose(m);
  ENSURE(buf && !strcmp(buf, "\"a\\\"b\\\\c\\n\\u0001\\u007f\xc3\xa9\\ufffd\"null"));
  free(buf);
}

int main(void) {
  RUN_TEST(shortest_numbers);
  RUN_TEST(library_return_codes);
  RUN_TEST(bad_inputs);
  RUN_TEST(help_and_version);
  RUN_TEST(good_trial_writes_json);
  return TEST_SUMMARY();
}
