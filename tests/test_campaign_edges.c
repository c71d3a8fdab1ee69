/* test_campaign_edges.c: the edges of issue 32 that the hostile corpus (tests/hostile) does
 * not cover: `-o ""` refused up front by campaign, --dry-run, sweep, export, report and merge;
 * a FIFO never replaced, even with --force; store_timeseries indices past the campaign
 * refused; stale temporaries of a dead process (X.h5.tmp.PID, DIR.tmp-PID) removed by the
 * next merge, sweep or report while a live process's stay; the sweep lock (a second sweep of
 * the same output, --force included, refused while the first runs and finishes untouched);
 * a sweep on a full disk (file-size limit; a full tmpfs where one can be mounted) exits 1,
 * never 139, and a point file that cannot be written exits 1, not 2; the sweep's output
 * marked complete and made durable like a campaign's (fsync of the file, rename, fsync of
 * its folder: strace); a dry run's peak memory flat in its trial count. Each of these failed on
 * main before the fix. */
#define _DEFAULT_SOURCE /* wait4, mount */
#include "strace_util.h"

#include <errno.h>
#include <fcntl.h>
#include <sys/mount.h>
#include <sys/time.h>

#include "dr_test.h"

static char dir[256], cfg[CU_PATH], study[CU_PATH], log_path[CU_PATH], good[CU_PATH];

static const char *cfg_text =
    "sim.after_contact: 0.1\n"
    "release.height: 1.0\n"
    "campaign:\n"
    "  trials: 4\n"
    "  seed: 2\n"
    "  paired: true\n"
    "  device_mode: roll_pitch\n"
    "dispersions:\n"
    "  release.roll: uniform(-10, 10)\n";

static void write_study(int trials) {
  char text[2048];
  snprintf(text, sizeof text,
           "sim.after_contact: 0.1\nrelease.height: 1.0\n"
           "campaign:\n  trials: %d\n  seed: 5\n  paired: true\n  flush_every: 2\n"
           "dispersions:\n  release.roll: plusminus(2, 3)\n"
           "design:\n  battery.mass: [0.2, 0.25, 0.3]\n",
           trials);
  cu_write_text(study, text);
}

/* the names in dir, sorted and joined by spaces (to see that nothing was written) */
static void listing(const char *d, char *buf, size_t n) {
  char cmd[600];
  snprintf(cmd, sizeof cmd, "ls -A '%s' | sort | tr '\\n' ' '", d);
  FILE *p = popen(cmd, "r");
  size_t got = p ? fread(buf, 1, n - 1, p) : 0;
  buf[got] = '\0';
  if (p) pclose(p);
}

/* sets path's modification time an hour back (a temporary nothing has written for long) */
static void age(const char *path) {
  struct timespec ts[2] = {{time(NULL) - 3600, 0}, {time(NULL) - 3600, 0}};
  utimensat(AT_FDCWD, path, ts, 0);
}

/* the pid of a process that has exited (a child reaped at once) */
static long dead_pid(void) {
  pid_t pid = fork();
  if (pid == 0) _exit(0);
  cu_wait(pid);
  return (long)pid;
}

static void test_empty_output_refused(void) {
  char sub[CU_PATH], before[2048], after[2048], cwd[1024];
  cu_path(sub, sizeof sub, dir, "empty");
  mkdir(sub, 0755);
  if (!getcwd(cwd, sizeof cwd) || chdir(sub) != 0) {
    ENSURE(0);
    return;
  }
  listing(".", before, sizeof before);
  char c[CU_PATH + 8], g[CU_PATH + 8], s[CU_PATH + 8], lg[CU_PATH + 8];
  snprintf(c, sizeof c, "../%s", strrchr(cfg, '/') + 1);
  snprintf(g, sizeof g, "../%s", strrchr(good, '/') + 1);
  snprintf(s, sizeof s, "../%s", strrchr(study, '/') + 1);
  snprintf(lg, sizeof lg, "../%s", strrchr(log_path, '/') + 1);
  const char *cases[][8] = {
      {"campaign", "-c", c, "-o", "", "--quiet", NULL},
      {"campaign", "-c", c, "--dry-run", "-o", "", NULL},
      {"sweep", "-c", s, "-o", "", "--quiet", NULL},
      {"export", g, "-o", "", NULL},
      {"report", g, "-o", "", "--no-render", NULL},
      {"merge", g, "-o", "", NULL},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    int rc = cu_wait(cu_spawnv(lg, cases[k]));
    char *t = cu_read_text(lg);
    int named = strstr(t, "output path is empty") != NULL;
    if (rc != 2 || !named) fprintf(stderr, "  %s -o '': exit %d: %s", cases[k][0], rc, t);
    free(t);
    ENSURE(rc == 2 && named);
  }
  listing(".", after, sizeof after);
  ENSURE(!strcmp(before, after)); /* no .journal, .tmp, .tmp-PID */
  if (chdir(cwd) != 0) ENSURE(0);
}

static void test_fifo_never_replaced(void) {
  char fifo[CU_PATH];
  cu_path(fifo, sizeof fifo, dir, "fifo.h5");
  ENSURE(mkfifo(fifo, 0644) == 0);
  const char *cases[][9] = {
      {"campaign", "-c", cfg, "-o", fifo, "--force", "--quiet", NULL},
      {"campaign", "-c", cfg, "-o", fifo, "--dry-run", "--force", NULL},
      {"sweep", "-c", study, "-o", fifo, "--force", "--quiet", NULL},
      {"export", good, "-o", fifo, "--force", NULL},
      {"merge", good, "-o", fifo, "--force", NULL},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    int rc = cu_wait(cu_spawnv(log_path, cases[k]));
    struct stat st;
    int still = stat(fifo, &st) == 0 && S_ISFIFO(st.st_mode);
    if (rc != 2 || !still) fprintf(stderr, "  %s -o FIFO --force: exit %d, %s\n", cases[k][0], rc, still ? "kept" : "replaced");
    ENSURE(rc == 2 && still && cu_log_has(log_path, "is a FIFO"));
    if (!still) {
      unlink(fifo);
      mkfifo(fifo, 0644);
    }
  }
  unlink(fifo);
}

static void test_store_timeseries_range(void) {
  char c2[CU_PATH], out[CU_PATH];
  cu_path(c2, sizeof c2, dir, "ts.yaml");
  cu_path(out, sizeof out, dir, "ts.h5");
  cu_write_text(c2, "sim.after_contact: 0.1\nrelease.height: 1.0\ncampaign:\n  trials: 4\n  seed: 2\n"
                   "  store_timeseries: [1, 99999999]\ndispersions:\n  release.roll: uniform(-10, 10)\n");
  ENSURE(cu_run(log_path, "campaign", "-c", c2, "-o", out, "--quiet", NULL) == 2);
  ENSURE(cu_log_has(log_path, "campaign.store_timeseries") && cu_log_has(log_path, "99999999") &&
         cu_log_has(log_path, "ts.yaml"));
  ENSURE(!cu_exists(out));
  ENSURE(cu_run(log_path, "config", "-c", c2, NULL) == 2);
}

static void test_stale_temporaries(void) {
  char all[CU_PATH], stale[CU_PATH + 32], live[CU_PATH + 32], rep[CU_PATH], rstale[CU_PATH + 32], f[CU_PATH + 64];
  long dead = dead_pid(), dead2 = dead_pid();
  char fresh[CU_PATH + 32];
  cu_path(all, sizeof all, dir, "all.h5");
  snprintf(stale, sizeof stale, "%s.tmp.%ld", all, dead);
  snprintf(live, sizeof live, "%s.tmp.%ld", all, (long)getpid()); /* this test is alive */
  snprintf(fresh, sizeof fresh, "%s.tmp.%ld", all, dead2); /* dead, but written a moment ago */
  cu_write_text(stale, "half a merge\n");
  cu_write_text(live, "a running merge's\n");
  cu_write_text(fresh, "another host's merge, perhaps\n");
  age(stale);
  age(live);
  ENSURE(cu_run(log_path, "merge", good, "-o", all, NULL) == 0);
  ENSURE(!cu_exists(stale) && cu_exists(live) && cu_exists(fresh) && cu_exists(all));
  unlink(live);
  unlink(fresh);
  /* a killed report's DIR.tmp-PID (a folder of figures) */
  cu_path(rep, sizeof rep, dir, "rep");
  snprintf(rstale, sizeof rstale, "%s.tmp-%ld", rep, dead);
  mkdir(rstale, 0755);
  snprintf(f, sizeof f, "%s/report.md", rstale);
  cu_write_text(f, "half a report\n");
  age(f);
  age(rstale);
  ENSURE(cu_run(log_path, "report", good, "-o", rep, "--no-render", "--format", "md", "-q", NULL) == 0);
  ENSURE(!cu_exists(rstale));
  /* a killed sweep's combined file */
  char sw[CU_PATH], sstale[CU_PATH + 32];
  cu_path(sw, sizeof sw, dir, "stale_sw.h5");
  snprintf(sstale, sizeof sstale, "%s.tmp.%ld", sw, dead);
  cu_write_text(sstale, "half a sweep\n");
  age(sstale);
  write_study(2);
  ENSURE(cu_run(log_path, "sweep", "-c", study, "-o", sw, "--quiet", NULL) == 0);
  ENSURE(!cu_exists(sstale) && cu_exists(sw));
  /* the sweep's file is finished like a campaign's: complete = 1 */
  double complete = 0;
  char err[512];
  ENSURE(dr_h5_read_attr_f64(sw, "/", "complete", &complete, err, sizeof err) == 0 && complete == 1);
}

static void test_sweep_lock(void) {
  char out[CU_PATH], lock[CU_PATH + 8], parts[CU_PATH + 8], log2[CU_PATH];
  cu_path(out, sizeof out, dir, "locked.h5");
  cu_path(log2, sizeof log2, dir, "first.log");
  snprintf(lock, sizeof lock, "%s.lock", out);
  snprintf(parts, sizeof parts, "%s.parts", out);
  write_study(120);
  const char *args[] = {"sweep", "-c", study, "-o", out, "--quiet", "--threads", "1", NULL};
  pid_t pid = cu_spawnv(log2, args);
  double t0 = cu_now();
  while (!cu_exists(parts) && cu_now() - t0 < 30) {
    struct timespec ts = {0, 2000000};
    nanosleep(&ts, NULL);
  }
  int st, running = waitpid(pid, &st, WNOHANG) == 0; /* when the second one starts */
  int second = cu_run(log_path, "sweep", "-c", study, "-o", out, "--force", "--quiet", NULL);
  fprintf(stderr, "  second sweep: exit %d (the first %s when it started)\n", second,
          running ? "running" : "already finished: nothing to test");
  if (running) {
    ENSURE(second == 2 && cu_log_has(log_path, "is locked") && cu_log_has(log_path, "sweep"));
    ENSURE(cu_exists(parts)); /* the first one's point files untouched */
    ENSURE(cu_wait(pid) == 0);
    ENSURE(cu_exists(out) && !cu_exists(parts) && !cu_exists(lock));
  }
}

static void test_sweep_full_disk(void) {
  char out[CU_PATH], parts[CU_PATH + 8];
  cu_path(out, sizeof out, dir, "full.h5");
  snprintf(parts, sizeof parts, "%s.parts", out);
  write_study(4);
  /* 300 kB per file: a point's campaign file cannot be closed */
  const char *args[] = {"sweep", "-c", study, "-o", out, "--quiet", "--threads", "2", NULL};
  int rc = cu_run_limited(log_path, 300000, args);
  fprintf(stderr, "  sweep with 300 kB per file: exit %d\n", rc);
  ENSURE(rc == 1 && cu_log_has(log_path, "journal") && !cu_exists(out));
  ENSURE(cu_run(log_path, "sweep", "-c", study, "-o", out, "--quiet", "--resume", NULL) == 0);
  ENSURE(cu_exists(out) && !cu_exists(parts));
  /* a full file system for the point files only: the first point file cannot be written */
  char mnt[CU_PATH], fill[CU_PATH + 16], out2[CU_PATH + 16];
  cu_path(mnt, sizeof mnt, dir, "tmpfs");
  mkdir(mnt, 0755);
  if (mount("tmpfs", mnt, "tmpfs", 0, "size=64k") != 0) {
    fprintf(stderr, "  no tmpfs mount here (%s): the point-file case skipped\n", strerror(errno));
    rmdir(mnt);
    return;
  }
  snprintf(fill, sizeof fill, "%s/fill", mnt);
  FILE *f = fopen(fill, "wb");
  char block[4096] = {0};
  while (f && fwrite(block, 1, sizeof block, f) == sizeof block && fflush(f) == 0) {
  }
  if (f) fclose(f);
  snprintf(out2, sizeof out2, "%s/sw.h5", mnt);
  rc = cu_run(log_path, "sweep", "-c", study, "-o", out2, "--quiet", NULL);
  fprintf(stderr, "  sweep into a full tmpfs: exit %d\n", rc);
  ENSURE(rc == 1 && cu_log_has(log_path, "point_0.yaml") && cu_log_has(log_path, "No space left"));
  umount2(mnt, MNT_DETACH);
  rmdir(mnt);
}

/* the combined sweep file: fsync'ed under its temporary name, renamed, then its folder fsync'ed */
static void test_sweep_durable(void) {
  if (!su_find()) {
    fprintf(stderr, "  strace not installed: skipped\n");
    return;
  }
  char out[CU_PATH], trace[CU_PATH], cwd[1024], abs_out[2048];
  cu_path(out, sizeof out, dir, "durable.h5");
  cu_path(trace, sizeof trace, dir, "durable.trace");
  if (!getcwd(cwd, sizeof cwd)) cwd[0] = '\0';
  snprintf(abs_out, sizeof abs_out, "%s/%s", cwd, out);
  write_study(2);
  const char *argv[] = {su_strace, "-f", "-qq", "-y", "-o", trace, "-e", "trace=fsync,rename,renameat,renameat2",
                        cu_bin(), "sweep", "-c", study, "-o", abs_out, "--quiet", NULL};
  ENSURE(cu_wait(cu_spawn_argv(log_path, argv, &su_child)) == 0);
  char *t = cu_read_text(trace), pat[2200];
  snprintf(pat, sizeof pat, "rename(\"%s.tmp.", abs_out);
  const char *ren = strstr(t, pat);
  snprintf(pat, sizeof pat, "<%s.tmp.", abs_out);
  const char *fs = strstr(t, pat);
  char dirpat[2100]; /* a folder fsync after the rename: fsync(N</dir>) */
  snprintf(dirpat, sizeof dirpat, "<%s/%s>)", cwd, dir);
  const char *dfs = ren ? strstr(ren, dirpat) : NULL;
  fprintf(stderr, "  fsync of the file %s, rename %s, fsync of the folder %s\n", fs ? "seen" : "missing",
          ren ? "seen" : "missing", dfs ? "seen" : "missing");
  ENSURE(ren && fs && fs < ren && dfs);
  free(t);
}

/* peak RSS in kB of a dry run of n draws */
static long dry_peak_kb(int n) {
  char out[CU_PATH + 32], ns[32];
  snprintf(out, sizeof out, "%s/dry%d.csv", dir, n);
  snprintf(ns, sizeof ns, "%d", n);
  const char *args[] = {"campaign", "-c", cfg, "-o", out, "--dry-run", "--trials", ns, "--quiet", NULL};
  pid_t pid = cu_spawnv(log_path, args);
  int st;
  struct rusage ru;
  if (wait4(pid, &st, 0, &ru) != pid || !WIFEXITED(st) || WEXITSTATUS(st) != 0) return -1;
  unlink(out);
  return ru.ru_maxrss;
}

static void test_dry_run_memory(void) {
  if (CU_SANITIZED) {
    fprintf(stderr, "  sanitizer build: RSS meaningless, skipped\n");
    return;
  }
  long a = dry_peak_kb(20000), b = dry_peak_kb(200000); /* 40,000 and 400,000 trials (paired) */
  fprintf(stderr, "  dry run peak RSS: %ld kB for 40,000 trials, %ld kB for 400,000\n", a, b);
  /* held in memory the table took ~37 bytes a trial (+13 MB here); streamed it takes none */
  ENSURE(a > 0 && b > 0 && b - a < 2048);
}

int main(void) {
  cu_setup(dir, sizeof dir, "edges", cfg, "c.yaml", study, "study.yaml", log_path, "droprig.log", good, "good.h5",
           NULL);
  cu_write_text(cfg, cfg_text);
  write_study(2);
  int rc = cu_run(log_path, "campaign", "-c", cfg, "-o", good, "--quiet", NULL);
  ENSURE(rc == 0);
  if (rc == 0) {
    RUN_TEST(test_empty_output_refused);
    RUN_TEST(test_fifo_never_replaced);
    RUN_TEST(test_store_timeseries_range);
    RUN_TEST(test_stale_temporaries);
    RUN_TEST(test_sweep_lock);
    RUN_TEST(test_sweep_full_disk);
    RUN_TEST(test_sweep_durable);
    RUN_TEST(test_dry_run_memory);
  }
  return cu_teardown(dir, TEST_SUMMARY());
}
