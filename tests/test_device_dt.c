/* test_device_dt.c: the device's sensing and control do not depend on the physics step
 * (issue 27, docs/physics.md section 11). The IMU measures at its own instants the mean over
 * its sample period, the controller is a fixed-rate loop, the carriage follows the stepper's
 * profile and not the microstep staircase sampled at the step; so halving sim.dt moves a
 * device-on trial's tilt at impact by little (paper-table3: at most 5.0e-3 deg over 200 draws,
 * 1.40 deg before). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "controller.h"
#include "dr_test.h"
#include "imu.h"
#include "mathx.h"
#include "spec.h"
#include "stage.h"
#include "trial.h"

static dr_spec_si si_of(const dr_spec *sp) {
  dr_spec_si si;
  dr_spec_to_si(sp, &si);
  return si;
}

/* a frame rate and specific force that change every 0.37 ms (nothing lines up with the grids) */
static void signal_at(double t, double w[3], double f[3]) {
  double k = floor(t / 3.7e-4);
  w[0] = sin(1.3 * k);
  w[1] = cos(0.7 * k);
  w[2] = 0.1 * k;
  f[0] = 9.0 * sin(2.1 * k);
  f[1] = 0.5;
  f[2] = 9.81 + cos(k);
}

/* the windowed IMU: the readings of steps of 1 ms, 0.5 ms and 0.3 ms (not a divisor of the
 * 1 ms sample period) are the same samples, at the exact instants, each the mean over its
 * period; the old instantaneous reading at the first step start at or after the instant
 * would differ by up to the signal's swings (9 m/s^2) */
static void imu_readings_independent_of_step(void) {
  dr_spec sp = dr_default_spec();
  sp.imu_latency = 0.002;
  dr_spec_si si = si_of(&sp);
  const double hs[3] = {1e-3, 5e-4, 3e-4};
  enum { N = 200 };
  static dr_imu_reading got[3][N];
  int n[3] = {0, 0, 0};
  for (int j = 0; j < 3; j++) {
    dr_imu imu;
    dr_imu_init(&imu, &si, 5, 1);
    double t = 0, h = hs[j], w0[3] = {0, 0, 0}, f0[3] = {0, 0, 0};
    while (n[j] < N) {
      dr_imu_reading r;
      /* a step [t, t + h] is cut where the signal changes, as the physics would see it */
      double t1 = t + h, w[3], f[3];
      double tc = (floor(t / 3.7e-4 + 1e-9) + 1.0) * 3.7e-4;
      if (tc < t1 - 1e-12) t1 = tc;
      signal_at(t + 1e-12, w, f);
      if (dr_imu_deliver(&imu, &si, t, &r)) got[j][n[j]++] = r;
      dr_imu_integrate(&imu, &si, t, t1 - t, w0, f0, w, f);
      t = t1;
    }
  }
  double worst = 0, worst_mean = 0;
  for (int i = 0; i < N; i++) {
    for (int j = 1; j < 3; j++) {
      ENSURE_NEAR(got[j][i].t, got[0][i].t, 1e-12);
      for (int a = 0; a < 3; a++) {
        worst = fmax(worst, fabs(got[j][i].gyro[a] - got[0][i].gyro[a]));
        worst = fmax(worst, fabs(got[j][i].accel[a] - got[0][i].accel[a]));
      }
    }
    /* the reading is the mean over its period (noise and bias removed by the reference run) */
    if (i > 0) {
      double t0 = got[0][i].t - 1e-3, s = 0;
      for (int q = 0; q < 1000; q++) {
        double w[3], f[3];
        signal_at(t0 + (q + 0.5) * 1e-6, w, f);
        s += f[0] * 1e-3;
      }
      worst_mean = fmax(worst_mean, fabs(got[0][i].accel[0] - sp.imu_accel_bias[0] - s));
    }
  }
  fprintf(stderr, "   readings with steps 1 / 0.5 / 0.3 ms differ by %.2e; reading vs mean over the period %.2e m/s^2\n",
          worst, worst_mean);
  ENSURE(worst < 1e-9);
  /* noise std sqrt(1000) x 0.002 = 0.063 m/s^2 per sample and the 1 us quadrature: well under 0.3 */
  ENSURE(worst_mean < 0.3);
  for (int i = 0; i < N; i++) ENSURE_NEAR(got[0][i].t, i * 1e-3, 1e-12);
}

/* the controller is a fixed-rate loop: called on a grid of 0.3 ms (an update up to 0.3 ms
 * late) its commands are those of the 1 ms grid; the filters used to take the late update's
 * elapsed time as their dt */
static void controller_fixed_rate(void) {
  dr_spec sp = dr_default_spec();
  sp.controller_mode = DR_MODE_ROLL_PITCH;
  dr_spec_si si = si_of(&sp);
  enum { N = 400 };
  static double cmd[2][N][2];
  const double grid[2] = {1e-3, 3e-4};
  int n[2] = {0, 0};
  for (int g = 0; g < 2; g++) {
    dr_controller c;
    dr_controller_init(&c, &si);
    double rates[3] = {0.01, -0.02, 0}, tg[2];
    for (long i = 0; n[g] < N; i++)
      if (dr_controller_update(&c, &si, i * grid[g], 3.0 * DR_DEG, -2.5 * DR_DEG, rates, tg)) {
        cmd[g][n[g]][0] = tg[0];
        cmd[g][n[g]][1] = tg[1];
        n[g]++;
      }
  }
  double worst = 0;
  for (int i = 0; i < N; i++)
    for (int a = 0; a < 2; a++) worst = fmax(worst, fabs(cmd[0][i][a] - cmd[1][i][a]));
  fprintf(stderr, "   %d commands on grids of 1 and 0.3 ms differ by %.2e m (command %.3f mm after 2 s)\n", N, worst,
          1e3 * cmd[0][N - 1][1]);
  ENSURE(fabs(cmd[0][N - 1][1]) > 1e-3); /* the output low-pass moved: there was something to compare */
  ENSURE(worst < 1e-12);
}

/* the carriage follows the profile: the drive's velocity over a step is the profile's mean,
 * so two half steps differ from their whole step by at most max_accel x h (the staircase of
 * whole microsteps gave 1 microstep / h: 24 mm/s at 0.5 ms against 4 mm/s) */
static void stage_drive_follows_profile(void) {
  dr_spec sp = dr_default_spec();
  sp.controller_mode = DR_MODE_ROLL_PITCH;
  dr_spec_si si = si_of(&sp);
  dr_stage a, b;
  double z[2] = {0, 0}, tg[2] = {0.0123, -0.004}, act_a[2] = {0, 0}, act_b[2] = {0, 0}, rp[2], rv[2], rpb[2], rvb[2];
  dr_stage_init(&a, &si, z);
  dr_stage_init(&b, &si, z);
  double h = 1e-3, worst = 0, worst_pos = 0;
  for (int i = 0; i < 400; i++) {
    dr_stage_update(&a, &si, h, tg, act_a, rp, rv);
    double vb[2][2];
    for (int k = 0; k < 2; k++) {
      dr_stage_update(&b, &si, h / 2, tg, act_b, rpb, rvb);
      for (int x = 0; x < 2; x++) {
        if (k == 0) worst_pos = fmax(worst_pos, fabs(rpb[x] - rp[x]));
        vb[k][x] = rvb[x];
        act_b[x] = rpb[x] + rvb[x] * h / 2; /* an ideal carriage */
      }
    }
    for (int x = 0; x < 2; x++) {
      act_a[x] = rp[x] + rv[x] * h;
      for (int k = 0; k < 2; k++) worst = fmax(worst, fabs(vb[k][x] - rv[x]));
    }
  }
  fprintf(stderr, "   half-step drive velocity vs whole step: %.2f mm/s (bound %.2f), positions %.2e m\n", 1e3 * worst,
          1e3 * sp.stage_max_accel * h, worst_pos);
  ENSURE(worst <= sp.stage_max_accel * h * (1 + 1e-9));
  ENSURE(worst_pos < 1e-12);
  ENSURE(fabs(act_a[0] - 0.0123) < 1.0 / dr_stage_usteps_per_m(&si)); /* it did make the move */
}

/* tilt at impact device on, 15 m with drag, dt 1 ms against 0.5 ms, a few releases of the
 * paper-table3 kind (none of them crosses a latch edge between the two) */
static void trial_tilt_at_impact_converges(void) {
  char path[1024], err[512];
  const char *src = getenv("DROPRIG_SOURCE_DIR");
  snprintf(path, sizeof path, "%s/config/freefall-15m.yaml", src ? src : "..");
  const char *rel[3][2] = {{"release.roll=2.5", "release.pitch=-2.5"},
                           {"release.roll=-2.84", "release.pitch=2.19"},
                           {"release.roll=2.97", "release.pitch=2.63"}};
  const double bound = 0.01; /* deg: the target; measured <= 5.0e-3 over 200 draws */
  for (int r = 0; r < 3; r++) {
    double tilt[2];
    for (int d = 0; d < 2; d++) {
      const char *sets[4] = {"controller.mode=roll_pitch", d ? "sim.dt=0.0005" : "sim.dt=0.001", rel[r][0], rel[r][1]};
      dr_spec sp;
      if (dr_config_load_spec(path, sets, 4, &sp, err, sizeof err) != 0) {
        fprintf(stderr, "   %s\n", err);
        ENSURE(0);
        return;
      }
      dr_model *m = malloc(sizeof *m);
      ENSURE(dr_model_build(&sp, m, err, sizeof err) == 0);
      dr_result res;
      ENSURE(dr_trial_run(m, 2024, (uint64_t)r, &res, NULL, err, sizeof err) == 0);
      tilt[d] = res.tilt_at_impact;
      free(m);
    }
    fprintf(stderr, "   %s %s: tilt at impact %.5f / %.5f deg (dt 1 / 0.5 ms), diff %.2e deg\n", rel[r][0], rel[r][1],
            tilt[0], tilt[1], fabs(tilt[0] - tilt[1]));
    ENSURE(fabs(tilt[0] - tilt[1]) < bound);
  }
}

int main(void) {
  RUN_TEST(imu_readings_independent_of_step);
  RUN_TEST(controller_fixed_rate);
  RUN_TEST(stage_drive_follows_profile);
  RUN_TEST(trial_tilt_at_impact_converges);
  return TEST_SUMMARY();
}
