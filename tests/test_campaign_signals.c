/* test_campaign_signals.c: SIGINT and SIGTERM while loading, at the start, the middle and
 * the finish of a campaign, delivered by strace at a fixed system call so the phase is
 * certain: at the config file's openat (nothing may be written), at the journal's first
 * ftruncate (setting up, before any trial), at a journal fsync half way,
 * and at the rename that moves the finished file into place. Each must exit 130 (SIGINT)
 * or 143 (SIGTERM) with a message, leave a complete file, and (start, middle) resume to
 * the uninterrupted run's /trials. Also: a refused --resume writes nothing (journal and
 * file byte for byte), --resume of a finished file changes nothing, --force on a running
 * campaign's output is refused before anything is touched, and --max-failed stops a run
 * (exit 1) that --resume without it then finishes. Needs strace; skipped (77) without. */
#include "strace_util.h"

#include "dr_test.h"

static char dir[256], cfg[512], mf_cfg[512], log_path[512], ref[512], out[512], journal[600];

static const char *cfg_text =
    "sim.after_contact: 0.1\n"
    "release.height: 1.0\n"
    "campaign:\n"
    "  trials: 8\n"
    "  seed: 9\n"
    "  store_timeseries: 2\n"
    "  flush_every: 1\n"
    "dispersions:\n"
    "  release.roll: uniform(-10, 10)\n";

/* seed 1: 2 of the 12 trials have an invalid sampled spec (upright_tilt >= inverted_tilt) */
static const char *mf_text =
    "sim.after_contact: 0.1\n"
    "release.height: 1.0\n"
    "campaign:\n"
    "  trials: 12\n"
    "  seed: 1\n"
    "dispersions:\n"
    "  metrics.upright_tilt: uniform(60, 180)\n";

static int run_signalled(const char *call, const char *sig, int when) {
  const char *args[] = {"campaign", "-c", cfg, "-o", out, "--threads", "1", "--quiet", "--checkpoint", "0", NULL};
  return su_run(log_path, "/dev/null", call, call, sig, when, args);
}

static int resume(void) {
  return cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--threads", "2", "--quiet", NULL);
}

static void phase(const char *name, const char *call, int when, int finishing) {
  const char *sigs[2] = {"INT", "TERM"};
  for (int k = 0; k < 2; k++) {
    fprintf(stderr, "  SIG%s at %s (%s #%d)\n", sigs[k], name, call, when);
    remove(out);
    remove(journal);
    int st = run_signalled(call, sigs[k], when);
    ENSURE(st == (k ? 143 : 130));
    ENSURE(cu_log_has(log_path, k ? "SIGTERM" : "SIGINT"));
    int rows = cu_exists(out) ? cu_distinct_rows(out) : -1;
    ENSURE(rows >= 0); /* a complete (checkpoint or finished) file */
    if (finishing) {
      ENSURE(cu_log_has(log_path, "complete") && !cu_exists(journal) && cu_same_trials(out, ref));
    } else {
      ENSURE(cu_log_has(log_path, "--resume") && cu_exists(journal) && rows < 8);
      ENSURE(resume() == 0);
      ENSURE(cu_same_trials(out, ref) && !cu_exists(journal));
    }
  }
}

static void test_signal_phases(void) {
  /* while the config file is opened: nothing written at all */
  const char *sigs[2] = {"INT", "TERM"};
  for (int k = 0; k < 2; k++) {
    fprintf(stderr, "  SIG%s while loading (openat of the config)\n", sigs[k]);
    remove(out);
    remove(journal);
    const char *args[] = {"campaign", "-c", cfg, "-o", out, "--quiet", NULL};
    ENSURE(su_run_path(log_path, "/dev/null", cfg, "openat", "openat", sigs[k], 1, args) == (k ? 143 : 130));
    ENSURE(cu_log_has(log_path, "nothing was written") && !cu_exists(out) && !cu_exists(journal));
  }
  phase("start", "ftruncate", 1, 0);
  phase("middle", "fsync", 8, 0);
  phase("finish", "rename", 1, 1);
}

static int same_bytes(const char *a, const char *b) {
  char cmd[1400];
  snprintf(cmd, sizeof cmd, "cmp -s %s %s", a, b);
  return system(cmd) == 0;
}

static void test_refused_resume_writes_nothing(void) {
  remove(out);
  remove(journal);
  ENSURE(run_signalled("fsync", "TERM", 8) == 143);
  char save_out[700], save_j[700], cmd[3000];
  snprintf(save_out, sizeof save_out, "%s.saved", out);
  snprintf(save_j, sizeof save_j, "%s.saved", journal);
  snprintf(cmd, sizeof cmd, "cp %s %s && cp %s %s", out, save_out, journal, save_j);
  ENSURE(system(cmd) == 0);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--seed", "10", NULL) == 2);
  ENSURE(cu_log_has(log_path, "seed"));
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--trials", "7", NULL) == 2);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, NULL) == 2); /* neither --resume nor --force */
  ENSURE(same_bytes(out, save_out) && same_bytes(journal, save_j));
  ENSURE(resume() == 0 && cu_same_trials(out, ref));
  /* a finished file: --resume is a no-op, the file is not rewritten */
  snprintf(cmd, sizeof cmd, "cp %s %s", out, save_out);
  ENSURE(system(cmd) == 0);
  struct stat a, b;
  ENSURE(stat(out, &a) == 0);
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", NULL) == 0);
  ENSURE(cu_log_has(log_path, "already complete"));
  ENSURE(stat(out, &b) == 0 && a.st_ino == b.st_ino && same_bytes(out, save_out) && !cu_exists(journal));
  remove(save_out);
  remove(save_j);
}

/* --force on the output of a running campaign: refused (2) before touching anything */
static void test_force_takes_the_lock_first(void) {
  remove(out);
  remove(journal);
  char log2[600];
  snprintf(log2, sizeof log2, "%s.2", log_path);
  /* the first campaign pauses 2 s (strace injects a delay) at its third journal fsync */
  char inject[64];
  snprintf(inject, sizeof inject, "inject=fsync:delay_enter=2000000:when=3");
  const char *argv[] = {su_strace, "-f", "-qq", "-o", "/dev/null", "-e", "trace=fsync", "-e", inject, cu_bin(),
                        "campaign", "-c", cfg, "-o", out, "--threads", "1", "--quiet", NULL};
  pid_t pid = cu_spawn_argv(log2, argv, &su_child);
  for (int i = 0; i < 200 && !cu_exists(journal); i++) {
    struct timespec ts = {0, 10000000};
    nanosleep(&ts, NULL);
  }
  ENSURE(cu_exists(journal));
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--force", "--quiet", NULL) == 2);
  ENSURE(cu_log_has(log_path, "locked"));
  ENSURE(cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--quiet", NULL) == 2);
  ENSURE(cu_wait(pid) == 0); /* the first one is untouched and finishes */
  ENSURE(cu_same_trials(out, ref) && !cu_exists(journal));
}

static void test_max_failed(void) {
  char mref[600], mout[600];
  cu_path(mref, sizeof mref, dir, "mf_ref.h5");
  cu_path(mout, sizeof mout, dir, "mf.h5");
  ENSURE(cu_run(log_path, "campaign", "-c", mf_cfg, "-o", mref, "--threads", "2", "--quiet", NULL) == 0);
  cu_table *t = malloc(sizeof *t);
  int failed = 0;
  if (cu_read_trials(mref, t) == 0)
    for (size_t i = 0; i < t->n; i++) failed += *dr_row_i32(&t->schema, t->rows, i, 1) != 0;
  free(t->rows);
  free(t);
  fprintf(stderr, "  %d of 12 trials failed\n", failed);
  ENSURE(failed >= 1);
  char lim[16];
  snprintf(lim, sizeof lim, "%d", failed);
  ENSURE(cu_run(log_path, "campaign", "-c", mf_cfg, "-o", mout, "--max-failed", lim, "--quiet", NULL) == 0);
  snprintf(lim, sizeof lim, "%d", failed - 1);
  ENSURE(cu_run(log_path, "campaign", "-c", mf_cfg, "-o", mout, "--force", "--threads", "1", "--max-failed", lim,
                "--quiet", NULL) == 1);
  ENSURE(cu_log_has(log_path, "--max-failed"));
  ENSURE(cu_distinct_rows(mout) >= 1 && cu_distinct_rows(mout) <= 12);
  ENSURE(cu_run(log_path, "campaign", "-c", mf_cfg, "-o", mout, "--resume", "--quiet", NULL) == 0);
  ENSURE(cu_same_trials(mout, mref));
}

int main(void) {
  if (!su_find()) {
    fprintf(stderr, "strace not installed (scripts/deps.sh installs it): skipped\n");
    return 77;
  }
  cu_setup(dir, sizeof dir, "signals", cfg, "sig.yaml", mf_cfg, "maxfailed.yaml", log_path, "droprig.log",
           ref, "reference.h5", out, "out.h5", NULL);
  snprintf(journal, sizeof journal, "%s.journal", out);
  cu_write_text(cfg, cfg_text);
  cu_write_text(mf_cfg, mf_text);
  double t0 = cu_now();
  int rc = cu_run(log_path, "campaign", "-c", cfg, "-o", ref, "--threads", "2", "--quiet", NULL);
  ENSURE(rc == 0);
  if (rc == 0) {
    RUN_TEST(test_signal_phases);
    RUN_TEST(test_refused_resume_writes_nothing);
    RUN_TEST(test_force_takes_the_lock_first);
    RUN_TEST(test_max_failed);
  }
  fprintf(stderr, "signal tests took %.1f s\n", cu_now() - t0);
  return cu_teardown(dir, TEST_SUMMARY());
}
