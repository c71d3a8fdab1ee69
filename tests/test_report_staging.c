/* test_report_staging.c: `droprig report` writes DIR.tmp-PID and moves it into DIR only
 * when complete. A report that fails part way (a file-size limit makes a figure's write
 * fail) leaves an older report in DIR byte for byte, and no temporary folder; a user's own
 * file in DIR survives a --force report; a partial file (a shard) says so in the report's
 * first lines. */
#include "campaign_util.h"

#include "dr_test.h"

static char dir[256], cfg[512], log_path[512], full[512], shard[512], rep[512];

static const char *cfg_text =
    "sim.after_contact: 0.1\n"
    "release.height: 1.0\n"
    "campaign:\n"
    "  trials: 4\n"
    "  seed: 2\n"
    "  paired: true\n"
    "  device_mode: roll_pitch\n"
    "  store_timeseries: 2\n"
    "dispersions:\n"
    "  release.roll: uniform(-10, 10)\n";


static int sh(const char *fmt, const char *a, const char *b) {
  char cmd[2048];
  snprintf(cmd, sizeof cmd, fmt, a, b);
  return system(cmd);
}

static void test_failed_report_keeps_the_old_one(void) {
  char saved[600];
  snprintf(saved, sizeof saved, "%s.saved", rep);
  ENSURE(cu_run(log_path, "report", full, "-o", rep, "--no-render", "-q", NULL) == 0);
  ENSURE(sh("cp -r %s %s", rep, saved) == 0);
  /* 20 kB per file: the report's first PNG figure cannot be written */
  const char *args[] = {"report", shard, "-o", rep, "--force", "--no-render", "-q", NULL};
  int rc = cu_run_limited(log_path, 20000, args);
  char *msg = cu_read_text(log_path);
  fprintf(stderr, "  limited report: exit %d: %s", rc, msg);
  ENSURE(rc == 1);
  ENSURE(strstr(msg, rep) != NULL && strstr(msg, ".tmp-") == NULL);
  free(msg);
  ENSURE(sh("diff -r %s %s > /dev/null", rep, saved) == 0);
  ENSURE(sh("ls -d %s.tmp-* > /dev/null 2>&1 %s", rep, "") != 0);
  /* without --force: refused, unchanged */
  ENSURE(cu_run(log_path, "report", shard, "-o", rep, "--no-render", NULL) == 2);
  ENSURE(sh("diff -r %s %s > /dev/null", rep, saved) == 0);
  /* a --force report replaces it; a file of the user's in the folder stays */
  char notes[700];
  snprintf(notes, sizeof notes, "%s/notes.txt", rep);
  cu_write_text(notes, "mine\n");
  ENSURE(cu_run(log_path, "report", shard, "-o", rep, "--force", "--no-render", "-q", NULL) == 0);
  ENSURE(cu_exists(notes));
  ENSURE(sh("diff -q %s/report.md %s/report.md > /dev/null", rep, saved) != 0);
  ENSURE(sh("rm -rf %s %s", saved, "") == 0);
}

static void test_partial_file_says_so(void) {
  ENSURE(cu_run(log_path, "report", shard, "-o", rep, "--force", "--no-render", "-q", NULL) == 0);
  char md[700];
  snprintf(md, sizeof md, "%s/report.md", rep);
  char *t = cu_read_text(md);
  int line = 1;
  const char *p = strstr(t, "Partial file: 4 of 8 planned trials");
  for (const char *q = t; p && q < p; q++) line += *q == '\n';
  fprintf(stderr, "  'Partial file' at line %d of report.md\n", p ? line : -1);
  ENSURE(p && line <= 5);
  free(t);
  ENSURE(cu_run(log_path, "report", full, "-o", rep, "--force", "--no-render", "-q", NULL) == 0);
  t = cu_read_text(md);
  ENSURE(strstr(t, "Partial file") == NULL);
  free(t);
}

int main(void) {
  /* sanitizer builds: the droprig children keep fontconfig's caches until exit, which
   * LeakSanitizer would turn into a non-zero exit status (as in test_report) */
  cu_no_leak_check();
  cu_setup(dir, sizeof dir, "repstage", cfg, "c.yaml", log_path, "droprig.log", full, "full.h5", shard, "shard.h5",
           rep, "report", NULL);
  cu_write_text(cfg, cfg_text);
  int rc = cu_run(log_path, "campaign", "-c", cfg, "-o", full, "--quiet", NULL);
  ENSURE(rc == 0);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", shard, "--shard", "0/2", "--quiet", NULL) == 0);
  if (rc == 0) {
    RUN_TEST(test_failed_report_keeps_the_old_one);
    RUN_TEST(test_partial_file_says_so);
  }
  return cu_teardown(dir, TEST_SUMMARY());
}
