/* sim_bench.c: the physics-level measurements behind `droprig bench` (montecarlo/bench.c),
 * kept here so that only src/ talks to the Bullet shim (src/physics/phys.h). */
#define _POSIX_C_SOURCE 200809L
#include <time.h>

#include "physics/phys.h"
#include "sim.h"

/* m: sim.c's ground activation gap (2 m) plus a few steps of travel */
#define DR_BENCH_GROUND_GAP 2.1

static double wall_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double dr_state_bench_replay(const dr_model *m, const double *h, int n, int drive, char *err, size_t errlen) {
  dr_state s;
  if (dr_state_init(m, &s, 1, 0, err, errlen) != 0) {
    dr_state_free(&s);
    return -1;
  }
  double t0 = wall_seconds();
  int active = 0;
  for (int i = 0; i < n; i++) {
    if (!active && dr_phys_min_z(s.phys) - dr_phys_ground_z(s.phys) < DR_BENCH_GROUND_GAP) {
      dr_phys_ground_active(s.phys, 1);
      active = 1;
    }
    if (drive) {
      dr_phys_slider_drive(s.phys, s.joint_x, 0.0, m->spec.stage_force_limit);
      dr_phys_slider_drive(s.phys, s.joint_y, 0.0, m->spec.stage_force_limit);
    }
    dr_phys_step(s.phys, h[i]);
  }
  double t = wall_seconds() - t0;
  dr_state_free(&s);
  return t;
}

int dr_state_bench_in_trial(const dr_model *m, double *total, double *bullet, long *steps, long *coasted, long *locked,
                            char *err, size_t errlen) {
  dr_state s;
  if (dr_state_init(m, &s, 1, 0, err, errlen) != 0) {
    dr_state_free(&s);
    return -1;
  }
  dr_phys_set_timing(s.phys, 1);
  double t0 = wall_seconds();
  while (!dr_step(m, &s)) {
  }
  *total = wall_seconds() - t0;
  *bullet = dr_phys_bullet_seconds(s.phys);
  *steps = s.nsub;
  *coasted = s.ncoast;
  long lk = 0, redone = 0;
  dr_phys_lock_counts(s.phys, &lk, &redone);
  *locked = lk - redone;
  dr_state_free(&s);
  return 0;
}

int dr_state_bench_convergence(const dr_model *m, long counts[2][3][DR_PHYS_CONV_BINS], long steps[2], char *err,
                               size_t errlen) {
  dr_state s;
  if (dr_state_init(m, &s, 1, 0, err, errlen) != 0) {
    dr_state_free(&s);
    return -1;
  }
  dr_phys_set_diagnostics(s.phys, 1);
  while (!dr_step(m, &s)) {
  }
  for (int l = 0; l < 2; l++) steps[l] = dr_phys_convergence(s.phys, l, counts[l]);
  dr_state_free(&s);
  return 0;
}
