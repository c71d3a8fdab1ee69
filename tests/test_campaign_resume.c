/* test_campaign_resume.c: crash safety. A campaign killed with SIGKILL mid-run leaves its
 * last checkpoint (a complete file with the rows done by then) and its journal; --resume
 * runs only the missing trials and the finished /trials equals an uninterrupted run's
 * byte for byte. Ctrl-C (SIGINT) exits 130 with a --resume hint, and resuming that also
 * gives the identical table. (Kills at every write: test_campaign_killpoints.) */
#include "campaign_util.h"

#include "dr_test.h"

static char dir[256], cfg[512], log_path[512], ref[512];
static double ref_time;

/* long enough trials (the whole run ~1 s on 2 cores) that a kill can land after the first
 * 0.3 s checkpoint and before the end: with 0.2 s after contact the faster stepping of issue
 * 13 finished the run in 0.31 s, right at the first checkpoint */
static const char *cfg_text =
    "sim.after_contact: 1.2\n"
    "sim.rest_time: 2.0\n"
    "release.height: 1.5\n"
    "campaign:\n"
    "  trials: 120\n"
    "  seed: 21\n"
    "  store_timeseries: 6\n"
    "  flush_every: 1\n"
    "dispersions:\n"
    "  release.roll: uniform(-10, 10)\n"
    "  release.omega.y: normal(0, 20)\n";

/* starts the campaign, sends sig after a delay; retries with other delays until the
 * signal landed mid-run (some but not all rows flushed). Returns the distinct rows. */
static int interrupted_run(const char *out, int sig, int *status) {
  double frac = 0.4;
  int rows = -1;
  for (int attempt = 0; attempt < 5; attempt++) {
    char journal[600];
    snprintf(journal, sizeof journal, "%s.journal", out);
    remove(out);
    remove(journal);
    /* checkpoints every 0.3 s: a kill -9 then finds a (complete, partial) file to look at */
    const char *args[] = {"campaign", "-c", cfg, "-o", out, "--threads", "2", "--checkpoint", "0.3", NULL};
    pid_t pid = cu_spawnv(log_path, args);
    struct timespec ts = {(time_t)(ref_time * frac), (long)(1e9 * (ref_time * frac - (double)(time_t)(ref_time * frac)))};
    nanosleep(&ts, NULL);
    kill(pid, sig);
    *status = cu_wait(pid);
    rows = cu_exists(out) ? cu_distinct_rows(out) : 0;
    fprintf(stderr, "  signal %d after %.2f s: status %d, %d of 120 rows in the file\n", sig, ref_time * frac, *status,
            rows);
    if (rows > 0 && rows < 120) return rows;
    frac = rows <= 0 ? frac * 1.6 : frac * 0.5; /* too early / too late */
  }
  return rows;
}

static void test_kill9_resume(void) {
  char out[512];
  cu_path(out, sizeof out, dir, "killed.h5");
  int status;
  int rows = interrupted_run(out, SIGKILL, &status);
  ENSURE(status == 128 + SIGKILL);
  ENSURE(rows > 0 && rows < 120); /* the killed file opens and holds the flushed rows */
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--threads", "2", "--quiet", NULL) == 0);
  ENSURE(cu_same_trials(out, ref));
  char err[1024];
  int *idx = NULL, n = 0;
  ENSURE(dr_h5_list_timeseries(out, &idx, &n, err, sizeof err) == 0 && n == 6);
  free(idx);
  /* resuming a finished file runs nothing and changes nothing */
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--quiet", NULL) == 0);
  ENSURE(cu_same_trials(out, ref));
}

static void test_sigint_resume(void) {
  char out[512];
  cu_path(out, sizeof out, dir, "interrupted.h5");
  int status;
  int rows = interrupted_run(out, SIGINT, &status);
  ENSURE(status == 130);
  ENSURE(rows > 0 && rows < 120);
  char *msg = cu_read_text(log_path);
  ENSURE(strstr(msg, "--resume") != NULL);
  free(msg);
  /* a resume with other settings is refused and leaves the file alone */
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--seed", "22", NULL) == 2);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--trials", "100", NULL) == 2);
  ENSURE(cu_distinct_rows(out) == rows);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--threads", "1", "--quiet", NULL) == 0);
  ENSURE(cu_same_trials(out, ref));
}

int main(void) {
  cu_setup(dir, sizeof dir, "resume", cfg, "resume.yaml", log_path, "droprig.log", ref, "reference.h5", NULL);
  cu_write_text(cfg, cfg_text);
  double t0 = cu_now();
  int rc = cu_run(log_path, "campaign", "-c", cfg, "-o", ref, "--threads", "2", "--quiet", NULL);
  ref_time = cu_now() - t0;
  ENSURE(rc == 0);
  fprintf(stderr, "uninterrupted run: %.2f s\n", ref_time);
  if (rc == 0) {
    RUN_TEST(test_kill9_resume);
    RUN_TEST(test_sigint_resume);
  }
  fprintf(stderr, "resume tests took %.1f s\n", cu_now() - t0);
  return cu_teardown(dir, TEST_SUMMARY());
}
