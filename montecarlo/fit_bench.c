/* fit_bench.c: droprig bench's fit row, a two-key fit of one synthetic 2 m drop. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fit.h"
#include "rng.h"

static double thread_cpu(void) {
  struct timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

dr_rc dr_fit_bench(double *cpu, int *trials, int *iterations, char *err, size_t errlen) {
  enum { N = 400 }; /* 0.2 s at 2 kHz around the contact */
  dr_fit_drop *drop = calloc(1, sizeof *drop);
  double *t = malloc(N * sizeof *t), *y = malloc(N * sizeof *y);
  int *line = malloc(N * sizeof *line);
  if (!drop || !t || !y || !line) {
    free(drop);
    free(t);
    free(y);
    free(line);
    snprintf(err, errlen, "fit bench: out of memory");
    return DR_FAIL;
  }
  dr_spec s = dr_default_spec();
  s.release_height = 2.0;
  for (int i = 0; i < N; i++) {
    t[i] = 0.55 + i / 2000.0;
    line[i] = i + 2;
  }
  dr_rc rc = dr_fit_simulate(&s, DR_TRACE_FORCE, "", t, N, 0.6, 0.2, y, err, errlen);
  dr_rng g = dr_rng_make(1, 0, 0);
  for (int i = 0; i < N; i++) y[i] += 10.0 * dr_rng_normal(&g);
  dr_trace *tr = &drop->trace;
  snprintf(tr->path, sizeof tr->path, "(bench: synthetic 2 m drop)");
  tr->kind = DR_TRACE_FORCE;
  tr->n = N;
  tr->t = t;
  tr->y = y;
  tr->line = line;
  tr->baseline = 0;
  tr->noise = 10;
  tr->peak = 0;
  for (int i = 0; i < N; i++) tr->peak = fmax(tr->peak, y[i]);
  tr->t_onset = 0.6005; /* what the reader's onset search finds lies within half a sample */
  dr_fit_param p[2];
  if (rc == DR_OK) rc = dr_fit_param_lookup("ground.stiffness", &p[0], err, errlen);
  if (rc == DR_OK) rc = dr_fit_param_lookup("ground.damping", &p[1], err, errlen);
  s.ground_stiffness *= 1.5;
  s.ground_damping *= 0.7;
  dr_fit_options o = dr_fit_default_options();
  dr_fit_result r;
  memset(&r, 0, sizeof r);
  double c0 = thread_cpu();
  if (rc == DR_OK) rc = dr_fit_run(&s, drop, 1, p, 2, &o, &r, err, errlen);
  *cpu = thread_cpu() - c0;
  *trials = r.trials;
  *iterations = r.iterations;
  if (rc == DR_OK && !(fabs(r.value[0] / 5e4 - 1) < 0.05 && fabs(r.value[1] / 200 - 1) < 0.05)) {
    snprintf(err, errlen, "fit bench: the fit missed the truth (k %g, c %g)", r.value[0], r.value[1]);
    rc = DR_FAIL;
  }
  dr_fit_result_free(&r);
  dr_trace_free(tr);
  free(drop);
  return rc;
}
