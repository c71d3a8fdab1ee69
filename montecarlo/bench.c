/* bench.c: `droprig bench`: a freefall-15m trial against a bare fixed-step Bullet trial of
 * the same bodies, stepping overhead over Bullet inside the trial, cost per trial against
 * release height and after-contact time, a calibration of free cores, thread scaling of a
 * campaign and the HDF5 logging share, and the campaign targets (paper-table3, 2000
 * trials; 20,000 trials) with trials/s and memory against trial count (see campaign.h), and the
 * per-trial cost of short trials against campaign size, 10 to 100,000. */
#define _POSIX_C_SOURCE 200809L
#include <omp.h>
#include <stdio.h>
#ifdef __GLIBC__
#include <malloc.h> /* malloc_trim */
#endif
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "campaign.h"
#include "config.h"
#include "fit.h"
#include "sim.h"
#include "trial.h"

#define DR_BENCH_REPEATS 5
/* a steady machine: the free-core check at most this (the idle machine reads 1.00-1.03), and the
   gauge trial's readings in one bench within this factor of each other */
#define DR_BENCH_STEADY_CHECK 1.05
#define DR_BENCH_STEADY_GAUGE 1.10

typedef struct hrec {
  int n, cap;
  double *h;
} hrec;

/* records the physics step lengths of a trial, to replay them on bare Bullet */
static void rec_substep(void *user, const dr_model *m, const dr_state *s, double h) {
  (void)m;
  (void)s;
  hrec *r = user;
  if (r->n == r->cap) {
    int cap = r->cap ? 2 * r->cap : 4096;
    double *d = realloc(r->h, (size_t)cap * sizeof *d);
    if (!d) return;
    r->h = d;
    r->cap = cap;
  }
  r->h[r->n++] = h;
}

static int write_text(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  if (!f) return -1;
  int ok = fputs(text, f) >= 0;
  return (fclose(f) == 0 && ok) ? 0 : -1;
}

static double cpu_seconds(void) {
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

/* runs the campaign; *cpus = CPU time / wall time, which shows when other processes held
 * the cores (then the speedup says little) */
static int campaign_rate(const char *cfg, const char *out, int threads, dr_campaign_stats *st, double *cpus,
                         char *err, size_t errlen) {
  dr_campaign *c;
  if (dr_campaign_load(cfg, NULL, &c, err, errlen) != 0) return -1;
  dr_campaign_run_opts o = {out, threads, 0, 1, 1, 0, 1, 0, 0, 0, 0};
  double c0 = cpu_seconds();
  int rc = dr_campaign_execute(c, &o, st, err, errlen);
  *cpus = st->wall_s > 0 ? (cpu_seconds() - c0) / st->wall_s : 0;
  dr_campaign_free(c);
  return rc == DR_CAMPAIGN_OK ? 0 : -1;
}

/* kB, peak resident set (VmHWM) of this process, 0 when unknown */
static long peak_rss_kb(void) {
  FILE *f = fopen("/proc/self/status", "r");
  char line[256];
  long kb = 0;
  while (f && fgets(line, sizeof line, f))
    if (!strncmp(line, "VmHWM:", 6)) kb = atol(line + 6);
  if (f) fclose(f);
  return kb;
}

/* resets the peak resident set to the current one (Linux clear_refs 5), so that the next
 * peak_rss_kb is the peak of what runs in between; 0 ok, -1 when the kernel refuses (the
 * peak is then the process's since it started) */
static int peak_rss_reset(void) {
#ifdef __GLIBC__
  malloc_trim(0); /* the heap a previous campaign freed does not count against the next */
#endif
  FILE *f = fopen("/proc/self/clear_refs", "w");
  if (!f) return -1;
  int ok = fputs("5", f) >= 0;
  return fclose(f) == 0 && ok ? 0 : -1;
}

static dr_model *bench_model(const char *const *sets, int n, char *err, size_t errlen) {
  dr_spec sp;
  if (dr_config_load_spec(NULL, sets, n, &sp, err, errlen) != 0) return NULL;
  dr_model *m = malloc(sizeof *m);
  if (m && dr_model_build(&sp, m, err, errlen) != 0) {
    free(m);
    return NULL;
  }
  return m;
}

/* s, CPU time of this thread (single trials: robust against other load on a shared machine) */
static double thread_cpu(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

/* best of DR_BENCH_REPEATS: thread CPU seconds of one trial, and its simulated time and steps */
static double trial_seconds(const dr_model *m, double *sim_t, int *steps, int *fine, char *err, size_t errlen) {
  double best = 1e30;
  for (int k = 0; k < DR_BENCH_REPEATS; k++) {
    dr_result r;
    double t0 = thread_cpu();
    if (dr_trial_run(m, 1, 0, &r, NULL, err, errlen) != 0) return -1;
    double t = thread_cpu() - t0;
    if (t < best) best = t;
    *sim_t = r.sim_time;
    *steps = r.steps;
    *fine = r.fine_steps;
  }
  return best;
}

/* the freefall-15m scenario (config/freefall-15m.yaml) with the given extra keys */
#define FF15 "release.height=15", "release.roll=2.5", "release.pitch=-2.5", "aero.enabled=true", "controller.mode=off"

/* units of a fixed integer loop per second on one thread, and per thread with `threads`
 * threads at once: equal when the cores are free */
static double calib_rate(int threads) {
  double rate = 0;
#pragma omp parallel num_threads(threads) reduction(+ : rate)
  {
    volatile double x = 1.0;
    double t0 = omp_get_wtime();
    for (long i = 0; i < 60000000L; i++) x = x * 1.0000001 + 1e-9;
    rate += 1.0 / (omp_get_wtime() - t0);
  }
  return rate / threads;
}

/* "peak RSS 31.2 MB" for a run_yaml peak */
static const char *peak_text(long kb, char *buf, size_t len) {
  snprintf(buf, len, "peak RSS %.1f MB%s", (kb < 0 ? -kb : kb) / 1024.0,
           kb < 0 ? " (of the process: /proc/self/clear_refs refused)" : "");
  return buf;
}

/* runs the campaign text; *peak_kb: the peak resident set during the run (kB), negative
 * when it could not be reset first (then the process's peak since it started) */
static int run_yaml(const char *dir, const char *name, const char *text, int threads, dr_campaign_stats *st,
                    double *cpus, long *peak_kb, char *err, size_t errlen) {
  char cfg[1200], h5[1200];
  snprintf(cfg, sizeof cfg, "%s/%s.yaml", dir, name);
  snprintf(h5, sizeof h5, "%s/%s.h5", dir, name);
  if (write_text(cfg, text) != 0) {
    snprintf(err, errlen, "%s: cannot write", cfg);
    return -1;
  }
  int reset = peak_rss_reset();
  int rc = campaign_rate(cfg, h5, threads, st, cpus, err, errlen);
  if (peak_kb) *peak_kb = reset == 0 ? peak_rss_kb() : -peak_rss_kb();
  unlink(h5);
  unlink(cfg);
  return rc;
}

/* the comparison trial, also the machine's speed gauge: freefall-15m, 1 s after contact */
static dr_model *gauge_model(char *err, size_t errlen) {
  const char *sets[] = {FF15, "sim.after_contact=1.0"};
  return bench_model(sets, 6, err, errlen);
}

/* 1) the comparison: freefall-15m with 1 s after contact against bare Bullet, plus
 * cost against release height and after-contact time */
static int bench_scaling(FILE *out, double *gauge, dr_bench_data *d, char *err, size_t errlen) {
  dr_model *m = gauge_model(err, errlen);
  if (!m) return -1;
  double simt;
  int steps, fine;
  double tf = trial_seconds(m, &simt, &steps, &fine, err, errlen);
  double tb = 1e30;
  for (int k = 0; k < DR_BENCH_REPEATS && tf > 0; k++) {
    double t = dr_state_bench_bare(m, simt, err, errlen);
    if (t < 0) break;
    if (t < tb) tb = t;
  }
  double dt = m->dt;
  free(m);
  if (tf < 0 || tb >= 1e30) return -1;
  *gauge = tf;
  d->ratio = tf / tb;
  fprintf(out, "  freefall-15m, 1 s after contact: droprig %.2f ms/trial (%d steps, %d fine, %.3f s simulated)\n"
               "    bare Bullet, same bodies (frame compound + 2 carriages on sliders, plane), fixed %g s, same time:\n"
               "    %.2f ms; ratio %.3f (target <= 1.25)%s\n",
          1e3 * tf, steps, fine, simt, dt, 1e3 * tb, tf / tb,
          tf / tb <= 1.25 ? "" : "  ** above target **");
  fprintf(out, "  cost per trial against release height (freefall-15m, after_contact 3 s, ends at rest):\n");
  const double heights[DR_BENCH_NHEIGHT] = {2, 5, 10, 25, 50, 100};
  for (int i = 0; i < DR_BENCH_NHEIGHT; i++) {
    char hs[64];
    snprintf(hs, sizeof hs, "release.height=%g", heights[i]);
    const char *s2[] = {FF15, hs};
    dr_model *mh = bench_model(s2, 6, err, errlen);
    if (!mh) return -1;
    double t = trial_seconds(mh, &simt, &steps, &fine, err, errlen);
    free(mh);
    if (t < 0) return -1;
    fprintf(out, "    %5.0f m  %7.2f ms  %6d steps (%4d fine), %.2f s simulated\n", heights[i], 1e3 * t, steps, fine, simt);
    d->height[i] = heights[i];
    d->height_ms[i] = 1e3 * t;
    d->height_fine[i] = fine;
    d->height_steps[i] = steps;
  }
  fprintf(out, "  cost per trial against sim.after_contact (freefall-15m; a trial ends earlier at rest):\n");
  const double after[DR_BENCH_NAFTER] = {0.05, 0.1, 0.3, 1, 3};
  for (int i = 0; i < DR_BENCH_NAFTER; i++) {
    char as[64];
    snprintf(as, sizeof as, "sim.after_contact=%g", after[i]);
    const char *s2[] = {FF15, as};
    dr_model *ma = bench_model(s2, 6, err, errlen);
    if (!ma) return -1;
    double t = trial_seconds(ma, &simt, &steps, &fine, err, errlen);
    free(ma);
    if (t < 0) return -1;
    fprintf(out, "    %5.2f s  %7.2f ms  %6d steps (%4d fine), %.2f s simulated\n", after[i], 1e3 * t, steps, fine, simt);
    d->after[i] = after[i];
    d->after_ms[i] = 1e3 * t;
    d->after_fine[i] = fine;
  }
  fflush(out);
  return 0;
}

/* s: the machine's speed gauge, the freefall-15m trial with 1 s after contact (bench_scaling's
 * first line), thread CPU time, best of DR_BENCH_REPEATS; -1 on error */
static double gauge_seconds(char *err, size_t errlen) {
  dr_model *m = gauge_model(err, errlen);
  if (!m) return -1;
  double simt;
  int steps, fine;
  double t = trial_seconds(m, &simt, &steps, &fine, err, errlen);
  free(m);
  return t;
}

/* 3) the campaign targets on 2 threads: paper-table3 (1000 paired draws), then trials/s and
 * resident memory against trial count up to 20,000 (10,000 paired draws) */
static int bench_targets(const char *dir, FILE *out, double gauge0, dr_bench_data *d, char *err, size_t errlen) {
  const char *paper = "release.height: 15.0\nrelease.roll: 2.5\nrelease.pitch: -2.5\naero.enabled: true\n"
                      "controller.mode: off\nsim.after_contact: 3.0\n"
                      "campaign:\n  trials: %d\n  seed: 2024\n  sampling: random\n  paired: true\n"
                      "  device_mode: roll_pitch\n  store_timeseries: 8\n  flush_every: 16\n"
                      "dispersions:\n  release.height: choice([15, 25])\n  release.roll: plusminus(2, 3)\n"
                      "  release.pitch: plusminus(2, 3)\n";
  char text[2048];
  dr_campaign_stats st;
  double cpus;
  long rss;
  char pk[96];
  snprintf(text, sizeof text, paper, 1000);
  if (run_yaml(dir, "paper", text, 2, &st, &cpus, &rss, err, errlen) != 0) return -1;
  fprintf(out, "  paper-table3 (2000 trials), 2 threads: %.1f s, %.1f trials/s, CPUs used %.2f (target <= 15 s)%s\n"
               "    HDF5 logging share of this campaign: %.2f %% (target < 5 %%)\n",
          st.wall_s, st.n_run / st.wall_s, cpus, st.wall_s <= 15 ? "" : "  ** above target **", 100 * st.h5_s / st.wall_s);
  d->paper_table3_s = st.wall_s;
  fflush(out);
  fprintf(out, "  trials/s against trial count (paper-table3 draws, paired, 2 threads; peak resident memory of each run):\n");
  const int draws[DR_BENCH_NPAPER] = {5, 50, 500, 10000};
  for (int i = 0; i < DR_BENCH_NPAPER; i++) {
    snprintf(text, sizeof text, paper, draws[i]);
    int big = draws[i] == 10000;
    double g1 = big ? gauge_seconds(err, errlen) : 0;
    if (g1 < 0 || run_yaml(dir, "count", text, 2, &st, &cpus, &rss, err, errlen) != 0) return -1;
    double g2 = big ? gauge_seconds(err, errlen) : 0;
    if (g2 < 0) return -1;
    fprintf(out, "    %6d trials  %7.1f s  %7.1f trials/s  %.2f CPUs  %s%s\n", 2 * draws[i], st.wall_s,
            st.n_run / st.wall_s, cpus, peak_text(rss, pk, sizeof pk),
            big ? (st.wall_s < 120 ? "  (target < 120 s)" : "  ** above the 120 s target **") : "");
    d->paper_trials[i] = 2 * draws[i];
    d->paper_ms[i] = 1e3 * st.wall_s / st.n_run;
    d->paper_rss_mb[i] = labs(rss) / 1024.0;
    if (big) d->big_s = st.wall_s;
    /* this VM's speed drifts by 10-36 % within minutes: the gauge trial before and after the
       long run tells how fast the machine was while it ran */
    if (big) {
      double best = fmin(gauge0, fmin(g1, g2)), worst = fmax(gauge0, fmax(g1, g2));
      fprintf(out, "      machine speed: the gauge trial (freefall-15m, 1 s after contact, 1 thread) took %.2f ms\n"
                   "      at the bench's start, %.2f ms before this run and %.2f ms after it: a %.0f %% spread of the\n"
                   "      machine's own speed in one bench; at the fastest of the three this run would take about %.0f s%s\n",
              1e3 * gauge0, 1e3 * g1, 1e3 * g2, 100 * (worst / best - 1), st.wall_s * best / (0.5 * (g1 + g2)),
              worst > DR_BENCH_STEADY_GAUGE * best ? "\n      ** the machine was not steady: this bench's timings are not benchmark results **" : "");
    }
    fflush(out);
  }
  /* the per-trial overhead (journal, HDF5 rows, summary) against campaign size, where it shows:
     short trials (0.3 m drop, 0.05 s after contact, ~350 physics steps), 10 to 100,000 */
  const char *shorty = "release.height: 0.3\nsim.after_contact: 0.05\naero.enabled: true\n"
                       "campaign:\n  trials: %d\n  seed: 11\n  sampling: random\n  store_timeseries: 4\n"
                       "  flush_every: 64\n"
                       "dispersions:\n  release.roll: uniform(-3, 3)\n  release.pitch: uniform(-3, 3)\n";
  fprintf(out, "  per-trial cost against trial count (short trials: 0.3 m drop, 0.05 s after contact; 2 threads;\n"
               "  peak resident memory of each run, and its growth per trial over the 1000-trial run):\n");
  const int counts[DR_BENCH_NSHORT] = {10, 100, 1000, 10000, 100000};
  double us_first = 0;
  long peak_1000 = 0;
  for (int i = 0; i < DR_BENCH_NSHORT; i++) {
    snprintf(text, sizeof text, shorty, counts[i]);
    if (run_yaml(dir, "short", text, 2, &st, &cpus, &rss, err, errlen) != 0) return -1;
    double us = 1e6 * st.wall_s / st.n_run;
    if (i == 1) us_first = us;
    if (i == 2) peak_1000 = rss;
    char grow[96] = "";
    double per = i > 2 ? 1024.0 * (double)(labs(rss) - labs(peak_1000)) / (counts[i] - counts[2]) : 0;
    if (i > 2)
      snprintf(grow, sizeof grow, " (%+.0f B/trial%s)", per, per > 1024 ? ": ** grows with the campaign **" : "");
    d->short_trials[i] = counts[i];
    d->short_ms[i] = 1e-3 * us;
    d->short_rss_mb[i] = labs(rss) / 1024.0;
    fprintf(out, "    %6d trials  %7.1f s  %8.1f trials/s  %7.1f us/trial  %.2f CPUs  %s%s%s\n", counts[i],
            st.wall_s, st.n_run / st.wall_s, us, cpus, peak_text(rss, pk, sizeof pk), grow,
            i >= 2 && us > 1.2 * us_first ? "  ** per-trial cost grew > 20 % over 100 trials **" : "");
    fflush(out);
  }
  return 0;
}

/* the solver's convergence in contact (phys.h dr_phys_set_diagnostics): freefall-15m with the
 * device off and on; after a step's last iteration, how far one more would move its worst row */
static int bench_convergence(FILE *out, char *err, size_t errlen) {
  long c[2][3][DR_PHYS_CONV_BINS] = {{{0}}}, n[2] = {0, 0};
  const char *mode[2] = {"controller.mode=off", "controller.mode=roll_pitch"};
  for (int d = 0; d < 2; d++) {
    const char *sets[] = {FF15, mode[d]}; /* the later controller.mode wins */
    dr_model *m = bench_model(sets, 6, err, errlen);
    if (!m) return -1;
    long cd[2][3][DR_PHYS_CONV_BINS], nd[2];
    int rc = dr_state_bench_convergence(m, cd, nd, err, errlen);
    free(m);
    if (rc != 0) return -1;
    for (int l = 0; l < 2; l++) {
      n[l] += nd[l];
      for (int k = 0; k < 3; k++)
        for (int i = 0; i < DR_PHYS_CONV_BINS; i++) c[l][k][i] += cd[l][k][i];
    }
  }
  long locked_ok = c[1][1][0] < c[1][2][0] ? c[1][1][0] : c[1][2][0];
  fprintf(out, "  solver convergence in contact (freefall-15m, device off and on; after a step's last iteration,\n"
               "  how far one more would move its worst row): of %ld unlocked steps, one with a slider or end-stop\n"
               "  row still moving >= 1e-3 m/s: %ld, a friction row: %ld, a contact normal: %ld; of %ld locked steps\n"
               "  (stopping at 1e-5 m/s), friction and normals all below 1e-5 m/s in at least %ld\n",
          n[0], c[0][0][3], c[0][1][3], c[0][2][3], n[1], locked_ok);
  return 0;
}

/* everything NAN: not measured (yet) */
static void bench_data_clear(dr_bench_data *d) {
#define CLEAR_A(name, n, unit, x, doc) \
  for (int i = 0; i < (n); i++) d->name[i] = NAN;
#define CLEAR_S(name, unit, doc) d->name = NAN;
  DR_BENCH_ARRAYS(CLEAR_A)
  DR_BENCH_SCALARS(CLEAR_S)
#undef CLEAR_A
#undef CLEAR_S
}

dr_rc dr_bench_run(int trials, FILE *out, dr_bench_data *data, char *err, size_t errlen) {
  dr_bench_data local, *d = data ? data : &local;
  bench_data_clear(d);
  if (trials < 2) trials = 2;
  fprintf(out, "droprig bench (single trials: thread CPU time, best of %d; campaigns: wall time)\n",
          DR_BENCH_REPEATS);
  /* alternated three times, the best of each: one pair of runs read 0.66-1.31 on this idle VM,
     whose speed drifts between and within runs */
  double c1 = 0, c2 = 0;
  for (int k = 0; k < 3; k++) {
    c1 = fmax(c1, calib_rate(1));
    c2 = fmax(c2, calib_rate(2));
  }
  /* above 1 the 2-thread loops ran faster than the 1-thread ones: the machine itself sped up
     between them (this VM read 1.16 and 1.43 so), which says nothing of free cores */
  double ratio = c2 / c1;
  int free2 = ratio >= 0.95 && ratio <= DR_BENCH_STEADY_CHECK;
  d->cores_free = ratio;
  fprintf(out, "  free cores: a fixed loop runs at %.3f of its 1-thread speed on each of 2 threads (best of 3 each): %s\n", ratio,
          free2 ? "both cores free"
          : ratio < 0.95 ? "** the cores are shared: timings and the speedup are not benchmark results **"
                         : "** the machine's own speed changed during the check (faster on 2 threads than on 1): "
                           "free cores not shown; timings and the speedup are not benchmark results **");
  double gauge0 = 0;
  if (bench_scaling(out, &gauge0, d, err, errlen) != 0) return DR_FAIL;
  /* 1) step cost: default rig, 15 m drop, default dt and after_contact */
  dr_spec sp = dr_default_spec();
  dr_model *m = malloc(sizeof *m);
  if (!m || dr_model_build(&sp, m, err, errlen) != 0) {
    free(m);
    return DR_FAIL;
  }
  hrec hs = {0, 0, NULL};
  dr_observer obs = {&hs, NULL, rec_substep};
  dr_result r;
  if (dr_trial_run(m, 1, 0, &r, &obs, err, errlen) != 0) {
    free(m);
    free(hs.h);
    return DR_FAIL;
  }
  double best_full = 1e30, best_bare = 1e30, best_drive = 1e30;
  int steps = r.steps;
  for (int k = 0; k < DR_BENCH_REPEATS; k++) { /* alternate, keep the best of each */
    double t0 = omp_get_wtime();
    if (dr_trial_run(m, 1, 0, &r, NULL, err, errlen) != 0) break;
    double tf = omp_get_wtime() - t0;
    double tb = dr_state_bench_replay(m, hs.h, hs.n, 0, err, errlen);
    double td = dr_state_bench_replay(m, hs.h, hs.n, 1, err, errlen);
    if (tb < 0 || td < 0) break;
    if (tf < best_full) best_full = tf;
    if (tb < best_bare) best_bare = tb;
    if (td < best_drive) best_drive = td;
  }
  double best_in_total = 1e30, best_in_bullet = 1e30;
  long in_steps = 0, in_coast = 0, in_locked = 0;
  for (int k = 0; k < DR_BENCH_REPEATS; k++) {
    double tt, tb;
    if (dr_state_bench_in_trial(m, &tt, &tb, &in_steps, &in_coast, &in_locked, err, errlen) != 0) break;
    if (tt < best_in_total) {
      best_in_total = tt;
      best_in_bullet = tb;
    }
  }
  free(hs.h);
  free(m);
  if (best_full >= 1e30 || best_bare >= 1e30 || best_in_total >= 1e30) return DR_FAIL;
  double us_full = 1e6 * best_full / steps, us_bare = 1e6 * best_bare / hs.n, us_drive = 1e6 * best_drive / hs.n;
  fprintf(out, "droprig bench: default rig, %.0f m drop, sim.dt %g s, %d physics steps per trial (%d fine)\n",
          sp.release_height, sp.sim_dt, steps, r.fine_steps);
  long in_bullet = in_steps - in_coast;
  double us_in_total = 1e6 * best_in_total / (double)in_steps;
  double us_in_bullet = in_bullet > 0 ? 1e6 * best_in_bullet / (double)in_bullet : 0.0;
  double us_outside = 1e6 * (best_in_total - best_in_bullet) / (double)in_steps;
  fprintf(out, "  of these, %ld coasted (sim.coast: no Bullet step) and %ld stepped by Bullet, %ld of them with the\n"
               "  stage locked (sim.stage_lock: frame and carriages one body)\n", in_coast, in_bullet, in_locked);
  fprintf(out, "  Bullet step in the trial  %8.2f us   (time inside stepSimulation / Bullet steps, best of %d)\n",
          us_in_bullet, DR_BENCH_REPEATS);
  fprintf(out, "  droprig trial step        %8.2f us   (dr_step time / all physics steps, same run)\n", us_in_total);
  fprintf(out, "  outside Bullet            %8.2f us   per physics step (drag, device, loads, the coasting integrator); "
               "%.0f %% of the trial is inside Bullet\n",
          us_outside, 100 * best_in_bullet / best_in_total);
  fprintf(out, "  for reference: the recorded step sequence replayed on a bare world (no drag, no stage drive)\n"
               "    costs %.2f us per step (%.2f with the sliders held): it lands 0.13 s earlier, so its impact\n"
               "    falls on coarse steps and it is not the same work; dr_trial_run %.2f us per step\n",
          us_bare, us_drive, us_full);
  fflush(out);
  if (bench_convergence(out, err, errlen) != 0) return DR_FAIL;
  { /* droprig fit (montecarlo/fit.h): a two-key fit of one 2 m drop, each residual a trial */
    double fcpu;
    int ftrials, fiter;
    if (dr_fit_bench(&fcpu, &ftrials, &fiter, err, errlen) != DR_OK) return DR_FAIL;
    fprintf(out, "  fit, 2 keys, one 2 m drop %8.2f s     thread CPU (ground.stiffness, ground.damping; 2 kHz force trace: "
                 "%d trials, %d iterations; target: seconds)\n", fcpu, ftrials, fiter);
    fflush(out);
  }

  /* 2) campaign scaling and logging share */
  const char *tmp = getenv("TMPDIR");
  char dir[1024];
  snprintf(dir, sizeof dir, "%s/droprig-bench-XXXXXX", tmp && tmp[0] ? tmp : "/tmp");
  if (!mkdtemp(dir)) {
    snprintf(err, errlen, "%s: cannot create a temporary directory", dir);
    return DR_FAIL;
  }
  char cfg[1100], h5[1100], text[1024];
  snprintf(cfg, sizeof cfg, "%s/bench.yaml", dir);
  snprintf(h5, sizeof h5, "%s/bench.h5", dir);
  snprintf(text, sizeof text,
           "# droprig bench campaign\n"
           "sim.after_contact: 0.3\n"
           "campaign:\n  trials: %d\n  seed: 7\n  store_timeseries: 4\n  flush_every: 8\n"
           "dispersions:\n  release.height: choice([10, 15])\n  release.roll: uniform(-3, 3)\n"
           "  release.pitch: uniform(-3, 3)\n  release.yaw: uniform(-180, 180)\n",
           trials);
  int rc = -1;
  dr_campaign_stats s1, s2;
  double cpu1 = 0, cpu2 = 0;
  if (write_text(cfg, text) != 0) {
    snprintf(err, errlen, "%s: cannot write", cfg);
  } else if (campaign_rate(cfg, h5, 1, &s1, &cpu1, err, errlen) == 0 &&
             campaign_rate(cfg, h5, 2, &s2, &cpu2, err, errlen) == 0) {
    double r1 = s1.n_run / s1.wall_s, r2 = s2.n_run / s2.wall_s;
    fprintf(out, "  campaign, %d trials       %8.2f trials/s on 1 thread, %.2f trials/s on 2 threads (%d cores)\n",
            trials, r1, r2, omp_get_num_procs());
    fprintf(out, "  speedup                   %8.3f      (target >= 1.9 when the cores are free)%s\n", r2 / r1,
            r2 / r1 >= 1.9 ? "" : omp_get_num_procs() < 2 ? "  (fewer than 2 cores)" : !free2 ? "  (free cores not shown: not a result)" : "  ** below target **");
    d->speedup = r2 / r1;
    fprintf(out, "  CPUs used                 %8.2f      on 1 thread, %.2f on 2 threads%s\n", cpu1, cpu2,
            cpu2 < 1.8 ? "  (the cores were not free: other load on the machine?)" : "");
    fprintf(out, "  HDF5 logging share        %7.2f %%    of campaign time on 1 thread, %.2f %% on 2 (%.0f / %.0f ms: "
                 "mostly fixed, the file's creation and final write; the share in a full campaign: below)\n",
            100 * s1.h5_s / s1.wall_s, 100 * s2.h5_s / s2.wall_s, 1e3 * s1.h5_s, 1e3 * s2.h5_s);
    fflush(out);
    rc = bench_targets(dir, out, gauge0, d, err, errlen);
  }
  unlink(h5);
  unlink(cfg);
  rmdir(dir);
  return rc == 0 ? DR_OK : DR_FAIL;
}
