/* test_campaign_killpoints.c: a kill at every write. A small campaign with time series is
 * run under strace, which kills it (SIGKILL) on entry to the N-th pwrite64 / write /
 * fsync / ftruncate / rename / unlink, for every N the uninterrupted run reaches. After
 * each kill the output path must hold nothing or a complete campaign file (its /trials,
 * every /timeseries dataset and h5dump read), and `--resume` must finish it with a /trials
 * table byte-equal to the uninterrupted run's, the same time series, and no journal or
 * temporary file left. A second pass kills the *resume* of a half-done run at a sample of
 * its writes (every fourth of each kind and the last), then resumes again. The sanitizer
 * build samples the first pass too (every sixth), to stay near a minute. Needs strace (scripts/deps.sh); skipped (77) without it. */
#include "strace_util.h"

#include "dr_test.h"

static char dir[256], cfg[512], log_path[512], ref[512], out[512], journal[600], tmp[600];

static const char *cfg_text =
    "sim.after_contact: 0.1\n"
    "release.height: 1.0\n"
    "campaign:\n"
    "  trials: 3\n"
    "  seed: 5\n"
    "  store_timeseries: 2\n"
    "  flush_every: 1\n"
    "dispersions:\n"
    "  release.roll: uniform(-10, 10)\n";

static const char *const calls[] = {"pwrite64", "write", "fsync", "ftruncate", "rename", "unlink"};
#define NCALLS 6

#define TRACED "pwrite64,write,fsync,ftruncate,rename,unlink"

/* the sanitizer build runs ~3x slower: every kill point there would take minutes, so it
 * samples (every STRIDE-th call of each kind, and the last); the normal build takes all */
#if defined(__SANITIZE_ADDRESS__)
#define STRIDE 6
#else
#define STRIDE 1
#endif
#define NEXT(nth, count, stride) ((nth) + (stride) > (count) && (nth) < (count) ? (count) : (nth) + (stride))

/* the campaign (or its --resume) under strace, SIGKILL at the nth call (call NULL: trace only) */
static int run_traced(const char *trace_out, const char *call, int when, int resume) {
  const char *args[] = {"campaign", "-c", cfg, "-o", out, "--threads", "1", "--quiet", "--checkpoint", "0",
                        resume ? "--resume" : NULL, NULL};
  return su_run(log_path, trace_out, call ? call : TRACED, call, "KILL", when, args);
}

static void count_calls(const char *trace, int counts[NCALLS]) {
  for (int k = 0; k < NCALLS; k++) counts[k] = su_count(trace, calls[k]);
}

static void clean(void) {
  remove(out);
  remove(journal);
  remove(tmp);
}

/* the output path holds nothing or a file every reader opens */
static int output_ok(const char *where) {
  if (!cu_exists(out)) return 1;
  char err[1024];
  dr_schema *s = malloc(sizeof *s);
  void *rows = NULL;
  size_t n = 0;
  int ok = s && dr_h5_read_trials(out, s, &rows, &n, err, sizeof err) == 0;
  if (!ok) fprintf(stderr, "  %s: %s\n", where, err);
  free(rows);
  free(s);
  int *idx = NULL, nts = 0;
  if (ok && dr_h5_list_timeseries(out, &idx, &nts, err, sizeof err) != 0) ok = 0;
  for (int k = 0; ok && k < nts; k++) {
    dr_h5_timeseries ts;
    if (dr_h5_read_timeseries(out, idx[k], &ts, err, sizeof err) != 0) ok = 0;
    dr_h5_timeseries_free(&ts);
  }
  free(idx);
  /* h5dump once per distinct file content (most kill points leave the same bytes) */
  static unsigned long long seen[64];
  static int nseen = 0;
  unsigned long long h = 1469598103934665603ull;
  FILE *f = fopen(out, "rb");
  for (int ch; f && (ch = getc(f)) != EOF;) h = (h ^ (unsigned)ch) * 1099511628211ull;
  if (f) fclose(f);
  int known = 0;
  for (int i = 0; i < nseen && !known; i++) known = seen[i] == h;
  char cmd[1200];
  snprintf(cmd, sizeof cmd, "h5dump %s > /dev/null 2>&1", out);
  if (ok && !known && nseen < 64) seen[nseen++] = h;
  if (ok && !known && system(cmd) != 0) {
    fprintf(stderr, "  %s: h5dump cannot read %s\n", where, out);
    ok = 0;
  }
  return ok;
}

/* same /trials, same /timeseries indices and samples, nothing left beside */
static int finished_ok(const char *where) {
  int ok = cu_same_trials(out, ref) && !cu_exists(journal) && !cu_exists(tmp);
  char err[1024];
  int *a = NULL, *b = NULL, na = 0, nb = 0;
  ok = ok && dr_h5_list_timeseries(out, &a, &na, err, sizeof err) == 0 &&
       dr_h5_list_timeseries(ref, &b, &nb, err, sizeof err) == 0 && na == nb && na == 2;
  for (int k = 0; ok && k < na; k++) {
    dr_h5_timeseries x, y;
    ok = a[k] == b[k] && dr_h5_read_timeseries(out, a[k], &x, err, sizeof err) == 0 &&
         dr_h5_read_timeseries(ref, b[k], &y, err, sizeof err) == 0 && x.nsamples == y.nsamples &&
         x.nchan == y.nchan && !memcmp(x.data, y.data, (size_t)x.nsamples * x.nchan * sizeof(double));
    dr_h5_timeseries_free(&x);
    dr_h5_timeseries_free(&y);
  }
  free(a);
  free(b);
  if (!ok) fprintf(stderr, "  %s: the resumed file differs from the uninterrupted run (or leftovers)\n", where);
  return ok;
}

static int resume(void) {
  return cu_run(log_path, "campaign", "-c", cfg, "-o", out, "--resume", "--threads", "1", "--quiet", NULL);
}

static void test_kill_every_write(void) {
  char trace[600];
  cu_path(trace, sizeof trace, dir, "trace.txt");
  clean();
  ENSURE(run_traced(trace, NULL, 0, 0) == 0);
  int counts[NCALLS], total = 0, points = 0, bad = 0;
  count_calls(trace, counts);
  for (int k = 0; k < NCALLS; k++) {
    fprintf(stderr, "  %s: %d calls\n", calls[k], counts[k]);
    total += counts[k];
  }
  ENSURE(counts[0] > 10 && counts[2] > 4 && counts[4] >= 1); /* the run does write */
  for (int k = 0; k < NCALLS; k++)
    for (int nth = 1; nth <= counts[k]; nth = NEXT(nth, counts[k], STRIDE)) {
      char where[64];
      snprintf(where, sizeof where, "kill at %s #%d", calls[k], nth);
      clean();
      int st = run_traced(NULL, calls[k], nth, 0);
      int ok = st == 128 + SIGKILL;
      if (!ok) fprintf(stderr, "  %s: exit status %d, expected %d\n", where, st, 128 + SIGKILL);
      ok = ok && output_ok(where);
      int rr = resume();
      if (rr != 0) fprintf(stderr, "  %s: resume exit %d\n", where, rr);
      ok = ok && rr == 0 && finished_ok(where);
      points++;
      bad += !ok;
    }
  fprintf(stderr, "  %d kill points of the run's %d writes%s, %d bad\n", points, total,
          STRIDE > 1 ? " (sanitizer build: sampled)" : "", bad);
  ENSURE((STRIDE > 1 || points == total) && points > 10 && bad == 0);
}

/* a run killed half way, then its resume killed at each of the resume's writes */
static void test_kill_resume(void) {
  char trace[600];
  cu_path(trace, sizeof trace, dir, "trace_resume.txt");
  /* half way: killed at the 7th fsync (folder, reset, magic, META, then rows) */
  clean();
  ENSURE(run_traced(NULL, "fsync", 7, 0) == 128 + SIGKILL);
  char half[600], hjournal[1400];
  cu_path(half, sizeof half, dir, "half.journal");
  snprintf(hjournal, sizeof hjournal, "cp %s %s", journal, half);
  ENSURE(system(hjournal) == 0);
  ENSURE(run_traced(trace, NULL, 0, 1) == 0);
  ENSURE(cu_same_trials(out, ref));
  int counts[NCALLS], points = 0, bad = 0, total = 0;
  count_calls(trace, counts);
  /* sampled to stay well under a minute: every 3rd write of each kind, and its last */
  for (int k = 0; k < NCALLS; k++)
    for (int nth = 1; nth <= counts[k]; nth = NEXT(nth, counts[k], 4 * STRIDE)) {
      char where[64];
      snprintf(where, sizeof where, "resume killed at %s #%d", calls[k], nth);
      clean();
      snprintf(hjournal, sizeof hjournal, "cp %s %s", half, journal);
      int ok = system(hjournal) == 0;
      ok = ok && run_traced(NULL, calls[k], nth, 1) == 128 + SIGKILL && output_ok(where);
      ok = ok && resume() == 0 && finished_ok(where);
      points++;
      bad += !ok;
    }
  for (int k = 0; k < NCALLS; k++) total += counts[k];
  fprintf(stderr, "  %d kill points of the resume's %d writes, %d bad\n", points, total, bad);
  ENSURE(points > 5 && bad == 0);
}

int main(void) {
  if (!su_find()) {
    fprintf(stderr, "strace not installed (scripts/deps.sh installs it): skipped\n");
    return 77;
  }
  cu_setup(dir, sizeof dir, "killpoints", cfg, "kill.yaml", log_path, "droprig.log", ref, "reference.h5",
           out, "out.h5", NULL);
  snprintf(journal, sizeof journal, "%s.journal", out);
  snprintf(tmp, sizeof tmp, "%s.tmp", out);
  cu_write_text(cfg, cfg_text);
  double t0 = cu_now();
  int rc = cu_run(log_path, "campaign", "-c", cfg, "-o", ref, "--threads", "1", "--quiet", NULL);
  ENSURE(rc == 0);
  if (rc == 0) {
    RUN_TEST(test_kill_every_write);
    RUN_TEST(test_kill_resume);
  }
  fprintf(stderr, "kill-point tests took %.1f s\n", cu_now() - t0);
  return cu_teardown(dir, TEST_SUMMARY());
}
