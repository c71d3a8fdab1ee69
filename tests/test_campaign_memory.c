/* test_campaign_memory: a campaign's peak resident memory does not grow with its size
 * beyond a small per-trial index. The droprig binary runs N and 4N short trials (1 thread)
 * as child processes; the peak RSS of each (wait4's ru_maxrss) may grow by at most
 * DR_MEM_PER_TRIAL bytes per extra trial. Keeping every ~1 kB /trials row in memory, and
 * copying and sorting them for the file, costs ~3-5 kB per trial; the journal-backed
 * campaign keeps a row offset and the /summary columns, a few hundred bytes. */
#define _DEFAULT_SOURCE /* wait4 */
#include "campaign_util.h"

#include <sys/resource.h>
#include <sys/time.h>

#include "dr_test.h"

#define DR_MEM_N 800            /* trials of the small run; the large one runs 4 times as many */
#define DR_MEM_PER_TRIAL 1024.0 /* bytes of peak RSS per extra trial allowed */

static const char *cfg_text =
    "release.height: 0.1\n"
    "sim.after_contact: 0.02\n"
    "aero.enabled: false\n"
    "campaign:\n"
    "  trials: 10\n"
    "  seed: 11\n"
    "  sampling: random\n"
    "  store_timeseries: 4\n"
    "  flush_every: 64\n"
    "dispersions:\n"
    "  release.roll: uniform(-3, 3)\n"
    "  release.pitch: uniform(-3, 3)\n";

/* peak RSS in kB of `droprig campaign` with n trials into dir/out.h5, -1 on failure */
static long peak_kb(const char *dir, const char *cfg, int n, size_t *rows) {
  char out[1024], log[1024], ns[32];
  snprintf(out, sizeof out, "%s/out%d.h5", dir, n);
  snprintf(log, sizeof log, "%s/log%d.txt", dir, n);
  snprintf(ns, sizeof ns, "%d", n);
  const char *args[] = {"campaign", "-c", cfg, "-o", out, "--trials", ns, "--threads", "1", "--quiet", NULL};
  pid_t pid = cu_spawnv(log, args);
  int st;
  struct rusage ru;
  if (pid < 0 || wait4(pid, &st, 0, &ru) != pid || !WIFEXITED(st) || WEXITSTATUS(st) != 0) {
    char *t = cu_read_text(log);
    fprintf(stderr, "campaign of %d trials failed:\n%s\n", n, t);
    free(t);
    return -1;
  }
  dr_schema s;
  void *r = NULL;
  char err[1024];
  *rows = 0;
  if (dr_h5_read_trials(out, &s, &r, rows, err, sizeof err) != 0) fprintf(stderr, "%s\n", err);
  free(r);
  unlink(out);
  unlink(log);
  return ru.ru_maxrss; /* kB on Linux */
}

static void test_peak_rss_per_trial(void) {
  char dir[] = "/tmp/dr_memXXXXXX";
  ENSURE(mkdtemp(dir) != NULL);
  char cfg[1024];
  snprintf(cfg, sizeof cfg, "%s/short.yaml", dir);
  FILE *f = fopen(cfg, "w");
  ENSURE(f && fputs(cfg_text, f) >= 0 && fclose(f) == 0);
  size_t r1 = 0, r4 = 0;
  long k1 = peak_kb(dir, cfg, DR_MEM_N, &r1);
  long k4 = peak_kb(dir, cfg, 4 * DR_MEM_N, &r4);
  ENSURE(k1 > 0 && k4 > 0);
  ENSURE(r1 == DR_MEM_N && r4 == 4 * DR_MEM_N); /* the runs did their trials */
  double per = 1024.0 * (double)(k4 - k1) / (3.0 * DR_MEM_N);
  printf("peak RSS: %d trials %ld kB, %d trials %ld kB: %.0f bytes per extra trial (limit %.0f)\n", DR_MEM_N, k1,
         4 * DR_MEM_N, k4, per, DR_MEM_PER_TRIAL);
  ENSURE(per < DR_MEM_PER_TRIAL);
  unlink(cfg);
  rmdir(dir);
}

int main(void) {
  /* a test of the build, not #if: the skipped test still compiles (-DDROPRIG_WERROR=ON) */
  if (CU_SANITIZED) {
    printf("skipped: the sanitizer's shadow memory and quarantine make RSS meaningless\n");
    return 77;
  }
  RUN_TEST(test_peak_rss_per_trial);
  return TEST_SUMMARY();
}
