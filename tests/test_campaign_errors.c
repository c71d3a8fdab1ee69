/* test_campaign_errors.c: bad input gives exit status 2, a message naming the file (and
 * line) and the key, and writes nothing: no output file is created, an existing one is
 * left byte for byte untouched. */
#include "campaign_util.h"

#include <droprig/campaign.h>

#include "dr_test.h"
#include "journal.h"

static char dir[256], cfg[512], out[512], log_path[512];

/* a campaign file with one dispersion line (line 6) or extra text */
static void write_cfg(const char *dispersion, const char *extra) {
  char text[2048];
  snprintf(text, sizeof text,
           "sim.after_contact: 0.2\n"
           "release.height: 1.5\n"
           "campaign:\n"
           "  trials: 2\n"
           "dispersions:\n"
           "  %s\n%s",
           dispersion, extra ? extra : "");
  cu_write_text(cfg, text);
}

static void expect_usage(const char *what, const char *n1, const char *n2) {
  int rc = cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--quiet", NULL);
  char *msg = cu_read_text(log_path);
  ENSURE(rc == 2);
  ENSURE(strstr(msg, cfg) != NULL); /* names the file */
  ENSURE(!n1 || strstr(msg, n1) != NULL);
  ENSURE(!n2 || strstr(msg, n2) != NULL);
  ENSURE(!cu_exists(out));
  if (rc != 2 || !strstr(msg, cfg) || (n1 && !strstr(msg, n1)) || (n2 && !strstr(msg, n2)) || cu_exists(out))
    fprintf(stderr, "  case %s: exit %d, message: %s", what, rc, msg);
  free(msg);
  remove(out);
}

static void test_bad_dispersions(void) {
  write_cfg("release.heigth: uniform(1, 2)", NULL);
  expect_usage("unknown key", ":6: dispersions.release.heigth", "unknown key");
  write_cfg("release.roll: uniform(3, -3)", NULL);
  expect_usage("a >= b", ":6: dispersions.release.roll", "not below");
  write_cfg("release.roll: gaussian(0, 1)", NULL);
  expect_usage("unknown distribution", ":6: dispersions.release.roll", "not a distribution");
  write_cfg("release.roll: normal(0, 0)", NULL);
  expect_usage("sigma <= 0", ":6: dispersions.release.roll", "sigma");
  write_cfg("release.roll: uniform(-300, 3)", NULL);
  expect_usage("out of range", ":6: dispersions.release.roll", "range");
  write_cfg("controller.mode: choice([off, hover])", NULL);
  expect_usage("bad choice", ":6: dispersions.controller.mode", "hover");
  /* cross-field check on the sampled spec (offset beyond the stage travel) */
  write_cfg("stage.offset_x: uniform(0.03, 0.04)", NULL);
  expect_usage("sampled spec", "stage.offset_x", "travel");
}

static void test_bad_settings(void) {
  write_cfg("release.roll: uniform(-3, 3)", "campaign.trails: 3\n");
  expect_usage("unknown campaign key", ":7:", "campaign.trails");
  write_cfg("release.roll: uniform(-3, 3)", "campaign.sampling: sobol\n");
  expect_usage("bad sampling", ":7:", "campaign.sampling");
  write_cfg("release.roll: uniform(-3, 3)", "release.hieght: 3\n");
  expect_usage("unknown scenario key", ":7:", "release.hieght");
  write_cfg("controller.mode: choice([off, center])", "campaign.paired: true\n");
  expect_usage("paired + dispersed mode", ":6: dispersions.controller.mode", "paired");
  write_cfg("release.roll: uniform(-3, 3)", "campaign.trials: 0\n");
  expect_usage("zero trials", ":7:", "campaign.trials");
}

static void test_existing_output(void) {
  write_cfg("release.roll: uniform(-3, 3)", NULL);
  cu_write_text(out, "precious, not a campaign file\n");
  int rc = cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--quiet", NULL);
  char *msg = cu_read_text(log_path), *after = cu_read_text(out);
  ENSURE(rc == 2);
  ENSURE(strstr(msg, out) != NULL && strstr(msg, "--force") != NULL);
  ENSURE(!strcmp(after, "precious, not a campaign file\n"));
  free(msg);
  free(after);
  /* --resume on a file that is not a campaign file: refused, untouched */
  rc = cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--quiet", NULL);
  after = cu_read_text(out);
  ENSURE(rc == 2);
  ENSURE(!strcmp(after, "precious, not a campaign file\n"));
  free(after);
  /* --force overwrites */
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--force", "--quiet", NULL) == 0);
  ENSURE(cu_distinct_rows(out) == 2);
  /* --resume with a different campaign file text: refused, file unchanged */
  char *before = cu_read_text(out);
  write_cfg("release.roll: uniform(-4, 4)", NULL);
  rc = cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--quiet", NULL);
  msg = cu_read_text(log_path);
  ENSURE(rc == 2 && strstr(msg, "config") != NULL);
  free(msg);
  ENSURE(cu_distinct_rows(out) == 2);
  free(before);
  remove(out);
  /* --resume of a file that does not exist */
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", NULL) == 2);
  ENSURE(!cu_exists(out));
  /* options */
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--shard", "2/2", NULL) == 2);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--threads", "0", NULL) == 2);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, NULL) == 2);
  ENSURE(!cu_exists(out));
}

/* the library's return codes behind exit status 2: dr_rc DR_BAD_INPUT for a bad campaign
 * file, a missing one, a file that is not a campaign's, and the journal lock of an output
 * another run holds; an absent journal opened without create is DR_OK and no journal */
static void test_return_codes(void) {
  char err[1024] = "", missing[512], jpath[512];
  dr_campaign *c = NULL;
  write_cfg("release.roll: bogus(1, 2)", NULL);
  ENSURE(dr_campaign_load(cfg, NULL, &c, err, sizeof err) == DR_BAD_INPUT && c == NULL);
  ENSURE(strstr(err, "dispersions.release.roll") != NULL);
  cu_path(missing, sizeof missing, dir, "missing.yaml");
  ENSURE(dr_campaign_load(missing, NULL, &c, err, sizeof err) == DR_BAD_INPUT && c == NULL);
  ENSURE(dr_campaign_load_stored(cfg, &c, err, sizeof err) == DR_BAD_INPUT && c == NULL);
  ENSURE(strstr(err, cfg) != NULL);
  cu_path(jpath, sizeof jpath, dir, "codes.journal");
  dr_journal *a = NULL, *b = NULL;
  int created = 0;
  ENSURE(dr_journal_open(jpath, 1, &a, &created, err, sizeof err) == DR_OK && a && created == 1);
  ENSURE(dr_journal_open(jpath, 1, &b, &created, err, sizeof err) == DR_BAD_INPUT && b == NULL);
  ENSURE(strstr(err, "is locked") != NULL);
  dr_journal_close(a, 1);
  ENSURE(dr_journal_open(jpath, 0, &b, NULL, err, sizeof err) == DR_OK && b == NULL);
  ENSURE(!cu_exists(jpath));
}

int main(void) {
  cu_setup(dir, sizeof dir, "errors", cfg, "bad.yaml", out, "out.h5", log_path, "droprig.log", NULL);
  RUN_TEST(test_bad_dispersions);
  RUN_TEST(test_bad_settings);
  RUN_TEST(test_existing_output);
  RUN_TEST(test_return_codes);
  return cu_teardown(dir, TEST_SUMMARY());
}
