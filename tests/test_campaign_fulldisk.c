/* test_campaign_fulldisk.c: write errors. A file-size limit (RLIMIT_FSIZE, as `ulimit -f`;
 * writes past it fail with EFBIG like a full disk fails with ENOSPC) makes the journal or
 * the HDF5 file fail part way. The campaign and merge must exit 1 (not crash) with a
 * message naming the file, leave the output path absent or complete, keep what was
 * journalled (the resume runs only the rest) and, without the limit, --resume must give
 * the uninterrupted run's table. Limits are picked from the reference run's own file
 * sizes: below the journal's (fails mid-run) and between the journal's and the HDF5
 * file's (every trial journalled, the final file fails). Also: merge refuses a missing
 * shard unless --allow-partial, and a merge killed at its writes never leaves a broken
 * ALL.h5. */
#include "strace_util.h"

#include "dr_test.h"

static char dir[256], cfg[512], log_path[512], ref[512], out[512], journal[600];

/* no time series: the journal (rows only) is then much smaller than the HDF5 file */
static const char *cfg_text =
    "sim.after_contact: 0.1\n"
    "release.height: 1.0\n"
    "campaign:\n"
    "  trials: 16\n"
    "  seed: 3\n"
    "  paired: true\n"
    "  device_mode: roll_pitch\n"
    "  flush_every: 1\n"
    "dispersions:\n"
    "  release.roll: uniform(-10, 10)\n";

static long file_size(const char *p) {
  struct stat st;
  return stat(p, &st) == 0 ? (long)st.st_size : -1;
}

/* trials the last run says it ran ("N trials run"), -1 if not said */
static int trials_run(void) {
  char *t = cu_read_text(log_path);
  int n = -1;
  /* the closing line, not the progress lines before it */
  for (const char *p = strstr(t, "campaign: "); p && n < 0; p = strstr(p + 1, "campaign: ")) {
    int end = -1;
    if (sscanf(p, "campaign: %d trials run%n", &n, &end) != 1 || end < 0) n = -1;
  }
  free(t);
  return n;
}

/* a limited run, then a resume without the limit; returns the journal's size after the
 * failure */
static long limited_campaign(long limit, int expect_all_journalled) {
  remove(out);
  remove(journal);
  fprintf(stderr, "  limit %ld bytes\n", limit);
  const char *args[] = {"campaign", "-c", cfg, "-o", out, "--threads", "2", "--quiet", NULL};
  int st = cu_run_limited(log_path, limit, args);
  ENSURE(st == 1);
  ENSURE(cu_log_has(log_path, out));
  ENSURE(cu_log_has(log_path, "File too large"));
  ENSURE(!cu_exists(out) || cu_distinct_rows(out) >= 0);
  long js = file_size(journal);
  ENSURE(js > 0);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--threads", "2", NULL) == 0);
  int ran = trials_run();
  fprintf(stderr, "  journal %ld bytes; the resume ran %d of 32 trials\n", js, ran);
  if (expect_all_journalled) ENSURE(ran == 0); /* nothing finished was lost */
  else ENSURE(ran > 0 && ran < 32);
  ENSURE(cu_same_trials(out, ref) && !cu_exists(journal));
  return js;
}

static void test_full_disk_campaign(void) {
  long fsize = file_size(ref);
  size_t rs = 0;
  cu_table *t = malloc(sizeof *t);
  if (cu_read_trials(ref, t) == 0) rs = t->schema.row_size;
  free(t->rows);
  free(t);
  fprintf(stderr, "  reference file %ld bytes, rows of %zu bytes\n", fsize, rs);
  /* half the file: far more than the journal (32 rows + the config texts), so every trial
   * is journalled and the HDF5 file fails */
  long js = limited_campaign(fsize / 2, 1);
  ENSURE(js > 32 * (long)rs && js < fsize / 2);
  /* the journal fills up half way through the rows */
  limited_campaign(js - 16 * (long)(rs + 32), 0);
  /* just above the journal */
  limited_campaign(js + 4096, 1);
}

static void test_full_disk_merge(void) {
  char s0[600], s1[600], all[600];
  cu_path(s0, sizeof s0, dir, "s0.h5");
  cu_path(s1, sizeof s1, dir, "s1.h5");
  cu_path(all, sizeof all, dir, "all.h5");
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", s0, "--shard", "0/2", "--quiet", NULL) == 0);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", s1, "--shard", "1/2", "--quiet", NULL) == 0);
  const char *args[] = {"merge", s0, s1, "-o", all, NULL};
  ENSURE(cu_run_limited(log_path, file_size(ref) / 2, args) == 1);
  ENSURE(cu_log_has(log_path, all) && cu_log_has(log_path, "File too large"));
  ENSURE(!cu_exists(all));
  /* no temporary left either */
  char cmd[1400];
  snprintf(cmd, sizeof cmd, "ls %s | grep -q 'all.h5.tmp'", dir);
  ENSURE(system(cmd) != 0);
  /* a missing shard: exit 1 and nothing written, unless --allow-partial */
  ENSURE(cu_run(log_path, "merge", s0, "-o", all, NULL) == 1);
  ENSURE(cu_log_has(log_path, "--allow-partial") && !cu_exists(all));
  ENSURE(cu_run(log_path, "merge", s0, "-o", all, "--allow-partial", NULL) == 0);
  ENSURE(cu_distinct_rows(all) == 16);
  double complete = -1;
  char err[512];
  ENSURE(dr_h5_read_attr_f64(all, "/", "complete", &complete, err, sizeof err) == 0 && complete == 0);
  ENSURE(cu_run(log_path, "merge", s0, s1, "-o", all, "--force", NULL) == 0);
  ENSURE(cu_same_trials(all, ref));
  ENSURE(dr_h5_read_attr_f64(all, "/", "complete", &complete, err, sizeof err) == 0 && complete == 1);
}

/* merge killed (SIGKILL) at each of its writes: ALL.h5 is absent or complete, never a
 * 0-row or half-written file (needs strace) */
static void test_merge_killed(void) {
  if (!su_find()) {
    fprintf(stderr, "  strace not installed: skipped\n");
    return;
  }
  char s0[600], s1[600], all[600], trace[600];
  cu_path(s0, sizeof s0, dir, "s0.h5");
  cu_path(s1, sizeof s1, dir, "s1.h5");
  cu_path(all, sizeof all, dir, "killed_all.h5");
  cu_path(trace, sizeof trace, dir, "merge_trace.txt");
  const char *args[] = {"merge", s0, s1, "-o", all, "--force", NULL};
  ENSURE(su_run(log_path, trace, "pwrite64,rename", NULL, NULL, 0, args) == 0);
  int nw = su_count(trace, "pwrite64"), points = 0, bad = 0;
  fprintf(stderr, "  merge: %d pwrite64 calls\n", nw);
  ENSURE(nw > 5);
  const char *calls[2] = {"pwrite64", "rename"};
  for (int k = 0; k < 2; k++)
    for (int nth = 1; nth <= (k ? 1 : nw); nth += 2) { /* every other write, and the rename */
      remove(all);
      int st = su_run(log_path, NULL, calls[k], calls[k], "KILL", nth, args);
      int ok = st == 128 + SIGKILL && (!cu_exists(all) || cu_same_trials(all, ref));
      points++;
      bad += !ok;
    }
  fprintf(stderr, "  merge killed at %d of its writes, %d bad\n", points, bad);
  ENSURE(points > 3 && bad == 0);
}

int main(void) {
  cu_setup(dir, sizeof dir, "fulldisk", cfg, "disk.yaml", log_path, "droprig.log", ref, "reference.h5", out, "out.h5",
           NULL);
  snprintf(journal, sizeof journal, "%s.journal", out);
  cu_write_text(cfg, cfg_text);
  double t0 = cu_now();
  int rc = cu_run(log_path, "campaign", "-c", cfg, "-o", ref, "--threads", "2", "--quiet", NULL);
  ENSURE(rc == 0);
  if (rc == 0) {
    RUN_TEST(test_full_disk_campaign);
    RUN_TEST(test_full_disk_merge);
    RUN_TEST(test_merge_killed);
  }
  fprintf(stderr, "full-disk tests took %.1f s\n", cu_now() - t0);
  return cu_teardown(dir, TEST_SUMMARY());
}
